//! The `render` payload kind: shards of `sss render` and their merge.
//!
//! ## Split by sample passes
//! A render of `spp` samples per pixel has `P = ⌈spp / 8⌉` passes of [`PASS_SPP`] samples
//! per pixel ([`crate::render::film`]); the passes are the run's chunks, and shard `I` of
//! `N` renders passes `⌊I·P/N⌋ .. ⌊(I+1)·P/N⌋` ([`ShardSpec::chunks`]) of the whole image
//! with [`add_pass`], the unit the unsharded [`render`](crate::render::render) loops
//! over. Passes rather than tiles because:
//! * every shard's work is a full-resolution film of the same shape, so a shard is the
//!   unsharded render with fewer passes, a merge is a sum of equal-shaped films, and no
//!   image is assembled from pieces (tiles would work too — pixels are independent — but
//!   the merge would have to place them, and the shards' costs would vary with what the
//!   tiles see: a tile of sky costs nothing, a tile of deep marble a lot; passes cost the
//!   same);
//! * the film's sums are exact fixed-point integers, so folding passes is exact and
//!   order-free: a shard folds its own passes into one film and the merge adds the shards'
//!   films in any order, giving the bits of the single run for any N and any thread count
//!   (sample k of pixel p draws from stream k·(W·H) + p whichever machine renders it).
//!
//! Unlike a slab shard, which must keep every chunk's floating-point tally for the merge
//! to fold in chunk order, a render partial holds **one record**: its passes already
//! folded (none for an empty shard, N > P).
//!
//! ## Payload
//! One section, `film`, of one record of `W·H` pixels in row-major order (row 0 at the
//! top), [`PIXEL_BYTES`] = 288 bytes each, all little-endian: i128 (two's complement,
//! units of 2⁻⁶⁴) Σ total radiance ×3 channels, Σ total² ×3, Σ gloss ×3, Σ directional ×3,
//! Σ diffuse ×3; then u64 samples, eye paths, scattering events, switched paths,
//! truncated paths, non-finite values ([`PixelSums`]). Every pixel's `samples` equals the
//! shard's samples per pixel (`units.shard`).
//!
//! ## The run
//! `run` names what the image depends on: the scene's name (the EXR's `sss.scene`), the
//! method (label and placement), seed, spp, passes of [`PASS_SPP`], the event bound, the
//! resolution, and `scene_hash`, FNV-1a-64 of the **canonical scene description**: the
//! parsed scene — camera, lights and occluders, surface, material — and every render
//! setting (method, spp, seed, event bound), in the `Debug` text of those values, which
//! writes every f32 in its shortest round-trip form ([`canonical_scene`]). Two scene files
//! that parse to the same values (comments, key order, `1` or `1.0`) are one run; any value
//! changed is another. A mesh surface (`SceneSurface::Custom`, whose `Debug` text does not
//! show the mesh) adds what defines it in the scene file ([`mesh_source`]): the file's
//! `[surface]` table (kind, path or builtin, scale, translate, normals) and the bytes of
//! the mesh file it names, so another mesh, or the same mesh moved, is another scene (give
//! every shard the mesh at the same relative path: the path is part of the table).
//!
//! `seconds` in the trailer is the shard's render time; a merged image's `sss.seconds` is
//! the sum over the shards (the machine time, as for a slab).

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::format::{
    records_for, tool, units_in, Chunks, Header, Partial, PartialWriter, PayloadShape, Trailer,
    Units,
};
use super::{Kind, ShardError, ShardSpec};
use crate::method::{deserialize_placement, serialize_placement, Method, Placement};
use crate::parallel::Pool;
use crate::render::film::{check_spp, pass_count, Film, PixelSums};
use crate::render::{add_pass, progress_bar, Scene, SceneSurface, PASS_SPP};
use crate::scene::MAX_RESOLUTION;

/// The payload's one section.
pub const SECTION: &str = "film";

/// Bytes of one pixel's sums in the payload: 15 i128 and 6 u64.
pub const PIXEL_BYTES: usize = 15 * 16 + 6 * 8;

