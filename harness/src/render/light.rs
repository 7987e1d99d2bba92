//! Lights, opaque occluders, and the one straight-line light connection that all three
//! subsurface methods share.
//!
//! Lights are a point light (radiant intensity I [W/sr] per RGB channel) or a directional
//! light (irradiance E [W/m²] on a surface perpendicular to it, per channel). Occluders
//! are opaque, infinitely thin shapes that block light rays only (camera rays pass
//! through them): a parallelogram, a half-plane (the long shade of Fig. 7) and a grid of
//! bars (the grid-shaped shade of Fig. 4). The kernel-facing connection is in
//! [`super::connection`], its shadow-ray roulette in [`super::roulette`].
//!
//! ## The straight-line connection (shared by pure MC, hybrid and Jensen)
//! From a point p inside the medium toward a light in direction ω (unit; for a point
//! light ω = normalize(x_L − p), for a directional light minus its propagation
//! direction):
//!
//! 1. the exit point x_b is where the straight segment from p along ω leaves the medium
//!    (`Surface::intersect` from inside), with outward normal n_b and distance s, and
//!    cos_b = ω · n_b;
//! 2. the light reaches x_b unless an occluder or the medium itself blocks the segment
//!    from x_b to the light;
//! 3. it crosses the boundary with F_t(η, cos_b) (light arriving from outside at cos_b);
//! 4. inside it travels the refracted distance of method §5,
//!    s' = s cos_b / sqrt(1 − (1/η)² (1 − cos_b²)), attenuated by e^(−σt s'), along the
//!    refracted direction ω_i' = refract(−ω, n_b, η), which is what the phase function
//!    sees;
//! 5. its emission is I / ‖x_L − p‖² (point light, distance from p) or E (directional).
//!
//! For η = 1 the boundary does not bend light, s' = s and ω_i' = −ω, and the connection
//! is exact. For η ≠ 1 it is the approximation of Jensen et al. 2001's single-scattering
//! term (the straight line finds x_b, the refracted distance corrects the path length);
//! pure MC and hybrid use it for their next-event estimation too, so that all three
//! methods solve the same problem and differ only in their estimators. The value is the
//! irradiance of a collimated beam, which needs no η² factor where it enters (the
//! integrator divides the radiance leaving toward the camera by η²).
//!
//! With several lights, [`StraightConnection`](super::connection::StraightConnection) picks one uniformly per event (one ξ,
//! weight N; no ξ is drawn for a single light), while the irradiance at a surface point
//! ([`Lights::irradiance`], the dipole's E(x_i)) and the gloss sum over all lights.
//!
//! ## Light through the medium
//! At η = 1 the boundary neither bends nor reflects light, so the exact transport is
//! known: a light ray that crosses another part of the medium on its way is attenuated by
//! e^(−σt·L) over its length L inside, not blocked, and a path that leaves the medium
//! goes on in a straight line and may enter it again (the integrator follows it). With
//! `through = Some(σt)` ([`super::Transport::Exact`], the default, when every channel
//! has η = 1: [`super::Scene::through_medium`]), [`Lights::transmission`] follows the ray through up to
//! [`MAX_CROSSINGS`] crossings; otherwise (η ≠ 1, or [`super::Transport::Straight`]) the
//! medium blocks it, as the straight-line model of Jensen et al. has it. On a convex
//! medium the two agree (a ray that leaves it never meets it again).
//!

use sss_kernel::exit::ExitLobe;
use sss_kernel::fresnel::{fresnel_reflectance, fresnel_transmittance, reflect, refract};
use sss_kernel::geometry::SurfacePoint;
use sss_kernel::rng::unit_f32;
use sss_kernel::walk::LightSample;
use sss_kernel::{Medium, Rng, Vec3};

use super::geometry::Geometry;
use super::roulette::{ShadowRays, ShadowRoulette};

/// How far a directional light's shadow rays are tested (scene units): "infinitely far".
pub const DIRECTIONAL_REACH: f32 = 1e7;

/// A light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A point light at `position` with radiant intensity `intensity` [W/sr] per channel.
    Point {
        /// Where it is.
        position: Vec3,
        /// Radiant intensity per RGB channel.
        intensity: [f32; 3],
    },
    /// A directional light propagating along the unit `direction`, with irradiance
    /// `irradiance` [W/m²] on a surface perpendicular to it, per channel.
    Directional {
        /// Unit propagation direction.
        direction: Vec3,
        /// Perpendicular irradiance per RGB channel.
        irradiance: [f32; 3],
    },
}

