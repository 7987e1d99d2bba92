/*
 * Prints, as hex bit patterns, what the C API computes on fixed grids: media and their
 * derived quantities, the dipoles, the streams, refraction, photon and eye walks on the
 * half-space and the slab with the surface callbacks of planes.c and the tally and light
 * written here, and the golden parts driven from C. Every line carries its inputs, so
 * that tests/c_abi.rs recomputes it through the Rust API and compares the bits.
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "golden_parts.h"
#include "planes.h"
#include "sss.h"

static unsigned long lines = 0;
static unsigned long failures = 0;

static uint32_t b32(float x) {
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static uint64_t b64(double x) {
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static void line(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
#include <stdarg.h>
static void line(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
    putchar('\n');
    lines++;
}

static void ok(SssStatus status, const char *what) {
    if (status != SSS_OK) {
        failures++;
        printf("failure %s %d\n", what, status);
    }
}

static void vec(char *buf, SssVec3 v) {
    sprintf(buf, "%08" PRIx32 " %08" PRIx32 " %08" PRIx32, b32(v.x), b32(v.y), b32(v.z));
}

/* ---------------------------------------------------------------------------- media */

#define MEDIA 8
static SssMedium media[MEDIA];

static void make_media(void) {
    static const float p[MEDIA][4] = {
        {0.01f, 0.99f, 0.0f, 1.0f}, {0.01f, 0.99f, 0.5f, 1.3f}, {0.1f, 0.9f, 0.9f, 1.4f},
        {2.5f, 2.5f, -0.3f, 1.5f},  {0.0f, 1.0f, 0.0f, 1.0f},   {1.0f, 0.0f, 0.0f, 1.3f},
        {0.05f, 20.0f, 0.2f, 0.8f}, {-0.0f, 1.0f, -0.0f, 1.0f},
    };
    for (int m = 0; m < MEDIA; m++) {
        SssMediumError e;
        ok(sss_medium_new(p[m][0], p[m][1], p[m][2], p[m][3], &media[m], &e), "medium");
        if (e.kind != SSS_MEDIUM_VALID) failures++;
    }
    ok(sss_medium_with_diffuse_fresnel(&media[3], SSS_DIFFUSE_FRESNEL_EXACT, &media[3], 0),
       "fresnel");
    ok(sss_medium_with_core_depth_factor(&media[4], 2.0f, &media[4], 0), "core depth");
    for (int m = 0; m < MEDIA; m++) {
        const SssMedium *x = &media[m];
        line("medium %d %08" PRIx32 " %08" PRIx32 " %08" PRIx32 " %08" PRIx32 " %08" PRIx32
             " %" PRIu32,
             m, b32(x->sigma_a), b32(x->sigma_s), b32(x->g), b32(x->eta),
             b32(x->core_depth_factor), x->diffuse_fresnel);
        SssMediumDerived d;
        ok(sss_medium_derived(x, &d), "derived");
        const float *f = &d.sigma_t;
        char buf[256] = {0};
        for (int k = 0; k < 12; k++) sprintf(buf + strlen(buf), " %08" PRIx32, b32(f[k]));
        line("derived %d%s", m, buf);
    }
}

/* -------------------------------------------------------------------------- dipoles */

#define RADII 42
static float radii[RADII];

static void make_radii(void) {
    radii[0] = 0.0f;
    float r = 1e-3f;
    for (int k = 1; k < RADII - 1; k++) {
        radii[k] = r;
        r *= 1.25f;
    }
    radii[RADII - 1] = INFINITY;
}

static const float XI[10] = {0.0f,   0.125f, 0.25f,  0.375f, 0.5f,
                             0.625f, 0.75f,  0.875f, 0.99f,  1.0f - 1.0f / 16777216.0f};

