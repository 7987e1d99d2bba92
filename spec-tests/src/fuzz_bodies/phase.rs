//! The `hg` body: the phase function on raw inputs (documented total), exactness where
//! in domain.

use arbitrary::{Result, Unstructured};
use sss_kernel::frame::{unit_or_z, Frame};
use sss_kernel::phase::{
    hg_eval, hg_eval_from_ends, hg_eval_one_minus_cos, hg_pdf, invert_hg_cos, invert_hg_from_ends,
    sample_hg, sample_hg_cos, G_LIMIT, XI_MAX,
};
use sss_kernel::Vec3;

use super::{in_unit, raw_f32, unit_within};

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
