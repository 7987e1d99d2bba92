//! The three subsurface estimators, per camera sample (method §5–7).
//!
//! Every sample: a camera ray (box filter: uniform in the pixel), its entry point x_o
//! from outside ([`Geometry::hit_from_outside`]; a miss is background 0), the
//! first-surface gloss of each light, then, per traced channel, the refracted eye ray
//! entering with weight F_t(η, ω_o):
//!
//! * **MC**: the kernel's eye walk, pure Monte Carlo, with next-event estimation through
//!   the straight-line connection ([`StraightConnection`]).
//! * **Hybrid**: the same walk with the switch rule; at a switch the kernel's
//!   [`ProbeHandoff`] samples x_i around the source's dipole centre by method §7
//!   ([`IncidenceSampler`]) from the source's corrected-dipole profile and adds
//!   `L_ud = w_iso · R_da(‖x_i − c‖; z_ra) · F_t(η, ω_i) E(x_i) / (π · pdf(x_i))`, with
//!   the irradiance from [`SurfaceIrradiance`].
//! * **Jensen**: S⁽¹⁾ + S_d. S⁽¹⁾: s_o' sampled along the refracted eye ray with pdf
//!   σt e^(−σt s_o') (a sample beyond the ray's exit from the medium scores 0), the
//!   straight-line connection to a light, `(σs/σt) F_t(ω_o) p(ω_i'·ω_o') · value`, where
//!   the connection's value carries F_t(ω_i) e^(−σt s_i') L_i; this is exactly what MC's
//!   first next-event estimate computes. S_d: x_i sampled around x_o by method §7 from
//!   R_d's profile, `(1/π) F_t(η, ω_o) R_d(‖x_i − x_o‖) · F_t(η, ω_i) E(x_i) / pdf`.
//!
//! **Choice (radiance across the boundary).** The eye walk (and S⁽¹⁾, the same estimator
//! at the first event) carries F_t(η, ω_o) times the radiance *inside* the medium along
//! the refracted eye ray; the radiance that leaves toward the camera is that divided by
//! η² (the n² law of radiance). The renderer divides the directional part (MC, hybrid
//! S_dd, Jensen S⁽¹⁾) by η²; the dipole terms (L_ud, S_d) are outside radiance already
//! (R_da and R_d are exitances, converted by 1/π). The light needs no such factor where
//! it enters: a collimated beam's irradiance F_t·E is what the connection carries. At
//! η = 1 nothing changes. Without the factor, pure MC at η = 1.3 reads 1.69 times the
//! photon walk's reflected radiance while the dipole terms do not.
//!
//! Random numbers per sample, in order: the pixel jitter (2 ξ), then per traced channel
//! the walk (MC, hybrid; the hand-off draws from the same stream when it runs) or, for
//! Jensen, the flight ξ, the light-choice ξ (only with several lights), then the five ξ
//! of the incidence sampler.

use sss_kernel::flight::sample_free_flight;
use sss_kernel::fresnel::{fresnel_transmittance, refract};
use sss_kernel::incidence::IncidenceSampler;
use sss_kernel::phase::hg_eval;
use sss_kernel::rng::{stream, unit_f32, Stream};
use sss_kernel::walk::{
    eye_walk, refract_in, Connection, LightSample, Outcome, PathStart, ProbeHandoff, WalkConfig,
};
use sss_kernel::{Medium, Vec3};

use super::connection::{StraightConnection, SurfaceIrradiance};
use super::film::{stream_index, SampleValue};
use super::geometry::Geometry;
use super::scene::Scene;
use crate::method::{Method, SingleScatter};

/// 1/π.
const INV_PI: f64 = std::f64::consts::FRAC_1_PI;

