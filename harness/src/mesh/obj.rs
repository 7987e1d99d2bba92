//! OBJ through `tobj`: positions and faces only (normals, texture coordinates, materials,
//! points and lines are ignored), polygons fan-triangulated by tobj.
//!
//! tobj splits a file into one model per object or group and re-indexes each model's
//! vertices, so a closed surface written as several groups comes back with its vertices
//! duplicated along the seams; with more than one model we therefore weld vertices with
//! bit-identical positions back together. tobj's errors carry no line number, so on an error
//! we scan the file once more to point at the offending line.

use std::collections::HashMap;

use sss_kernel::Vec3;

use super::{Mesh, MeshError};

pub(super) fn parse(bytes: &[u8], file: &str) -> Result<Mesh, MeshError> {
    // Positions and their own indices only (single_index would split vertices by normal).
    let options = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..tobj::LoadOptions::default()
    };
    // Materials are ignored, so `mtllib` files are never opened.
    let no_materials = |_: &std::path::Path| Err(tobj::LoadError::OpenFileFailed);
    let (models, _materials) = match tobj::load_obj_buf(&mut &*bytes, &options, no_materials) {
        Ok(loaded) => loaded,
        Err(e) => return Err(locate(bytes, file, &e)),
    };
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let base = positions.len() as u32;
        positions.extend(
            m.positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        triangles.extend(
            m.indices
                .chunks_exact(3)
                .map(|t| [base + t[0], base + t[1], base + t[2]]),
        );
    }
    let mut mesh = Mesh {
        positions,
        triangles,
    };
    if models.len() > 1 {
        weld_identical(&mut mesh);
    }
    Ok(mesh)
}

/// Merges vertices whose positions are bit-identical (keeping the first), re-indexing the
/// triangles.
fn weld_identical(mesh: &mut Mesh) {
    let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity(mesh.positions.len());
    let mut remap = Vec::with_capacity(mesh.positions.len());
    let mut kept = Vec::with_capacity(mesh.positions.len());
    for p in &mesh.positions {
        let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let next = kept.len() as u32;
        let index = *first.entry(key).or_insert(next);
        if index == next {
            kept.push(*p);
        }
        remap.push(index);
    }
    for t in &mut mesh.triangles {
        for v in t.iter_mut() {
            *v = remap[*v as usize];
        }
    }
    mesh.positions = kept;
}

/// Turns a tobj error into ours, finding the line it is about where we can.
fn locate(bytes: &[u8], file: &str, error: &tobj::LoadError) -> MeshError {
    use tobj::LoadError as E;
    let parse = |line: Option<usize>, message: String| MeshError::Parse {
        file: file.to_string(),
        line,
        message,
    };
    if matches!(error, E::ReadError) {
        // tobj reads lines: the only read error of an in-memory file is invalid UTF-8.
        let message = match std::str::from_utf8(bytes) {
            Err(e) => format!("the file is not UTF-8 text ({e}): expected an OBJ text file"),
            Ok(_) => format!("not a valid OBJ file (tobj: {error})"),
        };
        let line = std::str::from_utf8(bytes).err().map(|e| {
            1 + bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
        });
        return parse(line, message);
    }
    let text = String::from_utf8_lossy(bytes);
    let mut vertices = 0_i64;
    let mut faces = 0_usize;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut tokens = line.split_whitespace();
        let Some(keyword) = tokens.next() else {
            continue;
        };
        let rest: Vec<&str> = tokens.collect();
        let number = Some(i + 1);
        match keyword {
            "v" => {
                if matches!(error, E::PositionParseError) {
                    let bad = rest.iter().take(3).find(|t| t.parse::<f32>().is_err());
                    if rest.len() < 3 || bad.is_some() {
                        let found = bad.map_or_else(
                            || format!("{} numbers", rest.len()),
                            |t| format!("{t:?}"),
                        );
                        return parse(
                            number,
                            format!(
                                "vertex {vertices}: found {found}: expected 'v x y z' with \
                                 numbers"
                            ),
                        );
                    }
                }
                vertices += 1;
            }
            "f" => {
                for token in &rest {
                    let index = token.split('/').next().unwrap_or("");
                    let Ok(k) = index.parse::<i64>() else {
                        if matches!(error, E::FaceParseError) {
                            return parse(
                                number,
                                format!(
                                    "face {faces}: vertex reference {token:?} is not an \
                                     integer index"
                                ),
                            );
                        }
                        continue;
                    };
                    // OBJ indices are 1-based; negative ones count back from the last vertex.
                    let zero_based = if k < 0 { vertices + k } else { k - 1 };
                    if matches!(error, E::FaceVertexOutOfBounds)
                        && !(0..vertices).contains(&zero_based)
                    {
                        return MeshError::IndexOutOfRange {
                            file: file.to_string(),
                            element: "face",
                            index: faces,
                            line: number,
                            vertex: zero_based,
                            vertices: vertices as usize,
                        };
                    }
                }
                if matches!(error, E::FaceParseError | E::InvalidPolygon) && rest.len() < 3 {
                    return MeshError::TooFewVertices {
                        file: file.to_string(),
                        face: faces,
                        line: number,
                        count: rest.len(),
                    };
                }
                faces += 1;
            }
            _ => {}
        }
    }
    parse(None, format!("not a valid OBJ file (tobj: {error})"))
}
