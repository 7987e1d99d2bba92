//! method §6 walks: energy ledger, bounds, determinism, and pure Monte Carlo against
//! Chandrasekhar's exact total reflectance of a semi-infinite medium.

#![allow(clippy::disallowed_methods)] // tests run on std; the libm rule binds the kernel

use sss_kernel::exit::{ExitLobe, ExitWeight};
use sss_kernel::geometry::{HalfSpace, Slab, Surface, Wedge};
use sss_kernel::hybrid::{IsotropicSource, SourcePlacement};
use sss_kernel::rng::stream;
use sss_kernel::walk::{
    eye_walk, photon_walk, Absorption, Connection, LightSample, Method, Outcome, PathStart, Tally,
    WalkConfig,
};
use sss_kernel::{Medium, Rng, Vec3};

#[derive(Default)]
struct Exits {
    weight: f64,
}
impl Tally for Exits {
    fn exit(&mut self, _: Vec3, _: Vec3, weight: f32) {
        self.weight += f64::from(weight);
    }
}

fn methods() -> [Method; 3] {
    [
        Method::MonteCarlo,
        Method::Hybrid(SourcePlacement::Paper),
        Method::Hybrid(SourcePlacement::Nearest),
    ]
}

#[test]
fn every_walk_balances_its_energy_ledger() {
    let wedge = Wedge::new(0.3).unwrap();
    let slab = Slab::new(2.0);
    let surfaces: [&dyn Surface; 3] = [&HalfSpace, &slab, &wedge];
    let mut seen_outcomes = std::collections::HashSet::new();
    for (case, &(ratio, g, eta)) in [
        (100.0_f32, 0.0_f32, 1.0_f32),
        (100.0, 0.9, 1.3),
        (3.0, 0.5, 1.3),
    ]
    .iter()
    .enumerate()
    {
        let medium = Medium::new(1.0 / (1.0 + ratio), ratio / (1.0 + ratio), g, eta).unwrap();
        for method in methods() {
            for absorption in [Absorption::Implicit, Absorption::Analog] {
                for surface in surfaces {
                    let config = WalkConfig {
                        method,
                        absorption,
                        max_events: 200,
                        ..WalkConfig::default()
                    };
                    let (mut start, _) = PathStart::pencil_beam(eta);
                    // Enter the wedge on its top face inside the medium.
                    start.entry.point = Vec3::new(5.0, 0.0, 0.0);
                    for photon in 0..500 {
                        let mut rng = stream(case as u64, photon);
                        let summary =
                            photon_walk(&medium, surface, &config, &start, &mut (), &mut rng);
                        let ledger = summary.ledger;
                        assert!(
                            ledger.imbalance().abs() <= 1e-12,
                            "{method:?} {absorption:?}: {ledger:?}"
                        );
                        assert!(summary.events <= config.max_events);
                        assert!(summary.reflections <= config.max_events);
                        if summary.outcome == Outcome::Truncated {
                            assert!(ledger.truncated > 0.0 || ledger.incident == 0.0);
                        }
                        seen_outcomes.insert(format!("{:?}", summary.outcome));
                    }
                }
            }
        }
    }
    for outcome in ["Exited", "Absorbed", "Rouletted", "Switched", "Truncated"] {
        assert!(seen_outcomes.contains(outcome), "never saw {outcome}");
    }
}

#[test]
fn same_stream_gives_identical_walks() {
    let medium = Medium::new(0.01, 0.99, 0.5, 1.3).unwrap();
    let (start, _) = PathStart::pencil_beam(1.3);
    for method in methods() {
        let config = WalkConfig::with_method(method);
        for photon in 0..200 {
            let a = photon_walk(
                &medium,
                &HalfSpace,
                &config,
                &start,
                &mut (),
                &mut stream(9, photon),
            );
            let b = photon_walk(
                &medium,
                &HalfSpace,
                &config,
                &start,
                &mut (),
                &mut stream(9, photon),
            );
            assert_eq!(a, b);
        }
    }
}

