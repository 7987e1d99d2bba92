//! The walk bodies: `photon_walk` and `eye_walk` on bounded media, shapes, entries and
//! configurations, with a tally that checks every event against the medium.

use arbitrary::{Arbitrary, Result, Unstructured};
use sss_kernel::dipole::Dipole;
use sss_kernel::exit::{ExitLobe, ExitWeight};
use sss_kernel::frame::Frame;
use sss_kernel::geometry::{HalfSpace, Plane, Slab, Surface, SurfacePoint, Wedge};
use sss_kernel::hybrid::{IsotropicSource, SourcePlacement};
use sss_kernel::rng::stream;
use sss_kernel::walk::{
    eye_walk, photon_walk, refract_in, Absorption, Connection, Irradiance, LightSample, Method,
    Outcome, PathStart, PlanarHandoff, Tally, WalkConfig, WalkSummary,
};
use sss_kernel::{Medium, Rng, Vec3};

use super::{
    finite_nonneg, in_range, log_range, special_or, unit, unit_within, BoundedMedium, MAX_EVENTS,
};

/// The analytic shapes.
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    /// z ≤ 0.
    HalfSpace,
    /// −thickness ≤ z ≤ 0.
    Slab(Slab),
    /// The wedge of E4.
    Wedge(Wedge),
}

impl Shape {
    fn surface(&self) -> &dyn Surface {
        match self {
            Shape::HalfSpace => &HalfSpace,
            Shape::Slab(s) => s,
            Shape::Wedge(w) => w,
        }
    }
}

/// A bounded walk: medium, shape, entry, configuration and stream.
#[derive(Clone, Copy, Debug)]
pub struct WalkInput {
    /// The medium.
    pub medium: BoundedMedium,
    /// The shape.
    pub shape: Shape,
    /// Entry point and outward normal.
    pub entry: SurfacePoint,
    /// The incident direction outside (pointing into the surface).
    pub incident: Vec3,
    /// A factor on the weight that gets in.
    pub weight_scale: f32,
    /// The walk's configuration (max_events ≤ [`MAX_EVENTS`]).
    pub config: WalkConfig,
    /// Global seed and stream index.
    pub seed: (u64, u64),
}

