//! What a render needs, apart from the loop that renders it ([`super::passes`]): the
//! [`Scene`] and its [`RenderSettings`].

use crate::method::Method;

use super::camera::Camera;
use super::geometry::SceneSurface;
use super::light::Lights;
use super::material::Material;
use super::roulette::{ShadowRays, ShadowRoulette};

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// The estimator (any [`Method`] but the dipole's closed form).
    pub method: Method,
    /// Samples per pixel (≥ 1).
    pub spp: u32,
    /// The seed of every stream.
    pub seed: u64,
    /// The most scattering events per eye path.
    pub max_events: u32,
    /// Russian roulette on the light connections' shadow rays (unbiased; see
    /// [`super::light`]'s "Shadow-ray roulette").
    pub shadow_roulette: ShadowRoulette,
    /// Light and paths that meet the medium again ([`super::light`]'s "Light through the
    /// medium"; [`Scene::through_medium`], [`Scene::follows_reentry`]).
    pub transport: Transport,
    /// The hybrid's core depth factor k (the core is k·ℓ' deep, method §6.2) in place of
    /// the method's own ([`Method::core_depth`]); `None` keeps the method's.
    pub core_depth: Option<f32>,
}

/// How light and eye paths that leave the medium and meet it again are treated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Transport {
    /// Exact at η = 1: light rays are attenuated through other parts of the medium, and
    /// eye paths that leave it continue in a straight line and may enter it again (MC and
    /// hybrid). At η ≠ 1 it is [`Transport::Straight`].
    #[default]
    Exact,
    /// The straight-line model: the medium blocks light rays that would cross it again,
    /// and a path that leaves it ends.
    Straight,
}

impl Transport {
    /// The scene-file and command-line name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Straight => "straight",
        }
    }
}

impl std::str::FromStr for Transport {
    type Err = String;

    /// `exact` or `straight`; the error names the value.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "exact" => Ok(Self::Exact),
            "straight" => Ok(Self::Straight),
            other => Err(format!(
                "unknown transport \"{other}\": expected exact or straight"
            )),
        }
    }
}

impl<'de> serde::Deserialize<'de> for Transport {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            method: Method::HYBRID,
            spp: 16,
            seed: 1,
            max_events: 100_000,
            shadow_roulette: ShadowRoulette::default(),
            transport: Transport::Exact,
            core_depth: None,
        }
    }
}

/// Everything a render needs.
#[derive(Clone, Debug)]
pub struct Scene {
    /// A name for headers and reports (the scene file's stem).
    pub name: String,
    /// The camera and resolution.
    pub camera: Camera,
    /// Lights and occluders.
    pub lights: Lights,
    /// The medium's surface.
    pub surface: SceneSurface,
    /// The medium per channel and the gloss.
    pub material: Material,
    /// Method, spp, seed, bounds.
    pub settings: RenderSettings,
}

impl Scene {
    /// How light rays treat the medium they cross again, in `channel` (the `through` of
    /// [`Lights::transmission`]): `Some(σt)` of that channel's medium, attenuated, iff
    /// [`Scene::follows_reentry`]; `None`, blocked, otherwise.
    #[must_use]
    pub fn through_medium(&self, channel: usize) -> Option<f32> {
        self.follows_reentry()
            .then(|| self.material.media[channel.min(2)].sigma_t())
    }

    /// The light connections' shadow rays in `channel` (once per walk).
    #[must_use]
    pub fn shadow_rays(&self, channel: usize) -> ShadowRays {
        self.settings.shadow_roulette.rays(
            &self.material.media[channel.min(2)],
            self.through_medium(channel),
        )
    }

    /// Whether eye paths that leave the medium are followed back into it: exact
    /// transport and η = 1 in every channel.
    #[must_use]
    pub fn follows_reentry(&self) -> bool {
        self.settings.transport == Transport::Exact
            && self.material.media.iter().all(|m| m.eta() == 1.0)
    }
}
