//! The diffusion exit of method §6.14 against Chandrasekhar's exact emergent distribution,
//! and the energy it carries.

use sss_harness::experiment::chandrasekhar::chandrasekhar_h;
use sss_kernel::exit::{ExitModel, ExitWeight};
use sss_kernel::{DiffuseFresnel, Medium, Vec3};

/// The angular distribution of the light that leaves a conservative, isotropically
/// scattering, index-matched half-space from deep inside (the Milne problem), per unit
/// exitance, as the exit weight W is normalised: H(μ) / (2 ∫₀¹ H(μ') μ' dμ').
fn emergent(albedo: f64) -> impl Fn(f64) -> f64 {
    let n = 400;
    let first_moment: f64 = (0..n)
        .map(|i| {
            let mu = (f64::from(i) + 0.5) / f64::from(n);
            chandrasekhar_h(albedo, mu) * mu / f64::from(n)
        })
        .sum();
    move |mu| chandrasekhar_h(albedo, mu) / (2.0 * first_moment)
}

fn index_matched() -> Medium {
    Medium::new(1e-4, 1.0, 0.0, 1.0)
        .unwrap()
        .with_diffuse_fresnel(DiffuseFresnel::Exact)
        .unwrap()
}

#[test]
fn the_diffusion_exit_follows_chandrasekhars_emergent_distribution() {
    let exact = emergent(0.9999);
    let diffusion = ExitWeight::new(ExitModel::Diffusion, &index_matched()).plane_lobe(Vec3::Z);
    let diffuse = ExitWeight::diffuse(&index_matched()).plane_lobe(Vec3::Z);
    let (mut worst_diffusion, mut worst_diffuse) = (0.0_f64, 0.0_f64);
    for i in 1..=20 {
        let mu = f64::from(i) / 20.0;
        let h = exact(mu);
        let w = f64::from(diffusion.weight_at_cosine(mu as f32));
        let d = f64::from(diffuse.weight_at_cosine(mu as f32));
        println!("μ = {mu:.2}: exact {h:.4}, diffusion {w:.4}, diffuse {d:.4}");
        worst_diffusion = worst_diffusion.max((w - h).abs());
        worst_diffuse = worst_diffuse.max((d - h).abs());
    }
    // At normal exit the conservative limit is √3·H(1)/4 = 1.259 (H(1) = 2.9078; at
    // α = 0.9999 it is 1.253) and P1 gives 1.25; the largest gap of P1 is near grazing
    // (0.5 against 0.433).
    assert!((exact(1.0) - 1.2590).abs() < 1e-2, "{}", exact(1.0));
    assert!(
        worst_diffusion < 0.07,
        "diffusion exit off by {worst_diffusion}"
    );
    assert!(
        worst_diffuse > 0.25,
        "diffuse exit off by only {worst_diffuse}"
    );
}

#[test]
fn the_diffusion_exit_keeps_the_dipoles_exitance() {
    // 2 ∫ ⟨W⟩ μ dμ = 1 for the lobe of a source's own dipole, at every distance and at
    // η ≠ 1: the exit redistributes the exitance R_da over directions and adds none.
    for eta in [1.0_f32, 1.3, 1.5] {
        let medium = Medium::new(0.01, 1.0, 0.3, eta).unwrap();
        let exit = ExitWeight::new(ExitModel::Diffusion, &medium);
        let pair = sss_kernel::dipole::Dipole::new(&medium).corrected(2.0);
        for r in [0.0_f32, 1.0, 3.0, 20.0] {
            let lobe = exit.lobe(&pair, Vec3::ZERO, Vec3::Z, Vec3::new(r, 0.0, 0.0), Vec3::Z);
            let (n, m) = (2000, 48);
            let mut flux = 0.0;
            for i in 0..n {
                let mu = (f64::from(i) + 0.5) / f64::from(n);
                let sin = (1.0 - mu * mu).sqrt();
                for j in 0..m {
                    let phi = std::f64::consts::TAU * (f64::from(j) + 0.5) / f64::from(m);
                    let toward = Vec3::new(
                        (sin * phi.cos()) as f32,
                        (sin * phi.sin()) as f32,
                        mu as f32,
                    );
                    flux += 2.0 * f64::from(lobe.weight(toward)) * mu / f64::from(n * m);
                }
            }
            assert!((flux - 1.0).abs() < 2e-3, "η = {eta}, r = {r}: {flux}");
        }
    }
}
