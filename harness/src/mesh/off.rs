//! A small OFF (Object File Format, Geomview) reader, ASCII only.
//!
//! Accepted: `#` comments anywhere (to the end of the line), blank lines, the header keyword
//! `OFF` with the optional prefixes `ST` (texture coordinates), `C` (colours) and `N`
//! (normals) in any combination (`COFF`, `NOFF`, `STCNOFF`, ...), the counts on the header
//! line or the next one (vertex count, face count, and an edge count that is ignored), then
//! one vertex a line (the first three numbers are x y z; anything after them, colours,
//! normals, texture coordinates, is ignored) and one face a line (`n i₁ … iₙ`, 0-based,
//! anything after the n indices, such as a colour, is ignored). Faces with more than three
//! vertices are fan-triangulated (i₁ iₖ iₖ₊₁). Rejected with a clear error: binary OFF,
//! 4-dimensional (`4OFF`) and n-dimensional (`nOFF`) files, faces of fewer than 3 vertices,
//! indices out of range, missing or malformed numbers.

use sss_kernel::Vec3;

use super::{Mesh, MeshError};

/// Parses OFF from bytes, which must be UTF-8 text.
pub(super) fn parse_bytes(bytes: &[u8], file: &str) -> Result<Mesh, MeshError> {
    let text = std::str::from_utf8(bytes).map_err(|e| MeshError::Parse {
        file: file.to_string(),
        line: Some(
            1 + bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count(),
        ),
        message: format!("the file is not UTF-8 text ({e}): expected an ASCII OFF file"),
    })?;
    parse(text, file)
}

/// Lines with their 1-based numbers, comments stripped, blank lines skipped.
struct Lines<'a> {
    inner: std::iter::Enumerate<std::str::Lines<'a>>,
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a str);
    fn next(&mut self) -> Option<Self::Item> {
        for (i, line) in self.inner.by_ref() {
            let line = line.split('#').next().unwrap_or("").trim();
            if !line.is_empty() {
                return Some((i + 1, line));
            }
        }
        None
    }
}

