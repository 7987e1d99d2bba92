//! The walk parts of the workload: photon walks (pure Monte Carlo and hybrid with both
//! source placements) and eye walks, on the half-space and on the wedge of opening angle
//! 0.3 rad, each photon on its own stream `rng::stream(seed, index)` (method §8).
//!
//! Every tally callback is hashed in order (exit point, direction and weight; switch
//! sources; absorption, roulette and truncation), then each walk's summary (events,
//! reflections, outcome, the six ledger fields); at the end of a case a small radial tally
//! (exits by radius, the switched sources' exact ring integrals and one sampled radius per
//! source, all summed in f64 in photon order) is hashed too.

use sss_kernel::dipole::{Dipole, DipoleTerm};
use sss_kernel::exit::{ExitLobe, ExitWeight};
use sss_kernel::flight::transmittance;
use sss_kernel::frame::unit_or_z;
use sss_kernel::fresnel::fresnel_transmittance;
use sss_kernel::geometry::{HalfSpace, Surface, SurfacePoint, Wedge};
use sss_kernel::hybrid::{IsotropicSource, SourcePlacement};
use sss_kernel::rng::{stream, unit_f32, Stream};
use sss_kernel::walk::{
    eye_walk, photon_walk, refract_in, Absorption, Connection, Irradiance, LightSample, Method,
    Outcome, PathStart, PlanarHandoff, Tally, WalkConfig, WalkSummary,
};
use sss_kernel::{Medium, Rng, Vec3};

use crate::hash::Hasher;
use crate::media::{medium_or_hash_error, MEDIA, WALK_MEDIA};

/// Photons per (geometry, method, medium) of the main cases.
pub const PHOTONS: u32 = 384;
/// Photons per medium of the extra cases (analog absorption, truncation).
pub const EXTRA_PHOTONS: u32 = 96;
/// Eye paths per (geometry, method, medium).
pub const EYE_PATHS: u32 = 128;
/// The wedge's opening angle \[rad\].
pub const WEDGE_ANGLE: f32 = 0.3;

/// The base of the walks' seeds; each case adds its own number in the high half.
const WALK_SEED: u64 = 0x601D_E000_0000_0000;

/// Which analytic surface a case runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Geometry {
    /// The half-space z ≤ 0, entry at the origin.
    HalfSpace,
    /// [`Wedge::new`]`(WEDGE_ANGLE)`, entries along the top face at x = 0.25 … 3.75.
    Wedge,
}

impl Geometry {
    const fn code(self) -> u64 {
        match self {
            Self::HalfSpace => 1,
            Self::Wedge => 2,
        }
    }
}

fn method_code(method: Method) -> u64 {
    match method {
        Method::MonteCarlo => 1,
        Method::Hybrid(SourcePlacement::Paper) => 2,
        Method::Hybrid(SourcePlacement::Nearest) => 3,
    }
}

fn outcome_code(outcome: Outcome) -> u32 {
    match outcome {
        Outcome::Exited => 1,
        Outcome::Absorbed => 2,
        Outcome::Rouletted => 3,
        Outcome::Switched => 4,
        Outcome::Truncated => 5,
    }
}

/// Ring edges of the radial tally (length units of the media, ℓ = 1 for the walks').
const RING_EDGES: [f32; 7] = [0.0, 0.25, 0.5, 1.0, 2.0, 4.0, f32::INFINITY];
const RINGS: usize = RING_EDGES.len() - 1;
/// Width of the exit histogram's bins; the last bin collects everything beyond.
const EXIT_BIN_WIDTH: f32 = 0.25;
const EXIT_BINS: usize = 16;

/// The small radial tally of a case, in f64, summed in photon order.
#[derive(Clone, Copy, Debug, Default)]
struct Radial {
    exit: [f64; EXIT_BINS],
    dipole: [f64; RINGS],
    sampled: [f64; EXIT_BINS],
}

fn bin(r: f32) -> usize {
    // `as usize` saturates (NaN → 0), and the last bin takes the rest: no panic path.
    let k = (r / EXIT_BIN_WIDTH) as usize;
    if k < EXIT_BINS {
        k
    } else {
        EXIT_BINS - 1
    }
}