/// The name of the units: samples per pixel.
pub const UNITS: &str = "samples per pixel";

/// The `run` object of a render partial: what the merged image and its header depend on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RenderRun {
    /// The scene's name (its file's stem; the EXR's `sss.scene`).
    pub scene: String,
    /// FNV-1a-64 of [`canonical_scene`], 16 hex digits.
    pub scene_hash: String,
    /// The method (`mc`, `hybrid-paper`, `jensen`, …; the EXR's `sss.method`).
    pub method: Method,
    /// The hybrid's source placement (`paper`, `nearest`); `null` for other methods.
    #[serde(
        serialize_with = "serialize_placement",
        deserialize_with = "deserialize_placement"
    )]
    pub placement: Option<Placement>,
    /// The seed.
    pub seed: u64,
    /// Samples per pixel of the whole render.
    pub spp: u32,
    /// Samples per pixel in a pass ([`PASS_SPP`]).
    pub pass_spp: u32,
    /// The most scattering events per eye path.
    pub max_events: u32,
    /// Width and height in pixels.
    pub resolution: [u32; 2],
    /// The hybrid's core depth factor k (`null` for other methods).
    #[serde(default)]
    pub core_depth: Option<f32>,
}

/// FNV-1a-64 over formatted text and bytes, without building the string.
struct Fnv(u64);

impl Fnv {
    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

impl std::fmt::Write for Fnv {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.bytes(s.as_bytes());
        Ok(())
    }
}

/// Writes the canonical description of `scene` (module docs) to `out`: one line per
/// part, the `Debug` text of camera, lights (with occluders), surface, material and render
/// settings. The name is not part of it (it is the run's `scene`).
///
/// # Errors
/// Only those of `out`.
pub fn canonical_scene(scene: &Scene, out: &mut impl std::fmt::Write) -> std::fmt::Result {
    writeln!(out, "camera {:?}", scene.camera)?;
    writeln!(out, "lights {:?}", scene.lights)?;
    writeln!(out, "surface {:?}", scene.surface)?;
    writeln!(out, "material {:?}", scene.material)?;
    writeln!(out, "settings {:?}", scene.settings)
}

/// What defines a mesh surface in the scene file `scene_path`: the `Debug` text of its
/// `[surface]` table (keys sorted), then, if the table names a mesh file (`path`, relative
/// to the working directory as when the scene is loaded), that file's length and bytes.
/// (A built-in mesh is fixed by the tool version, which the merge compares.)
///
/// # Errors
/// A one-line message if the scene or the mesh file cannot be read again.
pub fn mesh_source(scene_path: &Path, out: &mut impl FnMut(&[u8])) -> Result<(), String> {
    let text = std::fs::read_to_string(scene_path)
        .map_err(|e| format!("cannot read scene {}: {e}", scene_path.display()))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e| format!("cannot parse scene {}: {e}", scene_path.display()))?;
    let surface = table.get("surface");
    out(format!("mesh surface {surface:?}\n").as_bytes());
    if let Some(path) = surface.and_then(|s| s.get("path")).and_then(|p| p.as_str()) {
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read mesh {path}: {e}"))?;
        out(format!("mesh file {} bytes\n", bytes.len()).as_bytes());
        out(&bytes);
    }
    Ok(())
}

/// The scene hash: FNV-1a-64 of [`canonical_scene`], and for a mesh surface of
/// [`mesh_source`] (of the scene file `scene_path`).
///
/// # Errors
/// A one-line message if a mesh scene's files cannot be read again.
pub fn scene_hash(scene: &Scene, scene_path: &Path) -> Result<String, String> {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    // Writing to the hasher cannot fail.
    let _ = canonical_scene(scene, &mut h);
    if matches!(scene.surface, SceneSurface::Custom(_)) {
        mesh_source(scene_path, &mut |b| h.bytes(b))?;
    }
    Ok(format!("{:016x}", h.0))
}

