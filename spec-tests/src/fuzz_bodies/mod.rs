//! The bodies of the fuzz targets: one `pub fn(&[u8])` per public kernel entry point.
//!
//! `fuzz/fuzz_targets/<name>.rs` calls [`<name>`](self) under libFuzzer (nightly), and
//! `tests/fuzz_replay.rs` calls the same function on stable over every file in
//! `fuzz/regressions/<name>/` and a few thousand deterministic pseudo-random byte
//! strings, so every crash the fuzzer finds becomes an ordinary regression test.
//!
//! Each body decodes its input with [`arbitrary::Unstructured`] and asserts (panics on
//! failure, which libFuzzer reports as a crash):
//! * no panic inside the kernel;
//! * no NaN or infinity in any output, and every output within its documented range;
//! * the function's exactness properties where its inputs are in the documented domain
//!   (sampling round trips, reciprocity, additivity), with tolerances that follow from
//!   the documented accuracy;
//! * for the walks: the event bounds, the energy ledger, and that every event and exit
//!   lies in (or on) the medium.
//!
//! Raw garbage goes only where the kernel documents totality for any bit pattern
//! (`Medium::new`, the phase function, Fresnel, the f64 dipole functions); elsewhere the
//! inputs are bounded — finite, in realistic ranges, with the edge values (α = 1, σa = 0,
//! g = 0, η = 1, ...) drawn often — so that the fuzzer hunts logic bugs rather than
//! rediscovering that f32 overflows. Walks are bounded to at most [`MAX_EVENTS`] events so
//! that one execution stays fast.
//!
//! The inputs here implement `Arbitrary` themselves (bounded, see above); the kernel's own
//! `arbitrary` feature only covers its configuration enums.
//!
//! | file | bodies (and their inputs) |
//! |---|---|
//! | `mod.rs` | [`TARGETS`], [`KNOWN_BUGS`], [`BoundedMedium`], the shared inputs and checks |
//! | `medium.rs` | [`medium_new`] |
//! | `phase.rs` | [`hg`] |
//! | `fresnel.rs` | [`fresnel`], with [`reciprocity_tolerance`] |
//! | `flight.rs` | [`flight`] |
//! | `lambert_w.rs` | [`lambert_w`] |
//! | `dipole.rs` | [`dipole_eval`], [`dipole_ring`], [`dipole_sampler`], on a [`DipoleInput`] |
//! | `hybrid.rs` | [`rda_target`] |
//! | `walk.rs` | [`photon_walk_target`], [`eye_walk_target`], on a [`WalkInput`] |
//!
//! A body has its target's name, except that the `rda`, `photon_walk` and `eye_walk`
//! targets' bodies end in `_target` (the kernel functions they call have the plain names).
//! Every public item is re-exported here, so its path is `fuzz_bodies::NAME` whichever
//! file holds it.

use arbitrary::{Arbitrary, Result, Unstructured};
use sss_kernel::{DiffuseFresnel, Medium, Vec3};

mod dipole;
mod flight;
mod fresnel;
mod hybrid;
mod lambert_w;
mod medium;
mod phase;
mod walk;

pub use dipole::{dipole_eval, dipole_ring, dipole_sampler, mfp_scale, radius, DipoleInput};
pub use flight::flight;
pub use fresnel::{fresnel, reciprocity_tolerance};
pub use hybrid::rda_target;
pub use lambert_w::lambert_w;
pub use medium::medium_new;
pub use phase::hg;
pub use walk::{eye_walk_target, photon_walk_target, Shape, WalkInput};

/// The most events (and reflections) a fuzzed walk may make.
pub const MAX_EVENTS: u32 = 2000;

/// Kernel bugs that the fuzzer found and that are not fixed yet. The bodies skip exactly
/// these properties (through [`known_bug`]) so that the fuzzer keeps hunting others;
/// `tests/fuzz_replay.rs` has an `#[ignore]`d test per bug that asserts the property on
/// its reproducer. When a bug is fixed: remove it here and un-ignore its test.
pub const KNOWN_BUGS: &[(&str, &str)] = &[];

/// Asserts `ok` unless `bug` is in [`KNOWN_BUGS`].
///
/// # Panics
/// If `ok` is false and the bug is not a known one.
pub fn known_bug(bug: &str, ok: bool, message: impl FnOnce() -> String) {
    if !ok && !KNOWN_BUGS.iter().any(|(id, _)| *id == bug) {
        panic!("{bug}: {}", message());
    }
}

/// A fuzz body: decodes its input and panics if a property fails.
pub type Body = fn(&[u8]);

/// Every target: its name (the file under `fuzz/fuzz_targets/`) and its body.
pub const TARGETS: &[(&str, Body)] = &[
    ("medium_new", medium_new),
    ("hg", hg),
    ("fresnel", fresnel),
    ("flight", flight),
    ("lambert_w", lambert_w),
    ("dipole_eval", dipole_eval),
    ("dipole_ring", dipole_ring),
    ("dipole_sampler", dipole_sampler),
    ("rda", rda_target),
    ("photon_walk", photon_walk_target),
    ("eye_walk", eye_walk_target),
];

// ---------------------------------------------------------------------------------------
// Bounded inputs.

