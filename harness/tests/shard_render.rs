//! Sharded renders: `sss render SCENE --shard I/N --partial FILE` and
//! `sss merge FILE… --out IMAGE`.
//!
//! * merged ≡ single render for N ∈ {1, 2, 3, 7} (56 spp = 7 passes: uneven shards) with
//!   different `--threads` per shard, for MC and the hybrid: the EXR's bytes (all of them
//!   but the `sss.seconds` attribute's value, which is a timing), the PNG's bytes, the
//!   report, the diagnostics; N > passes (empty shards);
//! * every refusal of `sss merge` for render partials, one line each; `--allow-partial`
//!   and the samples per pixel it records;
//! * a killed render shard leaves no partial, and rerunning it completes the set.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{sss, without_timings};
use serde_json::Value;
use sss_harness::output::exr::read_exr;
use sss_harness::shard::format::encode;
use sss_harness::shard::Partial;

/// A small scene: 32×32, a slab under a point light through a grid shade, with gloss;
/// 56 spp = 7 passes; a medium of albedo ≈ 0.98 (pure MC ≈ 15 events a path).
const SCENE: &str = r#"
[camera]
kind = "pinhole"
position = [0, -6, 8]
look_at = [0, 0, 0]
up = [0, 0, 1]
fov_deg = 40
resolution = [32, 32]

[[light]]
kind = "point"
position = [2, 3, 6]
intensity = 60

[[occluder]]
kind = "grid"
corner = [-3, -3, 2]
u = [6, 0, 0]
v = [0, 6, 0]
cells = [4, 4]
bar = 0.25

[surface]
kind = "slab"
thickness = 2

[material]
sigma_a = [0.02, 0.05, 0.1]
sigma_s = [2, 2, 2]
g = 0.3
eta = 1.3
ks = 0.5
exponent = 40

[render]
method = "hybrid"
spp = 56
seed = 7
"#;

/// A fresh directory for one test, holding `tile.toml` (the [`SCENE`]).
fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("shard-render")
        .join(name);
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).expect("temp dir");
    fs::write(d.join("tile.toml"), SCENE).expect("scene");
    d
}

fn scene(d: &Path) -> String {
    d.join("tile.toml").display().to_string()
}