/// The run of `scene`, read from `scene_path`.
///
/// # Errors
/// As [`scene_hash`].
pub fn run_of(scene: &Scene, scene_path: &Path) -> Result<RenderRun, String> {
    let s = &scene.settings;
    Ok(RenderRun {
        scene: scene.name.clone(),
        scene_hash: scene_hash(scene, scene_path)?,
        method: s.method,
        placement: s.method.placement(),
        seed: s.seed,
        spp: s.spp,
        pass_spp: PASS_SPP,
        max_events: s.max_events,
        resolution: [scene.camera.width, scene.camera.height],
        core_depth: s.core_depth.or(s.method.core_depth()),
    })
}

/// The canonical command line of the whole run: `sss render SCENE` with every setting
/// explicit (the scene as the shard was given it).
#[must_use]
pub fn canonical_command(scene: &Scene, scene_path: &Path) -> String {
    let s = &scene.settings;
    let mut c = format!(
        "sss render {} --method {}",
        scene_path.display(),
        s.method.name()
    );
    let _ = write!(
        c,
        " --spp {} --seed {} --max-events {}",
        s.spp, s.seed, s.max_events
    );
    if s.transport != crate::render::Transport::default() {
        let _ = write!(c, " --transport {}", s.transport.name());
    }
    if let Some(k) = s.core_depth {
        let _ = write!(c, " --core-depth {k}");
    }
    if s.shadow_roulette != crate::render::ShadowRoulette::default() {
        let _ = write!(c, " --shadow-roulette {}", s.shadow_roulette.floor);
    }
    c
}

/// Bytes of the film record for a `width` × `height` image.
#[must_use]
pub fn record_bytes(width: u32, height: u32) -> u64 {
    u64::from(width) * u64::from(height) * PIXEL_BYTES as u64
}

/// The header of shard `shard` of the render of `scene` (read from `scene_path`).
///
/// # Errors
/// As [`scene_hash`].
pub fn header(scene: &Scene, scene_path: &Path, shard: ShardSpec) -> Result<Header, String> {
    let run = run_of(scene, scene_path)?;
    let spp = u64::from(scene.settings.spp);
    let total = u64::from(pass_count(scene.settings.spp));
    let range = shard.chunks(total);
    let text = serde_json::to_value(&run).unwrap_or_default();
    Ok(Header {
        tool: tool(),
        kind: Kind::Render,
        command: canonical_command(scene, scene_path),
        run_hash: format!("{:016x}", super::fnv1a64(text.to_string().as_bytes())),
        run: text,
        seed: scene.settings.seed,
        shard,
        chunks: Chunks {
            start: range.start,
            end: range.end,
            total,
            size: u64::from(PASS_SPP),
        },
        units: Units {
            name: UNITS.to_string(),
            shard: units_in(&range, spp, u64::from(PASS_SPP)),
            total: spp,
        },
        payload: PayloadShape {
            sections: vec![SECTION.to_string()],
            records: records_for(&Kind::Render, &range),
            record_bytes: record_bytes(scene.camera.width, scene.camera.height),
        },
    })
}

/// Appends pixel `p`'s record (layout in the module docs).
pub fn encode_pixel(p: &PixelSums, out: &mut Vec<u8>) {
    for x in p
        .value
        .iter()
        .chain(&p.value_sq)
        .chain(&p.gloss)
        .chain(&p.directional)
        .chain(&p.diffuse)
    {
        out.extend_from_slice(&x.to_le_bytes());
    }
    for n in [
        p.samples,
        p.paths,
        p.events,
        p.switched,
        p.truncated,
        p.nonfinite,
    ] {
        out.extend_from_slice(&n.to_le_bytes());
    }
}

