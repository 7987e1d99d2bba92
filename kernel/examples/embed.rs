//! Embedding the kernel: total diffuse reflectance of a half-space by the hybrid method,
//! with a tally of twelve lines. Run with `cargo run --release -p sss-kernel --example embed`.

use sss_kernel::dipole::Dipole;
use sss_kernel::geometry::HalfSpace;
use sss_kernel::hybrid::{IsotropicSource, SourcePlacement};
use sss_kernel::walk::{photon_walk, Method, PathStart, Tally, WalkConfig};
use sss_kernel::{rng, Medium, MediumError, Vec3};

/// Diffuse reflectance: Monte Carlo exits plus the dipole's share of every switch.
struct Reflectance<'a> {
    dipole: &'a Dipole,
    total: f64,
}

impl Tally for Reflectance<'_> {
    fn exit(&mut self, _point: Vec3, _direction: Vec3, weight: f32) {
        self.total += f64::from(weight);
    }
    fn switch(&mut self, source: &IsotropicSource) {
        // w_iso times the corrected dipole's total reflectance (method §6)
        self.total += f64::from(source.weight) * source.dipole(self.dipole).total();
    }
}

fn main() -> Result<(), MediumError> {
    let medium = Medium::new(0.01, 0.99, 0.0, 1.0)?; // σa, σs, g, η
    let dipole = Dipole::new(&medium);
    let (start, _) = PathStart::pencil_beam(medium.eta());
    let config = WalkConfig::with_method(Method::Hybrid(SourcePlacement::Paper));
    let mut tally = Reflectance {
        dipole: &dipole,
        total: 0.0,
    };
    let photons = 100_000;
    let mut events = 0_u64;
    for photon in 0..photons {
        let mut stream = rng::stream(1, photon);
        let summary = photon_walk(
            &medium,
            &HalfSpace,
            &config,
            &start,
            &mut tally,
            &mut stream,
        );
        events += u64::from(summary.events);
    }
    println!(
        "hybrid: total diffuse reflectance {:.4}, {:.2} events per photon; Jensen dipole: {:.4}",
        tally.total / photons as f64,
        events as f64 / photons as f64,
        dipole.rd_total()
    );
    Ok(())
}