fn ok(out: &Output, what: &str) -> String {
    assert!(
        out.status.success(),
        "{what} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).expect("UTF-8 stdout")
}

fn run(args: &[String]) -> Output {
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    sss(&argv)
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(ToString::to_string).collect()
}

/// `sss render SCENE OPTIONS… --shard I/N --partial DIR/part-I.sssp` with `threads`
/// threads (0: the default); returns the partial's path.
fn shard(render: &[String], index: u64, count: u64, threads: usize, dir: &Path) -> PathBuf {
    let path = dir.join(format!("part-{index}.sssp"));
    let mut args = render.to_vec();
    args.extend(strings(&[
        "--shard",
        &format!("{index}/{count}"),
        "--partial",
    ]));
    args.push(path.display().to_string());
    if threads > 0 {
        args.extend(strings(&["--threads", &threads.to_string()]));
    }
    ok(&run(&args), &format!("{args:?}"));
    path
}

/// All shards of `render` split `count` ways, with 1, 2 and the default threads in turn.
fn shards(render: &[String], count: u64, dir: &Path) -> Vec<PathBuf> {
    (0..count)
        .map(|i| shard(render, i, count, [1, 2, 0][i as usize % 3], dir))
        .collect()
}

fn merge(files: &[PathBuf], extra: &[&str]) -> Output {
    let mut args = strings(&["merge"]);
    args.extend(files.iter().map(|p| p.display().to_string()));
    args.extend(strings(extra));
    run(&args)
}

/// The unsharded render with `extra` options (`--out FILE`, …).
fn single(render: &[String], extra: &[&str]) -> String {
    let mut args = render.to_vec();
    args.extend(strings(extra));
    ok(&run(&args), "the single render")
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
}

/// An EXR file's bytes, taken apart: (magic and version, every header attribute record
/// but `sss.seconds` in file order, the `sss.seconds` value, the offset table relative to
/// its start, the pixel chunks). Equal parts are equal files but for the timing (whose
/// text may have another length, shifting the absolute offsets).
type ExrParts = (Vec<u8>, Vec<Vec<u8>>, String, Vec<u64>, Vec<u8>);

fn exr_parts(path: &Path) -> ExrParts {
    let b = fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(b[..4], [0x76, 0x2f, 0x31, 0x01], "not an EXR");
    let mut at = 8;
    let mut records = Vec::new();
    let mut seconds = String::new();
    while b[at] != 0 {
        let start = at;
        let name_end = at + b[at..].iter().position(|&c| c == 0).unwrap();
        let name = String::from_utf8(b[at..name_end].to_vec()).unwrap();
        at = name_end + 1;
        at += b[at..].iter().position(|&c| c == 0).unwrap() + 1;
        let size = u32_at(&b, at) as usize;
        at += 4;
        if name == "sss.seconds" {
            seconds = String::from_utf8(b[at..at + size].to_vec()).unwrap();
        } else {
            records.push(b[start..at + size].to_vec());
        }
        at += size;
    }
    let table = at + 1;
    let first = u64_at(&b, table) as usize;
    let offsets = (table..first)
        .step_by(8)
        .map(|i| u64_at(&b, i) - table as u64)
        .collect();
    (
        b[..8].to_vec(),
        records,
        seconds,
        offsets,
        b[first..].to_vec(),
    )
}

/// Asserts that two EXR files are the same bytes but for the `sss.seconds` value.
fn same_exr(merged: &Path, single: &Path, what: &str) {
    let (m, s) = (exr_parts(merged), exr_parts(single));
    assert!(!m.2.is_empty() && !s.2.is_empty(), "{what}: no sss.seconds");
    assert_eq!(m.0, s.0, "{what}: version");
    assert_eq!(m.1, s.1, "{what}: header attributes");
    assert_eq!(m.3, s.3, "{what}: offset table");
    assert!(m.4 == s.4, "{what}: pixel chunks differ");
    // And decoded: the same f32 bits.
    let (a, _) = read_exr(merged).unwrap();
    let (b, _) = read_exr(single).unwrap();
    let bits = |i: &sss_harness::output::image::RgbImage| -> Vec<u32> {
        i.pixels.iter().flatten().map(|v| v.to_bits()).collect()
    };
    assert_eq!(bits(&a), bits(&b), "{what}: pixels");
}

fn same_bytes(merged: &Path, single: &Path, what: &str) {
    assert!(
        fs::read(merged).unwrap() == fs::read(single).unwrap(),
        "{what}: {} and {} differ",
        merged.display(),
        single.display()
    );
}

fn report(text: &str) -> Value {
    without_timings(serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("{e}: {text}")))
}

fn render_args(d: &Path, method: &str) -> Vec<String> {
    strings(&["render", &scene(d), "--method", method])
}

