//! E1's tallies: the rings of the radial histogram, the per-chunk sums of per-photon
//! contributions, and the two ways a switched photon's dipole reaches the rings (exact
//! ring integrals for the paper placement, surface samples for the nearest one).

use sss_kernel::dipole::DipolePair;
use sss_kernel::frame::Frame;
use sss_kernel::hybrid::IsotropicSource;
use sss_kernel::rng::{unit_f32, unit_f64};
use sss_kernel::walk::Tally;
use sss_kernel::Vec3;

use super::NEAREST_SAMPLES;
use crate::ledger::LedgerTotals;
use crate::parallel::Merge;

/// The radial histogram: `bins` rings of width `dr` around the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rings {
    /// Ring width Δr (> 0, finite), in the medium's length unit.
    pub dr: f64,
    /// Number of rings (≥ 1).
    pub bins: usize,
}

impl Rings {
    /// The most rings a slab run has (the paper placement costs about two exponentials
    /// per ring per photon).
    pub const MAX_BINS: usize = 100_000;

    /// The ring widths a slab run accepts, in the medium's length unit.
    pub const DR_RANGE: (f64, f64) = (1e-9, 1e9);

    /// Checks the rings: `dr` in [`DR_RANGE`](Self::DR_RANGE), `bins` in
    /// 1..=[`MAX_BINS`](Self::MAX_BINS).
    ///
    /// # Errors
    /// `invalid dr = X: expected ...` or `invalid bins = N: expected ...`.
    pub fn check(&self) -> Result<(), String> {
        if !(self.dr >= Self::DR_RANGE.0 && self.dr <= Self::DR_RANGE.1) {
            return Err(format!(
                "invalid dr = {}: expected a ring width from {:e} to {:e}",
                self.dr,
                Self::DR_RANGE.0,
                Self::DR_RANGE.1
            ));
        }
        if !(1..=Self::MAX_BINS).contains(&self.bins) {
            return Err(format!(
                "invalid bins = {}: expected an integer from 1 to {}",
                self.bins,
                Self::MAX_BINS
            ));
        }
        Ok(())
    }

    /// The inner radius of ring `i`, iΔr (also the outer radius of ring i − 1).
    #[must_use]
    pub fn edge(&self, i: usize) -> f64 {
        i as f64 * self.dr
    }

    /// The centre of ring `i`, (i + ½)Δr.
    #[must_use]
    pub fn centre(&self, i: usize) -> f64 {
        (i as f64 + 0.5) * self.dr
    }

    /// The area of ring `i`, π((i+1)² − i²)Δr² = π(2i + 1)Δr².
    #[must_use]
    pub fn area(&self, i: usize) -> f64 {
        std::f64::consts::PI * (2.0 * i as f64 + 1.0) * self.dr * self.dr
    }

    /// The ring containing radius `r` ≥ 0, `None` beyond the last ring (or for NaN).
    #[must_use]
    pub fn index(&self, r: f64) -> Option<usize> {
        let x = r / self.dr;
        if x >= 0.0 && x < self.bins as f64 {
            Some((x as usize).min(self.bins - 1))
        } else {
            None
        }
    }

    /// The rings whose centres lie in `[lo, hi)`, as an index range (possibly empty).
    #[must_use]
    pub fn within(&self, lo: f64, hi: f64) -> std::ops::Range<usize> {
        let first = (0..self.bins)
            .find(|&i| self.centre(i) >= lo)
            .unwrap_or(self.bins);
        let end = (first..self.bins)
            .find(|&i| self.centre(i) >= hi)
            .unwrap_or(self.bins);
        first..end
    }
}

/// Sums of per-photon contributions: the tally of one chunk, and of a whole run.
#[derive(Clone, Debug, PartialEq)]
pub struct RadialTally {
    /// Photons tallied.
    pub photons: u64,
    /// Σ over photons of each photon's contribution to ring i.
    pub sum: Vec<f64>,
    /// Σ over photons of the square of each photon's contribution to ring i.
    pub sum_sq: Vec<f64>,
    /// Σ of each photon's diffuse reflectance (all radii).
    pub total: f64,
    /// Σ of its squares.
    pub total_sq: f64,
    /// Σ and Σ² of each photon's contribution to each band (rings pooled).
    pub band_sum: Vec<f64>,
    /// See `band_sum`.
    pub band_sum_sq: Vec<f64>,
    /// Σ of scattering events.
    pub events: u64,
    /// Photons that ended truncated.
    pub truncated: u64,
    /// The summed energy ledger.
    pub ledger: LedgerTotals,
}

