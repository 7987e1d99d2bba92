//! Scenes in TOML: camera, lights, occluders, surface, material and render settings,
//! parsed with serde and validated into a [`render::Scene`](crate::render::Scene).
//!
//! Every error is one line naming the file, the bad value and what was expected (TOML
//! syntax errors name the line). Unknown keys are errors, so a typo cannot pass
//! silently. An example with every key:
//!
//! ```toml
//! [camera]
//! kind = "pinhole"            # or "orthographic" (position, direction, up, width)
//! position = [0, 2, 18]
//! look_at = [0, 0, 0]
//! up = [0, 1, 0]
//! fov_deg = 26                # horizontal field of view
//! resolution = [256, 256]     # box pixel filter
//!
//! [[light]]
//! kind = "point"              # radiant intensity I [W/sr], scalar or [r, g, b]
//! position = [8, 10, 12]
//! intensity = 300
//!
//! [[light]]
//! kind = "directional"        # propagation direction, irradiance E [W/m²]
//! direction = [0, -1, 0]
//! irradiance = 1.0
//!
//! [[occluder]]                # blocks light rays only, never camera rays
//! kind = "half_plane"         # or "parallelogram" (corner, u, v), or "grid"
//! origin = [0, 0, 5]          #   (corner, u, v, cells = [nu, nv], bar = 0.2)
//! normal = [0, 0, 1]
//! inward = [-1, 0, 0]
//!
//! [surface]
//! kind = "halfspace"          # or "slab" (thickness), "wedge" (angle_deg), or "mesh":
//!                             #   path = "out/meshes/bunny.obj" (OBJ/PLY/OFF, relative to
//!                             #   the working directory) or builtin = "bunny"; scale
//!                             #   (about the origin, default 1), translate = [x, y, z],
//!                             #   normals = "flat", distance = "exact" (the BVH's
//!                             #   exact core test and closest point) or "vertices"
//!                             #   (the paper's nearest-vertex k-d tree, for comparison)
//!
//! [material]
//! preset = "marble"           # Jensen et al. 2001 (mm⁻¹, η = 1.3, g = 0), or give
//! mm_per_unit = 1.0           #   sigma_a, sigma_s (scalar or [r, g, b]), g, eta
//! ks = 0.5                    # Phong gloss weight (times F_r) and exponent
//! exponent = 80
//!
//! [render]
//! method = "hybrid"           # mc | hybrid | jensen | jensen-at-entry
//! placement = "paper"         # or "nearest" (hybrid)
//! spp = 16
//! seed = 1
//! max_events = 100000
//! shadow_roulette = 0.1       # transmittance floor of the shadow rays' (unbiased)
//!                             #   Russian roulette; 0 = exact connections
//! transport = "exact"         # at eta = 1: light through the medium is attenuated and
//!                             #   paths that leave it may re-enter; "straight": the
//!                             #   medium blocks light, a path that leaves ends
//! ```
//!
//! A preset's σ are per millimetre; `mm_per_unit` (default 1) is the length of one scene
//! unit in mm, so σ_scene = σ_mm · mm_per_unit. `eta` may override the preset's 1.3.

// NaN handling is deliberate: `!(x > 0.0)` is true for NaN, which is the point.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::path::Path;

use serde::Deserialize;
use sss_kernel::geometry::{HalfSpace, Slab, Wedge};
use sss_kernel::hybrid::SourcePlacement;
use sss_kernel::{Medium, Vec3};

use crate::mesh::{builtin, Mesh};
use crate::render::geometry::SceneSurface;
use crate::render::material::{preset, preset_names, PRESET_ETA};
use crate::render::mesh_geometry::MeshGeometry;
use crate::render::{
    Camera, Gloss, Light, Lights, Material, Occluder, Projection, RenderMethod, RenderSettings,
    Scene, ShadowRoulette, SingleScatter, Transport,
};

/// The largest accepted image side in pixels.
pub const MAX_RESOLUTION: u32 = 16_384;

/// A scalar or an RGB triple.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Rgb {
    /// The same value in every channel.
    Scalar(f64),
    /// One value per channel.
    Triple([f64; 3]),
}

