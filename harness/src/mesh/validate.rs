//! Validation: is the mesh a closed, manifold, consistently oriented surface with finite
//! coordinates and no degenerate triangles? A subsurface walk needs exactly that: every
//! segment from inside must leave through a triangle, and "outside" must mean one side.
//!
//! Not checked (documented limits): self-intersections, vertices where two sheets touch
//! ("bowties", which are edge-manifold), and the orientation of separate components apart
//! from the total signed volume (a cavity is legitimately wound inward).

use super::{cross, dvec, sub, Aabb, Mesh, MeshError};

/// Facts about a mesh that passed [`Mesh::validate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Validation {
    /// Number of vertices.
    pub vertices: usize,
    /// Number of vertices no triangle uses.
    pub unused_vertices: usize,
    /// Number of triangles.
    pub triangles: usize,
    /// Number of (undirected) edges.
    pub edges: usize,
    /// Euler characteristic V − E + F over the used vertices (2 per sphere-like component).
    pub euler_characteristic: i64,
    /// Total area.
    pub surface_area: f64,
    /// Signed enclosed volume (positive when the normals point out).
    pub signed_volume: f64,
    /// Bounding box.
    pub bounds: Aabb,
}

/// One directed edge of one triangle, keyed by its undirected vertex pair.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct EdgeUse {
    lo: u32,
    hi: u32,
    triangle: u32,
    /// The edge's slot in the triangle (0: a→b, 1: b→c, 2: c→a).
    slot: u8,
    /// Whether the triangle traverses it lo → hi.
    forward: bool,
}

pub(super) fn validate(mesh: &Mesh, name: &str) -> Result<Validation, MeshError> {
    let file = || name.to_string();
    let n = mesh.positions.len();
    if mesh.triangles.is_empty() || n == 0 {
        return Err(MeshError::Empty {
            file: file(),
            vertices: n,
        });
    }
    for (vertex, p) in mesh.positions.iter().enumerate() {
        for (axis, value) in [('x', p.x), ('y', p.y), ('z', p.z)] {
            if !value.is_finite() {
                return Err(MeshError::NonFinite {
                    file: file(),
                    vertex,
                    axis,
                    value,
                });
            }
        }
    }
    for (triangle, t) in mesh.triangles.iter().enumerate() {
        if let Some(&v) = t.iter().find(|&&v| v as usize >= n) {
            return Err(MeshError::IndexOutOfRange {
                file: file(),
                element: "triangle",
                index: triangle,
                line: None,
                vertex: i64::from(v),
                vertices: n,
            });
        }
    }
    for (triangle, &t) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = t;
        if a == b || b == c || c == a {
            return Err(MeshError::RepeatedIndex {
                file: file(),
                triangle,
                vertices: t,
            });
        }
        let [pa, pb, pc] = mesh.corners(triangle).map(dvec);
        let n = cross(sub(pb, pa), sub(pc, pa));
        if n == [0.0; 3] {
            return Err(MeshError::ZeroArea {
                file: file(),
                triangle,
                vertices: t,
            });
        }
    }

    let mut uses = Vec::with_capacity(mesh.triangles.len() * 3);
    for (triangle, t) in mesh.triangles.iter().enumerate() {
        for slot in 0..3 {
            let (from, to) = (t[slot], t[(slot + 1) % 3]);
            uses.push(EdgeUse {
                lo: from.min(to),
                hi: from.max(to),
                triangle: triangle as u32,
                slot: slot as u8,
                forward: from < to,
            });
        }
    }
    uses.sort_unstable();
    let groups: Vec<&[EdgeUse]> = uses.chunk_by(|x, y| (x.lo, x.hi) == (y.lo, y.hi)).collect();

    // Open: report the boundary edge of the lowest triangle (and slot).
    let boundary: Vec<&EdgeUse> = groups
        .iter()
        .filter(|g| g.len() == 1)
        .map(|g| &g[0])
        .collect();
    if let Some(first) = boundary.iter().min_by_key(|u| (u.triangle, u.slot)) {
        let t = mesh.triangles[first.triangle as usize];
        let s = first.slot as usize;
        return Err(MeshError::Open {
            file: file(),
            edge: [t[s], t[(s + 1) % 3]],
            triangle: first.triangle as usize,
            boundary_edges: boundary.len(),
        });
    }
    if let Some(g) = groups
        .iter()
        .filter(|g| g.len() > 2)
        .min_by_key(|g| g[0].triangle)
    {
        return Err(MeshError::NonManifold {
            file: file(),
            edge: [g[0].lo, g[0].hi],
            triangles: g.iter().take(4).map(|u| u.triangle as usize).collect(),
            count: g.len(),
        });
    }
    if let Some(g) = groups
        .iter()
        .filter(|g| g[0].forward == g[1].forward)
        .min_by_key(|g| g[0].triangle)
    {
        let edge = if g[0].forward {
            [g[0].lo, g[0].hi]
        } else {
            [g[0].hi, g[0].lo]
        };
        return Err(MeshError::InconsistentOrientation {
            file: file(),
            edge,
            triangles: [g[0].triangle as usize, g[1].triangle as usize],
        });
    }

    let volume = mesh.signed_volume();
    if !(volume.is_finite() && volume != 0.0) {
        return Err(MeshError::NoVolume {
            file: file(),
            volume,
        });
    }
    let mut used = vec![false; n];
    for t in &mesh.triangles {
        for &v in t {
            used[v as usize] = true;
        }
    }
    let used_count = used.iter().filter(|&&u| u).count();
    Ok(Validation {
        vertices: n,
        unused_vertices: n - used_count,
        triangles: mesh.triangles.len(),
        edges: groups.len(),
        euler_characteristic: used_count as i64 - groups.len() as i64 + mesh.triangles.len() as i64,
        surface_area: mesh.surface_area(),
        signed_volume: volume,
        bounds: mesh.bounds(),
    })
}
