//! The kernel-walk benchmark (BENCHMARKS.md, "Kernel walk"): photons on E1 (a
//! half-space, normal incidence, η = 1, σt = 1), pure Monte Carlo or hybrid, one thread,
//! implicit capture with MCML's roulette (weight 1e-4, survival 0.1).
//!
//! ```text
//! cargo build --release -p sss-kernel --example walk_perf
//! target/release/examples/walk_perf <σs/σa> <g> mc|hybrid|hybrid-dipole <photons>
//! valgrind --tool=callgrind target/release/examples/walk_perf 100 0 mc 20000
//! ```
//!
//! Prints the total reflectance with its standard error, the scattering events (exact, for
//! instructions per event under callgrind) and photons and events per second (wall clock,
//! noisy on a shared machine). `SEED` in the environment sets the global seed (default 1);
//! photon i draws from `rng::stream(SEED, i)`. `hybrid-dipole` adds `sss bench`'s per-switch
//! dipole work to the hybrid walk.

use std::time::Instant;

use sss_kernel::dipole::Dipole;
use sss_kernel::geometry::HalfSpace;
use sss_kernel::hybrid::{IsotropicSource, SourcePlacement};
use sss_kernel::walk::{photon_walk, Method, PathStart, Tally, WalkConfig};
use sss_kernel::{rng, Medium, Vec3};

/// Weight that leaves, plus w_iso at a switch; the source itself is kept for the
/// `hybrid-dipole` mode.
struct Weight(f64, Option<IsotropicSource>);

impl Tally for Weight {
    fn exit(&mut self, _: Vec3, _: Vec3, weight: f32) {
        self.0 += f64::from(weight);
    }
    fn switch(&mut self, source: &IsotropicSource) {
        self.0 += f64::from(source.weight);
        self.1 = Some(*source);
    }
}

/// One photon on its own stream, in a function of its own: the walk is compiled as a
/// caller compiles it, with the configuration and the start known only at run time, and
/// its code does not depend on what else `main` holds. (Inlined into `main`, the walk's
/// instruction count moved by 9 % when `main` gained the hybrid-dipole mode.)
#[inline(never)]
fn walk_one(
    medium: &Medium,
    config: &WalkConfig,
    start: &PathStart,
    tally: &mut Weight,
    seed: u64,
    i: u64,
) -> (sss_kernel::walk::WalkSummary, rng::Stream) {
    let mut rng = rng::stream(seed, i);
    (
        photon_walk(medium, &HalfSpace, config, start, tally, &mut rng),
        rng,
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 5 {
        eprintln!("usage: walk_perf <sigma_s/sigma_a> <g> mc|hybrid|hybrid-dipole <photons>");
        std::process::exit(2);
    }
    let ratio: f32 = args[1].parse().expect("σs/σa");
    let g: f32 = args[2].parse().expect("g");
    let with_dipole = args[3] == "hybrid-dipole";
    let hybrid = args[3] == "hybrid" || with_dipole;
    let photons: u64 = args[4].parse().expect("photons");
    let seed: u64 = std::env::var("SEED").map_or(1, |v| v.parse().expect("SEED"));

    let medium = Medium::new(1.0 / (1.0 + ratio), ratio / (1.0 + ratio), g, 1.0).expect("medium");
    let (start, _) = PathStart::pencil_beam(1.0);
    let config = WalkConfig::with_method(if hybrid {
        Method::Hybrid(SourcePlacement::Paper)
    } else {
        Method::MonteCarlo
    });

    let dipole = Dipole::new(&medium);
    let mut tally = Weight(0.0, None);
    let mut radius_sum = 0.0_f64;
    let (mut events, mut sum, mut sum2) = (0_u64, 0.0_f64, 0.0_f64);
    let t0 = Instant::now();
    for i in 0..photons {
        let before = tally.0;
        let (summary, mut rng) = walk_one(&medium, &config, &start, &mut tally, seed, i);
        if let (true, Some(source)) = (with_dipole, tally.1.take()) {
            // What `sss bench` does per switch: the corrected pair, its total and one
            // exact radius sample.
            let pair = source.dipole(&dipole);
            let (xi_term, xi_radius) = rng::unit_f32_pair(&mut rng);
            let radius = pair.sample_radius_only(xi_term, xi_radius);
            radius_sum += pair.total() * f64::from(radius);
        }
        events += u64::from(summary.events);
        let w = tally.0 - before;
        sum += w;
        sum2 += w * w;
    }
    let seconds = t0.elapsed().as_secs_f64();
    let n = photons as f64;
    let mean = sum / n;
    let stderr = libm::sqrt((sum2 / n - mean * mean) / (n - 1.0));
    println!("R {mean:.6} +- {stderr:.6}");
    println!("events {events}");
    if with_dipole {
        println!("radius sum {radius_sum:.6}");
    }
    println!(
        "ratio {ratio} g {g} {}: {:.0} photons/s, {:.2} events/photon, {:.1} M events/s",
        args[3],
        n / seconds,
        events as f64 / n,
        events as f64 / seconds / 1e6
    );
}
