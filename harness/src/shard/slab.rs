//! The `slab` payload kind: shards of `sss slab` (E1) and their merge.
//!
//! A shard runs each photon-tracing method of the run (`mc`, `hybrid`; in output order)
//! over its chunk range with [`Pool::run_chunks`] and streams every chunk's
//! [`RadialTally`] into the partial as one record (layout in the [module docs](super)).
//! The merge folds the records of every partial, by chunk index, with the
//! [`InOrderFold`] that [`Pool::run`] uses, and finishes each method with
//! [`SlabRun::finish`]: the same calls on the same chunk tallies as the unsharded run.
//! The dipole traces no photons: its partial section is absent and the merge recomputes
//! its closed form. So `--method all` shards like any other method.
//!
//! `seconds` of a merged result is the **sum** of the shards' seconds for that method
//! (the machine time spent on it, not the wall-clock time of the set).

use std::path::Path;
use std::time::Instant;

use indicatif::ProgressBar;

use serde::{Deserialize, Serialize};
use sss_kernel::Medium;

use super::format::{
    tool, units_in, Chunks, Header, Partial, PartialWriter, PayloadShape, Trailer, Units,
};
use super::{fnv1a64, Kind, ShardError, ShardSpec};
use crate::experiment::slab::{RadialTally, Rings, SlabConfig, SlabResult, SlabRun};
use crate::ledger::LedgerTotals;
use crate::method::Method;
use crate::parallel::{chunk_count, chunk_range, progress_bar, InOrderFold, Pool, CHUNK_PHOTONS};
use crate::render::Stop;

/// A method as the partial names it: `mc`, `hybrid:paper`, `hybrid:nearest`, `dipole`.
#[must_use]
pub fn method_key(method: Method) -> String {
    match method.placement() {
        Some(p) => format!("{}:{}", method.family(), p.name()),
        None => method.family().to_string(),
    }
}

/// The method a partial names (the inverse of [`method_key`], for E1's methods).
fn parse_method(key: &str) -> Option<Method> {
    Method::ALL
        .into_iter()
        .filter(|m| crate::experiment::slab::accepts(*m))
        .find(|m| method_key(*m) == key)
}

/// The medium's coefficients as exact strings (Rust's shortest round-trip form of f32).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct MediumText {
    sigma_s: String,
    sigma_a: String,
    g: String,
    eta: String,
}

/// The `run` object of a slab partial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct SlabRunText {
    methods: Vec<String>,
    medium: MediumText,
    medium_hash: String,
    photons: u64,
    seed: u64,
    dr: String,
    bins: usize,
    max_events: u32,
}

fn medium_hash(m: &Medium) -> String {
    let bits: Vec<u8> = [m.sigma_s(), m.sigma_a(), m.g(), m.eta()]
        .iter()
        .flat_map(|x| x.to_bits().to_le_bytes())
        .collect();
    format!("{:016x}", fnv1a64(&bits))
}

/// The canonical `run` description of `config` and `methods`.
#[must_use]
pub fn run_description(config: &SlabConfig, methods: &[Method]) -> serde_json::Value {
    let m = &config.medium;
    let text = SlabRunText {
        methods: methods.iter().map(|&x| method_key(x)).collect(),
        medium: MediumText {
            sigma_s: m.sigma_s().to_string(),
            sigma_a: m.sigma_a().to_string(),
            g: m.g().to_string(),
            eta: m.eta().to_string(),
        },
        medium_hash: medium_hash(m),
        photons: config.photons,
        seed: config.seed,
        dr: config.rings.dr.to_string(),
        bins: config.rings.bins,
        max_events: config.max_events,
    };
    // A struct of strings and integers always serialises.
    serde_json::to_value(text).unwrap_or_default()
}