pub(super) fn parse(text: &str, file: &str) -> Result<Mesh, MeshError> {
    let err = |line: Option<usize>, message: String| MeshError::Parse {
        file: file.to_string(),
        line,
        message,
    };
    let mut lines = Lines {
        inner: text.lines().enumerate(),
    };
    let Some((header_line, header)) = lines.next() else {
        return Err(err(
            None,
            "the file is empty: expected an OFF header".to_string(),
        ));
    };
    let mut tokens = header.split_whitespace();
    let keyword = tokens.next().unwrap_or("");
    check_keyword(keyword).map_err(|m| err(Some(header_line), m))?;
    let mut rest: Vec<&str> = tokens.collect();
    if rest.first() == Some(&"BINARY") {
        return Err(err(
            Some(header_line),
            "binary OFF is not supported: expected ASCII OFF".to_string(),
        ));
    }
    let mut counts_line = header_line;
    if rest.is_empty() {
        let Some((l, counts)) = lines.next() else {
            return Err(err(
                None,
                "the file ends after the header: expected the vertex and face counts".to_string(),
            ));
        };
        counts_line = l;
        rest = counts.split_whitespace().collect();
    }
    let count = |k: usize, what: &str| -> Result<usize, MeshError> {
        let token = rest.get(k).ok_or_else(|| {
            err(
                Some(counts_line),
                format!("missing the {what} count: expected 'vertices faces edges'"),
            )
        })?;
        token.parse::<usize>().map_err(|_| {
            err(
                Some(counts_line),
                format!("{what} count {token:?} is not a non-negative integer"),
            )
        })
    };
    let n_vertices = count(0, "vertex")?;
    let n_faces = count(1, "face")?;

    // The counts are claims: reserve no more than the text can hold (a vertex or a face
    // takes at least two bytes, a number and a line break).
    let room = text.len() / 2;
    let mut positions = Vec::with_capacity(n_vertices.min(room));
    for vertex in 0..n_vertices {
        let Some((l, line)) = lines.next() else {
            return Err(err(
                None,
                format!(
                    "the file ends at vertex {vertex}: expected {n_vertices} vertices and \
                     {n_faces} faces"
                ),
            ));
        };
        let mut xyz = [0.0_f32; 3];
        let mut tokens = line.split_whitespace();
        for (k, axis) in ['x', 'y', 'z'].into_iter().enumerate() {
            let token = tokens.next().ok_or_else(|| {
                err(
                    Some(l),
                    format!("vertex {vertex} has no {axis} coordinate: expected 'x y z'"),
                )
            })?;
            xyz[k] = token.parse::<f32>().map_err(|_| {
                err(
                    Some(l),
                    format!("vertex {vertex}'s {axis} coordinate {token:?} is not a number"),
                )
            })?;
        }
        positions.push(Vec3::from_array(xyz));
    }

    let mut triangles = Vec::with_capacity(n_faces.min(room));
    let mut indices = Vec::new();
    for face in 0..n_faces {
        let Some((l, line)) = lines.next() else {
            return Err(err(
                None,
                format!("the file ends at face {face}: expected {n_faces} faces"),
            ));
        };
        let mut tokens = line.split_whitespace();
        let first = tokens.next().unwrap_or("");
        let n = first.parse::<usize>().map_err(|_| {
            err(
                Some(l),
                format!(
                    "face {face}'s vertex count {first:?} is not a non-negative integer: \
                     expected 'n i1 ... in'"
                ),
            )
        })?;
        if n < 3 {
            return Err(MeshError::TooFewVertices {
                file: file.to_string(),
                face,
                line: Some(l),
                count: n,
            });
        }
        indices.clear();
        for k in 0..n {
            let token = tokens.next().ok_or_else(|| {
                err(
                    Some(l),
                    format!("face {face} lists {k} of its {n} vertex indices"),
                )
            })?;
            let index = token.parse::<i64>().map_err(|_| {
                err(
                    Some(l),
                    format!("face {face}'s vertex index {token:?} is not an integer"),
                )
            })?;
            if index < 0 || index as u64 >= n_vertices as u64 {
                return Err(MeshError::IndexOutOfRange {
                    file: file.to_string(),
                    element: "face",
                    index: face,
                    line: Some(l),
                    vertex: index,
                    vertices: n_vertices,
                });
            }
            indices.push(index as u32);
        }
        for k in 1..n - 1 {
            triangles.push([indices[0], indices[k], indices[k + 1]]);
        }
    }
    if let Some((l, line)) = lines.next() {
        return Err(err(
            Some(l),
            format!(
                "unexpected data after the {n_faces} faces: {:?}",
                line.chars().take(40).collect::<String>()
            ),
        ));
    }
    Ok(Mesh {
        positions,
        triangles,
    })
}

/// `[ST][C][N][4][n]OFF`: the optional prefixes we accept, and those we reject.
fn check_keyword(keyword: &str) -> Result<(), String> {
    let Some(prefix) = keyword.strip_suffix("OFF") else {
        return Err(format!(
            "header {keyword:?} is not an OFF keyword: expected 'OFF' (or COFF, NOFF, STOFF, ...)"
        ));
    };
    let mut rest = prefix.strip_prefix("ST").unwrap_or(prefix);
    rest = rest.strip_prefix('C').unwrap_or(rest);
    rest = rest.strip_prefix('N').unwrap_or(rest);
    match rest {
        "" => Ok(()),
        "4" | "n" => Err(format!(
            "header {keyword:?}: only 3-dimensional OFF is supported (no 4OFF or nOFF)"
        )),
        _ => Err(format!(
            "header {keyword:?} is not an OFF keyword: expected 'OFF' (or COFF, NOFF, STOFF, ...)"
        )),
    }
}
