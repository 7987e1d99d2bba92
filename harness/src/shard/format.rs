//! The partial file container (format version 1, laid out in the [module docs](super)):
//! magic, version, JSON header, payload, JSON trailer, CRC-32. Kind-agnostic: the payload
//! is bytes here, its records belong to the kind ([`super::slab`], [`super::render`]).

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Kind, ShardError, ShardSpec};

/// The first 8 bytes of every partial file: `\x89SSP\r\n\x1a\n`.
pub const MAGIC: [u8; 8] = [0x89, b'S', b'S', b'P', b'\r', b'\n', 0x1a, b'\n'];

/// The format version this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// Bytes before the header: magic, version, header length.
const PREAMBLE: usize = 16;

/// The tool that writes partials, `sss <version>`; partials of other versions are refused.
#[must_use]
pub fn tool() -> String {
    format!("sss {}", env!("CARGO_PKG_VERSION"))
}

/// The header of a partial (JSON, keys in this order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// `sss <version>` of the writer.
    pub tool: String,
    /// The payload kind: `slab` or `render`.
    pub kind: Kind,
    /// The canonical command line of the whole run (no `--shard`, `--partial`,
    /// `--threads`).
    pub command: String,
    /// The kind's canonical description of the whole run; equal in every shard of a run.
    pub run: serde_json::Value,
    /// FNV-1a-64 of `run`'s JSON text, 16 hex digits.
    pub run_hash: String,
    /// The run's seed (also in `run`).
    pub seed: u64,
    /// Which shard this is.
    pub shard: ShardSpec,
    /// The chunks it covers.
    pub chunks: Chunks,
    /// The units of work (photons, or samples per pixel) it covers.
    pub units: Units,
    /// The payload's shape.
    pub payload: PayloadShape,
}

/// A shard's chunk range, of the run's chunks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Chunks {
    /// First chunk.
    pub start: u64,
    /// One past the last chunk (`start` for an empty shard).
    pub end: u64,
    /// The run's number of chunks, ⌈total units / size⌉.
    pub total: u64,
    /// Units (photons; samples per pixel for a render) per chunk.
    pub size: u64,
}

impl Chunks {
    /// `start..end`.
    #[must_use]
    pub const fn range(&self) -> Range<u64> {
        self.start..self.end
    }
}

/// Units of work: photons for a slab, samples per pixel for a render.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Units {
    /// `photons` or `samples per pixel`.
    pub name: String,
    /// In this shard's chunks.
    pub shard: u64,
    /// In the whole run.
    pub total: u64,
}

/// The payload: `sections` × `records` records of `record_bytes` bytes.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PayloadShape {
    /// The sections in order (for a slab: the photon-tracing methods; for a render:
    /// `film`).
    pub sections: Vec<String>,
    /// Records per section ([`records_for`]): for a slab one per chunk,
    /// `chunks.end − chunks.start`; for a render one (the shard's film), none for an
    /// empty shard.
    pub records: u64,
    /// Bytes per record.
    pub record_bytes: u64,
}

impl PayloadShape {
    /// The payload length the shape implies (`None` on overflow).
    #[must_use]
    pub fn bytes(&self) -> Option<u64> {
        (self.sections.len() as u64)
            .checked_mul(self.records)?
            .checked_mul(self.record_bytes)
    }
}

/// The trailer: what is known only once the shard has run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Trailer {
    /// Wall-clock seconds of the shard, one per method of the run (in output order).
    pub seconds: Vec<f64>,
}

/// The records per section a partial of `kind` holds for the chunks `range`: a slab
/// shard stores every chunk's tally (its floating-point fold must happen in chunk order,
/// across shards, in the merge); a render shard stores its passes already folded into one
/// film (the sums are integers, so the fold is exact in any grouping), none if empty.
#[must_use]
pub fn records_for(kind: &Kind, range: &Range<u64>) -> u64 {
    let chunks = range.end.saturating_sub(range.start);
    if *kind == Kind::Render {
        u64::from(chunks > 0)
    } else {
        chunks
    }
}

/// The units in chunks `range` of a run of `total` units in chunks of `size`.
#[must_use]
pub fn units_in(range: &Range<u64>, total: u64, size: u64) -> u64 {
    let at = |k: u64| k.saturating_mul(size).min(total);
    at(range.end).saturating_sub(at(range.start))
}

