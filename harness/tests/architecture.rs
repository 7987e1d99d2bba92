//! The harness's floors (docs/architecture.md), read from its sources: every `use` and
//! every inline `crate::…` or `super::…` path of every file under `harness/src/` is
//! resolved to the file it names, and
//!
//! * no file imports a room on a higher floor (data flows `cli` → `experiment`, `shard` →
//!   `scene` → `render` → `mesh` → the foundation);
//! * no files import each other, directly or round a circle (a `mod.rs` that declares or
//!   re-exports its children does not count as importing them);
//! * no source file is much over 800 lines, and `cli/` stays under 2,000 lines.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The floor of each top-level room; a room may use rooms on lower floors and itself.
fn floor(room: &str) -> Option<u32> {
    Some(match room {
        "main" => 6,
        "cli" => 5,
        "experiment" | "shard" => 4,
        "scene" => 3,
        "render" => 2,
        "mesh" => 1,
        "method" | "parallel" | "ledger" | "output" | "stats" => 0,
        _ => return None,
    })
}

/// Imports between rooms of one floor that the picture allows: a shard kind reads its
/// experiment's tally, and the ledger merges like every chunk tally.
const SIDEWAYS: [(&str, &str); 2] = [("shard", "experiment"), ("ledger", "parallel")];

struct Source {
    /// The module path: `["experiment", "slab"]` for `experiment/slab/mod.rs`.
    module: Vec<String>,
    is_mod_rs: bool,
    text: String,
}

fn sources() -> Vec<Source> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().and_then(|e| e.to_str()) != Some("rs") {
                continue;
            }
            let rel: PathBuf = path.strip_prefix(&root).unwrap().to_path_buf();
            let mut module: Vec<String> = rel
                .components()
                .map(|c| {
                    c.as_os_str()
                        .to_string_lossy()
                        .trim_end_matches(".rs")
                        .to_string()
                })
                .collect();
            let last = module.last().cloned().unwrap_or_default();
            let is_mod_rs = last == "mod";
            if is_mod_rs || last == "lib" {
                module.pop();
            }
            out.push(Source {
                module,
                is_mod_rs,
                text: std::fs::read_to_string(&path).unwrap(),
            });
        }
    }
    out
}

