//! The photon walk: a path from the light, pure Monte Carlo or hybrid (SPEC §6).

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
