//! Sharded runs: `sss slab --shard I/N --partial FILE` and `sss merge`.
//!
//! * merged ≡ single run, bit for bit (JSON apart from `seconds`), for N ∈ {1, 2, 3, 7}
//!   (13 chunks: uneven shards) with different `--threads` per shard, for MC and the
//!   hybrid with both placements; `--method all` and the dipole; N > chunks (empty shards);
//! * every refusal of `sss merge`, one line each;
//! * a killed shard leaves no partial, and rerunning it completes the set with the same
//!   result;
//! * the file layout is the documented one.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{sss, without_timings};
use serde_json::Value;
use sss_harness::shard::format::encode;
use sss_harness::shard::{Partial, MAGIC};

/// 50 000 photons: 13 chunks of 4096, the last one partial.
const PHOTONS: &str = "50000";

/// A fresh directory for one test.
fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("shard")
        .join(name);
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).expect("temp dir");
    d
}

fn ok(out: &Output, what: &str) -> String {
    assert!(
        out.status.success(),
        "{what} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).expect("UTF-8 stdout")
}

fn json(text: &str) -> Value {
    serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("bad JSON ({e}): {text}"))
}

/// Runs shard `index`/`count` of `run` into `dir/part-INDEX.sssp` with `threads` threads
/// (0: the default), returning the path.
fn shard(run: &[&str], index: u64, count: u64, threads: usize, dir: &Path) -> PathBuf {
    let path = dir.join(format!("part-{index}.sssp"));
    let spec = format!("{index}/{count}");
    let mut args: Vec<String> = run.iter().map(ToString::to_string).collect();
    args.extend([
        "--shard".into(),
        spec,
        "--partial".into(),
        path.display().to_string(),
    ]);
    if threads > 0 {
        args.extend(["--threads".into(), threads.to_string()]);
    }
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(&sss(&argv), &format!("{argv:?}"));
    path
}

/// All shards of `run` split `count` ways, threads 1, 2, default in turn.
fn shards(run: &[&str], count: u64, dir: &Path) -> Vec<PathBuf> {
    (0..count)
        .map(|i| shard(run, i, count, [1, 2, 0][i as usize % 3], dir))
        .collect()
}

fn merge(files: &[PathBuf], extra: &[&str]) -> Output {
    let mut args: Vec<String> = vec!["merge".into()];
    args.extend(files.iter().map(|p| p.display().to_string()));
    args.extend(extra.iter().map(ToString::to_string));
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    sss(&argv)
}

fn merged_json(files: &[PathBuf]) -> Value {
    json(&ok(&merge(files, &["--json"]), "merge"))
}

fn single_json(run: &[&str]) -> Value {
    json(&ok(&sss(&[run, &["--json"]].concat()), "single run"))
}

/// Merged ≡ single, as text (serde_json writes the shortest round-trip form: equal text
/// is equal bits).
fn same(merged: Value, single: Value, what: &str) {
    assert_eq!(
        without_timings(merged).to_string(),
        without_timings(single).to_string(),
        "{what}"
    );
}

fn bit_identical_for_shard_counts(run: &[&str], name: &str) {
    let single = single_json(run);
    for count in [1, 2, 3, 7] {
        let d = dir(&format!("{name}-{count}"));
        let files = shards(run, count, &d);
        same(
            merged_json(&files),
            single.clone(),
            &format!("{name}, N = {count}"),
        );
        // Any order of the files on the command line.
        let mut reversed = files.clone();
        reversed.reverse();
        same(
            merged_json(&reversed),
            single.clone(),
            &format!("{name}, N = {count}, reversed"),
        );
    }
}

#[test]
fn monte_carlo_merges_bit_for_bit() {
    bit_identical_for_shard_counts(
        &[
            "slab",
            "--method",
            "mc",
            "--photons",
            PHOTONS,
            "--seed",
            "21",
        ],
        "mc",
    );
}

#[test]
fn hybrid_paper_merges_bit_for_bit() {
    bit_identical_for_shard_counts(
        &[
            "slab",
            "--method",
            "hybrid",
            "--placement",
            "paper",
            "--photons",
            PHOTONS,
            "--seed",
            "22",
        ],
        "paper",
    );
}

#[test]
fn hybrid_nearest_merges_bit_for_bit() {
    bit_identical_for_shard_counts(
        &[
            "slab",
            "--method",
            "hybrid",
            "--placement",
            "nearest",
            "--photons",
            PHOTONS,
            "--seed",
            "23",
            "--eta",
            "1.3",
            "--g",
            "0.5",
        ],
        "nearest",
    );
}

