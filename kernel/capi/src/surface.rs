//! The surface a walk runs in: one of the kernel's analytic shapes, or the host's own
//! geometry through three callbacks whose answers are checked before the kernel sees them.

use core::cell::Cell;
use core::ffi::c_void;

use sss_kernel::geometry::{HalfSpace, Slab, Surface, SurfacePoint, Wedge};
use sss_kernel::Vec3;

use crate::status::{SssStatus, SSS_ERR_NULL, SSS_ERR_SIZE};
use crate::types::{check_f32, SssSurfacePoint, SssVec3};

/// Where the segment `origin + t·direction`, 0 ≤ t ≤ `t_max`, first leaves the medium.
///
/// Returns 1 and writes the exit point, its outward unit normal and its parameter t
/// (`distance`, 0 ≤ t ≤ `t_max`) to `*hit`; returns 0 if the segment stays inside.
/// `direction` is unit. A segment that starts on the surface heading into the medium must
/// not report its own start; one that starts on it (or just outside) heading out reports
/// t = 0. Called with `origin` inside the medium or on its surface.
pub type SssIntersectFn = Option<
    unsafe extern "C" fn(
        user: *mut c_void,
        origin: SssVec3,
        direction: SssVec3,
        t_max: f32,
        hit: *mut SssSurfacePoint,
    ) -> i32,
>;

/// Whether the closed ball of radius `radius` around `point` contains no surface (the
/// hybrid's core test, method §6): 1 if free, 0 if not.
pub type SssBallIsFreeFn =
    Option<unsafe extern "C" fn(user: *mut c_void, point: SssVec3, radius: f32) -> i32>;

/// Writes the surface point nearest to `point`, its outward unit normal and the distance
/// to it, to `*out` (the hybrid's `nearest` source placement).
pub type SssClosestPointFn =
    Option<unsafe extern "C" fn(user: *mut c_void, point: SssVec3, out: *mut SssSurfacePoint)>;

/// [`SssSurface::kind`]: the host's geometry, through the callbacks.
pub const SSS_SURFACE_CALLBACKS: u32 = 0;
/// [`SssSurface::kind`]: the half-space z ≤ 0 (surface z = 0, outward normal +z).
pub const SSS_SURFACE_HALF_SPACE: u32 = 1;
/// [`SssSurface::kind`]: the slab −`parameter` ≤ z ≤ 0 (`parameter` = the thickness,
/// finite and > 0).
pub const SSS_SURFACE_SLAB: u32 = 2;
/// [`SssSurface::kind`]: the wedge z ≤ 0, x sin Φ + z cos Φ ≥ 0 (`parameter` = the
/// opening angle Φ in radians, 0 < Φ < π).
pub const SSS_SURFACE_WEDGE: u32 = 3;

/// The surface of the medium, as a walk queries it: a built-in analytic shape (`kind` and
/// `parameter`; the callbacks are ignored) or the host's geometry (`SSS_SURFACE_CALLBACKS`).
///
/// `size` must be `sizeof(SssSurface)`. For `SSS_SURFACE_CALLBACKS`, `intersect` is
/// required, `ball_is_free` is required by the hybrid methods and `closest_point` by
/// `SSS_METHOD_HYBRID_NEAREST`; a missing one is `SSS_ERR_NULL`. Each is called with
/// `user` as its first argument, on the calling thread, during the walk only. The answers
/// are checked: a return code other than 0 or 1, a hit whose point or normal is not finite,
/// whose normal is not unit (`SSS_UNIT_TOLERANCE`) or whose distance is NaN, negative or
/// beyond `t_max`, or an output left unwritten counts as a callback fault and is replaced
/// (no hit; not free; for a closest point, the query point with normal +z at distance 0).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SssSurface {
    /// `sizeof(SssSurface)`.
    pub size: u32,
    /// `SSS_SURFACE_CALLBACKS`, `SSS_SURFACE_HALF_SPACE`, `SSS_SURFACE_SLAB` or
    /// `SSS_SURFACE_WEDGE`.
    pub kind: u32,
    /// The slab's thickness or the wedge's opening angle; ignored otherwise.
    pub parameter: f32,
    /// Passed to every callback as is.
    pub user: *mut c_void,
    /// The segment query (required for `SSS_SURFACE_CALLBACKS`).
    pub intersect: SssIntersectFn,
    /// The core test (required for the hybrid methods).
    pub ball_is_free: SssBallIsFreeFn,
    /// The closest point (required for `SSS_METHOD_HYBRID_NEAREST`).
    pub closest_point: SssClosestPointFn,
}

/// The intersection callback, known not to be NULL.
type Intersect =
    unsafe extern "C" fn(*mut c_void, SssVec3, SssVec3, f32, *mut SssSurfacePoint) -> i32;

