//! The dipole bodies: `dipole_eval`, `dipole_ring` and `dipole_sampler`, on a bounded
//! medium with raw f64 garbage for the free functions.

use arbitrary::{Arbitrary, Result, Unstructured};
use sss_kernel::dipole::{
    sample_source_radius, source_ccdf, source_cdf, source_radius_pdf, source_ring, source_term,
    source_total, Dipole, DipolePair,
};

use super::{finite_nonneg, in_unit, raw_f32, BoundedMedium};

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