/// The run back from its description.
///
/// # Errors
/// One line naming what does not parse.
pub fn run_from_description(run: &serde_json::Value) -> Result<(SlabConfig, Vec<Method>), String> {
    let text: SlabRunText = serde_json::from_value(run.clone())
        .map_err(|e| format!("bad slab run description: {e}"))?;
    let f32_of = |name: &str, s: &str| {
        s.parse::<f32>()
            .map_err(|_| format!("bad slab run description: {name} = {s:?}"))
    };
    let medium = Medium::new(
        f32_of("sigma_a", &text.medium.sigma_a)?,
        f32_of("sigma_s", &text.medium.sigma_s)?,
        f32_of("g", &text.medium.g)?,
        f32_of("eta", &text.medium.eta)?,
    )
    .map_err(|e| format!("bad slab run description: {e}"))?;
    let dr: f64 = text
        .dr
        .parse()
        .map_err(|_| format!("bad slab run description: dr = {:?}", text.dr))?;
    let methods = text
        .methods
        .iter()
        .map(|k| parse_method(k).ok_or_else(|| format!("bad slab run description: method {k:?}")))
        .collect::<Result<Vec<_>, _>>()?;
    if methods.is_empty() || text.photons == 0 || text.max_events == 0 {
        return Err("bad slab run description: no methods, photons or events".to_string());
    }
    let rings = Rings {
        dr,
        bins: text.bins,
    };
    rings
        .check()
        .map_err(|e| format!("bad slab run description: {e}"))?;
    Ok((
        SlabConfig {
            medium,
            photons: text.photons,
            seed: text.seed,
            rings,
            max_events: text.max_events,
        },
        methods,
    ))
}

/// The canonical command line of the run: every option explicit, floats exact (an f32
/// is written as the f64 of the same value, which `sss slab` narrows back exactly).
#[must_use]
pub fn canonical_command(config: &SlabConfig, methods: &[Method]) -> String {
    let m = &config.medium;
    let method = match methods {
        [one] => one.family(),
        _ => "all",
    };
    let mut s = format!(
        "sss slab --sigma-s {} --sigma-a {} --g {} --eta {} --method {method}",
        f64::from(m.sigma_s()),
        f64::from(m.sigma_a()),
        f64::from(m.g()),
        f64::from(m.eta()),
    );
    if let Some(p) = methods.iter().find_map(|x| x.placement()) {
        s.push_str(" --placement ");
        s.push_str(p.name());
    }
    s.push_str(&format!(
        " --photons {} --seed {} --dr {} --bins {} --max-events {}",
        config.photons, config.seed, config.rings.dr, config.rings.bins, config.max_events
    ));
    s
}

/// The methods of `methods` that trace photons, in order: the payload's sections.
fn tracing(methods: &[Method]) -> Vec<Method> {
    methods
        .iter()
        .copied()
        .filter(|&m| m != Method::Dipole)
        .collect()
}

/// Bytes of one chunk record for `bins` rings and `bands` bands.
#[must_use]
pub const fn record_bytes(bins: usize, bands: usize) -> usize {
    8 * (12 + 2 * bins + 2 * bands)
}

