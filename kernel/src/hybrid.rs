//! The hybrid method of Li, Pellacini & Torrance 2005 (method §6): the switch rule that
//! ends a Monte Carlo path once it has entered the isotropic core region, the isotropic
//! source that replaces it (p_iso, w_iso), the two source placements, and the corrected
//! dipole R_da that carries the source's light back to the surface.

use glam::Vec3;

use crate::dipole::{Dipole, DipolePair};
use crate::geometry::{Surface, SurfacePoint};
use crate::medium::Medium;

/// The switch rule of method §6 as a two-state machine.
///
/// Feed it every scattering event p₁, p₂, … with [`SwitchRule::event`] ("is this event in
/// the core?") and every boundary reflection with [`SwitchRule::boundary`]. It answers
/// `true` at event p_{m+1} when p_{m+1} and p_m are both in the core with no boundary
/// interaction between them. The entry point p₀ is never in the core, so the earliest
/// switch is at p₂.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SwitchRule {
    previous_in_core: bool,
}

impl SwitchRule {
    /// The rule at the entry point p₀ (not in the core).
    #[must_use]
    pub const fn new() -> Self {
        Self {
            previous_in_core: false,
        }
    }

    /// A new scattering event; returns whether the path switches to an isotropic source
    /// here (this event and the previous one both in the core).
    pub fn event(&mut self, in_core: bool) -> bool {
        let switch = in_core && self.previous_in_core;
        self.previous_in_core = in_core;
        switch
    }

    /// A boundary interaction (reflection) since the last event: both points must be
    /// found again.
    pub fn boundary(&mut self) {
        self.previous_in_core = false;
    }

    /// Whether the last event fed in was in the core (with no boundary since).
    #[must_use]
    pub const fn previous_in_core(&self) -> bool {
        self.previous_in_core
    }
}

/// `p_iso = p_m + ℓ' s` with `s = normalize(p_{m+1} − p_m)` (method §6).
///
/// `direction` is s: between two events with no boundary in between it is the path's
/// flight direction from p_m, which the walk already holds as a unit vector, so no
/// normalisation is needed. Lengths in the medium's unit.
#[must_use]
pub fn isotropic_source_position(p_m: Vec3, direction: Vec3, transport_mfp: f32) -> Vec3 {
    p_m + direction * transport_mfp
}

/// `w_iso = w · α'` (method §6), where `w` = w_in·α^m is the path weight leaving p_m under
/// implicit absorption. In [0, w] for α' in [0, 1].
#[must_use]
pub fn isotropic_weight(weight: f32, reduced_albedo: f32) -> f32 {
    weight * reduced_albedo
}

/// Where the corrected dipole of an isotropic source sits (method §6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SourcePlacement {
    /// The paper's placement (the default): centred on the path's entry point x_e, with
    /// source depth z_ra = ‖p_iso − x_e‖.
    #[default]
    Paper,
    /// Beyond the paper: centred on the surface point c nearest to p_iso, with z_ra =
    /// ‖p_iso − c‖ (its depth); on a plane, the exact dipole of a source at p_iso.
    Nearest,
}

impl SourcePlacement {
    /// The placement's name as the command line spells it.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Nearest => "nearest",
        }
    }
}

/// The smallest source depth, as a fraction of ℓ'. A source closer to the surface than
/// this (only possible through rounding: p_iso is at least within ℓ' of a core point) is
/// pushed down to it, so that R_da stays finite.
pub const MIN_SOURCE_DEPTH: f32 = 1e-6;

/// An isotropic source that replaced a path (what a tally receives at a switch).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IsotropicSource {
    /// p_iso, the source position inside the medium.
    pub position: Vec3,
    /// The dipole's centre on the surface: x_e (`Paper`) or the nearest point c
    /// (`Nearest`).
    pub centre: Vec3,
    /// The outward unit normal at `centre` (the plane in which R_da is evaluated).
    pub normal: Vec3,
    /// z_ra, the real source's depth for R_da (> 0).
    pub depth: f32,
    /// w_iso, the power handed to the dipole.
    pub weight: f32,
    /// m, the number of scattering events before the switch (the index of p_m).
    pub events: u32,
}

impl IsotropicSource {
    /// Places the source of a path that entered at `entry` (its point and outward normal;
    /// its distance is not used) and switched with p_iso = `position` and weight `weight`
    /// after `events` events.
    ///
    /// `Paper`: centre x_e, z_ra = ‖p_iso − x_e‖. `Nearest`: centre c = the surface point
    /// nearest p_iso, z_ra = ‖p_iso − c‖. Either depth is raised to at least
    /// [`MIN_SOURCE_DEPTH`] × ℓ'.
    #[must_use]
    pub fn place<S: Surface + ?Sized>(
        placement: SourcePlacement,
        surface: &S,
        medium: &Medium,
        position: Vec3,
        entry: SurfacePoint,
        weight: f32,
        events: u32,
    ) -> Self {
        let (centre, normal, depth) = match placement {
            SourcePlacement::Paper => {
                (entry.point, entry.normal, (position - entry.point).length())
            }
            SourcePlacement::Nearest => {
                let nearest = surface.closest_point(position);
                (nearest.point, nearest.normal, nearest.distance)
            }
        };
        let min_depth = MIN_SOURCE_DEPTH * medium.transport_mfp();
        Self {
            position,
            centre,
            normal,
            depth: if depth > min_depth { depth } else { min_depth },
            weight,
            events,
        }
    }

    /// The corrected dipole of this source (unit power): real source at z_ra, virtual at
    /// z_ra + 4AD. Multiply by [`IsotropicSource::weight`] for the exitance.
    #[must_use]
    pub fn dipole(&self, dipole: &Dipole) -> DipolePair {
        dipole.corrected(self.depth)
    }
}

/// The corrected dipole of Li et al. 2005 §3.4.2: response at surface distance `r` to a
/// unit-power isotropic source at depth `z_ra`.
///
/// `R_da(r; z_ra) = G_{z_ra}(r) + G_{z_ra + 4AD}(r)` (method §5–6), per unit area, ≥ 0 and
/// finite for every valid medium, r ≥ 0 and z_ra > 0. α' is not in it (**Choice**: α'
/// lives in w_iso), so `α' · rda(r; ℓ') = R_d(r)`.
///
/// See also [`DipolePair::ring`] (exact ring integral) and [`DipolePair::sample_radius`].
#[must_use]
pub fn rda(dipole: &Dipole, r: f32, z_ra: f32) -> f32 {
    crate::dipole::to_f32(dipole.corrected(z_ra).eval(f64::from(r)))
}
