//! The `rda` body: the corrected dipole R_da and the placement of the isotropic source.

use arbitrary::{Arbitrary, Result, Unstructured};
use sss_kernel::dipole::Dipole;
use sss_kernel::geometry::{HalfSpace, SurfacePoint};
use sss_kernel::hybrid::{isotropic_weight, rda, IsotropicSource, SourcePlacement};
use sss_kernel::Vec3;

use super::dipole::{mfp_scale, radius, DipoleInput};
use super::{finite_nonneg, unit};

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
