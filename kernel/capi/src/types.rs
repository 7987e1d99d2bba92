//! The plain value types shared by the surface, the walks and the callbacks, and the
//! checks every entry point applies to them.

use sss_kernel::geometry::SurfacePoint;
use sss_kernel::Vec3;

use crate::status::{SssStatus, SSS_ERR_DOMAIN, SSS_ERR_NAN};

/// A 3-vector of f32 (a point or a direction), `x, y, z`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SssVec3 {
    /// x.
    pub x: f32,
    /// y.
    pub y: f32,
    /// z.
    pub z: f32,
}

/// A point on the surface with its outward unit normal and a distance: the segment
/// parameter for an intersection, the Euclidean distance for a closest point.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SssSurfacePoint {
    /// The point on the surface.
    pub point: SssVec3,
    /// The unit normal at `point`, pointing out of the medium.
    pub normal: SssVec3,
    /// The distance from the query's origin to `point`.
    pub distance: f32,
}

/// How far from 1 the squared length of a vector that must be unit (a direction, a
/// normal) may be: |x² + y² + z² − 1| ≤ 1e-4, i.e. about 5e-5 in length. The kernel keeps
/// its own directions unit to a few ulps; this only rejects vectors that are not unit at
/// all.
pub const SSS_UNIT_TOLERANCE: f32 = 1e-4;

impl From<SssVec3> for Vec3 {
    fn from(v: SssVec3) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

impl From<Vec3> for SssVec3 {
    fn from(v: Vec3) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<SurfacePoint> for SssSurfacePoint {
    fn from(p: SurfacePoint) -> Self {
        Self {
            point: p.point.into(),
            normal: p.normal.into(),
            distance: p.distance,
        }
    }
}

impl From<SssSurfacePoint> for SurfacePoint {
    fn from(p: SssSurfacePoint) -> Self {
        Self {
            point: p.point.into(),
            normal: p.normal.into(),
            distance: p.distance,
        }
    }
}

impl SssVec3 {
    /// Every component NaN: what an output is filled with before a callback writes it, so
    /// that an output it never wrote is caught.
    pub(crate) const fn nan() -> Self {
        Self {
            x: f32::NAN,
            y: f32::NAN,
            z: f32::NAN,
        }
    }

    pub(crate) fn has_nan(self) -> bool {
        self.x.is_nan() || self.y.is_nan() || self.z.is_nan()
    }

    pub(crate) fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }

    /// Finite and unit within [`SSS_UNIT_TOLERANCE`].
    pub(crate) fn is_unit(self) -> bool {
        let len2 = self.x * self.x + self.y * self.y + self.z * self.z;
        let off = len2 - 1.0;
        self.is_finite() && (-SSS_UNIT_TOLERANCE..=SSS_UNIT_TOLERANCE).contains(&off)
    }
}

impl SssSurfacePoint {
    /// Every field NaN (see [`SssVec3::nan`]).
    pub(crate) const fn nan() -> Self {
        Self {
            point: SssVec3::nan(),
            normal: SssVec3::nan(),
            distance: f32::NAN,
        }
    }

    /// A finite point, a unit normal and a finite distance ≥ 0.
    pub(crate) fn is_valid(&self) -> bool {
        self.point.is_finite()
            && self.normal.is_unit()
            && self.distance.is_finite()
            && self.distance >= 0.0
    }
}

/// `Ok(())` if `ok`, else [`SSS_ERR_NAN`] if `x` is NaN and [`SSS_ERR_DOMAIN`] if not.
pub(crate) fn check_f32(x: f32, ok: bool) -> Result<(), SssStatus> {
    if x.is_nan() {
        Err(SSS_ERR_NAN)
    } else if ok {
        Ok(())
    } else {
        Err(SSS_ERR_DOMAIN)
    }
}

/// [`check_f32`] for an f64.
pub(crate) fn check_f64(x: f64, ok: bool) -> Result<(), SssStatus> {
    if x.is_nan() {
        Err(SSS_ERR_NAN)
    } else if ok {
        Ok(())
    } else {
        Err(SSS_ERR_DOMAIN)
    }
}

/// A vector that must be finite: NaN → [`SSS_ERR_NAN`], infinite → [`SSS_ERR_DOMAIN`].
pub(crate) fn check_finite(v: SssVec3) -> Result<(), SssStatus> {
    if v.has_nan() {
        Err(SSS_ERR_NAN)
    } else if v.is_finite() {
        Ok(())
    } else {
        Err(SSS_ERR_DOMAIN)
    }
}

/// A vector that must be unit: NaN → [`SSS_ERR_NAN`], otherwise not unit within
/// [`SSS_UNIT_TOLERANCE`] → [`SSS_ERR_DOMAIN`].
pub(crate) fn check_unit(v: SssVec3) -> Result<(), SssStatus> {
    if v.has_nan() {
        Err(SSS_ERR_NAN)
    } else if v.is_unit() {
        Ok(())
    } else {
        Err(SSS_ERR_DOMAIN)
    }
}

/// A uniform variate ξ ∈ [0, 1).
pub(crate) fn check_xi(xi: f32) -> Result<(), SssStatus> {
    check_f32(xi, (0.0..1.0).contains(&xi))
}