static void pair_lines(int m, uint32_t kind, float z) {
    SssDipolePair pair;
    SssStatus st = kind == SSS_PAIR_JENSEN ? sss_dipole_pair(&media[m], &pair)
                                           : sss_dipole_corrected(&media[m], z, &pair);
    ok(st, "pair");
    line("pair %d %" PRIu32 " %08" PRIx32 " %016" PRIx64 " %016" PRIx64 " %016" PRIx64
         " %016" PRIx64 " %016" PRIx64,
         m, kind, b32(z), b64(pair.sigma_tr), b64(pair.z_r), b64(pair.z_v), b64(pair.p_real),
         b64(pair.p_virtual));
    double v;
    ok(sss_pair_total(&pair, &v), "pair total");
    line("pair-total %d %" PRIu32 " %08" PRIx32 " %016" PRIx64, m, kind, b32(z), b64(v));
    for (int k = 0; k < RADII; k++) {
        double r = radii[k];
        ok(sss_pair_eval(&pair, r, &v), "pair eval");
        line("pair-eval %d %" PRIu32 " %08" PRIx32 " %016" PRIx64 " %016" PRIx64, m, kind, b32(z),
             b64(r), b64(v));
        ok(sss_pair_cdf(&pair, r, &v), "pair cdf");
        line("pair-cdf %d %" PRIu32 " %08" PRIx32 " %016" PRIx64 " %016" PRIx64, m, kind, b32(z),
             b64(r), b64(v));
        double ra = k > 0 ? radii[k - 1] : 0.0;
        ok(sss_pair_ring(&pair, ra, r, &v), "pair ring");
        line("pair-ring %d %" PRIu32 " %08" PRIx32 " %016" PRIx64 " %016" PRIx64 " %016" PRIx64,
             m, kind, b32(z), b64(ra), b64(r), b64(v));
    }
    for (int a = 0; a < 10; a += 3) {
        for (int b = 0; b < 10; b++) {
            SssRadiusSample s;
            ok(sss_pair_sample_radius(&pair, XI[a], XI[b], &s), "pair sample");
            line("pair-sample %d %" PRIu32 " %08" PRIx32 " %08" PRIx32 " %08" PRIx32 " %08" PRIx32
                 " %08" PRIx32 " %08" PRIx32 " %" PRIu32,
                 m, kind, b32(z), b32(XI[a]), b32(XI[b]), b32(s.radius), b32(s.pdf),
                 b32(s.area_pdf), s.term);
        }
    }
}

static void dipoles(void) {
    static const float depths[6] = {0.0f, 1e-3f, 0.1f, 1.0f, 3.0f, 10.0f};
    for (int m = 0; m < MEDIA; m++) {
        double v;
        ok(sss_dipole_rd_total(&media[m], &v), "total");
        line("total %d %016" PRIx64, m, b64(v));
        for (int k = 0; k < RADII; k++) {
            float r = radii[k], f;
            ok(sss_dipole_rd(&media[m], r, &f), "rd");
            line("rd %d %08" PRIx32 " %08" PRIx32, m, b32(r), b32(f));
            float ra = k > 0 ? radii[k - 1] : 0.0f;
            ok(sss_dipole_rd_ring(&media[m], ra, r, &v), "ring");
            line("ring %d %08" PRIx32 " %08" PRIx32 " %016" PRIx64, m, b32(ra), b32(r), b64(v));
            for (int j = 0; j < 6; j++) {
                ok(sss_rda(&media[m], r, depths[j], &f), "rda");
                line("rda %d %08" PRIx32 " %08" PRIx32 " %08" PRIx32, m, b32(r), b32(depths[j]),
                     b32(f));
            }
        }
        for (int a = 0; a < 10; a++) {
            for (int b = 0; b < 10; b++) {
                SssRadiusSample s;
                ok(sss_dipole_sample_radius(&media[m], XI[a], XI[b], &s), "sample");
                line("sample %d %08" PRIx32 " %08" PRIx32 " %08" PRIx32 " %08" PRIx32 " %08" PRIx32
                     " %" PRIu32,
                     m, b32(XI[a]), b32(XI[b]), b32(s.radius), b32(s.pdf), b32(s.area_pdf),
                     s.term);
            }
        }
        pair_lines(m, SSS_PAIR_JENSEN, 0.0f);
        pair_lines(m, SSS_PAIR_CORRECTED, 0.0f);
        pair_lines(m, SSS_PAIR_CORRECTED, 0.5f);
        pair_lines(m, SSS_PAIR_CORRECTED, 2.0f);
    }
}