impl<'a> Arbitrary<'a> for WalkInput {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        let medium = BoundedMedium::arbitrary(u)?;
        let mfp = 1.0 / (medium.sigma_a + medium.sigma_s);
        let (shape, entry) = match u8::arbitrary(u)? % 3 {
            0 => {
                let p = Vec3::new(in_range(u, -10.0, 10.0)?, in_range(u, -10.0, 10.0)?, 0.0);
                (Shape::HalfSpace, (p, Vec3::Z))
            }
            1 => {
                let thickness = mfp * log_range(u, -2.0, 2.0)?;
                let slab = Slab::new(thickness);
                let (x, y) = (in_range(u, -10.0, 10.0)?, in_range(u, -10.0, 10.0)?);
                let face = if bool::arbitrary(u)? {
                    (Vec3::new(x, y, 0.0), Vec3::Z)
                } else {
                    (Vec3::new(x, y, -slab.thickness()), Vec3::NEG_Z)
                };
                (Shape::Slab(slab), face)
            }
            _ => {
                let angle = in_range(u, 0.01, 3.13)?;
                let wedge = Wedge::new(angle).expect("0 < angle < pi");
                let [top, tilted] = wedge.faces();
                let (s, y) = (in_range(u, 0.0, 20.0)? * mfp, in_range(u, -10.0, 10.0)?);
                let face: Plane = if bool::arbitrary(u)? { top } else { tilted };
                // A point on the face at distance s from the edge (the y axis).
                let along = Vec3::Y.cross(face.normal).normalize();
                // Into the wedge: below the top face, or along +x on it.
                let along = if along.z > 0.0 || (along.z == 0.0 && along.x < 0.0) {
                    -along
                } else {
                    along
                };
                let p = face.project(along * s + Vec3::new(0.0, y, 0.0)).point;
                (Shape::Wedge(wedge), (p, face.normal))
            }
        };
        // Incident direction: against the normal, within 89.4 degrees of it.
        let cos_i = in_range(u, 0.01, 1.0)?;
        let phi = std::f32::consts::TAU * unit(u)?;
        let frame = Frame::from_normal(entry.1);
        let sin_i = (1.0 - cos_i * cos_i).sqrt();
        let incident = frame.to_world(Vec3::new(sin_i * phi.cos(), sin_i * phi.sin(), -cos_i));
        let weight_scale = special_or(u, &[1.0, 1.0, 1.0], |u| log_range(u, -3.0, 1.0))?;
        let method = match u8::arbitrary(u)? % 3 {
            0 => Method::MonteCarlo,
            1 => Method::Hybrid(SourcePlacement::Paper),
            _ => Method::Hybrid(SourcePlacement::Nearest),
        };
        let absorption = if bool::arbitrary(u)? {
            Absorption::Implicit
        } else {
            Absorption::Analog
        };
        let max_events = match u8::arbitrary(u)? % 4 {
            0 => u32::from(u8::arbitrary(u)? % 4),
            _ => u.int_in_range(0..=MAX_EVENTS)?,
        };
        let roulette_threshold =
            special_or(u, &[1e-4, 1e-4, 0.0, 1.0], |u| in_range(u, -0.5, 1.5))?;
        let roulette_survival =
            special_or(u, &[0.1, 0.1, 1.0, 0.0, -1.0], |u| in_range(u, -0.5, 1.5))?;
        Ok(Self {
            medium,
            shape,
            entry: SurfacePoint {
                point: entry.0,
                normal: entry.1,
                distance: 0.0,
            },
            incident,
            weight_scale,
            config: WalkConfig {
                method,
                absorption,
                max_events,
                roulette_threshold,
                roulette_survival,
            },
            seed: (u64::arbitrary(u)?, u64::arbitrary(u)?),
        })
    }
}

/// A tally that checks every event it receives against the medium.
struct CheckingTally<'a> {
    surface: &'a dyn Surface,
    medium: Medium,
    entry: SurfacePoint,
    placement: Option<SourcePlacement>,
    /// Tolerance for "on or in the medium", in length units.
    slack: f32,
    exits: u32,
    switches: u32,
    max_weight: f32,
    exit_norm: f64,
}

impl CheckingTally<'_> {
    fn inside(&self, what: &str, point: Vec3) {
        assert!(point.is_finite(), "{what} at {point:?}");
        let slack = self.slack * (1.0 + point.abs().max_element());
        assert!(
            self.surface.ball_is_free(point, -slack),
            "{what} at {point:?} is outside the medium"
        );
    }
}