impl Header {
    /// Checks that the header agrees with itself: text fields of one printable line, a
    /// valid shard, the chunk range of that shard, the unit counts and the payload shape
    /// of that range.
    ///
    /// # Errors
    /// One line saying what disagrees.
    pub fn check(&self) -> Result<(), String> {
        // The text fields go into messages: one printable line each.
        for (field, text) in [
            ("tool", self.tool.as_str()),
            ("kind", self.kind.name()),
            ("command", self.command.as_str()),
            ("run_hash", self.run_hash.as_str()),
            ("units.name", self.units.name.as_str()),
        ] {
            if let Some(c) = text.chars().find(|c| c.is_control()) {
                return Err(format!(
                    "{field} holds the control character {:?}: expected one line of text",
                    c
                ));
            }
        }
        let s = self.shard;
        if s.count == 0 || s.index >= s.count {
            return Err(format!("shard {s} is not I/N with 0 <= I < N"));
        }
        let c = self.chunks;
        if c.size == 0 || c.total != self.units.total.div_ceil(c.size) {
            return Err(format!(
                "{} chunks of {} do not hold {} {}",
                c.total, c.size, self.units.total, self.units.name
            ));
        }
        let expected = s.chunks(c.total);
        if c.range() != expected {
            return Err(format!(
                "shard {s} of {} chunks covers chunks {}..{}, the header says {}..{}",
                c.total, expected.start, expected.end, c.start, c.end
            ));
        }
        let units = units_in(&expected, self.units.total, c.size);
        if self.units.shard != units {
            return Err(format!(
                "chunks {}..{} hold {units} {}, the header says {}",
                c.start, c.end, self.units.name, self.units.shard
            ));
        }
        if self.payload.records != records_for(&self.kind, &expected) {
            return Err(format!(
                "{} records per section for {} chunks of a {} partial",
                self.payload.records,
                c.end - c.start,
                self.kind
            ));
        }
        Ok(())
    }
}

/// Appends `bytes` to `out` and to the checksum.
fn put(out: &mut Vec<u8>, bytes: &[u8]) {
    out.extend_from_slice(bytes);
}

/// The complete file: preamble, `header`, `payload`, `trailer`, checksum. (The shards
/// stream their payload through [`PartialWriter`]; this is the same layout in one
/// buffer, for tools and tests.)
///
/// # Panics
/// If the header or trailer JSON exceeds 4 GiB.
#[must_use]
pub fn encode(header: &Header, payload: &[u8], trailer: &Trailer) -> Vec<u8> {
    let head = serde_json::to_vec(header).unwrap_or_default();
    let tail = serde_json::to_vec(trailer).unwrap_or_default();
    let mut out = Vec::with_capacity(PREAMBLE + head.len() + 12 + payload.len() + tail.len());
    put(&mut out, &MAGIC);
    put(&mut out, &FORMAT_VERSION.to_le_bytes());
    put(
        &mut out,
        &u32::try_from(head.len())
            .expect("header < 4 GiB")
            .to_le_bytes(),
    );
    put(&mut out, &head);
    put(&mut out, &(payload.len() as u64).to_le_bytes());
    put(&mut out, payload);
    put(
        &mut out,
        &u32::try_from(tail.len())
            .expect("trailer < 4 GiB")
            .to_le_bytes(),
    );
    put(&mut out, &tail);
    let crc = crc32fast::hash(&out);
    put(&mut out, &crc.to_le_bytes());
    out
}

/// Writes a partial to a temporary name beside `path` (`NAME.PID.tmp`), streaming the
/// payload, and renames it to `path` only in [`PartialWriter::finish`]. Dropped before
/// that (an error, a panic), it deletes the temporary file; a killed process leaves only
/// the `*.tmp`.
pub struct PartialWriter {
    path: PathBuf,
    temp: PathBuf,
    out: Option<BufWriter<File>>,
    crc: crc32fast::Hasher,
    payload_left: u64,
    error: Option<io::Error>,
}

