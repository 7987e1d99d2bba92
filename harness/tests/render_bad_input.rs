//! Invalid scenes and options: one line on stderr naming the problem, exit code 2, no
//! panic.

mod common;

use std::path::PathBuf;

const GOOD: &str = r#"
[camera]
kind = "orthographic"
position = [0, 0, 10]
direction = [0, 0, -1]
width = 5
resolution = [4, 4]

[[light]]
kind = "directional"
direction = [0, 0, -1]
irradiance = 1

[surface]
kind = "halfspace"

[material]
sigma_a = 0.01
sigma_s = 0.99

[render]
spp = 1
"#;

fn scene_file(dir: &PathBuf, name: &str, text: &str) -> String {
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

fn assert_one_line_error(args: &[&str], needle: &str) {
    let out = common::sss(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    assert!(
        stderr.contains(needle),
        "{args:?}: expected {needle:?} in {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn invalid_scenes_are_one_line_errors() {
    let dir = std::env::temp_dir().join(format!("sss-render-bad-{}", std::process::id()));
    let out = dir.join("o.exr");
    let out = out.to_str().unwrap();
    let cases = [
        ("syntax.toml", "[camera\nkind = 1".to_string(), "line 1"),
        (
            "negative.toml",
            GOOD.replace("sigma_a = 0.01", "sigma_a = -0.01"),
            "sigma_a",
        ),
        (
            "nan.toml",
            GOOD.replace("sigma_s = 0.99", "sigma_s = nan"),
            "sigma_s",
        ),
        (
            "preset.toml",
            GOOD.replace("sigma_a = 0.01\nsigma_s = 0.99", "preset = \"jelly\""),
            "unknown material preset \"jelly\"",
        ),
        ("spp.toml", GOOD.replace("spp = 1", "spp = 0"), "spp"),
        (
            "fov.toml",
            GOOD.replace("width = 5", "width = inf"),
            "width",
        ),
        (
            "key.toml",
            GOOD.replace("width = 5", "width = 5\nzoom = 3"),
            "zoom",
        ),
        (
            "eta.toml",
            GOOD.replace("sigma_s = 0.99", "sigma_s = 0.99\neta = 0"),
            "eta",
        ),
        (
            "distance.toml",
            GOOD.replace(
                "kind = \"halfspace\"",
                "kind = \"mesh\"\nbuiltin = \"bunny\"\ndistance = \"octree\"",
            ),
            "invalid surface distance = \"octree\": expected \"exact\" or \"vertices\"",
        ),
        (
            "roulette.toml",
            GOOD.replace("spp = 1", "spp = 1\nshadow_roulette = 1.5"),
            "invalid shadow_roulette = 1.5: expected a number in [0, 1)",
        ),
    ];
    for (name, text, needle) in &cases {
        let path = scene_file(&dir, name, text);
        assert_one_line_error(&["render", &path, "--out", out], needle);
    }
    let good = scene_file(&dir, "good.toml", GOOD);
    assert_one_line_error(&["render", &good, "--out", out, "--spp", "0"], "spp");
    assert_one_line_error(&["render", &good, "--out", "o.jpg"], ".exr or .png");
    assert_one_line_error(
        &["render", &good, "--out", out, "--shadow-roulette", "-0.1"],
        "shadow_roulette = -0.1",
    );
    assert_one_line_error(
        &["render", &good, "--out", out, "--time-budget", "nan"],
        "time-budget",
    );
    assert_one_line_error(
        &["render", "/nonexistent/scene.toml", "--out", out],
        "cannot read scene",
    );
    assert_one_line_error(
        &["render", &good, "--out", out, "--reference", &good],
        "EXR",
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn invalid_experiment_options_are_one_line_errors() {
    assert_one_line_error(&["shadow", "--spp", "0"], "spp");
    assert_one_line_error(&["shadow", "--light-angle", "nan"], "light-angle");
    assert_one_line_error(&["shadow", "--eta", "-1"], "eta");
    assert_one_line_error(&["shadow", "--width", "0"], "width");
    assert_one_line_error(&["wedge", "--angle", "90"], "angle");
    assert_one_line_error(&["wedge", "--max-thickness", "0"], "max-thickness");
    assert_one_line_error(&["wedge", "--ratio", "nan"], "ratio");
    assert_one_line_error(&["wedge", "--plot", "w.jpg"], "plot");
    assert_one_line_error(&["shadow", "--core-depth", "0"], "core_depth = 0");
    assert_one_line_error(&["wedge", "--core-depth", "nan"], "core_depth = NaN");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/shadow.toml");
    assert_one_line_error(
        &["render", scene, "--core-depth", "0.01", "--out", "x.png"],
        "core_depth = 0.01",
    );
    assert_one_line_error(&["frontier", "--out", "x", "--spp", "0"], "spp");
    assert_one_line_error(
        &["frontier", "--out", "x", "--reference-spp", "1"],
        "reference-spp = 1",
    );
    assert_one_line_error(
        &["frontier", "--out", "x", "--core-depths", "1,500"],
        "core_depth = 500",
    );
}

/// The surface the walk sees is the transformed mesh: a scale or translation that
/// overflows its coordinates or collapses its triangles is an error naming both.
#[test]
fn a_transformed_mesh_must_stay_finite_and_closed() {
    let scene = |surface: &str| {
        format!(
            "[camera]\nkind = \"pinhole\"\nfov_deg = 30\nup = [0, 1, 0]\nposition = [0, 6, 24]\nlook_at = [0, 4, 0]\nresolution = [4, 4]\n\
             [[light]]\nkind = \"directional\"\ndirection = [0, -1, 0]\nirradiance = 1\n\
             [surface]\nkind = \"mesh\"\nbuiltin = \"bunny\"\n{surface}\n\
             [material]\nsigma_a = 0.01\nsigma_s = 1\n"
        )
    };
    for (surface, words) in [
        ("scale = 3e38", "scale = 3e38"),
        (
            "translate = [3.4e38, 0, 0]",
            "translate = [3.4e38, 0.0, 0.0]",
        ),
        ("scale = 1e-40", "scale = 1e-40"),
        ("scale = 1e19", "reaches"),
        ("scale = 1e-20", "spans"),
    ] {
        let err = sss_harness::scene::parse_scene("t.toml", &scene(surface))
            .err()
            .unwrap_or_else(|| panic!("{surface} accepted"));
        assert!(
            err.0.starts_with("t.toml: mesh after surface") && err.0.contains(words),
            "{surface}: {}",
            err.0
        );
        assert!(!err.0.contains('\n'), "{}", err.0);
    }
    assert!(sss_harness::scene::parse_scene("t.toml", &scene("scale = 2")).is_ok());
}