fn bit_identical_for_shard_counts(method: &str) {
    let d = dir(method);
    let render = render_args(&d, method);
    let p = |name: &str| d.join(name).display().to_string();
    let single_report = report(&single(
        &render,
        &["--out", &p("single.exr"), "--json", "--diagnostics"],
    ));
    single(&render, &["--out", &p("single.png")]);
    assert!(
        single_report["mean"][0].as_f64().unwrap() > 0.0,
        "black image"
    );
    for count in [1, 2, 3, 7] {
        let dd = d.join(format!("n{count}"));
        fs::create_dir_all(&dd).unwrap();
        let files = shards(&render, count, &dd);
        let what = format!("{method}, N = {count}");
        let exr = dd.join("merged.exr");
        let text = ok(
            &merge(&files, &["--out", exr.to_str().unwrap(), "--json"]),
            &what,
        );
        same_exr(&exr, &d.join("single.exr"), &what);
        assert_eq!(report(&text), single_report, "{what}: report");
        // Any order of the files; the PNG too.
        let mut reversed = files.clone();
        reversed.reverse();
        let png = dd.join("merged.png");
        ok(&merge(&reversed, &["--out", png.to_str().unwrap()]), &what);
        same_bytes(&png, &d.join("single.png"), &format!("{what}, PNG"));
        if count == 3 {
            ok(
                &merge(&files, &["--out", exr.to_str().unwrap(), "--diagnostics"]),
                &what,
            );
            for name in ["kud.png", "events.png"] {
                same_bytes(
                    &dd.join(format!("merged-{name}")),
                    &d.join(format!("single-{name}")),
                    &format!("{what}, {name}"),
                );
            }
            for name in ["directional.exr", "diffuse.exr"] {
                same_exr(
                    &dd.join(format!("merged-{name}")),
                    &d.join(format!("single-{name}")),
                    &format!("{what}, {name}"),
                );
            }
        }
    }
}

#[test]
fn monte_carlo_renders_merge_bit_for_bit() {
    bit_identical_for_shard_counts("mc");
}

#[test]
fn hybrid_renders_merge_bit_for_bit() {
    bit_identical_for_shard_counts("hybrid");
}

#[test]
fn more_shards_than_passes() {
    // 16 spp = 2 passes in 3 shards: 0/3 is empty (passes 0..0), 1/3 = 0..1, 2/3 = 1..2.
    let d = dir("empty");
    let mut render = render_args(&d, "hybrid");
    render.extend(strings(&["--spp", "16"]));
    let files = shards(&render, 3, &d);
    let empty = Partial::read(&files[0]).unwrap();
    assert_eq!(empty.header.chunks.range(), 0..0);
    assert!(empty.payload().is_empty());
    let single_exr = d.join("single.exr");
    single(&render, &["--out", single_exr.to_str().unwrap()]);
    let exr = d.join("merged.exr");
    for set in [&files[..], &files[1..]] {
        ok(&merge(set, &["--out", exr.to_str().unwrap()]), "merge");
        same_exr(&exr, &single_exr, "N = 3 > 2 passes");
    }
}

/// Asserts that `out` failed with exit code 2 and one stderr line containing `needle`.
fn refused(out: &Output, needle: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "expected a refusal: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "not one line: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains(needle), "{stderr:?} lacks {needle:?}");
    assert!(out.stdout.is_empty(), "printed a result: {out:?}");
}

/// Rewrites the partial at `from` to `to` after `change` (of the header and payload),
/// with a valid checksum.
fn forge(
    from: &Path,
    to: &Path,
    change: impl FnOnce(&mut sss_harness::shard::Header, &mut Vec<u8>),
) {
    let p = Partial::read(from).unwrap();
    let mut header = p.header.clone();
    let mut payload = p.payload().to_vec();
    change(&mut header, &mut payload);
    fs::write(to, encode(&header, &payload, &p.trailer)).unwrap();
}

/// The render of [`SCENE`] by the hybrid at 24 spp (3 passes), with `extra` options
/// (which may replace those two).
fn base(d: &Path, extra: &[&str]) -> Vec<String> {
    let mut r = strings(&["render", &scene(d)]);
    for (key, value) in [("--method", "hybrid"), ("--spp", "24")] {
        if !extra.contains(&key) {
            r.extend(strings(&[key, value]));
        }
    }
    r.extend(strings(extra));
    r
}