/// Toward a light from a point: unit direction, distance (`f32::INFINITY` for a
/// directional light) and the far end of the shadow segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Toward {
    /// Unit direction from the point to the light.
    pub direction: Vec3,
    /// Distance to the light (∞ for a directional light).
    pub distance: f32,
    /// The light's position, or a point [`DIRECTIONAL_REACH`] away along `direction`.
    pub target: Vec3,
}

impl Light {
    /// The direction and distance from `x` to the light; `None` if `x` is at a point
    /// light's position.
    #[must_use]
    pub fn toward(&self, x: Vec3) -> Option<Toward> {
        match *self {
            Self::Point { position, .. } => {
                let d = position - x;
                let distance = d.length();
                if !(distance > 0.0 && distance.is_finite()) {
                    return None;
                }
                Some(Toward {
                    direction: d / distance,
                    distance,
                    target: position,
                })
            }
            Self::Directional { direction, .. } => Some(Toward {
                direction: -direction,
                distance: f32::INFINITY,
                target: x - direction * DIRECTIONAL_REACH,
            }),
        }
    }

    /// The perpendicular irradiance the light delivers at `x` in `channel`, unattenuated
    /// and unshadowed: I/‖x_L − x‖² or E.
    #[must_use]
    pub fn emission(&self, x: Vec3, channel: usize) -> f32 {
        match *self {
            Self::Point {
                position,
                intensity,
            } => {
                let d2 = (position - x).length_squared();
                if d2 > 0.0 {
                    intensity[channel] / d2
                } else {
                    0.0
                }
            }
            Self::Directional { irradiance, .. } => irradiance[channel],
        }
    }
}

/// An opaque, infinitely thin occluder that blocks light rays (not camera rays).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Occluder {
    /// The parallelogram `corner + a·u + b·v`, a, b ∈ [0, 1].
    Parallelogram {
        /// One corner.
        corner: Vec3,
        /// First edge.
        u: Vec3,
        /// Second edge.
        v: Vec3,
    },
    /// The half-plane of the plane through `origin` with unit `normal`, on the side where
    /// `(x − origin) · inward ≥ 0` (`inward` unit and perpendicular to `normal`): a long
    /// shade with one straight edge through `origin`.
    HalfPlane {
        /// A point on the edge.
        origin: Vec3,
        /// Unit normal of the plane.
        normal: Vec3,
        /// Unit direction in the plane, perpendicular to the edge, into the shade.
        inward: Vec3,
    },
    /// A grid of bars over the parallelogram `corner + a·u + b·v`: opaque where
    /// `frac(a · cells[0]) < bar` or `frac(b · cells[1]) < bar`, so `cells` bars run
    /// along each edge, each `bar` of a cell wide.
    Grid {
        /// One corner.
        corner: Vec3,
        /// First edge.
        u: Vec3,
        /// Second edge.
        v: Vec3,
        /// Cells along u and v.
        cells: [u32; 2],
        /// Bar width as a fraction of a cell, in (0, 1).
        bar: f32,
    },
}

/// Where the segment `a + t·d`, t ∈ (t_min, t_max), crosses the plane through `p0` with
/// normal `n`.
fn plane_crossing(a: Vec3, d: Vec3, t_max: f32, p0: Vec3, n: Vec3) -> Option<Vec3> {
    let denom = n.dot(d);
    if denom == 0.0 {
        return None;
    }
    let t = n.dot(p0 - a) / denom;
    // A relative offset so that a surface point lying on an occluder's plane is not
    // self-blocked by rounding.
    let t_min = 1e-6 * (1.0 + a.abs().max_element());
    if t > t_min && t < t_max {
        Some(a + d * t)
    } else {
        None
    }
}

/// The coordinates (a, b) of the point `p` on the plane of `corner + a·u + b·v`.
fn parallelogram_coords(p: Vec3, corner: Vec3, u: Vec3, v: Vec3) -> (f32, f32) {
    let n = u.cross(v);
    let nn = n.length_squared();
    let w = p - corner;
    (w.cross(v).dot(n) / nn, u.cross(w).dot(n) / nn)
}