impl Tally for CheckingTally<'_> {
    fn exit(&mut self, point: Vec3, direction: Vec3, weight: f32) {
        self.exits += 1;
        self.inside("exit", point);
        let on = self.surface.closest_point(point).distance;
        assert!(
            on <= self.slack * (1.0 + point.abs().max_element()),
            "exit at {point:?} is {on} from the surface"
        );
        assert!(direction.is_finite(), "exit direction {direction:?}");
        self.exit_norm = f64::from(direction.length());
        assert!(weight.is_finite() && weight >= 0.0, "exit weight {weight}");
        assert!(
            weight <= self.max_weight,
            "exit weight {weight} > {}",
            self.max_weight
        );
    }
    fn switch(&mut self, source: &IsotropicSource) {
        self.switches += 1;
        assert!(self.placement.is_some(), "pure Monte Carlo switched");
        assert!(source.depth.is_finite() && source.depth > 0.0, "{source:?}");
        assert!(
            source.weight.is_finite() && source.weight >= 0.0 && source.weight <= self.max_weight,
            "{source:?}"
        );
        assert!(source.events >= 1, "switched before p_2: {source:?}");
        unit_within("source normal", source.normal, 1e-6);
        if self.medium.core_depth_factor() >= 1.0 {
            // p_iso = p_m + ℓ' s with p_m at least k ℓ' ≥ ℓ' deep: inside.
            self.inside("p_iso", source.position);
        }
        match self.placement {
            Some(SourcePlacement::Paper) => assert_eq!(source.centre, self.entry.point),
            Some(SourcePlacement::Nearest) => {
                let c = self.surface.closest_point(source.position);
                assert_eq!(c.point, source.centre);
            }
            None => {}
        }
        let pair = source.dipole(&Dipole::new(&self.medium));
        finite_nonneg("R_da total", pair.total());
        finite_nonneg("R_da(0)", pair.eval(0.0));
    }
    fn absorb(&mut self, point: Vec3, weight: f32) {
        self.inside("event", point);
        assert!(weight.is_finite() && weight >= 0.0, "absorbed {weight}");
    }
    fn roulette(&mut self, point: Vec3, before: f32, after: f32) {
        self.inside("roulette", point);
        assert!(before.is_finite() && before >= 0.0 && after.is_finite() && after >= 0.0);
        self.max_weight = self.max_weight.max(after);
    }
    fn truncate(&mut self, point: Vec3, weight: f32) {
        self.inside("truncation", point);
        assert!(weight.is_finite() && weight >= 0.0, "truncated {weight}");
    }
}

fn check_summary(
    input: &WalkInput,
    start: &PathStart,
    summary: &WalkSummary,
    tally: &CheckingTally,
) {
    let c = &input.config;
    assert!(
        summary.events <= c.max_events,
        "{summary:?} > {}",
        c.max_events
    );
    assert!(summary.reflections <= c.max_events, "{summary:?}");
    let l = summary.ledger;
    for (what, x) in [
        ("incident", l.incident),
        ("exited", l.exited),
        ("absorbed", l.absorbed),
        ("dipole", l.dipole),
        ("truncated", l.truncated),
    ] {
        finite_nonneg(what, x);
    }
    assert!(l.roulette.is_finite(), "{l:?}");
    assert_eq!(l.incident, f64::from(start.weight), "{l:?}");
    let scale = l.incident.max(f64::from(tally.max_weight));
    let n = f64::from(summary.events + summary.reflections) + 1.0;
    assert!(
        l.imbalance().abs() <= 1e-15 * n * scale + 1e-300,
        "ledger imbalance {:e} after {n} steps: {l:?}",
        l.imbalance()
    );
    // The exit direction: unit within 2e-6 (a sampled direction's 1e-6 plus a
    // refraction's; the walk renormalises after every reflection and refraction).
    let drift = (tally.exit_norm - 1.0).abs();
    assert!(
        drift <= 2e-6,
        "|exit direction| - 1 = {drift:e} after {} reflections",
        summary.reflections
    );
    match summary.outcome {
        Outcome::Exited => assert_eq!(tally.exits, 1),
        Outcome::Switched => {
            assert!(matches!(c.method, Method::Hybrid(_)), "{summary:?}");
            assert_eq!(tally.switches, 1);
        }
        Outcome::Absorbed => assert_eq!(c.absorption, Absorption::Analog),
        Outcome::Rouletted => assert_eq!(c.absorption, Absorption::Implicit),
        Outcome::Truncated => assert!(
            summary.events == c.max_events || summary.reflections == c.max_events,
            "{summary:?}"
        ),
    }
    if summary.outcome != Outcome::Exited {
        assert_eq!(tally.exits, 0);
    }
    if summary.outcome != Outcome::Switched {
        assert_eq!(tally.switches, 0);
    }
}

fn start_of(input: &WalkInput, medium: &Medium) -> PathStart {
    let r = refract_in(input.incident, input.entry.normal, medium.eta());
    PathStart {
        entry: input.entry,
        direction: r.direction,
        weight: r.transmittance * input.weight_scale,
    }
}

