//! The mesh-file bodies `mesh_obj`, `mesh_ply` and `mesh_off`: the input is the bytes of a
//! file, read by [`Mesh::parse`], the code that [`Mesh::read`] (so the CLI) runs on a
//! file's bytes.
//!
//! Each body asserts:
//! * the parse returns a mesh or a typed [`MeshError`] whose message is one non-empty line
//!   naming the input, within [`PARSE_BUDGET`];
//! * a parsed mesh has every triangle index in range;
//! * [`Mesh::validate`] returns its facts or a typed error, within [`VALIDATE_BUDGET`], and
//!   a valid mesh has finite, positive area and a non-zero finite volume;
//! * on a valid mesh of at most [`MAX_BVH_TRIANGLES`] triangles, oriented outward, the BVH
//!   is built within [`BVH_BUDGET`](crate::bvh::BVH_BUDGET) and its queries agree with
//!   brute force ([`check_queries`]: fixed rays and points about the mesh's bounds and
//!   pseudo-random ones seeded by the input).

use sss_harness::mesh::{Format, Mesh, MeshError};

use crate::bvh::{check_queries, queries_for, MAX_BVH_TRIANGLES};
use crate::Budget;

/// The heap one parse may hold at its peak, for an input of `len` bytes. The per-byte part
/// covers the densest inputs: a face of two bytes an index (`f 1 1 1 …`) gives a triangle
/// (12 bytes) for every two bytes, in the parser's lists and in the mesh, with the doubling
/// of a growing `Vec`. The fixed part covers the PLY reader's preallocation of a list (at
/// most 65,536 entries of up to 8 bytes, whatever count the file claims). Measured on the
/// seeds, crafted dense inputs and 6,300 fuzz corpus files: at most 526 kB for inputs
/// under 2 KiB (a PLY list of `double`s claiming 2³² − 1 entries) and 25 bytes per input
/// byte above that (an OBJ fan); the bound allows about twice that.
pub const PARSE_BUDGET: Budget = Budget {
    fixed: 1 << 20,
    per_byte: 64,
};

/// The heap [`Mesh::validate`] may hold at its peak, per element (`len` = vertices +
/// triangles): three edge uses per triangle and their groups. Measured: at most 82 bytes
/// per element, and 784 bytes for meshes of fewer than 16 elements; the bound allows about
/// twice that.
pub const VALIDATE_BUDGET: Budget = Budget {
    fixed: 4 << 10,
    per_byte: 160,
};

fn check(data: &[u8], format: Format, name: &str) {
    let parsed = PARSE_BUDGET.check("Mesh::parse", data.len(), || {
        Mesh::parse(data, format, name)
    });
    let mut mesh = match parsed {
        Ok(mesh) => mesh,
        Err(e) => {
            check_error(&e, name);
            return;
        }
    };
    let n = mesh.positions.len();
    for (i, t) in mesh.triangles.iter().enumerate() {
        assert!(
            t.iter().all(|&v| (v as usize) < n),
            "{name}: triangle {i} {t:?} is out of range of {n} vertices"
        );
    }
    let elements = mesh.positions.len() + mesh.triangles.len();
    let validation = VALIDATE_BUDGET.check("Mesh::validate", elements, || mesh.validate(name));
    let validation = match validation {
        Ok(v) => v,
        Err(e) => {
            check_error(&e, name);
            return;
        }
    };
    assert!(
        validation.surface_area.is_finite() && validation.surface_area > 0.0,
        "{name}: valid mesh with area {}",
        validation.surface_area
    );
    assert!(
        validation.signed_volume.is_finite() && validation.signed_volume != 0.0,
        "{name}: valid mesh with volume {}",
        validation.signed_volume
    );
    if mesh.triangles.len() > MAX_BVH_TRIANGLES {
        return;
    }
    mesh.orient_outward();
    let seed = data.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    let (rays, points) = queries_for(&mesh, seed, 8);
    check_queries(&mesh, &rays, &points);
}

