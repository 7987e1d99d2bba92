//! method §7 on a plane: the renderer's probe hand-off has the same expectation as the
//! kernel's exact `PlanarHandoff`, with a non-uniform irradiance (a shadow edge).

use sss_harness::render::connection::SurfaceIrradiance;
use sss_harness::render::incidence::IncidenceSampler;
use sss_harness::render::integrator::ProbeHandoff;
use sss_harness::render::{Light, Lights, Occluder};
use sss_kernel::dipole::Dipole;
use sss_kernel::geometry::HalfSpace;
use sss_kernel::hybrid::IsotropicSource;
use sss_kernel::rng::stream;
use sss_kernel::walk::{Handoff, PlanarHandoff};
use sss_kernel::{Medium, Vec3};

fn mean_and_stderr(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

#[test]
fn probe_handoff_on_a_plane_matches_the_planar_handoff() {
    let medium = Medium::new(1.0 / 101.0, 100.0 / 101.0, 0.0, 1.3).unwrap();
    let dipole = Dipole::new(&medium);
    let lights = Lights {
        lights: vec![Light::Point {
            position: Vec3::new(50.0, 0.0, 80.0),
            intensity: [8900.0; 3],
        }],
        occluders: vec![Occluder::HalfPlane {
            origin: Vec3::new(0.0, 0.0, 3.0),
            normal: Vec3::Z,
            inward: Vec3::NEG_X,
        }],
    };
    let n = 200_000u64;
    for (k, (x, depth)) in [(-1.0f32, 1.0f32), (0.3, 2.5), (1.5, 0.7)]
        .into_iter()
        .enumerate()
    {
        let source = IsotropicSource {
            position: Vec3::new(x, 0.0, -depth),
            centre: Vec3::new(x, 0.0, 0.0),
            normal: Vec3::Z,
            depth,
            weight: 0.8,
            events: 3,
        };
        let mut sampler = IncidenceSampler::new();
        let probe: Vec<f64> = (0..n)
            .map(|i| {
                let mut h = ProbeHandoff {
                    geometry: &HalfSpace,
                    lights: &lights,
                    dipole: &dipole,
                    eta: medium.eta(),
                    channel: 0,
                    through: None,
                    sampler: &mut sampler,
                };
                f64::from(h.uniform_diffuse(&source, &mut stream(40 + k as u64, i)))
            })
            .collect();
        let planar: Vec<f64> = (0..n)
            .map(|i| {
                let mut h = PlanarHandoff {
                    dipole: &dipole,
                    irradiance: SurfaceIrradiance {
                        geometry: &HalfSpace,
                        lights: &lights,
                        eta: medium.eta(),
                        channel: 0,
                        through: None,
                    },
                };
                f64::from(h.uniform_diffuse(&source, &mut stream(80 + k as u64, i)))
            })
            .collect();
        let (mp, sp) = mean_and_stderr(&probe);
        let (mq, sq) = mean_and_stderr(&planar);
        let se = (sp * sp + sq * sq).sqrt();
        println!("source at x = {x}, depth {depth}: probe {mp:.5e} ± {sp:.1e}, planar {mq:.5e} ± {sq:.1e}");
        assert!(
            (mp - mq).abs() < 4.0 * se,
            "probe {mp} ± {sp}, planar {mq} ± {sq}"
        );
        assert!(se < 0.02 * mq, "the test resolves 2 %: {se} vs {mq}");
    }
}
