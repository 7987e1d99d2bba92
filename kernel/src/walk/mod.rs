//! The path walks (method §6): pure Monte Carlo and hybrid, from the light ([`photon`]) and
//! from the eye ([`eye`]), generic over the [`Surface`](crate::geometry::Surface), the
//! [`Tally`] and the random-number generator.
//!
//! A walk is one loop over free flights. Each flight either leaves the medium through the
//! surface (probabilistic Fresnel: reflect with probability F_r, else exit) or ends in a
//! scattering event, where the hybrid walk asks the core test and the switch rule, then
//! absorption (implicit with Russian roulette, or analog) and a Henyey-Greenstein sample.
//! Every loop is bounded by [`WalkConfig::max_events`].

pub mod eye;
mod path;
pub mod photon;
pub mod tally;

pub use eye::{
    eye_walk, Connection, EyeSummary, Handoff, Irradiance, LightSample, PlanarHandoff, ProbeHandoff,
};
pub use photon::photon_walk;
pub use tally::{Ledger, Outcome, Tally, WalkSummary};

use glam::Vec3;

use crate::fresnel;
use crate::geometry::SurfacePoint;
use crate::hybrid::SourcePlacement;

/// Which estimator a walk runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// Pure Monte Carlo: the path runs until it leaves, is absorbed or is truncated.
    #[default]
    MonteCarlo,
    /// The hybrid method: Monte Carlo until the switch rule fires, then an isotropic
    /// source with its corrected dipole, placed as given.
    Hybrid(SourcePlacement),
}

/// How absorption is applied at a scattering event.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Absorption {
    /// Implicit capture: w ← w·α at each event, with Russian roulette below the threshold
    /// (MCML's scheme; the default).
    #[default]
    Implicit,
    /// Analog: the path is absorbed with probability 1 − α at each event and otherwise
    /// keeps its weight (E2's pure Monte Carlo).
    Analog,
}

/// The knobs of a walk (method §6, "Path bounds").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkConfig {
    /// Pure Monte Carlo or hybrid.
    pub method: Method,
    /// Implicit (with roulette) or analog absorption.
    pub absorption: Absorption,
    /// The most scattering events, and separately the most boundary reflections, a path
    /// may make; a path that reaches either ends as [`Outcome::Truncated`].
    pub max_events: u32,
    /// Roulette plays when the weight falls below this fraction of the starting weight
    /// (MCML's WEIGHT, 1e-4).
    pub roulette_threshold: f32,
    /// The probability that a path survives roulette, its weight divided by it (MCML's
    /// CHANCE, 0.1). Values outside (0, 1] are treated as 0.1.
    pub roulette_survival: f32,
}

impl Default for WalkConfig {
    fn default() -> Self {
        Self {
            method: Method::MonteCarlo,
            absorption: Absorption::Implicit,
            max_events: 100_000,
            roulette_threshold: 1e-4,
            roulette_survival: 0.1,
        }
    }
}

impl WalkConfig {
    /// The default configuration with the given method.
    #[must_use]
    pub fn with_method(method: Method) -> Self {
        Self {
            method,
            ..Self::default()
        }
    }
}

/// Where and how a path starts inside the medium: the entry point x_e on the surface with
/// its outward normal, the (refracted) propagation direction into the medium, and the
/// weight that got in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathStart {
    /// x_e and the outward normal there (`distance` unused).
    pub entry: SurfacePoint,
    /// Unit propagation direction inside the medium (pointing in: `direction · normal <
    /// 0`).
    pub direction: Vec3,
    /// The weight that entered, w_in (after the entry's Fresnel transmittance).
    pub weight: f32,
}

impl PathStart {
    /// E1's pencil beam: light along −z at normal incidence on the half-space z ≤ 0
    /// ([`crate::geometry::HalfSpace`]), entering at the origin (outward normal +z) through
    /// a boundary of relative index `eta`. Returns the start (direction and weight from
    /// [`refract_in`]) and the specular fraction F_r that does not get in.
    #[must_use]
    #[inline]
    pub fn pencil_beam(eta: f32) -> (Self, f32) {
        let entry = refract_in(Vec3::NEG_Z, Vec3::Z, eta);
        let start = Self {
            entry: SurfacePoint {
                point: Vec3::ZERO,
                normal: Vec3::Z,
                distance: 0.0,
            },
            direction: entry.direction,
            weight: entry.transmittance,
        };
        (start, entry.specular)
    }
}

/// How light arriving from outside along `incident` (unit, `incident · normal < 0`)
/// enters through a smooth boundary with outward unit `normal` and relative index η:
/// the refracted direction, the transmitted fraction F_t(η, cos_i) and the specular
/// fraction F_r = 1 − F_t (method §4; MCML's deterministic specular term).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refraction {
    /// Unit propagation direction inside the medium.
    pub direction: Vec3,
    /// F_t(η, cos_i), the weight factor of the path that gets in.
    pub transmittance: f32,
    /// F_r(η, cos_i), reflected specularly at the surface.
    pub specular: f32,
}

/// Refraction of outside light into the medium (see [`Refraction`]).
///
/// Light arriving from outside can never be totally reflected (η > 1 is the denser side
/// only when entering); for η < 1 beyond the critical angle, or for a direction that does
/// not point into the surface, it returns a transmittance of 0 and the mirror direction
/// reflected into the medium side is not defined, so `direction` is `-normal`.
#[must_use]
pub fn refract_in(incident: Vec3, normal: Vec3, eta: f32) -> Refraction {
    let cos_i = -incident.dot(normal);
    let terms = fresnel::fresnel_dielectric(eta, cos_i);
    match fresnel::refract(incident, normal, eta) {
        Some(direction) if cos_i > 0.0 && terms.reflectance < 1.0 => Refraction {
            direction,
            transmittance: 1.0 - terms.reflectance,
            specular: terms.reflectance,
        },
        _ => Refraction {
            direction: -normal,
            transmittance: 0.0,
            specular: 1.0,
        },
    }
}