/// Chandrasekhar's H-function for isotropic scattering with albedo ϖ, by the integral
/// representation H(μ) = exp(−(μ/π) ∫₀^{π/2} ln(1 − ϖ θ cot θ) / (cos²θ + μ² sin²θ) dθ),
/// composite Simpson in f64.
fn h_integral(albedo: f64, mu: f64) -> f64 {
    let n = 20_000;
    let h = std::f64::consts::FRAC_PI_2 / n as f64;
    let f = |theta: f64| {
        let theta_cot = if theta == 0.0 {
            1.0
        } else {
            theta / theta.tan()
        };
        (1.0 - albedo * theta_cot).ln() / (theta.cos().powi(2) + mu * mu * theta.sin().powi(2))
    };
    let mut sum = f(0.0) + f(std::f64::consts::FRAC_PI_2);
    for i in 1..n {
        sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
    }
    (-(mu / std::f64::consts::PI) * sum * h / 3.0).exp()
}

/// The same H by iterating 1/H(μ) = sqrt(1 − ϖ) + (ϖ/2) ∫₀¹ μ' H(μ')/(μ + μ') dμ' on a
/// Gauss-free midpoint grid: an independent check of [`h_integral`].
fn h_iteration(albedo: f64, mu: f64) -> f64 {
    let n = 1000;
    let nodes: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
    let mut h = vec![1.0_f64; n];
    let solve = |h: &[f64], x: f64| {
        let integral: f64 = nodes
            .iter()
            .zip(h)
            .map(|(&m, &hm)| m * hm / (x + m))
            .sum::<f64>()
            / n as f64;
        1.0 / ((1.0 - albedo).sqrt() + 0.5 * albedo * integral)
    };
    for _ in 0..100 {
        h = nodes.iter().map(|&x| solve(&h, x)).collect();
    }
    solve(&h, mu)
}

#[test]
fn chandrasekhar_h_references_agree() {
    for albedo in [0.5, 0.9, 0.99] {
        let a = h_integral(albedo, 1.0);
        let b = h_iteration(albedo, 1.0);
        assert!((a - b).abs() < 2e-5 * a, "albedo {albedo}: {a} vs {b}");
    }
}

#[test]
fn pure_mc_total_reflectance_matches_chandrasekhar() {
    let photons = 200_000;
    for (k, albedo) in [0.5_f32, 0.9, 0.99].into_iter().enumerate() {
        let medium = Medium::new(1.0 - albedo, albedo, 0.0, 1.0).unwrap();
        let (start, specular) = PathStart::pencil_beam(1.0);
        assert_eq!(specular, 0.0);
        let config = WalkConfig::default();
        let (mut sum, mut sum2) = (0.0_f64, 0.0_f64);
        for photon in 0..photons {
            let mut exits = Exits::default();
            photon_walk(
                &medium,
                &HalfSpace,
                &config,
                &start,
                &mut exits,
                &mut stream(100 + k as u64, photon),
            );
            sum += exits.weight;
            sum2 += exits.weight * exits.weight;
        }
        let n = photons as f64;
        let mean = sum / n;
        let stderr = ((sum2 / n - mean * mean) / (n - 1.0)).sqrt();
        let albedo = f64::from(medium.albedo());
        let exact = 1.0 - h_integral(albedo, 1.0) * (1.0 - albedo).sqrt();
        assert!(
            (mean - exact).abs() < 4.0 * stderr,
            "albedo {albedo}: MC {mean} ± {stderr}, exact {exact}"
        );
    }
}

/// A directional light of unit irradiance falling straight down (−z) on the half-space
/// with η = 1: it reaches depth d attenuated by e^(−σt d).
struct Overhead {
    sigma_t: f32,
}
impl Connection for Overhead {
    fn sample_light<R: Rng + ?Sized>(&mut self, point: Vec3, _: &mut R) -> Option<LightSample> {
        Some(LightSample {
            direction: Vec3::NEG_Z,
            value: (-self.sigma_t * -point.z).exp(),
        })
    }
}

/// Exit weight into the cone μ ≥ μ1 around +z, as radiance: w / (μ · 2π(1 − μ1)).
struct ConeRadiance {
    mu1: f32,
    value: f64,
}
impl Tally for ConeRadiance {
    fn exit(&mut self, _: Vec3, direction: Vec3, weight: f32) {
        if direction.z >= self.mu1 {
            let solid_angle = 2.0 * std::f64::consts::PI * f64::from(1.0 - self.mu1);
            self.value += f64::from(weight) / (f64::from(direction.z) * solid_angle);
        }
    }
}

