//! Scenes in TOML: camera, lights, occluders, surface, material and render settings,
//! parsed with serde and validated into a [`render::Scene`](crate::render::Scene).
//!
//! Every error is one line naming the file, the bad value and what was expected (TOML
//! syntax errors name the line). Unknown keys are errors, so a typo cannot pass
//! silently. An example with every key:
//!
//! ```toml
//! [camera]
//! kind = "pinhole"            # or "orthographic" (position, direction, up, width)
//! position = [0, 2, 18]
//! look_at = [0, 0, 0]
//! up = [0, 1, 0]
//! fov_deg = 26                # horizontal field of view
//! resolution = [256, 256]     # box pixel filter
//!
//! [[light]]
//! kind = "point"              # radiant intensity I [W/sr], scalar or [r, g, b]
//! position = [8, 10, 12]
//! intensity = 300
//!
//! [[light]]
//! kind = "directional"        # propagation direction, irradiance E [W/m²]
//! direction = [0, -1, 0]
//! irradiance = 1.0
//!
//! [[occluder]]                # blocks light rays only, never camera rays
//! kind = "half_plane"         # or "parallelogram" (corner, u, v), or "grid"
//! origin = [0, 0, 5]          #   (corner, u, v, cells = [nu, nv], bar = 0.2)
//! normal = [0, 0, 1]
//! inward = [-1, 0, 0]
//!
//! [surface]
//! kind = "halfspace"          # or "slab" (thickness), "wedge" (angle_deg), or "mesh":
//!                             #   path = "out/meshes/bunny.obj" (OBJ/PLY/OFF, relative to
//!                             #   the working directory) or builtin = "bunny"; scale
//!                             #   (about the origin, default 1), translate = [x, y, z],
//!                             #   normals = "flat", distance = "exact" (the BVH's
//!                             #   exact core test and closest point) or "vertices"
//!                             #   (the paper's nearest-vertex k-d tree, for comparison)
//!
//! [material]
//! preset = "marble"           # Jensen et al. 2001 (mm⁻¹, η = 1.3, g = 0), or give
//! mm_per_unit = 1.0           #   sigma_a, sigma_s (scalar or [r, g, b]), g, eta
//! ks = 0.5                    # Phong gloss weight (times F_r) and exponent
//! exponent = 80
//!
//! [render]
//! method = "hybrid"           # mc | hybrid | hybrid-paper-diffusion | hybrid-paper |
//!                             #   hybrid-nearest | jensen | jensen-at-entry (crate::method)
//! placement = "paper"         # or "nearest": replaces a hybrid method's placement
//! core_depth = 5.0            # the hybrid's core depth in ℓ' (default the method's own:
//!                             #   5 for hybrid, 1 for the paper's)
//! spp = 16
//! seed = 1
//! max_events = 100000
//! shadow_roulette = 0.1       # transmittance floor of the shadow rays' (unbiased)
//!                             #   Russian roulette; 0 = exact connections
//! transport = "exact"         # at eta = 1: light through the medium is attenuated and
//!                             #   paths that leave it may re-enter; "straight": the
//!                             #   medium blocks light, a path that leaves ends
//! ```
//!
//! A preset's σ are per millimetre; `mm_per_unit` (default 1) is the length of one scene
//! unit in mm, so σ_scene = σ_mm · mm_per_unit. `eta` may override the preset's 1.3.

//!
//! The TOML's own shape is in `file.rs`; its validation into a scene in `build.rs`.

use std::path::Path;

use crate::render::{Scene, ShadowRoulette, Transport};

mod build;

pub use build::MESH_SPAN;
mod file;

use file::SceneFile;

/// The largest accepted image side in pixels.
pub const MAX_RESOLUTION: u32 = 16_384;

/// Why a scene cannot be read: one line naming the file, the bad value (or the TOML line)
/// and what was expected.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct SceneError(pub String);

/// The line (1-based) of byte `offset` in `text`.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Parses and validates a scene from TOML `text`; `name` labels errors and headers.
///
/// # Errors
/// A one-line message naming the bad value (or the TOML line) and what was expected.
pub fn parse_scene(name: &str, text: &str) -> Result<Scene, SceneError> {
    let file: SceneFile = toml::from_str(text).map_err(|e| {
        let message = e.message().replace('\n', " ");
        match e.span() {
            Some(span) => SceneError(format!(
                "{name}: line {}: {}",
                line_of(text, span.start),
                message.trim()
            )),
            None => SceneError(format!("{name}: {}", message.trim())),
        }
    })?;
    build::build(name, file).map_err(SceneError)
}

