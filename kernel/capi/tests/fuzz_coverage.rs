//! Every function of `include/sss.h` is called by a fuzz body of `src/fuzz_bodies/`
//! (feature `fuzz-bodies`, the targets `fuzz/fuzz_targets/capi_*.rs`): a new entry point
//! without one fails here. Reads the sources, so it runs without the feature.

use std::path::Path;

/// Every function the header declares, by name: `sss_…(` not preceded by an identifier
/// character.
fn header_functions(header: &str) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for (i, _) in header.match_indices("sss_") {
        let rest = &header[i..];
        let end = rest
            .find(|c: char| !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'))
            .unwrap_or(rest.len());
        let preceded = i > 0 && {
            let c = header.as_bytes()[i - 1];
            c.is_ascii_alphanumeric() || c == b'_'
        };
        if !preceded && rest[end..].starts_with('(') {
            let name = rest[..end].to_owned();
            if !names.contains(&name) {
                names.push(name);
            }
        }
    }
    names
}

/// The functions behind the `golden` feature run the golden workload of method §8
/// (seconds per call); `cargo test -p sss-spec-tests golden` and the firmware example
/// check them.
fn exempt(name: &str) -> bool {
    name.starts_with("sss_golden_")
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The text of every body source.
fn body_sources() -> String {
    let dir = root().join("src/fuzz_bodies");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .collect();
    files.sort();
    assert!(files.len() >= 2, "no body sources in {}", dir.display());
    files
        .iter()
        .map(|f| std::fs::read_to_string(f).expect("readable"))
        .collect()
}

#[test]
fn the_header_parser_finds_the_entry_points() {
    let header = std::fs::read_to_string(root().join("include/sss.h")).expect("sss.h");
    let names = header_functions(&header);
    for name in [
        "sss_abi_version",
        "sss_medium_new",
        "sss_eye_walk",
        "sss_mix64",
    ] {
        assert!(
            names.iter().any(|n| n == name),
            "{name} not found: {names:?}"
        );
    }
    assert!(!names.iter().any(|n| n == "sss_kernel"), "{names:?}");
    assert!(names.len() >= 40, "{names:?}");
}

#[test]
fn every_entry_point_of_the_header_is_called_by_a_fuzz_body() {
    let header = std::fs::read_to_string(root().join("include/sss.h")).expect("sss.h");
    let sources = body_sources();
    let missing: Vec<String> = header_functions(&header)
        .into_iter()
        .filter(|name| !exempt(name) && !sources.contains(&format!("{name}(")))
        .collect();
    assert!(
        missing.is_empty(),
        "entry points that no fuzz body calls: {missing:?}"
    );
}

#[test]
fn every_body_has_a_fuzz_target() {
    let mod_rs = std::fs::read_to_string(root().join("src/fuzz_bodies/mod.rs")).expect("mod.rs");
    let fuzz = root().join("../../fuzz");
    let manifest = std::fs::read_to_string(fuzz.join("Cargo.toml")).expect("fuzz/Cargo.toml");
    for name in [
        "capi_medium",
        "capi_dipole",
        "capi_stream",
        "capi_misc",
        "capi_walk",
        "capi_eye",
    ] {
        assert!(
            mod_rs.contains(&format!("(\"{name}\", ")),
            "{name} not in BODIES"
        );
        assert!(
            manifest.contains(&format!("name = \"{name}\"")),
            "no [[bin]] {name}"
        );
        let target = std::fs::read_to_string(fuzz.join(format!("fuzz_targets/{name}.rs")))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(target.contains(&format!("body(\"{name}\")")), "{name}");
    }
}