fn mean_and_stderr(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

#[test]
fn eye_walk_radiance_matches_the_photon_walk_by_reciprocity() {
    // Normal incidence, normal exit, η = 1: the eye walk's next-event estimate of the
    // radiance leaving straight up under a unit overhead light equals the photon walk's
    // exit radiance near the normal, per unit incident flux.
    let medium = Medium::new(1.0 / 11.0, 10.0 / 11.0, 0.0, 1.0).unwrap();
    let (start, _) = PathStart::pencil_beam(1.0);
    let config = WalkConfig::default();
    let eye: Vec<f64> = (0..100_000)
        .map(|k| {
            let mut light = Overhead {
                sigma_t: medium.sigma_t(),
            };
            eye_walk(
                &medium,
                &HalfSpace,
                &config,
                &start,
                &mut light,
                &mut (),
                &mut (),
                &mut stream(5, k),
            )
            .radiance(medium.eta())
        })
        .collect();
    let photons: Vec<f64> = (0..1_000_000)
        .map(|k| {
            let mut cone = ConeRadiance {
                mu1: 0.98,
                value: 0.0,
            };
            photon_walk(
                &medium,
                &HalfSpace,
                &config,
                &start,
                &mut cone,
                &mut stream(6, k),
            );
            cone.value
        })
        .collect();
    let (eye_mean, eye_err) = mean_and_stderr(&eye);
    let (photon_mean, photon_err) = mean_and_stderr(&photons);
    let combined = (eye_err.powi(2) + photon_err.powi(2)).sqrt();
    assert!(
        (eye_mean - photon_mean).abs() < 4.0 * combined,
        "eye {eye_mean} ± {eye_err}, photons {photon_mean} ± {photon_err}"
    );
    assert!(
        combined < 0.02 * eye_mean,
        "test too weak: {combined} vs {eye_mean}"
    );
}

/// Records the source of a switch.
#[derive(Default)]
struct Switches(Vec<IsotropicSource>);
impl Tally for Switches {
    fn switch(&mut self, source: &IsotropicSource) {
        self.0.push(*source);
    }
}

#[test]
fn hybrid_switches_only_in_the_core_and_hands_over_w_times_reduced_albedo() {
    let medium = Medium::new(0.01, 0.99, 0.0, 1.0).unwrap();
    let (start, _) = PathStart::pencil_beam(1.0);
    for placement in [SourcePlacement::Paper, SourcePlacement::Nearest] {
        let config = WalkConfig::with_method(Method::Hybrid(placement));
        let mut switched = 0;
        for photon in 0..2000 {
            let mut tally = Switches::default();
            let summary = photon_walk(
                &medium,
                &HalfSpace,
                &config,
                &start,
                &mut tally,
                &mut stream(3, photon),
            );
            if summary.outcome == Outcome::Switched {
                switched += 1;
                let source = tally.0[0];
                assert!(summary.events >= 2, "earliest switch is at p2");
                assert_eq!(source.events, summary.events - 1);
                assert!((summary.ledger.dipole - f64::from(source.weight)).abs() < 1e-12);
                // p_iso is within ℓ' of p_m, which is at least ℓ' deep.
                assert!(source.position.z <= 1e-6);
                match placement {
                    SourcePlacement::Paper => {
                        assert_eq!(source.centre, Vec3::ZERO);
                        assert!((source.depth - source.position.length()).abs() < 1e-5);
                    }
                    SourcePlacement::Nearest => {
                        assert!((source.depth + source.position.z).abs() < 1e-5);
                    }
                }
            } else {
                assert!(tally.0.is_empty());
            }
        }
        assert!(switched > 1000, "most photons reach the core: {switched}");
    }
}

/// Unit irradiance everywhere on the surface (η = 1, so F_t = 1).
struct UnitIrradiance;
impl sss_kernel::walk::Irradiance for UnitIrradiance {
    fn irradiance(&mut self, _: Vec3, _: Vec3, _exit: &ExitLobe) -> f32 {
        1.0
    }
}

#[test]
fn planar_handoff_is_w_iso_times_the_dipole_total_over_pi() {
    use sss_kernel::dipole::Dipole;
    use sss_kernel::walk::{Handoff, PlanarHandoff};
    let medium = Medium::new(0.01, 0.99, 0.0, 1.0).unwrap();
    let dipole = Dipole::new(&medium);
    let mut handoff = PlanarHandoff {
        dipole: &dipole,
        irradiance: UnitIrradiance,
        exit: ExitWeight::diffuse(&medium),
    };
    for (k, depth) in [0.5_f32, 1.0, 3.0, 10.0].into_iter().enumerate() {
        let source = IsotropicSource {
            position: Vec3::new(0.0, 0.0, -depth),
            centre: Vec3::ZERO,
            normal: Vec3::Z,
            depth,
            weight: 0.7,
            events: 4,
        };
        let value = handoff.uniform_diffuse(&source, &mut stream(11, k as u64));
        let expected = 0.7 * dipole.corrected(depth).total() / std::f64::consts::PI;
        assert!((f64::from(value) - expected).abs() <= 1e-6 * expected);
    }
}

/// Photon-side radiance near the normal, hybrid: the exits in the cone plus the dipole's
/// light as uniform-diffuse radiance, Σ w_iso · R_da,total / π (integrated over the
/// surface, per unit incident flux).
struct HybridRadiance<'a> {
    cone: ConeRadiance,
    dipole: &'a sss_kernel::dipole::Dipole,
    diffuse: f64,
}
impl Tally for HybridRadiance<'_> {
    fn exit(&mut self, point: Vec3, direction: Vec3, weight: f32) {
        self.cone.exit(point, direction, weight);
    }
    fn switch(&mut self, source: &IsotropicSource) {
        self.diffuse +=
            f64::from(source.weight) * source.dipole(self.dipole).total() / std::f64::consts::PI;
    }
}

