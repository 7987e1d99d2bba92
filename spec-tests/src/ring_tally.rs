//! A radial ring histogram for E1 (method §9): a pencil beam at normal incidence on the
//! half-space, the diffuse reflectance R(r) per unit area per incident photon in rings of
//! width Δr around the beam, by pure Monte Carlo and by the hybrid method.
//!
//! Kept here, not taken from the harness, so that the snapshot tests depend on the kernel
//! alone. Photon exits add their weight to the ring of their exit point. A hybrid switch
//! adds `w_iso` times the corrected dipole: for the `paper` placement, whose dipole is
//! centred on the entry point (the beam axis), exactly, ring by ring, with
//! [`DipolePair::ring`]; for `nearest`, whose dipole is centred elsewhere, by sampling
//! [`RingTally::NEAREST_SAMPLES`] surface points exactly from its radial profile (method
//! §5) from a stream of the tally's own, each carrying `w_iso · total / samples`.

use sss_kernel::dipole::{Dipole, DipolePair};
use sss_kernel::frame::Frame;
use sss_kernel::geometry::HalfSpace;
use sss_kernel::hybrid::{IsotropicSource, SourcePlacement};
use sss_kernel::rng::{stream, unit_f32, Stream};
use sss_kernel::walk::{photon_walk, Method, Outcome, PathStart, Tally, WalkConfig};
use sss_kernel::{Medium, Vec3};

/// The ring histogram: exits and dipole contributions by ring, with their totals.
#[derive(Clone, Debug)]
pub struct RingTally {
    dipole: Dipole,
    placement: Option<SourcePlacement>,
    width: f64,
    /// Exit weight per ring, [k·Δr, (k + 1)·Δr).
    pub exits: Vec<f64>,
    /// Exit weight beyond the last ring.
    pub exits_beyond: f64,
    /// Dipole (hybrid) weight per ring.
    pub dipole_rings: Vec<f64>,
    /// Dipole weight beyond the last ring.
    pub dipole_beyond: f64,
    /// Σ w_iso · pair.total(): the hybrid's dipole reflectance over the whole plane.
    pub dipole_total: f64,
    /// Σ w_iso, the weight handed to the dipole.
    pub handed_over: f64,
    rng: Stream,
}

impl RingTally {
    /// Surface points sampled per switch for the `nearest` placement.
    pub const NEAREST_SAMPLES: u32 = 4;
    /// Seed of the tally's own streams (for the `nearest` sampling).
    const SEED: u64 = 0x5eed_0000_0000_e1e1;

    /// An empty histogram of `rings` rings of width `width` for `medium`'s dipole;
    /// `placement` is the hybrid's (None for pure Monte Carlo).
    #[must_use]
    pub fn new(
        medium: &Medium,
        placement: Option<SourcePlacement>,
        rings: usize,
        width: f64,
    ) -> Self {
        Self {
            dipole: Dipole::new(medium),
            placement,
            width,
            exits: vec![0.0; rings],
            exits_beyond: 0.0,
            dipole_rings: vec![0.0; rings],
            dipole_beyond: 0.0,
            dipole_total: 0.0,
            handed_over: 0.0,
            rng: stream(Self::SEED, 0),
        }
    }

    /// Starts photon `index`: reseeds the tally's own stream so that its samples depend
    /// only on the photon.
    pub fn begin_photon(&mut self, index: u64) {
        self.rng = stream(Self::SEED, index);
    }

    /// The ring index of a surface point, or None beyond the last ring.
    fn ring_of(&self, point: Vec3) -> Option<usize> {
        let r = f64::from(point.x).hypot(f64::from(point.y));
        let k = (r / self.width).floor();
        (k < self.exits.len() as f64).then_some(k as usize)
    }

