//! Mesh loading and validation: the three loaders on small hand-written files, every
//! validation error on a crafted mesh (its message must name the file, the element and the
//! value), the mesh operations, the built-in bunny and, when `harness/scripts/fetch-meshes.sh`
//! has been run, the two real meshes.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use sss_harness::mesh::builtin::{self, box_mesh, icosphere};
use sss_harness::mesh::{Mesh, MeshError};
use sss_kernel::Vec3;

/// Writes `contents` to a fresh temporary file with the given name; returns its path.
fn temp_file(name: &str, contents: &[u8]) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "sss-mesh-test-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

/// The message of an error, checked to be one line naming `needles`.
fn message(e: &MeshError, needles: &[&str]) -> String {
    let m = e.to_string();
    assert!(!m.contains('\n'), "not one line: {m:?}");
    for n in needles {
        assert!(m.contains(n), "{m:?} does not name {n:?}");
    }
    m
}

const CUBE_OBJ: &str = "\
# a unit cube, quads, with normals and texture coordinates to ignore
o cube
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
vt 0 0
vn 0 0 1
f 1/1/1 4/1/1 3/1/1 2/1/1
f 5/1/1 6/1/1 7/1/1 8/1/1
f 1 2 6 5
f 2 3 7 6
f 3 4 8 7
f 4 1 5 8
";

/// The same cube as an OFF body (0-based quads).
const CUBE_VERTICES: &str = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n";
const CUBE_FACES: &str = "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";

fn check_unit_cube(mesh: &Mesh, name: &str) {
    assert_eq!(mesh.positions.len(), 8, "{name}");
    assert_eq!(mesh.triangles.len(), 12, "{name}");
    let v = mesh.validate(name).unwrap();
    assert_eq!(v.edges, 18);
    assert_eq!(v.euler_characteristic, 2);
    assert!((v.surface_area - 6.0).abs() < 1e-12, "{}", v.surface_area);
    assert!((v.signed_volume - 1.0).abs() < 1e-12, "{}", v.signed_volume);
}

#[test]
fn obj_loader_reads_polygons_and_ignores_attributes() {
    let path = temp_file("cube.obj", CUBE_OBJ.as_bytes());
    let mesh = Mesh::read(&path).unwrap();
    check_unit_cube(&mesh, "cube.obj");
    let loaded = Mesh::load(&path).unwrap();
    assert!(!loaded.flipped);
    assert_eq!(loaded.note("cube.obj"), None);
}

#[test]
fn obj_groups_are_welded_back_together() {
    // Two groups share the cube's vertices; tobj re-indexes each, we weld them again.
    let text = CUBE_OBJ.replace("f 1 2 6 5", "g second\nf 1 2 6 5");
    let mesh = Mesh::read(temp_file("groups.obj", text.as_bytes())).unwrap();
    check_unit_cube(&mesh, "groups.obj");
}

#[test]
fn ply_loader_ascii_with_extra_properties_and_elements() {
    let text = format!(
        "ply\nformat ascii 1.0\ncomment a cube\nelement vertex 8\nproperty float x\n\
         property float y\nproperty double z\nproperty uchar red\n\
         element face 6\nproperty list uchar int vertex_indices\n\
         element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n{}{}0 1\n",
        CUBE_VERTICES.replace('\n', " 255\n"),
        CUBE_FACES
    );
    let mesh = Mesh::read(temp_file("cube.ply", text.as_bytes())).unwrap();
    check_unit_cube(&mesh, "cube.ply");
}

#[test]
fn ply_loader_binary_little_endian() {
    let mut bytes = b"ply\nformat binary_little_endian 1.0\nelement vertex 8\n\
        property float x\nproperty float y\nproperty float z\n\
        element face 6\nproperty list uchar uint vertex_index\nend_header\n"
        .to_vec();
    for line in CUBE_VERTICES.lines() {
        for x in line.split_whitespace() {
            bytes.extend(x.parse::<f32>().unwrap().to_le_bytes());
        }
    }
    for line in CUBE_FACES.lines() {
        let mut it = line.split_whitespace();
        bytes.push(it.next().unwrap().parse::<u8>().unwrap());
        for i in it {
            bytes.extend(i.parse::<u32>().unwrap().to_le_bytes());
        }
    }
    let mesh = Mesh::read(temp_file("cube-binary.PLY", &bytes)).unwrap();
    check_unit_cube(&mesh, "cube-binary.ply");
}

