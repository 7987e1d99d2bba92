//! The built-in mesh: the Stanford bunny as shipped by the npm package `bunny` 1.0.1
//! (public domain), 1,839 vertices and 3,674 triangles, closed and manifold, converted once
//! to `harness/assets/bunny.off` by `harness/scripts/bunny-to-off.py` (see
//! `harness/assets/README.md`); and two generated closed shapes for tests and scenes, the
//! [`icosphere`] and the subdivided [`box_mesh`].

use std::collections::HashMap;

use sss_kernel::Vec3;

use super::{Mesh, MeshError};

/// The asset's name in messages.
pub const BUNNY_NAME: &str = "<built-in bunny>";

const BUNNY_OFF: &str = include_str!("../../assets/bunny.off");

/// The built-in bunny, validated and wound outward.
///
/// # Panics
/// Never, unless the committed asset is broken (a test checks it).
#[must_use]
pub fn bunny() -> Mesh {
    try_bunny().unwrap_or_else(|e| panic!("the built-in bunny is broken: {e}"))
}

/// The built-in bunny, or why its asset is broken.
///
/// # Errors
/// A [`MeshError`] if the committed asset does not parse or validate.
pub fn try_bunny() -> Result<Mesh, MeshError> {
    let mut mesh = Mesh::from_off_str(BUNNY_OFF, BUNNY_NAME)?;
    mesh.validate(BUNNY_NAME)?;
    mesh.orient_outward();
    Ok(mesh)
}

/// An icosphere: the icosahedron with each triangle split `subdivisions` times into four,
/// projected onto the sphere of `radius` about `center` (20·4ⁿ triangles, closed, outward).
#[must_use]
pub fn icosphere(subdivisions: u32, radius: f32, center: Vec3) -> Mesh {
    let t = (1.0 + 5.0_f64.sqrt()) / 2.0;
    let mut positions: Vec<[f64; 3]> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .map(unit)
    .to_vec();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut mid = |a: u32, b: u32, positions: &mut Vec<[f64; 3]>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (p, q) = (positions[a as usize], positions[b as usize]);
                positions.push(unit([p[0] + q[0], p[1] + q[1], p[2] + q[2]]));
                (positions.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for &[a, b, c] in &triangles {
            let ab = mid(a, b, &mut positions);
            let bc = mid(b, c, &mut positions);
            let ca = mid(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    let r = f64::from(radius);
    let c = center;
    Mesh {
        positions: positions
            .iter()
            .map(|p| {
                Vec3::new(
                    (p[0] * r) as f32 + c.x,
                    (p[1] * r) as f32 + c.y,
                    (p[2] * r) as f32 + c.z,
                )
            })
            .collect(),
        triangles,
    }
}

fn unit(p: [f64; 3]) -> [f64; 3] {
    let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    [p[0] / l, p[1] / l, p[2] / l]
}

/// The box `[min, max]` with each face split into an `n × n` grid of quads, two triangles
/// each (12·n² triangles, 6n² + 2 vertices, closed, outward).
///
/// # Panics
/// If `n` is 0.
#[must_use]
pub fn box_mesh(min: Vec3, max: Vec3, n: u32) -> Mesh {
    assert!(n > 0, "box_mesh needs n ≥ 1");
    let lattice = |axis: usize, i: u32| -> f32 {
        // The same formula for every face, so that shared edges weld bit-exactly.
        if i == 0 {
            min[axis]
        } else if i == n {
            max[axis]
        } else {
            min[axis] + (max[axis] - min[axis]) * (i as f32 / n as f32)
        }
    };
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    let mut positions = Vec::new();
    let mut vertex = |ijk: [u32; 3], positions: &mut Vec<Vec3>| {
        *index.entry(ijk).or_insert_with(|| {
            positions.push(Vec3::new(
                lattice(0, ijk[0]),
                lattice(1, ijk[1]),
                lattice(2, ijk[2]),
            ));
            (positions.len() - 1) as u32
        })
    };
    let mut triangles = Vec::new();
    // Each face: the fixed axis, its side, and the two in-plane axes (u, v) ordered so that
    // u × v points out.
    for axis in 0..3 {
        for side in [0, n] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let (u, v) = if side == n { (u, v) } else { (v, u) };
            for i in 0..n {
                for j in 0..n {
                    let at = |di: u32, dj: u32| {
                        let mut ijk = [0; 3];
                        ijk[axis] = side;
                        ijk[u] = i + di;
                        ijk[v] = j + dj;
                        ijk
                    };
                    let q = [at(0, 0), at(1, 0), at(1, 1), at(0, 1)]
                        .map(|ijk| vertex(ijk, &mut positions));
                    triangles.push([q[0], q[1], q[2]]);
                    triangles.push([q[0], q[2], q[3]]);
                }
            }
        }
    }
    Mesh {
        positions,
        triangles,
    }
}
