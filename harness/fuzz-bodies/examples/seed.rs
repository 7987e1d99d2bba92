//! Writes every target's seed inputs into `DIR/<target>/seed-<n>` (the corpus that
//! `fuzz/run.sh` starts from): `cargo run -p sss-fuzz-bodies --example seed -- DIR`.

use std::path::PathBuf;

fn main() {
    let Some(dir) = std::env::args_os().nth(1).map(PathBuf::from) else {
        eprintln!("usage: seed DIR");
        std::process::exit(2);
    };
    for (target, _) in sss_fuzz_bodies::TARGETS {
        let seeds = sss_fuzz_bodies::seeds::seeds(target);
        let out = dir.join(target);
        if let Err(e) = std::fs::create_dir_all(&out) {
            eprintln!("cannot create {}: {e}", out.display());
            std::process::exit(1);
        }
        for (i, bytes) in seeds.iter().enumerate() {
            let file = out.join(format!("seed-{i}"));
            if let Err(e) = std::fs::write(&file, bytes) {
                eprintln!("cannot write {}: {e}", file.display());
                std::process::exit(1);
            }
        }
        println!("{target}: {} seeds", seeds.len());
    }
}