    fn add_exact(&mut self, pair: &DipolePair, weight: f64) {
        for k in 0..self.dipole_rings.len() {
            let (r_a, r_b) = (k as f64 * self.width, (k + 1) as f64 * self.width);
            self.dipole_rings[k] += weight * pair.ring(r_a, r_b);
        }
        let r_max = self.dipole_rings.len() as f64 * self.width;
        self.dipole_beyond += weight * pair.ring(r_max, f64::INFINITY);
    }

    fn add_sampled(&mut self, pair: &DipolePair, source: &IsotropicSource, weight: f64) {
        let frame = Frame::from_normal(source.normal);
        let share = weight * pair.total() / f64::from(Self::NEAREST_SAMPLES);
        for _ in 0..Self::NEAREST_SAMPLES {
            let (xi_term, xi_radius, xi_phi) = (
                unit_f32(&mut self.rng),
                unit_f32(&mut self.rng),
                unit_f32(&mut self.rng),
            );
            let r = pair.sample_radius(xi_term, xi_radius).radius;
            // libm, as the kernel does, so that the snapshot is the same on every target.
            let (sin_phi, cos_phi) = libm::sincosf(std::f32::consts::TAU * xi_phi);
            let point = source.centre + frame.to_world(Vec3::new(r * cos_phi, r * sin_phi, 0.0));
            match self.ring_of(point) {
                Some(k) => self.dipole_rings[k] += share,
                None => self.dipole_beyond += share,
            }
        }
    }
}

impl Tally for RingTally {
    fn exit(&mut self, point: Vec3, _: Vec3, weight: f32) {
        match self.ring_of(point) {
            Some(k) => self.exits[k] += f64::from(weight),
            None => self.exits_beyond += f64::from(weight),
        }
    }

    fn switch(&mut self, source: &IsotropicSource) {
        let pair = source.dipole(&self.dipole);
        let weight = f64::from(source.weight);
        self.handed_over += weight;
        self.dipole_total += weight * pair.total();
        match self.placement {
            Some(SourcePlacement::Paper) => {
                // Centred on the entry point, which is on the beam axis: exact rings.
                assert_eq!(source.centre, Vec3::ZERO, "paper dipole off the beam axis");
                self.add_exact(&pair, weight);
            }
            _ => self.add_sampled(&pair, source, weight),
        }
    }
}

/// An E1 run: the histogram, with the walk statistics.
#[derive(Clone, Debug)]
pub struct E1Run {
    /// The medium.
    pub medium: Medium,
    /// The walk's method.
    pub method: Method,
    /// Photons traced.
    pub photons: u64,
    /// The global seed (photon k uses `stream(seed, k)`).
    pub seed: u64,
    /// The specular reflectance F_r at normal incidence, ((η − 1)/(η + 1))².
    pub specular: f64,
    /// The histogram.
    pub tally: RingTally,
    /// Σ scattering events over all photons.
    pub events: u64,
    /// Photons per outcome: exited, absorbed, rouletted, switched, truncated.
    pub outcomes: [u64; 5],
    /// Σ exited weight.
    pub exited: f64,
    /// Σ |ledger imbalance| over all photons.
    pub imbalance: f64,
}

/// Traces `photons` photons of E1 (normal incidence at the origin of the half-space,
/// photon k on `stream(seed, k)`) with `config`, into `rings` rings of width `width`.
#[must_use]
pub fn run_e1(
    medium: &Medium,
    config: &WalkConfig,
    photons: u64,
    seed: u64,
    rings: usize,
    width: f64,
) -> E1Run {
    let placement = match config.method {
        Method::MonteCarlo => None,
        Method::Hybrid(p) => Some(p),
    };
    let (start, specular) = PathStart::pencil_beam(medium.eta());
    let mut tally = RingTally::new(medium, placement, rings, width);
    let (mut events, mut outcomes, mut exited, mut imbalance) = (0, [0; 5], 0.0, 0.0);
    for k in 0..photons {
        tally.begin_photon(k);
        let summary = photon_walk(
            medium,
            &HalfSpace,
            config,
            &start,
            &mut tally,
            &mut stream(seed, k),
        );
        events += u64::from(summary.events);
        outcomes[match summary.outcome {
            Outcome::Exited => 0,
            Outcome::Absorbed => 1,
            Outcome::Rouletted => 2,
            Outcome::Switched => 3,
            Outcome::Truncated => 4,
        }] += 1;
        exited += summary.ledger.exited;
        imbalance += summary.ledger.imbalance().abs();
    }
    E1Run {
        medium: *medium,
        method: config.method,
        photons,
        seed,
        specular: f64::from(specular),
        tally,
        events,
        outcomes,
        exited,
        imbalance,
    }
}