/// A pixel back from its record (`None` if it has another length).
#[must_use]
pub fn decode_pixel(bytes: &[u8]) -> Option<PixelSums> {
    if bytes.len() != PIXEL_BYTES {
        return None;
    }
    let (wide, narrow) = bytes.split_at(15 * 16);
    let mut sums = wide.chunks_exact(16).map(|w| {
        let mut b = [0; 16];
        b.copy_from_slice(w);
        i128::from_le_bytes(b)
    });
    let mut three = || -> Option<[i128; 3]> { Some([sums.next()?, sums.next()?, sums.next()?]) };
    let (value, value_sq, gloss, directional, diffuse) =
        (three()?, three()?, three()?, three()?, three()?);
    let mut counts = narrow.chunks_exact(8).map(|w| {
        let mut b = [0; 8];
        b.copy_from_slice(w);
        u64::from_le_bytes(b)
    });
    let mut count = || counts.next();
    Some(PixelSums {
        value,
        value_sq,
        gloss,
        directional,
        diffuse,
        samples: count()?,
        paths: count()?,
        events: count()?,
        switched: count()?,
        truncated: count()?,
        nonfinite: count()?,
    })
}

/// Renders shard `shard` of `scene` (read from `scene_path`, named in the header's
/// command) on `pool` and writes its partial to `path`, atomically (see the [module
/// docs](super)). Returns the header and trailer written.
///
/// # Errors
/// [`ShardError::Io`] if the file cannot be written (no file is left under `path`).
pub fn write_partial(
    scene: &Scene,
    scene_path: &Path,
    shard: ShardSpec,
    path: &Path,
    pool: &Pool,
    quiet: bool,
) -> Result<(Header, Trailer), ShardError> {
    let header = header(scene, scene_path, shard).map_err(ShardError::Io)?;
    let mut writer = PartialWriter::create(path, &header)?;
    let started = Instant::now();
    let camera = &scene.camera;
    let settings = &scene.settings;
    let mut film = Film::new(camera.width, camera.height, settings.spp, settings.seed);
    let bar = progress_bar(
        camera.pixels() * header.units.shard,
        settings.method.name(),
        quiet || header.units.shard == 0,
    );
    for pass in header.chunks.range() {
        let pass = u32::try_from(pass).unwrap_or(u32::MAX);
        pool.install(|| add_pass(&mut film, scene, pass, &bar))
            .map_err(|e| ShardError::Io(format!("internal error: cannot add pass {pass}: {e}")))?;
    }
    bar.finish_and_clear();
    if header.payload.records == 1 {
        let mut row = Vec::with_capacity(camera.width as usize * PIXEL_BYTES);
        for pixels in film.pixels.chunks(camera.width.max(1) as usize) {
            row.clear();
            for p in pixels {
                encode_pixel(p, &mut row);
            }
            writer.payload(&row);
        }
    }
    let trailer = Trailer {
        seconds: vec![started.elapsed().as_secs_f64()],
    };
    writer.finish(&trailer)?;
    Ok((header, trailer))
}

/// A merged render: the run, the film of every pass present, and the summed seconds.
#[derive(Clone, Debug)]
pub struct MergedRender {
    /// The run (from the first partial; the set check made them all equal).
    pub run: RenderRun,
    /// The film (all passes, or those of the partials present).
    pub film: Film,
    /// The shards' seconds, summed.
    pub seconds: f64,
}

/// The run of a render partial's header.
///
/// # Errors
/// One line naming what does not parse or fit.
pub fn run_from_description(run: &serde_json::Value) -> Result<RenderRun, String> {
    let r: RenderRun = serde_json::from_value(run.clone())
        .map_err(|e| format!("bad render run description: {e}"))?;
    check_spp(r.spp).map_err(|e| format!("bad render run description: {e}"))?;
    if r.resolution
        .iter()
        .any(|side| !(1..=MAX_RESOLUTION).contains(side))
    {
        return Err(format!(
            "bad render run description: resolution {}x{}, expected 1 to {MAX_RESOLUTION} pixels a side",
            r.resolution[0], r.resolution[1]
        ));
    }
    if r.pass_spp != PASS_SPP {
        return Err(format!(
            "bad render run description: passes of {} samples per pixel, this sss renders passes of {PASS_SPP}",
            r.pass_spp
        ));
    }
    Ok(r)
}