/// A uniform f32 in [0, 1) from 24 bits, as the kernel's generator makes them.
fn unit(u: &mut Unstructured) -> Result<f32> {
    Ok((u32::arbitrary(u)? >> 8) as f32 / 16_777_216.0)
}

/// A value in [lo, hi].
fn in_range(u: &mut Unstructured, lo: f32, hi: f32) -> Result<f32> {
    Ok((lo + (hi - lo) * unit(u)?).clamp(lo, hi))
}

/// 10^e for e uniform in [lo, hi].
fn log_range(u: &mut Unstructured, lo: f32, hi: f32) -> Result<f32> {
    Ok(10f32.powf(in_range(u, lo, hi)?))
}

/// One of `specials` with probability 1/2, else `other`.
fn special_or(
    u: &mut Unstructured,
    specials: &[f32],
    other: impl FnOnce(&mut Unstructured) -> Result<f32>,
) -> Result<f32> {
    let pick = u8::arbitrary(u)?;
    if usize::from(pick) < 2 * specials.len() && pick & 1 == 0 {
        Ok(specials[usize::from(pick / 2)])
    } else {
        other(u)
    }
}

/// A raw f32 from 4 bytes: any bit pattern, NaN and infinities included.
fn raw_f32(u: &mut Unstructured) -> Result<f32> {
    Ok(f32::from_bits(u32::arbitrary(u)?))
}

/// A raw f64 from 8 bytes.
fn raw_f64(u: &mut Unstructured) -> Result<f64> {
    Ok(f64::from_bits(u64::arbitrary(u)?))
}

/// A unit vector from two uniform angles (uniform on the sphere).
fn unit_vector(u: &mut Unstructured) -> Result<Vec3> {
    let z = in_range(u, -1.0, 1.0)?;
    let phi = std::f32::consts::TAU * unit(u)?;
    let s = (1.0 - z * z).max(0.0).sqrt();
    Ok(Vec3::new(s * phi.cos(), s * phi.sin(), z))
}

/// A valid medium in realistic ranges, edges drawn often: σt ∈ [1e-3, 1e3] (often 1),
/// albedo α ∈ [0, 1] (often 0, 1, 0.99, ...), g ∈ [−0.999, 0.999] (often 0), η ∈ [0.5, 3]
/// (often 1, 1.3), F_dr fit or exact, core depth factor ∈ [0.1, 4] (often 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundedMedium {
    /// σa.
    pub sigma_a: f32,
    /// σs.
    pub sigma_s: f32,
    /// g.
    pub g: f32,
    /// η.
    pub eta: f32,
    /// F_dr by the exact integral instead of the fit.
    pub exact_f_dr: bool,
    /// k, the core depth in units of ℓ'.
    pub core_depth_factor: f32,
}

impl<'a> Arbitrary<'a> for BoundedMedium {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        let sigma_t = special_or(u, &[1.0, 1.0, 10.0], |u| log_range(u, -3.0, 3.0))?;
        let albedo = special_or(u, &[0.0, 1.0, 0.99, 0.999, 0.5, 1.0 - 1e-6], unit)?;
        let g = special_or(u, &[0.0, 0.9, 0.5, -0.5, 0.99], |u| {
            in_range(u, -0.999, 0.999)
        })?;
        let eta = special_or(u, &[1.0, 1.3, 1.5, 0.8], |u| in_range(u, 0.5, 3.0))?;
        let exact_f_dr = bool::arbitrary(u)?;
        let core_depth_factor = special_or(u, &[1.0, 1.0], |u| in_range(u, 0.1, 4.0))?;
        Ok(Self {
            sigma_a: sigma_t * (1.0 - albedo),
            sigma_s: sigma_t * albedo,
            g,
            eta,
            exact_f_dr,
            core_depth_factor,
        })
    }
}

impl BoundedMedium {
    /// The kernel medium; every bounded medium is valid.
    ///
    /// # Panics
    /// If `Medium::new` rejects it (a bug: the parameters are in the documented domain).
    #[must_use]
    pub fn medium(&self) -> Medium {
        let m = Medium::new(self.sigma_a, self.sigma_s, self.g, self.eta)
            .unwrap_or_else(|e| panic!("valid medium {self:?} rejected: {e}"));
        let m = if self.exact_f_dr {
            m.with_diffuse_fresnel(DiffuseFresnel::Exact)
                .expect("valid medium")
        } else {
            m
        };
        m.with_core_depth_factor(self.core_depth_factor)
            .expect("k in [0.1, 4]")
    }
}

fn finite_nonneg(what: &str, x: f64) {
    assert!(
        x.is_finite() && x >= 0.0,
        "{what} = {x}: expected finite and >= 0"
    );
}

fn in_unit(what: &str, x: f64) {
    assert!((0.0..=1.0).contains(&x), "{what} = {x}: expected in [0, 1]");
}

fn unit_within(what: &str, v: Vec3, tol: f64) {
    let n = (f64::from(v.x).powi(2) + f64::from(v.y).powi(2) + f64::from(v.z).powi(2)).sqrt();
    assert!(
        (n - 1.0).abs() <= tol,
        "{what} = {v:?}: |v| = {n}, expected 1 within {tol:e}"
    );
}
