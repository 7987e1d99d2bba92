//! A full disk never leaves a half-written file under its final name: every file `sss`
//! writes (EXR and PNG images, plots, CSV, partial files) goes to a temporary name first
//! and is renamed only when complete.
//!
//! Each case runs `sss` in a child whose file-size limit (`ulimit -f`, RLIMIT_FSIZE) is far
//! below the output's size, so the write fails part way, as on a full disk (the kernel
//! stops the child with SIGXFSZ). The final name must then still hold what it held before
//! (here the text `OLD`): never a truncated file. Each case also runs without the limit,
//! to show that the same command does write the file.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The file-size limit of the limited runs, in 1024-byte blocks (bash's `ulimit -f`).
const LIMIT_BLOCKS: u32 = 4;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("output-safety-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `sss ARGS` under `ulimit -f LIMIT_BLOCKS` (or with no limit); true if it succeeded.
fn run(args: &[String], limited: bool) -> bool {
    let limit = if limited {
        format!("ulimit -f {LIMIT_BLOCKS}; ")
    } else {
        String::new()
    };
    let status = Command::new("bash")
        .arg("-c")
        .arg(format!("{limit}exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_sss"))
        .args(args)
        .arg("--quiet")
        .output()
        .expect("bash runs")
        .status;
    status.success()
}

/// The case: `args` writes `target` (larger than the limit). Limited, the run fails and
/// `target` keeps its old content; unlimited, it succeeds and `target` is new and larger
/// than the limit.
fn check(target: &Path, args: &[String]) {
    std::fs::write(target, "OLD").unwrap();
    assert!(
        !run(args, true),
        "sss {args:?} succeeded under a {LIMIT_BLOCKS} KiB file-size limit"
    );
    assert_eq!(
        std::fs::read(target).unwrap(),
        b"OLD",
        "{} was changed by a failed write",
        target.display()
    );
    assert!(run(args, false), "sss {args:?} failed without a limit");
    let written = std::fs::metadata(target).unwrap().len();
    assert!(
        written > u64::from(LIMIT_BLOCKS) * 1024,
        "{}: {written} bytes, expected more than the limit",
        target.display()
    );
}

fn s(items: &[&str]) -> Vec<String> {
    items.iter().map(|x| (*x).to_string()).collect()
}

#[test]
fn a_slab_csv_and_plot_are_never_half_written() {
    let d = dir("slab");
    let csv = d.join("slab.csv");
    let args = |csv: &Path, plot: &Path| {
        let mut a = s(&["slab", "--photons", "2000", "--csv"]);
        a.push(csv.display().to_string());
        a.push("--plot".into());
        a.push(plot.display().to_string());
        a
    };
    // The CSV (200 rings × 6 columns, about 20 KB) with a plot beside it.
    check(&csv, &args(&csv, &d.join("slab.png")));
    // The plot alone (PNG, about 150 KB).
    let plot = d.join("plot.png");
    let mut a = s(&["slab", "--photons", "2000", "--method", "dipole", "--plot"]);
    a.push(plot.display().to_string());
    check(&plot, &a);
}

#[test]
fn a_render_and_a_partial_file_are_never_half_written() {
    let d = dir("render");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/bunny.toml");
    let scene = scene.display().to_string();
    for out in ["bunny.exr", "bunny.png"] {
        let target = d.join(out);
        let mut a = s(&[
            "render", &scene, "--spp", "1", "--method", "jensen", "--out",
        ]);
        a.push(target.display().to_string());
        check(&target, &a);
    }
    let partial = d.join("part.sssp");
    let mut a = s(&["slab", "--photons", "20000", "--method", "mc", "--partial"]);
    a.push(partial.display().to_string());
    check(&partial, &a);
}