/// Merges render partials already checked by [`super::set::check`] (same run, no
/// overlap), taken in `order`: reads each file again, checks its film and adds it into
/// the merged film (exact: any order gives the same bits). Missing passes are skipped
/// (the caller decides whether an incomplete set may be merged).
///
/// # Errors
/// [`ShardError::Refused`] if a file changed since it was checked or holds a film that
/// does not fit its header; [`ShardError::Io`] if it cannot be read again.
pub fn merge(partials: &[Partial], order: &[usize]) -> Result<MergedRender, ShardError> {
    merge_from(partials, order, |p| Partial::read(&p.path))
}

/// [`merge`], reading each partial again with `reread` (given the partial as checked,
/// without its payload; [`merge`] reads its file). Lets a caller merge partials held in
/// memory.
///
/// # Errors
/// As [`merge`], and whatever `reread` returns.
pub fn merge_from(
    partials: &[Partial],
    order: &[usize],
    mut reread: impl FnMut(&Partial) -> Result<Partial, ShardError>,
) -> Result<MergedRender, ShardError> {
    let first = partials
        .first()
        .ok_or_else(|| ShardError::Refused("cannot merge: no partial files given".to_string()))?;
    let run = run_from_description(&first.header.run)
        .map_err(|e| ShardError::Refused(format!("{}: {e}", first.path.display())))?;
    let [width, height] = run.resolution;
    // The film is allocated only for a layout that a partial holding passes has a film
    // of: then the files' bytes, not a header's claim, bound the memory.
    let layout = record_bytes(width, height);
    if !order.iter().any(|&i| {
        let h = &partials[i].header;
        h.chunks.start < h.chunks.end && h.payload.record_bytes == layout
    }) {
        return Err(ShardError::Refused(format!(
            "{}: cannot merge: no partial holds a film of this render's layout ({width}x{height})",
            first.path.display()
        )));
    }
    let mut film = Film::new(width, height, run.spp, run.seed);
    let mut seconds = 0.0;
    for &i in order {
        let checked = &partials[i];
        let name = checked.path.display();
        let refuse = |m: String| ShardError::Refused(format!("{name}: {m}"));
        let h = &checked.header;
        if h.kind != Kind::Render
            || h.payload.sections != [SECTION]
            || h.payload.record_bytes != record_bytes(width, height)
            || h.chunks.total != u64::from(pass_count(run.spp))
        {
            return Err(refuse(format!(
                "not a partial of this render's layout ({width}x{height}, {} passes)",
                pass_count(run.spp)
            )));
        }
        if checked.trailer.seconds.len() != 1 {
            return Err(refuse(format!(
                "corrupt trailer: {} timings for one render",
                checked.trailer.seconds.len()
            )));
        }
        seconds += checked.trailer.seconds[0];
        if h.chunks.start == h.chunks.end {
            continue;
        }
        let full = reread(checked)?;
        if full.header != *h || full.trailer != checked.trailer {
            return Err(refuse("changed while it was being merged".to_string()));
        }
        let bytes = full
            .record(0, 0)
            .ok_or_else(|| refuse("corrupt payload: no film".to_string()))?;
        let mut part = Film::new(width, height, run.spp, run.seed);
        for (k, (pixel, record)) in part
            .pixels
            .iter_mut()
            .zip(bytes.chunks_exact(PIXEL_BYTES))
            .enumerate()
        {
            *pixel = decode_pixel(record)
                .ok_or_else(|| refuse(format!("corrupt payload: pixel {k}")))?;
            if pixel.samples != h.units.shard {
                return Err(refuse(format!(
                    "corrupt payload: pixel {k} holds {} samples, the shard {}",
                    pixel.samples, h.units.shard
                )));
            }
        }
        part.passes = h
            .chunks
            .range()
            .map(|p| u32::try_from(p).unwrap_or(u32::MAX))
            .collect();
        film.fold(&part)
            .map_err(|e| refuse(format!("cannot add its film: {e}")))?;
    }
    Ok(MergedRender { run, film, seconds })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixels_round_trip_bit_for_bit() {
        let p = PixelSums {
            value: [1, -2, i128::MAX],
            value_sq: [3, 4, 5],
            gloss: [i128::MIN, 0, 7],
            directional: [8, 9, 10],
            diffuse: [11, 12, -13],
            samples: 14,
            paths: 15,
            events: u64::MAX,
            switched: 17,
            truncated: 18,
            nonfinite: 19,
        };
        let mut bytes = Vec::new();
        encode_pixel(&p, &mut bytes);
        assert_eq!(bytes.len(), PIXEL_BYTES);
        assert_eq!(PIXEL_BYTES, 288);
        assert_eq!(decode_pixel(&bytes), Some(p));
        assert_eq!(decode_pixel(&bytes[1..]), None);
    }

    #[test]
    fn the_scene_hash_follows_values_not_text() {
        let text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/wedge.toml"))
                .unwrap();
        let a = crate::scene::parse_scene("a", &text).unwrap();
        let mut b = crate::scene::parse_scene("b", &format!("# a comment\n{text}")).unwrap();
        let hash = |s: &Scene| scene_hash(s, Path::new("unused.toml")).unwrap();
        assert_eq!(hash(&a), hash(&b));
        b.settings.seed += 1;
        assert_ne!(hash(&a), hash(&b));
        let mut c = a.clone();
        c.camera.position.x += 1e-3;
        assert_ne!(hash(&a), hash(&c));
    }

    #[test]
    fn a_mesh_scene_hashes_its_surface_table_and_mesh_file() {
        let dir = std::env::temp_dir().join(format!("sss-scene-hash-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mesh = dir.join("cube.obj");
        let cube = |x: f32| {
            let mut s = String::new();
            for v in 0..8 {
                let c = |bit: i32| if v & bit != 0 { x } else { 0.0 };
                let _ = writeln!(s, "v {} {} {}", c(1), c(2), c(4));
            }
            // Outward-facing triangles (1-based), two per face.
            for f in [
                [1, 3, 4],
                [1, 4, 2],
                [5, 6, 8],
                [5, 8, 7],
                [1, 2, 6],
                [1, 6, 5],
                [3, 7, 8],
                [3, 8, 4],
                [1, 5, 7],
                [1, 7, 3],
                [2, 4, 8],
                [2, 8, 6],
            ] {
                let _ = writeln!(s, "f {} {} {}", f[0], f[1], f[2]);
            }
            s
        };
        let scene_file = dir.join("m.toml");
        // The wedge scene with its [surface] table replaced by the mesh.
        let wedge =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/wedge.toml"))
                .unwrap();
        let text = |translate: &str| {
            let mut out = String::new();
            let mut skip = false;
            for line in wedge.lines() {
                if line.starts_with('[') {
                    skip = line == "[surface]";
                    if skip {
                        let _ = writeln!(
                            out,
                            "[surface]\nkind = \"mesh\"\npath = {:?}\ntranslate = {translate}\n",
                            mesh.display().to_string()
                        );
                    }
                }
                if !skip {
                    let _ = writeln!(out, "{line}");
                }
            }
            out
        };
        std::fs::write(&mesh, cube(1.0)).unwrap();
        std::fs::write(&scene_file, text("[0, 0, -2]")).unwrap();
        if let Err(e) = crate::scene::load_scene(&scene_file) {
            // A build without mesh scenes (E5) has nothing to hash here.
            assert!(
                e.0.contains("not supported") || e.0.contains("unknown field `path`"),
                "{e}"
            );
            return;
        }
        let hash = |obj: &str, translate: &str| {
            std::fs::write(&mesh, obj).unwrap();
            std::fs::write(&scene_file, text(translate)).unwrap();
            let scene = crate::scene::load_scene(&scene_file).unwrap();
            assert!(matches!(scene.surface, SceneSurface::Custom(_)));
            scene_hash(&scene, &scene_file).unwrap()
        };
        let a = hash(&cube(1.0), "[0, 0, -2]");
        assert_eq!(a, hash(&cube(1.0), "[0, 0, -2]"));
        assert_ne!(a, hash(&cube(1.5), "[0, 0, -2]"), "another mesh file");
        assert_ne!(a, hash(&cube(1.0), "[0, 0, -3]"), "the mesh moved");
        let _ = std::fs::remove_dir_all(dir);
    }
}
