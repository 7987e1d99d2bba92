//! Triangle meshes: loading (OBJ, PLY, OFF), validation, and the geometry queries that the
//! walks need (method §6), over a BVH or the paper's nearest-vertex k-d tree.
//!
//! * [`Mesh`]: positions and triangles, with [`Mesh::load`] (by extension), the affine
//!   [`Mesh::transform`], [`Mesh::bounds`], [`Mesh::surface_area`], [`Mesh::signed_volume`]
//!   and [`Mesh::validate`] (closed, manifold, consistently oriented, finite, no degenerate
//!   triangles). Every failure is a [`MeshError`] whose `Display` is one line naming the
//!   file, the element and the bad value.
//! * [`builtin`]: the built-in Stanford bunny (no download).
//! * [`bvh`]: an SAH BVH over the triangles with closest-hit, any-hit, exact
//!   ball-versus-triangles and closest-point queries, and [`bvh::MeshSurface`], the
//!   kernel's [`sss_kernel::geometry::Surface`] over it.
//! * [`kdtree`]: the paper's nearest-vertex k-d tree ([`kdtree::VertexKdTree`]) and
//!   [`kdtree::KdSurface`], which answers `intersect` by the BVH and the two distance
//!   queries by the nearest vertex.

pub mod builtin;
pub mod bvh;
pub mod distance_grid;
pub mod kdtree;
mod obj;
mod off;
mod ply;
pub mod query_sets;
mod validate;

use std::fmt;
use std::path::Path;

use sss_kernel::Vec3;

pub use bvh::{Bvh, BvhMemory, ClosestPoint, Facing, Hit, MeshSurface};
pub use distance_grid::DistanceGrid;
pub use kdtree::{KdSurface, VertexKdTree};
pub use validate::Validation;

/// A triangle mesh: vertex positions and triangles as index triples into them, wound
/// counter-clockwise seen from outside (so that `(b − a) × (c − a)` points out) once
/// [`Mesh::orient_outward`] has run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Triangles, as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