#[test]
fn hybrid_eye_walk_matches_the_hybrid_photon_walk_by_reciprocity() {
    // Normal incidence and normal exit under uniform light, σs/σa = 100: the eye-side
    // hybrid (next-event estimation plus the planar hand-off) and the light-side hybrid
    // (cone exits plus the dipole's uniform-diffuse radiance) estimate the same quantity.
    // Both read below pure MC (0.885 × for `paper`, 0.924 × for `nearest`, measured): the
    // uniform-diffuse assumption of the dipole at the collimated end; that is the
    // method's bias, not checked here.
    use sss_kernel::dipole::Dipole;
    use sss_kernel::walk::PlanarHandoff;
    let medium = Medium::new(1.0 / 101.0, 100.0 / 101.0, 0.0, 1.0).unwrap();
    let dipole = Dipole::new(&medium);
    let (start, _) = PathStart::pencil_beam(1.0);
    for placement in [SourcePlacement::Paper, SourcePlacement::Nearest] {
        let config = WalkConfig::with_method(Method::Hybrid(placement));
        let eye: Vec<f64> = (0..100_000)
            .map(|k| {
                let mut light = Overhead {
                    sigma_t: medium.sigma_t(),
                };
                let mut handoff = PlanarHandoff {
                    dipole: &dipole,
                    irradiance: UnitIrradiance,
                    exit: ExitWeight::diffuse(&medium),
                };
                eye_walk(
                    &medium,
                    &HalfSpace,
                    &config,
                    &start,
                    &mut light,
                    &mut handoff,
                    &mut (),
                    &mut stream(22, k),
                )
                .radiance(medium.eta())
            })
            .collect();
        let photons: Vec<f64> = (0..1_000_000)
            .map(|k| {
                let mut tally = HybridRadiance {
                    cone: ConeRadiance {
                        mu1: 0.98,
                        value: 0.0,
                    },
                    dipole: &dipole,
                    diffuse: 0.0,
                };
                photon_walk(
                    &medium,
                    &HalfSpace,
                    &config,
                    &start,
                    &mut tally,
                    &mut stream(7, k),
                );
                tally.cone.value + tally.diffuse
            })
            .collect();
        let (eye_mean, eye_err) = mean_and_stderr(&eye);
        let (photon_mean, photon_err) = mean_and_stderr(&photons);
        let combined = (eye_err.powi(2) + photon_err.powi(2)).sqrt();
        assert!(
            (eye_mean - photon_mean).abs() < 4.0 * combined,
            "{placement:?}: eye {eye_mean} ± {eye_err}, photons {photon_mean} ± {photon_err}"
        );
        assert!(combined < 0.01 * eye_mean);
    }
}
