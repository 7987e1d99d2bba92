//! The eye walk: a path from the camera, with next-event estimation at every scattering
//! event and, for the hybrid, the uniform-diffuse hand-off L_ud on a switch (method §6–7):
//! [`PlanarHandoff`] on a plane, [`ProbeHandoff`] on any [`ProbeSurface`].

use glam::Vec3;
use rand_core::Rng;

use super::{path, PathStart, Tally, WalkConfig, WalkSummary};
use crate::dipole::Dipole;
use crate::exit::{ExitLobe, ExitWeight};
use crate::frame::Frame;
use crate::geometry::{ProbeSurface, Surface};
use crate::hybrid::IsotropicSource;
use crate::incidence::IncidenceSampler;
use crate::medium::Medium;
use crate::phase::hg_eval;
use crate::rng::unit_f32;

/// Light arriving at a point inside the medium, sampled for next-event estimation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit propagation direction of the light at the point (from where it entered the
    /// medium toward the point).
    pub direction: Vec3,
    /// The incident radiance at the point along `direction` divided by the sampling pdf:
    /// the light's emission, the boundary's F_t, the in-medium attenuation e^(−σt s_i')
    /// and any geometric factor, as the connection defines them.
    pub value: f32,
}

/// The renderer's connection from a point inside the medium to its lights (next-event
/// estimation).
pub trait Connection {
    /// Samples the light arriving at `point`; `None` if none does (shadowed, or no light).
    fn sample_light<R: Rng + ?Sized>(&mut self, point: Vec3, rng: &mut R) -> Option<LightSample>;
}

/// The uniform-diffuse radiance L_ud of an isotropic source, as seen from the eye path's
/// entry point (method §6): the renderer samples the incidence point x_i on its surface.
pub trait Handoff {
    /// L_ud for `source`, weight w_iso included.
    fn uniform_diffuse<R: Rng + ?Sized>(&mut self, source: &IsotropicSource, rng: &mut R) -> f32;
}

/// The irradiance from the lights at a surface point, as the dipole needs it.
pub trait Irradiance {
    /// `Σ_l E_l(x_i)·W(ω_l)` at `point` with outward `normal`: each light's irradiance
    /// E_l (its cos θ included) times the hand-off's exit weight `exit.weight(ω_l)`
    /// toward that light (method §6.14). With the diffuse exit W is F_t(η, μ), and this is
    /// E(x_i)·F_t(η, ω_i), the flux per unit area that crosses into the medium there.
    fn irradiance(&mut self, point: Vec3, normal: Vec3, exit: &ExitLobe) -> f32;
}

/// The kernel's hand-off for a planar surface (the half-space): x_i sampled exactly from
/// the source's corrected dipole on the plane through its centre (method §7 on a plane).
///
/// With r sampled from the radial profile of R_da and φ uniform, the area pdf of x_i is
/// R_da(r)/R_da,total, so `L_ud = w_iso · R_da(r) · E W / (π · pdf) = w_iso · R_da,total ·
/// E(x_i) W / π` exactly (W the exit weight, F_t for the diffuse exit). Draws three ξ: the
/// dipole term, the radius, φ.
#[derive(Clone, Copy, Debug)]
pub struct PlanarHandoff<'a, E> {
    /// The medium's dipole (for the corrected pair of each source).
    pub dipole: &'a Dipole,
    /// The lights, as irradiance at a surface point.
    pub irradiance: E,
    /// The exit weight the irradiance is weighted by (method §6.14).
    pub exit: ExitWeight,
}

impl<E: Irradiance> Handoff for PlanarHandoff<'_, E> {
    fn uniform_diffuse<R: Rng + ?Sized>(&mut self, source: &IsotropicSource, rng: &mut R) -> f32 {
        let pair = source.dipole(self.dipole);
        let (xi_term, xi_radius, xi_phi) = (unit_f32(rng), unit_f32(rng), unit_f32(rng));
        let radius = pair.sample_radius_only(xi_term, xi_radius);
        let (sin_phi, cos_phi) = libm::sincosf(core::f32::consts::TAU * xi_phi);
        let frame = Frame::from_normal(source.normal);
        let x_i =
            source.centre + frame.to_world(Vec3::new(radius * cos_phi, radius * sin_phi, 0.0));
        let lobe = self
            .exit
            .lobe(&pair, source.centre, source.normal, x_i, source.normal);
        let flux = self.irradiance.irradiance(x_i, source.normal, &lobe);
        (f64::from(source.weight) * pair.total() * f64::from(flux) / core::f64::consts::PI) as f32
    }
}

