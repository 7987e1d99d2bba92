//! The one straight-line light connection all three subsurface methods share
//! ([`super::light`]'s "The straight-line connection"): the kernel's
//! [`Connection`] for next-event estimation inside the medium, and its [`Irradiance`] at
//! surface points for the dipole's E(x_i).

use sss_kernel::exit::ExitLobe;
use sss_kernel::rng::unit_f32;
use sss_kernel::walk::{Connection, Irradiance, LightSample};
use sss_kernel::{Medium, Rng, Vec3};

use super::geometry::Geometry;
use super::light::Lights;
use super::roulette::ShadowRays;

/// The kernel's [`Connection`] over [`Lights::connect`], for one channel's medium.
pub struct StraightConnection<'a, G: ?Sized> {
    /// The medium's surface.
    pub geometry: &'a G,
    /// The lights and occluders.
    pub lights: &'a Lights,
    /// This channel's medium.
    pub medium: &'a Medium,
    /// The RGB channel (0, 1, 2).
    pub channel: usize,
    /// This channel's shadow rays ([`ShadowRoulette::rays`](super::roulette::ShadowRoulette::rays)).
    pub rays: ShadowRays,
}

impl<G: Geometry + ?Sized> Connection for StraightConnection<'_, G> {
    fn sample_light<R: Rng + ?Sized>(&mut self, point: Vec3, rng: &mut R) -> Option<LightSample> {
        let n = self.lights.lights.len();
        match n {
            0 => None,
            1 => self.lights.connect(
                self.geometry,
                self.medium,
                &self.lights.lights[0],
                point,
                self.channel,
                &self.rays,
                rng,
            ),
            _ => {
                let k = ((unit_f32(rng) * n as f32) as usize).min(n - 1);
                let mut sample = self.lights.connect(
                    self.geometry,
                    self.medium,
                    &self.lights.lights[k],
                    point,
                    self.channel,
                    &self.rays,
                    rng,
                )?;
                sample.value *= n as f32;
                Some(sample)
            }
        }
    }
}

/// The kernel's [`Irradiance`] over [`Lights::irradiance`], for one channel.
pub struct SurfaceIrradiance<'a, G: ?Sized> {
    /// The medium's surface.
    pub geometry: &'a G,
    /// The lights and occluders.
    pub lights: &'a Lights,
    /// The RGB channel.
    pub channel: usize,
    /// As in [`Lights::transmission`].
    pub through: Option<f32>,
}

impl<G: Geometry + ?Sized> Irradiance for SurfaceIrradiance<'_, G> {
    fn irradiance(&mut self, point: Vec3, normal: Vec3, exit: &ExitLobe) -> f32 {
        self.lights.irradiance(
            self.geometry,
            exit,
            point,
            normal,
            self.channel,
            self.through,
        )
    }
}
