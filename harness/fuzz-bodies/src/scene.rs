//! The TOML scene: [`scene_toml`] parses and validates a scene as `sss render` does, and
//! renders a few camera samples of every scene it accepts.

use arbitrary::Unstructured;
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

/// A number a scene key gets: edge values (zero, signed zero, subnormal, the f32 limits,
/// beyond f32, the TOML `inf` and `nan`) and ordinary magnitudes, in TOML syntax.
fn number(u: &mut Unstructured) -> arbitrary::Result<String> {
    const EDGES: &[&str] = &[
        "0", "-0.0", "1", "-1", "0.5", "2", "10", "1e-45", "1e-40", "1e-20", "3.4e38", "3.5e38",
        "1e300", "-3.4e38", "inf", "-inf", "nan", "1e18", "1e19", "0.999999",
    ];
    Ok(if u.ratio(1, 3)? {
        (*u.choose(EDGES)?).to_string()
    } else {
        let x: f64 =
            u.int_in_range(-1000..=1000_i32)? as f64 / f64::from(u.int_in_range(1..=64_u8)?);
        format!("{x:?}")
    })
}

/// An unsigned integer for counts and resolutions: 0, 1, the limits and beyond.
fn count(u: &mut Unstructured) -> arbitrary::Result<String> {
    const EDGES: &[&str] = &[
        "0",
        "1",
        "2",
        "3",
        "8",
        "16384",
        "16385",
        "16777216",
        "16777217",
        "4294967295",
        "4294967296",
        "-1",
    ];
    Ok(if u.ratio(1, 2)? {
        (*u.choose(EDGES)?).to_string()
    } else {
        u.int_in_range(1..=64_u32)?.to_string()
    })
}

fn vector(u: &mut Unstructured) -> arbitrary::Result<String> {
    Ok(format!("[{}, {}, {}]", number(u)?, number(u)?, number(u)?))
}

fn rgb(u: &mut Unstructured) -> arbitrary::Result<String> {
    if u.arbitrary()? {
        vector(u)
    } else {
        number(u)
    }
}

/// One scene of every shape the file format has, with hostile values in every key.
fn structured_scene(u: &mut Unstructured) -> arbitrary::Result<String> {
    let mut t = String::from("[camera]\n");
    let resolution = format!("[{}, {}]", count(u)?, count(u)?);
    if u.arbitrary()? {
        t += &format!(
            "kind = \"pinhole\"\nposition = {}\nlook_at = {}\nup = {}\nfov_deg = {}\nresolution = {resolution}\n",
            vector(u)?,
            vector(u)?,
            vector(u)?,
            number(u)?
        );
    } else {
        t += &format!(
            "kind = \"orthographic\"\nposition = {}\ndirection = {}\nup = {}\nwidth = {}\nresolution = {resolution}\n",
            vector(u)?,
            vector(u)?,
            vector(u)?,
            number(u)?
        );
    }
    for _ in 0..u.int_in_range(0..=3_u8)? {
        t += &if u.arbitrary()? {
            format!(
                "[[light]]\nkind = \"point\"\nposition = {}\nintensity = {}\n",
                vector(u)?,
                rgb(u)?
            )
        } else {
            format!(
                "[[light]]\nkind = \"directional\"\ndirection = {}\nirradiance = {}\n",
                vector(u)?,
                rgb(u)?
            )
        };
    }
    for _ in 0..u.int_in_range(0..=2_u8)? {
        t += &match u.int_in_range(0..=2_u8)? {
            0 => format!("[[occluder]]\nkind = \"parallelogram\"\ncorner = {}\nu = {}\nv = {}\n", vector(u)?, vector(u)?, vector(u)?),
            1 => format!("[[occluder]]\nkind = \"half_plane\"\norigin = {}\nnormal = {}\ninward = {}\n", vector(u)?, vector(u)?, vector(u)?),
            _ => format!(
                "[[occluder]]\nkind = \"grid\"\ncorner = {}\nu = {}\nv = {}\ncells = [{}, {}]\nbar = {}\n",
                vector(u)?, vector(u)?, vector(u)?, count(u)?, count(u)?, number(u)?
            ),
        };
    }
    t += &match u.int_in_range(0..=4_u8)? {
        0 => "[surface]\nkind = \"halfspace\"\n".to_string(),
        1 => format!("[surface]\nkind = \"slab\"\nthickness = {}\n", number(u)?),
        2 => format!("[surface]\nkind = \"wedge\"\nangle_deg = {}\n", number(u)?),
        // The built-in bunny is the one mesh every build has; a scaled or moved copy.
        _ => format!(
            "[surface]\nkind = \"mesh\"\nbuiltin = \"bunny\"\nscale = {}\ntranslate = {}\ndistance = \"{}\"\n",
            number(u)?,
            vector(u)?,
            if u.arbitrary()? { "exact" } else { "vertices" }
        ),
    };
    t += "[material]\n";
    if u.ratio(1, 4)? {
        t += &format!(
            "preset = \"{}\"\nmm_per_unit = {}\n",
            u.choose(&["marble", "skin1", "ketchup", "jelly"])?,
            number(u)?
        );
    } else {
        t += &format!(
            "sigma_a = {}\nsigma_s = {}\ng = {}\neta = {}\n",
            rgb(u)?,
            rgb(u)?,
            number(u)?,
            number(u)?
        );
    }
    t += &format!("ks = {}\nexponent = {}\n", number(u)?, number(u)?);
    t += &format!(
        "[render]\nmethod = \"{}\"\nspp = {}\nseed = {}\nmax_events = {}\nshadow_roulette = {}\ntransport = \"{}\"\n",
        u.choose(&["mc", "hybrid", "hybrid-paper", "hybrid-nearest", "jensen", "jensen-at-entry", "dipole"])?,
        count(u)?,
        u.arbitrary::<u64>()?,
        count(u)?,
        number(u)?,
        u.choose(&["exact", "straight"])?
    );
    if u.arbitrary()? {
        t += &format!("placement = \"{}\"\n", u.choose(&["paper", "nearest"])?);
    }
    Ok(t)
}

/// Fuzz target `scene_structured`: the bytes choose a scene of every shape the format has
/// (both cameras, up to three lights and two occluders of each kind, every surface
/// including the built-in bunny scaled and moved, a preset or explicit media, every render
/// setting), with edge values in every key (zero, signed zero, subnormals, the f32 limits
/// and beyond, `inf`, `nan`, counts at and past their limits), and runs it through
/// [`scene_toml`]'s checks.
///
/// # Panics
/// When a property of [`scene_toml`] fails.
pub fn scene_structured(data: &[u8]) {
    let mut u = Unstructured::new(data);
    if let Ok(text) = structured_scene(&mut u) {
        scene_toml(text.as_bytes());
    }
}
