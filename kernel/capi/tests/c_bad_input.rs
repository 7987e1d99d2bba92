//! Bad input through C, a test per case: `tests/c/bad_input.c`, linked against the
//! cdylib, makes the calls of one case per run and prints the status codes, messages and
//! walk figures it got back. Every case must return normally (exit 0, the final `end`
//! line): a status code and a message, never a crash, a hang or undefined behaviour.

mod common;

use std::path::PathBuf;
use std::sync::OnceLock;

fn program() -> &'static PathBuf {
    static EXE: OnceLock<PathBuf> = OnceLock::new();
    EXE.get_or_init(|| {
        common::build(
            "bad_input",
            &["tests/c/bad_input.c", "examples/c/planes.c"],
            common::Link::Dynamic,
        )
    })
}

/// The lines case `name` printed, without the final `end` (checked).
fn case(name: &str) -> Vec<String> {
    let out = common::run(program(), &[name]);
    let text = String::from_utf8(out.stdout).expect("ASCII output");
    assert!(
        out.status.success(),
        "case {name} exited with {}:\n{text}{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    assert_eq!(lines.pop().as_deref(), Some("end"), "case {name}:\n{text}");
    lines
}

const NULL: &str = "status 1 a required pointer argument is NULL or misaligned";
const NAN: &str = "status 2 a floating-point argument is NaN";
const DOMAIN: &str = "status 3 an argument is outside its domain";
const SIZE: &str = "status 4 a callback table's size field is not one this library accepts";
const CALLBACK: &str =
    "status 5 a callback returned values outside its contract; they were replaced and counted";

fn assert_case(name: &str, expected: &[&str]) {
    assert_eq!(case(name), expected, "case {name}");
}

/// A walk case: `SSS_ERR_CALLBACK` (or `SSS_OK` when `faulty` is false), then the faults
/// counted over its walks, the last outcome, the events, and the largest |imbalance| of
/// the ledgers, which must still balance.
fn assert_walks(name: &str, faulty: bool) -> Vec<(u64, u32, u64)> {
    let lines = case(name);
    let mut figures = vec![];
    for pair in lines.chunks(2) {
        assert_eq!(
            pair[0],
            if faulty { CALLBACK } else { "status 0 ok" },
            "case {name}"
        );
        let t: Vec<&str> = pair[1].split(' ').collect();
        assert_eq!(t[0], "walk", "case {name}: {lines:?}");
        let faults: u64 = t[1].parse().unwrap();
        let outcome: u32 = t[2].parse().unwrap();
        let events: u64 = t[3].parse().unwrap();
        let imbalance: f64 = t[4].parse().unwrap();
        assert_eq!(faults > 0, faulty, "case {name}: {faults} faults");
        assert!((1..=5).contains(&outcome), "case {name}: outcome {outcome}");
        assert!(
            imbalance < 1e-6,
            "case {name}: the ledger is off by {imbalance}"
        );
        figures.push((faults, outcome, events));
    }
    assert!(!figures.is_empty());
    figures
}

#[test]
fn medium_with_a_null_output() {
    assert_case("medium-null-out", &[NULL]);
}

#[test]
fn medium_with_a_nan_sigma_a() {
    assert_case(
        "medium-nan-sigma-a",
        &[
            NAN,
            "medium invalid sigma_a = NaN: expected a finite number >= 0",
        ],
    );
}

#[test]
fn medium_with_a_negative_sigma_s() {
    assert_case(
        "medium-negative-sigma-s",
        &[
            DOMAIN,
            "medium invalid sigma_s = -1: expected a finite number >= 0",
        ],
    );
}

#[test]
fn medium_with_an_infinite_sigma_a() {
    assert_case(
        "medium-infinite-sigma-a",
        &[
            DOMAIN,
            "medium invalid sigma_a = inf: expected a finite number >= 0",
        ],
    );
}

#[test]
fn medium_with_g_one() {
    assert_case(
        "medium-g-one",
        &[
            DOMAIN,
            "medium invalid g = 1: expected a finite number with -1 < g < 1",
        ],
    );
}

#[test]
fn medium_with_g_below_minus_one() {
    assert_case(
        "medium-g-below-minus-one",
        &[
            DOMAIN,
            "medium invalid g = -1.5: expected a finite number with -1 < g < 1",
        ],
    );
}

#[test]
fn medium_with_a_nan_g() {
    assert_case(
        "medium-nan-g",
        &[
            NAN,
            "medium invalid g = NaN: expected a finite number with -1 < g < 1",
        ],
    );
}

#[test]
fn medium_with_eta_zero() {
    assert_case(
        "medium-eta-zero",
        &[
            DOMAIN,
            "medium invalid eta = 0: expected a finite number > 0",
        ],
    );
}

#[test]
fn medium_with_zero_extinction() {
    assert_case(
        "medium-zero-extinction",
        &[
            DOMAIN,
            "medium invalid medium: sigma_a + sigma_s = 0, expected sigma_t > 0",
        ],
    );
}

#[test]
fn medium_that_overflows() {
    let lines = case("medium-overflow");
    assert_eq!(lines[0], DOMAIN);
    assert!(
        lines[1].starts_with("medium invalid medium: a derived quantity overflows f32"),
        "{lines:?}"
    );
}

#[test]
fn core_depth_factor_nan_and_negative() {
    assert_case(
        "core-depth-nan",
        &[
            NAN,
            "medium invalid core_depth = NaN: expected a finite number > 0",
        ],
    );
    assert_case(
        "core-depth-negative",
        &[
            DOMAIN,
            "medium invalid core_depth = -2: expected a finite number > 0",
        ],
    );
}

#[test]
fn unknown_diffuse_fresnel_variant() {
    assert_case(
        "diffuse-fresnel-unknown",
        &[
            DOMAIN,
            "medium invalid diffuse_fresnel = 7: expected SSS_DIFFUSE_FRESNEL_FIT (0) or \
             SSS_DIFFUSE_FRESNEL_EXACT (1)",
        ],
    );
}

#[test]
fn medium_edited_by_hand_is_validated_again() {
    assert_case(
        "tampered-medium",
        &[
            DOMAIN,
            DOMAIN,
            "medium invalid g = 2: expected a finite number with -1 < g < 1",
            DOMAIN,
        ],
    );
}

#[test]
fn message_cut_to_the_buffer() {
    // snprintf semantics: 7 bytes and the NUL, the whole length returned.
    let full = "invalid g = 1: expected a finite number with -1 < g < 1";
    assert_case(
        "message-truncated",
        &[&format!("truncated {} invalid", full.len())],
    );
}

#[test]
fn message_into_a_null_buffer() {
    assert_case(
        "message-null-buffer",
        &["length 55", "length 55", "medium no error record"],
    );
}

#[test]
fn unknown_status_codes() {
    assert_case(
        "status-unknown",
        &[
            "status 99 unknown status code",
            "status -1 unknown status code",
        ],
    );
}

#[test]
fn dipole_with_a_nan_radius() {
    assert_case("rd-nan-radius", &[NAN]);
}

#[test]
fn dipole_with_a_negative_radius() {
    assert_case("rd-negative-radius", &[DOMAIN]);
}

#[test]
fn dipole_with_null_pointers() {
    assert_case("rd-null-medium", &[NULL]);
    assert_case("rd-null-out", &[NULL]);
}

#[test]
fn ring_with_a_nan_edge() {
    assert_case("ring-nan-edge", &[NAN]);
}

#[test]
fn sampling_with_xi_outside_the_unit_interval() {
    assert_case("sample-xi-one", &[DOMAIN, DOMAIN]);
}

#[test]
fn corrected_dipole_at_an_infinite_depth() {
    assert_case("rda-infinite-depth", &[DOMAIN]);
}

#[test]
fn pair_of_an_unknown_kind_and_a_nan_depth() {
    assert_case("pair-bad-kind", &[DOMAIN, NAN]);
}

#[test]
fn streams_through_null_pointers() {
    assert_case("stream-null", &[NULL, "draw 0 0 0 0"]);
}

#[test]
fn helpers_with_nan_non_unit_and_null_arguments() {
    assert_case("helpers-bad-input", &[NAN, DOMAIN, DOMAIN, NAN, NULL, NULL]);
}

#[test]
fn walk_with_a_null_stream() {
    assert_case("walk-null-stream", &[NULL]);
}

#[test]
fn walk_with_a_null_surface() {
    assert_case("walk-null-surface", &[NULL]);
}

#[test]
fn walks_with_a_null_output() {
    assert_case("walk-null-out", &[NULL, NULL]);
}

#[test]
fn walk_with_a_null_intersect_callback() {
    assert_case("walk-null-intersect", &[NULL]);
}

#[test]
fn hybrid_walks_without_the_callbacks_they_need() {
    assert_case("walk-missing-ball-is-free", &[NULL]);
    assert_case("walk-missing-closest-point", &[NULL]);
}

#[test]
fn callback_tables_of_unknown_sizes() {
    assert_case("walk-bad-sizes", &[SIZE, SIZE, SIZE]);
}

#[test]
fn walk_with_unknown_method_and_absorption() {
    assert_case("walk-unknown-method", &[DOMAIN, DOMAIN]);
}

#[test]
fn walk_with_bad_roulette_parameters() {
    assert_case("walk-roulette-nan", &[NAN, DOMAIN]);
}

#[test]
fn walk_starting_with_a_non_unit_direction_or_a_nan_normal() {
    assert_case("walk-start-not-unit", &[DOMAIN, NAN]);
}

#[test]
fn walk_starting_with_a_bad_weight() {
    assert_case("walk-start-bad-weight", &[NAN, DOMAIN, DOMAIN]);
}

#[test]
fn built_in_surfaces_with_bad_parameters() {
    assert_case("walk-bad-builtin-surfaces", &[DOMAIN, NAN, DOMAIN, DOMAIN]);
}

#[test]
fn eye_walk_with_a_bad_handoff() {
    assert_case("walk-bad-handoff", &[DOMAIN, NULL, SIZE]);
}

#[test]
fn probe_handoff_without_segment_hits_or_irradiance() {
    assert_case("walk-probe-without-segment-hits", &[NULL, NULL]);
}

#[test]
fn hit_list_through_null_pointers() {
    assert_case("hit-list-null", &[NULL, NULL, "len 0 dropped 0"]);
}

#[test]
fn probe_handoff_through_c_segments_and_the_kernels_own() {
    let figures = assert_walks("probe-good", false);
    assert_eq!(figures.len(), 2);
    assert_eq!(figures[0], figures[1]);
}

#[test]
fn eye_table_of_abi_1_0_is_accepted() {
    let figures = assert_walks("eye-table-of-abi-1-0", false);
    assert_eq!(figures.len(), 2);
    assert_eq!(figures[0], figures[1]);
}

#[test]
fn segment_hits_pushing_garbage() {
    // NaN distance, beyond the segment, non-unit normal, infinite point, negative distance.
    for kind in 1..=5 {
        assert_walks(&format!("callback-segment-hits-{kind}"), true);
    }
}

#[test]
fn eye_walk_without_its_callback_table() {
    assert_case("walk-eye-null-callbacks", &[NULL]);
}

#[test]
fn intersect_returning_a_nan_distance() {
    assert_walks("callback-nan-distance", true);
}

#[test]
fn intersect_returning_a_negative_distance() {
    assert_walks("callback-negative-distance", true);
}

#[test]
fn intersect_returning_an_infinite_distance() {
    assert_walks("callback-infinite-distance", true);
}

#[test]
fn intersect_returning_a_hit_beyond_the_segment() {
    assert_walks("callback-distance-beyond-segment", true);
}

#[test]
fn intersect_returning_a_nan_normal() {
    assert_walks("callback-nan-normal", true);
}

#[test]
fn intersect_returning_a_non_unit_normal() {
    assert_walks("callback-non-unit-normal", true);
}

#[test]
fn intersect_returning_an_infinite_point() {
    assert_walks("callback-infinite-point", true);
}

#[test]
fn intersect_returning_an_unknown_code() {
    assert_walks("callback-bad-return-code", true);
}

#[test]
fn intersect_leaving_its_hit_unwritten() {
    assert_walks("callback-unwritten-hit", true);
}

#[test]
fn a_surface_that_answers_nan_to_everything_ends_at_the_event_bound() {
    // No exit is possible and σa = 0: each walk is truncated at max_events = 100 000,
    // with one replaced answer per flight.
    for (faults, outcome, events) in assert_walks("callback-always-nan-is-bounded", true) {
        assert_eq!(outcome, 5, "truncated");
        assert_eq!(events, 200_000);
        assert_eq!(faults, 200_000);
    }
}

#[test]
fn ball_is_free_returning_an_unknown_code() {
    // Never free: the hybrid never switches.
    for (_, outcome, _) in assert_walks("callback-ball-bad-return-code", true) {
        assert_ne!(outcome, 4);
    }
}

#[test]
fn closest_point_returning_nan() {
    assert_walks("callback-closest-point-nan", true);
}

#[test]
fn light_sample_with_a_nan_value() {
    assert_walks("callback-light-nan", true);
}

#[test]
fn light_sample_with_a_non_unit_direction() {
    assert_walks("callback-light-not-unit", true);
}

#[test]
fn irradiance_returning_infinity() {
    assert_walks("callback-irradiance-infinite", true);
}

#[test]
fn well_behaved_callbacks_count_no_fault() {
    assert_walks("good-callbacks", false);
}
