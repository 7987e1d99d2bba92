//! The `flight` body: free-flight sampling, its pdf, CDF and transmittance.

use arbitrary::{Result, Unstructured};
use sss_kernel::flight::{free_flight_pdf, invert_free_flight, sample_free_flight, transmittance};

use super::{finite_nonneg, in_unit, log_range, raw_f32};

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
