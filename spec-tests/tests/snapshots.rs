//! insta snapshots (committed under `tests/snapshots/`): fixed-seed E1 tables for pure
//! Monte Carlo and the hybrid (both placements), and the first outputs of every sampler
//! as hex bit patterns (value stability, method §8).
//!
//! A changed snapshot is a value-breaking change of the kernel: review it with
//! `cargo insta review` (or `INSTA_UPDATE=always cargo test -p sss-spec-tests --test
//! snapshots` and `git diff`), and announce it. In CI (`CI=true`) insta never writes
//! snapshots and fails on any difference, and on a missing snapshot.

use std::fmt::Write as _;

use sss_kernel::dipole::Dipole;
use sss_kernel::flight::sample_free_flight;
use sss_kernel::geometry::HalfSpace;
use sss_kernel::hybrid::SourcePlacement;
use sss_kernel::phase::{sample_hg, sample_hg_cos};
use sss_kernel::rng::{stream, unit_f32, unit_f64};
use sss_kernel::walk::{photon_walk, refract_in, Method, PathStart, WalkConfig};
use sss_kernel::{Medium, Rng, Vec3};
use sss_spec_tests::ring_tally::run_e1;

/// E1's default material: σs/σa = 100, g = 0, η = 1, σt = 1.
fn e1_medium() -> Medium {
    Medium::new(1.0 / 101.0, 100.0 / 101.0, 0.0, 1.0).expect("valid")
}

const PHOTONS: u64 = 20_000;
const SEED: u64 = 2005;

fn e1(method: Method) -> String {
    let run = run_e1(
        &e1_medium(),
        &WalkConfig::with_method(method),
        PHOTONS,
        SEED,
        50,
        0.1,
    );
    run.render()
}

#[test]
fn e1_table_monte_carlo() {
    insta::assert_snapshot!("e1_monte_carlo", e1(Method::MonteCarlo));
}

#[test]
fn e1_table_hybrid_paper() {
    insta::assert_snapshot!(
        "e1_hybrid_paper",
        e1(Method::Hybrid(SourcePlacement::Paper))
    );
}

#[test]
fn e1_table_hybrid_nearest() {
    insta::assert_snapshot!(
        "e1_hybrid_nearest",
        e1(Method::Hybrid(SourcePlacement::Nearest))
    );
}

fn v3(v: Vec3) -> String {
    format!(
        "({:08x}, {:08x}, {:08x})",
        v.x.to_bits(),
        v.y.to_bits(),
        v.z.to_bits()
    )
}