#[test]
fn off_loader_header_variants_comments_and_polygons() {
    let plain = format!("OFF\n# comment\n8 6 0\n{CUBE_VERTICES}\n{CUBE_FACES}");
    let same_line = format!("OFF 8 6 12 # counts on the header line\n{CUBE_VERTICES}{CUBE_FACES}");
    // COFF: a colour after each vertex; faces with a trailing colour too.
    let coloured = format!(
        "COFF\n8 6 0\n{}{}",
        CUBE_VERTICES.replace('\n', " 0.5 0.5 0.5 1\n"),
        CUBE_FACES.replace('\n', " 255 0 0\n")
    );
    let normals = format!(
        "  # leading comment\n\nNOFF\n  8   6   0  \n{}{}",
        CUBE_VERTICES.replace('\n', " 0 0 1 # normal\n"),
        CUBE_FACES
    );
    for (name, text) in [
        ("plain.off", plain),
        ("same-line.off", same_line),
        ("coloured.off", coloured),
        ("normals.off", normals),
    ] {
        let mesh = Mesh::read(temp_file(name, text.as_bytes())).unwrap();
        check_unit_cube(&mesh, name);
    }
    // A pentagon fan-triangulates into three triangles.
    let penta = "OFF\n5 1 0\n0 0 0\n1 0 0\n1.5 1 0\n0.5 1.5 0\n-0.5 1 0\n5 0 1 2 3 4\n";
    let mesh = Mesh::from_off_str(penta, "penta").unwrap();
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
}

#[test]
fn file_errors_name_the_file() {
    let missing = std::env::temp_dir().join("sss-no-such-dir/missing.obj");
    let e = Mesh::read(&missing).unwrap_err();
    assert!(matches!(e, MeshError::Io { .. }), "{e:?}");
    message(&e, &["missing.obj", "cannot read"]);

    let e = Mesh::load(temp_file("mesh.stl", b"solid")).unwrap_err();
    assert!(matches!(e, MeshError::UnknownFormat { .. }), "{e:?}");
    message(&e, &["mesh.stl", "\"stl\"", ".obj, .ply or .off"]);
}

