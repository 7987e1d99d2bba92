//! Shard partial files and their merge: [`shard_partial`] reads one file from bytes;
//! [`shard_merge`] mutates real partials of three runs (two slab runs that differ only in
//! their seed, and a render) and merges sets of them as `sss merge` does.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use arbitrary::{Result, Unstructured};
use sss_harness::experiment::slab::{Rings, SlabConfig, SlabResult};
use sss_harness::method::Method;
use sss_harness::parallel::Pool;
use sss_harness::render::film::Film;
use sss_harness::scene::parse_scene;
use sss_harness::shard::format::{encode, Partial};
use sss_harness::shard::{self, Kind, ShardError, ShardSpec};
use sss_kernel::Medium;

use crate::Budget;

/// The heap reading one partial may hold: the file itself, its parsed JSON header and
/// trailer (a few dozen bytes per byte of JSON at most) and the copy a re-encoding makes.
/// Measured on the corpus: 8.5 kB for files under 4 KiB, 4.4 bytes per byte above.
pub const PARTIAL_BUDGET: Budget = Budget {
    fixed: 64 << 10,
    per_byte: 64,
};

/// The heap a merge may hold: the files' bytes and headers as [`PARTIAL_BUDGET`], and the
/// merged tallies or film, which a header may only claim as large as the payload of a
/// partial that holds data backs them (a decoded record is at most 8 times its bytes).
/// Measured on the corpus: 12.6 kB for sets under 4 KiB, 3.3 bytes per byte above.
pub const MERGE_BUDGET: Budget = Budget {
    fixed: 256 << 10,
    per_byte: 96,
};

/// Fuzz target `shard_partial`: the bytes are a partial file.
///
/// Asserts: [`Partial::parse`] answers `Ok` or a refusal naming the file, within
/// [`PARTIAL_BUDGET`]; an accepted file's records are all present and of the header's
/// size, and the file re-encodes (header, payload, trailer) to a file that reads back
/// equal.
///
/// # Panics
/// When a property fails.
pub fn shard_partial(data: &[u8]) {
    let path = Path::new("fuzz.ssp");
    let parsed = PARTIAL_BUDGET.check("shard_partial", data.len(), || {
        let parsed = Partial::parse(path, data.to_vec());
        let again = parsed
            .as_ref()
            .ok()
            .map(|p| Partial::parse(path, encode(&p.header, p.payload(), &p.trailer)));
        (parsed, again)
    });
    let partial = match parsed {
        (Ok(p), Some(again)) => {
            let again = again.unwrap_or_else(|e| panic!("re-encoded partial refused: {e}"));
            assert_eq!(again.header, p.header, "header after re-encoding");
            assert_eq!(again.trailer, p.trailer, "trailer after re-encoding");
            assert_eq!(again.payload(), p.payload(), "payload after re-encoding");
            p
        }
        (Err(e), _) => {
            check_refusal(&e, "fuzz.ssp");
            return;
        }
        (Ok(_), None) => unreachable!("an accepted partial is re-encoded"),
    };
    let shape = &partial.header.payload;
    for section in 0..shape.sections.len() {
        for record in 0..shape.records {
            let bytes = partial
                .record(section, record)
                .unwrap_or_else(|| panic!("record {record} of section {section} missing"));
            assert_eq!(bytes.len() as u64, shape.record_bytes);
        }
    }
}

/// A refusal is one non-empty line; a file's refusal names it.
fn check_refusal(e: &ShardError, name: &str) {
    let message = e.to_string();
    assert!(
        !message.is_empty() && !message.contains('\n'),
        "a refusal is one line: {message:?}"
    );
    if let ShardError::Refused(m) = e {
        assert!(
            m.contains(name) || m.starts_with("cannot merge") || m.starts_with("duplicate"),
            "a refusal names its file: {m:?}"
        );
    }
}

/// Real partial files: two slab runs (seeds 1 and 2) of 4 chunks in 5 shards (shard 0
/// empty), and a render of 2 passes in 3 shards (shard 0 empty).
struct Originals {
    /// The slab runs' partials, by run then shard.
    slab: [Vec<Vec<u8>>; 2],
    /// The render's partials, by shard.
    render: Vec<Vec<u8>>,
    /// The merge of each slab run's complete set.
    slab_reference: [Vec<SlabResult>; 2],
    /// The merge of the render's complete set.
    render_reference: Film,
}

