//! The `fresnel` body, and the reciprocity tolerance it shares with the invariants.

use arbitrary::{Result, Unstructured};
use sss_kernel::fresnel::{
    boundary_mismatch, diffuse_reflectance_exact, diffuse_reflectance_fit, fresnel_dielectric,
    fresnel_reflectance, reflect, refract, F_DR_MAX,
};
use sss_kernel::walk::{refract_in, PathStart};
use sss_kernel::Vec3;

use super::{in_unit, raw_f32, unit_vector, unit_within};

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
