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

use arbitrary::{Arbitrary, Result, Unstructured};
use sss_kernel::dipole::{
    sample_source_radius, source_ccdf, source_cdf, source_radius_pdf, source_ring, source_term,
    source_total, Dipole, DipolePair,
};
use sss_kernel::flight::{free_flight_pdf, invert_free_flight, sample_free_flight, transmittance};
use sss_kernel::frame::{unit_or_z, Frame};
use sss_kernel::fresnel::{
    boundary_mismatch, diffuse_reflectance_exact, diffuse_reflectance_fit, fresnel_dielectric,
    fresnel_reflectance, reflect, refract, F_DR_MAX,
};
use sss_kernel::geometry::{HalfSpace, Plane, Slab, Surface, SurfacePoint, Wedge};
use sss_kernel::hybrid::{isotropic_weight, rda, IsotropicSource, SourcePlacement};
use sss_kernel::lambert_w::{lambert_w0, wright_omega};
use sss_kernel::phase::{
    hg_eval, hg_eval_from_ends, hg_eval_one_minus_cos, hg_pdf, invert_hg_cos, invert_hg_from_ends,
    sample_hg, sample_hg_cos, G_LIMIT, XI_MAX,
};
use sss_kernel::rng::stream;
use sss_kernel::walk::{
    eye_walk, photon_walk, refract_in, Absorption, Connection, Irradiance, LightSample, Method,
    Outcome, PathStart, PlanarHandoff, Tally, WalkConfig, WalkSummary,
};
use sss_kernel::{DiffuseFresnel, Medium, MediumError, MediumParameter, Rng, Vec3};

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

// ---------------------------------------------------------------------------------------
// medium_new: raw garbage into the validating constructor.

/// `Medium::new` and the `with_` builders on raw bit patterns: never a panic; an `Err`
/// names the first invalid parameter with its value; an `Ok` medium has finite derived
/// quantities in their documented ranges, and so does its dipole.
pub fn medium_new(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let (Ok(a), Ok(s), Ok(g), Ok(eta), Ok(k), Ok(exact)) = (
        raw_f32(&mut u),
        raw_f32(&mut u),
        raw_f32(&mut u),
        raw_f32(&mut u),
        raw_f32(&mut u),
        bool::arbitrary(&mut u),
    ) else {
        return;
    };
    let result = Medium::new(a, s, g, eta);
    let _ = result.map_err(|e| e.to_string());
    // What the contract says the verdict is.
    let ok_a = a.is_finite() && a >= 0.0;
    let ok_s = s.is_finite() && s >= 0.0;
    let ok_g = g.is_finite() && g > -1.0 && g < 1.0;
    let ok_eta = eta.is_finite() && eta > 0.0;
    let expected_invalid = [
        (ok_a, MediumParameter::SigmaA, a),
        (ok_s, MediumParameter::SigmaS, s),
        (ok_g, MediumParameter::G, g),
        (ok_eta, MediumParameter::Eta, eta),
    ]
    .into_iter()
    .find(|(ok, _, _)| !ok);
    let medium = match (result, expected_invalid) {
        (Err(MediumError::Invalid { parameter, value }), Some((_, p, v))) => {
            assert_eq!(parameter, p, "({a}, {s}, {g}, {eta})");
            assert!(
                value.to_bits() == v.to_bits() || (value.is_nan() && v.is_nan()),
                "{parameter:?}: value {value} for input {v}"
            );
            return;
        }
        (Err(MediumError::ZeroExtinction), None) => {
            assert!(a == 0.0 && s == 0.0, "ZeroExtinction for ({a}, {s})");
            return;
        }
        (Err(MediumError::Overflow), None) => return,
        (Ok(m), None) => m,
        (other, expected) => {
            panic!("Medium::new({a:e}, {s:e}, {g:e}, {eta:e}) = {other:?}, expected {expected:?}")
        }
    };
    check_medium(&medium);
    let medium = if exact {
        let m = medium
            .with_diffuse_fresnel(DiffuseFresnel::Exact)
            .expect("a valid medium with exact F_dr");
        check_medium(&m);
        m
    } else {
        medium
    };
    // Accepted iff k is finite and > 0 and the core depth k·ℓ' is a finite, normal f32.
    let depth = k * medium.transport_mfp();
    let valid = k.is_finite() && k > 0.0 && depth.is_finite() && depth >= f32::MIN_POSITIVE;
    match medium.with_core_depth_factor(k) {
        Ok(m) => {
            assert!(valid, "core depth factor {k} accepted (depth {depth:e})");
            check_medium(&m);
            let depth = m.core_depth();
            assert!(depth.is_finite() && depth > 0.0, "core depth {depth}");
        }
        Err(MediumError::Invalid { parameter, .. }) => {
            assert_eq!(parameter, MediumParameter::CoreDepthFactor);
            assert!(!valid, "core depth factor {k} rejected (depth {depth:e})");
        }
        Err(e) => panic!("with_core_depth_factor({k}): {e:?}"),
    }
}

