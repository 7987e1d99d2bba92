#include "golden_parts.h"

#include <math.h>
#include <string.h>

#include "planes.h"
#include "sss.h"

/* ------------------------------------------------------------------------- the hash */

void golden_hasher_init(GoldenHasher *h) {
    h->state = 0xcbf29ce484222325ull;
    h->values = 0;
    h->nans = 0;
    h->failures = 0;
}

void golden_hash_bytes(GoldenHasher *h, const uint8_t *bytes, size_t n) {
    for (size_t i = 0; i < n; i++) {
        h->state ^= bytes[i];
        h->state *= 0x100000001b3ull;
    }
}

static void le_bytes(uint64_t x, uint8_t *out, int n) {
    for (int i = 0; i < n; i++) out[i] = (uint8_t)(x >> (8 * i));
}

static void hash_u32(GoldenHasher *h, uint32_t x) {
    uint8_t b[4];
    le_bytes(x, b, 4);
    h->values++;
    golden_hash_bytes(h, b, 4);
}

void golden_hash_u64(GoldenHasher *h, uint64_t x) {
    uint8_t b[8];
    le_bytes(x, b, 8);
    h->values++;
    golden_hash_bytes(h, b, 8);
}

static void hash_bool(GoldenHasher *h, int x) { hash_u32(h, x ? 1u : 0u); }

static void hash_f32(GoldenHasher *h, float x) {
    uint32_t bits;
    memcpy(&bits, &x, sizeof bits);
    if (isnan(x)) {
        h->nans++;
        bits = 0x7fc00000u;
    }
    hash_u32(h, bits);
}

static void hash_f64(GoldenHasher *h, double x) {
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    if (isnan(x)) {
        h->nans++;
        bits = 0x7ff8000000000000ull;
    }
    golden_hash_u64(h, bits);
}

static void hash_vec3(GoldenHasher *h, SssVec3 v) {
    hash_f32(h, v.x);
    hash_f32(h, v.y);
    hash_f32(h, v.z);
}

static void check(GoldenHasher *h, SssStatus status) {
    if (status != SSS_OK) h->failures++;
}

/* ---------------------------------------------------------------------- part "rng" */

static void part_rng(GoldenHasher *h) {
    static const uint64_t seeds[] = {0, 1, 0x5eed, 0x0123456789abcdefull, UINT64_MAX};
    static const uint64_t indices[] = {0, 1, 2, 1000, UINT64_MAX};
    for (int a = 0; a < 5; a++) {
        for (int b = 0; b < 5; b++) {
            uint64_t seed = seeds[a], index = indices[b];
            golden_hash_u64(h, sss_mix64(seed ^ index));
            SssStream s;
            check(h, sss_stream_init(seed, index, &s));
            for (int k = 0; k < 4; k++) golden_hash_u64(h, s.s[k]);
            for (int k = 0; k < 4; k++) golden_hash_u64(h, sss_stream_next_u64(&s));
            for (int k = 0; k < 4; k++) hash_u32(h, sss_stream_next_u32(&s));
            for (int k = 0; k < 8; k++) {
                hash_f32(h, sss_unit_f32(&s));
                hash_f64(h, sss_unit_f64(&s));
            }
        }
    }
}

/* ------------------------------------------------------------------------ the walks */

enum { HALF_SPACE = 1, WEDGE = 2 };

#define PHOTONS 384u
#define EXTRA_PHOTONS 96u
#define EYE_PATHS 128u
#define WEDGE_ANGLE 0.3f
#define WALK_SEED 0x601DE00000000000ull
#define WALK_MEDIA 3

static const float MEDIA[WALK_MEDIA][4] = {
    {0.01f, 0.99f, 0.0f, 1.0f},
    {0.01f, 0.99f, 0.5f, 1.3f},
    {0.1f, 0.9f, 0.9f, 1.4f},
};

static uint64_t method_code(uint32_t method) { return (uint64_t)method + 1; }

static uint64_t case_seed(int geometry, uint32_t method, int medium, uint64_t c) {
    return WALK_SEED ^ ((uint64_t)geometry << 56) ^ (method_code(method) << 48) ^
           ((uint64_t)medium << 40) ^ (c << 32);
}

#define RINGS 6
#define EXIT_BINS 16
static const float RING_EDGES[RINGS + 1] = {0.0f, 0.25f, 0.5f, 1.0f, 2.0f, 4.0f, INFINITY};

/* The small radial tally of a case, in double, summed in photon order. */
typedef struct Radial {
    double exit[EXIT_BINS];
    double dipole[RINGS];
    double sampled[EXIT_BINS];
} Radial;

static size_t bin(float r) {
    float q = r / 0.25f;
    if (!(q >= 0.0f)) return 0;
    if (q >= (float)EXIT_BINS) return EXIT_BINS - 1;
    return (size_t)q;
}

