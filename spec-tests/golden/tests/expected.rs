//! The host's golden hash equals the committed `EXPECTED_HASH` (the cross-platform
//! comparison is `run-all.sh`; this catches a value change in `cargo test` already).
//!
//! A failure here after a kernel change means its output bits changed: if the change is
//! intended, it is value-breaking (announce it in the changelog) and `EXPECTED_HASH` gets
//! the new value, checked on all four platforms with `spec-tests/golden/run-all.sh`.

#[test]
fn golden_hash_matches_expected_hash() {
    let expected = include_str!("../EXPECTED_HASH").trim();
    let report = sss_golden::Report::generate();
    let text = std::str::from_utf8(report.as_bytes()).unwrap();
    let actual = format!("{:016x}", sss_golden::golden_hash());
    assert_eq!(
        actual, expected,
        "golden hash changed; the full report:\n{text}"
    );
    assert!(text.starts_with(expected));
}

#[test]
fn no_nans_anywhere() {
    for r in sss_golden::run_parts() {
        assert_eq!(r.nans, 0, "part {} hashed {} NaNs", r.name, r.nans);
        assert!(r.values > 0, "part {} hashed nothing", r.name);
    }
}