#[test]
fn parse_errors_name_the_line_and_value() {
    let text = format!("OFF\n8 6 0\n{}", CUBE_VERTICES.replace("1 1 0", "1 abc 0"));
    let e = Mesh::read(temp_file("bad.off", text.as_bytes())).unwrap_err();
    message(&e, &["bad.off", "line 5", "vertex 2", "y", "\"abc\""]);

    let e = Mesh::from_off_str("PLY\n1 1 0\n", "hdr").unwrap_err();
    message(&e, &["hdr", "line 1", "\"PLY\"", "expected 'OFF'"]);

    let e = Mesh::from_off_str("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "two").unwrap_err();
    assert!(
        matches!(e, MeshError::TooFewVertices { count: 2, .. }),
        "{e:?}"
    );
    message(&e, &["two", "face 0", "line 6", "2 vertices", "at least 3"]);

    let e = Mesh::from_off_str("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "short").unwrap_err();
    message(&e, &["short", "face 1", "expected 2 faces"]);

    let e = Mesh::read(temp_file(
        "bad.obj",
        b"v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n",
    ))
    .unwrap_err();
    assert!(matches!(e, MeshError::Parse { .. }), "{e:?}");
    message(&e, &["bad.obj", "line 2", "vertex 1", "\"x\""]);

    let e = Mesh::read(temp_file(
        "bad.ply",
        b"ply\nformat ascii 1.0\nelement vertex two\n",
    ))
    .unwrap_err();
    message(&e, &["bad.ply", "PLY header"]);
}

#[test]
fn out_of_range_indices_are_named_in_every_format() {
    let off = format!(
        "OFF\n8 6 0\n{CUBE_VERTICES}{}",
        CUBE_FACES.replace("4 1 2 6 5", "4 1 2 9 5")
    );
    let e = Mesh::read(temp_file("range.off", off.as_bytes())).unwrap_err();
    assert!(matches!(e, MeshError::IndexOutOfRange { .. }), "{e:?}");
    message(
        &e,
        &[
            "range.off",
            "face 3",
            "line 14",
            "vertex 9",
            "8 vertices",
            "0 to 7",
        ],
    );

    let obj = CUBE_OBJ.replace("f 2 3 7 6", "f 2 3 70 6");
    let e = Mesh::read(temp_file("range.obj", obj.as_bytes())).unwrap_err();
    assert!(matches!(e, MeshError::IndexOutOfRange { .. }), "{e:?}");
    message(&e, &["range.obj", "face 3", "vertex 69", "0 to 7"]);

    let ply = format!(
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n\
         property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n\
         {CUBE_VERTICES}{}",
        CUBE_FACES.replace("4 2 3 7 6", "4 2 3 -1 6")
    );
    let e = Mesh::read(temp_file("range.ply", ply.as_bytes())).unwrap_err();
    assert!(matches!(e, MeshError::IndexOutOfRange { .. }), "{e:?}");
    message(&e, &["range.ply", "face 4", "vertex -1"]);

    let mut mesh = box_mesh(Vec3::ZERO, Vec3::ONE, 1);
    mesh.triangles[5][1] = 100;
    let e = mesh.validate("memory").unwrap_err();
    message(&e, &["memory", "triangle 5", "vertex 100", "8 vertices"]);
}

#[test]
fn every_validation_error_is_triggered_and_named() {
    let cube = || box_mesh(Vec3::ZERO, Vec3::ONE, 1);
    cube().validate("cube").unwrap();

    // Empty.
    let e = Mesh::default().validate("empty").unwrap_err();
    assert!(matches!(e, MeshError::Empty { .. }), "{e:?}");
    message(&e, &["empty", "0 triangles"]);
    let e = Mesh::from_off_str("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "nofaces")
        .unwrap()
        .validate("nofaces")
        .unwrap_err();
    message(&e, &["nofaces", "3 vertices, 0 triangles"]);

    // Non-finite, from a file (Rust parses "nan" and "inf") and in memory.
    let off = format!("OFF\n8 6 0\n{CUBE_VERTICES}{CUBE_FACES}").replace("1 1 1\n", "1 inf 1\n");
    let e = Mesh::load(temp_file("inf.off", off.as_bytes())).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::NonFinite {
                vertex: 6,
                axis: 'y',
                ..
            }
        ),
        "{e:?}"
    );
    message(&e, &["inf.off", "vertex 6", "y = inf", "finite"]);
    let mut mesh = cube();
    mesh.positions[3].z = f32::NAN;
    let e = mesh.validate("nan").unwrap_err();
    message(&e, &["nan", "vertex 3", "z = NaN"]);

    // Repeated index.
    let mut mesh = cube();
    mesh.triangles[7] = [2, 2, 5];
    let e = mesh.validate("repeat").unwrap_err();
    assert!(
        matches!(e, MeshError::RepeatedIndex { triangle: 7, .. }),
        "{e:?}"
    );
    message(&e, &["repeat", "triangle 7", "2, 2, 5", "repeats"]);

    // Zero area: move a corner onto the opposite edge's line (collinear corners).
    let mut mesh = cube();
    let [a, b, c] = mesh.triangles[0];
    let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
    mesh.positions[c as usize] = pa + (pb - pa) * 2.0;
    let e = mesh.validate("flat").unwrap_err();
    assert!(matches!(e, MeshError::ZeroArea { .. }), "{e:?}");
    message(&e, &["flat", "zero area", &format!("{a}, {b}, {c}")]);

    // Open: drop one triangle of the cube (a hole with 3 boundary edges).
    let mut mesh = cube();
    let removed = mesh.triangles.remove(4);
    let e = mesh.validate("open").unwrap_err();
    let MeshError::Open {
        edge,
        boundary_edges,
        ..
    } = &e
    else {
        panic!("{e:?}")
    };
    assert_eq!(*boundary_edges, 3);
    assert!(
        edge.iter().all(|v| removed.contains(v)),
        "{edge:?} vs {removed:?}"
    );
    message(
        &e,
        &["open", "used by triangle", "3 boundary edges", "closed"],
    );

    // Non-manifold: two tetrahedra sharing one edge (that edge has 4 triangles).
    let tet = |apex: Vec3, other: Vec3| {
        let positions = vec![Vec3::ZERO, Vec3::X, apex, other];
        let mut m = Mesh {
            positions,
            triangles: vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [0, 2, 3]],
        };
        m.orient_outward();
        m
    };
    let t1 = tet(Vec3::new(0.5, 1.0, 0.0), Vec3::new(0.5, 0.5, 1.0));
    let t2 = tet(Vec3::new(0.5, -1.0, 0.0), Vec3::new(0.5, -0.5, -1.0));
    t2.validate("t2").unwrap();
    // Share vertices 0 and 1 (the edge along x).
    let base = 4;
    let mut mesh = t1.clone();
    mesh.positions.extend(&t2.positions[2..]);
    for t in &t2.triangles {
        mesh.triangles
            .push(t.map(|v| if v < 2 { v } else { v - 2 + base }));
    }
    let e = mesh.validate("fins").unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::NonManifold {
                count: 4,
                edge: [0, 1],
                ..
            }
        ),
        "{e:?}"
    );
    message(&e, &["fins", "edge (0, 1)", "4 triangles", "manifold"]);

    // Inconsistent orientation: flip one triangle.
    let mut mesh = cube();
    mesh.triangles[3].swap(0, 1);
    let e = mesh.validate("flipped").unwrap_err();
    assert!(
        matches!(e, MeshError::InconsistentOrientation { .. }),
        "{e:?}"
    );
    message(
        &e,
        &["flipped", "triangles", "3", "same direction", "opposite"],
    );

    // No volume: a two-sided "pillow" of two coincident triangles.
    let mesh = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        triangles: vec![[0, 1, 2], [0, 2, 1]],
    };
    let e = mesh.validate("pillow").unwrap_err();
    assert!(matches!(e, MeshError::NoVolume { .. }), "{e:?}");
    message(&e, &["pillow", "signed volume of 0"]);
}