/// The documented ranges of a valid medium's derived quantities.
fn check_medium(m: &Medium) {
    let (sa, ss) = (f64::from(m.sigma_a()), f64::from(m.sigma_s()));
    finite_nonneg("sigma_a", sa);
    finite_nonneg("sigma_s", ss);
    assert!(m.sigma_t() > 0.0 && m.sigma_t().is_finite(), "{m:?}");
    in_unit("albedo", f64::from(m.albedo()));
    in_unit("reduced albedo", f64::from(m.reduced_albedo()));
    let (rs, rt) = (m.reduced_sigma_s(), m.reduced_sigma_t());
    assert!(rs >= 0.0 && rt > 0.0, "{m:?}");
    assert!(
        rs.is_finite() && rt.is_finite(),
        "sigma_s' = {rs:e}, sigma_t' = {rt:e} for {m:?}"
    );
    for (what, x) in [
        ("transport mfp", m.transport_mfp()),
        ("mean free path", m.mean_free_path()),
        ("diffusion coefficient", m.diffusion_coefficient()),
    ] {
        // ℓ and D are computed from the f32 σt and ℓ'; they may round to 0 only if those
        // are near the f32 limits, which Medium::new rejects as Overflow.
        assert!(x.is_finite() && x > 0.0, "{what} = {x}: {m:?}");
    }
    finite_nonneg("sigma_tr", f64::from(m.sigma_tr()));
    let f_dr = m.diffuse_fresnel_reflectance();
    assert!((0.0..=F_DR_MAX).contains(&f_dr), "F_dr = {f_dr}");
    let a = m.boundary_a();
    assert!(a.is_finite() && (1.0..2000.0).contains(&a), "A = {a}");
    let dipole = Dipole::new(m);
    for r in [0.0, m.transport_mfp(), 10.0 * m.transport_mfp(), f32::MAX] {
        finite_nonneg("R_d", f64::from(dipole.rd(r)));
    }
    let total = dipole.rd_total();
    in_unit("R_d total", total);
    finite_nonneg("4AD", dipole.four_a_d());
}

// ---------------------------------------------------------------------------------------
// hg: the phase function on raw inputs (documented total), exactness where in domain.

/// The Henyey-Greenstein functions on raw f32s: always finite and in range; for g and ξ
/// in the domain, the sampler inverts exactly (round trip), its pdf is its evaluation,
/// and the direction is unit with the sampled cosine.
pub fn hg(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok((g, cos, xi1, xi2, v)) = (|| -> Result<_> {
        Ok((
            raw_f32(&mut u)?,
            raw_f32(&mut u)?,
            raw_f32(&mut u)?,
            raw_f32(&mut u)?,
            Vec3::new(raw_f32(&mut u)?, raw_f32(&mut u)?, raw_f32(&mut u)?),
        ))
    })() else {
        return;
    };
    check_hg(g, cos, xi1, xi2, v);
    // The same in the domain, so that the exactness checks always run.
    let g_in = if g.is_finite() {
        g.clamp(-G_LIMIT, G_LIMIT)
    } else {
        0.0
    };
    let xi = |x: f32| {
        if x.is_finite() {
            x.abs().fract().min(XI_MAX)
        } else {
            0.5
        }
    };
    check_hg(g_in, cos, xi(xi1), xi(xi2), v);
}

fn check_hg(g: f32, cos: f32, xi1: f32, xi2: f32, incoming: Vec3) {
    for (what, p) in [
        ("hg_eval", hg_eval(g, cos)),
        ("hg_eval_one_minus_cos", hg_eval_one_minus_cos(g, cos)),
        ("hg_eval_from_ends", hg_eval_from_ends(g, cos, xi1)),
    ] {
        assert!(p.is_finite() && p > 0.0, "{what}({g}, {cos}) = {p}");
    }
    in_unit("invert_hg_cos", f64::from(invert_hg_cos(g, cos)));
    in_unit(
        "invert_hg_from_ends",
        f64::from(invert_hg_from_ends(g, cos, xi1)),
    );

    let s = sample_hg_cos(g, xi1);
    assert!((-1.0..=1.0).contains(&s.cos_theta), "{s:?}");
    assert!((0.0..=2.0).contains(&s.one_minus_cos), "{s:?}");
    assert!((0.0..=2.0).contains(&s.one_plus_cos), "{s:?}");
    assert!(
        s.sin2_theta >= 0.0 && s.sin2_theta <= 1.0 + 1e-6,
        "sin2 {s:?}"
    );
    // a + b = 2 up to a few ulps; cos from the smaller end.
    assert!(
        (f64::from(s.one_minus_cos) + f64::from(s.one_plus_cos) - 2.0).abs() <= 2e-6,
        "ends of g={g} xi={xi1}: {s:?}"
    );
    let in_domain = g.abs() <= G_LIMIT && (0.0..=XI_MAX).contains(&xi1);
    if in_domain {
        // The sampler is the exact inverse of the CDF: the round trip through the ends.
        let back = invert_hg_from_ends(g, s.one_minus_cos, s.one_plus_cos);
        assert!(
            (f64::from(back) - f64::from(xi1)).abs() <= 2e-6,
            "round trip g={g:e} xi={xi1:e}: {back:e} ({s:?})"
        );
    }

    let sample = sample_hg(g, incoming, xi1, xi2);
    unit_within("sample_hg direction", sample.direction, 1e-6);
    assert!(sample.pdf.is_finite() && sample.pdf > 0.0, "{sample:?}");
    assert_eq!(sample.cos_theta.to_bits(), s.cos_theta.to_bits());
    assert_eq!(
        sample.pdf.to_bits(),
        hg_eval_from_ends(g, s.one_minus_cos, s.one_plus_cos).to_bits(),
        "pdf is the evaluation at the sampled ends"
    );
    let w = unit_or_z(incoming);
    unit_within("unit_or_z", w, 1e-6);
    let cos_back = f64::from(sample.direction.dot(w));
    assert!(
        (cos_back - f64::from(s.cos_theta)).abs() <= 2e-6,
        "direction·incoming = {cos_back}, sampled cos = {}",
        s.cos_theta
    );
    let p = hg_pdf(g, incoming, sample.direction);
    assert!(p.is_finite() && p > 0.0, "hg_pdf = {p}");

    let frame = Frame::from_direction_or_z(incoming);
    for (what, x) in [
        ("t·b", frame.tangent.dot(frame.bitangent)),
        ("t·n", frame.tangent.dot(frame.normal)),
        ("b·n", frame.bitangent.dot(frame.normal)),
    ] {
        assert!(x.abs() <= 1e-6, "frame {what} = {x}: {frame:?}");
    }
    unit_within("frame tangent", frame.tangent, 1e-6);
    unit_within("frame bitangent", frame.bitangent, 1e-6);
}

// ---------------------------------------------------------------------------------------
// fresnel