/// An axis-aligned bounding box. The empty box has `min = +∞`, `max = −∞`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Least corner.
    pub min: Vec3,
    /// Greatest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The empty box (the identity of [`Aabb::union`]).
    pub const EMPTY: Self = Self {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// The box grown to contain `p`.
    #[must_use]
    pub fn grow(self, p: Vec3) -> Self {
        Self {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// The smallest box containing both.
    #[must_use]
    pub fn union(self, other: Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// Whether the box contains no point.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    /// `max − min` (zero for the empty box).
    #[must_use]
    pub fn extent(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            self.max - self.min
        }
    }

    /// The length of the diagonal (zero for the empty box).
    #[must_use]
    pub fn diagonal(&self) -> f32 {
        self.extent().length()
    }

    /// The centre of the box.
    #[must_use]
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Surface area (zero for the empty box).
    #[must_use]
    pub fn area(&self) -> f32 {
        let e = self.extent();
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// Squared distance from `p` to the box (zero inside).
    #[must_use]
    pub fn distance_squared(&self, p: Vec3) -> f32 {
        let d = (self.min - p).max(p - self.max).max(Vec3::ZERO);
        d.length_squared()
    }
}

/// Why a mesh could not be loaded or is not a valid closed surface. `Display` gives one line
/// that names the file (or the mesh's source), the element and the value found, and what was
/// expected.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshError {
    /// The file could not be opened or read (missing, unreadable).
    Io {
        /// The file.
        file: String,
        /// The operating system's message.
        message: String,
    },
    /// The file's extension names no format that we read.
    UnknownFormat {
        /// The file.
        file: String,
        /// The extension found (empty if none).
        extension: String,
    },
    /// The file is not valid OBJ, PLY or OFF.
    Parse {
        /// The file.
        file: String,
        /// The 1-based line, where known.
        line: Option<usize>,
        /// What was wrong: the value found and what was expected.
        message: String,
    },
    /// The mesh has no triangles (or no vertices).
    Empty {
        /// The file.
        file: String,
        /// Number of vertices.
        vertices: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    NonFinite {
        /// The file.
        file: String,
        /// The vertex (0-based).
        vertex: usize,
        /// `'x'`, `'y'` or `'z'`.
        axis: char,
        /// The value.
        value: f32,
    },
    /// A face refers to a vertex that does not exist.
    IndexOutOfRange {
        /// The file.
        file: String,
        /// `"triangle"` (in the mesh) or `"face"` (in the file).
        element: &'static str,
        /// The triangle or face (0-based).
        index: usize,
        /// The 1-based line, where known.
        line: Option<usize>,
        /// The vertex index found (0-based; as written for OBJ's negative indices).
        vertex: i64,
        /// Number of vertices.
        vertices: usize,
    },
    /// A face has fewer than three vertices.
    TooFewVertices {
        /// The file.
        file: String,
        /// The face (0-based).
        face: usize,
        /// The 1-based line, where known.
        line: Option<usize>,
        /// Number of vertices found.
        count: usize,
    },
    /// A triangle uses the same vertex twice.
    RepeatedIndex {
        /// The file.
        file: String,
        /// The triangle (0-based).
        triangle: usize,
        /// Its vertices.
        vertices: [u32; 3],
    },
    /// A triangle has zero area (coincident or collinear corners).
    ZeroArea {
        /// The file.
        file: String,
        /// The triangle (0-based).
        triangle: usize,
        /// Its vertices.
        vertices: [u32; 3],
    },
    /// An edge belongs to one triangle only: the surface has a hole.
    Open {
        /// The file.
        file: String,
        /// The edge's vertices (the first boundary edge found, in triangle order).
        edge: [u32; 2],
        /// The only triangle that uses it.
        triangle: usize,
        /// How many boundary edges the mesh has in all.
        boundary_edges: usize,
    },
    /// An edge is shared by more than two triangles.
    NonManifold {
        /// The file.
        file: String,
        /// The edge's vertices.
        edge: [u32; 2],
        /// The triangles that share it (the first few).
        triangles: Vec<usize>,
        /// How many triangles share it.
        count: usize,
    },
    /// Two neighbouring triangles traverse their shared edge in the same direction: one of
    /// them is wound the wrong way.
    InconsistentOrientation {
        /// The file.
        file: String,
        /// The edge, in the direction both traverse it.
        edge: [u32; 2],
        /// The two triangles.
        triangles: [usize; 2],
    },
    /// The closed surface encloses no volume (signed volume zero or not finite).
    NoVolume {
        /// The file.
        file: String,
        /// The signed volume.
        volume: f64,
    },
}

impl MeshError {
    /// The file (or mesh source) that the error is about.
    #[must_use]
    pub fn file(&self) -> &str {
        match self {
            Self::Io { file, .. }
            | Self::UnknownFormat { file, .. }
            | Self::Parse { file, .. }
            | Self::Empty { file, .. }
            | Self::NonFinite { file, .. }
            | Self::IndexOutOfRange { file, .. }
            | Self::TooFewVertices { file, .. }
            | Self::RepeatedIndex { file, .. }
            | Self::ZeroArea { file, .. }
            | Self::Open { file, .. }
            | Self::NonManifold { file, .. }
            | Self::InconsistentOrientation { file, .. }
            | Self::NoVolume { file, .. } => file,
        }
    }
}

fn at_line(line: Option<usize>) -> String {
    line.map_or_else(String::new, |l| format!(" (line {l})"))
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { file, message } => write!(f, "cannot read mesh file {file}: {message}"),
            Self::UnknownFormat { file, extension } => write!(
                f,
                "mesh {file}: unknown extension {:?}: expected .obj, .ply or .off",
                extension
            ),
            Self::Parse {
                file,
                line,
                message,
            } => match line {
                Some(l) => write!(f, "mesh {file}, line {l}: {message}"),
                None => write!(f, "mesh {file}: {message}"),
            },
            Self::Empty { file, vertices } => write!(
                f,
                "mesh {file}: empty mesh ({vertices} vertices, 0 triangles): expected a closed \
                 surface of at least 4 triangles"
            ),
            Self::NonFinite {
                file,
                vertex,
                axis,
                value,
            } => write!(
                f,
                "mesh {file}: vertex {vertex} has {axis} = {value}: expected finite coordinates"
            ),
            Self::IndexOutOfRange {
                file,
                element,
                index,
                line,
                vertex,
                vertices,
            } => {
                write!(
                    f,
                    "mesh {file}: {element} {index}{} refers to vertex {vertex}, but there are \
                     {vertices} vertices: ",
                    at_line(*line)
                )?;
                match vertices.checked_sub(1) {
                    Some(last) => write!(f, "expected an index from 0 to {last}"),
                    None => write!(f, "expected vertices before faces"),
                }
            }
            Self::TooFewVertices {
                file,
                face,
                line,
                count,
            } => write!(
                f,
                "mesh {file}: face {face}{} has {count} vertices: expected at least 3",
                at_line(*line)
            ),
            Self::RepeatedIndex {
                file,
                triangle,
                vertices: [a, b, c],
            } => write!(
                f,
                "mesh {file}: triangle {triangle} (vertices {a}, {b}, {c}) repeats a vertex: \
                 expected three distinct vertices (degenerate triangle)"
            ),
            Self::ZeroArea {
                file,
                triangle,
                vertices: [a, b, c],
            } => write!(
                f,
                "mesh {file}: triangle {triangle} (vertices {a}, {b}, {c}) has zero area: \
                 expected non-collinear corners (degenerate triangle)"
            ),
            Self::Open {
                file,
                edge: [a, b],
                triangle,
                boundary_edges,
            } => write!(
                f,
                "mesh {file}: edge ({a}, {b}) is used by triangle {triangle} only (one of \
                 {boundary_edges} boundary edges): expected a closed surface, every edge shared \
                 by exactly 2 triangles"
            ),
            Self::NonManifold {
                file,
                edge: [a, b],
                triangles,
                count,
            } => write!(
                f,
                "mesh {file}: edge ({a}, {b}) is shared by {count} triangles ({}): expected a \
                 manifold surface, every edge shared by exactly 2 triangles",
                triangles
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
                    + if *count > triangles.len() { ", ..." } else { "" }
            ),
            Self::InconsistentOrientation {
                file,
                edge: [a, b],
                triangles: [s, t],
            } => write!(
                f,
                "mesh {file}: triangles {s} and {t} both traverse edge {a} -> {b} in the same direction: expected \
                 neighbours to traverse a shared edge in opposite directions (consistent \
                 orientation)"
            ),
            Self::NoVolume { file, volume } => write!(
                f,
                "mesh {file}: the closed surface encloses a signed volume of {volume}: expected \
                 a non-zero finite volume"
            ),
        }
    }
}

impl std::error::Error for MeshError {}

/// The mesh file formats that [`Mesh::parse`] reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ (positions and faces).
    Obj,
    /// PLY, ASCII or binary of either byte order.
    Ply,
    /// OFF (Geomview), ASCII.
    Off,
}