impl Rgb {
    fn channels(self) -> [f64; 3] {
        match self {
            Self::Scalar(v) => [v; 3],
            Self::Triple(t) => t,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    camera: CameraFile,
    #[serde(default, rename = "light")]
    lights: Vec<LightFile>,
    #[serde(default, rename = "occluder")]
    occluders: Vec<OccluderFile>,
    surface: SurfaceFile,
    material: MaterialFile,
    #[serde(default)]
    render: RenderFile,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum CameraFile {
    Pinhole {
        position: [f64; 3],
        look_at: [f64; 3],
        #[serde(default = "default_up")]
        up: [f64; 3],
        fov_deg: f64,
        resolution: [u32; 2],
    },
    Orthographic {
        position: [f64; 3],
        direction: [f64; 3],
        #[serde(default = "default_up")]
        up: [f64; 3],
        width: f64,
        resolution: [u32; 2],
    },
}

fn default_up() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum LightFile {
    Point {
        position: [f64; 3],
        intensity: Rgb,
    },
    Directional {
        direction: [f64; 3],
        irradiance: Rgb,
    },
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum OccluderFile {
    Parallelogram {
        corner: [f64; 3],
        u: [f64; 3],
        v: [f64; 3],
    },
    HalfPlane {
        origin: [f64; 3],
        normal: [f64; 3],
        inward: [f64; 3],
    },
    Grid {
        corner: [f64; 3],
        u: [f64; 3],
        v: [f64; 3],
        cells: [u32; 2],
        bar: f64,
    },
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum SurfaceFile {
    #[serde(alias = "half_space")]
    Halfspace,
    Slab {
        thickness: f64,
    },
    Wedge {
        angle_deg: f64,
    },
    Mesh {
        path: Option<String>,
        builtin: Option<String>,
        #[serde(default = "default_scale")]
        scale: f64,
        #[serde(default)]
        translate: [f64; 3],
        #[serde(default = "default_normals")]
        normals: String,
        distance: Option<String>,
    },
}

fn default_scale() -> f64 {
    1.0
}

fn default_normals() -> String {
    "flat".to_string()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialFile {
    preset: Option<String>,
    mm_per_unit: Option<f64>,
    sigma_a: Option<Rgb>,
    sigma_s: Option<Rgb>,
    g: Option<f64>,
    eta: Option<f64>,
    #[serde(default)]
    ks: f64,
    #[serde(default = "default_exponent")]
    exponent: f64,
}

fn default_exponent() -> f64 {
    50.0
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RenderFile {
    method: Option<String>,
    placement: Option<String>,
    spp: Option<u32>,
    seed: Option<u64>,
    max_events: Option<u32>,
    shadow_roulette: Option<f64>,
    transport: Option<String>,
}

/// A one-line error with the file's name in front.
fn bad(file: &str, message: impl std::fmt::Display) -> String {
    format!("{file}: {message}")
}

fn finite(file: &str, name: &str, v: f64) -> Result<f32, String> {
    let f = v as f32;
    if v.is_finite() && f.is_finite() {
        Ok(f)
    } else {
        Err(bad(
            file,
            format!("invalid {name} = {v}: expected a finite number"),
        ))
    }
}

fn vec3(file: &str, name: &str, v: [f64; 3]) -> Result<Vec3, String> {
    Ok(Vec3::new(
        finite(file, name, v[0])?,
        finite(file, name, v[1])?,
        finite(file, name, v[2])?,
    ))
}

fn unit(file: &str, name: &str, v: [f64; 3]) -> Result<Vec3, String> {
    vec3(file, name, v)?.try_normalize().ok_or_else(|| {
        bad(
            file,
            format!("invalid {name} = {v:?}: expected a non-zero direction"),
        )
    })
}

fn non_negative_rgb(file: &str, name: &str, v: Rgb) -> Result<[f32; 3], String> {
    let c = v.channels();
    let mut out = [0.0; 3];
    for k in 0..3 {
        if !(c[k].is_finite() && c[k] >= 0.0 && (c[k] as f32).is_finite()) {
            return Err(bad(
                file,
                format!("invalid {name} = {}: expected a finite number >= 0", c[k]),
            ));
        }
        out[k] = c[k] as f32;
    }
    Ok(out)
}

fn resolution(file: &str, r: [u32; 2]) -> Result<(u32, u32), String> {
    for v in r {
        if !(1..=MAX_RESOLUTION).contains(&v) {
            return Err(bad(
                file,
                format!(
                    "invalid resolution = [{}, {}]: expected sides from 1 to {MAX_RESOLUTION}",
                    r[0], r[1]
                ),
            ));
        }
    }
    Ok((r[0], r[1]))
}

/// The line (1-based) of byte `offset` in `text`.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Parses and validates a scene from TOML `text`; `name` labels errors and headers.
///
/// # Errors
/// A one-line message naming the bad value (or the TOML line) and what was expected.
pub fn parse_scene(name: &str, text: &str) -> Result<Scene, String> {
    let file: SceneFile = toml::from_str(text).map_err(|e| {
        let message = e.message().replace('\n', " ");
        match e.span() {
            Some(span) => bad(
                name,
                format!("line {}: {}", line_of(text, span.start), message.trim()),
            ),
            None => bad(name, message.trim()),
        }
    })?;
    build(name, file)
}

/// Reads, parses and validates the scene file at `path`.
///
/// # Errors
/// A one-line message: unreadable file, TOML error, or invalid value.
pub fn load_scene(path: &Path) -> Result<Scene, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read scene {}: {e}", path.display()))?;
    let mut scene = parse_scene(&path.display().to_string(), &text)?;
    scene.name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scene")
        .to_string();
    Ok(scene)
}

fn build(name: &str, file: SceneFile) -> Result<Scene, String> {
    let camera = match file.camera {
        CameraFile::Pinhole {
            position,
            look_at,
            up,
            fov_deg,
            resolution: r,
        } => {
            if !(fov_deg.is_finite() && fov_deg > 0.0 && fov_deg < 180.0) {
                return Err(bad(
                    name,
                    format!("invalid camera fov_deg = {fov_deg}: expected degrees strictly between 0 and 180"),
                ));
            }
            let (w, h) = resolution(name, r)?;
            let p = vec3(name, "camera position", position)?;
            let target = vec3(name, "camera look_at", look_at)?;
            Camera::new(
                p,
                target - p,
                vec3(name, "camera up", up)?,
                Projection::Pinhole {
                    tan_half_fov: (fov_deg.to_radians() / 2.0).tan() as f32,
                },
                w,
                h,
            )
        }
        CameraFile::Orthographic {
            position,
            direction,
            up,
            width,
            resolution: r,
        } => {
            if !(width.is_finite() && width > 0.0) {
                return Err(bad(
                    name,
                    format!("invalid camera width = {width}: expected a length > 0"),
                ));
            }
            let (w, h) = resolution(name, r)?;
            Camera::new(
                vec3(name, "camera position", position)?,
                vec3(name, "camera direction", direction)?,
                vec3(name, "camera up", up)?,
                Projection::Orthographic {
                    width: width as f32,
                },
                w,
                h,
            )
        }
    }
    .ok_or_else(|| {
        bad(
            name,
            "invalid camera: the view direction must be non-zero and not parallel to up",
        )
    })?;

    let mut lights = Vec::new();
    for l in file.lights {
        lights.push(match l {
            LightFile::Point {
                position,
                intensity,
            } => Light::Point {
                position: vec3(name, "light position", position)?,
                intensity: non_negative_rgb(name, "light intensity", intensity)?,
            },
            LightFile::Directional {
                direction,
                irradiance,
            } => Light::Directional {
                direction: unit(name, "light direction", direction)?,
                irradiance: non_negative_rgb(name, "light irradiance", irradiance)?,
            },
        });
    }
    let mut occluders = Vec::new();
    for o in file.occluders {
        occluders.push(match o {
            OccluderFile::Parallelogram { corner, u, v } => {
                let (u, v) = (vec3(name, "occluder u", u)?, vec3(name, "occluder v", v)?);
                if !(u.cross(v).length_squared() > 0.0) {
                    return Err(bad(name, "invalid occluder: u and v must span a parallelogram"));
                }
                Occluder::Parallelogram {
                    corner: vec3(name, "occluder corner", corner)?,
                    u,
                    v,
                }
            }
            OccluderFile::HalfPlane {
                origin,
                normal,
                inward,
            } => {
                let normal = unit(name, "occluder normal", normal)?;
                let inward = unit(name, "occluder inward", inward)?;
                let inward = (inward - normal * inward.dot(normal))
                    .try_normalize()
                    .ok_or_else(|| bad(name, "invalid occluder inward: expected a direction not parallel to normal"))?;
                Occluder::HalfPlane {
                    origin: vec3(name, "occluder origin", origin)?,
                    normal,
                    inward,
                }
            }
            OccluderFile::Grid {
                corner,
                u,
                v,
                cells,
                bar,
            } => {
                let (u, v) = (vec3(name, "occluder u", u)?, vec3(name, "occluder v", v)?);
                if !(u.cross(v).length_squared() > 0.0) {
                    return Err(bad(name, "invalid occluder: u and v must span a parallelogram"));
                }
                if cells[0] == 0 || cells[1] == 0 {
                    return Err(bad(name, format!("invalid occluder cells = [{}, {}]: expected integers >= 1", cells[0], cells[1])));
                }
                if !(bar.is_finite() && bar > 0.0 && bar < 1.0) {
                    return Err(bad(name, format!("invalid occluder bar = {bar}: expected a fraction strictly between 0 and 1")));
                }
                Occluder::Grid {
                    corner: vec3(name, "occluder corner", corner)?,
                    u,
                    v,
                    cells,
                    bar: bar as f32,
                }
            }
        });
    }

    let surface = match file.surface {
        SurfaceFile::Halfspace => SceneSurface::HalfSpace(HalfSpace),
        SurfaceFile::Slab { thickness } => {
            if !(thickness.is_finite() && thickness > 0.0 && (thickness as f32).is_finite()) {
                return Err(bad(
                    name,
                    format!("invalid surface thickness = {thickness}: expected a length > 0"),
                ));
            }
            SceneSurface::Slab(Slab::new(thickness as f32))
        }
        SurfaceFile::Wedge { angle_deg } => {
            if !(angle_deg.is_finite() && angle_deg > 0.0 && angle_deg < 180.0) {
                return Err(bad(name, format!("invalid surface angle_deg = {angle_deg}: expected degrees strictly between 0 and 180")));
            }
            SceneSurface::Wedge(
                Wedge::new(angle_deg.to_radians() as f32).map_err(|e| bad(name, e))?,
            )
        }
        SurfaceFile::Mesh {
            path,
            builtin,
            scale,
            translate,
            normals,
            distance,
        } => mesh_surface(
            name,
            path.as_deref(),
            builtin.as_deref(),
            scale,
            translate,
            &normals,
            distance.as_deref().unwrap_or("exact"),
        )?,
    };

    let material = material(name, &file.material)?;
    let settings = settings(name, &file.render)?;
    Ok(Scene {
        name: name.to_string(),
        camera,
        lights: Lights { lights, occluders },
        surface,
        material,
        settings,
    })
}

/// `kind = "mesh"`: a mesh file (OBJ/PLY/OFF, a relative path from the working
/// directory) or a built-in asset, validated and oriented outward, then scaled about the
/// origin and translated; flat (per-triangle) normals.
fn mesh_surface(
    name: &str,
    path: Option<&str>,
    builtin: Option<&str>,
    scale: f64,
    translate: [f64; 3],
    normals: &str,
    distance: &str,
) -> Result<SceneSurface, String> {
    let nearest_vertex = match distance {
        "exact" => false,
        "vertices" => true,
        other => {
            return Err(bad(
                name,
                format!(
                    "invalid surface distance = \"{other}\": expected \"exact\" or \"vertices\""
                ),
            ))
        }
    };
    if normals != "flat" {
        return Err(bad(
            name,
            format!("invalid surface normals = \"{normals}\": expected \"flat\""),
        ));
    }
    if !(scale.is_finite() && scale > 0.0 && (scale as f32).is_finite() && (scale as f32) > 0.0) {
        return Err(bad(
            name,
            format!("invalid surface scale = {scale}: expected a number > 0"),
        ));
    }
    let translation = vec3(name, "surface translate", translate)?;
    let mut mesh = match (path, builtin) {
        (Some(p), None) => {
            Mesh::load(p)
                .map_err(|e| bad(name, format!("mesh: {e}")))?
                .mesh
        }
        (None, Some("bunny")) => {
            builtin::try_bunny().map_err(|e| bad(name, format!("built-in mesh: {e}")))?
        }
        (None, Some(other)) => {
            return Err(bad(
                name,
                format!("unknown surface builtin = \"{other}\": expected \"bunny\""),
            ))
        }
        _ => {
            return Err(bad(
                name,
                "invalid mesh surface: give exactly one of path and builtin",
            ))
        }
    };
    mesh.transform(scale as f32, translation);
    let geometry = if nearest_vertex {
        MeshGeometry::with_vertex_distance(&mesh)
    } else {
        MeshGeometry::new(&mesh)
    };
    Ok(geometry.into_scene_surface())
}

fn material(name: &str, m: &MaterialFile) -> Result<Material, String> {
    let (sigma_a, sigma_s, g, eta) = match &m.preset {
        Some(p) => {
            if m.sigma_a.is_some() || m.sigma_s.is_some() || m.g.is_some() {
                return Err(bad(
                    name,
                    "invalid material: give either preset or sigma_a, sigma_s and g, not both",
                ));
            }
            let preset = preset(p).ok_or_else(|| {
                bad(
                    name,
                    format!(
                        "unknown material preset \"{p}\": expected one of {}",
                        preset_names()
                    ),
                )
            })?;
            let scale = m.mm_per_unit.unwrap_or(1.0);
            if !(scale.is_finite() && scale > 0.0) {
                return Err(bad(
                    name,
                    format!("invalid material mm_per_unit = {scale}: expected a length > 0"),
                ));
            }
            let a = preset.sigma_a.map(|v| f64::from(v) * scale);
            let s = preset.sigma_s_reduced.map(|v| f64::from(v) * scale);
            (a, s, 0.0, m.eta.unwrap_or(f64::from(PRESET_ETA)))
        }
        None => {
            if m.mm_per_unit.is_some() {
                return Err(bad(
                    name,
                    "invalid material: mm_per_unit applies to a preset only",
                ));
            }
            let a = m
                .sigma_a
                .ok_or_else(|| bad(name, "material needs sigma_a (or a preset)"))?;
            let s = m
                .sigma_s
                .ok_or_else(|| bad(name, "material needs sigma_s (or a preset)"))?;
            (
                a.channels(),
                s.channels(),
                m.g.unwrap_or(0.0),
                m.eta.unwrap_or(1.0),
            )
        }
    };
    let narrow = |what: &str, v: f64| -> Result<f32, String> {
        let f = v as f32;
        if v.is_finite() && !f.is_finite() {
            Err(bad(
                name,
                format!("invalid material {what} = {v:e}: expected a magnitude below 3.4e38"),
            ))
        } else {
            Ok(f)
        }
    };
    let mut media = Vec::with_capacity(3);
    for c in 0..3 {
        let medium = Medium::new(
            narrow("sigma_a", sigma_a[c])?,
            narrow("sigma_s", sigma_s[c])?,
            narrow("g", g)?,
            narrow("eta", eta)?,
        )
        .map_err(|e| bad(name, format!("material: {e}")))?;
        media.push(medium);
    }
    if !(m.ks.is_finite() && m.ks >= 0.0) {
        return Err(bad(
            name,
            format!(
                "invalid material ks = {}: expected a finite number >= 0",
                m.ks
            ),
        ));
    }
    if !(m.exponent.is_finite() && m.exponent >= 0.0 && m.exponent <= 1e6) {
        return Err(bad(
            name,
            format!(
                "invalid material exponent = {}: expected a number from 0 to 1e6",
                m.exponent
            ),
        ));
    }
    Ok(Material::new(
        [media[0], media[1], media[2]],
        Gloss {
            ks: m.ks as f32,
            exponent: m.exponent as f32,
        },
    ))
}

/// The method named `method` (mc | hybrid | jensen | jensen-at-entry) with `placement`
/// (paper | nearest; hybrid only).
///
/// # Errors
/// A one-line message for an unknown name.
pub fn method_from_names(method: &str, placement: &str) -> Result<RenderMethod, String> {
    let placement = match placement {
        "paper" => SourcePlacement::Paper,
        "nearest" => SourcePlacement::Nearest,
        other => {
            return Err(format!(
                "unknown placement \"{other}\": expected paper or nearest"
            ))
        }
    };
    match method {
        "mc" => Ok(RenderMethod::MonteCarlo),
        "hybrid" => Ok(RenderMethod::Hybrid(placement)),
        "jensen" => Ok(RenderMethod::Jensen(SingleScatter::Connected)),
        "jensen-at-entry" => Ok(RenderMethod::Jensen(SingleScatter::AtEntry)),
        other => Err(format!(
            "unknown method \"{other}\": expected mc, hybrid, jensen or jensen-at-entry"
        )),
    }
}

/// The shadow-ray roulette with transmittance floor `floor`.
///
/// # Errors
/// `invalid shadow_roulette = X: expected a number in [0, 1)`.
pub fn shadow_roulette(floor: f64) -> Result<ShadowRoulette, String> {
    ShadowRoulette::new(floor as f32)
        .filter(|_| floor.is_finite())
        .ok_or_else(|| format!("invalid shadow_roulette = {floor}: expected a number in [0, 1)"))
}

/// The transport named `name`.
///
/// # Errors
/// `unknown transport "X": expected exact or straight`.
pub fn transport(name: &str) -> Result<Transport, String> {
    match name {
        "exact" => Ok(Transport::Exact),
        "straight" => Ok(Transport::Straight),
        other => Err(format!(
            "unknown transport \"{other}\": expected exact or straight"
        )),
    }
}

fn settings(name: &str, r: &RenderFile) -> Result<RenderSettings, String> {
    let d = RenderSettings::default();
    let method = method_from_names(
        r.method.as_deref().unwrap_or("hybrid"),
        r.placement.as_deref().unwrap_or("paper"),
    )
    .map_err(|e| bad(name, e))?;
    let spp = r.spp.unwrap_or(d.spp);
    if spp == 0 {
        return Err(bad(
            name,
            "invalid render spp = 0: expected an integer >= 1",
        ));
    }
    let max_events = r.max_events.unwrap_or(d.max_events);
    if max_events == 0 {
        return Err(bad(
            name,
            "invalid render max_events = 0: expected an integer >= 1",
        ));
    }
    let shadow_roulette = match r.shadow_roulette {
        None => d.shadow_roulette,
        Some(floor) => shadow_roulette(floor).map_err(|e| bad(name, e))?,
    };
    let transport = match r.transport.as_deref() {
        None => d.transport,
        Some(t) => transport(t).map_err(|e| bad(name, e))?,
    };
    Ok(RenderSettings {
        method,
        spp,
        seed: r.seed.unwrap_or(d.seed),
        max_events,
        shadow_roulette,
        transport,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[camera]
kind = "orthographic"
position = [0, 0, 10]
direction = [0, 0, -1]
width = 5
resolution = [8, 4]

[[light]]
kind = "point"
position = [0, 0, 100]
intensity = 10000

[[occluder]]
kind = "half_plane"
origin = [0, 0, 5]
normal = [0, 0, 1]
inward = [-1, 0, 0]

[surface]
kind = "halfspace"

[material]
sigma_a = 0.01
sigma_s = [0.99, 0.99, 0.99]

[render]
method = "mc"
spp = 4
"#;

    #[test]
    fn a_good_scene_parses() {
        let s = parse_scene("t.toml", GOOD).unwrap();
        assert_eq!((s.camera.width, s.camera.height), (8, 4));
        assert_eq!(s.settings.method, RenderMethod::MonteCarlo);
        assert!(s.material.grey);
        assert_eq!(s.lights.occluders.len(), 1);
    }

    #[test]
    fn presets_scale_by_mm_per_unit() {
        let text = GOOD.replace(
            "sigma_a = 0.01\nsigma_s = [0.99, 0.99, 0.99]",
            "preset = \"Skimmilk\"\nmm_per_unit = 10",
        );
        let s = parse_scene("t.toml", &text).unwrap();
        assert!((s.material.media[0].sigma_a() - 0.014).abs() < 1e-6);
        assert!((s.material.media[2].sigma_s() - 19.0).abs() < 1e-4);
        assert_eq!(s.material.media[0].eta(), 1.3);
        assert!(!s.material.grey);
    }

    #[test]
    fn bad_scenes_give_one_line_errors() {
        let cases = [
            (GOOD.replace("sigma_a = 0.01", "sigma_a = -0.01"), "sigma_a"),
            (GOOD.replace("sigma_a = 0.01", "sigma_a = nan"), "sigma_a"),
            (GOOD.replace("spp = 4", "spp = 0"), "spp"),
            (
                GOOD.replace("kind = \"halfspace\"", "kind = \"torus\""),
                "line",
            ),
            (GOOD.replace("width = 5", "width = 5\nzoom = 2"), "zoom"),
            (
                GOOD.replace(
                    "sigma_a = 0.01\nsigma_s = [0.99, 0.99, 0.99]",
                    "preset = \"jelly\"",
                ),
                "jelly",
            ),
            (GOOD.replace("method = \"mc\"", "method = \"pt\""), "pt"),
            ("[camera".to_string(), "line 1"),
        ];
        for (text, needle) in cases {
            let e = parse_scene("t.toml", &text).unwrap_err();
            assert!(!e.contains('\n'), "{e}");
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }
}
