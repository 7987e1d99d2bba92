//! `sss figures --tiny` (the hidden extra-small `--quick`) writes report.md and every
//! experiment's files.

mod common;

use common::sss;

#[test]
fn figures_tiny_writes_the_report_and_files() {
    let dir = std::env::temp_dir().join(format!("sss-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = sss(&[
        "figures",
        "--tiny",
        "--threads",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for file in [
        "report.md",
        "e1-slab.csv",
        "e1-slab.png",
        "e2-events.png",
        "e3-shadow.csv",
        "e3-shadow.png",
        "e4-wedge.csv",
        "e4-wedge.png",
        "e5-bunny.json",
        "e5-thick-reference.png",
        "e5-thin-hybrid.png",
        "frontier.json",
        "frontier-e3-45deg-eta1.3.png",
        "frontier-e5-thick.png",
    ] {
        assert!(dir.join(file).is_file(), "missing {file}");
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for needle in [
        "E1",
        "E2",
        "E3",
        "E4",
        "E5",
        "hybrid",
        "jensen",
        "rel. RMSE",
        "accuracy/speed frontier",
        "hybrid-paper-diffusion",
    ] {
        assert!(report.contains(needle), "report lacks {needle}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("e5-bunny.json")).unwrap()).unwrap();
    // Per variant: the reference, then mc, hybrid, hybrid-paper and jensen.
    assert_eq!(json["e5"].as_array().unwrap().len(), 10);
    // The frontier: per scene, pure MC and 4 models at the tiny size's 2 core depths.
    let frontier: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("frontier.json")).unwrap()).unwrap();
    let points = frontier.as_array().unwrap();
    assert_eq!(points.len(), 5 * (1 + 4 * 2));
    for p in points {
        let bias = p["bias"].as_f64().unwrap();
        assert!(bias >= 0.0 && bias.is_finite(), "{p}");
        assert!(p["seconds_per_spp"].as_f64().unwrap() > 0.0, "{p}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