#[test]
fn merge_refuses_mismatched_renders() {
    let d = dir("mismatch");
    let a = shard(&base(&d, &[]), 0, 2, 0, &d);
    let b = shard(&base(&d, &[]), 1, 2, 0, &d);
    let other = |name: &str, render: Vec<String>| {
        let dd = d.join(name);
        fs::create_dir_all(&dd).unwrap();
        shard(&render, 1, 2, 0, &dd)
    };
    let pair = |x: &PathBuf| merge(&[a.clone(), x.clone()], &["--out", "x.exr"]);

    let seed = other("seed", base(&d, &["--seed", "8"]));
    refused(&pair(&seed), "another run (seed 8, ");
    let method = other("method", base(&d, &["--method", "mc"]));
    refused(&pair(&method), "another run (method \"mc\"");
    let placement = other("placement", base(&d, &["--placement", "paper"]));
    refused(
        &pair(&placement),
        "another run (method \"hybrid-paper-diffusion\"",
    );
    let core = other("core", base(&d, &["--core-depth", "3"]));
    refused(&pair(&core), "another run (core_depth 3.0");
    let spp = other("spp", base(&d, &["--spp", "32"]));
    refused(&pair(&spp), "another run (spp 32");
    let events = other("events", base(&d, &["--max-events", "50"]));
    refused(&pair(&events), "another run (max_events 50");

    // Another scene: a value changed (the scene hash), the resolution, the name.
    let write_scene = |name: &str, text: &str| {
        let path = d.join(name);
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(&path, text).unwrap();
        let mut r = base(&d, &[]);
        r[1] = path.display().to_string();
        r
    };
    let changed = write_scene(
        "v/tile.toml",
        &SCENE.replace("intensity = 60", "intensity = 61"),
    );
    let scene_value = other("value", changed);
    refused(&pair(&scene_value), "another run (scene_hash");
    let smaller = write_scene(
        "r/tile.toml",
        &SCENE.replace("resolution = [32, 32]", "resolution = [32, 16]"),
    );
    let resolution = other("resolution", smaller);
    refused(&pair(&resolution), "another run (resolution [32,16]");
    let renamed = other("name", write_scene("renamed.toml", SCENE));
    refused(&pair(&renamed), "another run (scene \"renamed\"");
    // The same values written differently are the same scene.
    let comments = other(
        "comments",
        write_scene("copy/tile.toml", &format!("# a comment\n{SCENE}")),
    );
    let exr = d.join("ok.exr");
    ok(
        &merge(&[a.clone(), comments], &["--out", exr.to_str().unwrap()]),
        "the same scene, reformatted",
    );

    let version = d.join("version.sssp");
    forge(&b, &version, |h, _| h.tool = "sss 9.9.9".to_string());
    refused(&pair(&version), "another version (written by sss 9.9.9");
    // A slab partial is another kind.
    let slab = d.join("slab.sssp");
    ok(
        &sss(&[
            "slab",
            "--photons",
            "5000",
            "--shard",
            "1/2",
            "--partial",
            slab.to_str().unwrap(),
        ]),
        "slab shard",
    );
    refused(&pair(&slab), "another kind (slab partial");
    // Options of the other kind.
    refused(
        &merge(
            &[a.clone(), b.clone()],
            &["--out", "x.exr", "--csv", "x.csv"],
        ),
        "invalid --csv for render partials",
    );
    refused(
        &merge(&[a.clone(), b.clone()], &["--json"]),
        "without --out",
    );
    refused(
        &merge(std::slice::from_ref(&slab), &["--out", "x.exr"]),
        "invalid --out for slab partials",
    );
    refused(
        &merge(&[a.clone(), b.clone()], &["--out", "x.tiff"]),
        "expected a file name ending in .exr or .png",
    );
    assert!(!Path::new("x.exr").exists());
    // The right pair merges.
    ok(
        &merge(&[a, b], &["--out", exr.to_str().unwrap()]),
        "the right pair",
    );
}

