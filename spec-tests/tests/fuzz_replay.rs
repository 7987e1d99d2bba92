//! The fuzz bodies on stable: every file in `fuzz/regressions/<target>/` (the crashes the
//! fuzzer found, committed) and a few thousand deterministic pseudo-random byte strings
//! per target. A failure names the target and the input, which reproduces with
//! `cargo +nightly fuzz run <target> <file>` or here by its index.

use std::path::Path;

use sss_spec_tests::bytes::pseudo_random_bytes;
use sss_spec_tests::fuzz_bodies::TARGETS;

/// Pseudo-random inputs per target.
const CASES: u64 = 3000;

fn run_case(target: &str, body: fn(&[u8]), input: &[u8], what: &str) {
    let result = std::panic::catch_unwind(|| body(input));
    if let Err(e) = result {
        let message = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_owned()))
            .unwrap_or_default();
        panic!(
            "fuzz body {target} failed on {what} ({} bytes {input:02x?}): {message}",
            input.len()
        );
    }
}

#[test]
fn every_target_has_a_fuzz_target_file() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/fuzz_targets");
    for (target, _) in TARGETS {
        let file = dir.join(format!("{target}.rs"));
        assert!(file.is_file(), "missing {}", file.display());
        let text = std::fs::read_to_string(&file).expect("readable");
        assert!(
            text.contains(&format!("fuzz_bodies::{}", body_name(target))),
            "{} does not call its body",
            file.display()
        );
    }
}

/// The body's function name (two targets' names clash with kernel functions).
fn body_name(target: &str) -> String {
    match target {
        "rda" | "photon_walk" | "eye_walk" => format!("{target}_target"),
        other => other.to_owned(),
    }
}

#[test]
fn regressions_replay() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/regressions");
    let mut replayed = 0;
    for (target, body) in TARGETS {
        let dir = root.join(target);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut files: Vec<_> = entries.map(|e| e.expect("dir entry").path()).collect();
        files.sort();
        for file in files.iter().filter(|f| f.is_file()) {
            let input = std::fs::read(file).expect("readable");
            run_case(target, *body, &input, &file.display().to_string());
            replayed += 1;
        }
    }
    println!("replayed {replayed} regression inputs");
}

macro_rules! pseudo_random {
    ($($name:ident => $target:literal,)*) => {$(
        #[test]
        fn $name() {
            let (_, body) = TARGETS.iter().find(|(t, _)| *t == $target).expect("target");
            for index in 0..CASES {
                let input = pseudo_random_bytes(0x5eed_f022, index, 256);
                run_case($target, *body, &input, &format!("pseudo-random input {index}"));
            }
        }
    )*};
}

pseudo_random! {
    pseudo_random_medium_new => "medium_new",
    pseudo_random_hg => "hg",
    pseudo_random_fresnel => "fresnel",
    pseudo_random_flight => "flight",
    pseudo_random_lambert_w => "lambert_w",
    pseudo_random_dipole_eval => "dipole_eval",
    pseudo_random_dipole_ring => "dipole_ring",
    pseudo_random_dipole_sampler => "dipole_sampler",
    pseudo_random_rda => "rda",
    pseudo_random_photon_walk => "photon_walk",
    pseudo_random_eye_walk => "eye_walk",
}

// ---------------------------------------------------------------------------------------
// Regressions: kernel bugs the fuzz bodies found, each fixed, each pinned by its minimal
// reproducer (a new bug goes into `fuzz_bodies::KNOWN_BUGS` with an ignored test here
// until it is fixed).

mod kernel_regressions {
    use sss_kernel::dipole::{Dipole, DipolePair};
    use sss_kernel::geometry::{Surface, SurfacePoint, Wedge};
    use sss_kernel::hybrid::{rda, SourcePlacement};
    use sss_kernel::rng::stream;
    use sss_kernel::walk::{photon_walk, refract_in, Method, PathStart, Tally, WalkConfig};
    use sss_kernel::{Medium, Vec3};
    #[test]
    // previously the tail beyond r_a: both edges mapped to the practical infinity 1e300
    // and the ring [1e300, 1e300) answered the tail (found through sss_pair_ring)
    fn a_ring_beyond_the_practical_infinity_is_empty() {
        use sss_kernel::dipole::source_ring;
        for (sigma_tr, z) in [(0.0, 1e300), (0.0, 1.0), (1e-300, 1e299)] {
            for (r_a, r_b) in [
                (f64::INFINITY, f64::INFINITY),
                (1e301, f64::INFINITY),
                (1e306, 1e300),
            ] {
                let v = source_ring(sigma_tr, z, r_a, r_b);
                assert_eq!(
                    v, 0.0,
                    "ring [{r_a}, {r_b}) of z = {z}, σtr = {sigma_tr}: {v}"
                );
            }
        }
        let pair = DipolePair::new(1e-300, 1e300, 1.0);
        assert_eq!(pair.ring(f64::INFINITY, 1.37e306), 0.0);
        assert!(pair.ring(1.0, f64::INFINITY) > 0.0);
    }

    #[test]
    // previously NaN: exp(−0 · ∞) (found through the C ABI's sss_transmittance)
    fn transmittance_without_extinction_is_one_at_any_distance() {
        use sss_kernel::flight::transmittance;
        assert_eq!(transmittance(0.0, f32::INFINITY), 1.0);
        assert_eq!(transmittance(0.0, f32::MAX), 1.0);
        assert_eq!(transmittance(1.0, f32::INFINITY), 0.0);
    }

