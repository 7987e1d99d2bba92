//! Bad input exits non-zero with exactly one line on stderr naming the value and what was
//! expected, and never panics. clap parses `NaN` and `inf` as valid
//! floats, so these reach the harness's own validation.

mod common;

use common::sss;

/// (arguments, text the one stderr line must contain)
const CASES: &[(&[&str], &str)] = &[
    (&["slab", "--sigma-s", "-1"], "sigma_s = -1"),
    (&["slab", "--sigma-a=-0.5"], "sigma_a = -0.5"),
    (&["slab", "--sigma-s", "NaN"], "sigma_s = NaN"),
    (&["slab", "--sigma-a", "inf"], "sigma_a = inf"),
    (&["slab", "--sigma-a", "1e39"], "sigma_a = 1e39"),
    (&["slab", "--sigma-s", "0", "--sigma-a", "0"], "sigma_t > 0"),
    (&["slab", "--g", "1"], "g = 1"),
    (&["slab", "--g", "-1"], "g = -1"),
    (&["slab", "--g", "nan"], "g = NaN"),
    (&["slab", "--eta", "0"], "eta = 0"),
    (&["slab", "--eta", "-1.3"], "eta = -1.3"),
    (&["slab", "--eta", "NaN"], "eta = NaN"),
    (&["slab", "--ratio", "-2"], "ratio = -2"),
    (&["slab", "--ratio", "NaN"], "ratio = NaN"),
    (&["slab", "--photons", "0"], "photons = 0"),
    (&["slab", "--bins", "0"], "bins = 0"),
    (&["slab", "--dr", "0"], "dr = 0"),
    (&["slab", "--dr", "-0.1"], "dr = -0.1"),
    (&["slab", "--dr", "NaN"], "dr = NaN"),
    (&["slab", "--threads", "0"], "threads = 0"),
    (&["slab", "--max-events", "0"], "max-events = 0"),
    (&["slab", "--plot", "out/slab.jpg"], "out/slab.jpg"),
    (&["events", "--photons", "0"], "photons = 0"),
    (&["events", "--ratios", "1,NaN"], "ratio = NaN"),
    (&["events", "--g", "0,1.5"], "g = 1.5"),
    (&["events", "--eta", "-1"], "eta = -1"),
    (&["events", "--plot", "fig.bmp"], "fig.bmp"),
];

#[test]
fn bad_values_exit_nonzero_with_one_line_naming_them() {
    for (args, needle) in CASES {
        let out = sss(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        assert_eq!(
            stderr.lines().count(),
            1,
            "{args:?}: not one line: {stderr}"
        );
        assert!(
            stderr.contains(needle),
            "{args:?}: {stderr:?} lacks {needle:?}"
        );
        assert!(
            stderr.contains("expected"),
            "{args:?}: {stderr:?} says nothing expected"
        );
        assert!(out.stdout.is_empty(), "{args:?} printed results");
    }
}

#[test]
fn conflicting_medium_options_are_refused() {
    let out = sss(&["slab", "--ratio", "10", "--sigma-s", "1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot be used with"));
}

#[test]
fn negative_counts_are_refused_by_the_parser() {
    let out = sss(&["slab", "--photons", "-3"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr.contains("'-3'") && stderr.contains("--photons"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"));
}