/* -------------------------------------------------------------------------- streams */

static void streams(void) {
    static const uint64_t seeds[4] = {0, 1, 0xdeadbeefull, UINT64_MAX};
    static const uint64_t indices[3] = {0, 7, UINT64_MAX};
    for (int a = 0; a < 4; a++) {
        for (int b = 0; b < 3; b++) {
            SssStream s;
            ok(sss_stream_init(seeds[a], indices[b], &s), "stream");
            line("stream %016" PRIx64 " %016" PRIx64 " %016" PRIx64 " %016" PRIx64 " %016" PRIx64
                 " %016" PRIx64,
                 seeds[a], indices[b], s.s[0], s.s[1], s.s[2], s.s[3]);
            char buf[512] = {0};
            for (int k = 0; k < 4; k++)
                sprintf(buf + strlen(buf), " %016" PRIx64, sss_stream_next_u64(&s));
            for (int k = 0; k < 4; k++)
                sprintf(buf + strlen(buf), " %08" PRIx32, sss_stream_next_u32(&s));
            for (int k = 0; k < 4; k++) {
                sprintf(buf + strlen(buf), " %08" PRIx32, b32(sss_unit_f32(&s)));
                sprintf(buf + strlen(buf), " %016" PRIx64, b64(sss_unit_f64(&s)));
            }
            line("draws %016" PRIx64 " %016" PRIx64 "%s", seeds[a], indices[b], buf);
        }
    }
    line("mix64 %016" PRIx64 " %016" PRIx64, (uint64_t)0x0123456789abcdefull,
         sss_mix64(0x0123456789abcdefull));
}

/* ----------------------------------------------------------------------- refraction */

static const SssVec3 INCIDENT[5] = {
    {0.0f, 0.0f, -1.0f}, {0.5f, 0.0f, -1.0f}, {1.0f, 0.3f, -1.0f}, {-2.0f, 1.0f, -0.5f},
    {1.0f, 0.0f, -0.01f}};

static SssVec3 unit(SssVec3 v) {
    SssVec3 out = {0.0f, 0.0f, 1.0f};
    ok(sss_unit_or_z(v, &out), "unit");
    return out;
}

static void refraction(void) {
    static const float etas[3] = {1.0f, 1.3f, 0.8f};
    const SssVec3 normal = {0.0f, 0.0f, 1.0f};
    for (int i = 0; i < 5; i++) {
        SssVec3 d = unit(INCIDENT[i]);
        char a[64], b[64];
        vec(a, INCIDENT[i]);
        vec(b, d);
        line("unit %s %s", a, b);
        for (int e = 0; e < 3; e++) {
            SssRefraction r;
            ok(sss_refract_in(d, normal, etas[e], &r), "refract");
            vec(a, d);
            vec(b, r.direction);
            line("refract %s %08" PRIx32 " %s %08" PRIx32 " %08" PRIx32, a, b32(etas[e]), b,
                 b32(r.transmittance), b32(r.specular));
            float ft;
            ok(sss_fresnel_transmittance(etas[e], -d.z, &ft), "fresnel");
            line("fresnel %08" PRIx32 " %08" PRIx32 " %08" PRIx32, b32(etas[e]), b32(-d.z),
                 b32(ft));
        }
    }
}

/* ---------------------------------------------------------------------------- walks */

static void on_exit(void *user, SssVec3 p, SssVec3 d, float w) {
    (void)user;
    char a[64], b[64];
    vec(a, p);
    vec(b, d);
    line("exit %s %s %08" PRIx32, a, b, b32(w));
}

static void on_switch(void *user, const SssIsotropicSource *s) {
    (void)user;
    char a[64], b[64], c[64];
    vec(a, s->position);
    vec(b, s->centre);
    vec(c, s->normal);
    line("switch %s %s %s %08" PRIx32 " %08" PRIx32 " %" PRIu32, a, b, c, b32(s->depth),
         b32(s->weight), s->events);
}

