//! Sharded runs: one run split across processes or machines, each writing a **partial
//! file**, merged by `sss merge` into exactly the result the unsharded run gives, bit for
//! bit (method §8).
//!
//! ## Shards
//! (For `sss slab`; a render's chunks are its sample passes: [`render`].) A run of `P` photons has `C = ⌈P / 4096⌉` chunks ([`crate::parallel`]). Shard `I` of
//! `N` (0-based, `0 ≤ I < N`, written `I/N`) covers the contiguous chunks
//! `[⌊I·C/N⌋, ⌊(I+1)·C/N⌋)` ([`ShardSpec::chunks`]): shards differ by at most one chunk, and
//! with `N > C` some shards are empty (valid; their partial has an empty chunk range and
//! no records, and a merge does not need them).
//!
//! ## The reduction rule (why the merge is bit-identical)
//! A run's tally is the fold of its chunk tallies in chunk index order, starting from an
//! empty tally: `((((0 + c₀) + c₁) + c₂) + …)` ([`crate::parallel::InOrderFold`]). A
//! chunk's tally depends only on (run, chunk index) — photon `i` draws from its own stream
//! (seed, i) — never on the thread count or the shard. A shard cannot pre-fold its range
//! (the fold of a later range starts from the sum of all earlier chunks, which it does not
//! have), so a partial stores **every chunk tally** of its range, and `sss merge` folds all
//! chunk tallies of all partials in chunk order with the same [`InOrderFold`](crate::parallel::InOrderFold) the
//! single-machine run uses. Same chunk tallies, same operations in the same order: same
//! bits, for any N and any `--threads` on each shard.
//!
//! ## The partial file, format version 1
//! All integers little-endian. Offsets in bytes.
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `89 53 53 50 0D 0A 1A 0A` (`\x89SSP\r\n\x1a\n`, PNG-style: catches 7-bit and newline-converting transfers) |
//! | 8 | 4 | format version, u32 (= [`FORMAT_VERSION`]) |
//! | 12 | 4 | header length `H`, u32 |
//! | 16 | H | header: a UTF-8 JSON object ([`Header`]) |
//! | 16+H | 8 | payload length `L`, u64 |
//! | 24+H | L | payload, kind-specific (below) |
//! | 24+H+L | 4 | trailer length `T`, u32 |
//! | 28+H+L | T | trailer: a UTF-8 JSON object ([`Trailer`]: what is only known at the end, the seconds) |
//! | 28+H+L+T | 4 | CRC-32 (IEEE 802.3, the zlib/PNG polynomial; `crc32fast`) of every byte before it |
//!
//! The file ends right after the checksum. The header (see [`Header`] for every key):
//!
//! ```json
//! {"tool":"sss 0.1.0","kind":"slab",
//!  "command":"sss slab --sigma-s 0.9900990128517151 --sigma-a … --method hybrid --placement paper --photons 50000 --seed 1 --dr 0.1 --bins 200 --max-events 100000",
//!  "run":{…},"run_hash":"9c0e…","seed":1,
//!  "shard":{"index":1,"count":4},
//!  "chunks":{"start":3,"end":6,"total":13,"size":4096},
//!  "units":{"name":"photons","shard":12288,"total":50000},
//!  "payload":{"sections":["hybrid:paper"],"records":3,"record_bytes":3376}}
//! ```
//!
//! `run` is the kind's canonical description of the whole run (for a slab: methods,
//! medium, photons, seed, rings, event bound; floats as strings in Rust's shortest
//! round-trip form, so that any JSON reader keeps them exact); two partials belong to the
//! same run exactly when their `tool`, `kind`, `run` and chunking agree. `run_hash` is
//! FNV-1a-64 of `run`'s JSON text, for people comparing files; `command` is the canonical
//! command line of the whole run (without `--shard`, `--partial`, `--threads`).
//!
//! **Payload kinds.** `kind` selects the payload's layout and the merge:
//! * `"slab"` ([`slab`]): `sections` names the photon-tracing methods in output order
//!   (`"mc"`, `"hybrid:paper"`, `"hybrid:nearest"`; the dipole traces nothing and is
//!   recomputed by the merge); each section holds `records` chunk records, chunk
//!   `start`, `start + 1`, …, of `record_bytes` bytes each: u64 photons, events,
//!   truncated; f64 total, total², the ledger's incident, exited, absorbed, dipole,
//!   truncated, roulette, max photon imbalance; then f64 ring sums ×bins, ring sums of
//!   squares ×bins, band sums ×bands, band sums of squares ×bands.
//! * `"render"` ([`render`], `sss render SCENE --shard I/N --partial FILE`): the chunks
//!   are sample passes of 8 samples per pixel (`units` are `samples per pixel`; shard I
//!   renders passes ⌊I·P/N⌋ .. ⌊(I+1)·P/N⌋ of the whole image), `run` names the scene (its
//!   name and `scene_hash`, FNV-1a-64 of the canonical scene description and every
//!   render setting), method, placement, seed, spp, event bound and resolution; one
//!   section `film` of **one** record (none for an empty shard): the shard's passes folded
//!   into one film, 288 bytes a pixel (exact i128 sums and u64 counts). A shard may
//!   pre-fold because the film's sums are integers: the fold is exact in any grouping and
//!   order, so the merged film is the single run's bit for bit ([`render`] says why passes
//!   and not tiles).
//!
//! A new kind adds a module beside [`slab`] and [`render`] and one arm in `sss merge`'s
//! dispatch on `kind`; the container ([`mod@format`]) and the set checks ([`set`]) are
//! kind-agnostic (but for [`format::records_for`], the records a kind keeps per chunk).
//!
//! A change of layout bumps [`FORMAT_VERSION`]; readers refuse other versions.
//!
//! ## Faults
//! A partial is written to `NAME.PID.tmp` in the same directory, synced, and renamed to
//! `NAME` only when complete, so a shard killed part way leaves no file under its name
//! (only a `*.tmp` that may be deleted). Rerunning a missing shard rewrites it; since it
//! depends only on the run and the shard, the set then merges to the same result.
//!
//! ## Merge refusals
//! `sss merge` refuses, with one line each: a file that is not a partial (magic), another
//! format version, a truncated file, a checksum mismatch, a header that contradicts itself;
//! partials of different runs (tool version, kind, seed, run description, chunking);
//! the same shard twice; overlapping chunk ranges (possible when shard counts are mixed,
//! which is otherwise allowed: shards `2/4` may be replaced by `4/8` and `5/8`); and an
//! incomplete set, naming the missing shards (or chunk ranges) unless `--allow-partial`.