/// The first outputs of every sampler from fixed streams, as bit patterns.
#[test]
fn value_stability_of_the_samplers() {
    let mut s = String::new();
    let mut rng = stream(0, 0);
    let _ = writeln!(s, "rng stream(0, 0): next_u64 x 4");
    for _ in 0..4 {
        let _ = writeln!(s, "  {:016x}", rng.next_u64());
    }
    let mut rng = stream(1, 0);
    let _ = writeln!(s, "rng stream(1, 0): unit_f32 x 8");
    for _ in 0..8 {
        let _ = writeln!(s, "  {:08x}", unit_f32(&mut rng).to_bits());
    }
    let mut rng = stream(1, 1);
    let _ = writeln!(s, "rng stream(1, 1): unit_f64 x 4");
    for _ in 0..4 {
        let _ = writeln!(s, "  {:016x}", unit_f64(&mut rng).to_bits());
    }

    let _ = writeln!(
        s,
        "sample_hg_cos(g, xi) and sample_hg(g, w, xi1, xi2), stream(2, k)"
    );
    let w = Vec3::new(0.48, -0.6, 0.64);
    for (k, g) in [-0.9_f32, 0.0, 0.5, 0.99, 0.999_999]
        .into_iter()
        .enumerate()
    {
        let mut rng = stream(2, k as u64);
        let (xi1, xi2) = (unit_f32(&mut rng), unit_f32(&mut rng));
        let c = sample_hg_cos(g, xi1);
        let d = sample_hg(g, w, xi1, xi2);
        let _ = writeln!(
            s,
            "  g {:08x}: cos {:08x} a {:08x} b {:08x} sin2 {:08x} | dir {} pdf {:08x}",
            g.to_bits(),
            c.cos_theta.to_bits(),
            c.one_minus_cos.to_bits(),
            c.one_plus_cos.to_bits(),
            c.sin2_theta.to_bits(),
            v3(d.direction),
            d.pdf.to_bits()
        );
    }

    let _ = writeln!(s, "sample_free_flight(sigma_t, xi), stream(3, 0)");
    let mut rng = stream(3, 0);
    for sigma_t in [1.0_f32, 0.37, 1e4] {
        for _ in 0..3 {
            let t = sample_free_flight(sigma_t, unit_f32(&mut rng));
            let _ = writeln!(
                s,
                "  sigma_t {:08x}: {:08x}",
                sigma_t.to_bits(),
                t.to_bits()
            );
        }
    }

    let _ = writeln!(s, "Dipole::sample_radius(xi_term, xi_radius), stream(4, 0)");
    let mut rng = stream(4, 0);
    for medium in [
        e1_medium(),
        Medium::new(0.01, 0.99, 0.9, 1.3).expect("valid"),
        Medium::new(0.0, 1.0, 0.0, 1.3).expect("valid"),
    ] {
        let dipole = Dipole::new(&medium);
        for _ in 0..3 {
            let r = dipole.sample_radius(unit_f32(&mut rng), unit_f32(&mut rng));
            let _ = writeln!(
                s,
                "  radius {:08x} pdf {:08x} area_pdf {:08x} {:?}",
                r.radius.to_bits(),
                r.pdf.to_bits(),
                r.area_pdf.to_bits(),
                r.term
            );
        }
    }

    let _ = writeln!(s, "refract_in(incident, +z, eta)");
    for (incident, eta) in [
        (Vec3::NEG_Z, 1.3_f32),
        (Vec3::new(0.6, 0.0, -0.8), 1.3),
        (Vec3::new(0.0, 0.28, -0.96), 1.5),
        (Vec3::new(0.8, 0.0, -0.6), 0.8),
    ] {
        let r = refract_in(incident, Vec3::Z, eta);
        let _ = writeln!(
            s,
            "  {} eta {:08x}: dir {} F_t {:08x} F_r {:08x}",
            v3(incident),
            eta.to_bits(),
            v3(r.direction),
            r.transmittance.to_bits(),
            r.specular.to_bits()
        );
    }

    let _ = writeln!(s, "photon_walk on HalfSpace, stream (1, 0)");
    let medium = Medium::new(0.01, 0.99, 0.5, 1.3).expect("valid");
    let (start, _) = PathStart::pencil_beam(medium.eta());
    for method in [
        Method::MonteCarlo,
        Method::Hybrid(SourcePlacement::Paper),
        Method::Hybrid(SourcePlacement::Nearest),
    ] {
        let summary = photon_walk(
            &medium,
            &HalfSpace,
            &WalkConfig::with_method(method),
            &start,
            &mut (),
            &mut stream(1, 0),
        );
        let l = summary.ledger;
        let _ = writeln!(
            s,
            "  {method:?}: events {} reflections {} {:?}\n    ledger incident {:016x} exited {:016x} \
             absorbed {:016x} dipole {:016x} truncated {:016x} roulette {:016x}",
            summary.events,
            summary.reflections,
            summary.outcome,
            l.incident.to_bits(),
            l.exited.to_bits(),
            l.absorbed.to_bits(),
            l.dipole.to_bits(),
            l.truncated.to_bits(),
            l.roulette.to_bits()
        );
    }
    insta::assert_snapshot!("value_stability", s);
}