fn add(bins: &mut [f64], k: usize, w: f64) {
    if let Some(b) = bins.get_mut(k) {
        *b += w;
    }
}

impl Radial {
    fn hash(&self, h: &mut Hasher) {
        for &x in self.exit.iter().chain(&self.dipole).chain(&self.sampled) {
            h.f64(x);
        }
    }
}

/// A tally that hashes every callback and fills the case's [`Radial`] tally.
struct HashTally<'a> {
    h: &'a mut Hasher,
    radial: &'a mut Radial,
    dipole: &'a Dipole,
    entry: Vec3,
    /// Draws the sampled radius of each switched source (its own stream, so that the walk's
    /// stream is untouched).
    rng: Stream,
}

impl Tally for HashTally<'_> {
    fn exit(&mut self, point: Vec3, direction: Vec3, weight: f32) {
        self.h.u32(1);
        self.h.vec3(point);
        self.h.vec3(direction);
        self.h.f32(weight);
        let r = (point - self.entry).length();
        add(&mut self.radial.exit, bin(r), f64::from(weight));
    }

    fn switch(&mut self, source: &IsotropicSource) {
        self.h.u32(2);
        self.h.vec3(source.position);
        self.h.vec3(source.centre);
        self.h.vec3(source.normal);
        self.h.f32(source.depth);
        self.h.f32(source.weight);
        self.h.u32(source.events);
        let pair = source.dipole(self.dipole);
        let w = f64::from(source.weight);
        for ((slot, &a), &b) in self
            .radial
            .dipole
            .iter_mut()
            .zip(RING_EDGES.iter())
            .zip(RING_EDGES.iter().skip(1))
        {
            *slot += w * pair.ring(f64::from(a), f64::from(b));
        }
        let (xi_term, xi_radius) = (unit_f32(&mut self.rng), unit_f32(&mut self.rng));
        let s = pair.sample_radius(xi_term, xi_radius);
        self.h.f32(s.radius);
        self.h.f32(s.pdf);
        self.h.f32(s.area_pdf);
        self.h.bool(s.term == DipoleTerm::Real);
        add(&mut self.radial.sampled, bin(s.radius), w * pair.total());
    }

    fn absorb(&mut self, point: Vec3, weight: f32) {
        self.h.u32(3);
        self.h.vec3(point);
        self.h.f32(weight);
    }

    fn roulette(&mut self, point: Vec3, before: f32, after: f32) {
        self.h.u32(4);
        self.h.vec3(point);
        self.h.f32(before);
        self.h.f32(after);
    }

    fn truncate(&mut self, point: Vec3, weight: f32) {
        self.h.u32(5);
        self.h.vec3(point);
        self.h.f32(weight);
    }
}

fn hash_summary(h: &mut Hasher, s: &WalkSummary) {
    h.u32(s.events);
    h.u32(s.reflections);
    h.u32(outcome_code(s.outcome));
    let l = &s.ledger;
    for x in [
        l.incident,
        l.exited,
        l.absorbed,
        l.dipole,
        l.truncated,
        l.roulette,
        l.imbalance(),
    ] {
        h.f64(x);
    }
}

/// The incident (outside) direction of photon `i`: normal, 27°, 47° off-plane, 77°.
fn incident_direction(i: u32) -> Vec3 {
    match i % 4 {
        0 => Vec3::NEG_Z,
        1 => unit_or_z(Vec3::new(0.5, 0.0, -1.0)),
        2 => unit_or_z(Vec3::new(1.0, 0.3, -1.0)),
        _ => unit_or_z(Vec3::new(-2.0, 1.0, -0.5)),
    }
}

/// Where photon `i` enters: the origin on the half-space, x = 0.25 … 3.75 on the wedge.
fn entry_point(geometry: Geometry, i: u32) -> Vec3 {
    match geometry {
        Geometry::HalfSpace => Vec3::ZERO,
        Geometry::Wedge => Vec3::new(0.25 + 0.5 * (i % 8) as f32, 0.0, 0.0),
    }
}

