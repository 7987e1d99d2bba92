//! Checks on a set of partials before a merge, for any payload kind: one run, no shard
//! twice, no chunk covered twice, and which chunks (shards) are missing.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::ops::Range;

use super::format::Partial;
use super::{ShardError, ShardSpec};

/// How much of the run a set of partials covers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Coverage {
    /// Indices into the partials in folding order: by first chunk, empty shards last.
    pub order: Vec<usize>,
    /// Chunk ranges no partial covers.
    pub missing: Vec<Range<u64>>,
    /// The missing shards, when every partial has the same shard count (only shards with
    /// chunks: an empty shard is never missing).
    pub missing_shards: Option<Vec<ShardSpec>>,
    /// Units (photons) the partials hold.
    pub units: u64,
    /// Units in the run.
    pub total_units: u64,
    /// The unit's name (`photons`, `samples per pixel`).
    pub unit_name: String,
    /// What the kind calls its chunks: `chunks` (of photons), `passes` (of samples).
    pub chunk_name: String,
}

impl Coverage {
    /// Whether every chunk is covered.
    #[must_use]
    pub fn is_complete(&self) -> bool {
        self.missing.is_empty()
    }

    /// `missing shards 2/7, 5/7` or `missing chunks 3..5, 9..10 of 13` (`passes` for a
    /// render; at most ten named, then how many more).
    #[must_use]
    pub fn describe_missing(&self, total_chunks: u64) -> String {
        const SHOWN: usize = 10;
        let list = |items: Vec<String>| {
            let n = items.len();
            let mut s = items.into_iter().take(SHOWN).collect::<Vec<_>>().join(", ");
            if n > SHOWN {
                let _ = write!(s, " and {} more", n - SHOWN);
            }
            s
        };
        match &self.missing_shards {
            Some(shards) => format!(
                "missing shard{} {}",
                if shards.len() == 1 { "" } else { "s" },
                list(shards.iter().map(ToString::to_string).collect())
            ),
            None => format!(
                "missing {} {} of {total_chunks}",
                self.chunk_name,
                list(
                    self.missing
                        .iter()
                        .map(|r| format!("{}..{}", r.start, r.end))
                        .collect()
                )
            ),
        }
    }

    /// The fraction of the run's units present (1 for a run of none).
    #[must_use]
    pub fn fraction(&self) -> f64 {
        if self.total_units == 0 {
            1.0
        } else {
            self.units as f64 / self.total_units as f64
        }
    }
}

/// The first top-level key whose values differ in two JSON objects, with both values;
/// a key ending in `_hash` only if no other key differs (a hash differs whenever a value
/// it covers does: the value says more).
fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
) -> Option<(String, String, String)> {
    let text = |v: Option<&serde_json::Value>| {
        v.map_or_else(|| "nothing".to_string(), ToString::to_string)
    };
    match (a.as_object(), b.as_object()) {
        (Some(a), Some(b)) => {
            let differ = || {
                a.keys()
                    .chain(b.keys().filter(|k| !a.contains_key(*k)))
                    .filter(|k| a.get(*k) != b.get(*k))
            };
            // The method first (what else differs follows from it), then anything but a
            // hash.
            differ()
                .find(|k| *k == "method")
                .or_else(|| differ().find(|k| !k.ends_with("_hash")))
                .or_else(|| differ().next())
                .map(|k| (k.clone(), text(a.get(k)), text(b.get(k))))
        }
        _ => (a != b).then(|| ("run".to_string(), a.to_string(), b.to_string())),
    }
}