impl Format {
    /// The format of a file extension (`obj`, `ply`, `off`, case-insensitive, no dot).
    #[must_use]
    pub fn from_extension(extension: &str) -> Option<Self> {
        match extension.to_ascii_lowercase().as_str() {
            "obj" => Some(Self::Obj),
            "ply" => Some(Self::Ply),
            "off" => Some(Self::Off),
            _ => None,
        }
    }
}

/// What a file that is not a regular file is, for [`Mesh::read`]'s error.
fn file_kind(kind: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    if kind.is_dir() {
        "a directory"
    } else {
        "a special file"
    }
}

/// A mesh loaded from a file and validated, with what was done to it.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The mesh, oriented outward.
    pub mesh: Mesh,
    /// The validation facts (counts, area, volume).
    pub validation: Validation,
    /// Whether the triangles were wound inward (negative signed volume) and have been
    /// flipped.
    pub flipped: bool,
}

impl Loaded {
    /// One line for the user about a flip, if one was made.
    #[must_use]
    pub fn note(&self, file: &str) -> Option<String> {
        self.flipped.then(|| {
            format!(
                "mesh {file}: triangles were wound inward (signed volume {:.6e}); flipped them \
                 so that normals point out",
                -self.validation.signed_volume
            )
        })
    }
}