static void radial_hash(GoldenHasher *h, const Radial *r) {
    for (int k = 0; k < EXIT_BINS; k++) hash_f64(h, r->exit[k]);
    for (int k = 0; k < RINGS; k++) hash_f64(h, r->dipole[k]);
    for (int k = 0; k < EXIT_BINS; k++) hash_f64(h, r->sampled[k]);
}

/* The tally that hashes every callback and fills the radial tally. */
typedef struct HashTally {
    GoldenHasher *h;
    Radial *radial;
    const SssMedium *medium;
    SssVec3 entry;
    SssStream rng; /* draws each switched source's sampled radius */
} HashTally;

static void on_exit(void *user, SssVec3 p, SssVec3 d, float w) {
    HashTally *t = user;
    hash_u32(t->h, 1);
    hash_vec3(t->h, p);
    hash_vec3(t->h, d);
    hash_f32(t->h, w);
    float dx = p.x - t->entry.x, dy = p.y - t->entry.y, dz = p.z - t->entry.z;
    float r = sqrtf(dx * dx + dy * dy + dz * dz);
    t->radial->exit[bin(r)] += (double)w;
}

static void on_switch(void *user, const SssIsotropicSource *s) {
    HashTally *t = user;
    GoldenHasher *h = t->h;
    hash_u32(h, 2);
    hash_vec3(h, s->position);
    hash_vec3(h, s->centre);
    hash_vec3(h, s->normal);
    hash_f32(h, s->depth);
    hash_f32(h, s->weight);
    hash_u32(h, s->events);
    SssDipolePair pair;
    check(h, sss_dipole_corrected(t->medium, s->depth, &pair));
    double w = (double)s->weight;
    for (int k = 0; k < RINGS; k++) {
        double ring = 0.0;
        check(h, sss_pair_ring(&pair, (double)RING_EDGES[k], (double)RING_EDGES[k + 1], &ring));
        t->radial->dipole[k] += w * ring;
    }
    float xi_term = sss_unit_f32(&t->rng);
    float xi_radius = sss_unit_f32(&t->rng);
    SssRadiusSample sample = {0};
    check(h, sss_pair_sample_radius(&pair, xi_term, xi_radius, &sample));
    hash_f32(h, sample.radius);
    hash_f32(h, sample.pdf);
    hash_f32(h, sample.area_pdf);
    hash_bool(h, sample.term == SSS_TERM_REAL);
    double total = 0.0;
    check(h, sss_pair_total(&pair, &total));
    t->radial->sampled[bin(sample.radius)] += w * total;
}

static void on_absorb(void *user, SssVec3 p, float w) {
    HashTally *t = user;
    hash_u32(t->h, 3);
    hash_vec3(t->h, p);
    hash_f32(t->h, w);
}

static void on_roulette(void *user, SssVec3 p, float before, float after) {
    HashTally *t = user;
    hash_u32(t->h, 4);
    hash_vec3(t->h, p);
    hash_f32(t->h, before);
    hash_f32(t->h, after);
}

static void on_truncate(void *user, SssVec3 p, float w) {
    HashTally *t = user;
    hash_u32(t->h, 5);
    hash_vec3(t->h, p);
    hash_f32(t->h, w);
}

static SssTally hash_tally(HashTally *t) {
    SssTally tally = {0};
    tally.size = sizeof tally;
    tally.user = t;
    tally.on_exit = on_exit;
    tally.on_switch = on_switch;
    tally.on_absorb = on_absorb;
    tally.on_roulette = on_roulette;
    tally.on_truncate = on_truncate;
    return tally;
}

static void hash_summary(GoldenHasher *h, const SssWalkSummary *s) {
    hash_u32(h, s->events);
    hash_u32(h, s->reflections);
    hash_u32(h, s->outcome);
    const SssLedger *l = &s->ledger;
    double imbalance = 0.0;
    check(h, sss_ledger_imbalance(l, &imbalance));
    hash_f64(h, l->incident);
    hash_f64(h, l->exited);
    hash_f64(h, l->absorbed);
    hash_f64(h, l->dipole);
    hash_f64(h, l->truncated);
    hash_f64(h, l->roulette);
    hash_f64(h, imbalance);
}

/* The incident (outside) direction of path i: normal, 27, 47 off-plane, 77 degrees. */
static SssVec3 incident_direction(GoldenHasher *h, uint32_t i) {
    static const SssVec3 raw[4] = {
        {0.0f, 0.0f, -1.0f}, {0.5f, 0.0f, -1.0f}, {1.0f, 0.3f, -1.0f}, {-2.0f, 1.0f, -0.5f}};
    if (i % 4 == 0) return raw[0];
    SssVec3 d = raw[0];
    check(h, sss_unit_or_z(raw[i % 4], &d));
    return d;
}