/// The code of `text` without comments (line comments and doc comments).
fn code(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Expands a use tree (`a::{b, c::{d, e}}`) into its paths.
fn expand(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    match tree.find('{') {
        None => vec![tree.split(" as ").next().unwrap_or("").trim().to_string()],
        Some(open) => {
            let prefix = &tree[..open];
            let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
            let mut parts = Vec::new();
            let (mut depth, mut start) = (0, 0);
            for (i, ch) in inner.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        parts.push(&inner[start..i]);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            parts.push(&inner[start..]);
            parts
                .into_iter()
                .filter(|p| !p.trim().is_empty())
                .flat_map(|p| expand(p).into_iter().map(move |s| format!("{prefix}{s}")))
                .collect()
        }
    }
}

/// The paths a file names: its `use` trees (and whether each is a `pub use` of a
/// `mod.rs`), and its inline `crate::` and `super::` paths.
fn named_paths(source: &Source) -> Vec<(String, bool)> {
    let code = code(&source.text);
    let mut out = Vec::new();
    let mut rest = code.as_str();
    while let Some(i) = rest.find("use ") {
        let before = rest[..i].chars().last();
        let is_word_start = before.is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
        let end = rest[i..].find(';').map_or(rest.len(), |e| i + e);
        if is_word_start {
            let reexport = rest[..i].trim_end().ends_with("pub");
            for path in expand(&rest[i + 4..end]) {
                out.push((path.replace(char::is_whitespace, ""), reexport));
            }
        }
        rest = &rest[end.min(rest.len())..];
        if rest.is_empty() {
            break;
        }
        rest = &rest[1.min(rest.len())..];
    }
    for start in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(i) = code[from..].find(start) {
            let at = from + i;
            let before = code[..at].chars().last();
            let path: String = code[at..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            if before.is_none_or(|c| !(c.is_alphanumeric() || c == '_')) {
                out.push((path.clone(), false));
            }
            from = at + path.len().max(1);
        }
    }
    out
}

/// The module a path names, resolved against `module` and cut to the longest module that
/// is a file; `None` for paths outside the crate.
fn resolve(
    module: &[String],
    is_mod_rs: bool,
    path: &str,
    files: &BTreeSet<Vec<String>>,
) -> Option<Vec<String>> {
    let mut parts: Vec<&str> = path.split("::").filter(|p| !p.is_empty()).collect();
    let mut base: Vec<String> = match parts.first() {
        Some(&"crate") => {
            parts.remove(0);
            Vec::new()
        }
        Some(&"super") | Some(&"self") => {
            // `super` of a file module is its parent; of a mod.rs, the mod's parent.
            let mut base = module.to_vec();
            if parts[0] == "super" {
                base.pop();
                if !is_mod_rs {
                    // A file module's own module is itself; super is its directory.
                }
            }
            parts.remove(0);
            while parts.first() == Some(&"super") {
                base.pop();
                parts.remove(0);
            }
            base
        }
        _ => return None,
    };
    let mut best = base.clone();
    for p in parts {
        base.push(p.to_string());
        if files.contains(&base) {
            best = base.clone();
        }
    }
    Some(best)
}

#[test]
fn no_file_imports_upward_or_round_a_circle() {
    let sources = sources();
    let files: BTreeSet<Vec<String>> = sources.iter().map(|s| s.module.clone()).collect();
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    let mut upward = Vec::new();
    for s in &sources {
        let room = s.module.first().map_or("main", String::as_str);
        for (path, reexport) in named_paths(s) {
            let Some(target) = resolve(&s.module, s.is_mod_rs, &path, &files) else {
                continue;
            };
            if target == s.module || target.is_empty() {
                continue;
            }
            let to_room = target[0].as_str();
            if let (Some(a), Some(b)) = (floor(room), floor(to_room)) {
                let sideways = SIDEWAYS.contains(&(room, to_room));
                if room != to_room && b >= a && !sideways {
                    upward.push(format!("{}: {path}", s.module.join("::")));
                }
            }
            // A mod.rs declaring or re-exporting its own children is not an import.
            let child = target.starts_with(&s.module) && s.is_mod_rs;
            if !(child && reexport) {
                edges.entry(s.module.clone()).or_default().insert(target);
            }
        }
    }
    assert!(upward.is_empty(), "imports of a higher floor: {upward:#?}");

    // Circles: depth-first search over the file graph.
    fn visit(
        node: &Vec<String>,
        edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
        circles: &mut Vec<String>,
    ) {
        state.insert(node.clone(), 1);
        stack.push(node.clone());
        for next in edges.get(node).into_iter().flatten() {
            // A child's import of its parent mod.rs (for a shared item) is fine when the
            // parent only re-exports; the parent → child edges were dropped above.
            match state.get(next).copied().unwrap_or(0) {
                0 => visit(next, edges, state, stack, circles),
                1 => {
                    let from = stack.iter().position(|n| n == next).unwrap_or(0);
                    let names: Vec<String> = stack[from..].iter().map(|n| n.join("::")).collect();
                    circles.push(format!("{} -> {}", names.join(" -> "), next.join("::")));
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(node.clone(), 2);
    }
    let mut state = BTreeMap::new();
    let mut circles = Vec::new();
    for node in edges.keys() {
        if state.get(node).copied().unwrap_or(0) == 0 {
            visit(node, &edges, &mut state, &mut Vec::new(), &mut circles);
        }
    }
    assert!(circles.is_empty(), "import circles: {circles:#?}");
}

#[test]
fn the_command_line_is_thin_and_no_file_is_huge() {
    let sources = sources();
    let lines = |s: &Source| s.text.lines().count();
    let cli: usize = sources
        .iter()
        .filter(|s| s.module.first().is_some_and(|m| m == "cli"))
        .map(lines)
        .sum();
    assert!(cli <= 2000, "cli/ holds {cli} lines");
    let huge: Vec<String> = sources
        .iter()
        .filter(|s| lines(s) > 850)
        .map(|s| format!("{} ({} lines)", s.module.join("::"), lines(s)))
        .collect();
    assert!(huge.is_empty(), "files over 850 lines: {huge:?}");
}

#[test]
fn one_method_and_one_placement_type() {
    let sources = sources();
    let mut methods = Vec::new();
    for s in &sources {
        for line in code(&s.text).lines() {
            let l = line.trim_start();
            if (l.starts_with("pub enum ") || l.starts_with("enum "))
                && (l.contains("Method") || l.contains("Placement"))
            {
                methods.push(format!("{}: {l}", s.module.join("::")));
            }
        }
    }
    assert_eq!(methods.len(), 1, "method and placement enums: {methods:?}");
    assert!(methods[0].starts_with("method:"), "{methods:?}");
}