/// The refracted start of path `i`, hashed.
fn start(h: &mut Hasher, medium: &Medium, geometry: Geometry, i: u32) -> PathStart {
    let refraction = refract_in(incident_direction(i), Vec3::Z, medium.eta());
    h.vec3(refraction.direction);
    h.f32(refraction.transmittance);
    h.f32(refraction.specular);
    PathStart {
        entry: SurfacePoint {
            point: entry_point(geometry, i),
            normal: Vec3::Z,
            distance: 0.0,
        },
        direction: refraction.direction,
        weight: refraction.transmittance,
    }
}

/// One case: `photons` photon walks of one configuration on one medium.
#[allow(clippy::too_many_arguments)]
fn photon_case<S: Surface>(
    h: &mut Hasher,
    surface: &S,
    geometry: Geometry,
    medium: &Medium,
    config: &WalkConfig,
    photons: u32,
    seed: u64,
) {
    let dipole = Dipole::new(medium);
    let mut radial = Radial::default();
    for i in 0..photons {
        let start = start(h, medium, geometry, i);
        let mut rng = stream(seed, u64::from(i));
        let summary = {
            let mut tally = HashTally {
                h: &mut *h,
                radial: &mut radial,
                dipole: &dipole,
                entry: start.entry.point,
                rng: stream(!seed, u64::from(i)),
            };
            photon_walk(medium, surface, config, &start, &mut tally, &mut rng)
        };
        hash_summary(h, &summary);
        // Where the stream stopped: a walk that drew one ξ more or less shows here.
        h.u64(rng.next_u64());
    }
    radial.hash(h);
}

fn case_seed(geometry: Geometry, method: Method, medium: usize, case: u64) -> u64 {
    WALK_SEED
        ^ (geometry.code() << 56)
        ^ (method_code(method) << 48)
        ^ ((medium as u64) << 40)
        ^ (case << 32)
}

/// The photon-walk part of one geometry and method: [`PHOTONS`] photons on each walk
/// medium with the default configuration, then [`EXTRA_PHOTONS`] with a tight event bound
/// (truncation) and, for Monte Carlo, with analog absorption.
pub fn photon_part(h: &mut Hasher, geometry: Geometry, method: Method) {
    match geometry {
        Geometry::HalfSpace => photon_part_on(h, &HalfSpace, geometry, method),
        Geometry::Wedge => match Wedge::new(WEDGE_ANGLE) {
            Ok(wedge) => photon_part_on(h, &wedge, geometry, method),
            Err(e) => h.f32(e.opening_angle),
        },
    }
}

fn photon_part_on<S: Surface>(h: &mut Hasher, surface: &S, geometry: Geometry, method: Method) {
    for (k, spec) in MEDIA.iter().take(WALK_MEDIA).enumerate() {
        let Some(medium) = medium_or_hash_error(h, spec) else {
            continue;
        };
        let config = WalkConfig::with_method(method);
        let seed = |case| case_seed(geometry, method, k, case);
        photon_case(h, surface, geometry, &medium, &config, PHOTONS, seed(0));
        let tight = WalkConfig {
            max_events: if method == Method::MonteCarlo { 24 } else { 3 },
            ..config
        };
        photon_case(
            h,
            surface,
            geometry,
            &medium,
            &tight,
            EXTRA_PHOTONS,
            seed(1),
        );
        if method == Method::MonteCarlo {
            let analog = WalkConfig {
                absorption: Absorption::Analog,
                ..config
            };
            photon_case(
                h,
                surface,
                geometry,
                &medium,
                &analog,
                EXTRA_PHOTONS,
                seed(2),
            );
        }
    }
}

/// A collimated light falling straight down (propagation −z) on the top face z = 0 with
/// irradiance `irradiance`; next-event estimation sees it only a fraction
/// [`LIGHT_ON`] of the time (one ξ per query, so that the connection draws from the
/// path's stream as a renderer's would).
#[derive(Clone, Copy, Debug)]
struct VerticalLight {
    sigma_t: f32,
    /// E · F_t(η, 1): the flux per unit area that crosses the top face.
    entering: f32,
}