/// Renders one camera sample of pixel (`column`, `row`): sample `sample` of the render.
#[must_use]
pub fn render_sample<G: Geometry + ?Sized>(
    scene: &Scene,
    geometry: &G,
    column: u32,
    row: u32,
    sample: u32,
    sampler: &mut IncidenceSampler,
) -> SampleValue {
    let camera = &scene.camera;
    let pixel = u64::from(row) * u64::from(camera.width) + u64::from(column);
    let mut rng = stream(
        scene.settings.seed,
        stream_index(sample, camera.pixels(), pixel),
    );
    let (jx, jy) = (unit_f32(&mut rng), unit_f32(&mut rng));
    let ray = camera.ray(column as f32 + jx, row as f32 + jy);
    let mut out = SampleValue::default();
    let Some(entry) = geometry.hit_from_outside(ray.origin, ray.direction, f32::INFINITY) else {
        return out;
    };
    let to_viewer = -ray.direction;
    let material = &scene.material;
    for c in 0..3 {
        out.gloss[c] = f64::from(scene.lights.gloss(
            geometry,
            &material.gloss,
            material.media[c].eta(),
            entry.point,
            entry.normal,
            to_viewer,
            c,
            scene.through_medium(c),
        ));
    }
    for &c in material.traced_channels() {
        let medium = &material.media[c];
        let refraction = refract_in(ray.direction, entry.normal, medium.eta());
        if !(refraction.transmittance > 0.0) {
            continue;
        }
        let start = PathStart {
            entry,
            direction: refraction.direction,
            weight: refraction.transmittance,
        };
        out.paths += 1;
        let (directional, diffuse) = match scene.settings.method {
            Method::MonteCarlo | Method::Hybrid(_) | Method::HybridDiffusionExit(_) => walk(
                scene, geometry, medium, c, &start, sampler, &mut rng, &mut out,
            ),
            Method::Jensen(single) => jensen(
                scene, geometry, medium, c, &start, single, sampler, &mut rng,
            ),
            // Scenes refuse the dipole's closed form (it renders no image); were it here,
            // Jensen's estimate is the one that contains it.
            Method::Dipole => jensen(
                scene,
                geometry,
                medium,
                c,
                &start,
                SingleScatter::Connected,
                sampler,
                &mut rng,
            ),
        };
        // The walks and S⁽¹⁾ estimate F_t(ω_o) times the radiance inside the medium;
        // leaving it, radiance divides by η² (module docs). The dipole terms are already
        // outside radiance.
        let eta = f64::from(medium.eta());
        out.directional[c] = directional / (eta * eta);
        out.diffuse[c] = diffuse;
    }
    if material.grey {
        for c in 1..3 {
            out.directional[c] = out.directional[0];
            out.diffuse[c] = out.diffuse[0];
        }
    }
    out
}

/// MC or hybrid: the kernel's eye walk. Returns (directional, diffuse).
#[allow(clippy::too_many_arguments)] // the sample's context, kept flat for speed
fn walk<G: Geometry + ?Sized>(
    scene: &Scene,
    geometry: &G,
    medium: &Medium,
    channel: usize,
    start: &PathStart,
    sampler: &mut IncidenceSampler,
    rng: &mut Stream,
    out: &mut SampleValue,
) -> (f64, f64) {
    let method = scene
        .settings
        .method
        .walk()
        .unwrap_or(sss_kernel::walk::Method::MonteCarlo);
    let config = WalkConfig {
        max_events: scene.settings.max_events,
        ..WalkConfig::with_method(method)
    };
    let mut connection = StraightConnection {
        geometry,
        lights: &scene.lights,
        medium,
        channel,
        rays: scene.shadow_rays(channel),
    };
    let mut handoff = ProbeHandoff {
        surface: geometry,
        dipole: &scene.material.dipoles[channel],
        irradiance: SurfaceIrradiance {
            geometry,
            lights: &scene.lights,
            channel,
            through: scene.through_medium(channel),
        },
        sampler,
        exit: *scene
            .material
            .exit(scene.settings.method.exit().unwrap_or_default(), channel),
    };
    // The hybrid's core depth: the settings' override, else the method's own; validated
    // where it was given (the medium's own if it cannot apply).
    let core_depth = scene
        .settings
        .core_depth
        .or(scene.settings.method.core_depth());
    let cored;
    let medium = match core_depth {
        Some(k) if k != medium.core_depth_factor() => {
            cored = medium.with_core_depth_factor(k).unwrap_or(*medium);
            &cored
        }
        _ => medium,
    };
    // With exact transport at η = 1 a path that leaves the medium goes on in a straight
    // line and may enter it again (module docs); the event bound covers all its parts.
    let reenter = scene.follows_reentry();
    let (mut directional, mut diffuse) = (0.0, 0.0);
    let mut start = *start;
    let mut events = 0_u32;
    for _ in 0..MAX_REENTRIES {
        let mut exit = ExitCapture::default();
        let part = WalkConfig {
            max_events: config.max_events.saturating_sub(events).max(1),
            ..config
        };
        let summary = eye_walk(
            medium,
            geometry,
            &part,
            &start,
            &mut connection,
            &mut handoff,
            &mut exit,
            rng,
        );
        events = events.saturating_add(summary.walk.events);
        directional += summary.directional;
        diffuse += summary.diffuse;
        match summary.walk.outcome {
            Outcome::Switched => out.switched += 1,
            Outcome::Truncated => out.truncated += 1,
            _ => {}
        }
        if !(reenter && summary.walk.outcome == Outcome::Exited && events < config.max_events) {
            break;
        }
        let Some((point, direction, weight)) = exit.last else {
            break;
        };
        let Some(entry) = geometry.hit_from_outside(point, direction, f32::INFINITY) else {
            break;
        };
        start = PathStart {
            entry,
            direction,
            weight,
        };
    }
    out.events += events;
    (directional, diffuse)
}

