//! E1's configuration through the mesh path: a large closed box mesh (200 × 200 × 100,
//! top face z = 0) seen by an orthographic camera straight down on the top face's centre
//! under a directional light renders the same as the analytic half-space, within Monte
//! Carlo error, for pure MC and the hybrid. Also: `kind = "mesh"` scenes parse (built-in
//! bunny) and bad meshes give one-line errors.

use sss_harness::mesh::builtin::box_mesh;
use sss_harness::parallel::Pool;
use sss_harness::render::mesh_geometry::MeshGeometry;
use sss_harness::render::{self, Scene, Stop};
use sss_harness::scene::parse_scene;
use sss_kernel::Vec3;

const E1: &str = r#"
[camera]
kind = "orthographic"
position = [0, 0, 10]
direction = [0, 0, -1]
up = [0, 1, 0]
width = 2
resolution = [48, 48]

[[light]]
kind = "directional"
direction = [0, 0, -1]
irradiance = 1

[surface]
kind = "halfspace"

[material]
sigma_a = 0.00990099
sigma_s = 0.990099
g = 0
eta = 1

[render]
spp = 4
seed = 7
"#;

/// The mean over pixels of channel 0 and its standard error (pixels are independent and,
/// in this uniformly lit scene, identically distributed).
fn mean_and_stderr(scene: &Scene) -> (f64, f64) {
    let progress = render::progress_bar(0, "test", true);
    let rendered = render::render(scene, &Pool::new(None).unwrap(), &progress, &Stop::never());
    let v: Vec<f64> = rendered
        .film
        .image()
        .iter()
        .map(|p| f64::from(p[0]))
        .collect();
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

#[test]
fn box_mesh_matches_the_half_space_for_mc_and_hybrid() {
    let half = parse_scene("e1.toml", E1).unwrap();
    let mesh = box_mesh(
        Vec3::new(-100.0, -100.0, -100.0),
        Vec3::new(100.0, 100.0, 0.0),
        1,
    );
    let mut boxed = half.clone();
    boxed.surface = MeshGeometry::new(&mesh).into_scene_surface();
    for method in ["mc", "hybrid"] {
        let m = method.parse::<sss_harness::method::Method>().unwrap();
        let (mut a, mut b) = (half.clone(), boxed.clone());
        a.settings.method = m;
        b.settings.method = m;
        // Different seeds: independent estimates.
        b.settings.seed = 8;
        let (ma, sa) = mean_and_stderr(&a);
        let (mb, sb) = mean_and_stderr(&b);
        let se = (sa * sa + sb * sb).sqrt();
        eprintln!("{method}: half-space {ma:.6} ± {sa:.2e}, box mesh {mb:.6} ± {sb:.2e}");
        assert!(ma > 0.0 && mb > 0.0, "{method}: {ma} {mb}");
        assert!(
            (ma - mb).abs() <= 4.0 * se,
            "{method}: half-space {ma:.6} ± {sa:.2e} vs box mesh {mb:.6} ± {sb:.2e}"
        );
    }
}

#[test]
fn builtin_bunny_scene_parses_and_renders() {
    let text = E1.replace(
        "kind = \"halfspace\"",
        "kind = \"mesh\"\nbuiltin = \"bunny\"\nscale = 0.5\ntranslate = [0, 0, -3]",
    );
    let mut scene = parse_scene("bunny.toml", &text).unwrap();
    scene.settings.spp = 1;
    let progress = render::progress_bar(0, "test", true);
    let r = render::render(&scene, &Pool::new(None).unwrap(), &progress, &Stop::never());
    assert!(r
        .film
        .image()
        .iter()
        .all(|p| p[0].is_finite() && p[0] >= 0.0));
}

#[test]
fn bad_mesh_surfaces_give_one_line_errors() {
    let cases = [
        ("path = \"/nonexistent/x.obj\"", "x.obj"),
        ("path = \"/nonexistent/x.stl\"", "stl"),
        ("builtin = \"dragon\"", "dragon"),
        ("builtin = \"bunny\"\nscale = -1", "scale"),
        ("builtin = \"bunny\"\nnormals = \"smooth\"", "normals"),
        ("", "exactly one of path and builtin"),
    ];
    for (fields, needle) in cases {
        let text = E1.replace(
            "kind = \"halfspace\"",
            &format!("kind = \"mesh\"\n{fields}"),
        );
        let e = parse_scene("s.toml", &text).unwrap_err().to_string();
        assert!(!e.contains('\n'), "not one line: {e:?}");
        assert!(
            e.contains("s.toml") && e.contains(needle),
            "{e:?} lacks {needle:?}"
        );
    }
    // A mesh file that is not closed.
    let dir = std::env::temp_dir().join(format!("sss-render-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let open = dir.join("open.off");
    std::fs::write(&open, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap();
    let text = E1.replace(
        "kind = \"halfspace\"",
        &format!("kind = \"mesh\"\npath = {:?}", open.display().to_string()),
    );
    let e = parse_scene("s.toml", &text).unwrap_err().to_string();
    assert!(!e.contains('\n') && e.contains("open.off"), "{e:?}");
}