/// Slab shards per run and render shards.
const SLAB_SHARDS: u64 = 5;
const RENDER_SHARDS: u64 = 3;

/// The scene of the render partials: a 4×4 half-space of 16 samples per pixel.
const RENDER_SCENE: &str = r#"
[camera]
kind = "orthographic"
position = [0, 0, 5]
direction = [0, 0, -1]
up = [0, 1, 0]
width = 2
resolution = [4, 4]

[[light]]
kind = "directional"
direction = [0, -0.6, -0.8]
irradiance = 1.0

[surface]
kind = "halfspace"

[material]
sigma_a = 0.1
sigma_s = 0.9
g = 0.5
eta = 1.3

[render]
method = "hybrid"
spp = 16
seed = 7
max_events = 200
"#;

/// A directory of this process for the original partials, which the harness writes as
/// files.
fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sss-fuzz-shard-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn originals() -> &'static Originals {
    static ORIGINALS: OnceLock<Originals> = OnceLock::new();
    ORIGINALS.get_or_init(|| {
        let dir = scratch().join("originals");
        std::fs::create_dir_all(&dir).expect("a scratch directory");
        let pool = Pool::new(Some(1)).expect("a one-thread pool");
        let methods = [Method::MonteCarlo, Method::HYBRID_PAPER, Method::Dipole];
        let slab_run = |seed: u64| -> Vec<Vec<u8>> {
            let config = SlabConfig {
                medium: Medium::new(0.05, 0.95, 0.0, 1.3).expect("a medium"),
                photons: 3 * sss_harness::parallel::CHUNK_PHOTONS + 100,
                seed,
                rings: Rings { dr: 0.25, bins: 8 },
                max_events: 1000,
            };
            (0..SLAB_SHARDS)
                .map(|index| {
                    let path = dir.join(format!("slab-{seed}-{index}.ssp"));
                    let spec = ShardSpec {
                        index,
                        count: SLAB_SHARDS,
                    };
                    shard::slab::write_partial(&config, &methods, spec, &path, &pool, true)
                        .expect("a slab partial");
                    std::fs::read(&path).expect("the partial just written")
                })
                .collect()
        };
        let slab = [slab_run(1), slab_run(2)];
        let scene_path = dir.join("scene.toml");
        std::fs::write(&scene_path, RENDER_SCENE).expect("the scene");
        let scene = parse_scene("scene.toml", RENDER_SCENE).expect("the render scene");
        let render: Vec<Vec<u8>> = (0..RENDER_SHARDS)
            .map(|index| {
                let path = dir.join(format!("render-{index}.ssp"));
                let spec = ShardSpec {
                    index,
                    count: RENDER_SHARDS,
                };
                shard::render::write_partial(&scene, &scene_path, spec, &path, &pool, true)
                    .expect("a render partial");
                std::fs::read(&path).expect("the partial just written")
            })
            .collect();
        let slab_reference = [0, 1].map(|run| match merge(&slab[run], false) {
            Ok(Merged::Slab(results)) => results,
            other => panic!("the complete slab set does not merge: {other:?}"),
        });
        let render_reference = match merge(&render, false) {
            Ok(Merged::Render(film)) => film,
            other => panic!("the complete render set does not merge: {other:?}"),
        };
        Originals {
            slab,
            render,
            slab_reference,
            render_reference,
        }
    })
}

/// The real partial files [`shard_merge`] starts from: both slab runs' and the render's.
#[must_use]
pub fn original_partials() -> Vec<Vec<u8>> {
    let o = originals();
    o.slab.iter().flatten().chain(&o.render).cloned().collect()
}

/// What a merge gives.
#[derive(Debug)]
enum Merged {
    Slab(Vec<SlabResult>),
    Render(Film),
}

