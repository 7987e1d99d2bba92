//! The dipole body: the Jensen dipole of a medium, the corrected dipole, and the pairs.

use sss_kernel::dipole::{Dipole, DipolePair};
use sss_kernel::hybrid::rda;

use super::medium::{expected, record};
use super::{finite, finite_nonneg, probability, Buf, Bytes, Expect, Mode};
use crate::dipole::{
    sss_dipole_corrected, sss_dipole_pair, sss_dipole_rd, sss_dipole_rd_ring, sss_dipole_rd_total,
    sss_dipole_sample_radius, sss_pair_cdf, sss_pair_eval, sss_pair_ring, sss_pair_sample_radius,
    sss_pair_total, sss_rda, SssDipolePair, SssRadiusSample, SSS_PAIR_CORRECTED, SSS_PAIR_JENSEN,
    SSS_TERM_REAL, SSS_TERM_VIRTUAL,
};
use crate::medium::SssMedium;
use crate::status::{SssStatus, SSS_ERR_DOMAIN, SSS_ERR_NAN, SSS_OK};

/// A radius: mostly a realistic one, sometimes any bits.
fn radius(b: &mut Bytes) -> f32 {
    b.mostly(|b| {
        if b.pick(8) == 0 {
            0.0
        } else {
            b.log_range(-4.0, 2.0)
        }
    })
}

/// A variate: mostly in [0, 1), sometimes any bits.
fn xi(b: &mut Bytes) -> f32 {
    b.mostly(|b| b.unit().min(1.0 - f32::EPSILON / 2.0))
}

/// Calls `f` twice with fresh output buffers; asserts the same status and bits, and that
/// the status is allowed, and that an error left the output untouched. Returns the status
/// and the output.
fn twice(
    what: &str,
    expect: Expect,
    mode: Mode,
    f: impl Fn(&mut Buf) -> SssStatus,
) -> (SssStatus, Buf) {
    let (mut a, mut c) = (Buf::out(mode), Buf::out(mode));
    let (s, t) = (f(&mut a), f(&mut c));
    assert_eq!(s, t, "{what}: not deterministic");
    assert_eq!(a.bytes(), c.bytes(), "{what}: not deterministic");
    expect.check(what, s);
    if s != SSS_OK {
        assert!(a.untouched(), "{what}: wrote its output on error");
    }
    (s, a)
}

/// Checks a radius sample.
fn check_sample(what: &str, s: &SssRadiusSample) {
    finite_nonneg(what, f64::from(s.radius));
    finite_nonneg(what, f64::from(s.pdf));
    finite_nonneg(what, f64::from(s.area_pdf));
    assert!(
        s.term == SSS_TERM_REAL || s.term == SSS_TERM_VIRTUAL,
        "{what}: {s:?}"
    );
}

/// Checks a pair's read-only fields.
fn check_pair_record(what: &str, p: &SssDipolePair, pair: &DipolePair) {
    finite_nonneg(what, p.sigma_tr);
    finite_nonneg(what, p.z_r);
    finite_nonneg(what, p.z_v);
    probability(what, p.p_real);
    probability(what, p.p_virtual);
    assert!(
        (p.p_real + p.p_virtual - 1.0).abs() <= 1e-12,
        "{what}: {p:?}"
    );
    assert_eq!(p.sigma_tr.to_bits(), pair.sigma_tr().to_bits(), "{what}");
    assert_eq!(p.z_r.to_bits(), pair.z_r().to_bits(), "{what}");
    assert_eq!(p.z_v.to_bits(), pair.z_v().to_bits(), "{what}");
}

/// The kernel's pair for a record, by the documented rules, or the status they call for.
fn pair_expected(p: &SssDipolePair) -> Result<DipolePair, SssStatus> {
    let dipole = Dipole::new(&expected(&p.medium)?);
    match p.kind {
        SSS_PAIR_JENSEN => Ok(*dipole.pair()),
        SSS_PAIR_CORRECTED if p.z_ra.is_nan() => Err(SSS_ERR_NAN),
        SSS_PAIR_CORRECTED if p.z_ra.is_finite() && p.z_ra >= 0.0 => Ok(dipole.corrected(p.z_ra)),
        _ => Err(SSS_ERR_DOMAIN),
    }
}