impl Occluder {
    /// Whether the occluder blocks the ray from `a` along unit `d` within distance
    /// `t_max`.
    #[must_use]
    pub fn blocks(&self, a: Vec3, d: Vec3, t_max: f32) -> bool {
        match *self {
            Self::Parallelogram { corner, u, v } => {
                match plane_crossing(a, d, t_max, corner, u.cross(v)) {
                    Some(p) => {
                        let (s, t) = parallelogram_coords(p, corner, u, v);
                        (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t)
                    }
                    None => false,
                }
            }
            Self::HalfPlane {
                origin,
                normal,
                inward,
            } => match plane_crossing(a, d, t_max, origin, normal) {
                Some(p) => (p - origin).dot(inward) >= 0.0,
                None => false,
            },
            Self::Grid {
                corner,
                u,
                v,
                cells,
                bar,
            } => match plane_crossing(a, d, t_max, corner, u.cross(v)) {
                Some(p) => {
                    let (s, t) = parallelogram_coords(p, corner, u, v);
                    if !((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t)) {
                        return false;
                    }
                    let fs = s * cells[0] as f32;
                    let ft = t * cells[1] as f32;
                    fs - fs.floor() < bar || ft - ft.floor() < bar
                }
                None => false,
            },
        }
    }
}

/// The gloss of the first surface: a normalised Phong lobe (Lafortune & Willems 1994),
/// `f = ks (n + 2)/(2π) cos^n α` with α between the viewer and the mirror direction of
/// the light, weighted by the Fresnel reflectance F_r(η, cos_o) at the viewing angle (so
/// an index-matched surface, η = 1, has no gloss).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gloss {
    /// Specular weight ks ≥ 0 (0: no gloss).
    pub ks: f32,
    /// Phong exponent n ≥ 0.
    pub exponent: f32,
}

/// The scene's lights and occluders, with the queries the estimators need.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Lights {
    /// The lights.
    pub lights: Vec<Light>,
    /// The occluders.
    pub occluders: Vec<Occluder>,
}

/// The most medium crossings one light ray is followed through; beyond, it counts as
/// blocked.
pub const MAX_CROSSINGS: usize = 32;

impl Lights {
    /// The fraction of light from the light along `toward` that reaches the surface point
    /// `x` (outward unit `normal`): 0 from behind the surface or through an occluder;
    /// otherwise, with `through` = `None`, 0 or 1 as the medium blocks the segment, and
    /// with `through` = `Some(σt)` (module docs, "Light through the medium"), e^(−σt·L)
    /// with L the segment's length inside the medium (0 after [`MAX_CROSSINGS`] crossings).
    pub fn transmission<G: Geometry + ?Sized>(
        &self,
        geometry: &G,
        x: Vec3,
        normal: Vec3,
        toward: &Toward,
        through: Option<f32>,
    ) -> f32 {
        let Some(sigma_t) = through else {
            return if self.visible(geometry, x, normal, toward) {
                1.0
            } else {
                0.0
            };
        };
        if !(normal.dot(toward.direction) > 0.0) {
            return 0.0;
        }
        let reach = if toward.distance.is_finite() {
            toward.distance
        } else {
            DIRECTIONAL_REACH
        };
        if self
            .occluders
            .iter()
            .any(|o| o.blocks(x, toward.direction, reach))
        {
            return 0.0;
        }
        let d = toward.direction;
        let (mut at, mut travelled, mut inside) = (x, 0.0_f32, 0.0_f32);
        for _ in 0..MAX_CROSSINGS {
            let Some(entry) = geometry.hit_from_outside(at, d, reach - travelled) else {
                return libm::expf(-sigma_t * inside);
            };
            travelled += entry.distance;
            let left = reach - travelled;
            match geometry.intersect(entry.point, d, left) {
                Some(exit) => {
                    inside += exit.distance;
                    travelled += exit.distance;
                    at = exit.point;
                }
                // The light is inside the medium.
                None => return libm::expf(-sigma_t * (inside + left.max(0.0))),
            }
        }
        0.0
    }

    /// Whether light reaches the surface point `x` (outward unit `normal`) from the light
    /// along `toward`: not behind the surface, no occluder, no self-shadowing.
    pub fn visible<G: Geometry + ?Sized>(
        &self,
        geometry: &G,
        x: Vec3,
        normal: Vec3,
        toward: &Toward,
    ) -> bool {
        if !(normal.dot(toward.direction) > 0.0) {
            return false;
        }
        let reach = if toward.distance.is_finite() {
            toward.distance
        } else {
            DIRECTIONAL_REACH
        };
        !self
            .occluders
            .iter()
            .any(|o| o.blocks(x, toward.direction, reach))
            && !geometry.occluded(x, normal, toward.target)
    }

