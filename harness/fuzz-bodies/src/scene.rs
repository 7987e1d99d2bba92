//! The TOML scene: [`scene_toml`] parses and validates a scene as `sss render` does, and
//! renders a few camera samples of every scene it accepts.

use sss_harness::render::integrator::render_sample;
use sss_harness::scene::{parse_scene, MAX_RESOLUTION};
use sss_kernel::incidence::IncidenceSampler;

use crate::Budget;

/// The heap a scene may hold while it is parsed and built: the TOML's own tree and the
/// scene (measured: at most 106 bytes per input byte, on scenes of 10 to 285 kB with
/// thousands of lights, occluders or array entries, and comments of 200 kB), plus the
/// largest built-in surface with its BVH and distance grid (the bunny: 1.5 MB measured on
/// 1,332 corpus scenes); the bound allows more than twice each.
pub const SCENE_BUDGET: Budget = Budget {
    fixed: 4 << 20,
    per_byte: 256,
};

/// Camera samples rendered of an accepted scene, at most: the four corners and the centre.
const SAMPLE_PIXELS: usize = 5;

/// Event bound above which an accepted scene is not rendered (its walks would make one
/// execution slow, not wrong).
const RENDER_MAX_EVENTS: u32 = 20_000;

/// Fuzz target `scene_toml`: the bytes (lossily made UTF-8) are a scene file.
///
/// Asserts:
/// * [`parse_scene`] answers `Ok` or a one-line, non-empty error that starts with the
///   file's name (every error names its file), never a panic;
/// * within [`SCENE_BUDGET`];
/// * an accepted scene has a camera frame of finite unit vectors, 1..=`MAX_RESOLUTION`
///   pixels a side, at least one sample per pixel and finite media;
/// * a few camera samples of an accepted scene (corners and centre, sample 0) are finite
///   and non-negative in every component, and count at most `max_events` events per path.
///
/// # Panics
/// When a property fails.
pub fn scene_toml(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let parsed = SCENE_BUDGET.check("scene_toml", data.len(), || parse_scene("fuzz.toml", &text));
    let scene = match parsed {
        Ok(scene) => scene,
        Err(e) => {
            let message = e.0;
            assert!(
                message.starts_with("fuzz.toml") && !message.contains('\n'),
                "a scene error is one line naming its file: {message:?}"
            );
            return;
        }
    };
    let camera = &scene.camera;
    for (name, v) in [
        ("forward", camera.forward),
        ("right", camera.right),
        ("up", camera.up),
    ] {
        assert!(
            v.is_finite() && (v.length() - 1.0).abs() < 1e-4,
            "camera {name} = {v:?} is not a unit vector"
        );
    }
    assert!(
        camera.position.is_finite(),
        "camera at {:?}",
        camera.position
    );
    assert!(
        (1..=MAX_RESOLUTION).contains(&camera.width)
            && (1..=MAX_RESOLUTION).contains(&camera.height),
        "resolution {}x{}",
        camera.width,
        camera.height
    );
    let settings = &scene.settings;
    assert!(settings.spp >= 1, "spp = {}", settings.spp);
    for m in &scene.material.media {
        assert!(
            m.sigma_t().is_finite() && m.sigma_t() > 0.0 && m.albedo().is_finite(),
            "medium {m:?}"
        );
    }
    if settings.max_events > RENDER_MAX_EVENTS {
        return;
    }
    let (w, h) = (camera.width - 1, camera.height - 1);
    let pixels = [(0, 0), (w, 0), (0, h), (w, h), (w / 2, h / 2)];
    let mut sampler = IncidenceSampler::new();
    for &(column, row) in pixels.iter().take(SAMPLE_PIXELS) {
        let value = render_sample(&scene, &scene.surface, column, row, 0, &mut sampler);
        for channel in 0..3 {
            for (what, x) in [
                ("gloss", value.gloss[channel]),
                ("directional", value.directional[channel]),
                ("diffuse", value.diffuse[channel]),
            ] {
                assert!(
                    x.is_finite() && x >= 0.0,
                    "pixel ({column}, {row}) {what}[{channel}] = {x}"
                );
            }
        }
        let paths = value.paths.max(1);
        assert!(
            value.events <= paths.saturating_mul(settings.max_events),
            "pixel ({column}, {row}): {} events on {} paths, bound {}",
            value.events,
            value.paths,
            settings.max_events
        );
    }
}