/// Fresnel on raw (η, cos_i): F_r and cos_t in [0, 1], never NaN; for η in [0.2, 5] and
/// cos_i in [1e-3, 1], reciprocity F_r(η, cos_i) = F_r(1/η, cos_t) within the slope of
/// F_r over the rounding of cos_t; refraction and reflection keep unit length; the
/// diffuse reflectances and A stay in range.
pub fn fresnel(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok((eta, cos_i, d)) =
        (|| -> Result<_> { Ok((raw_f32(&mut u)?, raw_f32(&mut u)?, unit_vector(&mut u)?)) })()
    else {
        return;
    };
    let terms = fresnel_dielectric(eta, cos_i);
    in_unit("F_r", f64::from(terms.reflectance));
    in_unit("cos_t", f64::from(terms.cos_t));
    let f_dr_fit = diffuse_reflectance_fit(eta);
    let f_dr_exact = diffuse_reflectance_exact(eta);
    for f in [f_dr_fit, f_dr_exact] {
        assert!((0.0..=F_DR_MAX).contains(&f), "F_dr({eta}) = {f}");
        let a = boundary_mismatch(f);
        assert!(a.is_finite() && a >= 1.0, "A = {a}");
    }
    let a = boundary_mismatch(eta);
    assert!(
        a.is_finite() && (1.0..2000.0).contains(&a),
        "A({eta}) = {a}"
    );

    // In the domain.
    let eta = if eta.is_finite() {
        eta.abs().clamp(0.2, 5.0)
    } else {
        1.3
    };
    let cos_i = if cos_i.is_finite() {
        cos_i.abs().fract().max(1e-3)
    } else {
        0.5
    };
    let terms = fresnel_dielectric(eta, cos_i);
    if terms.cos_t > 0.0 {
        let back = fresnel_dielectric(1.0 / eta, terms.cos_t);
        let tolerance = reciprocity_tolerance(eta, cos_i, terms.cos_t);
        assert!(
            (terms.reflectance - back.reflectance).abs() <= tolerance,
            "reciprocity eta={eta} cos_i={cos_i}: {} vs {} (tolerance {tolerance:e})",
            terms.reflectance,
            back.reflectance
        );
    }
    // Directions: a unit d against the unit normal +z.
    let n = Vec3::Z;
    unit_within("reflect", reflect(d, n), 1e-6);
    if let Some(t) = refract(d, n, eta) {
        unit_within("refract", t, 2e-6);
        // Through the boundary: t is on the other side of it than d came from.
        assert!(t.dot(n) * d.dot(n) >= 0.0, "refract {d:?} -> {t:?}");
    }
    if d.z < 0.0 {
        let r = refract_in(d, n, eta);
        in_unit("F_t", f64::from(r.transmittance));
        in_unit("F_r", f64::from(r.specular));
        assert!((r.transmittance + r.specular - 1.0).abs() <= 1e-6, "{r:?}");
        unit_within("refract_in", r.direction, 2e-6);
        assert!(r.direction.z <= 0.0, "refract_in points out: {r:?}");
    }
    // E1's pencil beam is refract_in of −z at the origin of the half-space, bit for bit
    // (bits, so that a NaN η compares too).
    let (start, specular) = PathStart::pencil_beam(eta);
    let normal = refract_in(Vec3::NEG_Z, n, eta);
    let bits = |d: Vec3, w: f32, f: f32| [d.x, d.y, d.z, w, f].map(f32::to_bits);
    assert_eq!(
        bits(start.direction, start.weight, specular),
        bits(normal.direction, normal.transmittance, normal.specular),
        "pencil_beam({eta:e})"
    );
    assert_eq!((start.entry.point, start.entry.normal), (Vec3::ZERO, n));
}

/// How far F_r(η, cos_i) and F_r(1/η, cos_t) may differ in f32: reciprocity is exact,
/// but 1/η and cos_t are rounded to f32 before the return trip, so the budget is the
/// change of F_r over one ulp of each input on both trips, plus 1e-6. (Near the critical
/// angle F_r has a square-root singularity, and one ulp of 1/η moves the critical cosine
/// by a fraction of the distance to it: the budget grows there, as it must.)
#[must_use]
pub fn reciprocity_tolerance(eta: f32, cos_i: f32, cos_t: f32) -> f32 {
    let ulps = |x: f32| {
        (
            f32::from_bits(x.to_bits() + 1),
            f32::from_bits(x.to_bits().saturating_sub(1)),
        )
    };
    let spread = |e: f32, c: f32| {
        let ((e_up, e_down), (c_up, c_down)) = (ulps(e), ulps(c));
        let f = [
            fresnel_reflectance(e_up, c),
            fresnel_reflectance(e_down, c),
            fresnel_reflectance(e, c_up.min(1.0)),
            fresnel_reflectance(e, c_down),
        ];
        let f0 = fresnel_reflectance(e, c);
        f.iter().map(|x| (x - f0).abs()).fold(0.0, f32::max)
    };
    2.0 * (spread(eta, cos_i) + spread(1.0 / eta, cos_t)) + 1e-6
}

// ---------------------------------------------------------------------------------------
// flight and lambert_w

/// Free flight: for σt in the range of valid media and raw ξ, t is finite and ≥ 0 (at
/// most 24 ln 2/σt); transmittance in [0, 1]; the pdf finite and ≥ 0; the CDF in [0, 1]
/// and the inverse of the sampler.
pub fn flight(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok((sigma_t, xi, t)) = (|| -> Result<_> {
        Ok((
            log_range(&mut u, -30.0, 30.0)?,
            raw_f32(&mut u)?,
            raw_f32(&mut u)?,
        ))
    })() else {
        return;
    };
    let d = sample_free_flight(sigma_t, xi);
    finite_nonneg("t", f64::from(d));
    assert!(
        f64::from(d) <= 16.7 / f64::from(sigma_t) || d == f32::MAX,
        "t = {d} for sigma_t = {sigma_t}"
    );
    in_unit("T", f64::from(transmittance(sigma_t, t)));
    finite_nonneg("pdf", f64::from(free_flight_pdf(sigma_t, t)));
    in_unit("CDF", f64::from(invert_free_flight(sigma_t, t)));
    if (0.0..1.0).contains(&xi) && d < f32::MAX {
        let back = invert_free_flight(sigma_t, d);
        assert!(
            (f64::from(back) - f64::from(xi)).abs() <= 4e-7 * (1.0 + 16.0 * f64::from(xi)),
            "round trip sigma_t={sigma_t:e} xi={xi:e}: t={d:e}, back {back:e}"
        );
    }
}

