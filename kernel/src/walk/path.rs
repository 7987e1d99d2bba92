//! The one loop both walks share: free flight, boundary, event, core test and switch,
//! absorption and roulette, phase-function sample.

use glam::Vec3;
use rand_core::Rng;

use super::{Absorption, Ledger, Method, Outcome, PathStart, Tally, WalkConfig, WalkSummary};
use crate::flight::sample_free_flight_bits;
use crate::frame::unit_or_z;
use crate::fresnel::{fresnel_dielectric, reflect, transmitted, unit_cosine};
use crate::geometry::Surface;
use crate::hybrid::{isotropic_source_position, isotropic_weight, IsotropicSource, SwitchRule};
use crate::medium::Medium;
use crate::phase::HgScatter;
use crate::rng::unit_f32;

/// Traces one path. `on_scatter(rng, point, incoming, weight)` runs at every scattering
/// event that does not switch, before absorption, with the weight that arrived there
/// (the eye walk's next-event estimation); `on_switch(rng, source)` runs once at a switch
/// (the eye walk's hand-off).
#[allow(clippy::too_many_arguments)] // the walk's inputs, its two outputs and two hooks
#[inline]
pub(crate) fn trace<S, T, R, Scatter, Switch>(
    medium: &Medium,
    surface: &S,
    config: &WalkConfig,
    start: &PathStart,
    tally: &mut T,
    rng: &mut R,
    on_scatter: Scatter,
    on_switch: Switch,
) -> WalkSummary
where
    S: Surface + ?Sized,
    T: Tally + ?Sized,
    R: Rng + ?Sized,
    Scatter: FnMut(&mut R, Vec3, Vec3, f32),
    Switch: FnMut(&mut R, &IsotropicSource),
{
    // One loop per method: a pure Monte Carlo loop carries no switch rule, core depth or
    // previous event, so it keeps more of its state in registers across the per-event
    // libm calls (which clobber every vector register). 9–11 % fewer instructions per MC
    // event in `sss slab`, the same bits; about 10 KB more flash on a Cortex-M4F.
    match config.method {
        Method::MonteCarlo => trace_as::<false, _, _, _, _, _>(
            medium, surface, config, start, tally, rng, on_scatter, on_switch,
        ),
        Method::Hybrid(_) => trace_as::<true, _, _, _, _, _>(
            medium, surface, config, start, tally, rng, on_scatter, on_switch,
        ),
    }
}