#[test]
fn all_methods_and_the_dipole_merge() {
    let run = [
        "slab",
        "--method",
        "all",
        "--photons",
        "20000",
        "--seed",
        "24",
        "--ratio",
        "30",
        "--bins",
        "60",
    ];
    let d = dir("all");
    let files = shards(&run, 3, &d);
    let merged = merged_json(&files);
    assert_eq!(merged.as_array().map(Vec::len), Some(3));
    same(merged, single_json(&run), "--method all, N = 3");

    let dipole = ["slab", "--method", "dipole", "--photons", "20000"];
    let d = dir("dipole");
    let files = shards(&dipole, 2, &d);
    same(merged_json(&files), single_json(&dipole), "dipole, N = 2");
}

#[test]
fn more_shards_than_chunks_and_the_other_outputs() {
    // 13 chunks in 20 shards: 7 shards are empty and valid.
    let run = [
        "slab",
        "--method",
        "mc",
        "--photons",
        PHOTONS,
        "--seed",
        "25",
    ];
    let d = dir("empty");
    let files = shards(&run, 20, &d);
    let empty: Vec<&PathBuf> = files
        .iter()
        .filter(|p| Partial::read(p).unwrap().header.units.shard == 0)
        .collect();
    assert_eq!(empty.len(), 7);
    let single = single_json(&run);
    same(merged_json(&files), single.clone(), "N = 20");
    // Empty shards carry no photons: the set is complete without them.
    let full: Vec<PathBuf> = files
        .iter()
        .filter(|p| !empty.contains(p))
        .cloned()
        .collect();
    same(
        merged_json(&full),
        single,
        "N = 20 without the empty shards",
    );

    // The CSV, and the table, are the single run's too.
    let csv_single = d.join("single.csv");
    let csv_merged = d.join("merged.csv");
    let table_single = ok(
        &sss(&[&run[..], &["--csv", csv_single.to_str().unwrap()]].concat()),
        "single",
    );
    let table_merged = ok(
        &merge(&files, &["--csv", csv_merged.to_str().unwrap()]),
        "merge",
    );
    assert_eq!(
        fs::read(&csv_single).unwrap(),
        fs::read(&csv_merged).unwrap()
    );
    let strip = |t: &str| {
        t.lines()
            .filter(|l| !l.starts_with("seconds"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(&table_single), strip(&table_merged));
    // A whole run as one partial (--partial without --shard is shard 0/1).
    let whole = d.join("whole.sssp");
    ok(
        &sss(&[&run[..], &["--partial", whole.to_str().unwrap()]].concat()),
        "whole",
    );
    assert_eq!(
        Partial::read(&whole).unwrap().header.shard.to_string(),
        "0/1"
    );
    // No temporary file is left beside the partials.
    for entry in fs::read_dir(&d).unwrap() {
        let name = entry.unwrap().file_name();
        assert!(!name.to_string_lossy().ends_with(".tmp"), "{name:?} left");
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

/// Rewrites the partial at `from` to `to` after `change`, with a valid checksum.
fn forge(from: &Path, to: &Path, change: impl FnOnce(&mut sss_harness::shard::Header)) {
    let p = Partial::read(from).unwrap();
    let mut header = p.header.clone();
    change(&mut header);
    fs::write(to, encode(&header, p.payload(), &p.trailer)).unwrap();
}

const BASE: [&str; 7] = [
    "slab",
    "--method",
    "mc",
    "--photons",
    "20000",
    "--seed",
    "31",
];

/// [`BASE`] with option `key` set to `value` (replaced, or added).
fn base_with(key: &str, value: &str) -> Vec<String> {
    let mut args: Vec<String> = BASE.iter().map(ToString::to_string).collect();
    match args.iter().position(|a| a == key) {
        Some(i) => args[i + 1] = value.to_string(),
        None => args.extend([key.to_string(), value.to_string()]),
    }
    args
}

#[test]
fn merge_refuses_mismatched_runs() {
    let d = dir("mismatch");
    let a = shard(&BASE, 0, 2, 0, &d);
    let other = |key: &str, value: &str, name: &str| {
        let dd = d.join(name);
        fs::create_dir_all(&dd).unwrap();
        let args = base_with(key, value);
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        shard(&argv, 1, 2, 0, &dd)
    };
    let seed = other("--seed", "32", "seed");
    refused(&merge(&[a.clone(), seed], &[]), "another run (seed 32");
    let medium = other("--g", "0.5", "medium");
    refused(&merge(&[a.clone(), medium], &[]), "another run (medium");
    let config = other("--bins", "100", "bins");
    refused(&merge(&[a.clone(), config], &[]), "another run (bins 100");
    let events = other("--max-events", "1000", "events");
    refused(
        &merge(&[a.clone(), events], &[]),
        "another run (max_events 1000",
    );
    // Another photon count is another number of chunks (and another run).
    let photons = other("--photons", "30000", "photons");
    refused(
        &merge(&[a.clone(), photons], &[]),
        "another run (photons 30000",
    );
    let hybrid = other("--method", "hybrid", "method");
    refused(&merge(&[a.clone(), hybrid], &[]), "another run (methods");

    let b = shard(&BASE, 1, 2, 0, &d);
    let version = d.join("version.sssp");
    forge(&b, &version, |h| h.tool = "sss 9.9.9".to_string());
    refused(
        &merge(&[a.clone(), version], &[]),
        "another version (written by sss 9.9.9",
    );
    let kind = d.join("kind.sssp");
    forge(&b, &kind, |h| {
        h.kind = sss_harness::shard::Kind::Other("tiles".to_string())
    });
    refused(&merge(&[a.clone(), kind.clone()], &[]), "another kind");
    refused(
        &merge(&[kind], &[]),
        "cannot merge partials of kind \"tiles\"",
    );
    // The same pair merges.
    ok(&merge(&[a, b], &[]), "the right pair");
}

#[test]
fn merge_refuses_duplicate_and_overlapping_shards() {
    let d = dir("duplicate");
    let a = shard(&BASE, 0, 3, 0, &d);
    let b = shard(&BASE, 1, 3, 0, &d);
    let c = shard(&BASE, 2, 3, 0, &d);
    refused(
        &merge(&[a.clone(), b.clone(), b.clone(), c.clone()], &[]),
        "duplicate shard 1/3",
    );
    let copy = d.join("copy-of-1.sssp");
    fs::copy(&b, &copy).unwrap();
    refused(
        &merge(&[a.clone(), b.clone(), copy, c.clone()], &[]),
        "duplicate shard 1/3",
    );

    // Mixed shard counts are allowed (3/6 + 4/6 may replace 2/3 … if they tile), but not
    // when they overlap: 0/2 covers chunks 0..2 and 0/3 covers 0..1.
    let dd = d.join("two");
    fs::create_dir_all(&dd).unwrap();
    let half = shard(&BASE, 0, 2, 0, &dd);
    refused(
        &merge(&[a.clone(), half, b.clone(), c.clone()], &[]),
        "overlapping chunk ranges",
    );
    // A header whose chunk range is not its shard's is refused on reading.
    let lying = d.join("lying.sssp");
    forge(&b, &lying, |h| h.chunks.start = 0);
    refused(&merge(&[lying], &[]), "inconsistent header");
}

#[test]
fn mixed_shard_counts_that_tile_merge() {
    // 20000 photons = 5 chunks: 0/2 = 0..2, and 1/2 (2..5) replaced by 2/5, 3/5, 4/5.
    let d = dir("mixed");
    let a = shard(&BASE, 0, 2, 0, &d);
    let dd = d.join("five");
    fs::create_dir_all(&dd).unwrap();
    let rest: Vec<PathBuf> = (2..5).map(|i| shard(&BASE, i, 5, 1, &dd)).collect();
    let files = [vec![a], rest].concat();
    same(
        merged_json(&files),
        single_json(&BASE),
        "0/2 + 2/5, 3/5, 4/5",
    );
    refused(&merge(&files[..2], &[]), "missing chunks 3..5 of 5");
}

#[test]
fn merge_refuses_corrupt_truncated_and_foreign_files() {
    let d = dir("corrupt");
    let a = shard(&BASE, 0, 2, 0, &d);
    let b = shard(&BASE, 1, 2, 0, &d);
    let bytes = fs::read(&b).unwrap();

    let flipped = d.join("flipped.sssp");
    let mut f = bytes.clone();
    let at = f.len() / 2;
    f[at] ^= 0x10;
    fs::write(&flipped, &f).unwrap();
    refused(&merge(&[a.clone(), flipped], &[]), "corrupt: checksum");

    let short = d.join("short.sssp");
    fs::write(&short, &bytes[..bytes.len() - 100]).unwrap();
    refused(&merge(&[a.clone(), short], &[]), "truncated");
    let stub = d.join("stub.sssp");
    fs::write(&stub, &bytes[..10]).unwrap();
    refused(&merge(&[a.clone(), stub], &[]), "truncated");

    let long = d.join("long.sssp");
    fs::write(&long, [&bytes[..], b"x"].concat()).unwrap();
    refused(&merge(&[a.clone(), long], &[]), "corrupt");

    let foreign = d.join("foreign.json");
    fs::write(&foreign, b"{\"not\": \"a partial\"}").unwrap();
    refused(
        &merge(&[a.clone(), foreign], &[]),
        "not an sss partial file",
    );
    let empty = d.join("empty.sssp");
    fs::write(&empty, b"").unwrap();
    refused(&merge(&[a.clone(), empty], &[]), "not an sss partial file");

    let version = d.join("version.sssp");
    let mut v = bytes.clone();
    v[8..12].copy_from_slice(&2_u32.to_le_bytes());
    fs::write(&version, &v).unwrap();
    refused(
        &merge(&[a.clone(), version], &[]),
        "partial format version 2, this sss reads version 1",
    );

    let out = merge(&[a, d.join("no-such-file.sssp")], &[]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
}

/// Text from a header goes into messages only as one printable line: a header whose text
/// fields hold control characters is refused when it is read.
#[test]
fn merge_refuses_header_text_with_control_characters() {
    let d = dir("control");
    let a = shard(&BASE, 0, 2, 0, &d);
    let b = shard(&BASE, 1, 2, 0, &d);
    for (i, change) in [
        |h: &mut sss_harness::shard::Header| h.tool = "sss\n0.1.0".to_string(),
        |h: &mut sss_harness::shard::Header| h.units.name = "photons\r".to_string(),
    ]
    .into_iter()
    .enumerate()
    {
        let forged = d.join(format!("forged-{i}.sssp"));
        forge(&b, &forged, change);
        refused(
            &merge(&[a.clone(), forged], &[]),
            "holds the control character",
        );
    }
}

/// A header may not make the merge allocate more than the files hold: rings beyond the
/// limit are refused, and tallies are allocated only for a layout a partial with records
/// has (an empty shard's header alone claims nothing).
#[test]
fn merge_refuses_headers_that_claim_more_than_their_files_hold() {
    let d = dir("claims");
    // 20 000 photons are 5 chunks: shard 0/10 is empty.
    let empty = shard(&BASE, 0, 10, 0, &d);
    let huge = d.join("huge-bins.sssp");
    forge(&empty, &huge, |h| {
        h.run["bins"] = serde_json::json!(1_000_000_000_000_u64)
    });
    common::refused_allowing_partial(
        &merge(&[huge], &["--allow-partial"]),
        "invalid bins = 1000000000000: expected an integer from 1 to 100000",
    );
    let many = d.join("many-bins.sssp");
    forge(&empty, &many, |h| {
        h.run["bins"] = serde_json::json!(100_000)
    });
    common::refused_allowing_partial(
        &merge(&[many], &["--allow-partial"]),
        "no partial holds records of this run's layout (100000 rings",
    );
    common::refused_allowing_partial(
        &merge(&[empty], &["--allow-partial"]),
        "no partial holds records of this run's layout",
    );
}

#[test]
fn merge_names_missing_shards_unless_allowed() {
    let run = [
        "slab",
        "--method",
        "mc",
        "--photons",
        PHOTONS,
        "--seed",
        "33",
    ];
    let d = dir("missing");
    let files = shards(&run, 7, &d);
    let some: Vec<PathBuf> = files
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != 2 && *i != 5)
        .map(|(_, p)| p.clone())
        .collect();
    refused(&merge(&some, &["--json"]), "missing shards 2/7, 5/7");

    // --allow-partial merges what it has and says how much; the result is normalised by
    // the photons present. Shards 0/2 (chunks 0..6, whole chunks) are exactly the run of
    // 6·4096 photons, so the partial merge must equal that run bit for bit.
    let d2 = dir("allow-partial");
    let first = shard(&run, 0, 2, 2, &d2);
    let out = merge(std::slice::from_ref(&first), &["--json", "--allow-partial"]);
    let merged = json(&ok(&out, "--allow-partial"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("missing shard 1/2") && stderr.contains("24576 of 50000 photons (49.15 %)"),
        "{stderr}"
    );
    assert_eq!(merged["photons"], 24576);
    let smaller = [
        "slab",
        "--method",
        "mc",
        "--photons",
        "24576",
        "--seed",
        "33",
    ];
    same(
        merged,
        single_json(&smaller),
        "allow-partial = the smaller run",
    );
}

#[test]
fn bad_shard_options_are_one_line_errors() {
    let d = dir("options");
    let p = d.join("p.sssp");
    let p = p.to_str().unwrap();
    for (args, needle) in [
        (vec!["--shard", "3/3", "--partial", p], "shard = 3/3"),
        (vec!["--shard", "1/0", "--partial", p], "shard = 1/0"),
        (vec!["--shard", "a/b", "--partial", p], "shard = a/b"),
        (vec!["--shard", "1/2"], "without --partial"),
        (vec!["--shard", "1/2", "--partial", p, "--json"], "--json"),
    ] {
        let out = sss(&[&["slab", "--photons", "5000"][..], &args].concat());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle) && stderr.contains("expected"),
            "{stderr}"
        );
    }
    assert!(!Path::new(p).exists());
}

#[test]
fn a_killed_shard_leaves_no_partial_and_its_rerun_completes_the_set() {
    // A slow medium (σs/σa = 1e5: hundreds of events per photon) so that the shard is
    // still running when it is killed: 20000 photons, 5 chunks, shard 1/3 = chunks 1..3.
    let run = [
        "slab",
        "--method",
        "mc",
        "--ratio",
        "100000",
        "--photons",
        "20000",
        "--seed",
        "34",
    ];
    let d = dir("killed");
    let part = d.join("part-1.sssp");
    let mut child = Command::new(env!("CARGO_BIN_EXE_sss"))
        .args(run)
        .args(["--quiet", "--shard", "1/3", "--threads", "1", "--partial"])
        .arg(&part)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("sss starts");
    // Kill it as soon as its temporary file holds the header (it has started writing).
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

    let a = shard(&run, 0, 3, 2, &d);
    let c = shard(&run, 2, 3, 1, &d);
    refused(&merge(&[a.clone(), c.clone()], &[]), "missing shard 1/3");
    // The temporary file is not a partial.
    refused(&merge(&[a.clone(), temp, c.clone()], &[]), "truncated");
    // Rerun only the missing shard: the set is complete and equals the single run.
    let b = shard(&run, 1, 3, 2, &d);
    same(
        merged_json(&[a, b, c]),
        single_json(&run),
        "after the rerun",
    );
}

#[test]
fn the_file_layout_is_the_documented_one() {
    let d = dir("layout");
    let path = shard(&BASE, 1, 2, 0, &d);
    let bytes = fs::read(&path).unwrap();
    let u32_at = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    let u64_at = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
    assert_eq!(bytes[..8], MAGIC);
    assert_eq!(&bytes[..8], b"\x89SSP\r\n\x1a\n");
    assert_eq!(u32_at(8), 1);
    let h = u32_at(12) as usize;
    let header: Value = serde_json::from_slice(&bytes[16..16 + h]).unwrap();
    let l = u64_at(16 + h) as usize;
    let payload = &bytes[24 + h..24 + h + l];
    let t = u32_at(24 + h + l) as usize;
    let trailer: Value = serde_json::from_slice(&bytes[28 + h + l..28 + h + l + t]).unwrap();
    assert_eq!(bytes.len(), 28 + h + l + t + 4);
    let crc = u32_at(28 + h + l + t);
    assert_eq!(crc, crc32fast::hash(&bytes[..bytes.len() - 4]));

    assert_eq!(header["tool"], format!("sss {}", env!("CARGO_PKG_VERSION")));
    assert_eq!(header["kind"], "slab");
    assert_eq!(header["seed"], 31);
    assert_eq!(header["shard"], serde_json::json!({"index": 1, "count": 2}));
    // 20000 photons = 5 chunks; shard 1/2 = chunks ⌊5/2⌋..5 = 2..5.
    assert_eq!(
        header["chunks"],
        serde_json::json!({"start": 2, "end": 5, "total": 5, "size": 4096})
    );
    assert_eq!(
        header["units"],
        serde_json::json!({"name": "photons", "shard": 20000 - 2 * 4096, "total": 20000})
    );
    assert!(header["command"]
        .as_str()
        .unwrap()
        .starts_with("sss slab --sigma-s "));
    assert_eq!(header["run"]["medium"]["g"], "0");
    assert_eq!(header["run"]["methods"], serde_json::json!(["mc"]));
    assert_eq!(header["run_hash"].as_str().unwrap().len(), 16);
    // 200 rings and 5 bands: 8 · (12 + 400 + 10) bytes a record.
    let record = 8 * (12 + 2 * 200 + 2 * 5);
    assert_eq!(
        header["payload"],
        serde_json::json!({"sections": ["mc"], "records": 3, "record_bytes": record})
    );
    assert_eq!(payload.len(), 3 * record);
    // Each record starts with its chunk's photon count: 4096, 4096, 20000 − 4·4096.
    let photons: Vec<u64> = (0..3)
        .map(|j| u64::from_le_bytes(payload[j * record..j * record + 8].try_into().unwrap()))
        .collect();
    assert_eq!(photons, [4096, 4096, 20000 - 4 * 4096]);
    assert_eq!(trailer["seconds"].as_array().map(Vec::len), Some(1));
}
