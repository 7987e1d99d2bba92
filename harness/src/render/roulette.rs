//! Shadow-ray roulette (unbiased) on the straight-line connection ([`super::light`]).
//!
//! Deep inside a thick medium almost every connection is attenuated to nothing, yet each
//! costs two rays: the exit ray (step 1) and the visibility ray (step 2). With a
//! transmittance floor T_f > 0 ([`ShadowRoulette`]), the connection plays Russian roulette
//! on both, which leaves its expectation unchanged:
//!
//! * at η = 1 the exit ray is first cast only to the cut-off length s_f = ln(1/T_f)/σt;
//!   if it finds no exit there, e^(−σt s) < T_f and the connection survives with
//!   probability [`ShadowRoulette::SURVIVAL`] (one ξ), weighted by its inverse, and casts
//!   the full ray. (At η ≠ 1 the attenuated length s' can be shorter than s, so s gives no
//!   bound and the full ray is always cast.)
//! * once the exit is known, an attenuation T = F_t e^(−σt s') below T_f survives with
//!   probability T/T_f (one ξ) before the visibility ray is cast, weighted by T_f/T.
//!
//! A surviving connection's weighted value is at most E·T_f/[`ShadowRoulette::SURVIVAL`]
//! (E its unattenuated emission), so the variance it adds is bounded and small. T_f = 0
//! turns the roulette off and draws no ξ.

use sss_kernel::Medium;

/// Russian roulette on the straight connection's rays (module docs, "Shadow-ray
/// roulette"): the transmittance floor T_f.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowRoulette {
    /// T_f in [0, 1): attenuations below it play roulette; 0 turns it off.
    pub floor: f32,
}

impl ShadowRoulette {
    /// Exact connections: no roulette, no ξ drawn.
    pub const OFF: Self = Self { floor: 0.0 };

    /// The default floor, 0.1 (cut-off length ln 10/σt ≈ 2.3 mean free paths). Chosen by
    /// efficiency (BENCHMARKS.md, "Shadow-ray roulette floor"): against 10⁻³, on the thick
    /// bunny anchor the relative RMSE per sample rises by 1.5 % and the instructions per
    /// sample fall by 32 % (pure MC); on the thin bunny 0.9 % and 11 %.
    pub const DEFAULT_FLOOR: f32 = 0.1;

    /// The probability that a connection with no exit within the cut-off survives.
    pub const SURVIVAL: f32 = 0.1;

    /// The roulette with floor `floor`; `None` unless 0 ≤ floor < 1.
    #[must_use]
    pub fn new(floor: f32) -> Option<Self> {
        (0.0..1.0).contains(&floor).then_some(Self { floor })
    }

    /// The exit ray's cut-off length ln(1/T_f)/σt in `medium` (module docs), or +∞ when
    /// the roulette is off, η ≠ 1 (no bound from the straight length) or the length is
    /// not finite.
    #[must_use]
    pub fn cutoff(&self, medium: &Medium) -> f32 {
        if !(self.floor > 0.0) || medium.eta() != 1.0 {
            return f32::INFINITY;
        }
        let s = -libm::logf(self.floor) / medium.sigma_t();
        if s.is_finite() && s > 0.0 {
            s
        } else {
            f32::INFINITY
        }
    }
}

impl ShadowRoulette {
    /// The shadow rays of connections in `medium`: this floor, its cut-off length there
    /// (once per walk, not per connection) and `through` as in [`Lights::transmission`](super::light::Lights::transmission).
    #[must_use]
    pub fn rays(&self, medium: &Medium, through: Option<f32>) -> ShadowRays {
        ShadowRays {
            floor: self.floor,
            cutoff: self.cutoff(medium),
            through,
        }
    }
}

/// A light connection's shadow rays in one channel's medium: the roulette's floor and
/// cut-off length ([`ShadowRoulette::rays`]) and how light that crosses the medium again
/// is treated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowRays {
    /// T_f ([`ShadowRoulette::floor`]).
    pub floor: f32,
    /// [`ShadowRoulette::cutoff`] in the medium.
    pub cutoff: f32,
    /// `Some(σt)`: attenuated through the medium; `None`: blocked.
    pub through: Option<f32>,
}

impl ShadowRays {
    /// Exact connections (no roulette) through a medium that blocks light.
    pub const EXACT: Self = Self {
        floor: 0.0,
        cutoff: f32::INFINITY,
        through: None,
    };
}

impl Default for ShadowRoulette {
    fn default() -> Self {
        Self {
            floor: Self::DEFAULT_FLOOR,
        }
    }
}
