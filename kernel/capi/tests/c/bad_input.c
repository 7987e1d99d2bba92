/*
 * Bad input through the C API, one case per run: `bad_input CASE` makes the calls of
 * CASE and prints what came back, `status CODE MESSAGE`, then for a medium error
 * `medium MESSAGE`, for a walk `walk FAULTS OUTCOME EVENTS IMBALANCE`, and `end` once it
 * has returned normally. tests/c_bad_input.rs runs every case and checks the lines.
 */
#include <inttypes.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

#include "planes.h"
#include "sss.h"

static void status(SssStatus s) { printf("status %d %s\n", s, sss_status_message(s)); }

static void medium_message(const SssMediumError *e) {
    char buf[256];
    size_t n = sss_medium_error_message(e, buf, sizeof buf);
    printf("medium %s\n", buf);
    if (n != strlen(buf)) printf("length mismatch %zu\n", n);
}

static SssMedium medium(float a, float s, float g, float eta) {
    SssMedium m;
    memset(&m, 0, sizeof m);
    if (sss_medium_new(a, s, g, eta, &m, 0) != SSS_OK) printf("unexpected medium failure\n");
    return m;
}

static void new_medium(float a, float s, float g, float eta) {
    SssMedium m;
    SssMediumError e;
    status(sss_medium_new(a, s, g, eta, &m, &e));
    medium_message(&e);
}

/* ------------------------------------------------------------------ walk set-up */

typedef struct Setup {
    SssMedium medium;
    SssSurface surface;
    SssWalkConfig config;
    SssPathStart start;
    SssTally tally;
    SssStream stream;
    SssEyeCallbacks eye;
} Setup;

static int32_t light(void *user, SssVec3 p, SssStream *stream, SssLightSample *out) {
    (void)user;
    (void)p;
    if (sss_unit_f32(stream) >= 0.5f) return 0;
    out->direction.x = 0.0f;
    out->direction.y = 0.0f;
    out->direction.z = -1.0f;
    out->value = 1.0f;
    return 1;
}

static float irradiance(void *user, SssVec3 p, SssVec3 n) {
    (void)user;
    (void)p;
    return n.z > 0.0f ? 1.0f : 0.0f;
}

static Setup setup(uint32_t method) {
    Setup s;
    memset(&s, 0, sizeof s);
    s.medium = medium(0.01f, 0.99f, 0.0f, 1.3f);
    s.surface = half_space_surface();
    sss_walk_config_default(method, &s.config);
    sss_pencil_beam(1.3f, &s.start, 0);
    s.tally.size = sizeof s.tally;
    sss_stream_init(7, 0, &s.stream);
    s.eye.size = sizeof s.eye;
    s.eye.handoff = SSS_HANDOFF_PLANAR;
    s.eye.sample_light = light;
    s.eye.irradiance = irradiance;
    return s;
}

static SssStatus photon(Setup *s) {
    SssWalkSummary out;
    return sss_photon_walk(&s->medium, &s->surface, &s->config, &s->start, &s->tally, &s->stream,
                           &out);
}

static SssStatus eye(Setup *s) {
    SssEyeSummary out;
    return sss_eye_walk(&s->medium, &s->surface, &s->config, &s->start, &s->eye, &s->tally,
                        &s->stream, &out);
}

/* Runs `paths` walks (photon, or eye if `is_eye`) on streams 0.. and prints the worst
 * status, the faults summed, the last outcome and the largest |imbalance|. */
static void walks(Setup *s, int is_eye, int paths) {
    SssStatus worst = SSS_OK;
    uint64_t faults = 0, events = 0;
    uint32_t outcome = 0;
    double imbalance = 0.0;
    for (int i = 0; i < paths; i++) {
        sss_stream_init(11, (uint64_t)i, &s->stream);
        SssEyeSummary e;
        SssWalkSummary *w = &e.walk;
        memset(&e, 0, sizeof e);
        SssStatus st =
            is_eye ? sss_eye_walk(&s->medium, &s->surface, &s->config, &s->start, &s->eye,
                                  &s->tally, &s->stream, &e)
                   : sss_photon_walk(&s->medium, &s->surface, &s->config, &s->start, &s->tally,
                                     &s->stream, w);
        if (st != SSS_OK && st != SSS_ERR_CALLBACK) {
            status(st);
            return;
        }
        if (st != SSS_OK) worst = st;
        faults += w->callback_faults;
        events += w->events;
        outcome = w->outcome;
        double d = 0.0;
        sss_ledger_imbalance(&w->ledger, &d);
        if (fabs(d) > imbalance) imbalance = fabs(d);
        if (is_eye && !(isfinite(e.directional) && isfinite(e.diffuse))) printf("non-finite\n");
    }
    status(worst);
    printf("walk %" PRIu64 " %" PRIu32 " %" PRIu64 " %.3g\n", faults, outcome, events, imbalance);
}