impl RadialTally {
    /// An empty tally for `bins` rings and `bands` bands.
    #[must_use]
    pub fn new(bins: usize, bands: usize) -> Self {
        Self {
            photons: 0,
            sum: vec![0.0; bins],
            sum_sq: vec![0.0; bins],
            total: 0.0,
            total_sq: 0.0,
            band_sum: vec![0.0; bands],
            band_sum_sq: vec![0.0; bands],
            events: 0,
            truncated: 0,
            ledger: LedgerTotals::default(),
        }
    }
}

impl Merge for RadialTally {
    fn merge(&mut self, other: &Self) {
        self.photons += other.photons;
        for (a, b) in self.sum.iter_mut().zip(&other.sum) {
            *a += b;
        }
        for (a, b) in self.sum_sq.iter_mut().zip(&other.sum_sq) {
            *a += b;
        }
        self.total += other.total;
        self.total_sq += other.total_sq;
        for (a, b) in self.band_sum.iter_mut().zip(&other.band_sum) {
            *a += b;
        }
        for (a, b) in self.band_sum_sq.iter_mut().zip(&other.band_sum_sq) {
            *a += b;
        }
        self.events += other.events;
        self.truncated += other.truncated;
        self.ledger.merge(&other.ledger);
    }
}

/// What one photon's walk reported: its exit, or its isotropic source (the kernel's
/// [`Tally`] for one walk; post-processed after the walk returns).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct PhotonRecord {
    pub(super) exit: Option<(Vec3, f32)>,
    pub(super) source: Option<IsotropicSource>,
}

impl Tally for PhotonRecord {
    fn exit(&mut self, point: Vec3, _direction: Vec3, weight: f32) {
        self.exit = Some((point, weight));
    }
    fn switch(&mut self, source: &IsotropicSource) {
        self.source = Some(*source);
    }
}

/// The exact ring integrals of a unit-power pair centred on the origin:
/// `ring[i] = T(r_i) − T(r_{i+1})` with the tails `T(r) = ∫_r^∞ pair 2πr dr =
/// pair.total() · pair.ccdf(r)` at the ring edges (module docs). `tails` has `bins + 1` entries, `ring` has `bins`.
pub fn ring_integrals(pair: &DipolePair, rings: &Rings, tails: &mut [f64], ring: &mut [f64]) {
    // T(r) = total · P(R ≥ r): the kernel's complementary CDF is accurate in the tail
    // and costs one sqrt and one exp per term (`pair.ring(r, ∞)` is the same integral).
    let total = pair.total();
    for (j, t) in tails.iter_mut().enumerate() {
        *t = total * pair.ccdf(rings.edge(j));
    }
    for (i, c) in ring.iter_mut().enumerate() {
        // Tails decrease with r; clamp a rounding-level negative difference to 0.
        *c = (tails[i] - tails[i + 1]).max(0.0);
    }
}

/// The `nearest` placement's surface samples: [`NEAREST_SAMPLES`] points at radii drawn
/// from the pair's exact radial sampler around the source's centre, uniform in azimuth
/// (in the tangent plane of the centre's normal), each carrying `photon_total / K`.
/// Returns `(ring, value)` pairs with distinct rings (samples beyond the last ring are
/// dropped: they count in `rd_total` only).
pub(super) fn sample_nearest(
    source: &IsotropicSource,
    pair: &DipolePair,
    rings: &Rings,
    photon_total: f64,
    rng: &mut sss_kernel::rng::Stream,
) -> Vec<(usize, f64)> {
    let frame = Frame::from_direction_or_z(source.normal);
    let share = photon_total / NEAREST_SAMPLES as f64;
    let wide = |v: Vec3| [f64::from(v.x), f64::from(v.y), f64::from(v.z)];
    let (centre, t, b) = (
        wide(source.centre),
        wide(frame.tangent),
        wide(frame.bitangent),
    );
    let mut hits: Vec<(usize, f64)> = Vec::with_capacity(NEAREST_SAMPLES);
    for _ in 0..NEAREST_SAMPLES {
        let (xi_term, xi_radius) = (unit_f32(rng), unit_f32(rng));
        let phi = std::f64::consts::TAU * unit_f64(rng);
        let radius = f64::from(pair.sample_radius_only(xi_term, xi_radius));
        let (cos, sin) = (libm::cos(phi) * radius, libm::sin(phi) * radius);
        let point: [f64; 3] = core::array::from_fn(|k| centre[k] + (t[k] * cos + b[k] * sin));
        let distance = libm::sqrt(point[0] * point[0] + point[1] * point[1] + point[2] * point[2]);
        if let Some(i) = rings.index(distance) {
            match hits.iter_mut().find(|(j, _)| *j == i) {
                Some(hit) => hit.1 += share,
                None => hits.push((i, share)),
            }
        }
    }
    hits
}
