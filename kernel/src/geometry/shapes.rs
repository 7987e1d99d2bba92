//! Exact analytic media: the half-space (E1, E3), the slab of finite thickness, and the
//! wedge (E4). Each is a convex intersection of half-spaces, so the first outward plane
//! crossing is the exit, and the distance to the surface is the least plane depth. Each is
//! also a [`ProbeSurface`]: a crossing of one face plane is a surface point where it lies
//! inside every other half-space, so the wedge's two faces are finite half-planes meeting
//! at the edge, not two infinite planes.

use core::fmt;

use glam::Vec3;

use super::{HitBuffer, Plane, ProbeSurface, Surface, SurfacePoint};

/// First outward crossing of a convex intersection of half-spaces within `t_max`.
fn convex_intersect(
    planes: &[Plane],
    origin: Vec3,
    direction: Vec3,
    t_max: f32,
) -> Option<SurfacePoint> {
    let mut best: Option<(f32, &Plane)> = None;
    for plane in planes {
        if let Some(t) = plane.exit_distance(origin, direction) {
            if t <= t_max && best.is_none_or(|(b, _)| t < b) {
                best = Some((t, plane));
            }
        }
    }
    best.map(|(t, plane)| {
        // Snap the hit onto the plane so that the next segment starts exactly on it.
        let point = plane.project(origin + direction * t).point;
        SurfacePoint {
            point,
            normal: plane.normal,
            distance: t,
        }
    })
}

/// Distance to the surface of a convex intersection: the least depth below any plane
/// (exact for convex shapes, since an interior point's projection onto the nearest plane
/// lies on that face).
fn convex_closest(planes: &[Plane], point: Vec3) -> SurfacePoint {
    let mut best = planes[0].project(point);
    for plane in &planes[1..] {
        let candidate = plane.project(point);
        if candidate.distance < best.distance {
            best = candidate;
        }
    }
    best
}

/// Every crossing of the segment a→b with the faces of a convex intersection of
/// half-spaces: a proper crossing of one face plane (the endpoints on opposite sides, or
/// one exactly on it), snapped onto the plane, counts where the point is inside every
/// other half-space to a rounding tolerance of 1e-5 · (1 + max |a_k| + ‖b − a‖). Its
/// distance is its parameter along the segment from a. A degenerate or non-finite segment
/// has none.
fn convex_segment_hits(planes: &[Plane], a: Vec3, b: Vec3, hits: &mut HitBuffer) {
    let ab = b - a;
    let length = ab.length();
    if !(length > 0.0 && length.is_finite()) {
        return;
    }
    let direction = ab / length;
    let tolerance = 1e-5 * (1.0 + a.abs().max_element() + length);
    for (i, plane) in planes.iter().enumerate() {
        let (da, db) = (plane.signed_distance(a), plane.signed_distance(b));
        if (da > 0.0 && db > 0.0) || (da < 0.0 && db < 0.0) || da == db {
            continue;
        }
        let s = da / (da - db); // in [0, 1]
        let point = plane.project(a + ab * s).point;
        let inside_others = planes
            .iter()
            .enumerate()
            .all(|(j, other)| j == i || other.signed_distance(point) <= tolerance);
        if inside_others {
            hits.push(SurfacePoint {
                point,
                normal: plane.normal,
                distance: (point - a).dot(direction),
            });
        }
    }
}

fn convex_ball_is_free(planes: &[Plane], point: Vec3, radius: f32) -> bool {
    planes.iter().all(|plane| plane.depth(point) >= radius)
}

/// The half-space `z ≤ 0` (surface z = 0, outward normal +z): the semi-infinite medium of
/// E1 and E3.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HalfSpace;

impl HalfSpace {
    const PLANE: Plane = Plane {
        normal: Vec3::Z,
        offset: 0.0,
    };
}

impl Surface for HalfSpace {
    /// The plane z = 0 specialised (the walks' hot path on E1): the segment leaves iff
    /// d_z > 0 and `t = max(0, −o_z/d_z) ≤ t_max`; the hit is `(o_x + t·d_x, o_y + t·d_y, 0)`.
    ///
    /// The same values as the generic [`Plane::exit_distance`] and [`Plane::project`] with
    /// normal +z, whose products with the zero components add only signed zeros: the
    /// parameter is bit for bit the same, and so is the point except that its z is always
    /// +0.0 (the generic projection can give −0.0 when the unsnapped z is exactly −0.0).
    #[inline]
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        if !(direction.z > 0.0) {
            return None;
        }
        let t = -origin.z / direction.z;
        let t = if t > 0.0 { t } else { 0.0 };
        if !(t <= t_max) {
            return None;
        }
        Some(SurfacePoint {
            point: Vec3::new(origin.x + direction.x * t, origin.y + direction.y * t, 0.0),
            normal: Vec3::Z,
            distance: t,
        })
    }
    #[inline]
    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        // depth = −z (the generic form differs only in the sign of a zero).
        -point.z >= radius
    }
    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        Self::PLANE.project(point)
    }
}