#[test]
fn merge_refuses_duplicate_overlapping_corrupt_and_truncated_partials() {
    let d = dir("corrupt");
    let render = base(&d, &[]);
    let out = d.join("m.exr");
    let out = out.to_str().unwrap();
    let files = shards(&render, 3, &d);
    let (a, b, c) = (files[0].clone(), files[1].clone(), files[2].clone());
    refused(
        &merge(
            &[a.clone(), b.clone(), b.clone(), c.clone()],
            &["--out", out],
        ),
        "duplicate shard 1/3",
    );
    let dd = d.join("two");
    fs::create_dir_all(&dd).unwrap();
    let half = shard(&render, 0, 2, 0, &dd);
    refused(
        &merge(&[a.clone(), half, b.clone(), c.clone()], &["--out", out]),
        "overlapping chunk ranges",
    );

    let bytes = fs::read(&b).unwrap();
    let flipped = d.join("flipped.sssp");
    let mut f = bytes.clone();
    let at = f.len() / 2;
    f[at] ^= 0x01;
    fs::write(&flipped, &f).unwrap();
    refused(
        &merge(&[a.clone(), flipped, c.clone()], &["--out", out]),
        "corrupt: checksum",
    );
    let short = d.join("short.sssp");
    fs::write(&short, &bytes[..bytes.len() / 2]).unwrap();
    refused(
        &merge(&[a.clone(), short, c.clone()], &["--out", out]),
        "truncated",
    );
    // Consistent checksums, inconsistent contents.
    let records = d.join("records.sssp");
    forge(&b, &records, |h, _| h.payload.records = 2);
    refused(
        &merge(&[a.clone(), records, c.clone()], &["--out", out]),
        "inconsistent header",
    );
    let samples = d.join("samples.sssp");
    forge(&b, &samples, |_, payload| payload[15 * 16] ^= 1);
    refused(
        &merge(&[a.clone(), samples, c.clone()], &["--out", out]),
        "corrupt payload: pixel 0 holds 9 samples, the shard 8",
    );
    let kind = d.join("kind.sssp");
    forge(&b, &kind, |h, _| {
        h.kind = sss_harness::shard::Kind::Other("tiles".to_string())
    });
    refused(
        &merge(&[kind], &["--out", out]),
        "cannot merge partials of kind \"tiles\"",
    );
    assert!(!Path::new(out).exists(), "a refused merge wrote an image");
    ok(&merge(&[a, b, c], &["--out", out]), "the intact set");
}

/// A header may not make the merge allocate more than the files hold: resolutions and
/// samples per pixel beyond the renderer's limits are refused, and the film is allocated
/// only for a layout that a partial with passes has (an empty shard's header alone claims
/// nothing).
#[test]
fn merge_refuses_headers_that_claim_more_than_their_files_hold() {
    let d = dir("claims");
    let mut render = render_args(&d, "hybrid");
    render.extend(strings(&["--spp", "16"]));
    // 16 spp = 2 passes in 3 shards: 0/3 is empty.
    let empty = shard(&render, 0, 3, 1, &d);
    let exr = d.join("m.exr");
    let out = ["--out", exr.to_str().unwrap(), "--allow-partial"];
    let wide = d.join("wide.sssp");
    forge(&empty, &wide, |h, _| {
        h.run["resolution"] = serde_json::json!([16384, 16384]);
    });
    common::refused_allowing_partial(
        &merge(&[wide], &out),
        "no partial holds a film of this render's layout (16384x16384)",
    );
    let wider = d.join("wider.sssp");
    forge(&empty, &wider, |h, _| {
        h.run["resolution"] = serde_json::json!([16385, 1]);
    });
    common::refused_allowing_partial(
        &merge(&[wider], &out),
        "resolution 16385x1, expected 1 to 16384",
    );
    let deep = d.join("deep.sssp");
    forge(&empty, &deep, |h, _| {
        h.run["spp"] = serde_json::json!(1_u64 << 31)
    });
    common::refused_allowing_partial(
        &merge(&[deep], &out),
        "invalid spp = 2147483648: expected an integer from 1 to 16777216",
    );
}