/// The most times one eye path re-enters the medium (exact transport).
pub const MAX_REENTRIES: usize = 64;

/// The last exit of a walk: point, outside direction, weight.
#[derive(Default)]
struct ExitCapture {
    last: Option<(Vec3, Vec3, f32)>,
}

impl sss_kernel::walk::Tally for ExitCapture {
    fn exit(&mut self, point: Vec3, direction: Vec3, weight: f32) {
        self.last = Some((point, direction, weight));
    }
}

/// Jensen et al. 2001: (S⁽¹⁾, S_d) for one channel (module docs).
#[allow(clippy::too_many_arguments)] // the sample's context, kept flat for speed
fn jensen<G: Geometry + ?Sized>(
    scene: &Scene,
    geometry: &G,
    medium: &Medium,
    channel: usize,
    start: &PathStart,
    single_scatter: SingleScatter,
    sampler: &mut IncidenceSampler,
    rng: &mut Stream,
) -> (f64, f64) {
    // S⁽¹⁾: one flight along the refracted eye ray.
    let flight = sample_free_flight(medium.sigma_t(), unit_f32(rng));
    let mut single = 0.0;
    let inside = geometry
        .intersect(start.entry.point, start.direction, flight)
        .is_none();
    let mut connection = StraightConnection {
        geometry,
        lights: &scene.lights,
        medium,
        channel,
        rays: scene.shadow_rays(channel),
    };
    if inside {
        let p = start.entry.point + start.direction * flight;
        let light = match single_scatter {
            SingleScatter::Connected => connection.sample_light(p, rng),
            SingleScatter::AtEntry => {
                at_entry_light(scene, geometry, medium, channel, start, p, rng)
            }
        };
        if let Some(light) = light {
            let cos_theta = -light.direction.dot(start.direction);
            single = f64::from(start.weight)
                * f64::from(medium.albedo())
                * f64::from(hg_eval(medium.g(), cos_theta))
                * f64::from(light.value);
        }
    }
    // S_d around x_o from R_d's profile.
    let dipole = &scene.material.dipoles[channel];
    let pair = dipole.pair();
    let mut diffusion = 0.0;
    if let Some(x_i) = sampler.sample(geometry, start.entry.point, start.entry.normal, pair, rng) {
        let flux = scene.lights.irradiance(
            geometry,
            &scene
                .material
                .exit(sss_kernel::exit::ExitModel::Diffuse, channel)
                .plane_lobe(x_i.point.normal),
            x_i.point.point,
            x_i.point.normal,
            channel,
            scene.through_medium(channel),
        );
        if flux > 0.0 {
            let r_d = dipole.reduced_albedo() * pair.eval(x_i.distance);
            diffusion = INV_PI * f64::from(start.weight) * r_d * f64::from(flux) / x_i.pdf;
        }
    }
    (single, diffusion)
}

/// The light at `p` as [`SingleScatter::AtEntry`] evaluates it: one light (chosen as
/// the connection chooses), seen from the entry point x_o (direction, visibility,
/// emission, F_t there), refracted at x_o, and followed back from `p` along the reversed
/// refracted direction to the surface for the attenuation.
fn at_entry_light<G: Geometry + ?Sized>(
    scene: &Scene,
    geometry: &G,
    medium: &Medium,
    channel: usize,
    start: &PathStart,
    p: Vec3,
    rng: &mut Stream,
) -> Option<LightSample> {
    let lights = &scene.lights.lights;
    let (light, weight) = match lights.len() {
        0 => return None,
        1 => (&lights[0], 1.0),
        n => {
            let k = ((unit_f32(rng) * n as f32) as usize).min(n - 1);
            (&lights[k], n as f32)
        }
    };
    let x_o = start.entry;
    let toward = light.toward(x_o.point)?;
    if !scene
        .lights
        .visible(geometry, x_o.point, x_o.normal, &toward)
    {
        return None;
    }
    let cos = x_o.normal.dot(toward.direction);
    let f_t = fresnel_transmittance(medium.eta(), cos);
    let direction = refract(-toward.direction, x_o.normal, medium.eta())?;
    let back = geometry.intersect(p, -direction, f32::MAX)?;
    let value = weight
        * light.emission(x_o.point, channel)
        * f_t
        * libm::expf(-medium.sigma_t() * back.distance);
    (value > 0.0 && value.is_finite()).then_some(LightSample { direction, value })
}