const LIGHT_ON: f32 = 0.75;

impl Connection for VerticalLight {
    fn sample_light<R: Rng + ?Sized>(&mut self, point: Vec3, rng: &mut R) -> Option<LightSample> {
        if unit_f32(rng) >= LIGHT_ON {
            return None;
        }
        let depth = -point.z;
        if depth.is_nan() || depth < 0.0 {
            return None;
        }
        Some(LightSample {
            direction: Vec3::NEG_Z,
            value: self.entering / LIGHT_ON * transmittance(self.sigma_t, depth),
        })
    }
}

impl Irradiance for VerticalLight {
    fn irradiance(&mut self, _point: Vec3, normal: Vec3, _exit: &ExitLobe) -> f32 {
        // The light's cosine on a face with outward `normal` (0 on faces turned away).
        let cos = normal.z;
        if cos > 0.0 {
            self.entering * cos
        } else {
            0.0
        }
    }
}

/// One eye case: `paths` eye walks (the camera ray refracted in as for the photons) with
/// next-event estimation toward [`VerticalLight`] and the planar hand-off.
#[allow(clippy::too_many_arguments)]
fn eye_case<S: Surface>(
    h: &mut Hasher,
    surface: &S,
    geometry: Geometry,
    medium: &Medium,
    config: &WalkConfig,
    paths: u32,
    seed: u64,
) {
    let dipole = Dipole::new(medium);
    let mut light = VerticalLight {
        sigma_t: medium.sigma_t(),
        entering: 2.0 * fresnel_transmittance(medium.eta(), 1.0),
    };
    let mut handoff = PlanarHandoff {
        dipole: &dipole,
        irradiance: light,
        exit: ExitWeight::diffuse(medium),
    };
    let mut radial = Radial::default();
    let mut radiance = 0.0_f64;
    for i in 0..paths {
        let start = start(h, medium, geometry, i);
        let mut rng = stream(seed, u64::from(i));
        let summary = {
            let mut tally = HashTally {
                h: &mut *h,
                radial: &mut radial,
                dipole: &dipole,
                entry: start.entry.point,
                rng: stream(!seed, u64::from(i)),
            };
            eye_walk(
                medium,
                surface,
                config,
                &start,
                &mut light,
                &mut handoff,
                &mut tally,
                &mut rng,
            )
        };
        hash_summary(h, &summary.walk);
        h.f64(summary.directional);
        h.f64(summary.diffuse);
        radiance += summary.radiance(medium.eta());
        h.u64(rng.next_u64());
    }
    h.f64(radiance);
    radial.hash(h);
}

/// The eye-walk part of one geometry: [`EYE_PATHS`] eye walks on each walk medium, for
/// Monte Carlo and the hybrid with both placements.
pub fn eye_part(h: &mut Hasher, geometry: Geometry) {
    match geometry {
        Geometry::HalfSpace => eye_part_on(h, &HalfSpace, geometry),
        Geometry::Wedge => match Wedge::new(WEDGE_ANGLE) {
            Ok(wedge) => eye_part_on(h, &wedge, geometry),
            Err(e) => h.f32(e.opening_angle),
        },
    }
}

fn eye_part_on<S: Surface>(h: &mut Hasher, surface: &S, geometry: Geometry) {
    for (k, spec) in MEDIA.iter().take(WALK_MEDIA).enumerate() {
        let Some(medium) = medium_or_hash_error(h, spec) else {
            continue;
        };
        for method in [
            Method::MonteCarlo,
            Method::Hybrid(SourcePlacement::Paper),
            Method::Hybrid(SourcePlacement::Nearest),
        ] {
            let config = WalkConfig::with_method(method);
            let seed = case_seed(geometry, method, k, 3);
            eye_case(h, surface, geometry, &medium, &config, EYE_PATHS, seed);
        }
    }
}