#[test]
fn merge_names_missing_shards_unless_allowed() {
    let d = dir("missing");
    let render = render_args(&d, "hybrid");
    let files = shards(&render, 7, &d);
    let some: Vec<PathBuf> = files
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != 2 && *i != 5)
        .map(|(_, p)| p.clone())
        .collect();
    let exr = d.join("m.exr");
    refused(
        &merge(&some, &["--out", exr.to_str().unwrap()]),
        "missing shards 2/7, 5/7",
    );
    // Mixed shard counts name the missing passes.
    let dd = d.join("two");
    fs::create_dir_all(&dd).unwrap();
    let first_half = shard(&render, 0, 2, 2, &dd);
    refused(
        &merge(
            &[first_half.clone(), files[6].clone()],
            &["--out", exr.to_str().unwrap()],
        ),
        "missing passes 3..6 of 7",
    );

    // --allow-partial: shard 0/2 holds passes 0..3 = 24 of 56 spp; its image is the
    // 24-spp render's (sample k of a pixel does not depend on spp), bit for bit, and its
    // header says 24 spp of 56.
    let out = merge(
        std::slice::from_ref(&first_half),
        &["--out", exr.to_str().unwrap(), "--allow-partial", "--json"],
    );
    let text = ok(&out, "--allow-partial");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("missing shard 1/2")
            && stderr.contains("24 of 56 samples per pixel (42.86 %)"),
        "{stderr}"
    );
    let r = report(&text);
    assert_eq!(
        (r["spp"].as_u64(), r["spp_requested"].as_u64()),
        (Some(24), Some(56))
    );
    assert_eq!(r["stopped"], true);
    let (image, attrs) = read_exr(&exr).unwrap();
    let attr = |k: &str| {
        attrs
            .iter()
            .find(|(n, _)| n == k)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    assert_eq!(
        (attr("sss.spp"), attr("sss.spp_requested")),
        ("24".into(), "56".into())
    );
    let smaller = d.join("spp24.exr");
    let mut r24 = render.clone();
    r24.extend(strings(&[
        "--spp",
        "24",
        "--out",
        smaller.to_str().unwrap(),
    ]));
    ok(&run(&r24), "the 24-spp render");
    let (expected, _) = read_exr(&smaller).unwrap();
    assert_eq!(image, expected, "--allow-partial = the 24-spp render");
}

#[test]
fn bad_render_shard_options_are_one_line_errors() {
    let d = dir("options");
    let p = d.join("p.sssp");
    let p = p.to_str().unwrap();
    for (args, needle) in [
        (vec!["--shard", "3/3", "--partial", p], "shard = 3/3"),
        (vec!["--shard", "x", "--partial", p], "shard = x"),
        (
            vec!["--shard", "1/2", "--out", "x.exr"],
            "without --partial",
        ),
        (
            vec!["--shard", "1/2", "--partial", p, "--out", "x.exr"],
            "with --out",
        ),
        (vec!["--partial", p, "--json"], "--json"),
        (vec!["--partial", p, "--diagnostics"], "--diagnostics"),
        (vec!["--partial", p, "--time-budget", "5"], "--time-budget"),
    ] {
        let mut all = render_args(&d, "mc");
        all.extend(strings(&args));
        let out = run(&all);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle) && stderr.contains("expected"),
            "{stderr}"
        );
    }
    assert!(!Path::new(p).exists());
    // --partial alone is the whole render as shard 0/1.
    let out = ok(
        &run(&[
            render_args(&d, "mc"),
            strings(&["--spp", "8", "--partial", p]),
        ]
        .concat()),
        "--partial alone",
    );
    assert!(out.contains("shard 0/1"), "{out}");
}