/// Wright ω and Lambert W₀ on raw f64: ω(c) ≥ 0 and finite for finite c, NaN only for NaN,
/// and ω + ln ω = c to a few ulps where ω is normal; W₀(x) w e^w = x for x ≥ 0.
pub fn lambert_w(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let (Ok(c), Ok(x)) = (raw_f64(&mut u), raw_f64(&mut u)) else {
        return;
    };
    let w = wright_omega(c);
    if c.is_nan() {
        assert!(w.is_nan());
    } else {
        assert!(w >= 0.0, "omega({c}) = {w}");
        assert!(w.is_finite() || c == f64::INFINITY, "omega({c}) = {w}");
        if (-700.0..1e300).contains(&c) {
            let residual = w + w.ln() - c;
            assert!(
                residual.abs() <= 1e-14 * c.abs().max(1.0) + 4.0 * f64::EPSILON * w.ln().abs(),
                "omega({c:e}) = {w:e}: residual {residual:e}"
            );
        }
    }
    let w0 = lambert_w0(x);
    if x >= 0.0 {
        assert!(w0 >= 0.0, "W0({x}) = {w0}");
        if x.is_finite() && x > 1e-300 {
            // w e^w = x, i.e. ln w + w = ln x.
            let residual = w0.ln() + w0 - x.ln();
            assert!(
                residual.abs() <= 1e-14 * x.ln().abs().max(1.0),
                "W0({x:e}) = {w0:e}: residual {residual:e}"
            );
        }
    } else {
        assert!(w0.is_nan(), "W0({x}) = {w0}");
    }
}

// ---------------------------------------------------------------------------------------
// dipole

/// The input of the dipole targets: a bounded medium, three radii codes and five raw
/// f64 bit patterns.
#[derive(Arbitrary, Debug)]
pub struct DipoleInput {
    /// The medium.
    pub medium: BoundedMedium,
    /// Radii, through [`radius`] (or depths, through [`mfp_scale`]).
    pub radii: [u32; 3],
    /// Raw f64 bit patterns for the free functions.
    pub raw: [u64; 5],
}

/// A radius in [0, 1000 ℓ'] from 32 bits, often 0 and often small.
#[must_use]
pub fn radius(bits: u32, mfp: f32) -> f32 {
    match bits % 8 {
        0 => 0.0,
        1 => mfp * ((bits >> 3) as f32 / 536_870_912.0) * 1e-3,
        _ => mfp * 1000.0 * ((bits >> 3) as f32 / 536_870_912.0).powi(3),
    }
}

/// Dipole evaluation: R_d finite, ≥ 0 and non-increasing in r; α'·pair.total() is the
/// closed-form total; the f64 functions total on raw garbage (finite, ≥ 0, the CDF and
/// CCDF in [0, 1] adding to 1).
pub fn dipole_eval(data: &[u8]) {
    let Ok(input) = DipoleInput::arbitrary(&mut Unstructured::new(data)) else {
        return;
    };
    let m = input.medium.medium();
    let dipole = Dipole::new(&m);
    let mfp = m.transport_mfp();
    let mut r = input.radii.map(|b| radius(b, mfp));
    r.sort_by(f32::total_cmp);
    let values = r.map(|r| dipole.rd(r));
    for v in values {
        finite_nonneg("R_d", f64::from(v));
    }
    assert!(
        values[0] >= values[1] && values[1] >= values[2],
        "R_d not non-increasing: R_d({r:?}) = {values:?} for {m:?}"
    );
    let total = dipole.rd_total();
    let from_pair = dipole.reduced_albedo() * dipole.pair().total();
    assert!(
        (total - from_pair).abs() <= 2e-6 * total + 1e-300,
        "rd_total {total:e} vs alpha' pair total {from_pair:e}"
    );
    // Raw f64 garbage into the free functions and a pair.
    let [s, z, z_v, r0, r1] = input.raw.map(f64::from_bits);
    for (what, x) in [
        ("source_term", source_term(s, z, r0)),
        ("source_total", source_total(s, z)),
        ("source_radius_pdf", source_radius_pdf(s, z, r0)),
    ] {
        finite_nonneg(what, x);
    }
    in_unit("source_cdf", source_cdf(s, z, r0));
    in_unit("source_ccdf", source_ccdf(s, z, r0));
    let pair = DipolePair::new(s, z, z_v);
    for (what, x) in [
        ("eval", pair.eval(r0)),
        ("total", pair.total()),
        ("area_pdf", pair.area_pdf(r0)),
        ("radius_pdf", pair.radius_pdf(r1)),
        ("p_real", pair.p_real()),
        ("p_virtual", pair.p_virtual()),
    ] {
        finite_nonneg(what, x);
    }
    let (cdf, ccdf) = (pair.cdf(r0), pair.ccdf(r0));
    for (what, x) in [("cdf", cdf), ("ccdf", ccdf)] {
        assert!(
            (0.0..=1.0 + 4.0 * f64::EPSILON).contains(&x),
            "{what} = {x}"
        );
        assert!(x <= 1.0, "{}", { format!("{what} = {x:e} for {pair:?}") });
    }
    // CDF + CCDF = 1 where the lengths keep their precision: 0 or in [1e-150, 1e150]
    // (subnormal lengths have only a few significant bits).
    let normal = |x: f64| x == 0.0 || (1e-150..=1e150).contains(&x.abs());
    if [s, z, z_v, r0].into_iter().all(normal) {
        assert!((cdf + ccdf - 1.0).abs() <= 1e-12, "cdf {cdf} + ccdf {ccdf}");
    }
    assert!((pair.p_real() + pair.p_virtual() - 1.0).abs() <= 1e-15);
}