/* The refracted start of path i, hashed. */
static SssPathStart start(GoldenHasher *h, const SssMedium *m, int geometry, uint32_t i) {
    const SssVec3 up = {0.0f, 0.0f, 1.0f};
    SssRefraction r = {{0.0f, 0.0f, -1.0f}, 0.0f, 1.0f};
    check(h, sss_refract_in(incident_direction(h, i), up, m->eta, &r));
    hash_vec3(h, r.direction);
    hash_f32(h, r.transmittance);
    hash_f32(h, r.specular);
    SssPathStart s;
    s.entry.point.x = geometry == WEDGE ? 0.25f + 0.5f * (float)(i % 8) : 0.0f;
    s.entry.point.y = 0.0f;
    s.entry.point.z = 0.0f;
    s.entry.normal = up;
    s.entry.distance = 0.0f;
    s.direction = r.direction;
    s.weight = r.transmittance;
    return s;
}

static SssSurface surface_of(int geometry) {
    if (geometry == HALF_SPACE) return half_space_surface();
    SssSurface s = {0};
    s.size = sizeof s;
    s.kind = SSS_SURFACE_WEDGE;
    s.parameter = WEDGE_ANGLE;
    return s;
}

static void photon_case(GoldenHasher *h, int geometry, const SssMedium *m,
                        const SssWalkConfig *config, uint32_t photons, uint64_t seed) {
    SssSurface surface = surface_of(geometry);
    Radial radial;
    memset(&radial, 0, sizeof radial);
    HashTally t = {h, &radial, m, {0.0f, 0.0f, 0.0f}, {{0, 0, 0, 0}}};
    SssTally tally = hash_tally(&t);
    for (uint32_t i = 0; i < photons; i++) {
        SssPathStart s = start(h, m, geometry, i);
        t.entry = s.entry.point;
        SssStream rng;
        check(h, sss_stream_init(seed, i, &rng));
        check(h, sss_stream_init(~seed, i, &t.rng));
        SssWalkSummary summary;
        memset(&summary, 0, sizeof summary);
        check(h, sss_photon_walk(m, &surface, config, &s, &tally, &rng, &summary));
        hash_summary(h, &summary);
        golden_hash_u64(h, sss_stream_next_u64(&rng));
    }
    radial_hash(h, &radial);
}

static int medium(GoldenHasher *h, int k, SssMedium *out) {
    SssStatus status = sss_medium_new(MEDIA[k][0], MEDIA[k][1], MEDIA[k][2], MEDIA[k][3], out, 0);
    check(h, status);
    return status == SSS_OK;
}

static void photon_part(GoldenHasher *h, int geometry, uint32_t method) {
    for (int k = 0; k < WALK_MEDIA; k++) {
        SssMedium m;
        if (!medium(h, k, &m)) continue;
        SssWalkConfig config;
        check(h, sss_walk_config_default(method, &config));
        photon_case(h, geometry, &m, &config, PHOTONS, case_seed(geometry, method, k, 0));
        SssWalkConfig tight = config;
        tight.max_events = method == SSS_METHOD_MONTE_CARLO ? 24 : 3;
        photon_case(h, geometry, &m, &tight, EXTRA_PHOTONS, case_seed(geometry, method, k, 1));
        if (method == SSS_METHOD_MONTE_CARLO) {
            SssWalkConfig analog = config;
            analog.absorption = SSS_ABSORPTION_ANALOG;
            photon_case(h, geometry, &m, &analog, EXTRA_PHOTONS,
                        case_seed(geometry, method, k, 2));
        }
    }
}

/* A collimated light straight down on the top face; next-event estimation sees it 3/4 of
 * the time (one draw from the walk's stream per query). */
typedef struct VerticalLight {
    float sigma_t;
    float entering; /* E . F_t(eta, 1) */
} VerticalLight;

#define LIGHT_ON 0.75f

static int32_t sample_light(void *user, SssVec3 p, SssStream *stream, SssLightSample *out) {
    const VerticalLight *light = user;
    if (sss_unit_f32(stream) >= LIGHT_ON) return 0;
    float depth = -p.z;
    if (isnan(depth) || depth < 0.0f) return 0;
    float tr = 1.0f;
    if (sss_transmittance(light->sigma_t, depth, &tr) != SSS_OK) return 0;
    out->direction.x = 0.0f;
    out->direction.y = 0.0f;
    out->direction.z = -1.0f;
    out->value = light->entering / LIGHT_ON * tr;
    return 1;
}

static float irradiance(void *user, SssVec3 p, SssVec3 normal) {
    const VerticalLight *light = user;
    (void)p;
    float cos = normal.z;
    return cos > 0.0f ? light->entering * cos : 0.0f;
}