/// The dipole body.
///
/// Decodes a medium record (made or edited by hand), pointer modes, radii (any bits,
/// +∞, 0, realistic), variates (in [0, 1) or not), depths, and a pair record (made by
/// `sss_dipole_pair`/`sss_dipole_corrected`, or with its kind, depth or medium edited),
/// and asserts, for `sss_dipole_rd`, `_rd_ring`, `_rd_total`, `_sample_radius`, `sss_rda`,
/// `sss_dipole_pair`, `sss_dipole_corrected`, `sss_pair_eval`, `_ring`, `_total`, `_cdf`
/// and `_sample_radius`:
/// * the status is the one the arguments call for (NULL or misaligned pointer, the
///   medium's own status, NaN, a negative radius, ξ outside [0, 1), a depth that is not
///   finite and ≥ 0, an unknown pair kind); an error leaves the output untouched;
/// * on success the value has the same bits as the kernel's (`Dipole`, `DipolePair`,
///   `hybrid::rda`), and is finite: R_d, R_da, the densities and the CDF ≥ 0, the totals
///   and the CDF in [0, 1], a ring ≥ 0 when r_a ≤ r_b and ≤ 0 otherwise; samples have a
///   finite radius ≥ 0, finite densities ≥ 0 and a known term; pair records have finite
///   depths ≥ 0 and term probabilities that sum to 1;
/// * every call twice, with the same bits.
#[allow(clippy::too_many_lines)] // one check per entry point, in header order
pub fn dipole(data: &[u8]) {
    let mut b = Bytes::new(data);
    let rec: SssMedium = record(&mut b);
    let want = expected(&rec);
    let med_mode = b.mode();
    let base = Expect::new()
        .ptr(med_mode)
        .status(if med_mode == Mode::Valid {
            want.err().unwrap_or(SSS_OK)
        } else {
            SSS_OK
        });
    let dipole = want.ok().map(|m| Dipole::new(&m));
    let med = || Buf::input(med_mode, rec);

    // R_d(r).
    let (r, mode) = (radius(&mut b), b.mode());
    let expect = base.ptr(mode).f32(r, r >= 0.0);
    // SAFETY: each pointer comes from a `Buf`, NULL, misaligned
    // (the function checks) or valid for its type.
    let (s, out) = twice("sss_dipole_rd", expect, mode, |o| unsafe {
        sss_dipole_rd(med().cptr(), r, o.ptr())
    });
    if s == SSS_OK {
        let v: f32 = out.get();
        finite_nonneg("R_d", f64::from(v));
        assert_eq!(v.to_bits(), dipole.expect("valid").rd(r).to_bits());
    }

    // The ring.
    let (r_a, r_b, mode) = (radius(&mut b), radius(&mut b), b.mode());
    let expect = base.ptr(mode).f32(r_a, r_a >= 0.0).f32(r_b, r_b >= 0.0);
    // SAFETY: see above.
    let (s, out) = twice("sss_dipole_rd_ring", expect, mode, |o| unsafe {
        sss_dipole_rd_ring(med().cptr(), r_a, r_b, o.ptr())
    });
    if s == SSS_OK {
        let v: f64 = out.get();
        finite("R_d ring", v);
        assert!(
            if r_a <= r_b { v >= 0.0 } else { v <= 0.0 },
            "ring [{r_a}, {r_b}) = {v}"
        );
        assert_eq!(
            v.to_bits(),
            dipole.expect("valid").rd_ring(r_a, r_b).to_bits()
        );
    }

    // The total.
    let mode = b.mode();
    // SAFETY: see above.
    let (s, out) = twice("sss_dipole_rd_total", base.ptr(mode), mode, |o| unsafe {
        sss_dipole_rd_total(med().cptr(), o.ptr())
    });
    if s == SSS_OK {
        let v: f64 = out.get();
        probability("R_d total", v);
        assert_eq!(v.to_bits(), dipole.expect("valid").rd_total().to_bits());
    }

    // A radius sample.
    let (xt, xr, mode) = (xi(&mut b), xi(&mut b), b.mode());
    let expect = base
        .ptr(mode)
        .f32(xt, (0.0..1.0).contains(&xt))
        .f32(xr, (0.0..1.0).contains(&xr));
    // SAFETY: see above.
    let (s, out) = twice("sss_dipole_sample_radius", expect, mode, |o| unsafe {
        sss_dipole_sample_radius(med().cptr(), xt, xr, o.ptr())
    });
    if s == SSS_OK {
        let sample: SssRadiusSample = out.get();
        check_sample("sss_dipole_sample_radius", &sample);
        let k = dipole.expect("valid").sample_radius(xt, xr);
        assert_eq!(sample.radius.to_bits(), k.radius.to_bits());
    }

    // R_da.
    let (r, z, mode) = (radius(&mut b), radius(&mut b), b.mode());
    let expect = base
        .ptr(mode)
        .f32(r, r >= 0.0)
        .f32(z, z.is_finite() && z >= 0.0);
    // SAFETY: see above.
    let (s, out) = twice("sss_rda", expect, mode, |o| unsafe {
        sss_rda(med().cptr(), r, z, o.ptr())
    });
    if s == SSS_OK {
        let v: f32 = out.get();
        finite_nonneg("R_da", f64::from(v));
        assert_eq!(
            v.to_bits(),
            rda(dipole.as_ref().expect("valid"), r, z).to_bits()
        );
    }

    // The pairs.
    let mode = b.mode();
    // SAFETY: see above.
    let (s, out) = twice("sss_dipole_pair", base.ptr(mode), mode, |o| unsafe {
        sss_dipole_pair(med().cptr(), o.ptr())
    });
    let jensen: Option<SssDipolePair> = (s == SSS_OK).then(|| out.get());
    if let Some(p) = &jensen {
        assert_eq!(p.kind, SSS_PAIR_JENSEN);
        assert_eq!(p.medium, rec);
        check_pair_record("sss_dipole_pair", p, dipole.expect("valid").pair());
    }
    let (z, mode) = (radius(&mut b), b.mode());
    let expect = base.ptr(mode).f32(z, z.is_finite() && z >= 0.0);
    // SAFETY: see above.
    let (s, out) = twice("sss_dipole_corrected", expect, mode, |o| unsafe {
        sss_dipole_corrected(med().cptr(), z, o.ptr())
    });
    let corrected: Option<SssDipolePair> = (s == SSS_OK).then(|| out.get());
    if let Some(p) = &corrected {
        assert_eq!(p.kind, SSS_PAIR_CORRECTED);
        assert_eq!(p.z_ra.to_bits(), z.to_bits());
        check_pair_record(
            "sss_dipole_corrected",
            p,
            &dipole.expect("valid").corrected(z),
        );
    }

    // The pair functions, on a made or an edited pair.
    let mut pair = match (b.pick(2), jensen, corrected) {
        (0, Some(p), _) | (_, _, Some(p)) | (_, Some(p), None) => p,
        _ => SssDipolePair {
            medium: rec,
            kind: SSS_PAIR_CORRECTED,
            z_ra: z,
            sigma_tr: 0.0,
            z_r: 0.0,
            z_v: 0.0,
            p_real: 0.0,
            p_virtual: 0.0,
        },
    };
    match b.pick(8) {
        0 => pair.kind = b.u32(),
        1 => pair.z_ra = b.f32(),
        2 => pair.medium = record(&mut b),
        3 => pair.sigma_tr = b.f64(),
        _ => {}
    }
    let want = pair_expected(&pair);
    let pair_mode = b.mode();
    let base = Expect::new()
        .ptr(pair_mode)
        .status(if pair_mode == Mode::Valid {
            want.err().unwrap_or(SSS_OK)
        } else {
            SSS_OK
        });
    let input = || Buf::input(pair_mode, pair);

    let (r, mode) = (f64::from(radius(&mut b)), b.mode());
    let r = if b.pick(8) == 0 { b.f64() } else { r };
    // SAFETY: see above.
    let (s, out) = twice(
        "sss_pair_eval",
        base.ptr(mode).f64(r, r >= 0.0),
        mode,
        // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
        |o| unsafe { sss_pair_eval(input().cptr(), r, o.ptr()) },
    );
    if s == SSS_OK {
        let v: f64 = out.get();
        finite_nonneg("pair eval", v);
        assert_eq!(v.to_bits(), want.expect("valid").eval(r).to_bits());
    }

    let (r_a, r_b, mode) = (f64::from(radius(&mut b)), b.f64(), b.mode());
    let expect = base.ptr(mode).f64(r_a, r_a >= 0.0).f64(r_b, r_b >= 0.0);
    // SAFETY: see above.
    let (s, out) = twice("sss_pair_ring", expect, mode, |o| unsafe {
        sss_pair_ring(input().cptr(), r_a, r_b, o.ptr())
    });
    if s == SSS_OK {
        let v: f64 = out.get();
        finite("pair ring", v);
        assert!(
            if r_a <= r_b { v >= 0.0 } else { v <= 0.0 },
            "ring [{r_a}, {r_b}) = {v}"
        );
    }

    let mode = b.mode();
    // SAFETY: see above.
    let (s, out) = twice("sss_pair_total", base.ptr(mode), mode, |o| unsafe {
        sss_pair_total(input().cptr(), o.ptr())
    });
    if s == SSS_OK {
        let v: f64 = out.get();
        probability("pair total", v);
        assert_eq!(v.to_bits(), want.expect("valid").total().to_bits());
    }

    let (r, mode) = (b.f64(), b.mode());
    // SAFETY: see above.
    let (s, out) = twice(
        "sss_pair_cdf",
        base.ptr(mode).f64(r, r >= 0.0),
        mode,
        // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
        |o| unsafe { sss_pair_cdf(input().cptr(), r, o.ptr()) },
    );
    if s == SSS_OK {
        probability("pair cdf", out.get::<f64>());
    }

    let (xt, xr, mode) = (xi(&mut b), xi(&mut b), b.mode());
    let expect = base
        .ptr(mode)
        .f32(xt, (0.0..1.0).contains(&xt))
        .f32(xr, (0.0..1.0).contains(&xr));
    // SAFETY: see above.
    let (s, out) = twice("sss_pair_sample_radius", expect, mode, |o| unsafe {
        sss_pair_sample_radius(input().cptr(), xt, xr, o.ptr())
    });
    if s == SSS_OK {
        check_sample("sss_pair_sample_radius", &out.get());
    }
}
