//! Prints the golden report of method §8's determinism check: the hash as 16 hex digits on
//! the first line, then one line per part (see `sss_golden::Report`).
//!
//! The std front end for x86_64 and aarch64 Linux and wasm32-wasip1; the Cortex-M4F
//! firmware (`spec-tests/firmware`) prints the same bytes through semihosting.
//!
//! `golden --time` also prints each part's wall time to stderr.

use std::io::Write;
use std::time::Instant;

fn main() {
    let time = std::env::args().skip(1).any(|a| a == "--time");
    let mut results = Vec::with_capacity(sss_golden::PART_COUNT);
    let all = Instant::now();
    for part in &sss_golden::PARTS {
        let t = Instant::now();
        results.push(sss_golden::run_part(part));
        if time {
            eprintln!(
                "{:>28} {:9.3} ms",
                part.name,
                t.elapsed().as_secs_f64() * 1e3
            );
        }
    }
    if time {
        eprintln!(
            "{:>28} {:9.3} ms",
            "total",
            all.elapsed().as_secs_f64() * 1e3
        );
    }
    let report = sss_golden::Report::from_results(&results);
    let mut out = std::io::stdout().lock();
    out.write_all(report.as_bytes())
        .and_then(|()| out.flush())
        .expect("cannot write the report to stdout");
}