static void eye_case(GoldenHasher *h, int geometry, const SssMedium *m,
                     const SssWalkConfig *config, uint32_t paths, uint64_t seed) {
    SssSurface surface = surface_of(geometry);
    SssMediumDerived derived;
    memset(&derived, 0, sizeof derived);
    check(h, sss_medium_derived(m, &derived));
    float ft = 0.0f;
    check(h, sss_fresnel_transmittance(m->eta, 1.0f, &ft));
    VerticalLight light = {derived.sigma_t, 2.0f * ft};
    SssEyeCallbacks eye = {0};
    eye.size = sizeof eye;
    eye.handoff = SSS_HANDOFF_PLANAR;
    eye.user = &light;
    eye.sample_light = sample_light;
    eye.irradiance = irradiance;
    Radial radial;
    memset(&radial, 0, sizeof radial);
    HashTally t = {h, &radial, m, {0.0f, 0.0f, 0.0f}, {{0, 0, 0, 0}}};
    SssTally tally = hash_tally(&t);
    double radiance = 0.0;
    for (uint32_t i = 0; i < paths; i++) {
        SssPathStart s = start(h, m, geometry, i);
        t.entry = s.entry.point;
        SssStream rng;
        check(h, sss_stream_init(seed, i, &rng));
        check(h, sss_stream_init(~seed, i, &t.rng));
        SssEyeSummary summary;
        memset(&summary, 0, sizeof summary);
        check(h, sss_eye_walk(m, &surface, config, &s, &eye, &tally, &rng, &summary));
        hash_summary(h, &summary.walk);
        hash_f64(h, summary.directional);
        hash_f64(h, summary.diffuse);
        double l = 0.0;
        check(h, sss_eye_radiance(&summary, m->eta, &l));
        radiance += l;
        golden_hash_u64(h, sss_stream_next_u64(&rng));
    }
    hash_f64(h, radiance);
    radial_hash(h, &radial);
}

static void eye_part(GoldenHasher *h, int geometry) {
    static const uint32_t methods[3] = {SSS_METHOD_MONTE_CARLO, SSS_METHOD_HYBRID_PAPER,
                                        SSS_METHOD_HYBRID_NEAREST};
    for (int k = 0; k < WALK_MEDIA; k++) {
        SssMedium m;
        if (!medium(h, k, &m)) continue;
        for (int j = 0; j < 3; j++) {
            SssWalkConfig config;
            check(h, sss_walk_config_default(methods[j], &config));
            eye_case(h, geometry, &m, &config, EYE_PATHS, case_seed(geometry, methods[j], k, 3));
        }
    }
}

/* --------------------------------------------------------------------- the parts */

static void photon_halfspace_mc(GoldenHasher *h) {
    photon_part(h, HALF_SPACE, SSS_METHOD_MONTE_CARLO);
}
static void photon_halfspace_paper(GoldenHasher *h) {
    photon_part(h, HALF_SPACE, SSS_METHOD_HYBRID_PAPER);
}
static void photon_halfspace_nearest(GoldenHasher *h) {
    photon_part(h, HALF_SPACE, SSS_METHOD_HYBRID_NEAREST);
}
static void photon_wedge_mc(GoldenHasher *h) { photon_part(h, WEDGE, SSS_METHOD_MONTE_CARLO); }
static void photon_wedge_paper(GoldenHasher *h) {
    photon_part(h, WEDGE, SSS_METHOD_HYBRID_PAPER);
}
static void photon_wedge_nearest(GoldenHasher *h) {
    photon_part(h, WEDGE, SSS_METHOD_HYBRID_NEAREST);
}
static void eye_halfspace(GoldenHasher *h) { eye_part(h, HALF_SPACE); }
static void eye_wedge(GoldenHasher *h) { eye_part(h, WEDGE); }

const GoldenCPart GOLDEN_C_PARTS[] = {
    {"rng", part_rng},
    {"photon-halfspace-mc", photon_halfspace_mc},
    {"photon-halfspace-paper", photon_halfspace_paper},
    {"photon-halfspace-nearest", photon_halfspace_nearest},
    {"photon-wedge-mc", photon_wedge_mc},
    {"photon-wedge-paper", photon_wedge_paper},
    {"photon-wedge-nearest", photon_wedge_nearest},
    {"eye-halfspace", eye_halfspace},
    {"eye-wedge", eye_wedge},
};

const size_t GOLDEN_C_PART_COUNT = sizeof GOLDEN_C_PARTS / sizeof GOLDEN_C_PARTS[0];

const GoldenCPart *golden_c_part(const char *name) {
    for (size_t i = 0; i < GOLDEN_C_PART_COUNT; i++) {
        if (strcmp(GOLDEN_C_PARTS[i].name, name) == 0) return &GOLDEN_C_PARTS[i];
    }
    return 0;
}