/* ----------------------------------------------------------- garbage callbacks */

/* The half-space's probe crossings, each pushed once as it is and once spoiled as
 * `garbage_probe` says (1 NaN distance, 2 beyond the segment, 3 non-unit normal,
 * 4 infinite point, 5 negative distance). */
static int garbage_probe;

static void bad_segment_hits(void *user, SssVec3 a, SssVec3 b, SssHitList *hits) {
    half_space_segment_hits(user, a, b, hits);
    SssSurfacePoint hit;
    if (sss_hit_list_len(hits) != 1 || sss_hit_list_get(hits, 0, &hit) != SSS_OK) return;
    switch (garbage_probe) {
    case 1: hit.distance = NAN; break;
    case 2: hit.distance += 10.0f * (1.0f + fabsf(hit.distance)); hit.distance += 1e6f; break;
    case 3: hit.normal.z = 2.0f; break;
    case 4: hit.point.x = INFINITY; break;
    default: hit.distance = -1.0f; break;
    }
    if (sss_hit_list_push(hits, hit) != SSS_ERR_DOMAIN) printf("accepted a bad crossing\n");
    if (sss_hit_list_len(hits) != 1) printf("kept a bad crossing\n");
}

static int garbage;

static int32_t bad_intersect(void *user, SssVec3 o, SssVec3 d, float t_max, SssSurfacePoint *hit) {
    (void)user;
    if (!(d.z > 0.0f)) return 0;
    float t = -o.z / d.z;
    t = t > 0.0f ? t : 0.0f;
    if (!(t <= t_max)) return 0;
    SssSurfacePoint h = {{o.x + d.x * t, o.y + d.y * t, 0.0f}, {0.0f, 0.0f, 1.0f}, t};
    switch (garbage) {
    case 1: h.distance = NAN; break;
    case 2: h.distance = -1.0f; break;
    case 3: h.distance = INFINITY; break;
    case 4: h.distance = 2.0f * t_max + 1.0f; break;
    case 5: h.normal.x = NAN; break;
    case 6: h.normal.z = 2.0f; break;
    case 7: h.point.x = INFINITY; break;
    case 8: return 7;
    case 9: return 1; /* leaves *hit unwritten */
    }
    *hit = h;
    return 1;
}

static int32_t nan_intersect(void *user, SssVec3 o, SssVec3 d, float t_max, SssSurfacePoint *hit) {
    (void)user;
    (void)o;
    (void)d;
    (void)t_max;
    hit->point.x = hit->point.y = hit->point.z = NAN;
    hit->normal = hit->point;
    hit->distance = NAN;
    return 1;
}

static int32_t bad_ball(void *user, SssVec3 p, float r) {
    (void)user;
    (void)p;
    (void)r;
    return 42;
}

static void nan_closest(void *user, SssVec3 p, SssSurfacePoint *out) {
    (void)user;
    (void)p;
    out->point.x = out->point.y = out->point.z = NAN;
    out->normal = out->point;
    out->distance = NAN;
}

static int32_t nan_light(void *user, SssVec3 p, SssStream *stream, SssLightSample *out) {
    (void)user;
    (void)p;
    (void)stream;
    out->direction.x = 0.0f;
    out->direction.y = 0.0f;
    out->direction.z = -1.0f;
    out->value = NAN;
    return 1;
}

static int32_t skewed_light(void *user, SssVec3 p, SssStream *stream, SssLightSample *out) {
    (void)user;
    (void)p;
    (void)stream;
    out->direction.x = 1.0f;
    out->direction.y = 1.0f;
    out->direction.z = 1.0f;
    out->value = 1.0f;
    return 1;
}

static float inf_irradiance(void *user, SssVec3 p, SssVec3 n) {
    (void)user;
    (void)p;
    (void)n;
    return INFINITY;
}

static void garbage_intersect(int kind) {
    garbage = kind;
    Setup s = setup(SSS_METHOD_MONTE_CARLO);
    s.surface.intersect = bad_intersect;
    walks(&s, 0, 64);
}

/* -------------------------------------------------------------------- the cases */