/// Ring integrals: ≥ 0 for r_a ≤ r_b, oriented (negated) when swapped, additive
/// (ring(a, b) + ring(b, c) = ring(a, c)), ring(0, ∞) = the total; finite on raw f64.
pub fn dipole_ring(data: &[u8]) {
    let Ok(input) = DipoleInput::arbitrary(&mut Unstructured::new(data)) else {
        return;
    };
    let m = input.medium.medium();
    let dipole = Dipole::new(&m);
    let mfp = m.transport_mfp();
    let mut r = input.radii.map(|b| radius(b, mfp));
    r.sort_by(f32::total_cmp);
    let [a, b, c] = r;
    let (ab, bc, ac) = (
        dipole.rd_ring(a, b),
        dipole.rd_ring(b, c),
        dipole.rd_ring(a, c),
    );
    for x in [ab, bc, ac] {
        finite_nonneg("ring", x);
    }
    assert!(
        (ab + bc - ac).abs() <= 1e-12 * ac + 1e-300,
        "rings not additive: [{a}, {b}) {ab:e} + [{b}, {c}) {bc:e} vs [{a}, {c}) {ac:e}"
    );
    assert_eq!(dipole.rd_ring(b, a), -ab, "oriented ring");
    let whole = dipole.rd_ring(0.0, f32::INFINITY);
    let total = dipole.reduced_albedo() * dipole.pair().total();
    assert!(
        (whole - total).abs() <= 1e-14 * total + 1e-300,
        "ring(0, inf) {whole:e} vs total {total:e}"
    );
    assert!(
        ac <= whole * (1.0 + 1e-12) + 1e-300,
        "ring {ac:e} above total {whole:e}"
    );
    let [s, z, _, r0, r1] = input.raw.map(f64::from_bits);
    let ring = source_ring(s, z, r0, r1);
    assert!(
        ring.is_finite() && ring.abs() <= 0.5 + 1e-15,
        "source_ring = {ring}"
    );
}

/// The radial sampler: finite radius and densities on raw ξ; where in the domain, the
/// sampled radius inverts to its ξ and R_d(r)/area_pdf(r) is the total (exact sampling);
/// the f64 inverse CDF of one term round-trips through the CCDF.
pub fn dipole_sampler(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok((input, xi_term, xi_radius)) = (|| -> Result<_> {
        Ok((
            DipoleInput::arbitrary(&mut u)?,
            raw_f32(&mut u)?,
            raw_f32(&mut u)?,
        ))
    })() else {
        return;
    };
    let m = input.medium.medium();
    let dipole = Dipole::new(&m);
    let s = dipole.sample_radius(xi_term, xi_radius);
    finite_nonneg("radius", f64::from(s.radius));
    // The densities-free sampler is the same radius, bit for bit.
    assert_eq!(
        dipole.sample_radius_only(xi_term, xi_radius).to_bits(),
        s.radius.to_bits(),
        "sample_radius_only({xi_term:e}, {xi_radius:e})"
    );
    finite_nonneg("pdf", f64::from(s.pdf));
    finite_nonneg("area_pdf", f64::from(s.area_pdf));
    if (0.0..1.0).contains(&xi_radius) && m.reduced_albedo() > 0.0 {
        let pair = dipole.pair();
        let back = pair.invert_radius(f64::from(s.radius), s.term);
        // The f32 rounding of the radius moves the term's CDF by its pdf times ½ ulp.
        let term_pdf = source_radius_pdf(pair.sigma_tr(), pair.depth(s.term), f64::from(s.radius));
        let slack = term_pdf * f64::from(s.radius) * 1.2e-7;
        assert!(
            (back - f64::from(xi_radius)).abs() <= 1e-6 + slack,
            "radius round trip xi={xi_radius:e}: r={:e}, back {back:e}",
            s.radius
        );
        let rd = f64::from(dipole.rd(s.radius));
        if rd > 1e-30 && s.area_pdf > 0.0 {
            let ratio = rd / f64::from(s.area_pdf);
            let total = dipole.reduced_albedo() * dipole.pair().total();
            assert!(
                (ratio - total).abs() <= 1e-5 * total,
                "R_d/area_pdf = {ratio:e}, total {total:e} at r = {:e}",
                s.radius
            );
        }
    }
    // One term at f64: raw garbage, and the round trip in the domain.
    let [sigma_tr, z, u_raw, _, _] = input.raw.map(f64::from_bits);
    let r = sample_source_radius(sigma_tr, z, u_raw);
    finite_nonneg("sample_source_radius", r);
    let sigma_tr = f64::from(m.sigma_tr());
    let z = f64::from(mfp_scale(input.radii[0], m.transport_mfp()));
    let uu = (input.raw[2] >> 11) as f64 / 9_007_199_254_740_992.0; // [0, 1)
    let uu = 1.0 - uu; // (0, 1]
    let r = sample_source_radius(sigma_tr, z, uu);
    finite_nonneg("sample_source_radius", r);
    if r > 0.0 && r < 1e300 {
        let back = source_ccdf(sigma_tr, z, r);
        assert!(
            (back - uu).abs() <= 1e-9 * uu,
            "source radius round trip sigma_tr={sigma_tr:e} z={z:e} u={uu:e}: r={r:e}, ccdf {back:e}"
        );
    }
}

/// A depth in [1e-6 ℓ', 100 ℓ'] from 32 bits.
#[must_use]
pub fn mfp_scale(bits: u32, mfp: f32) -> f32 {
    mfp * 10f32.powf(-6.0 + 8.0 * (bits as f32 / 4_294_967_296.0))
}