static void on_absorb(void *user, SssVec3 p, float w) {
    (void)user;
    char a[64];
    vec(a, p);
    line("absorb %s %08" PRIx32, a, b32(w));
}

static void on_roulette(void *user, SssVec3 p, float before, float after) {
    (void)user;
    char a[64];
    vec(a, p);
    line("roulette %s %08" PRIx32 " %08" PRIx32, a, b32(before), b32(after));
}

static void on_truncate(void *user, SssVec3 p, float w) {
    (void)user;
    char a[64];
    vec(a, p);
    line("truncate %s %08" PRIx32, a, b32(w));
}

/* A light straight down on the top face z = 0, seen 3/4 of the time. */
typedef struct Light {
    float sigma_t;
    float entering;
} Light;

static int32_t sample_light(void *user, SssVec3 p, SssStream *stream, SssLightSample *out) {
    const Light *light = user;
    char a[64];
    vec(a, p);
    float xi = sss_unit_f32(stream);
    float depth = -p.z;
    float tr = 1.0f;
    if (xi >= 0.75f || !(depth >= 0.0f) || sss_transmittance(light->sigma_t, depth, &tr)) {
        line("light %s 0", a);
        return 0;
    }
    out->direction.x = 0.0f;
    out->direction.y = 0.0f;
    out->direction.z = -1.0f;
    out->value = light->entering / 0.75f * tr;
    line("light %s %08" PRIx32, a, b32(out->value));
    return 1;
}

static float irradiance(void *user, SssVec3 p, SssVec3 n) {
    const Light *light = user;
    float e = n.z > 0.0f ? light->entering * n.z : 0.0f;
    char a[64], b[64];
    vec(a, p);
    vec(b, n);
    line("irradiance %s %s %08" PRIx32, a, b, b32(e));
    return e;
}

/* The eye callbacks' user: the light first (sample_light and irradiance read it), then
 * the surface the probe hand-off's segments cross (NULL: the half-space). */
typedef struct EyeUser {
    Light light;
    CSlab *slab;
} EyeUser;

static void segment_hits(void *user, SssVec3 a, SssVec3 b, SssHitList *hits) {
    const EyeUser *eye = user;
    if (eye->slab)
        slab_segment_hits(eye->slab, a, b, hits);
    else
        half_space_segment_hits(0, a, b, hits);
}

static void summary_lines(const SssWalkSummary *s, SssStream *rng) {
    const SssLedger *l = &s->ledger;
    line("summary %" PRIu32 " %" PRIu32 " %" PRIu32 " %" PRIu32 " %016" PRIx64 " %016" PRIx64
         " %016" PRIx64 " %016" PRIx64 " %016" PRIx64 " %016" PRIx64,
         s->events, s->reflections, s->outcome, s->callback_faults, b64(l->incident),
         b64(l->exited), b64(l->absorbed), b64(l->dipole), b64(l->truncated), b64(l->roulette));
    line("next %016" PRIx64, sss_stream_next_u64(rng));
}

