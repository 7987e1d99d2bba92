//! Images are bit-identical for any thread count, and for passes rendered apart and
//! folded in any order (method §8; the film's exact fixed-point sums).

mod common;

use indicatif::ProgressBar;
use sss_harness::experiment::events::ratio_medium;
use sss_harness::experiment::shadow::shadow_scene;
use sss_harness::experiment::wedge::wedge_scene;
use sss_harness::method::Method;
use sss_harness::output::exr::read_exr;
use sss_harness::parallel::Pool;
use sss_harness::render::{add_pass, render, render_pass, Film, FoldError, RenderSettings, Stop};
use sss_kernel::hybrid::SourcePlacement;

fn settings(method: Method, spp: u32) -> RenderSettings {
    RenderSettings {
        method,
        spp,
        seed: 5,
        max_events: 100_000,
        ..RenderSettings::default()
    }
}

#[test]
fn films_are_bit_identical_for_one_and_two_threads() {
    let medium = ratio_medium(100.0, 0.0, 1.3).unwrap();
    for method in [
        Method::MonteCarlo,
        Method::Hybrid(SourcePlacement::Paper),
        Method::Hybrid(SourcePlacement::Nearest),
        Method::Jensen(Default::default()),
    ] {
        // The wedge exercises the probe's two faces, the shadow scene the occluder.
        let scenes = [
            wedge_scene(medium, (24, 6), settings(method, 12), 30.0, 4.0).unwrap(),
            shadow_scene(medium, (24, 6), settings(method, 12), 45.0, 5.0).unwrap(),
        ];
        for scene in scenes {
            let one = render(
                &scene,
                &Pool::new(Some(1)).unwrap(),
                &ProgressBar::hidden(),
                &Stop::never(),
            );
            let two = render(
                &scene,
                &Pool::new(Some(2)).unwrap(),
                &ProgressBar::hidden(),
                &Stop::never(),
            );
            assert_eq!(one.film, two.film, "{method:?}");
            assert!(one.film.is_complete());
            assert!(
                one.film.pixels.iter().any(|p| p.value[0] > 0),
                "{method:?}: black"
            );
        }
    }
}

#[test]
fn passes_rendered_apart_fold_to_the_same_film_in_any_order() {
    let medium = ratio_medium(100.0, 0.0, 1.0).unwrap();
    let scene = shadow_scene(
        medium,
        (16, 4),
        settings(Method::Hybrid(SourcePlacement::Paper), 20),
        45.0,
        5.0,
    )
    .unwrap();
    let whole = render(
        &scene,
        &Pool::new(Some(2)).unwrap(),
        &ProgressBar::hidden(),
        &Stop::never(),
    )
    .film;
    let mut parts: Vec<_> = (0..3)
        .map(|p| render_pass(&scene, p, &ProgressBar::hidden()))
        .collect();
    parts.reverse();
    let mut folded = parts[0].clone();
    for p in &parts[1..] {
        folded.fold(p).unwrap();
    }
    assert_eq!(folded, whole);
    assert_eq!(folded.samples_per_pixel(), 20);
    assert!(
        folded.fold(&parts[0]).is_err(),
        "a pass folded twice is refused"
    );
}

#[test]
fn passes_added_in_place_give_the_folded_film_and_refuse_a_mismatch() {
    let medium = ratio_medium(100.0, 0.0, 1.0).unwrap();
    let scene = shadow_scene(medium, (16, 4), settings(Method::MonteCarlo, 20), 45.0, 5.0).unwrap();
    let bar = ProgressBar::hidden();
    let mut folded = render_pass(&scene, 0, &bar);
    for pass in 1..3 {
        folded.fold(&render_pass(&scene, pass, &bar)).unwrap();
    }
    let (camera, s) = (&scene.camera, &scene.settings);
    let mut film = Film::new(camera.width, camera.height, s.spp, s.seed);
    let pool = Pool::new(Some(2)).unwrap();
    for pass in [2, 0, 1] {
        pool.install(|| add_pass(&mut film, &scene, pass, &bar))
            .unwrap();
    }
    assert_eq!(film, folded);
    assert!(film.pixels.iter().any(|p| p.value[0] > 0), "black");
    let before = film.clone();
    assert_eq!(
        add_pass(&mut film, &scene, 1, &bar),
        Err(FoldError::Overlap(1))
    );
    assert_eq!(film, before, "a refused pass leaves the film unchanged");
    let mut other = Film::new(camera.width + 1, camera.height, s.spp, s.seed);
    assert_eq!(
        add_pass(&mut other, &scene, 0, &bar),
        Err(FoldError::Resolution)
    );
    let mut reseeded = Film::new(camera.width, camera.height, s.spp, s.seed + 1);
    assert_eq!(
        add_pass(&mut reseeded, &scene, 0, &bar),
        Err(FoldError::Render)
    );
}

#[test]
fn the_cli_writes_the_same_pixels_for_one_and_two_threads() {
    let dir = std::env::temp_dir().join(format!("sss-render-det-{}", std::process::id()));
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/wedge.toml");
    let mut images = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("t{threads}.exr"));
        let o = common::sss(&[
            "render",
            scene,
            "--method",
            "hybrid",
            "--core-depth",
            "1",
            "--spp",
            "8",
            "--threads",
            threads,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (image, attrs) = read_exr(&out).unwrap();
        assert!(
            attrs.contains(&("sss.spp".to_string(), "8".to_string())),
            "{attrs:?}"
        );
        assert!(attrs.contains(&("sss.method".to_string(), "hybrid".to_string())));
        assert!(attrs.contains(&("sss.core_depth".to_string(), "1".to_string())));
        images.push(image);
    }
    assert_eq!(images[0], images[1]);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_time_budget_keeps_the_passes_done() {
    let dir = std::env::temp_dir().join(format!("sss-render-budget-{}", std::process::id()));
    let out = dir.join("b.exr");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/wedge.toml");
    let o = common::sss(&[
        "render",
        scene,
        "--method",
        "mc",
        "--spp",
        "64",
        "--time-budget",
        "0",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["stopped"], true);
    assert_eq!(report["spp"], 8, "one pass of 8 samples per pixel");
    let (_, attrs) = read_exr(&out).unwrap();
    assert!(attrs.contains(&("sss.spp".to_string(), "8".to_string())));
    assert!(attrs.contains(&("sss.spp_requested".to_string(), "64".to_string())));
    let _ = std::fs::remove_dir_all(dir);
}