#[test]
fn inward_meshes_are_flipped_and_say_so() {
    let off = format!("OFF\n8 6 0\n{CUBE_VERTICES}{CUBE_FACES}");
    let mut inward = Mesh::from_off_str(&off, "cube").unwrap();
    inward.flip();
    assert!((inward.signed_volume() + 1.0).abs() < 1e-12);
    let text = format!(
        "OFF\n8 12 0\n{CUBE_VERTICES}{}",
        inward
            .triangles
            .iter()
            .map(|[a, b, c]| format!("3 {a} {b} {c}\n"))
            .collect::<String>()
    );
    let path = temp_file("inward.off", text.as_bytes());
    let loaded = Mesh::load(&path).unwrap();
    assert!(loaded.flipped);
    assert!((loaded.mesh.signed_volume() - 1.0).abs() < 1e-12);
    assert!(loaded.validation.signed_volume > 0.0);
    let note = loaded.note("inward.off").unwrap();
    assert!(
        note.contains("inward.off") && note.contains("flipped"),
        "{note}"
    );
}

#[test]
fn transform_bounds_area_and_volume() {
    let mut mesh = box_mesh(Vec3::ZERO, Vec3::ONE, 3);
    assert_eq!(mesh.triangles.len(), 12 * 9);
    assert_eq!(mesh.positions.len(), 6 * 9 + 2);
    mesh.validate("box").unwrap();
    mesh.transform(2.0, Vec3::new(1.0, -1.0, 0.5));
    let b = mesh.bounds();
    assert_eq!(b.min, Vec3::new(1.0, -1.0, 0.5));
    assert_eq!(b.max, Vec3::new(3.0, 1.0, 2.5));
    assert!((b.diagonal() - 12.0_f32.sqrt()).abs() < 1e-6);
    assert!((mesh.surface_area() - 24.0).abs() < 1e-9);
    assert!((mesh.signed_volume() - 8.0).abs() < 1e-9);
    // A negative scale reflects; the winding is flipped back to outward.
    mesh.transform(-1.0, Vec3::ZERO);
    assert!((mesh.signed_volume() - 8.0).abs() < 1e-9);
    mesh.validate("reflected").unwrap();

    let sphere = icosphere(3, 2.0, Vec3::new(1.0, 2.0, 3.0));
    let v = sphere.validate("sphere").unwrap();
    assert_eq!(v.triangles, 20 * 64);
    assert_eq!(v.euler_characteristic, 2);
    let exact = 4.0 / 3.0 * std::f64::consts::PI * 8.0;
    assert!(v.signed_volume > 0.95 * exact && v.signed_volume < exact);
    for (n, p) in sphere.vertex_normals().iter().zip(&sphere.positions) {
        let radial = (*p - Vec3::new(1.0, 2.0, 3.0)).normalize();
        assert!(n.dot(radial) > 0.99);
    }
}

#[test]
fn builtin_bunny_is_closed_manifold_and_outward() {
    let bunny = builtin::bunny();
    let v = bunny.validate(builtin::BUNNY_NAME).unwrap();
    assert_eq!(v.vertices, 1839);
    assert_eq!(v.triangles, 3674);
    assert_eq!(v.edges, 5511);
    assert_eq!(v.euler_characteristic, 2);
    assert_eq!(v.unused_vertices, 0);
    assert!(v.signed_volume > 0.0);
}