/// [`trace`] for one method: `HYBRID` is whether `config.method` is [`Method::Hybrid`].
#[allow(clippy::too_many_arguments)]
fn trace_as<const HYBRID: bool, S, T, R, Scatter, Switch>(
    medium: &Medium,
    surface: &S,
    config: &WalkConfig,
    start: &PathStart,
    tally: &mut T,
    rng: &mut R,
    mut on_scatter: Scatter,
    mut on_switch: Switch,
) -> WalkSummary
where
    S: Surface + ?Sized,
    T: Tally + ?Sized,
    R: Rng + ?Sized,
    Scatter: FnMut(&mut R, Vec3, Vec3, f32),
    Switch: FnMut(&mut R, &IsotropicSource),
{
    let sigma_t = medium.sigma_t();
    let albedo = medium.albedo();
    // Exactly isotropic (g = ±0.0) only: any g ≠ 0 goes through the HG sampler.
    let phase = HgScatter::new(medium.g());
    let inv_eta = 1.0 / medium.eta();
    let matched = medium.eta() == 1.0;
    let core_depth = medium.core_depth();
    let survival = if config.roulette_survival > 0.0 && config.roulette_survival <= 1.0 {
        config.roulette_survival
    } else {
        0.1
    };
    let inv_survival = 1.0 / survival;

    let mut position = start.entry.point;
    let mut direction = start.direction;
    let mut weight = if start.weight.is_finite() && start.weight > 0.0 {
        start.weight
    } else {
        0.0
    };
    let roulette_weight = weight * config.roulette_threshold;
    let mut ledger = Ledger {
        incident: f64::from(weight),
        ..Ledger::default()
    };
    let mut rule = SwitchRule::new();
    let mut previous_event = position;
    let mut events = 0_u32;
    let mut reflections = 0_u32;

    let outcome = loop {
        if events >= config.max_events || reflections >= config.max_events {
            tally.truncate(position, weight);
            ledger.truncated += f64::from(weight);
            break Outcome::Truncated;
        }
        let distance = sample_free_flight_bits(sigma_t, rng.next_u32());

        if let Some(hit) = surface.intersect(position, direction, distance) {
            // Probabilistic Fresnel (method §4): reflect with F_r(1/η, cos_i), else leave.
            let cos_i = direction.dot(hit.normal);
            let (reflects, outside) = if matched {
                (false, direction)
            } else {
                let terms = fresnel_dielectric(inv_eta, cos_i);
                let reflectance = terms.reflectance;
                let reflects =
                    reflectance >= 1.0 || (reflectance > 0.0 && unit_f32(rng) < reflectance);
                let outside = if reflects {
                    direction
                } else {
                    // Refract with the terms just computed (the exit's incident-side normal
                    // is −n). Out of a dense medium this rounds |d| by up to ~1e-6:
                    // renormalise (no sqrt when it is already unit within 2⁻²¹).
                    unit_or_z(transmitted(
                        direction,
                        -hit.normal,
                        unit_cosine(cos_i),
                        inv_eta,
                        terms.cos_t,
                    ))
                };
                (reflects, outside)
            };
            if reflects {
                position = hit.point;
                // Each reflection rounds |d| by up to ~4e-7; keep it unit across many.
                direction = unit_or_z(reflect(direction, hit.normal));
                rule.boundary();
                reflections += 1;
                continue;
            }
            tally.exit(hit.point, outside, weight);
            ledger.exited += f64::from(weight);
            break Outcome::Exited;
        }

        position += direction * distance;
        events += 1;

        if let (true, Method::Hybrid(placement)) = (HYBRID, config.method) {
            let in_core = surface.ball_is_free(position, core_depth);
            if rule.event(in_core) {
                // p_{m+1} and p_m both in the core: the path becomes an isotropic source.
                let p_iso =
                    isotropic_source_position(previous_event, direction, medium.transport_mfp());
                let w_iso = isotropic_weight(weight, medium.reduced_albedo());
                let source = IsotropicSource::place(
                    placement,
                    surface,
                    medium,
                    p_iso,
                    start.entry,
                    w_iso,
                    events - 1,
                );
                tally.switch(&source);
                on_switch(rng, &source);
                ledger.dipole += f64::from(w_iso);
                ledger.absorbed += f64::from(weight) - f64::from(w_iso);
                break Outcome::Switched;
            }
        }

        on_scatter(rng, position, direction, weight);

        match config.absorption {
            Absorption::Implicit => {
                let absorbed = weight * (1.0 - albedo);
                let kept = weight - absorbed;
                tally.absorb(position, absorbed);
                ledger.absorbed += f64::from(weight) - f64::from(kept);
                weight = kept;
                if weight < roulette_weight {
                    let before = weight;
                    if unit_f32(rng) < survival {
                        weight = before * inv_survival;
                        ledger.roulette -= f64::from(weight) - f64::from(before);
                        tally.roulette(position, before, weight);
                    } else {
                        ledger.roulette += f64::from(before);
                        tally.roulette(position, before, 0.0);
                        break Outcome::Rouletted;
                    }
                }
            }
            Absorption::Analog => {
                if unit_f32(rng) >= albedo {
                    tally.absorb(position, weight);
                    ledger.absorbed += f64::from(weight);
                    break Outcome::Absorbed;
                }
            }
        }

        previous_event = position;
        // Both phase ξ from one 64-bit output (the pair of rng::unit_f32_pair); at g = 0
        // exactly the new direction does not depend on the old one (no frame).
        direction = phase.scatter_bits(direction, rng.next_u64());
    };

    WalkSummary {
        events,
        reflections,
        outcome,
        ledger,
    }
}
