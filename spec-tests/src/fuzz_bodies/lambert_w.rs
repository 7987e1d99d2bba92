//! The `lambert_w` body: Wright ω and Lambert W₀ on raw f64.

use arbitrary::Unstructured;
use sss_kernel::lambert_w::{lambert_w0, wright_omega};

use super::raw_f64;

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