/// The host's geometry: the callbacks, and the walk's fault counter.
pub(crate) struct CallbackSurface<'a> {
    user: *mut c_void,
    intersect: Intersect,
    ball_is_free: SssBallIsFreeFn,
    closest_point: SssClosestPointFn,
    faults: &'a Cell<u32>,
}

/// The surface of one walk.
pub(crate) enum AnySurface<'a> {
    HalfSpace,
    Slab(Slab),
    Wedge(Wedge),
    Callbacks(CallbackSurface<'a>),
}

/// Counts one callback fault (saturating).
pub(crate) fn fault(faults: &Cell<u32>) {
    faults.set(faults.get().saturating_add(1));
}

impl SssSurface {
    /// The walk's surface: checks the size, the kind, the parameter and the callbacks that
    /// the method needs.
    pub(crate) fn build<'a>(
        &self,
        needs_core_test: bool,
        needs_closest_point: bool,
        faults: &'a Cell<u32>,
    ) -> Result<AnySurface<'a>, SssStatus> {
        if self.size as usize != core::mem::size_of::<Self>() {
            return Err(SSS_ERR_SIZE);
        }
        let p = self.parameter;
        match self.kind {
            SSS_SURFACE_HALF_SPACE => Ok(AnySurface::HalfSpace),
            SSS_SURFACE_SLAB => {
                check_f32(p, p.is_finite() && p > 0.0)?;
                Ok(AnySurface::Slab(Slab::new(p)))
            }
            SSS_SURFACE_WEDGE => {
                check_f32(p, true)?;
                Wedge::new(p)
                    .map(AnySurface::Wedge)
                    .map_err(|_| crate::status::SSS_ERR_DOMAIN)
            }
            SSS_SURFACE_CALLBACKS => {
                let intersect = self.intersect.ok_or(SSS_ERR_NULL)?;
                if (needs_core_test && self.ball_is_free.is_none())
                    || (needs_closest_point && self.closest_point.is_none())
                {
                    return Err(SSS_ERR_NULL);
                }
                Ok(AnySurface::Callbacks(CallbackSurface {
                    user: self.user,
                    intersect,
                    ball_is_free: self.ball_is_free,
                    closest_point: self.closest_point,
                    faults,
                }))
            }
            _ => Err(crate::status::SSS_ERR_DOMAIN),
        }
    }
}

impl CallbackSurface<'_> {
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        let mut hit = SssSurfacePoint::nan();
        // SAFETY: `intersect` is a function of this signature (the contract of the walk
        // entry point that built this surface); `hit` is a live local it may write.
        let code = unsafe {
            (self.intersect)(self.user, origin.into(), direction.into(), t_max, &mut hit)
        };
        match code {
            0 => None,
            1 if hit.is_valid() && hit.distance <= t_max => Some(hit.into()),
            _ => {
                fault(self.faults);
                None
            }
        }
    }

    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        let Some(f) = self.ball_is_free else {
            return false;
        };
        // SAFETY: `f` is a function of this signature (the walk entry point's contract).
        match unsafe { f(self.user, point.into(), radius) } {
            0 => false,
            1 => true,
            _ => {
                fault(self.faults);
                false
            }
        }
    }

    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        let mut out = SssSurfacePoint::nan();
        if let Some(f) = self.closest_point {
            // SAFETY: `f` is a function of this signature (the walk entry point's
            // contract); `out` is a live local it may write.
            unsafe { f(self.user, point.into(), &mut out) };
        }
        if out.is_valid() {
            return out.into();
        }
        fault(self.faults);
        SurfacePoint {
            point,
            normal: Vec3::Z,
            distance: 0.0,
        }
    }
}

impl Surface for AnySurface<'_> {
    #[inline]
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        match self {
            Self::HalfSpace => HalfSpace.intersect(origin, direction, t_max),
            Self::Slab(s) => s.intersect(origin, direction, t_max),
            Self::Wedge(w) => w.intersect(origin, direction, t_max),
            Self::Callbacks(c) => c.intersect(origin, direction, t_max),
        }
    }

    #[inline]
    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        match self {
            Self::HalfSpace => HalfSpace.ball_is_free(point, radius),
            Self::Slab(s) => s.ball_is_free(point, radius),
            Self::Wedge(w) => w.ball_is_free(point, radius),
            Self::Callbacks(c) => c.ball_is_free(point, radius),
        }
    }

    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        match self {
            Self::HalfSpace => HalfSpace.closest_point(point),
            Self::Slab(s) => s.closest_point(point),
            Self::Wedge(w) => w.closest_point(point),
            Self::Callbacks(c) => c.closest_point(point),
        }
    }
}