static int run(const char *c) {
    SssMedium m = medium(0.01f, 0.99f, 0.0f, 1.3f);
    SssMediumError e;
    float f = 0.0f;
    double d = 0.0;
    if (!strcmp(c, "medium-null-out")) {
        status(sss_medium_new(0.1f, 1.0f, 0.0f, 1.3f, 0, &e));
    } else if (!strcmp(c, "medium-nan-sigma-a")) {
        new_medium(NAN, 1.0f, 0.0f, 1.3f);
    } else if (!strcmp(c, "medium-negative-sigma-s")) {
        new_medium(0.1f, -1.0f, 0.0f, 1.3f);
    } else if (!strcmp(c, "medium-infinite-sigma-a")) {
        new_medium(INFINITY, 1.0f, 0.0f, 1.3f);
    } else if (!strcmp(c, "medium-g-one")) {
        new_medium(0.1f, 1.0f, 1.0f, 1.3f);
    } else if (!strcmp(c, "medium-g-below-minus-one")) {
        new_medium(0.1f, 1.0f, -1.5f, 1.3f);
    } else if (!strcmp(c, "medium-nan-g")) {
        new_medium(0.1f, 1.0f, NAN, 1.3f);
    } else if (!strcmp(c, "medium-eta-zero")) {
        new_medium(0.1f, 1.0f, 0.0f, 0.0f);
    } else if (!strcmp(c, "medium-zero-extinction")) {
        new_medium(0.0f, 0.0f, 0.0f, 1.0f);
    } else if (!strcmp(c, "medium-overflow")) {
        new_medium(3e38f, 3e38f, 0.0f, 1.0f);
    } else if (!strcmp(c, "core-depth-nan")) {
        status(sss_medium_with_core_depth_factor(&m, NAN, &m, &e));
        medium_message(&e);
    } else if (!strcmp(c, "core-depth-negative")) {
        status(sss_medium_with_core_depth_factor(&m, -2.0f, &m, &e));
        medium_message(&e);
    } else if (!strcmp(c, "diffuse-fresnel-unknown")) {
        status(sss_medium_with_diffuse_fresnel(&m, 7, &m, &e));
        medium_message(&e);
    } else if (!strcmp(c, "tampered-medium")) {
        m.g = 2.0f;
        status(sss_dipole_rd(&m, 1.0f, &f));
        status(sss_medium_validate(&m, &e));
        medium_message(&e);
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        s.medium = m;
        status(photon(&s));
    } else if (!strcmp(c, "message-truncated")) {
        char buf[8];
        sss_medium_new(0.1f, 1.0f, 1.0f, 1.3f, &m, &e);
        size_t n = sss_medium_error_message(&e, buf, sizeof buf);
        printf("truncated %zu %s\n", n, buf);
    } else if (!strcmp(c, "message-null-buffer")) {
        sss_medium_new(0.1f, 1.0f, 1.0f, 1.3f, &m, &e);
        printf("length %zu\n", sss_medium_error_message(&e, 0, 0));
        printf("length %zu\n", sss_medium_error_message(&e, 0, 100));
        medium_message(0);
    } else if (!strcmp(c, "status-unknown")) {
        status(99);
        status(-1);
    } else if (!strcmp(c, "rd-nan-radius")) {
        status(sss_dipole_rd(&m, NAN, &f));
    } else if (!strcmp(c, "rd-negative-radius")) {
        status(sss_dipole_rd(&m, -1.0f, &f));
    } else if (!strcmp(c, "rd-null-medium")) {
        status(sss_dipole_rd(0, 1.0f, &f));
    } else if (!strcmp(c, "rd-null-out")) {
        status(sss_dipole_rd(&m, 1.0f, 0));
    } else if (!strcmp(c, "ring-nan-edge")) {
        status(sss_dipole_rd_ring(&m, 0.0f, NAN, &d));
    } else if (!strcmp(c, "sample-xi-one")) {
        SssRadiusSample s;
        status(sss_dipole_sample_radius(&m, 0.5f, 1.0f, &s));
        status(sss_dipole_sample_radius(&m, -0.25f, 0.5f, &s));
    } else if (!strcmp(c, "rda-infinite-depth")) {
        status(sss_rda(&m, 1.0f, INFINITY, &f));
    } else if (!strcmp(c, "pair-bad-kind")) {
        SssDipolePair p;
        sss_dipole_pair(&m, &p);
        p.kind = 9;
        status(sss_pair_total(&p, &d));
        status(sss_dipole_corrected(&m, NAN, &p));
    } else if (!strcmp(c, "stream-null")) {
        status(sss_stream_init(1, 2, 0));
        printf("draw %" PRIu64 " %" PRIu32 " %g %g\n", sss_stream_next_u64(0),
               sss_stream_next_u32(0), (double)sss_unit_f32(0), sss_unit_f64(0));
    } else if (!strcmp(c, "helpers-bad-input")) {
        SssVec3 v = {NAN, 0.0f, 0.0f}, out;
        status(sss_unit_or_z(v, &out));
        SssRefraction r;
        SssVec3 down = {0.0f, 0.0f, -2.0f}, up = {0.0f, 0.0f, 1.0f};
        status(sss_refract_in(down, up, 1.3f, &r));
        status(sss_fresnel_transmittance(-1.0f, 0.5f, &f));
        status(sss_transmittance(1.0f, NAN, &f));
        status(sss_pencil_beam(0.0f, 0, 0));
        status(sss_walk_config_default(3, 0));
    } else if (!strcmp(c, "walk-null-stream")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        SssWalkSummary out;
        status(sss_photon_walk(&s.medium, &s.surface, &s.config, &s.start, 0, 0, &out));
    } else if (!strcmp(c, "walk-null-surface")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        SssWalkSummary out;
        status(sss_photon_walk(&s.medium, 0, &s.config, &s.start, 0, &s.stream, &out));
    } else if (!strcmp(c, "walk-null-out")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        status(sss_photon_walk(&s.medium, &s.surface, &s.config, &s.start, 0, &s.stream, 0));
        status(sss_eye_walk(&s.medium, &s.surface, &s.config, &s.start, &s.eye, 0, &s.stream, 0));
    } else if (!strcmp(c, "walk-null-intersect")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        s.surface.intersect = 0;
        status(photon(&s));
    } else if (!strcmp(c, "walk-missing-ball-is-free")) {
        Setup s = setup(SSS_METHOD_HYBRID_PAPER);
        s.surface.ball_is_free = 0;
        status(photon(&s));
    } else if (!strcmp(c, "walk-missing-closest-point")) {
        Setup s = setup(SSS_METHOD_HYBRID_NEAREST);
        s.surface.closest_point = 0;
        status(photon(&s));
    } else if (!strcmp(c, "walk-bad-sizes")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        s.surface.size = 0;
        status(photon(&s));
        s = setup(SSS_METHOD_MONTE_CARLO);
        s.tally.size = sizeof s.tally + 8;
        status(photon(&s));
        s = setup(SSS_METHOD_MONTE_CARLO);
        s.eye.size = sizeof s.eye + 8;
        status(eye(&s));
    } else if (!strcmp(c, "walk-unknown-method")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        s.config.method = 17;
        status(photon(&s));
        s = setup(SSS_METHOD_MONTE_CARLO);
        s.config.absorption = 2;
        status(photon(&s));
    } else if (!strcmp(c, "walk-roulette-nan")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        s.config.roulette_survival = NAN;
        status(photon(&s));
        s = setup(SSS_METHOD_MONTE_CARLO);
        s.config.roulette_threshold = -1.0f;
        status(photon(&s));
    } else if (!strcmp(c, "walk-start-not-unit")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        s.start.direction.z = -2.0f;
        status(photon(&s));
        s = setup(SSS_METHOD_MONTE_CARLO);
        s.start.entry.normal.x = NAN;
        status(photon(&s));
    } else if (!strcmp(c, "walk-start-bad-weight")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        s.start.weight = NAN;
        status(photon(&s));
        s.start.weight = -1.0f;
        status(photon(&s));
        s.start.weight = INFINITY;
        status(photon(&s));
    } else if (!strcmp(c, "walk-bad-builtin-surfaces")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        s.surface.kind = SSS_SURFACE_SLAB;
        s.surface.parameter = -1.0f;
        status(photon(&s));
        s.surface.parameter = NAN;
        status(photon(&s));
        s.surface.kind = SSS_SURFACE_WEDGE;
        s.surface.parameter = 3.14159274f;
        status(photon(&s));
        s.surface.kind = 12;
        status(photon(&s));
    } else if (!strcmp(c, "walk-bad-handoff")) {
        Setup s = setup(SSS_METHOD_HYBRID_PAPER);
        s.eye.handoff = 5;
        status(eye(&s));
        s.eye.handoff = SSS_HANDOFF_PLANAR;
        s.eye.irradiance = 0;
        status(eye(&s));
        s.eye.size = 0;
        status(eye(&s));
    } else if (!strcmp(c, "walk-probe-without-segment-hits")) {
        Setup s = setup(SSS_METHOD_HYBRID_PAPER);
        s.eye.handoff = SSS_HANDOFF_PROBE;
        status(eye(&s));
        s.eye.irradiance = 0;
        s.eye.segment_hits = half_space_segment_hits;
        status(eye(&s));
    } else if (!strcmp(c, "hit-list-null")) {
        SssSurfacePoint p = {{0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f}, 0.0f};
        status(sss_hit_list_push(0, p));
        status(sss_hit_list_get(0, 0, &p));
        printf("len %u dropped %u\n", sss_hit_list_len(0), sss_hit_list_dropped(0));
    } else if (!strcmp(c, "probe-good")) {
        Setup s = setup(SSS_METHOD_HYBRID_PAPER);
        s.eye.handoff = SSS_HANDOFF_PROBE;
        s.eye.segment_hits = half_space_segment_hits;
        walks(&s, 1, 64);
        s.surface.kind = SSS_SURFACE_HALF_SPACE;
        s.eye.segment_hits = 0;
        walks(&s, 1, 64);
    } else if (!strcmp(c, "eye-table-of-abi-1-0")) {
        /* The 1.0 table ends at `irradiance`: the same walks as the full table. */
        Setup s = setup(SSS_METHOD_HYBRID_PAPER);
        walks(&s, 1, 64);
        s.eye.size = (uint32_t)offsetof(SssEyeCallbacks, segment_hits);
        walks(&s, 1, 64);
    } else if (!strncmp(c, "callback-segment-hits-", 22)) {
        Setup s = setup(SSS_METHOD_HYBRID_PAPER);
        s.eye.handoff = SSS_HANDOFF_PROBE;
        s.eye.segment_hits = bad_segment_hits;
        garbage_probe = atoi(c + 22);
        walks(&s, 1, 64);
    } else if (!strcmp(c, "walk-eye-null-callbacks")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        SssEyeSummary out;
        status(sss_eye_walk(&s.medium, &s.surface, &s.config, &s.start, 0, 0, &s.stream, &out));
    } else if (!strcmp(c, "callback-nan-distance")) {
        garbage_intersect(1);
    } else if (!strcmp(c, "callback-negative-distance")) {
        garbage_intersect(2);
    } else if (!strcmp(c, "callback-infinite-distance")) {
        garbage_intersect(3);
    } else if (!strcmp(c, "callback-distance-beyond-segment")) {
        garbage_intersect(4);
    } else if (!strcmp(c, "callback-nan-normal")) {
        garbage_intersect(5);
    } else if (!strcmp(c, "callback-non-unit-normal")) {
        garbage_intersect(6);
    } else if (!strcmp(c, "callback-infinite-point")) {
        garbage_intersect(7);
    } else if (!strcmp(c, "callback-bad-return-code")) {
        garbage_intersect(8);
    } else if (!strcmp(c, "callback-unwritten-hit")) {
        garbage_intersect(9);
    } else if (!strcmp(c, "callback-always-nan-is-bounded")) {
        /* A surface that answers NaN to every query: no path can leave, and without
         * absorption none is absorbed either, so every walk ends at max_events. */
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        s.medium = medium(0.0f, 1.0f, 0.0f, 1.3f);
        s.surface.intersect = nan_intersect;
        s.config.absorption = SSS_ABSORPTION_ANALOG;
        walks(&s, 0, 2);
    } else if (!strcmp(c, "callback-ball-bad-return-code")) {
        Setup s = setup(SSS_METHOD_HYBRID_PAPER);
        s.surface.ball_is_free = bad_ball;
        walks(&s, 0, 16);
    } else if (!strcmp(c, "callback-closest-point-nan")) {
        Setup s = setup(SSS_METHOD_HYBRID_NEAREST);
        s.surface.closest_point = nan_closest;
        walks(&s, 0, 64);
    } else if (!strcmp(c, "callback-light-nan")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        s.eye.sample_light = nan_light;
        walks(&s, 1, 16);
    } else if (!strcmp(c, "callback-light-not-unit")) {
        Setup s = setup(SSS_METHOD_MONTE_CARLO);
        s.eye.sample_light = skewed_light;
        walks(&s, 1, 16);
    } else if (!strcmp(c, "callback-irradiance-infinite")) {
        Setup s = setup(SSS_METHOD_HYBRID_PAPER);
        s.eye.irradiance = inf_irradiance;
        walks(&s, 1, 64);
    } else if (!strcmp(c, "good-callbacks")) {
        Setup s = setup(SSS_METHOD_HYBRID_NEAREST);
        walks(&s, 0, 64);
        walks(&s, 1, 64);
    } else {
        printf("unknown case %s\n", c);
        return 2;
    }
    printf("end\n");
    return 0;
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: bad_input CASE\n");
        return 2;
    }
    return run(argv[1]);
}
