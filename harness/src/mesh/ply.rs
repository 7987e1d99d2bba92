//! PLY (ASCII and binary, either byte order) through `ply-rs-bw`: the `vertex` element's
//! `x`, `y`, `z` (any numeric type) and the `face` element's `vertex_indices` (or
//! `vertex_index`) list of any integer type; other elements and properties are skipped.
//! Polygons with more than three vertices are fan-triangulated.

use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{Property, PropertyAccess};
use sss_kernel::Vec3;

use super::{Mesh, MeshError};

/// One vertex: its coordinates, and whether each was given.
struct PlyVertex {
    xyz: [f64; 3],
    given: [bool; 3],
}

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        Self {
            xyz: [0.0; 3],
            given: [false; 3],
        }
    }
    fn set_property(&mut self, name: &str, property: Property) {
        let k = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return,
        };
        let value = match property {
            Property::Float(v) => f64::from(v),
            Property::Double(v) => v,
            Property::Char(v) => f64::from(v),
            Property::UChar(v) => f64::from(v),
            Property::Short(v) => f64::from(v),
            Property::UShort(v) => f64::from(v),
            Property::Int(v) => f64::from(v),
            Property::UInt(v) => f64::from(v),
            _ => return,
        };
        self.xyz[k] = value;
        self.given[k] = true;
    }
}

/// One face: its vertex indices (`None` if the list was absent or not of integers).
struct PlyFace {
    indices: Option<Vec<i64>>,
}

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        Self { indices: None }
    }
    fn set_property(&mut self, name: &str, property: Property) {
        if name != "vertex_indices" && name != "vertex_index" {
            return;
        }
        fn widen<T: Into<i64> + Copy>(v: &[T]) -> Vec<i64> {
            v.iter().map(|&x| x.into()).collect()
        }
        self.indices = match property {
            Property::ListChar(v) => Some(widen(&v)),
            Property::ListUChar(v) => Some(widen(&v)),
            Property::ListShort(v) => Some(widen(&v)),
            Property::ListUShort(v) => Some(widen(&v)),
            Property::ListInt(v) => Some(widen(&v)),
            Property::ListUInt(v) => Some(widen(&v)),
            _ => None,
        };
    }
}

/// Any other element: read and dropped.
struct Skipped;

impl PropertyAccess for Skipped {
    fn new() -> Self {
        Self
    }
}

fn one_line(e: &std::io::Error) -> String {
    e.to_string()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

pub(super) fn parse(bytes: &[u8], file: &str) -> Result<Mesh, MeshError> {
    let parse = |message: String| MeshError::Parse {
        file: file.to_string(),
        line: None,
        message,
    };
    let mut reader = bytes;
    let vertex_parser = Parser::<PlyVertex>::new();
    let face_parser = Parser::<PlyFace>::new();
    let skip_parser = Parser::<Skipped>::new();
    let header = vertex_parser
        .read_header(&mut reader)
        .map_err(|e| parse(format!("not a valid PLY header: {}", one_line(&e))))?;
    // The counts are claims: every element with a property takes at least one byte (a
    // binary value, or an ASCII number), so more elements than bytes cannot be there, and
    // reading them would only reserve memory or spin over empty elements.
    let payload = reader.len();
    let mut claimed = 0_usize;
    for (name, element) in &header.elements {
        claimed = claimed.saturating_add(element.count);
        if claimed > payload {
            return Err(parse(format!(
                "the header declares {} {name} elements (and {} before them), but only \
                 {payload} bytes follow it: expected at most one element per byte",
                element.count,
                claimed - element.count
            )));
        }
    }

    let mut vertices: Option<Vec<PlyVertex>> = None;
    let mut faces: Option<Vec<PlyFace>> = None;
    for (name, element) in &header.elements {
        let what = |e: std::io::Error| {
            parse(format!(
                "cannot read the {} {name} elements: {}",
                element.count,
                one_line(&e)
            ))
        };
        match name.as_str() {
            "vertex" => {
                vertices = Some(
                    vertex_parser
                        .read_payload_for_element(&mut reader, element, &header)
                        .map_err(what)?,
                );
            }
            "face" => {
                faces = Some(
                    face_parser
                        .read_payload_for_element(&mut reader, element, &header)
                        .map_err(what)?,
                );
            }
            _ => {
                skip_parser
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(what)?;
            }
        }
    }
    let vertices =
        vertices.ok_or_else(|| parse("no 'vertex' element: expected one".to_string()))?;
    let faces = faces.ok_or_else(|| parse("no 'face' element: expected one".to_string()))?;

    let mut positions = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        if let Some(k) = v.given.iter().position(|g| !g) {
            return Err(parse(format!(
                "vertex {i} has no numeric '{}' property: expected x, y and z",
                ['x', 'y', 'z'][k]
            )));
        }
        // f64 → f32 rounds; a value beyond f32's range becomes ±∞ and fails validation.
        positions.push(Vec3::new(v.xyz[0] as f32, v.xyz[1] as f32, v.xyz[2] as f32));
    }
    let n = positions.len();
    let mut triangles = Vec::with_capacity(faces.len());
    for (face, f) in faces.iter().enumerate() {
        let Some(indices) = &f.indices else {
            return Err(parse(format!(
                "face {face} has no integer 'vertex_indices' list: expected one"
            )));
        };
        if indices.len() < 3 {
            return Err(MeshError::TooFewVertices {
                file: file.to_string(),
                face,
                line: None,
                count: indices.len(),
            });
        }
        if let Some(&bad) = indices.iter().find(|&&i| i < 0 || i as u64 >= n as u64) {
            return Err(MeshError::IndexOutOfRange {
                file: file.to_string(),
                element: "face",
                index: face,
                line: None,
                vertex: bad,
                vertices: n,
            });
        }
        for k in 1..indices.len() - 1 {
            triangles.push([indices[0] as u32, indices[k] as u32, indices[k + 1] as u32]);
        }
    }
    Ok(Mesh {
        positions,
        triangles,
    })
}