/* One walk: `eye` 0 for a photon walk, else an eye walk with hand-off `handoff`. */
static void walk(int eye, float thickness, uint32_t method, uint32_t absorption,
                 uint32_t max_events, int m, uint64_t seed, uint64_t index, int incident,
                 uint32_t handoff) {
    CSlab slab;
    SssSurface surface = thickness > 0.0f ? slab_surface(&slab, thickness) : half_space_surface();
    SssWalkConfig config;
    ok(sss_walk_config_default(method, &config), "config");
    config.absorption = absorption;
    config.max_events = max_events;
    SssRefraction r;
    const SssVec3 up = {0.0f, 0.0f, 1.0f};
    ok(sss_refract_in(unit(INCIDENT[incident]), up, media[m].eta, &r), "refract");
    SssPathStart start = {{{0.0f, 0.0f, 0.0f}, up, 0.0f}, r.direction, r.transmittance};
    SssTally tally = {sizeof tally, 0, on_exit, on_switch, on_absorb, on_roulette, on_truncate};
    SssStream rng;
    ok(sss_stream_init(seed, index, &rng), "stream");
    line("walk %d %08" PRIx32 " %" PRIu32 " %" PRIu32 " %" PRIu32 " %d %016" PRIx64 " %016" PRIx64
         " %d %" PRIu32,
         eye, b32(thickness), method, absorption, max_events, m, seed, index, incident, handoff);
    if (!eye) {
        SssWalkSummary s;
        ok(sss_photon_walk(&media[m], &surface, &config, &start, &tally, &rng, &s), "photon");
        summary_lines(&s, &rng);
    } else {
        SssMediumDerived d;
        ok(sss_medium_derived(&media[m], &d), "derived");
        float ft;
        ok(sss_fresnel_transmittance(media[m].eta, 1.0f, &ft), "fresnel");
        EyeUser user = {{d.sigma_t, 2.0f * ft}, thickness > 0.0f ? &slab : 0};
        SssEyeCallbacks cb = {sizeof cb, handoff, &user, sample_light, irradiance, segment_hits};
        SssEyeSummary s;
        ok(sss_eye_walk(&media[m], &surface, &config, &start, &cb, &tally, &rng, &s), "eye");
        line("eye %016" PRIx64 " %016" PRIx64, b64(s.directional), b64(s.diffuse));
        summary_lines(&s.walk, &rng);
    }
    line("end");
}

static void walks(void) {
    static const float thicknesses[3] = {0.0f, 2.0f, 0.5f};
    static const int walk_media[3] = {1, 2, 6};
    static const uint32_t methods[3] = {SSS_METHOD_MONTE_CARLO, SSS_METHOD_HYBRID_PAPER,
                                        SSS_METHOD_HYBRID_NEAREST};
    for (int t = 0; t < 3; t++) {
        for (int j = 0; j < 3; j++) {
            int m = walk_media[j];
            for (int k = 0; k < 3; k++) {
                uint64_t seed = 0xC0FFEE00ull + (uint64_t)(t * 16 + j * 4 + k);
                for (uint64_t i = 0; i < 12; i++) {
                    int incident = (int)(i % 5);
                    walk(0, thicknesses[t], methods[k], SSS_ABSORPTION_IMPLICIT, 100000, m, seed,
                         i, incident, 0);
                    walk(1, thicknesses[t], methods[k], SSS_ABSORPTION_IMPLICIT, 100000, m, seed,
                         i, incident, SSS_HANDOFF_PLANAR);
                }
                walk(1, thicknesses[t], methods[k], SSS_ABSORPTION_IMPLICIT, 100000, m, seed, 99,
                     0, SSS_HANDOFF_NONE);
                for (uint64_t i = 0; i < 12; i++)
                    walk(1, thicknesses[t], methods[k], SSS_ABSORPTION_IMPLICIT, 100000, m, seed,
                         200 + i, (int)(i % 5), SSS_HANDOFF_PROBE);
                walk(0, thicknesses[t], methods[k], SSS_ABSORPTION_IMPLICIT, 4, m, seed, 100, 1,
                     0);
            }
            for (uint64_t i = 0; i < 8; i++) {
                walk(0, thicknesses[t], SSS_METHOD_MONTE_CARLO, SSS_ABSORPTION_ANALOG, 100000, m,
                     0xA7A106ull, i, (int)(i % 5), 0);
            }
        }
    }
}

/* ------------------------------------------------------------------------ golden */

static void golden(void) {
    for (size_t i = 0; i < GOLDEN_C_PART_COUNT; i++) {
        GoldenHasher h;
        golden_hasher_init(&h);
        GOLDEN_C_PARTS[i].run(&h);
        line("golden %s %016" PRIx64 " %" PRIu32 " %" PRIu32 " %" PRIu32, GOLDEN_C_PARTS[i].name,
             h.state, h.values, h.nans, h.failures);
    }
}

int main(void) {
    line("abi %08" PRIx32 " %08" PRIx32, sss_abi_version(), (uint32_t)SSS_ABI_VERSION);
    make_media();
    make_radii();
    dipoles();
    streams();
    refraction();
    walks();
    golden();
    printf("done %lu %lu\n", lines, failures);
    return failures != 0;
}