/// The corrected dipole: R_da finite and ≥ 0 for every depth in [1e-6 ℓ', 100 ℓ'] and r;
/// α'·R_da(r; ℓ') = R_d(r); a placed isotropic source has a positive, finite depth and
/// sits where its placement says.
pub fn rda_target(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok((input, placement, point, weight)) = (|| -> Result<_> {
        Ok((
            DipoleInput::arbitrary(&mut u)?,
            bool::arbitrary(&mut u)?,
            [unit(&mut u)?, unit(&mut u)?, unit(&mut u)?],
            unit(&mut u)?,
        ))
    })() else {
        return;
    };
    let m = input.medium.medium();
    let dipole = Dipole::new(&m);
    let mfp = m.transport_mfp();
    let r = radius(input.radii[1], mfp);
    let z = mfp_scale(input.radii[0], mfp);
    finite_nonneg("R_da", f64::from(rda(&dipole, r, z)));
    // R_da is documented finite for every valid medium, r ≥ 0 and z_ra > 0: raw z_ra too.
    let z_raw = f32::from_bits(input.radii[2]).abs();
    if z_raw > 0.0 && z_raw.is_finite() {
        let v = rda(&dipole, r, z_raw);
        assert!(v >= 0.0, "R_da(r = {r:e}; z_ra = {z_raw:e}) = {v:e}");
        assert!(v.is_finite(), "{}", {
            format!("R_da(r = {r:e}; z_ra = {z_raw:e}) = {v:e} for {m:?}")
        });
    }
    let pair = dipole.corrected(z);
    finite_nonneg("R_da total", pair.total());
    finite_nonneg("R_da ring", pair.ring(0.0, f64::from(r)));
    let rd = f64::from(dipole.rd(r));
    let from_rda = f64::from(m.reduced_albedo()) * f64::from(rda(&dipole, r, mfp));
    assert!(
        (rd - from_rda).abs() <= 3e-7 * rd + 1e-37,
        "alpha' R_da(r; l') = {from_rda:e} vs R_d(r) = {rd:e} at r = {r:e}"
    );
    // Placement of a source at a point in the half-space.
    let placement = if placement {
        SourcePlacement::Paper
    } else {
        SourcePlacement::Nearest
    };
    let position = Vec3::new(
        (point[0] - 0.5) * 20.0 * mfp,
        (point[1] - 0.5) * 20.0 * mfp,
        -point[2] * 10.0 * mfp,
    );
    let entry = SurfacePoint {
        point: Vec3::ZERO,
        normal: Vec3::Z,
        distance: 0.0,
    };
    let w_iso = isotropic_weight(weight, m.reduced_albedo());
    assert!(
        (0.0..=weight).contains(&w_iso),
        "w_iso {w_iso} for w {weight}"
    );
    let source = IsotropicSource::place(placement, &HalfSpace, &m, position, entry, w_iso, 3);
    assert!(source.depth.is_finite() && source.depth > 0.0, "{source:?}");
    assert!(source.depth >= 1e-6 * mfp * 0.999_999, "{source:?}");
    match placement {
        SourcePlacement::Paper => assert_eq!(source.centre, Vec3::ZERO),
        SourcePlacement::Nearest => {
            assert_eq!(source.centre.z, 0.0, "{source:?}");
            assert_eq!(source.centre.x, position.x);
        }
    }
    finite_nonneg("source dipole", source.dipole(&dipole).eval(0.0));
}

// ---------------------------------------------------------------------------------------
// walks

/// The analytic shapes.
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    /// z ≤ 0.
    HalfSpace,
    /// −thickness ≤ z ≤ 0.
    Slab(Slab),
    /// The wedge of E4.
    Wedge(Wedge),
}

impl Shape {
    fn surface(&self) -> &dyn Surface {
        match self {
            Shape::HalfSpace => &HalfSpace,
            Shape::Slab(s) => s,
            Shape::Wedge(w) => w,
        }
    }
}

/// A bounded walk: medium, shape, entry, configuration and stream.
#[derive(Clone, Copy, Debug)]
pub struct WalkInput {
    /// The medium.
    pub medium: BoundedMedium,
    /// The shape.
    pub shape: Shape,
    /// Entry point and outward normal.
    pub entry: SurfacePoint,
    /// The incident direction outside (pointing into the surface).
    pub incident: Vec3,
    /// A factor on the weight that gets in.
    pub weight_scale: f32,
    /// The walk's configuration (max_events ≤ [`MAX_EVENTS`]).
    pub config: WalkConfig,
    /// Global seed and stream index.
    pub seed: (u64, u64),
}