impl PartialWriter {
    /// Creates the temporary file and writes the preamble, `header` and the payload
    /// length (from `header.payload`).
    ///
    /// # Errors
    /// [`ShardError::Io`] naming the file.
    pub fn create(path: &Path, header: &Header) -> Result<Self, ShardError> {
        crate::output::create_parent(path).map_err(|e| ShardError::Io(e.to_string()))?;
        let name = path.file_name().ok_or_else(|| {
            ShardError::Io(format!("cannot write {}: not a file name", path.display()))
        })?;
        let mut temp_name = name.to_os_string();
        temp_name.push(format!(".{}.tmp", std::process::id()));
        let temp = path.with_file_name(temp_name);
        let file = File::create(&temp)
            .map_err(|e| ShardError::Io(format!("cannot write {}: {e}", temp.display())))?;
        let head = serde_json::to_vec(header)
            .map_err(|e| ShardError::Io(format!("cannot format the header: {e}")))?;
        let payload = header
            .payload
            .bytes()
            .ok_or_else(|| ShardError::Io("the payload is larger than 2^64 bytes".to_string()))?;
        let head_len = u32::try_from(head.len())
            .map_err(|_| ShardError::Io("the header is larger than 4 GiB".to_string()))?;
        let mut writer = Self {
            path: path.to_path_buf(),
            temp,
            out: Some(BufWriter::with_capacity(1 << 16, file)),
            crc: crc32fast::Hasher::new(),
            payload_left: payload,
            error: None,
        };
        writer.put(&MAGIC);
        writer.put(&FORMAT_VERSION.to_le_bytes());
        writer.put(&head_len.to_le_bytes());
        writer.put(&head);
        writer.put(&payload.to_le_bytes());
        // The header on disk at once: a killed shard's temporary file says what it was.
        if let Some(out) = &mut writer.out {
            if let Err(e) = out.flush() {
                writer.error = Some(e);
            }
        }
        Ok(writer)
    }

    fn put(&mut self, bytes: &[u8]) {
        if self.error.is_some() {
            return;
        }
        self.crc.update(bytes);
        if let Some(out) = &mut self.out {
            if let Err(e) = out.write_all(bytes) {
                self.error = Some(e);
            }
        }
    }

    /// Appends payload bytes (a write error is kept and reported by
    /// [`finish`](Self::finish)).
    pub fn payload(&mut self, bytes: &[u8]) {
        self.payload_left = self.payload_left.wrapping_sub(bytes.len() as u64);
        self.put(bytes);
    }

    /// Writes the trailer and the checksum, syncs, and renames the file to its name.
    ///
    /// # Errors
    /// [`ShardError::Io`] naming the file (the temporary file is deleted).
    pub fn finish(mut self, trailer: &Trailer) -> Result<(), ShardError> {
        if self.payload_left != 0 {
            return Err(ShardError::Io(format!(
                "internal error: the payload of {} is not the size its header says",
                self.path.display()
            )));
        }
        let tail = serde_json::to_vec(trailer)
            .map_err(|e| ShardError::Io(format!("cannot format the trailer: {e}")))?;
        let tail_len = u32::try_from(tail.len())
            .map_err(|_| ShardError::Io("the trailer is larger than 4 GiB".to_string()))?;
        self.put(&tail_len.to_le_bytes());
        self.put(&tail);
        let crc = self.crc.clone().finalize();
        self.put(&crc.to_le_bytes());
        let fail = |e: &io::Error, path: &Path| {
            ShardError::Io(format!("cannot write {}: {e}", path.display()))
        };
        if let Some(e) = self.error.take() {
            return Err(fail(&e, &self.temp));
        }
        let out = self.out.take().expect("open until finished");
        let file = out.into_inner().map_err(|e| fail(e.error(), &self.temp))?;
        file.sync_all().map_err(|e| fail(&e, &self.temp))?;
        drop(file);
        fs::rename(&self.temp, &self.path).map_err(|e| fail(&e, &self.path))?;
        // Make the rename itself durable (best effort: not every platform syncs a
        // directory).
        if let Some(dir) = self.path.parent() {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            if let Ok(d) = File::open(dir) {
                let _ = d.sync_all();
            }
        }
        self.temp = PathBuf::new();
        Ok(())
    }
}

impl Drop for PartialWriter {
    fn drop(&mut self) {
        if !self.temp.as_os_str().is_empty() {
            self.out = None;
            let _ = fs::remove_file(&self.temp);
        }
    }
}

/// A partial file, read and checked.
#[derive(Clone, Debug)]
pub struct Partial {
    /// Where it was read from (as given).
    pub path: PathBuf,
    /// Its header.
    pub header: Header,
    /// Its trailer.
    pub trailer: Trailer,
    bytes: Vec<u8>,
    payload: Range<usize>,
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    let mut b = [0; 4];
    b.copy_from_slice(&bytes[at..at + 4]);
    u32::from_le_bytes(b)
}

fn u64_at(bytes: &[u8], at: usize) -> u64 {
    let mut b = [0; 8];
    b.copy_from_slice(&bytes[at..at + 8]);
    u64::from_le_bytes(b)
}

