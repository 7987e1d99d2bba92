//! method §7 on a plane: the kernel's probe hand-off, with the renderer's irradiance, has
//! the same expectation as the kernel's exact `PlanarHandoff`, with a non-uniform
//! irradiance (a shadow edge); and on the bunny no probe of a render is cut by the
//! hit buffer's capacity.

use sss_harness::render::connection::SurfaceIrradiance;
use sss_harness::render::{Light, Lights, Occluder};
use sss_kernel::dipole::Dipole;
use sss_kernel::exit::ExitWeight;
use sss_kernel::geometry::HalfSpace;
use sss_kernel::hybrid::IsotropicSource;
use sss_kernel::incidence::IncidenceSampler;
use sss_kernel::rng::stream;
use sss_kernel::walk::{Handoff, PlanarHandoff, ProbeHandoff};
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
                    surface: &HalfSpace,
                    dipole: &dipole,
                    irradiance: SurfaceIrradiance {
                        geometry: &HalfSpace,
                        lights: &lights,
                        channel: 0,
                        through: None,
                    },
                    sampler: &mut sampler,
                    exit: ExitWeight::diffuse(&medium),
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
                        channel: 0,
                        through: None,
                    },
                    exit: ExitWeight::diffuse(&medium),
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

/// The bunny scene's hybrid and Jensen samples, through one kernel sampler: its probes
/// all fit the kernel's hit buffer (none is cut by the capacity rule of method §7.3), and
/// there are many of them.
#[test]
fn no_probe_of_a_bunny_render_is_truncated() {
    use sss_harness::render::integrator::render_sample;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/bunny.toml");
    let mut scene = sss_harness::scene::load_scene(&path).unwrap();
    for method in ["hybrid", "hybrid-paper", "jensen"] {
        scene.settings.method = method.parse().unwrap();
        let mut sampler = IncidenceSampler::new();
        let (width, height) = (scene.camera.width, scene.camera.height);
        for row in 0..height {
            for column in 0..width {
                for sample in 0..2 {
                    let _ =
                        render_sample(&scene, &scene.surface, column, row, sample, &mut sampler);
                }
            }
        }
        println!(
            "{method}: {} probes, {} truncated",
            sampler.probes(),
            sampler.truncated_probes()
        );
        assert!(sampler.probes() > 2_000, "{method}: {}", sampler.probes());
        assert_eq!(sampler.truncated_probes(), 0, "{method}");
    }
}