/// `sss merge`'s reading and folding, on files with contents `files` (in memory, named
/// `part-<i>.ssp`): reads each, checks the set, refuses an incomplete one unless
/// `allow_partial`, and merges by kind.
fn merge(files: &[Vec<u8>], allow_partial: bool) -> std::result::Result<Merged, ShardError> {
    let name = |i: usize| PathBuf::from(format!("part-{i}.ssp"));
    let mut partials = Vec::with_capacity(files.len());
    for (i, bytes) in files.iter().enumerate() {
        let mut p = Partial::parse(&name(i), bytes.clone())?;
        p.drop_payload();
        partials.push(p);
    }
    let coverage = shard::set::check(&partials)?;
    if !coverage.is_complete() && !allow_partial {
        return Err(ShardError::Refused(
            "cannot merge an incomplete set".to_string(),
        ));
    }
    let reread = |p: &Partial| {
        let i = partials
            .iter()
            .position(|q| q.path == p.path)
            .expect("a partial of the set");
        Partial::parse(&p.path, files[i].clone())
    };
    match partials[0].header.kind {
        Kind::Slab => shard::slab::merge_from(&partials, &coverage.order, reread)
            .map(|(_, _, r)| Merged::Slab(r)),
        Kind::Render => shard::render::merge_from(&partials, &coverage.order, reread)
            .map(|m| Merged::Render(m.film)),
        Kind::Other(ref other) => Err(ShardError::Refused(format!(
            "{}: cannot merge partials of kind {other:?}",
            partials[0].path.display()
        ))),
    }
}

/// One file of a fuzzed set: an original, mutated.
#[derive(Debug)]
enum Mutation {
    /// The original as it is.
    None,
    /// Byte `at` (mod the length) set to `value`.
    Byte { at: usize, value: u8 },
    /// Cut to `len` (mod the length) bytes.
    Truncate { len: usize },
    /// The header's JSON field at `path` (keys separated by '.') set to `value`, the file
    /// re-encoded with a valid checksum.
    Header {
        path: String,
        value: serde_json::Value,
    },
}

/// Header fields worth changing, with the values that break them most often.
const FIELDS: &[&str] = &[
    "tool",
    "kind",
    "command",
    "run_hash",
    "seed",
    "shard.index",
    "shard.count",
    "chunks.start",
    "chunks.end",
    "chunks.total",
    "chunks.size",
    "units.total",
    "units.shard",
    "units.name",
    "payload.records",
    "payload.record_bytes",
    "run.photons",
    "run.bins",
    "run.dr",
    "run.seed",
    "run.spp",
    "run.resolution",
    "run.pass_spp",
    "run.methods",
    "run.medium.sigma_s",
];

fn value(u: &mut Unstructured) -> Result<serde_json::Value> {
    use serde_json::Value;
    Ok(match u.int_in_range(0..=7)? {
        0 => Value::from(u.arbitrary::<u64>()?),
        1 => Value::from(u.int_in_range(0..=8_u64)?),
        2 => Value::from(u64::MAX - u.int_in_range(0..=2_u64)?),
        3 => Value::from(u.arbitrary::<f64>()?),
        4 => Value::from(u.arbitrary::<String>()?),
        5 => Value::from(vec![
            Value::from(u.arbitrary::<u32>()?),
            Value::from(u.arbitrary::<u32>()?),
        ]),
        6 => Value::Null,
        _ => Value::from(-1),
    })
}

fn mutation(u: &mut Unstructured) -> Result<Mutation> {
    Ok(match u.int_in_range(0..=4)? {
        0 | 1 => Mutation::None,
        2 => Mutation::Byte {
            at: u.arbitrary()?,
            value: u.arbitrary()?,
        },
        3 => Mutation::Truncate {
            len: u.arbitrary()?,
        },
        _ => Mutation::Header {
            path: (*u.choose(FIELDS)?).to_string(),
            value: value(u)?,
        },
    })
}

fn apply(original: &[u8], m: &Mutation) -> Vec<u8> {
    let mut bytes = original.to_vec();
    match m {
        Mutation::None => {}
        Mutation::Byte { at, value } => {
            let n = bytes.len();
            bytes[at % n] = *value;
        }
        Mutation::Truncate { len } => bytes.truncate(len % (bytes.len() + 1)),
        Mutation::Header { path, value } => {
            let p = Partial::parse(Path::new("original"), bytes).expect("an original reads");
            let mut header = serde_json::to_value(&p.header).expect("a header serialises");
            let mut slot = &mut header;
            for key in path.split('.') {
                slot = match slot.get_mut(key) {
                    Some(s) => s,
                    None => return encode(&p.header, p.payload(), &p.trailer),
                };
            }
            *slot = value.clone();
            return match serde_json::from_value(header) {
                Ok(h) => encode(&h, p.payload(), &p.trailer),
                Err(_) => encode(&p.header, p.payload(), &p.trailer),
            };
        }
    }
    bytes
}