impl Partial {
    /// Reads and checks `path`: magic, version, length, checksum, header (parsed and
    /// [`Header::check`]ed), trailer.
    ///
    /// # Errors
    /// [`ShardError::Io`] if it cannot be read, [`ShardError::Refused`] with one line
    /// naming the file and what is wrong with it.
    pub fn read(path: &Path) -> Result<Self, ShardError> {
        let bytes = fs::read(path)
            .map_err(|e| ShardError::Io(format!("cannot read {}: {e}", path.display())))?;
        Self::parse(path, bytes)
    }

    /// [`read`](Self::read) from bytes already in memory (`path` names them in errors).
    ///
    /// # Errors
    /// As [`read`](Self::read).
    pub fn parse(path: &Path, bytes: Vec<u8>) -> Result<Self, ShardError> {
        let name = path.display();
        let refuse = |what: String| ShardError::Refused(format!("{name}: {what}"));
        if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
            return Err(refuse(
                "not an sss partial file (wrong magic number)".to_string(),
            ));
        }
        if bytes.len() < PREAMBLE {
            return Err(refuse(format!(
                "truncated: {} bytes, shorter than the preamble",
                bytes.len()
            )));
        }
        let version = u32_at(&bytes, 8);
        if version != FORMAT_VERSION {
            return Err(refuse(format!(
                "partial format version {version}, this sss reads version {FORMAT_VERSION}"
            )));
        }
        // Walk the length fields; a file shorter than they declare is truncated.
        let len = bytes.len() as u128;
        let truncated = |declared: u128| {
            refuse(format!(
                "truncated: {len} bytes, its length fields declare at least {declared}"
            ))
        };
        let head_len = u32_at(&bytes, 12);
        // Smallest file with this header: payload length, trailer length, checksum.
        if PREAMBLE as u128 + u128::from(head_len) + 16 > len {
            return Err(truncated(PREAMBLE as u128 + u128::from(head_len) + 16));
        }
        let head = PREAMBLE..PREAMBLE + head_len as usize;
        let payload_len = u64_at(&bytes, head.end);
        let payload_start = head.end + 8;
        let payload_end = payload_start as u128 + u128::from(payload_len);
        if payload_end + 8 > len {
            return Err(truncated(payload_end + 8));
        }
        let payload_end = payload_end as usize;
        let tail_len = u32_at(&bytes, payload_end);
        let total = payload_end as u128 + 8 + u128::from(tail_len);
        if total > len {
            return Err(truncated(total));
        }
        let tail = payload_end + 4..payload_end + 4 + tail_len as usize;
        let body = bytes.len() - 4;
        let stored = u32_at(&bytes, body);
        let computed = crc32fast::hash(&bytes[..body]);
        if stored != computed {
            return Err(refuse(format!(
                "corrupt: checksum {computed:08x}, the file says {stored:08x}"
            )));
        }
        if total < len {
            return Err(refuse(format!(
                "corrupt: {} bytes after the checksum",
                len - total
            )));
        }
        let header: Header = serde_json::from_slice(&bytes[head])
            .map_err(|e| refuse(format!("corrupt header: {e}")))?;
        header
            .check()
            .map_err(|e| refuse(format!("inconsistent header: {e}")))?;
        if header.payload.bytes() != Some(payload_len) {
            return Err(refuse(format!(
                "inconsistent header: a payload of {payload_len} bytes for {} sections of {} records of {} bytes",
                header.payload.sections.len(),
                header.payload.records,
                header.payload.record_bytes
            )));
        }
        let trailer: Trailer = serde_json::from_slice(&bytes[tail])
            .map_err(|e| refuse(format!("corrupt trailer: {e}")))?;
        Ok(Self {
            path: path.to_path_buf(),
            header,
            trailer,
            bytes,
            payload: payload_start..payload_end,
        })
    }

    /// The payload bytes (empty after [`drop_payload`](Self::drop_payload)).
    #[must_use]
    pub fn payload(&self) -> &[u8] {
        self.bytes.get(self.payload.clone()).unwrap_or(&[])
    }

    /// Record `record` of section `section` (`None` out of range or without payload).
    #[must_use]
    pub fn record(&self, section: usize, record: u64) -> Option<&[u8]> {
        let p = &self.header.payload;
        let size = usize::try_from(p.record_bytes).ok()?;
        let index =
            usize::try_from(p.records.checked_mul(section as u64)?.checked_add(record)?).ok()?;
        let start = index.checked_mul(size)?;
        self.payload().get(start..start.checked_add(size)?)
    }

    /// Frees the payload, keeping header and trailer (the merge reads each file again
    /// when it folds, one file at a time).
    pub fn drop_payload(&mut self) {
        self.bytes = Vec::new();
        self.payload = 0..0;
    }
}
