//! Pure MC total diffuse reflectance of an index-matched, isotropically scattering
//! semi-infinite medium under normal incidence equals 1 − H(1)·sqrt(1 − α) (Chandrasekhar,
//! *Radiative Transfer*, 1960), within 4 standard errors, for α ∈ {0.5, 0.9, 0.99}.
//!
//! H is computed independently of the kernel from Chandrasekhar's closed form
//! (`sss_harness::experiment::chandrasekhar`, whose unit tests check H(1) against its
//! tabulated values).

mod common;

use common::{f, sss_json};
use sss_harness::experiment::chandrasekhar::half_space_reflectance;

#[test]
fn monte_carlo_total_reflectance_matches_chandrasekhar() {
    // σs/σa = α / (1 − α).
    for (ratio, photons) in [("1", "200000"), ("9", "200000"), ("99", "200000")] {
        let v = sss_json(&[
            "slab",
            "--method",
            "mc",
            "--ratio",
            ratio,
            "--photons",
            photons,
            "--seed",
            "3",
        ]);
        let m = &v["medium"];
        let albedo = f(m, "sigma_s") / (f(m, "sigma_s") + f(m, "sigma_a"));
        let expected = half_space_reflectance(albedo);
        let (got, se) = (f(&v, "rd_total"), f(&v, "rd_total_stderr"));
        assert!(se > 0.0 && se < 0.01);
        assert!(
            (got - expected).abs() <= 4.0 * se,
            "alpha {albedo}: MC {got} ± {se}, Chandrasekhar {expected}"
        );
    }
}
