//! Measures the heap budgets: runs target TARGET's body over every file of DIR (a corpus)
//! and prints, for each measured call (`Budget::check`'s `what`), the largest peak heap
//! for inputs under 4 KiB and the largest peak per input byte above that:
//! `cargo run --release -p sss-fuzz-bodies --example peaks -- TARGET DIR`.

use std::collections::BTreeMap;
use std::path::PathBuf;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [target, dir] = args.as_slice() else {
        eprintln!("usage: peaks TARGET DIR");
        std::process::exit(2);
    };
    let Some(body) = sss_fuzz_bodies::body(target) else {
        eprintln!("unknown target {target:?}");
        std::process::exit(2);
    };
    let mut files: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(entries) => entries.filter_map(|e| e.ok().map(|e| e.path())).collect(),
        Err(e) => {
            eprintln!("cannot read {dir}: {e}");
            std::process::exit(1);
        }
    };
    files.sort();
    sss_fuzz_bodies::record_peaks();
    // what -> (inputs, largest peak under 4 KiB, largest peak per byte from 4 KiB on)
    let mut table: BTreeMap<String, (usize, usize, f64)> = BTreeMap::new();
    for file in &files {
        let Ok(bytes) = std::fs::read(file) else {
            continue;
        };
        body(&bytes);
        for (what, len, peak) in sss_fuzz_bodies::take_peaks() {
            let row = table.entry(what).or_insert((0, 0, 0.0));
            row.0 += 1;
            if len < 4096 {
                row.1 = row.1.max(peak);
            } else {
                row.2 = row.2.max(peak as f64 / len as f64);
            }
        }
    }
    println!("{target}: {} inputs", files.len());
    for (what, (n, small, per_byte)) in &table {
        println!("  {what}: {n} calls; peak under 4 KiB {small} bytes; from 4 KiB on {per_byte:.1} bytes per input byte");
    }
}
