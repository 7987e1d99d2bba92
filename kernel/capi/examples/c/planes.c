#include "planes.h"

#include <math.h>

static float dot(SssVec3 a, SssVec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

static float depth(const Plane *p, SssVec3 x) { return -(dot(p->normal, x) - p->offset); }

/* The projection of x onto the plane, with the distance |depth(x)|. */
static SssSurfacePoint project(const Plane *p, SssVec3 x) {
    float d = depth(p, x);
    SssSurfacePoint out;
    out.point.x = x.x + p->normal.x * d;
    out.point.y = x.y + p->normal.y * d;
    out.point.z = x.z + p->normal.z * d;
    out.normal = p->normal;
    out.distance = fabsf(d);
    return out;
}

/* The parameter t >= 0 where the ray crosses the plane outward; 0 if it does not. */
static int exit_distance(const Plane *p, SssVec3 o, SssVec3 d, float *t) {
    float cos = dot(p->normal, d);
    if (!(cos > 0.0f)) return 0;
    float s = depth(p, o) / cos;
    *t = s > 0.0f ? s : 0.0f;
    return 1;
}

/* The larger of two finite values. */
static float max2(float a, float b) { return a > b ? a : b; }

static const Plane TOP = {{0.0f, 0.0f, 1.0f}, 0.0f};

/* Every crossing of the segment a->b with the faces of a convex intersection of planes,
 * as the kernel's convex_segment_hits computes it: a proper crossing of one face plane,
 * snapped onto it, where the point is inside every other plane to a rounding tolerance. */
static void convex_segment_hits(const Plane *planes, int count, SssVec3 a, SssVec3 b,
                                SssHitList *hits) {
    SssVec3 ab = {b.x - a.x, b.y - a.y, b.z - a.z};
    float length = sqrtf(dot(ab, ab));
    if (!(length > 0.0f && isfinite(length))) return;
    SssVec3 direction = {ab.x / length, ab.y / length, ab.z / length};
    float m = max2(fabsf(a.x), max2(fabsf(a.y), fabsf(a.z)));
    float tolerance = 1e-5f * (1.0f + m + length);
    for (int i = 0; i < count; i++) {
        float da = -depth(&planes[i], a), db = -depth(&planes[i], b);
        if ((da > 0.0f && db > 0.0f) || (da < 0.0f && db < 0.0f) || da == db) continue;
        float s = da / (da - db);
        SssVec3 x = {a.x + ab.x * s, a.y + ab.y * s, a.z + ab.z * s};
        SssSurfacePoint hit = project(&planes[i], x);
        int inside = 1;
        for (int j = 0; j < count; j++)
            if (j != i && !(-depth(&planes[j], hit.point) <= tolerance)) inside = 0;
        if (!inside) continue;
        SssVec3 from_a = {hit.point.x - a.x, hit.point.y - a.y, hit.point.z - a.z};
        hit.distance = dot(from_a, direction);
        sss_hit_list_push(hits, hit);
    }
}

/* The half-space: the plane z = 0 specialised as the kernel specialises it. */
static int32_t half_space_intersect(void *user, SssVec3 o, SssVec3 d, float t_max,
                                    SssSurfacePoint *hit) {
    (void)user;
    if (!(d.z > 0.0f)) return 0;
    float t = -o.z / d.z;
    t = t > 0.0f ? t : 0.0f;
    if (!(t <= t_max)) return 0;
    hit->point.x = o.x + d.x * t;
    hit->point.y = o.y + d.y * t;
    hit->point.z = 0.0f;
    hit->normal = TOP.normal;
    hit->distance = t;
    return 1;
}

static int32_t half_space_ball_is_free(void *user, SssVec3 p, float radius) {
    (void)user;
    return -p.z >= radius;
}

static void half_space_closest_point(void *user, SssVec3 p, SssSurfacePoint *out) {
    (void)user;
    *out = project(&TOP, p);
}

void half_space_segment_hits(void *user, SssVec3 a, SssVec3 b, SssHitList *hits) {
    (void)user;
    convex_segment_hits(&TOP, 1, a, b, hits);
}

SssSurface half_space_surface(void) {
    SssSurface s = {0};
    s.size = sizeof s;
    s.kind = SSS_SURFACE_CALLBACKS;
    s.intersect = half_space_intersect;
    s.ball_is_free = half_space_ball_is_free;
    s.closest_point = half_space_closest_point;
    return s;
}

/* The slab: the first outward crossing of its two planes, snapped onto the plane. */
static int32_t slab_intersect(void *user, SssVec3 o, SssVec3 d, float t_max,
                              SssSurfacePoint *hit) {
    const CSlab *slab = user;
    const Plane *best = 0;
    float best_t = 0.0f;
    for (int k = 0; k < 2; k++) {
        float t;
        if (exit_distance(&slab->planes[k], o, d, &t) && t <= t_max && (!best || t < best_t)) {
            best = &slab->planes[k];
            best_t = t;
        }
    }
    if (!best) return 0;
    SssVec3 x = {o.x + d.x * best_t, o.y + d.y * best_t, o.z + d.z * best_t};
    hit->point = project(best, x).point;
    hit->normal = best->normal;
    hit->distance = best_t;
    return 1;
}

static int32_t slab_ball_is_free(void *user, SssVec3 p, float radius) {
    const CSlab *slab = user;
    return depth(&slab->planes[0], p) >= radius && depth(&slab->planes[1], p) >= radius;
}

static void slab_closest_point(void *user, SssVec3 p, SssSurfacePoint *out) {
    const CSlab *slab = user;
    SssSurfacePoint best = project(&slab->planes[0], p);
    SssSurfacePoint other = project(&slab->planes[1], p);
    *out = other.distance < best.distance ? other : best;
}

void slab_segment_hits(void *user, SssVec3 a, SssVec3 b, SssHitList *hits) {
    const CSlab *slab = user;
    convex_segment_hits(slab->planes, 2, a, b, hits);
}

SssSurface slab_surface(CSlab *slab, float thickness) {
    slab->planes[0] = TOP;
    slab->planes[1].normal.x = 0.0f;
    slab->planes[1].normal.y = 0.0f;
    slab->planes[1].normal.z = -1.0f;
    slab->planes[1].offset = thickness;
    SssSurface s = {0};
    s.size = sizeof s;
    s.kind = SSS_SURFACE_CALLBACKS;
    s.user = slab;
    s.intersect = slab_intersect;
    s.ball_is_free = slab_ball_is_free;
    s.closest_point = slab_closest_point;
    return s;
}
