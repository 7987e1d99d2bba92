//! An oriented plane, the building block of the analytic shapes.

use glam::Vec3;

use super::SurfacePoint;

/// The plane `normal · x = offset` with unit `normal` pointing out of the medium: the
/// medium lies on the side where the signed distance `normal · x − offset` is ≤ 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Outward unit normal.
    pub normal: Vec3,
    /// `normal · x` for points x on the plane.
    pub offset: f32,
}

impl Plane {
    /// The plane through `point` with outward unit `normal`.
    #[must_use]
    pub fn through(point: Vec3, normal: Vec3) -> Self {
        Self {
            normal,
            offset: normal.dot(point),
        }
    }

    /// Signed distance `normal · x − offset`: negative inside the medium.
    #[must_use]
    pub fn signed_distance(&self, x: Vec3) -> f32 {
        self.normal.dot(x) - self.offset
    }

    /// Depth of `x` below the plane, `offset − normal · x` (positive inside).
    #[must_use]
    pub fn depth(&self, x: Vec3) -> f32 {
        -self.signed_distance(x)
    }

    /// Where the ray `origin + t·direction` crosses the plane outward, as the parameter
    /// t ≥ 0, or `None` if it runs parallel or inward (`normal · direction ≤ 0`).
    ///
    /// `t = max(0, depth / (normal · direction))`: a ray that starts on the plane heading
    /// in never hits it; one that starts on it (or, by rounding, just outside) heading out
    /// hits at t = 0.
    #[must_use]
    pub fn exit_distance(&self, origin: Vec3, direction: Vec3) -> Option<f32> {
        let cos = self.normal.dot(direction);
        if !(cos > 0.0) {
            return None;
        }
        let t = self.depth(origin) / cos;
        Some(if t > 0.0 { t } else { 0.0 })
    }

    /// The projection of `x` onto the plane, with the distance `|depth(x)|`.
    #[must_use]
    pub fn project(&self, x: Vec3) -> SurfacePoint {
        let depth = self.depth(x);
        SurfacePoint {
            point: x + self.normal * depth,
            normal: self.normal,
            distance: depth.abs(),
        }
    }
}