/// `{:.9e}` with the f64's bit pattern.
fn with_bits(x: f64) -> String {
    format!("{x:.9e} (0x{:016x})", x.to_bits())
}

impl E1Run {
    /// The table as text: header, totals (with f64 bit patterns), then one line per ring
    /// with R(r) = weight / (photons · ring area) for Monte Carlo exits, the dipole, and
    /// their sum.
    #[must_use]
    pub fn render(&self) -> String {
        use std::fmt::Write as _;
        let m = &self.medium;
        let t = &self.tally;
        let n = self.photons as f64;
        let method = match self.method {
            Method::MonteCarlo => "monte carlo".to_owned(),
            Method::Hybrid(p) => format!("hybrid, {} placement", p.name()),
        };
        let mut s = String::new();
        let _ = writeln!(
            s,
            "E1 half-space, pencil beam at normal incidence; {method}\n\
             sigma_a = {:e} (0x{:08x}), sigma_s = {:e} (0x{:08x}), g = {}, eta = {}\n\
             photons = {}, seed = {}, rings = {} x {}",
            m.sigma_a(),
            m.sigma_a().to_bits(),
            m.sigma_s(),
            m.sigma_s().to_bits(),
            m.g(),
            m.eta(),
            self.photons,
            self.seed,
            t.exits.len(),
            t.width
        );
        let exit_total = t.exits.iter().sum::<f64>() + t.exits_beyond;
        let _ = writeln!(s, "specular reflectance = {}", with_bits(self.specular));
        let _ = writeln!(s, "exited / photon      = {}", with_bits(exit_total / n));
        let _ = writeln!(s, "ledger exited / ph.  = {}", with_bits(self.exited / n));
        let _ = writeln!(s, "handed over / photon = {}", with_bits(t.handed_over / n));
        let _ = writeln!(
            s,
            "dipole / photon      = {}",
            with_bits(t.dipole_total / n)
        );
        let _ = writeln!(
            s,
            "diffuse / photon     = {}",
            with_bits((exit_total + t.dipole_total) / n)
        );
        let _ = writeln!(
            s,
            "beyond last ring     = exits {}, dipole {}",
            with_bits(t.exits_beyond / n),
            with_bits(t.dipole_beyond / n)
        );
        let _ = writeln!(
            s,
            "events / photon      = {}",
            with_bits(self.events as f64 / n)
        );
        let [ex, ab, ro, sw, tr] = self.outcomes;
        let _ = writeln!(
            s,
            "outcomes: exited {ex}, absorbed {ab}, rouletted {ro}, switched {sw}, truncated {tr}"
        );
        let _ = writeln!(s, "sum |ledger imbalance| = {:.3e}", self.imbalance);
        let _ = writeln!(
            s,
            "ring  r_a   r_b   R_mc(r)          R_dipole(r)      R(r)"
        );
        for k in 0..t.exits.len() {
            let (r_a, r_b) = (k as f64 * t.width, (k + 1) as f64 * t.width);
            let area = std::f64::consts::PI * (r_b * r_b - r_a * r_a) * n;
            let (mc, dip) = (t.exits[k] / area, t.dipole_rings[k] / area);
            let _ = writeln!(
                s,
                "{k:>4}  {r_a:<4.1}  {r_b:<4.1}  {mc:.9e}  {dip:.9e}  {:.9e}",
                mc + dip
            );
        }
        s
    }
}
