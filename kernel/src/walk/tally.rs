//! What a walk reports: the [`Tally`] trait that receives its events, and the
//! [`WalkSummary`] with its energy [`Ledger`].

use glam::Vec3;

use crate::hybrid::IsotropicSource;

/// Receives a walk's events. Every method has an empty default, so a tally implements
/// only what it records (a radial histogram needs `exit` and `switch`; a fuzz check may
/// need none: `()` is a tally).
pub trait Tally {
    /// The path left the medium at `point` (on the surface) with outside propagation
    /// direction `direction` and weight `weight`.
    fn exit(&mut self, point: Vec3, direction: Vec3, weight: f32) {
        let _ = (point, direction, weight);
    }
    /// The path switched to an isotropic source (hybrid only).
    fn switch(&mut self, source: &IsotropicSource) {
        let _ = source;
    }
    /// Weight `weight` was absorbed at the event `point` (implicit capture deposits
    /// w(1 − α) at every event; analog absorption the whole weight once).
    fn absorb(&mut self, point: Vec3, weight: f32) {
        let _ = (point, weight);
    }
    /// Russian roulette at `point` changed the weight from `before` to `after` (0 if the
    /// path was killed).
    fn roulette(&mut self, point: Vec3, before: f32, after: f32) {
        let _ = (point, before, after);
    }
    /// The path reached the event bound at `point` with weight `weight` left.
    fn truncate(&mut self, point: Vec3, weight: f32) {
        let _ = (point, weight);
    }
}

impl Tally for () {}

impl<T: Tally + ?Sized> Tally for &mut T {
    fn exit(&mut self, point: Vec3, direction: Vec3, weight: f32) {
        (**self).exit(point, direction, weight);
    }
    fn switch(&mut self, source: &IsotropicSource) {
        (**self).switch(source);
    }
    fn absorb(&mut self, point: Vec3, weight: f32) {
        (**self).absorb(point, weight);
    }
    fn roulette(&mut self, point: Vec3, before: f32, after: f32) {
        (**self).roulette(point, before, after);
    }
    fn truncate(&mut self, point: Vec3, weight: f32) {
        (**self).truncate(point, weight);
    }
}

/// How a walk ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Left the medium through the surface.
    Exited,
    /// Absorbed (analog absorption).
    Absorbed,
    /// Killed by Russian roulette.
    Rouletted,
    /// Switched to an isotropic source (hybrid).
    Switched,
    /// Reached the event bound.
    Truncated,
}

/// Where one path's weight went, in f64.
///
/// The books balance: `exited + absorbed + dipole + truncated + roulette = incident`, to
/// rounding, for every path. `roulette` is the net weight removed by Russian roulette
/// (the killed weight, minus the weight added to survivors); it is zero in expectation,
/// which is what makes roulette unbiased. `dipole` is w_iso, the power handed to the
/// corrected dipole; the rest of the switching path's weight, w(1 − α'), is booked as
/// absorbed (method §6).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ledger {
    /// w_in, the weight that entered.
    pub incident: f64,
    /// Weight that left through the surface.
    pub exited: f64,
    /// Weight absorbed in the medium.
    pub absorbed: f64,
    /// Weight handed to the dipole (w_iso).
    pub dipole: f64,
    /// Weight left when the path hit the event bound.
    pub truncated: f64,
    /// Net weight removed by roulette (negative when a survivor's boost exceeds it).
    pub roulette: f64,
}

impl Ledger {
    /// `incident − (exited + absorbed + dipole + truncated + roulette)`: 0 to rounding.
    #[must_use]
    pub fn imbalance(&self) -> f64 {
        self.incident - (self.exited + self.absorbed + self.dipole + self.truncated + self.roulette)
    }
}

/// The summary a walk returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkSummary {
    /// Scattering events sampled (p₁, p₂, …), the switching event included.
    pub events: u32,
    /// Boundary reflections (Fresnel or total internal).
    pub reflections: u32,
    /// How the path ended.
    pub outcome: Outcome,
    /// Where its weight went.
    pub ledger: Ledger,
}