    #[test]
    // previously inf / 0: with_core_depth_factor checked only k, not k·ℓ'
    fn core_depth_is_finite_and_positive() {
        // l' = 5: k = 1e38 is accepted, k·l' = 5e38 > f32::MAX.
        let m = Medium::new(0.1, 0.1, 0.0, 1.0).unwrap();
        assert!(m.with_core_depth_factor(1e38).is_err());
        // l' = 0.5: k = 1e-45 (the smallest subnormal) is accepted, k·l' rounds to 0.
        let m = Medium::new(1.0, 1.0, 0.0, 1.0).unwrap();
        assert!(m.with_core_depth_factor(1e-45).is_err());
        let ok = m.with_core_depth_factor(2.0).unwrap().core_depth();
        assert!(ok.is_finite() && ok > 0.0);
    }

    #[test]
    // previously Ok with σs' = inf: the reduced coefficients were not checked
    fn reduced_coefficients_are_finite() {
        // σs (1 − g) = 4.5e38 > f32::MAX; the σt, σtr and 1/σt' checks all pass.
        let m = Medium::new(0.0, 3e38, -0.5, 1.0);
        if let Ok(m) = m {
            assert!(m.reduced_sigma_s().is_finite(), "{m:?}");
            assert!(m.reduced_sigma_t().is_finite(), "{m:?}");
        }
    }

    #[test]
    // previously inf: the f64 R_da was rounded with `as f32` instead of saturating
    fn rda_is_finite_for_every_positive_depth() {
        let m = Medium::new(1.0 / 101.0, 100.0 / 101.0, 0.0, 1.0).unwrap();
        let dipole = Dipole::new(&m);
        // G_z(0) = 1/(4π z²) = 8e38 at z = 1e-20: the f64 value is fine, its f32 is inf.
        let v = rda(&dipole, 0.0, 1e-20);
        assert!(v.is_finite(), "R_da(0; 1e-20) = {v}");
    }

    #[test]
    // previously 1 + 2⁻⁵²: P(real) + P(virtual) rounds above 1
    fn pair_cdf_never_exceeds_one() {
        let pair = DipolePair::new(1.0, 1.0, 2.24);
        assert!(pair.cdf(1e300) <= 1.0, "cdf(1e300) = {:e}", pair.cdf(1e300));
        assert!(pair.ccdf(0.0) <= 1.0, "ccdf(0) = {:e}", pair.ccdf(0.0));
    }

    struct ExitNorm(f32);
    impl Tally for ExitNorm {
        fn exit(&mut self, _: Vec3, direction: Vec3, _: f32) {
            self.0 = direction.length();
        }
    }

    #[test]
    // previously 0.99999756: directions were not renormalised after reflect/refract
    fn exit_directions_stay_unit() {
        // fuzz_replay's pseudo-random photon_walk input 325: a thin wedge of a dense medium
        // (η = 3), 11 total internal reflections, exit with |direction| = 0.99999756.
        let m = Medium::new(15.260126, 22.180925, -0.7457844, 2.9990492)
            .unwrap()
            .with_core_depth_factor(0.45796016)
            .unwrap();
        let wedge = Wedge::new(0.38937816).unwrap();
        let entry = SurfacePoint {
            point: Vec3::new(0.015339916, 1.187624, -0.0062943995),
            normal: Vec3::new(-0.3796132, 0.0, -0.92514527),
            distance: 0.0,
        };
        let r = refract_in(
            Vec3::new(-0.82681733, 0.2004201, 0.52555186),
            entry.normal,
            m.eta(),
        );
        let start = PathStart {
            entry,
            direction: r.direction,
            weight: r.transmittance * 0.7461778,
        };
        let config = WalkConfig {
            method: Method::Hybrid(SourcePlacement::Nearest),
            max_events: 1226,
            roulette_threshold: -0.23365438,
            roulette_survival: 0.21828532,
            ..WalkConfig::default()
        };
        let mut tally = ExitNorm(1.0);
        let mut rng = stream(6175439576537129538, 17601100771957489486);
        let summary = photon_walk(
            &m,
            &wedge as &dyn Surface,
            &config,
            &start,
            &mut tally,
            &mut rng,
        );
        assert!(
            (f64::from(tally.0) - 1.0).abs() <= 2e-6,
            "|exit direction| = {} after {} reflections",
            tally.0,
            summary.reflections
        );
    }
}

/// The kernel's `arbitrary` feature (meant for the fuzz crate) compiles (this crate
/// enables it) and its impls decode bounded walk configurations.
// previously a compile error: the derive expanded to `::std` paths in the no_std kernel
#[test]
fn kernel_arbitrary_feature_decodes_walk_configs() {
    use arbitrary::{Arbitrary, Unstructured};
    let bytes: Vec<u8> = (0..4096_u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    let mut u = Unstructured::new(&bytes);
    let mut methods = std::collections::HashSet::new();
    for _ in 0..64 {
        let config = sss_kernel::walk::WalkConfig::arbitrary(&mut u).expect("decodes");
        assert!(config.max_events <= 4096);
        methods.insert(format!("{:?}", config.method));
    }
    assert!(methods.len() >= 2, "{methods:?}");
}