/// The kernel's hand-off on any surface (method §6.11, §7): x_i sampled on the actual
/// surface around the source's centre c by the incidence sampler of method §7, from the
/// source's corrected-dipole profile R_da(·; z_ra), and
///
/// `L_ud = w_iso · R_da(‖x_i − c‖; z_ra) · E(x_i) W(ω_i) / (π · pdf(x_i))`
///
/// with E W from [`Irradiance`] at x_i and its outward normal (W the exit weight of
/// method §6.14, F_t(η, ω_i) for the diffuse exit), pdf the MIS density per
/// unit area ([`IncidenceSampler::sample`]). Returns 0 when no point is found or the
/// irradiance is not > 0. Draws the sampler's five ξ on every call. The host supplies the
/// probe query ([`ProbeSurface`]) and the irradiance; on a plane through c it has the
/// expectation of [`PlanarHandoff`].
#[derive(Debug)]
pub struct ProbeHandoff<'a, S: ?Sized, E> {
    /// The medium's surface, for the probes.
    pub surface: &'a S,
    /// The medium's dipole (for the corrected pair of each source).
    pub dipole: &'a Dipole,
    /// The lights, as irradiance at a surface point.
    pub irradiance: E,
    /// The sampler and its buffers (one per thread; its counters keep counting).
    pub sampler: &'a mut IncidenceSampler,
    /// The exit weight the irradiance is weighted by (method §6.14).
    pub exit: ExitWeight,
}

impl<S: ProbeSurface + ?Sized, E: Irradiance> Handoff for ProbeHandoff<'_, S, E> {
    fn uniform_diffuse<R: Rng + ?Sized>(&mut self, source: &IsotropicSource, rng: &mut R) -> f32 {
        let pair = source.dipole(self.dipole);
        let Some(x_i) = self
            .sampler
            .sample(self.surface, source.centre, source.normal, &pair, rng)
        else {
            return 0.0;
        };
        let lobe = self.exit.lobe(
            &pair,
            source.centre,
            source.normal,
            x_i.point.point,
            x_i.point.normal,
        );
        let flux = self
            .irradiance
            .irradiance(x_i.point.point, x_i.point.normal, &lobe);
        if !(flux > 0.0) {
            return 0.0;
        }
        (f64::from(source.weight)
            * pair.eval(x_i.distance)
            * f64::from(flux)
            * core::f64::consts::FRAC_1_PI
            / x_i.pdf) as f32
    }
}

/// A hand-off that contributes nothing (pure Monte Carlo eye walks never switch).
impl Handoff for () {
    fn uniform_diffuse<R: Rng + ?Sized>(&mut self, _: &IsotropicSource, _: &mut R) -> f32 {
        0.0
    }
}

/// What an eye walk found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeSummary {
    /// The walk's events, outcome and ledger.
    pub walk: WalkSummary,
    /// Radiance from next-event estimation at the path's events: all of it for pure
    /// Monte Carlo, the directional-diffuse part S_dd for the hybrid. It is radiance
    /// *inside* the medium times the start weight (which carries F_t(η, ω_o)); the
    /// radiance that leaves is `directional / η²` (the n² law of radiance across an
    /// interface), which a renderer applies. 1 at η = 1.
    pub directional: f64,
    /// The uniform-diffuse part L_ud from the hand-off (0 unless the hybrid switched).
    /// Already radiance outside: R_da is an exitance across the surface.
    pub diffuse: f64,
}

impl EyeSummary {
    /// The radiance that leaves the medium, `directional / η² + diffuse`, for a walk in
    /// a medium of relative index `eta`.
    #[must_use]
    pub fn radiance(&self, eta: f32) -> f64 {
        let eta = f64::from(eta);
        self.directional / (eta * eta) + self.diffuse
    }
}

