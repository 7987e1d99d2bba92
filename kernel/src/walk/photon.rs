//! The photon walk: a path from the light, pure Monte Carlo or hybrid (method §6).

use rand_core::Rng;

use super::{path, PathStart, Tally, WalkConfig, WalkSummary};
use crate::geometry::Surface;
use crate::medium::Medium;

/// Traces one photon that entered the medium as `start` says, reporting to `tally`.
///
/// Pure Monte Carlo (`config.method`) runs free flights, probabilistic Fresnel at the
/// boundary and Henyey-Greenstein scattering until the photon leaves, is absorbed or
/// rouletted, or reaches `config.max_events` (truncated, reported, never silent). Hybrid
/// also stops at the switch rule and hands w_iso to the corrected dipole through
/// [`Tally::switch`]. Draws only from `rng`: give each photon its own stream
/// ([`crate::rng::stream`]) and results do not depend on the thread count.
///
/// Per event it draws, in order: the flight ξ, then the Fresnel ξ if the flight reached
/// the boundary and 0 < F_r < 1, or, at a scattering event, the roulette ξ (implicit
/// absorption below the threshold) or the absorption ξ (analog), then the two phase ξ
/// (cos θ and azimuth, from one 64-bit output by [`crate::rng::unit_f32_pair`]).
///
/// Returns the events, the outcome and the energy [`Ledger`](super::Ledger), which
/// balances to rounding. A non-finite or negative start weight is treated as 0.
///
/// # Example
/// The total diffuse reflectance of a half-space of albedo 0.99 under a normally incident
/// pencil beam, by pure Monte Carlo with a tally that counts the exits; with η = 1 and
/// isotropic scattering its exact value is 1 − H(1)·sqrt(1 − α) = 0.7527 (Chandrasekhar's
/// H-function).
///
/// ```
/// use sss_kernel::geometry::HalfSpace;
/// use sss_kernel::walk::{photon_walk, Outcome, PathStart, Tally, WalkConfig};
/// use sss_kernel::{rng, Medium, Vec3};
///
/// #[derive(Default)]
/// struct Exits {
///     count: u32,
///     weight: f64,
/// }
///
/// impl Tally for Exits {
///     fn exit(&mut self, _point: Vec3, _direction: Vec3, weight: f32) {
///         self.count += 1;
///         self.weight += f64::from(weight);
///     }
/// }
///
/// let medium = Medium::new(0.01, 0.99, 0.0, 1.0)?; // σa, σs, g, η
/// let (start, _) = PathStart::pencil_beam(medium.eta());
/// let config = WalkConfig::default(); // pure Monte Carlo, implicit absorption
/// let photons = 1_000;
/// let mut exits = Exits::default();
/// let (mut exited, mut left) = (0.0, 0);
/// for photon in 0..photons {
///     // Photon k draws from its own stream: the result does not depend on the order.
///     let mut stream = rng::stream(1, photon);
///     let summary = photon_walk(
///         &medium,
///         &HalfSpace,
///         &config,
///         &start,
///         &mut exits,
///         &mut stream,
///     );
///     assert!(summary.ledger.imbalance().abs() < 1e-12);
///     exited += summary.ledger.exited;
///     left += u32::from(summary.outcome == Outcome::Exited);
/// }
/// // The tally saw what the ledgers booked.
/// assert_eq!((exits.count, exits.weight), (left, exited));
/// let reflectance = exits.weight / photons as f64;
/// assert!((reflectance - 0.7527).abs() < 0.03, "{reflectance}");
/// # Ok::<(), sss_kernel::MediumError>(())
/// ```
pub fn photon_walk<S, T, R>(
    medium: &Medium,
    surface: &S,
    config: &WalkConfig,
    start: &PathStart,
    tally: &mut T,
    rng: &mut R,
) -> WalkSummary
where
    S: Surface + ?Sized,
    T: Tally + ?Sized,
    R: Rng + ?Sized,
{
    path::trace(
        medium,
        surface,
        config,
        start,
        tally,
        rng,
        |_, _, _, _| {},
        |_, _| {},
    )
}
