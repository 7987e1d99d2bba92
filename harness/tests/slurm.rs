//! The Slurm pattern of `harness/scripts/slurm/` on a real one-node cluster on localhost
//! `scripts/slurm/test-local-cluster.sh` installs Slurm and munge if they are
//! missing (root, apt-get), starts munged, slurmctld and slurmd, submits a 4-task job
//! array of `sss slab` shards and the dependent merge, and checks the merged JSON against
//! a single-machine run (apart from timings); it stops the daemons by their PIDs.
//!
//! It installs packages and starts daemons, so it runs only with `SSS_SLURM_TEST=1`
//! (`.ci/run` sets it); a plain `cargo test` skips it. Where the packages cannot be
//! installed the script prints SKIPPED and succeeds.

use std::path::Path;
use std::process::Command;

#[test]
fn a_slurm_job_array_and_its_merge_reproduce_the_single_run() {
    if std::env::var_os("SSS_SLURM_TEST").is_none_or(|v| v != "1") {
        eprintln!(
            "skipped: set SSS_SLURM_TEST=1 to start a local Slurm cluster and run the job array"
        );
        return;
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm/test-local-cluster.sh");
    let status = Command::new("bash")
        .arg(&script)
        .env("SSS", env!("CARGO_BIN_EXE_sss"))
        .status()
        .expect("bash runs");
    assert!(status.success(), "{} failed: {status}", script.display());
}