impl<'a> Arbitrary<'a> for WalkInput {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        let medium = BoundedMedium::arbitrary(u)?;
        let mfp = 1.0 / (medium.sigma_a + medium.sigma_s);
        let (shape, entry) = match u8::arbitrary(u)? % 3 {
            0 => {
                let p = Vec3::new(in_range(u, -10.0, 10.0)?, in_range(u, -10.0, 10.0)?, 0.0);
                (Shape::HalfSpace, (p, Vec3::Z))
            }
            1 => {
                let thickness = mfp * log_range(u, -2.0, 2.0)?;
                let slab = Slab::new(thickness);
                let (x, y) = (in_range(u, -10.0, 10.0)?, in_range(u, -10.0, 10.0)?);
                let face = if bool::arbitrary(u)? {
                    (Vec3::new(x, y, 0.0), Vec3::Z)
                } else {
                    (Vec3::new(x, y, -slab.thickness()), Vec3::NEG_Z)
                };
                (Shape::Slab(slab), face)
            }
            _ => {
                let angle = in_range(u, 0.01, 3.13)?;
                let wedge = Wedge::new(angle).expect("0 < angle < pi");
                let [top, tilted] = wedge.faces();
                let (s, y) = (in_range(u, 0.0, 20.0)? * mfp, in_range(u, -10.0, 10.0)?);
                let face: Plane = if bool::arbitrary(u)? { top } else { tilted };
                // A point on the face at distance s from the edge (the y axis).
                let along = Vec3::Y.cross(face.normal).normalize();
                // Into the wedge: below the top face, or along +x on it.
                let along = if along.z > 0.0 || (along.z == 0.0 && along.x < 0.0) {
                    -along
                } else {
                    along
                };
                let p = face.project(along * s + Vec3::new(0.0, y, 0.0)).point;
                (Shape::Wedge(wedge), (p, face.normal))
            }
        };
        // Incident direction: against the normal, within 89.4 degrees of it.
        let cos_i = in_range(u, 0.01, 1.0)?;
        let phi = std::f32::consts::TAU * unit(u)?;
        let frame = Frame::from_normal(entry.1);
        let sin_i = (1.0 - cos_i * cos_i).sqrt();
        let incident = frame.to_world(Vec3::new(sin_i * phi.cos(), sin_i * phi.sin(), -cos_i));
        let weight_scale = special_or(u, &[1.0, 1.0, 1.0], |u| log_range(u, -3.0, 1.0))?;
        let method = match u8::arbitrary(u)? % 3 {
            0 => Method::MonteCarlo,
            1 => Method::Hybrid(SourcePlacement::Paper),
            _ => Method::Hybrid(SourcePlacement::Nearest),
        };
        let absorption = if bool::arbitrary(u)? {
            Absorption::Implicit
        } else {
            Absorption::Analog
        };
        let max_events = match u8::arbitrary(u)? % 4 {
            0 => u32::from(u8::arbitrary(u)? % 4),
            _ => u.int_in_range(0..=MAX_EVENTS)?,
        };
        let roulette_threshold =
            special_or(u, &[1e-4, 1e-4, 0.0, 1.0], |u| in_range(u, -0.5, 1.5))?;
        let roulette_survival =
            special_or(u, &[0.1, 0.1, 1.0, 0.0, -1.0], |u| in_range(u, -0.5, 1.5))?;
        Ok(Self {
            medium,
            shape,
            entry: SurfacePoint {
                point: entry.0,
                normal: entry.1,
                distance: 0.0,
            },
            incident,
            weight_scale,
            config: WalkConfig {
                method,
                absorption,
                max_events,
                roulette_threshold,
                roulette_survival,
            },
            seed: (u64::arbitrary(u)?, u64::arbitrary(u)?),
        })
    }
}

/// A tally that checks every event it receives against the medium.
struct CheckingTally<'a> {
    surface: &'a dyn Surface,
    medium: Medium,
    entry: SurfacePoint,
    placement: Option<SourcePlacement>,
    /// Tolerance for "on or in the medium", in length units.
    slack: f32,
    exits: u32,
    switches: u32,
    max_weight: f32,
    exit_norm: f64,
}

impl CheckingTally<'_> {
    fn inside(&self, what: &str, point: Vec3) {
        assert!(point.is_finite(), "{what} at {point:?}");
        let slack = self.slack * (1.0 + point.abs().max_element());
        assert!(
            self.surface.ball_is_free(point, -slack),
            "{what} at {point:?} is outside the medium"
        );
    }
}

impl Tally for CheckingTally<'_> {
    fn exit(&mut self, point: Vec3, direction: Vec3, weight: f32) {
        self.exits += 1;
        self.inside("exit", point);
        let on = self.surface.closest_point(point).distance;
        assert!(
            on <= self.slack * (1.0 + point.abs().max_element()),
            "exit at {point:?} is {on} from the surface"
        );
        assert!(direction.is_finite(), "exit direction {direction:?}");
        self.exit_norm = f64::from(direction.length());
        assert!(weight.is_finite() && weight >= 0.0, "exit weight {weight}");
        assert!(
            weight <= self.max_weight,
            "exit weight {weight} > {}",
            self.max_weight
        );
    }
    fn switch(&mut self, source: &IsotropicSource) {
        self.switches += 1;
        assert!(self.placement.is_some(), "pure Monte Carlo switched");
        assert!(source.depth.is_finite() && source.depth > 0.0, "{source:?}");
        assert!(
            source.weight.is_finite() && source.weight >= 0.0 && source.weight <= self.max_weight,
            "{source:?}"
        );
        assert!(source.events >= 1, "switched before p_2: {source:?}");
        unit_within("source normal", source.normal, 1e-6);
        if self.medium.core_depth_factor() >= 1.0 {
            // p_iso = p_m + ℓ' s with p_m at least k ℓ' ≥ ℓ' deep: inside.
            self.inside("p_iso", source.position);
        }
        match self.placement {
            Some(SourcePlacement::Paper) => assert_eq!(source.centre, self.entry.point),
            Some(SourcePlacement::Nearest) => {
                let c = self.surface.closest_point(source.position);
                assert_eq!(c.point, source.centre);
            }
            None => {}
        }
        let pair = source.dipole(&Dipole::new(&self.medium));
        finite_nonneg("R_da total", pair.total());
        finite_nonneg("R_da(0)", pair.eval(0.0));
    }
    fn absorb(&mut self, point: Vec3, weight: f32) {
        self.inside("event", point);
        assert!(weight.is_finite() && weight >= 0.0, "absorbed {weight}");
    }
    fn roulette(&mut self, point: Vec3, before: f32, after: f32) {
        self.inside("roulette", point);
        assert!(before.is_finite() && before >= 0.0 && after.is_finite() && after >= 0.0);
        self.max_weight = self.max_weight.max(after);
    }
    fn truncate(&mut self, point: Vec3, weight: f32) {
        self.inside("truncation", point);
        assert!(weight.is_finite() && weight >= 0.0, "truncated {weight}");
    }
}