/// Traces one eye path that entered the medium as `start` says (the refracted camera
/// ray, its weight carrying F_t(η, ω_o)).
///
/// At every scattering event that does not switch, next-event estimation adds
/// `w · α · p(ω_in · ω_l) · L` for a light sample from `connection` (w the weight that
/// arrived; drawn after the flight, before absorption). On a hybrid switch it adds the
/// hand-off's L_ud. The walk itself is [`super::photon_walk`]'s, so the same bounds,
/// outcomes and ledger apply.
///
/// # Example
/// The radiance leaving a half-space straight up under a unit directional light straight
/// down, by pure Monte Carlo (η = 1, isotropic scattering). At albedo 0.1, single
/// scattering, α/(8π), is most of it; the higher orders add a few per cent.
///
/// ```
/// use sss_kernel::geometry::HalfSpace;
/// use sss_kernel::walk::{eye_walk, Connection, LightSample, PathStart, WalkConfig};
/// use sss_kernel::{rng, Medium, Rng, Vec3};
///
/// /// Unit irradiance along −z, attenuated by e^(−σt·depth) on its way down.
/// struct Overhead {
///     sigma_t: f32,
/// }
///
/// impl Connection for Overhead {
///     fn sample_light<R: Rng + ?Sized>(&mut self, point: Vec3, _: &mut R) -> Option<LightSample> {
///         let value = libm::expf(self.sigma_t * point.z); // point.z ≤ 0 inside
///         Some(LightSample { direction: Vec3::NEG_Z, value })
///     }
/// }
///
/// let medium = Medium::new(0.9, 0.1, 0.0, 1.0)?; // σa, σs, g, η
/// // The camera ray enters at the origin along −z: the same start as a pencil beam.
/// let (start, _) = PathStart::pencil_beam(medium.eta());
/// let config = WalkConfig::default();
/// let mut light = Overhead { sigma_t: medium.sigma_t() };
/// let paths = 4_000;
/// let mut radiance = 0.0;
/// for path in 0..paths {
///     let mut stream = rng::stream(2, path);
///     // Pure Monte Carlo never hands off: `()` for the hand-off, and for the tally.
///     let eye = eye_walk(
///         &medium, &HalfSpace, &config, &start, &mut light, &mut (), &mut (), &mut stream,
///     );
///     assert_eq!(eye.diffuse, 0.0);
///     assert!(eye.walk.ledger.imbalance().abs() < 1e-12);
///     radiance += eye.radiance(medium.eta());
/// }
/// let radiance = radiance / paths as f64;
/// let single = f64::from(medium.albedo()) / (8.0 * core::f64::consts::PI);
/// assert!(radiance > single && radiance < 1.15 * single, "{radiance} vs {single}");
/// # Ok::<(), sss_kernel::MediumError>(())
/// ```
#[allow(clippy::too_many_arguments)] // medium, surface, config, start, three callbacks, rng
pub fn eye_walk<S, C, H, T, R>(
    medium: &Medium,
    surface: &S,
    config: &WalkConfig,
    start: &PathStart,
    connection: &mut C,
    handoff: &mut H,
    tally: &mut T,
    rng: &mut R,
) -> EyeSummary
where
    S: Surface + ?Sized,
    C: Connection + ?Sized,
    H: Handoff + ?Sized,
    T: Tally + ?Sized,
    R: Rng + ?Sized,
{
    let albedo = medium.albedo();
    let g = medium.g();
    let mut directional = 0.0_f64;
    let mut diffuse = 0.0_f64;
    let walk = path::trace(
        medium,
        surface,
        config,
        start,
        tally,
        rng,
        |rng, point, incoming, weight| {
            if let Some(light) = connection.sample_light(point, rng) {
                // Light propagating along `light.direction` scatters into the reversed eye
                // direction −incoming: cos θ = light.direction · (−incoming) in the
                // propagation convention of method §2.
                let cos_theta = -light.direction.dot(incoming);
                let phase = hg_eval(g, cos_theta);
                directional += f64::from(weight)
                    * f64::from(albedo)
                    * f64::from(phase)
                    * f64::from(light.value);
            }
        },
        |rng, source| {
            diffuse += f64::from(handoff.uniform_diffuse(source, rng));
        },
    );
    EyeSummary {
        walk,
        directional,
        diffuse,
    }
}