/// Reads, parses and validates the scene file at `path`.
///
/// # Errors
/// A one-line message: unreadable file, TOML error, or invalid value.
pub fn load_scene(path: &Path) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| SceneError(format!("cannot read scene {}: {e}", path.display())))?;
    let mut scene = parse_scene(&path.display().to_string(), &text)?;
    scene.name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scene")
        .to_string();
    Ok(scene)
}

/// The shadow-ray roulette with transmittance floor `floor`.
///
/// # Errors
/// `invalid shadow_roulette = X: expected a number in [0, 1)`.
pub fn shadow_roulette(floor: f64) -> Result<ShadowRoulette, String> {
    ShadowRoulette::new(floor as f32)
        .filter(|_| floor.is_finite())
        .ok_or_else(|| format!("invalid shadow_roulette = {floor}: expected a number in [0, 1)"))
}

/// clap: the `--transport` option's parser (`exact` or `straight`, as the scene file
/// spells them).
#[must_use]
pub fn transport_parser() -> impl clap::builder::TypedValueParser<Value = Transport> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(["exact", "straight"])
        .try_map(|name| name.parse::<Transport>())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[camera]
kind = "orthographic"
position = [0, 0, 10]
direction = [0, 0, -1]
width = 5
resolution = [8, 4]

[[light]]
kind = "point"
position = [0, 0, 100]
intensity = 10000

[[occluder]]
kind = "half_plane"
origin = [0, 0, 5]
normal = [0, 0, 1]
inward = [-1, 0, 0]

[surface]
kind = "halfspace"

[material]
sigma_a = 0.01
sigma_s = [0.99, 0.99, 0.99]

[render]
method = "mc"
spp = 4
"#;

    #[test]
    fn a_good_scene_parses() {
        let s = parse_scene("t.toml", GOOD).unwrap();
        assert_eq!((s.camera.width, s.camera.height), (8, 4));
        assert_eq!(s.settings.method, crate::method::Method::MonteCarlo);
        assert_eq!(s.settings.core_depth, None);
        let deep = parse_scene(
            "t.toml",
            &GOOD.replace("method = \"mc\"", "method = \"hybrid\"\ncore_depth = 3"),
        )
        .unwrap();
        assert_eq!(deep.settings.core_depth, Some(3.0));
        assert_eq!(deep.settings.method, crate::method::Method::HYBRID);
        assert!(s.material.grey);
        assert_eq!(s.lights.occluders.len(), 1);
    }

    #[test]
    fn presets_scale_by_mm_per_unit() {
        let text = GOOD.replace(
            "sigma_a = 0.01\nsigma_s = [0.99, 0.99, 0.99]",
            "preset = \"Skimmilk\"\nmm_per_unit = 10",
        );
        let s = parse_scene("t.toml", &text).unwrap();
        assert!((s.material.media[0].sigma_a() - 0.014).abs() < 1e-6);
        assert!((s.material.media[2].sigma_s() - 19.0).abs() < 1e-4);
        assert_eq!(s.material.media[0].eta(), 1.3);
        assert!(!s.material.grey);
    }

    #[test]
    fn bad_scenes_give_one_line_errors() {
        let cases = [
            (GOOD.replace("sigma_a = 0.01", "sigma_a = -0.01"), "sigma_a"),
            (GOOD.replace("sigma_a = 0.01", "sigma_a = nan"), "sigma_a"),
            (GOOD.replace("spp = 4", "spp = 0"), "spp"),
            (
                GOOD.replace("kind = \"halfspace\"", "kind = \"torus\""),
                "line",
            ),
            (GOOD.replace("width = 5", "width = 5\nzoom = 2"), "zoom"),
            (
                GOOD.replace(
                    "sigma_a = 0.01\nsigma_s = [0.99, 0.99, 0.99]",
                    "preset = \"jelly\"",
                ),
                "jelly",
            ),
            (GOOD.replace("method = \"mc\"", "method = \"pt\""), "pt"),
            (
                GOOD.replace("method = \"mc\"", "method = \"mc\"\ncore_depth = -1"),
                "invalid render core_depth = -1",
            ),
            ("[camera".to_string(), "line 1"),
        ];
        for (text, needle) in cases {
            let e = parse_scene("t.toml", &text).unwrap_err().to_string();
            assert!(!e.contains('\n'), "{e}");
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }
}