/// The slab `−thickness ≤ z ≤ 0`: top face z = 0 (normal +z), bottom face z = −thickness
/// (normal −z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slab {
    planes: [Plane; 2],
}

impl Slab {
    /// A slab of the given thickness; a thickness that is not finite and > 0 is replaced
    /// by `f32::MAX` (a half-space in all but name).
    #[must_use]
    pub fn new(thickness: f32) -> Self {
        let thickness = if thickness.is_finite() && thickness > 0.0 {
            thickness
        } else {
            f32::MAX
        };
        Self {
            planes: [
                Plane {
                    normal: Vec3::Z,
                    offset: 0.0,
                },
                Plane {
                    normal: Vec3::NEG_Z,
                    offset: thickness,
                },
            ],
        }
    }

    /// The slab's thickness.
    #[must_use]
    pub fn thickness(&self) -> f32 {
        self.planes[1].offset
    }
}

impl ProbeSurface for HalfSpace {
    /// The crossing of the plane z = 0, if the segment crosses it (at most one).
    fn segment_hits(&self, a: Vec3, b: Vec3, hits: &mut HitBuffer) {
        convex_segment_hits(&[Self::PLANE], a, b, hits);
    }
}

impl Surface for Slab {
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        convex_intersect(&self.planes, origin, direction, t_max)
    }
    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        convex_ball_is_free(&self.planes, point, radius)
    }
    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        convex_closest(&self.planes, point)
    }
}

impl ProbeSurface for Slab {
    /// The crossings of the two faces (at most two).
    fn segment_hits(&self, a: Vec3, b: Vec3, hits: &mut HitBuffer) {
        convex_segment_hits(&self.planes, a, b, hits);
    }
}

/// An opening angle outside (0, π): the wedge would not be convex or not exist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WedgeError {
    /// The angle given, in radians.
    pub opening_angle: f32,
}

impl fmt::Display for WedgeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid wedge opening angle = {} rad: expected 0 < angle < pi",
            self.opening_angle
        )
    }
}

impl core::error::Error for WedgeError {}

/// The wedge of E4: the medium between the top face z = 0 (normal +z) and a face through
/// the y axis tilted down by the opening angle Φ, i.e. `z ≤ 0` and `x sin Φ + z cos Φ ≥ 0`.
/// Its thickness along −z at x ≥ 0 is `x tan Φ` (for Φ < π/2), growing linearly from the
/// edge at x = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wedge {
    planes: [Plane; 2],
    opening_angle: f32,
}

impl Wedge {
    /// A wedge of opening angle Φ (radians).
    ///
    /// # Errors
    /// [`WedgeError`] unless 0 < Φ < π.
    pub fn new(opening_angle: f32) -> Result<Self, WedgeError> {
        if !(opening_angle > 0.0 && opening_angle < core::f32::consts::PI) {
            return Err(WedgeError { opening_angle });
        }
        let (sin, cos) = libm::sincosf(opening_angle);
        Ok(Self {
            planes: [
                Plane {
                    normal: Vec3::Z,
                    offset: 0.0,
                },
                Plane {
                    normal: Vec3::new(-sin, 0.0, -cos),
                    offset: 0.0,
                },
            ],
            opening_angle,
        })
    }

    /// The opening angle Φ in radians.
    #[must_use]
    pub fn opening_angle(&self) -> f32 {
        self.opening_angle
    }

    /// The top face (z = 0) and the tilted face, in that order.
    #[must_use]
    pub fn faces(&self) -> [Plane; 2] {
        self.planes
    }
}

impl Surface for Wedge {
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        convex_intersect(&self.planes, origin, direction, t_max)
    }
    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        convex_ball_is_free(&self.planes, point, radius)
    }
    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        convex_closest(&self.planes, point)
    }
}

impl ProbeSurface for Wedge {
    /// The crossings of the two half-plane faces (at most two).
    fn segment_hits(&self, a: Vec3, b: Vec3, hits: &mut HitBuffer) {
        convex_segment_hits(&self.planes, a, b, hits);
    }
}