fn check_summary(
    input: &WalkInput,
    start: &PathStart,
    summary: &WalkSummary,
    tally: &CheckingTally,
) {
    let c = &input.config;
    assert!(
        summary.events <= c.max_events,
        "{summary:?} > {}",
        c.max_events
    );
    assert!(summary.reflections <= c.max_events, "{summary:?}");
    let l = summary.ledger;
    for (what, x) in [
        ("incident", l.incident),
        ("exited", l.exited),
        ("absorbed", l.absorbed),
        ("dipole", l.dipole),
        ("truncated", l.truncated),
    ] {
        finite_nonneg(what, x);
    }
    assert!(l.roulette.is_finite(), "{l:?}");
    assert_eq!(l.incident, f64::from(start.weight), "{l:?}");
    let scale = l.incident.max(f64::from(tally.max_weight));
    let n = f64::from(summary.events + summary.reflections) + 1.0;
    assert!(
        l.imbalance().abs() <= 1e-15 * n * scale + 1e-300,
        "ledger imbalance {:e} after {n} steps: {l:?}",
        l.imbalance()
    );
    // The exit direction: unit within 2e-6 (a sampled direction's 1e-6 plus a
    // refraction's; the walk renormalises after every reflection and refraction).
    let drift = (tally.exit_norm - 1.0).abs();
    assert!(
        drift <= 2e-6,
        "|exit direction| - 1 = {drift:e} after {} reflections",
        summary.reflections
    );
    match summary.outcome {
        Outcome::Exited => assert_eq!(tally.exits, 1),
        Outcome::Switched => {
            assert!(matches!(c.method, Method::Hybrid(_)), "{summary:?}");
            assert_eq!(tally.switches, 1);
        }
        Outcome::Absorbed => assert_eq!(c.absorption, Absorption::Analog),
        Outcome::Rouletted => assert_eq!(c.absorption, Absorption::Implicit),
        Outcome::Truncated => assert!(
            summary.events == c.max_events || summary.reflections == c.max_events,
            "{summary:?}"
        ),
    }
    if summary.outcome != Outcome::Exited {
        assert_eq!(tally.exits, 0);
    }
    if summary.outcome != Outcome::Switched {
        assert_eq!(tally.switches, 0);
    }
}

fn start_of(input: &WalkInput, medium: &Medium) -> PathStart {
    let r = refract_in(input.incident, input.entry.normal, medium.eta());
    PathStart {
        entry: input.entry,
        direction: r.direction,
        weight: r.transmittance * input.weight_scale,
    }
}

fn tally_for<'a>(
    input: &WalkInput,
    medium: &Medium,
    surface: &'a dyn Surface,
) -> CheckingTally<'a> {
    CheckingTally {
        surface,
        medium: *medium,
        entry: input.entry,
        placement: match input.config.method {
            Method::MonteCarlo => None,
            Method::Hybrid(p) => Some(p),
        },
        slack: 1e-5,
        exits: 0,
        switches: 0,
        max_weight: input.weight_scale * 1.000_001,
        exit_norm: 1.0,
    }
}

/// The photon walk on HalfSpace, Slab and Wedge with bounded media and seeds: ends within
/// `max_events`, balances its ledger to f64 rounding, and every event, switch and exit is
/// in or on the medium with finite, non-negative weight.
pub fn photon_walk_target(data: &[u8]) {
    let Ok(input) = WalkInput::arbitrary(&mut Unstructured::new(data)) else {
        return;
    };
    let medium = input.medium.medium();
    let surface = input.shape.surface();
    let start = start_of(&input, &medium);
    let mut tally = tally_for(&input, &medium, surface);
    let mut rng = stream(input.seed.0, input.seed.1);
    let summary = photon_walk(
        &medium,
        surface,
        &input.config,
        &start,
        &mut tally,
        &mut rng,
    );
    check_summary(&input, &start, &summary, &tally);
}

/// A light overhead-ish: fixed direction into the surface, radiance e^(−σt·depth);
/// sometimes shadowed (drawn from the walk's own stream, as a renderer would).
struct FuzzLight {
    direction: Vec3,
    sigma_t: f32,
    surface_depth: fn(Vec3) -> f32,
}

impl Connection for FuzzLight {
    fn sample_light<R: Rng + ?Sized>(&mut self, point: Vec3, rng: &mut R) -> Option<LightSample> {
        if rng.next_u32() % 8 == 0 {
            return None;
        }
        Some(LightSample {
            direction: self.direction,
            value: (-self.sigma_t * (self.surface_depth)(point).max(0.0)).exp(),
        })
    }
}

struct UnitIrradiance;
impl Irradiance for UnitIrradiance {
    fn irradiance(&mut self, _: Vec3, _: Vec3) -> f32 {
        1.0
    }
}

/// The eye walk with next-event estimation and the planar hand-off, on the same inputs
/// as the photon walk: the photon walk's properties, and finite, non-negative radiance.
pub fn eye_walk_target(data: &[u8]) {
    let Ok(input) = WalkInput::arbitrary(&mut Unstructured::new(data)) else {
        return;
    };
    let medium = input.medium.medium();
    let surface = input.shape.surface();
    let start = start_of(&input, &medium);
    let mut tally = tally_for(&input, &medium, surface);
    let dipole = Dipole::new(&medium);
    let mut light = FuzzLight {
        direction: Vec3::new(0.3, 0.0, -1.0).normalize(),
        sigma_t: medium.sigma_t(),
        surface_depth: |p| -p.z,
    };
    let mut handoff = PlanarHandoff {
        dipole: &dipole,
        irradiance: UnitIrradiance,
    };
    let mut rng = stream(input.seed.0, input.seed.1);
    let eye = eye_walk(
        &medium,
        surface,
        &input.config,
        &start,
        &mut light,
        &mut handoff,
        &mut tally,
        &mut rng,
    );
    check_summary(&input, &start, &eye.walk, &tally);
    finite_nonneg("directional", eye.directional);
    finite_nonneg("diffuse", eye.diffuse);
    finite_nonneg("radiance", eye.radiance(medium.eta()));
    if input.config.method == Method::MonteCarlo {
        assert_eq!(eye.diffuse, 0.0);
    }
}