/// A typed error's message is one line that names the input.
fn check_error(e: &MeshError, name: &str) {
    let message = e.to_string();
    assert!(
        !message.is_empty() && !message.contains('\n'),
        "{name}: error message is not one line: {message:?}"
    );
    assert!(
        message.contains(name) && e.file() == name,
        "{name}: error message does not name the input: {message:?}"
    );
}

/// The `mesh_obj` body: the input as an OBJ file (see the module docs).
pub fn obj(data: &[u8]) {
    check(data, Format::Obj, "fuzz.obj");
}

/// The `mesh_ply` body: the input as a PLY file, ASCII or binary of either byte order
/// (the header says which; the seeds have all three), see the module docs.
pub fn ply(data: &[u8]) {
    check(data, Format::Ply, "fuzz.ply");
}

/// The `mesh_off` body: the input as an OFF file (see the module docs).
pub fn off(data: &[u8]) {
    check(data, Format::Off, "fuzz.off");
}

/// Writers of the seed files: a mesh in each format the bodies read.
pub mod write {
    use std::fmt::Write as _;

    use sss_harness::mesh::Mesh;

    /// OBJ text (1-based indices), with a comment and a group line.
    #[must_use]
    pub fn obj(mesh: &Mesh) -> Vec<u8> {
        let mut s = String::from("# seed\no seed\n");
        for p in &mesh.positions {
            let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
        }
        for t in &mesh.triangles {
            let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        s.into_bytes()
    }

    /// OFF text.
    #[must_use]
    pub fn off(mesh: &Mesh) -> Vec<u8> {
        let mut s = format!("OFF\n{} {} 0\n", mesh.positions.len(), mesh.triangles.len());
        for p in &mesh.positions {
            let _ = writeln!(s, "{} {} {}", p.x, p.y, p.z);
        }
        for t in &mesh.triangles {
            let _ = writeln!(s, "3 {} {} {}", t[0], t[1], t[2]);
        }
        s.into_bytes()
    }

    /// The PLY encodings.
    #[derive(Clone, Copy, Debug)]
    pub enum Ply {
        /// `format ascii 1.0`.
        Ascii,
        /// `format binary_little_endian 1.0`.
        LittleEndian,
        /// `format binary_big_endian 1.0`.
        BigEndian,
    }

    /// PLY with float coordinates and a `uchar`-counted `int` index list.
    #[must_use]
    pub fn ply(mesh: &Mesh, encoding: Ply) -> Vec<u8> {
        let format = match encoding {
            Ply::Ascii => "ascii",
            Ply::LittleEndian => "binary_little_endian",
            Ply::BigEndian => "binary_big_endian",
        };
        let mut out = format!(
            "ply\nformat {format} 1.0\ncomment seed\nelement vertex {}\nproperty float x\n\
             property float y\nproperty float z\nelement face {}\n\
             property list uchar int vertex_indices\nend_header\n",
            mesh.positions.len(),
            mesh.triangles.len()
        )
        .into_bytes();
        let f32_bytes = |x: f32| match encoding {
            Ply::BigEndian => x.to_be_bytes(),
            _ => x.to_le_bytes(),
        };
        let i32_bytes = |x: i32| match encoding {
            Ply::BigEndian => x.to_be_bytes(),
            _ => x.to_le_bytes(),
        };
        for p in &mesh.positions {
            match encoding {
                Ply::Ascii => out.extend(format!("{} {} {}\n", p.x, p.y, p.z).bytes()),
                _ => {
                    for x in p.to_array() {
                        out.extend(f32_bytes(x));
                    }
                }
            }
        }
        for t in &mesh.triangles {
            match encoding {
                Ply::Ascii => out.extend(format!("3 {} {} {}\n", t[0], t[1], t[2]).bytes()),
                _ => {
                    out.push(3);
                    for &v in t {
                        out.extend(i32_bytes(v as i32));
                    }
                }
            }
        }
        out
    }
}