/// Checks that `partials` (at least one) are shards of one run, none twice and none
/// overlapping, and reports what they cover.
///
/// # Errors
/// [`ShardError::Refused`] with one line: `cannot merge B with A: …`, `duplicate shard
/// …`, `overlapping chunk ranges: …`.
pub fn check(partials: &[Partial]) -> Result<Coverage, ShardError> {
    let refuse = |m: String| Err(ShardError::Refused(m));
    let Some(first) = partials.first() else {
        return refuse("cannot merge: no partial files given".to_string());
    };
    let a = &first.header;
    let a_name = first.path.display();
    for p in &partials[1..] {
        let b = &p.header;
        let b_name = p.path.display();
        let why = if b.tool != a.tool {
            Some(format!(
                "another version (written by {}, {a_name} by {})",
                b.tool, a.tool
            ))
        } else if b.kind != a.kind {
            Some(format!(
                "another kind ({} partial, {a_name} is {})",
                b.kind, a.kind
            ))
        } else if b.seed != a.seed {
            Some(format!(
                "another run (seed {}, {a_name} has seed {})",
                b.seed, a.seed
            ))
        } else if let Some((key, vb, va)) = first_difference(&b.run, &a.run) {
            Some(format!("another run ({key} {vb}, {a_name} has {va})"))
        } else if b.chunks.total != a.chunks.total
            || b.chunks.size != a.chunks.size
            || b.units.total != a.units.total
            || b.units.name != a.units.name
        {
            Some(format!(
                "another run ({} chunks of {} for {} {}, {a_name} has {} chunks of {} for {} {})",
                b.chunks.total,
                b.chunks.size,
                b.units.total,
                b.units.name,
                a.chunks.total,
                a.chunks.size,
                a.units.total,
                a.units.name
            ))
        } else if b.payload.sections != a.payload.sections
            || b.payload.record_bytes != a.payload.record_bytes
        {
            Some(format!("another payload layout than {a_name}"))
        } else {
            None
        };
        if let Some(why) = why {
            return refuse(format!("cannot merge {b_name} with {a_name}: {why}"));
        }
    }

    let mut seen: HashMap<ShardSpec, usize> = HashMap::new();
    for (i, p) in partials.iter().enumerate() {
        if let Some(&j) = seen.get(&p.header.shard) {
            return refuse(format!(
                "duplicate shard {}: {} and {}",
                p.header.shard,
                partials[j].path.display(),
                p.path.display()
            ));
        }
        seen.insert(p.header.shard, i);
    }

    let mut order: Vec<usize> = (0..partials.len()).collect();
    order.sort_by_key(|&i| {
        let c = partials[i].header.chunks;
        (c.start == c.end, c.start, partials[i].header.shard)
    });
    let total = a.chunks.total;
    let mut missing = Vec::new();
    let mut covered_to = 0;
    let mut previous: Option<usize> = None;
    for &i in &order {
        let c = partials[i].header.chunks;
        if c.start == c.end {
            continue;
        }
        if c.start < covered_to {
            let j = previous.unwrap_or(i);
            let show = |k: usize| {
                let h = &partials[k].header;
                format!(
                    "{} (shard {}, chunks {}..{})",
                    partials[k].path.display(),
                    h.shard,
                    h.chunks.start,
                    h.chunks.end
                )
            };
            return refuse(format!(
                "overlapping chunk ranges: {} and {}",
                show(j),
                show(i)
            ));
        }
        if c.start > covered_to {
            missing.push(covered_to..c.start);
        }
        covered_to = c.end;
        previous = Some(i);
    }
    if covered_to < total {
        missing.push(covered_to..total);
    }

    let count = a.shard.count;
    let missing_shards = partials
        .iter()
        .all(|p| p.header.shard.count == count)
        .then(|| {
            let mut shards: Vec<ShardSpec> = Vec::new();
            for range in &missing {
                for k in range.clone() {
                    // The shard holding chunk k: the largest I with ⌊I·C/N⌋ ≤ k.
                    let n = u128::from(count);
                    let index = (u128::from(k + 1) * n).div_ceil(u128::from(total)) - 1;
                    let spec = ShardSpec {
                        index: u64::try_from(index).unwrap_or(u64::MAX),
                        count,
                    };
                    if shards.last() != Some(&spec) {
                        shards.push(spec);
                    }
                }
            }
            shards
        });

    Ok(Coverage {
        order,
        missing,
        missing_shards,
        units: partials.iter().map(|p| p.header.units.shard).sum(),
        total_units: a.units.total,
        unit_name: a.units.name.clone(),
        chunk_name: if a.kind == super::Kind::Render {
            "passes"
        } else {
            "chunks"
        }
        .to_string(),
    })
}