fn tally_for<'a>(
    input: &WalkInput,
    medium: &Medium,
    surface: &'a dyn Surface,
) -> CheckingTally<'a> {
    CheckingTally {
        surface,
        medium: *medium,
        entry: input.entry,
        placement: match input.config.method {
            Method::MonteCarlo => None,
            Method::Hybrid(p) => Some(p),
        },
        slack: 1e-5,
        exits: 0,
        switches: 0,
        max_weight: input.weight_scale * 1.000_001,
        exit_norm: 1.0,
    }
}

/// The photon walk on HalfSpace, Slab and Wedge with bounded media and seeds: ends within
/// `max_events`, balances its ledger to f64 rounding, and every event, switch and exit is
/// in or on the medium with finite, non-negative weight.
pub fn photon_walk_target(data: &[u8]) {
    let Ok(input) = WalkInput::arbitrary(&mut Unstructured::new(data)) else {
        return;
    };
    let medium = input.medium.medium();
    let surface = input.shape.surface();
    let start = start_of(&input, &medium);
    let mut tally = tally_for(&input, &medium, surface);
    let mut rng = stream(input.seed.0, input.seed.1);
    let summary = photon_walk(
        &medium,
        surface,
        &input.config,
        &start,
        &mut tally,
        &mut rng,
    );
    check_summary(&input, &start, &summary, &tally);
}

/// A light overhead-ish: fixed direction into the surface, radiance e^(−σt·depth);
/// sometimes shadowed (drawn from the walk's own stream, as a renderer would).
struct FuzzLight {
    direction: Vec3,
    sigma_t: f32,
    surface_depth: fn(Vec3) -> f32,
}

impl Connection for FuzzLight {
    fn sample_light<R: Rng + ?Sized>(&mut self, point: Vec3, rng: &mut R) -> Option<LightSample> {
        if rng.next_u32() % 8 == 0 {
            return None;
        }
        Some(LightSample {
            direction: self.direction,
            value: (-self.sigma_t * (self.surface_depth)(point).max(0.0)).exp(),
        })
    }
}

struct UnitIrradiance;
impl Irradiance for UnitIrradiance {
    fn irradiance(&mut self, _: Vec3, _: Vec3, _exit: &ExitLobe) -> f32 {
        1.0
    }
}

/// The eye walk with next-event estimation and the planar hand-off, on the same inputs
/// as the photon walk: the photon walk's properties, and finite, non-negative radiance.
pub fn eye_walk_target(data: &[u8]) {
    let Ok(input) = WalkInput::arbitrary(&mut Unstructured::new(data)) else {
        return;
    };
    let medium = input.medium.medium();
    let surface = input.shape.surface();
    let start = start_of(&input, &medium);
    let mut tally = tally_for(&input, &medium, surface);
    let dipole = Dipole::new(&medium);
    let mut light = FuzzLight {
        direction: Vec3::new(0.3, 0.0, -1.0).normalize(),
        sigma_t: medium.sigma_t(),
        surface_depth: |p| -p.z,
    };
    let mut handoff = PlanarHandoff {
        dipole: &dipole,
        irradiance: UnitIrradiance,
        exit: ExitWeight::diffuse(&medium),
    };
    let mut rng = stream(input.seed.0, input.seed.1);
    let eye = eye_walk(
        &medium,
        surface,
        &input.config,
        &start,
        &mut light,
        &mut handoff,
        &mut tally,
        &mut rng,
    );
    check_summary(&input, &start, &eye.walk, &tally);
    finite_nonneg("directional", eye.directional);
    finite_nonneg("diffuse", eye.diffuse);
    finite_nonneg("radiance", eye.radiance(medium.eta()));
    if input.config.method == Method::MonteCarlo {
        assert_eq!(eye.diffuse, 0.0);
    }
}