/// Fuzz target `shard_merge`: the bytes choose a kind (slab or render), a set of 1 to 7
/// files drawn from that kind's real partials (with repeats, and slab files of both
/// runs), a mutation of each (none, a byte, a cut, or a header field re-encoded with a
/// valid checksum) and whether an incomplete set may merge.
///
/// Asserts:
/// * the merge answers or refuses in one line, never a panic, within [`MERGE_BUDGET`] of
///   the files' bytes;
/// * a set of unmutated files merges exactly when it holds every shard of one run once
///   (or a subset, where incomplete sets are allowed), and then equals, for a complete
///   set, the reference merge bit for bit;
/// * whatever merges is finite: every value, standard error and total of a slab, every
///   pixel's sample count of a render at most the run's samples per pixel.
///
/// # Panics
/// When a property fails.
pub fn shard_merge(data: &[u8]) {
    let _ = run_merge(&mut Unstructured::new(data));
}

fn run_merge(u: &mut Unstructured) -> Result<()> {
    let originals = originals();
    let render = u.arbitrary::<bool>()?;
    let allow_partial = u.arbitrary::<bool>()?;
    let count = u.int_in_range(1..=7_usize)?;
    let mut chosen = Vec::with_capacity(count);
    for _ in 0..count {
        let (run, index) = if render {
            (0, u.int_in_range(0..=RENDER_SHARDS as usize - 1)?)
        } else {
            (
                u.int_in_range(0..=1_usize)?,
                u.int_in_range(0..=SLAB_SHARDS as usize - 1)?,
            )
        };
        chosen.push((run, index, mutation(u)?));
    }
    let files: Vec<Vec<u8>> = chosen
        .iter()
        .map(|(run, index, m)| {
            let original = if render {
                &originals.render[*index]
            } else {
                &originals.slab[*run][*index]
            };
            apply(original, m)
        })
        .collect();
    let bytes: usize = files.iter().map(Vec::len).sum();
    let merged = MERGE_BUDGET.check("shard_merge", bytes, || merge(&files, allow_partial));
    let unmutated = chosen.iter().all(|(_, _, m)| matches!(m, Mutation::None));
    let one_run = chosen.iter().all(|(run, _, _)| *run == chosen[0].0);
    let mut shards: Vec<usize> = chosen.iter().map(|(_, i, _)| *i).collect();
    shards.sort_unstable();
    let distinct = shards.windows(2).all(|w| w[0] != w[1]);
    let all = shards.len() == if render { RENDER_SHARDS } else { SLAB_SHARDS } as usize;
    // Shard 0 is the empty one in both kinds.
    let has_data = shards.iter().any(|&s| s != 0);
    let must_merge = unmutated && one_run && distinct && (all || allow_partial && has_data);
    match &merged {
        Err(e) => {
            check_refusal(e, "part-");
            assert!(!must_merge, "refused a set that merges: {e}");
        }
        Ok(m) => {
            if unmutated {
                assert!(
                    one_run && distinct,
                    "merged files of two runs or a shard twice"
                );
            }
            match m {
                Merged::Slab(results) => {
                    for r in results {
                        assert!(
                            r.values.iter().chain(&r.stderr).all(|x| x.is_finite())
                                && r.rd_total.is_finite()
                                && r.rd_total_stderr.is_finite(),
                            "a merged slab result is not finite: {r:?}"
                        );
                    }
                    if unmutated && all {
                        assert_eq!(
                            results, &originals.slab_reference[chosen[0].0],
                            "the complete set merges to the reference"
                        );
                    }
                }
                Merged::Render(film) => {
                    for p in &film.pixels {
                        assert!(p.samples <= u64::from(film.spp), "{} samples", p.samples);
                    }
                    if unmutated && all {
                        assert_eq!(
                            film.pixels, originals.render_reference.pixels,
                            "the complete set merges to the reference"
                        );
                    }
                }
            }
        }
    }
    Ok(())
}