#[test]
fn a_killed_render_shard_leaves_no_partial_and_its_rerun_completes_the_set() {
    let d = dir("killed");
    // Pure MC, 56 spp; shard 1/2 (passes 3..7, 32 spp) on one thread takes a while.
    let render = render_args(&d, "mc");
    let part = d.join("part-1.sssp");
    let mut child = Command::new(env!("CARGO_BIN_EXE_sss"))
        .args(&render)
        .args(["--quiet", "--shard", "1/2", "--threads", "1", "--partial"])
        .arg(&part)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("sss starts");
    // Kill it as soon as its temporary file holds the header (it is rendering).
    let started = Instant::now();
    let temp = loop {
        let found = fs::read_dir(&d)
            .unwrap()
            .filter_map(Result::ok)
            .map(|e| e.path())
            .find(|p| {
                p.to_string_lossy().ends_with(".tmp") && fs::metadata(p).is_ok_and(|m| m.len() > 16)
            });
        if let Some(t) = found {
            break t;
        }
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "no temporary file"
        );
        std::thread::sleep(Duration::from_millis(1));
    };
    assert!(
        child.try_wait().unwrap().is_none(),
        "the shard finished before it could be killed"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!part.exists(), "a killed shard left {}", part.display());
    assert!(temp.exists(), "the temporary file is the only trace");

    let a = shard(&render, 0, 2, 2, &d);
    let exr = d.join("merged.exr");
    let out = exr.to_str().unwrap();
    refused(
        &merge(std::slice::from_ref(&a), &["--out", out]),
        "missing shard 1/2",
    );
    refused(&merge(&[a.clone(), temp], &["--out", out]), "truncated");
    // Rerun only the missing shard: the set is complete and merges to the single render.
    let b = shard(&render, 1, 2, 2, &d);
    ok(&merge(&[a, b], &["--out", out]), "after the rerun");
    let single_exr = d.join("single.exr");
    single(&render, &["--out", single_exr.to_str().unwrap()]);
    same_exr(&exr, &single_exr, "after the rerun");
}

#[test]
fn the_render_partial_layout_is_the_documented_one() {
    let d = dir("layout");
    let path = shard(&base(&d, &[]), 1, 2, 0, &d);
    let p = Partial::read(&path).unwrap();
    let h: Value = serde_json::to_value(&p.header).unwrap();
    assert_eq!(h["kind"], "render");
    assert_eq!(h["seed"], 7);
    // 24 spp = 3 passes; shard 1/2 = passes ⌊3/2⌋..3 = 1..3, 16 samples per pixel.
    assert_eq!(
        h["chunks"],
        serde_json::json!({"start": 1, "end": 3, "total": 3, "size": 8})
    );
    assert_eq!(
        h["units"],
        serde_json::json!({"name": "samples per pixel", "shard": 16, "total": 24})
    );
    assert_eq!(
        h["payload"],
        serde_json::json!({"sections": ["film"], "records": 1, "record_bytes": 32 * 32 * 288})
    );
    let run = &h["run"];
    assert_eq!(run["scene"], "tile");
    assert_eq!(run["method"], "hybrid");
    assert_eq!(run["placement"], "nearest");
    assert_eq!(run["core_depth"], 5.0);
    assert_eq!(run["spp"], 24);
    assert_eq!(run["pass_spp"], 8);
    assert_eq!(run["resolution"], serde_json::json!([32, 32]));
    assert_eq!(run["scene_hash"].as_str().unwrap().len(), 16);
    assert!(h["command"]
        .as_str()
        .unwrap()
        .ends_with("--method hybrid --spp 24 --seed 7 --max-events 100000"));
    let payload = p.payload();
    assert_eq!(payload.len(), 32 * 32 * 288);
    // Each pixel: 15 i128 sums, then u64 samples (= 16), paths, …
    for k in [0, 517, 1023] {
        let at = k * 288 + 15 * 16;
        assert_eq!(u64_at(payload, at), 16, "pixel {k}");
    }
    assert_eq!(p.trailer.seconds.len(), 1);
}