pub mod format;
pub mod render;
pub mod set;
pub mod slab;

use std::fmt;
use std::ops::Range;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

pub use format::{Header, Partial, Trailer, FORMAT_VERSION, MAGIC};

/// Shard `index` of `count` (0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct ShardSpec {
    /// 0 ≤ index < count.
    pub index: u64,
    /// ≥ 1.
    pub count: u64,
}

impl ShardSpec {
    /// The whole run as one shard, `0/1`.
    pub const WHOLE: Self = Self { index: 0, count: 1 };

    /// The chunks of shard `index` of `count` out of `total`:
    /// `[⌊index·total/count⌋, ⌊(index+1)·total/count⌋)`.
    #[must_use]
    pub fn chunks(self, total: u64) -> Range<u64> {
        let bound = |i: u64| {
            let b = u128::from(i) * u128::from(total) / u128::from(self.count.max(1));
            u64::try_from(b).unwrap_or(u64::MAX)
        };
        bound(self.index)..bound(self.index + 1)
    }
}

impl fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for ShardSpec {
    type Err = String;

    /// `I/N` with integers `0 ≤ I < N`; the error is one line naming the value.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("invalid shard = {s}: expected I/N with integers 0 <= I < N");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

/// The payload kind of a partial: which run wrote it, so which merge reads it. Its name in
/// the header is `slab` or `render`; a kind this `sss` does not know (a file from a newer
/// tool) reads as [`Kind::Other`] so that `sss merge` can refuse it by name.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// `sss slab` partials ([`slab`]).
    Slab,
    /// `sss render` partials ([`render`]).
    Render,
    /// Another kind, as named in the file.
    Other(String),
}

impl Kind {
    /// The header's name of the kind.
    #[must_use]
    pub fn name(&self) -> &str {
        match self {
            Self::Slab => "slab",
            Self::Render => "render",
            Self::Other(name) => name,
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for Kind {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Kind {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        Ok(match String::deserialize(deserializer)?.as_str() {
            "slab" => Self::Slab,
            "render" => Self::Render,
            other => Self::Other(other.to_string()),
        })
    }
}

/// Why a partial could not be written, read or merged: one line.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// The partials given are refused (bad file, another run, incomplete set): exit 2.
    #[error("{0}")]
    Refused(String),
    /// A file could not be read or written: exit 1.
    #[error("{0}")]
    Io(String),
}

/// FNV-1a, 64 bits: the `run_hash` and `medium_hash` of the headers (identification, not
/// integrity: the CRC-32 covers that).
#[must_use]
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_tile_the_chunks_evenly() {
        for total in [0_u64, 1, 2, 5, 12, 13, 100, 1001] {
            for count in [1_u64, 2, 3, 4, 7, 13, 50] {
                let mut next = 0;
                for index in 0..count {
                    let r = ShardSpec { index, count }.chunks(total);
                    assert_eq!(r.start, next, "{index}/{count} of {total}");
                    let len = r.end - r.start;
                    assert!(len == total / count || len == total / count + 1);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
    }

    #[test]
    fn shard_specs_parse_and_print() {
        let s: ShardSpec = "2/7".parse().unwrap();
        assert_eq!(s, ShardSpec { index: 2, count: 7 });
        assert_eq!(s.to_string(), "2/7");
        for bad in ["7/7", "1/0", "x/2", "1", "-1/3", "1/2/3", ""] {
            let e = bad.parse::<ShardSpec>().unwrap_err();
            assert!(e.contains(bad) && e.contains("expected"), "{e}");
        }
    }

    #[test]
    fn fnv_reference_values() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