    /// E(x)·W(ω_i) summed over the lights at the surface point `x` (outward unit
    /// `normal`), with W the exit weight `exit` (method §6.14; F_t(η, ω_i) for the diffuse
    /// exit, and then the flux per unit area crossing into the medium there), in
    /// `channel`; `through` as in [`Lights::transmission`].
    pub fn irradiance<G: Geometry + ?Sized>(
        &self,
        geometry: &G,
        exit: &ExitLobe,
        x: Vec3,
        normal: Vec3,
        channel: usize,
        through: Option<f32>,
    ) -> f32 {
        let mut total = 0.0_f32;
        for light in &self.lights {
            let Some(toward) = light.toward(x) else {
                continue;
            };
            let reaching = self.transmission(geometry, x, normal, &toward, through);
            if !(reaching > 0.0) {
                continue;
            }
            let cos = normal.dot(toward.direction);
            total += reaching * light.emission(x, channel) * cos * exit.weight(toward.direction);
        }
        total
    }

    /// The first-surface gloss radiance at `x` (outward `normal`) toward the viewer in
    /// direction `to_viewer` (unit), in `channel`; `through` as in [`Lights::transmission`].
    #[allow(clippy::too_many_arguments)] // the shading point's context, kept flat
    pub fn gloss<G: Geometry + ?Sized>(
        &self,
        geometry: &G,
        gloss: &Gloss,
        eta: f32,
        x: Vec3,
        normal: Vec3,
        to_viewer: Vec3,
        channel: usize,
        through: Option<f32>,
    ) -> f32 {
        if !(gloss.ks > 0.0) {
            return 0.0;
        }
        let cos_o = normal.dot(to_viewer);
        let f_r = fresnel_reflectance(eta, cos_o);
        if !(f_r > 0.0) {
            return 0.0;
        }
        let norm = gloss.ks * (gloss.exponent + 2.0) / (2.0 * std::f32::consts::PI);
        let mut total = 0.0_f32;
        for light in &self.lights {
            let Some(toward) = light.toward(x) else {
                continue;
            };
            let reaching = self.transmission(geometry, x, normal, &toward, through);
            if !(reaching > 0.0) {
                continue;
            }
            let mirror = reflect(-toward.direction, normal);
            let cos_alpha = mirror.dot(to_viewer);
            if cos_alpha > 0.0 {
                let cos_l = normal.dot(toward.direction);
                total += reaching
                    * norm
                    * libm::powf(cos_alpha, gloss.exponent)
                    * f_r
                    * light.emission(x, channel)
                    * cos_l;
            }
        }
        total
    }