/// Appends the record of `t` (layout in the module docs).
pub fn encode_tally(t: &RadialTally, out: &mut Vec<u8>) {
    for n in [t.photons, t.events, t.truncated] {
        out.extend_from_slice(&n.to_le_bytes());
    }
    let l = &t.ledger;
    let scalars = [
        t.total,
        t.total_sq,
        l.incident,
        l.exited,
        l.absorbed,
        l.dipole,
        l.truncated,
        l.roulette,
        l.max_photon_imbalance,
    ];
    for x in scalars
        .iter()
        .chain(&t.sum)
        .chain(&t.sum_sq)
        .chain(&t.band_sum)
        .chain(&t.band_sum_sq)
    {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

/// The tally of a record of the shape of `empty` (`None` if the record has another
/// length).
#[must_use]
pub fn decode_tally(bytes: &[u8], empty: &RadialTally) -> Option<RadialTally> {
    let (bins, bands) = (empty.sum.len(), empty.band_sum.len());
    if bytes.len() != record_bytes(bins, bands) {
        return None;
    }
    let mut words = bytes.chunks_exact(8).map(|w| {
        let mut b = [0; 8];
        b.copy_from_slice(w);
        b
    });
    let mut int = || words.next().map(u64::from_le_bytes);
    let (photons, events, truncated) = (int()?, int()?, int()?);
    let rest: Vec<f64> = words.map(f64::from_le_bytes).collect();
    let (scalars, arrays) = rest.split_at(9);
    let (sum, arrays) = arrays.split_at(bins);
    let (sum_sq, arrays) = arrays.split_at(bins);
    let (band_sum, band_sum_sq) = arrays.split_at(bands);
    Some(RadialTally {
        photons,
        sum: sum.to_vec(),
        sum_sq: sum_sq.to_vec(),
        total: scalars[0],
        total_sq: scalars[1],
        band_sum: band_sum.to_vec(),
        band_sum_sq: band_sum_sq.to_vec(),
        events,
        truncated,
        ledger: LedgerTotals {
            incident: scalars[2],
            exited: scalars[3],
            absorbed: scalars[4],
            dipole: scalars[5],
            truncated: scalars[6],
            roulette: scalars[7],
            max_photon_imbalance: scalars[8],
        },
    })
}

/// The header of shard `shard` of the run.
#[must_use]
pub fn header(config: &SlabConfig, methods: &[Method], shard: ShardSpec) -> Header {
    let run = run_description(config, methods);
    let total = chunk_count(config.photons);
    let range = shard.chunks(total);
    let empty = SlabRun::new(config, Method::MonteCarlo).empty();
    Header {
        tool: tool(),
        kind: Kind::Slab,
        command: canonical_command(config, methods),
        run_hash: format!("{:016x}", fnv1a64(run.to_string().as_bytes())),
        run,
        seed: config.seed,
        shard,
        chunks: Chunks {
            start: range.start,
            end: range.end,
            total,
            size: CHUNK_PHOTONS,
        },
        units: Units {
            name: "photons".to_string(),
            shard: units_in(&range, config.photons, CHUNK_PHOTONS),
            total: config.photons,
        },
        payload: PayloadShape {
            sections: tracing(methods).into_iter().map(method_key).collect(),
            records: range.end - range.start,
            record_bytes: record_bytes(empty.sum.len(), empty.band_sum.len()) as u64,
        },
    }
}

/// Runs shard `shard` of the run (`config`, `methods`) on `pool` and writes its partial
/// to `path` (atomically: see the module docs), with a progress bar per method on stderr
/// (hidden with `quiet`). Returns the header written.
///
/// # Errors
/// [`ShardError::Io`] if the file cannot be written (no file is left under `path`).
pub fn write_partial(
    config: &SlabConfig,
    methods: &[Method],
    shard: ShardSpec,
    path: &Path,
    pool: &Pool,
    quiet: bool,
) -> Result<(Header, Trailer), ShardError> {
    let bars = |method: Method, photons: u64| {
        progress_bar(
            photons,
            &crate::experiment::slab::label(method),
            quiet || photons == 0,
        )
    };
    write_partial_until(config, methods, shard, path, pool, &bars, &Stop::never())?.ok_or_else(
        || ShardError::Io("internal error: a shard that is never stopped stopped".to_string()),
    )
}

/// [`write_partial`], abandoned when `stop` is requested: no chunk starts after the
/// request, no file is left under `path` (nor a temporary one) and the
/// result is `Ok(None)`. `bars(method, photons)` gives the progress bar of each
/// photon-tracing method (`photons`: the shard's), finished and cleared after the method.
/// Not stopped, the file is [`write_partial`]'s byte for byte but for the trailer's
/// seconds.
///
/// # Errors
/// [`ShardError::Io`] if the file cannot be written (no file is left under `path`).
pub fn write_partial_until(
    config: &SlabConfig,
    methods: &[Method],
    shard: ShardSpec,
    path: &Path,
    pool: &Pool,
    bars: &dyn Fn(Method, u64) -> ProgressBar,
    stop: &Stop,
) -> Result<Option<(Header, Trailer)>, ShardError> {
    let header = header(config, methods, shard);
    // The merge rebuilds the run from the header: check now that it gives this run back.
    match run_from_description(&header.run) {
        Ok((c, m)) if c == *config && m == methods => {}
        _ => {
            return Err(ShardError::Io(format!(
                "internal error: the run description {} does not give this run back",
                header.run
            )))
        }
    }
    let mut writer = PartialWriter::create(path, &header)?;
    let range = header.chunks.range();
    let mut seconds = Vec::with_capacity(methods.len());
    let mut record = Vec::with_capacity(header.payload.record_bytes as usize);
    for &method in methods {
        let started = Instant::now();
        if method != Method::Dipole {
            let run = SlabRun::new(config, method);
            let bar = bars(method, header.units.shard);
            let complete = pool.run_chunks_until(
                config.photons,
                range.clone(),
                &bar,
                &|| stop.requested(),
                |k| run.chunk(k),
                |_, tally| {
                    record.clear();
                    encode_tally(&tally, &mut record);
                    writer.payload(&record);
                },
            );
            bar.finish_and_clear();
            if !complete {
                // Dropping the writer deletes the temporary file.
                return Ok(None);
            }
        }
        seconds.push(started.elapsed().as_secs_f64());
    }
    let trailer = Trailer { seconds };
    writer.finish(&trailer)?;
    Ok(Some((header, trailer)))
}

/// Merges slab partials already checked by [`super::set::check`] (same run, no overlap),
/// taken in `order` (by first chunk): reads each file again, folds its chunk records in
/// chunk order, and finishes every method of the run. Missing chunks are skipped (the
/// caller decides whether an incomplete set may be merged).
///
/// # Errors
/// [`ShardError::Refused`] if a file changed since it was checked or holds a record
/// that does not fit its chunk; [`ShardError::Io`] if it cannot be read again.
pub fn merge(
    partials: &[Partial],
    order: &[usize],
) -> Result<(SlabConfig, Vec<Method>, Vec<SlabResult>), ShardError> {
    merge_from(partials, order, |p| Partial::read(&p.path))
}

/// [`merge`], reading each partial again with `reread` (given the partial as checked,
/// without its payload; [`merge`] reads its file). Lets a caller merge partials held in
/// memory.
///
/// # Errors
/// As [`merge`], and whatever `reread` returns.
pub fn merge_from(
    partials: &[Partial],
    order: &[usize],
    mut reread: impl FnMut(&Partial) -> Result<Partial, ShardError>,
) -> Result<(SlabConfig, Vec<Method>, Vec<SlabResult>), ShardError> {
    let first = partials
        .first()
        .ok_or_else(|| ShardError::Refused("cannot merge: no partial files given".to_string()))?;
    let (config, methods) = run_from_description(&first.header.run)
        .map_err(|e| ShardError::Refused(format!("{}: {e}", first.path.display())))?;
    // The tallies are allocated only for a layout that a partial holding chunks has
    // records of: then the files' bytes, not a header's claim, bound the memory.
    let bands = SlabRun::new(&config, Method::MonteCarlo).band_count();
    let layout = record_bytes(config.rings.bins, bands) as u64;
    if !order.iter().any(|&i| {
        let h = &partials[i].header;
        h.chunks.start < h.chunks.end && h.payload.record_bytes == layout
    }) {
        return Err(ShardError::Refused(format!(
            "{}: cannot merge: no partial holds records of this run's layout ({} rings, {layout} bytes a record)",
            first.path.display(),
            config.rings.bins
        )));
    }
    let traced = tracing(&methods);
    let runs: Vec<SlabRun> = traced.iter().map(|&m| SlabRun::new(&config, m)).collect();
    let empty = runs.first().map_or_else(
        || SlabRun::new(&config, Method::MonteCarlo).empty(),
        SlabRun::empty,
    );
    let expected = header(&config, &methods, first.header.shard).payload;
    let mut folds: Vec<InOrderFold<RadialTally>> =
        runs.iter().map(|r| InOrderFold::new(r.empty())).collect();
    let mut seconds = vec![0.0_f64; methods.len()];
    for &i in order {
        let checked = &partials[i];
        let name = checked.path.display();
        let refuse = |m: String| ShardError::Refused(format!("{name}: {m}"));
        let h = &checked.header;
        if h.kind != Kind::Slab
            || h.payload.sections != expected.sections
            || h.payload.record_bytes != expected.record_bytes
        {
            return Err(refuse(
                "not a partial of this slab run's layout".to_string(),
            ));
        }
        if checked.trailer.seconds.len() != methods.len() {
            return Err(refuse(format!(
                "corrupt trailer: {} timings for {} methods",
                checked.trailer.seconds.len(),
                methods.len()
            )));
        }
        for (s, t) in seconds.iter_mut().zip(&checked.trailer.seconds) {
            *s += t;
        }
        if h.chunks.start == h.chunks.end {
            continue;
        }
        let full = reread(checked)?;
        if full.header != *h || full.trailer != checked.trailer {
            return Err(refuse("changed while it was being merged".to_string()));
        }
        for (section, fold) in folds.iter_mut().enumerate() {
            for (j, k) in h.chunks.range().enumerate() {
                let tally = full
                    .record(section, j as u64)
                    .and_then(|bytes| decode_tally(bytes, &empty))
                    .ok_or_else(|| refuse(format!("corrupt payload: no record for chunk {k}")))?;
                let photons = chunk_range(config.photons, k);
                if tally.photons != photons.end - photons.start {
                    return Err(refuse(format!(
                        "corrupt payload: chunk {k} holds {} photons, expected {}",
                        tally.photons,
                        photons.end - photons.start
                    )));
                }
                fold.push(k, &tally);
            }
        }
    }
    let mut folded = folds.into_iter().zip(&runs);
    let results = methods
        .iter()
        .zip(&seconds)
        .map(|(&method, &secs)| {
            if method == Method::Dipole {
                let run = SlabRun::new(&config, method);
                run.finish(&run.empty(), secs)
            } else {
                let (fold, run) = folded.next().expect("one fold per tracing method");
                run.finish(&fold.finish(), secs)
            }
        })
        .collect();
    Ok((config, methods, results))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sss_kernel::hybrid::SourcePlacement;

    fn config() -> SlabConfig {
        SlabConfig {
            medium: crate::experiment::events::ratio_medium(100.0, 0.3, 1.3).unwrap(),
            photons: 9000,
            seed: 5,
            rings: Rings { dr: 0.1, bins: 20 },
            max_events: 100_000,
        }
    }

    #[test]
    fn records_round_trip_bit_for_bit() {
        let c = config();
        let run = SlabRun::new(&c, Method::Hybrid(SourcePlacement::Paper));
        let tally = run.chunk(1);
        let mut bytes = Vec::new();
        encode_tally(&tally, &mut bytes);
        assert_eq!(bytes.len(), record_bytes(20, tally.band_sum.len()));
        assert_eq!(decode_tally(&bytes, &run.empty()), Some(tally));
        assert_eq!(decode_tally(&bytes[1..], &run.empty()), None);
    }

    #[test]
    fn a_stopped_shard_leaves_no_file() {
        let c = config();
        let dir = std::env::temp_dir().join(format!("sss-stopped-shard-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("part.sssp");
        let pool = Pool::new(Some(1)).unwrap();
        let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
        let stop = Stop::new(Some(flag), None);
        let bars = |_: Method, _: u64| ProgressBar::hidden();
        let methods = [Method::MonteCarlo];
        let written =
            write_partial_until(&c, &methods, ShardSpec::WHOLE, &path, &pool, &bars, &stop);
        assert_eq!(written, Ok(None));
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            0,
            "a file was left"
        );
        let (header, _) =
            write_partial(&c, &methods, ShardSpec::WHOLE, &path, &pool, true).unwrap();
        assert_eq!(header.chunks.end, 3);
        assert!(path.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_run_description_gives_the_run_back() {
        let c = config();
        for methods in [
            vec![Method::MonteCarlo],
            vec![Method::Hybrid(SourcePlacement::Nearest)],
            vec![
                Method::MonteCarlo,
                Method::Hybrid(SourcePlacement::Paper),
                Method::Dipole,
            ],
        ] {
            let (c2, m2) = run_from_description(&run_description(&c, &methods)).unwrap();
            assert_eq!((c2, m2), (c, methods));
        }
    }
}