/// The real meshes of `harness/scripts/fetch-meshes.sh`, if it has been run.
#[test]
fn fetched_meshes_validate_when_present() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../out/meshes");
    for (file, vertices, triangles) in [
        ("bunny.obj", 34_835, 69_666),
        ("armadillo.off", 26_002, 52_000),
    ] {
        let path = dir.join(file);
        if !path.exists() {
            eprintln!(
                "skipped: {} (run harness/scripts/fetch-meshes.sh)",
                path.display()
            );
            continue;
        }
        let loaded = Mesh::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(loaded.validation.vertices, vertices, "{file}");
        assert_eq!(loaded.validation.triangles, triangles, "{file}");
        assert_eq!(loaded.validation.unused_vertices, 0, "{file}");
        eprintln!(
            "{file}: {vertices} vertices, {triangles} triangles, Euler {}, area {:.6}, \
             volume {:.6}, flipped {}, diagonal {}",
            loaded.validation.euler_characteristic,
            loaded.validation.surface_area,
            loaded.validation.signed_volume,
            loaded.flipped,
            loaded.validation.bounds.diagonal()
        );
    }
}

/// `Mesh::read` reads regular files only: a FIFO (which would block until a writer came)
/// and a link to `/dev/zero` (which would never end) are clear I/O errors, at once.
#[cfg(unix)]
#[test]
fn mesh_read_rejects_a_fifo_and_a_device() {
    let dir = temp_file("placeholder", b"").with_file_name("");
    let fifo = dir.join("pipe.obj");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let e = Mesh::read(&fifo).unwrap_err();
        assert!(matches!(e, MeshError::Io { .. }), "{e:?}");
        message(&e, &["pipe.obj", "FIFO", "expected a regular file"]);
    }
    let zero = dir.join("zero.off");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    let e = Mesh::read(&zero).unwrap_err();
    assert!(matches!(e, MeshError::Io { .. }), "{e:?}");
    message(
        &e,
        &["zero.off", "character device", "expected a regular file"],
    );
    let folder = dir.join("folder.ply");
    std::fs::create_dir(&folder).unwrap();
    let e = Mesh::read(&folder).unwrap_err();
    assert!(matches!(e, MeshError::Io { .. }), "{e:?}");
    message(
        &e,
        &["folder.ply", "a directory", "expected a regular file"],
    );
}

/// Counts in a header are claims: 4·10⁹ vertices or faces in a tiny file are an error
/// that names the count, found without reserving memory for them.
#[test]
fn mesh_headers_claiming_billions_of_elements() {
    use sss_harness::mesh::Format;
    let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n\
        property float x\nproperty float y\nproperty float z\nelement face 1\n\
        property list uchar int vertex_indices\nend_header\n\0\0\0\0";
    let e = Mesh::parse(ply, Format::Ply, "huge.ply").unwrap_err();
    message(&e, &["huge.ply", "4000000000 vertex elements", "4 bytes"]);
    // Elements without properties take no bytes in binary PLY: reading 4·10⁹ of them
    // would spin for minutes.
    let empty = b"ply\nformat binary_big_endian 1.0\nelement nothing 4000000000\n\
        element vertex 0\nproperty float x\nend_header\n";
    let e = Mesh::parse(empty, Format::Ply, "empty.ply").unwrap_err();
    message(&e, &["empty.ply", "4000000000 nothing elements"]);

    let off = b"OFF\n4000000000 4000000000 0\n0 0 0\n";
    let e = Mesh::parse(off, Format::Off, "huge.off").unwrap_err();
    message(&e, &["huge.off", "vertex 1", "4000000000 vertices"]);
    let off = b"OFF\n3 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    let e = Mesh::parse(off, Format::Off, "faces.off").unwrap_err();
    message(&e, &["faces.off", "face 1", "4000000000 faces"]);
}

/// `Mesh::parse` on bytes is what `Mesh::read` runs on a file's bytes.
#[test]
fn mesh_parse_equals_mesh_read() {
    use sss_harness::mesh::Format;
    let text = format!("OFF\n8 6 0\n{CUBE_VERTICES}{CUBE_FACES}");
    let read = Mesh::read(temp_file("cube.off", text.as_bytes())).unwrap();
    let parsed = Mesh::parse(text.as_bytes(), Format::Off, "cube.off").unwrap();
    assert_eq!(read, parsed);
    let e = Mesh::parse(b"OFF\n1 0 0\n\xff\n", Format::Off, "bad.off").unwrap_err();
    message(&e, &["bad.off", "UTF-8"]);
    let e = Mesh::parse(b"v 0 0 0\nv \xff 0 0\n", Format::Obj, "bad.obj").unwrap_err();
    message(&e, &["bad.obj"]);
    assert_eq!(Format::from_extension("PLY"), Some(Format::Ply));
    assert_eq!(Format::from_extension("stl"), None);
}
