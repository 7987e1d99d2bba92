//! The scene file's shape, as serde reads it (unknown keys are errors).

use serde::Deserialize;

use crate::method::{deserialize_placement, Method, Placement};
use crate::render::Transport;

/// A scalar or an RGB triple.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Rgb {
    /// The same value in every channel.
    Scalar(f64),
    /// One value per channel.
    Triple([f64; 3]),
}

impl Rgb {
    pub(super) fn channels(self) -> [f64; 3] {
        match self {
            Self::Scalar(v) => [v; 3],
            Self::Triple(t) => t,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SceneFile {
    pub(super) camera: CameraFile,
    #[serde(default, rename = "light")]
    pub(super) lights: Vec<LightFile>,
    #[serde(default, rename = "occluder")]
    pub(super) occluders: Vec<OccluderFile>,
    pub(super) surface: SurfaceFile,
    pub(super) material: MaterialFile,
    #[serde(default)]
    pub(super) render: RenderFile,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub(super) enum CameraFile {
    Pinhole {
        position: [f64; 3],
        look_at: [f64; 3],
        #[serde(default = "default_up")]
        up: [f64; 3],
        fov_deg: f64,
        resolution: [u32; 2],
    },
    Orthographic {
        position: [f64; 3],
        direction: [f64; 3],
        #[serde(default = "default_up")]
        up: [f64; 3],
        width: f64,
        resolution: [u32; 2],
    },
}

pub(super) fn default_up() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub(super) enum LightFile {
    Point {
        position: [f64; 3],
        intensity: Rgb,
    },
    Directional {
        direction: [f64; 3],
        irradiance: Rgb,
    },
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub(super) enum OccluderFile {
    Parallelogram {
        corner: [f64; 3],
        u: [f64; 3],
        v: [f64; 3],
    },
    HalfPlane {
        origin: [f64; 3],
        normal: [f64; 3],
        inward: [f64; 3],
    },
    Grid {
        corner: [f64; 3],
        u: [f64; 3],
        v: [f64; 3],
        cells: [u32; 2],
        bar: f64,
    },
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub(super) enum SurfaceFile {
    #[serde(alias = "half_space")]
    Halfspace,
    Slab {
        thickness: f64,
    },
    Wedge {
        angle_deg: f64,
    },
    Mesh {
        path: Option<String>,
        builtin: Option<String>,
        #[serde(default = "default_scale")]
        scale: f64,
        #[serde(default)]
        translate: [f64; 3],
        #[serde(default = "default_normals")]
        normals: String,
        distance: Option<String>,
    },
}

pub(super) fn default_scale() -> f64 {
    1.0
}

pub(super) fn default_normals() -> String {
    "flat".to_string()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MaterialFile {
    pub(super) preset: Option<String>,
    pub(super) mm_per_unit: Option<f64>,
    pub(super) sigma_a: Option<Rgb>,
    pub(super) sigma_s: Option<Rgb>,
    pub(super) g: Option<f64>,
    pub(super) eta: Option<f64>,
    #[serde(default)]
    pub(super) ks: f64,
    #[serde(default = "default_exponent")]
    pub(super) exponent: f64,
}

pub(super) fn default_exponent() -> f64 {
    50.0
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RenderFile {
    pub(super) method: Option<Method>,
    #[serde(default, deserialize_with = "deserialize_placement")]
    pub(super) placement: Option<Placement>,
    pub(super) spp: Option<u32>,
    pub(super) seed: Option<u64>,
    pub(super) max_events: Option<u32>,
    pub(super) shadow_roulette: Option<f64>,
    pub(super) transport: Option<Transport>,
    pub(super) core_depth: Option<f64>,
}
