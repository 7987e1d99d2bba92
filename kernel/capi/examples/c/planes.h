/*
 * The half-space z <= 0 and the slab -thickness <= z <= 0 as SssSurface callbacks,
 * written in C: the same arithmetic, operation for operation, as the kernel's
 * geometry::HalfSpace and geometry::Slab, so that a walk through these callbacks gives
 * the bits of the kernel's walk on its own shapes (compile with -ffp-contract=off).
 */
#ifndef SSS_EXAMPLE_PLANES_H
#define SSS_EXAMPLE_PLANES_H

#include "sss.h"

/* The plane normal . x = offset with outward unit normal (medium where the signed
 * distance normal . x - offset is <= 0). */
typedef struct Plane {
    SssVec3 normal;
    float offset;
} Plane;

/* The slab's two faces: z = 0 (normal +z) and z = -thickness (normal -z). */
typedef struct CSlab {
    Plane planes[2];
} CSlab;

/* The half-space's callbacks (user pointer unused): SSS_SURFACE_CALLBACKS. */
SssSurface half_space_surface(void);

/* A slab of the given thickness (finite, > 0), stored in *slab, whose callbacks read it. */
SssSurface slab_surface(CSlab *slab, float thickness);

/* The probe segments of the half-space and of a slab (user: the CSlab), for the probe
 * hand-off (SssEyeCallbacks.segment_hits). */
void half_space_segment_hits(void *user, SssVec3 a, SssVec3 b, SssHitList *hits);
void slab_segment_hits(void *user, SssVec3 a, SssVec3 b, SssHitList *hits);

#endif