impl Mesh {
    /// Reads a mesh by its extension (`.obj`, `.ply`, `.off`, case-insensitive), without
    /// validating it: the whole file, then [`Mesh::parse`]. Only a regular file (or a link
    /// to one) is read: a device, a FIFO or a socket would never end or never be a mesh.
    ///
    /// # Errors
    /// [`MeshError::Io`], [`MeshError::UnknownFormat`], [`MeshError::Parse`] and the
    /// index errors a parser detects.
    pub fn read(path: impl AsRef<Path>) -> Result<Self, MeshError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        let Some(format) = Format::from_extension(&extension) else {
            return Err(MeshError::UnknownFormat { file, extension });
        };
        let io = |message: String| MeshError::Io {
            file: file.clone(),
            message,
        };
        let metadata = std::fs::metadata(path).map_err(|e| io(e.to_string()))?;
        if !metadata.is_file() {
            return Err(io(format!(
                "it is {}: expected a regular file",
                file_kind(&metadata.file_type())
            )));
        }
        let bytes = std::fs::read(path).map_err(|e| io(e.to_string()))?;
        Self::parse(&bytes, format, &file)
    }

    /// Parses a mesh from the bytes of a file in `format`, without validating it; `name`
    /// (usually the file) goes into error messages. [`Mesh::read`] is this on the file's
    /// bytes.
    ///
    /// # Errors
    /// [`MeshError::Parse`] and the index errors a parser detects.
    pub fn parse(bytes: &[u8], format: Format, name: &str) -> Result<Self, MeshError> {
        match format {
            Format::Obj => obj::parse(bytes, name),
            Format::Ply => ply::parse(bytes, name),
            Format::Off => off::parse_bytes(bytes, name),
        }
    }

    /// Reads, validates and orients a mesh: [`Mesh::read`], then [`Mesh::validate`], then
    /// [`Mesh::orient_outward`] (flipping every triangle if the mesh was wound inward; the
    /// returned [`Loaded::flipped`] says so).
    ///
    /// # Errors
    /// Any [`MeshError`].
    pub fn load(path: impl AsRef<Path>) -> Result<Loaded, MeshError> {
        let path = path.as_ref();
        let mut mesh = Self::read(path)?;
        let mut validation = mesh.validate(&path.display().to_string())?;
        let flipped = mesh.orient_outward();
        if flipped {
            validation.signed_volume = -validation.signed_volume;
        }
        Ok(Loaded {
            mesh,
            validation,
            flipped,
        })
    }

    /// Parses OFF text (see the `off` loader) without validating it; `name` is used in
    /// error messages.
    ///
    /// # Errors
    /// [`MeshError::Parse`] and the index errors.
    pub fn from_off_str(text: &str, name: &str) -> Result<Self, MeshError> {
        off::parse(text, name)
    }

    /// Checks that the mesh is a valid closed surface: non-empty, finite, indices in range,
    /// no degenerate triangles, every edge shared by exactly two triangles that traverse it
    /// in opposite directions, and a non-zero enclosed volume. `name` (usually the file)
    /// goes into the error message.
    ///
    /// # Errors
    /// The first problem found, in that order.
    pub fn validate(&self, name: &str) -> Result<Validation, MeshError> {
        validate::validate(self, name)
    }

    /// Scales every position about the origin by `scale`, then translates by
    /// `translation`: `p ← scale·p + translation`. A negative scale (a point reflection)
    /// reverses the winding, so the triangles are flipped to keep normals outward.
    pub fn transform(&mut self, scale: f32, translation: Vec3) {
        for p in &mut self.positions {
            *p = *p * scale + translation;
        }
        if scale < 0.0 {
            self.flip();
        }
    }

    /// Reverses the winding of every triangle (normals point the other way).
    pub fn flip(&mut self) {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
    }

    /// Flips the mesh if its signed volume is negative (normals pointing in); returns
    /// whether it did.
    pub fn orient_outward(&mut self) -> bool {
        let flip = self.signed_volume() < 0.0;
        if flip {
            self.flip();
        }
        flip
    }

    /// The bounding box of the vertices (of all of them, used or not).
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.positions.iter().fold(Aabb::EMPTY, |b, &p| b.grow(p))
    }

    /// The corners of triangle `i`. Panics if `i` or its indices are out of range.
    #[must_use]
    pub fn corners(&self, i: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[i];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// The unit outward normal of triangle `i` (`(b − a) × (c − a)`, normalised; zero for a
    /// degenerate triangle).
    #[must_use]
    pub fn face_normal(&self, i: usize) -> Vec3 {
        let [a, b, c] = self.corners(i);
        (b - a).cross(c - a).normalize_or_zero()
    }

    /// Total surface area (in f64).
    #[must_use]
    pub fn surface_area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|i| {
                let [a, b, c] = self.corners(i).map(dvec);
                0.5 * norm(cross(sub(b, a), sub(c, a)))
            })
            .sum()
    }

    /// The signed enclosed volume (in f64): positive when the triangles are wound
    /// counter-clockwise seen from outside. Meaningful for closed meshes only.
    #[must_use]
    pub fn signed_volume(&self) -> f64 {
        // Σ a·(b × c) / 6 about the bounding-box centre (which keeps the terms small).
        let c0 = dvec(self.bounds().center());
        (0..self.triangles.len())
            .map(|i| {
                let [a, b, c] = self.corners(i).map(|p| sub(dvec(p), c0));
                dot(a, cross(b, c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// Area-weighted vertex normals (unit; zero for a vertex no triangle uses).
    #[must_use]
    pub fn vertex_normals(&self) -> Vec<Vec3> {
        let mut sums = vec![[0.0_f64; 3]; self.positions.len()];
        for (i, t) in self.triangles.iter().enumerate() {
            let [a, b, c] = self.corners(i).map(dvec);
            // |(b − a) × (c − a)| is twice the area: the cross product is area-weighted.
            let n = cross(sub(b, a), sub(c, a));
            for &v in t {
                let s = &mut sums[v as usize];
                for k in 0..3 {
                    s[k] += n[k];
                }
            }
        }
        sums.iter()
            .map(|s| {
                let l = norm(*s);
                if l > 0.0 {
                    Vec3::new((s[0] / l) as f32, (s[1] / l) as f32, (s[2] / l) as f32)
                } else {
                    Vec3::ZERO
                }
            })
            .collect()
    }
}

// Small f64 vector helpers (plain [f64; 3]: the mesh code needs no more of a vector type).
pub(crate) type D3 = [f64; 3];

pub(crate) fn dvec(p: Vec3) -> D3 {
    [f64::from(p.x), f64::from(p.y), f64::from(p.z)]
}

pub(crate) fn sub(a: D3, b: D3) -> D3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn cross(a: D3, b: D3) -> D3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn dot(a: D3, b: D3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn norm(a: D3) -> f64 {
    dot(a, a).sqrt()
}