    /// The straight-line connection (module docs) from `p` inside the medium to `light`:
    /// the refracted direction at p and the light's value there (emission, F_t,
    /// attenuation), or `None` if no light arrives. `rays` carries the roulette (module
    /// docs), which may draw up to two ξ from `rng` ([`ShadowRoulette::OFF`] draws none and
    /// is exact), and the treatment of light through the medium.
    #[allow(clippy::too_many_arguments)] // the connection's context, kept flat
    pub fn connect<G: Geometry + ?Sized, R: Rng + ?Sized>(
        &self,
        geometry: &G,
        medium: &Medium,
        light: &Light,
        p: Vec3,
        channel: usize,
        rays: &ShadowRays,
        rng: &mut R,
    ) -> Option<LightSample> {
        let toward = light.toward(p)?;
        let reach = if toward.distance.is_finite() {
            toward.distance
        } else {
            f32::MAX
        };
        let eta = medium.eta();
        let mut weight = 1.0_f32;
        let exit: SurfacePoint = if rays.cutoff < reach {
            match geometry.intersect(p, toward.direction, rays.cutoff) {
                Some(exit) => exit,
                None => {
                    if !(unit_f32(rng) < ShadowRoulette::SURVIVAL) {
                        return None;
                    }
                    weight = 1.0 / ShadowRoulette::SURVIVAL;
                    geometry.intersect(p, toward.direction, reach)?
                }
            }
        } else {
            geometry.intersect(p, toward.direction, reach)?
        };
        let cos_b = toward.direction.dot(exit.normal);
        if !(cos_b > 0.0) {
            return None;
        }
        let f_t = fresnel_transmittance(eta, cos_b);
        if !(f_t > 0.0) {
            return None;
        }
        let (distance, direction) = if eta == 1.0 {
            (exit.distance, -toward.direction)
        } else {
            let inv = 1.0 / eta;
            let cos_t = libm::sqrtf((1.0 - inv * inv * (1.0 - cos_b * cos_b)).max(0.0));
            let refracted = refract(-toward.direction, exit.normal, eta)?;
            (exit.distance * cos_b / cos_t.max(1e-12), refracted)
        };
        let attenuation = f_t * libm::expf(-medium.sigma_t() * distance);
        if !(attenuation > 0.0) {
            return None;
        }
        if attenuation < rays.floor {
            let survival = attenuation / rays.floor;
            if !(unit_f32(rng) < survival) {
                return None;
            }
            weight /= survival;
        }
        let rest = Toward {
            distance: toward.distance - exit.distance,
            ..toward
        };
        let reaching = self.transmission(geometry, exit.point, exit.normal, &rest, rays.through);
        if !(reaching > 0.0) {
            return None;
        }
        let value = light.emission(p, channel) * attenuation * weight * reaching;
        if value > 0.0 && value.is_finite() {
            Some(LightSample { direction, value })
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sss_kernel::geometry::HalfSpace;

    #[test]
    fn half_plane_shade_casts_a_straight_shadow() {
        let lights = Lights {
            lights: vec![Light::Point {
                position: Vec3::new(0.0, 0.0, 100.0),
                intensity: [1e4; 3],
            }],
            occluders: vec![Occluder::HalfPlane {
                origin: Vec3::new(0.0, 0.0, 10.0),
                normal: Vec3::Z,
                inward: Vec3::NEG_X,
            }],
        };
        let exit = sss_kernel::exit::ExitWeight::diffuse(&Medium::new(0.1, 1.0, 0.0, 1.0).unwrap())
            .plane_lobe(Vec3::Z);
        let lit = lights.irradiance(
            &HalfSpace,
            &exit,
            Vec3::new(0.1, 3.0, 0.0),
            Vec3::Z,
            0,
            None,
        );
        let dark = lights.irradiance(
            &HalfSpace,
            &exit,
            Vec3::new(-0.1, 3.0, 0.0),
            Vec3::Z,
            0,
            None,
        );
        assert!((lit - 1.0).abs() < 2e-3, "{lit}");
        assert_eq!(dark, 0.0);
    }

    #[test]
    fn straight_connection_at_eta_one_is_exact_attenuation() {
        let lights = Lights {
            lights: vec![Light::Directional {
                direction: Vec3::NEG_Z,
                irradiance: [2.0; 3],
            }],
            occluders: vec![],
        };
        let medium = Medium::new(0.5, 0.5, 0.0, 1.0).unwrap();
        let s = lights
            .connect(
                &HalfSpace,
                &medium,
                &lights.lights[0],
                Vec3::new(0.0, 0.0, -1.5),
                0,
                &ShadowRays::EXACT,
                &mut sss_kernel::rng::stream(1, 0),
            )
            .unwrap();
        assert_eq!(s.direction, Vec3::NEG_Z);
        assert!((s.value - 2.0 * (-1.5f32).exp()).abs() < 1e-6);
    }

    /// The roulette's expectation is the exact connection: at depths where the exit ray
    /// is cut short (no exit within ln(1/T_f)/σt) and where only the attenuation plays
    /// (T < T_f within the cut-off), the mean of many connections matches e^(−σt z)
    /// within 4 standard errors, and depths with T ≥ T_f are exact, draw by draw.
    #[test]
    fn shadow_roulette_is_unbiased() {
        let lights = Lights {
            lights: vec![Light::Directional {
                direction: Vec3::NEG_Z,
                irradiance: [1.0; 3],
            }],
            occluders: vec![],
        };
        let medium = Medium::new(0.1, 9.9, 0.0, 1.0).unwrap(); // σt = 10
        let roulette = ShadowRoulette::new(1e-2).unwrap(); // cut-off ln(100)/10 ≈ 0.46
        let mut rng = sss_kernel::rng::stream(7, 0);
        for depth in [0.3_f32, 0.45, 0.5, 0.8] {
            let exact = (-10.0_f64 * f64::from(depth)).exp();
            let n = 200_000;
            let (mut sum, mut sum2) = (0.0_f64, 0.0_f64);
            let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
            for _ in 0..n {
                let v = lights
                    .connect(
                        &HalfSpace,
                        &medium,
                        &lights.lights[0],
                        Vec3::new(0.0, 0.0, -depth),
                        0,
                        &roulette.rays(&medium, None),
                        &mut rng,
                    )
                    .map_or(0.0, |s| f64::from(s.value));
                sum += v;
                sum2 += v * v;
                lo = lo.min(v);
                hi = hi.max(v);
            }
            let mean = sum / f64::from(n);
            let se = ((sum2 / f64::from(n) - mean * mean).max(0.0) / f64::from(n)).sqrt();
            if exact >= 1e-2 {
                assert_eq!(lo, hi, "depth {depth}: T ≥ T_f must not play roulette");
                assert!((mean - exact).abs() < 1e-6 * exact, "depth {depth}: {mean}");
            } else {
                assert!(se > 0.0, "depth {depth}: the roulette must play");
                assert!(
                    (mean - exact).abs() < 4.0 * se,
                    "depth {depth}: mean {mean} vs exact {exact} (se {se})"
                );
            }
        }
    }

    #[test]
    fn shadow_roulette_floor_is_validated() {
        assert!(ShadowRoulette::new(0.0).is_some());
        assert!(ShadowRoulette::new(0.5).is_some());
        assert!(ShadowRoulette::new(1.0).is_none());
        assert!(ShadowRoulette::new(-1e-3).is_none());
        assert!(ShadowRoulette::new(f32::NAN).is_none());
        let medium = Medium::new(0.1, 9.9, 0.0, 1.0).unwrap();
        assert_eq!(ShadowRoulette::OFF.cutoff(&medium), f32::INFINITY);
        let cut = ShadowRoulette::default().cutoff(&medium);
        assert!((cut - 10_f32.ln() / 10.0).abs() < 1e-6, "{cut}");
        let refractive = Medium::new(0.1, 9.9, 0.0, 1.3).unwrap();
        assert_eq!(ShadowRoulette::default().cutoff(&refractive), f32::INFINITY);
    }

    /// Exact transport: light reaching a point on one box through another box of the
    /// medium is attenuated by e^(−σt·thickness), blocked without it, and unaffected
    /// where the other box is not in the way.
    #[test]
    fn light_through_another_part_of_the_medium_is_attenuated() {
        use crate::mesh::builtin::box_mesh;
        use crate::render::mesh_geometry::MeshGeometry;
        // Box A: z in [2, 2.5]; box B: z in [0, 1]; both x, y in [−1, 1].
        let a = box_mesh(Vec3::new(-1.0, -1.0, 2.0), Vec3::new(1.0, 1.0, 2.5), 1);
        let mut mesh = box_mesh(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 1.0), 1);
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(a.positions);
        mesh.triangles.extend(
            a.triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
        let geometry = MeshGeometry::new(&mesh);
        let lights = Lights {
            lights: vec![Light::Directional {
                direction: Vec3::NEG_Z,
                irradiance: [1.0; 3],
            }],
            occluders: vec![],
        };
        let toward = lights.lights[0].toward(Vec3::new(0.2, 0.3, 1.0)).unwrap();
        let x = Vec3::new(0.2, 0.3, 1.0); // on B's top face, under A
        let through = lights.transmission(&geometry, x, Vec3::Z, &toward, Some(2.0));
        assert!((through - (-2.0_f32 * 0.5).exp()).abs() < 1e-5, "{through}");
        let beside = lights.lights[0].toward(Vec3::new(5.0, 0.0, 1.0)).unwrap();
        assert_eq!(
            lights.transmission(
                &geometry,
                Vec3::new(5.0, 0.0, 1.0),
                Vec3::Z,
                &beside,
                Some(2.0)
            ),
            1.0
        );
        assert_eq!(
            lights.transmission(&geometry, x, Vec3::Z, &toward, None),
            0.0
        );
    }

    #[test]
    fn grid_blocks_on_bars_only() {
        let grid = Occluder::Grid {
            corner: Vec3::new(0.0, 0.0, 1.0),
            u: Vec3::new(4.0, 0.0, 0.0),
            v: Vec3::new(0.0, 4.0, 0.0),
            cells: [4, 4],
            bar: 0.25,
        };
        assert!(grid.blocks(Vec3::new(0.1, 0.5, 0.0), Vec3::Z, 10.0)); // on a bar
        assert!(!grid.blocks(Vec3::new(0.6, 0.6, 0.0), Vec3::Z, 10.0)); // in a hole
        assert!(!grid.blocks(Vec3::new(5.0, 0.6, 0.0), Vec3::Z, 10.0)); // outside
    }
}
