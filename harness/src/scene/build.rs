//! Validation of a scene file into a [`Scene`]: every error one line naming the file,
//! the bad value and what was expected.

// NaN handling is deliberate: `!(x > 0.0)` is true for NaN, which is the point.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use sss_kernel::geometry::{HalfSpace, Slab, Wedge};
use sss_kernel::{Medium, Vec3};

use super::file::{
    CameraFile, LightFile, MaterialFile, OccluderFile, RenderFile, Rgb, SceneFile, SurfaceFile,
};
use super::{shadow_roulette, MAX_RESOLUTION};
use crate::mesh::{builtin, Mesh};
use crate::method::Method;
use crate::render::film::check_spp;
use crate::render::geometry::SceneSurface;
use crate::render::material::{preset, preset_names, PRESET_ETA};
use crate::render::mesh_geometry::MeshGeometry;
use crate::render::{
    Camera, Gloss, Light, Lights, Material, Occluder, Projection, RenderSettings, Scene,
};

/// The smallest span and the largest reach from the origin of a mesh surface after its
/// scale and translation, in scene units: their squares, which the geometric queries
/// compare, stay normal f32 numbers (about 1.2e-38 to 3.4e38).
pub const MESH_SPAN: (f32, f32) = (1e-18, 1e18);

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

pub(super) fn build(name: &str, file: SceneFile) -> Result<Scene, String> {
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
    // A scale or translation can overflow the coordinates or collapse the triangles:
    // the surface the walk sees is the transformed one.
    mesh.validate(name).map_err(|e| {
        bad(
            name,
            format!("mesh after surface scale = {scale:e} and translate = {translate:?}: {e}"),
        )
    })?;
    // Squared lengths must stay normal f32 numbers for the geometric queries: the mesh
    // spans at least MESH_SPAN.0 and reaches at most MESH_SPAN.1 from the origin.
    let bounds = mesh.bounds();
    let span = bounds.diagonal();
    let reach = bounds.min.abs().max(bounds.max.abs()).max_element();
    if !(span >= MESH_SPAN.0 && reach <= MESH_SPAN.1) {
        return Err(bad(
            name,
            format!(
                "mesh after surface scale = {scale:e} and translate = {translate:?} spans {span:e} units and reaches {reach:e} from the origin: expected a span of at least {:e} and a reach of at most {:e} units",
                MESH_SPAN.0, MESH_SPAN.1
            ),
        ));
    }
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

fn settings(name: &str, r: &RenderFile) -> Result<RenderSettings, String> {
    let d = RenderSettings::default();
    let method = r
        .method
        .unwrap_or(d.method)
        .accepted_in("render method", &Method::RENDERED)
        .map_err(|e| bad(name, e))?;
    let method = r.placement.map_or(method, |p| method.with_placement(p));
    let spp = r.spp.unwrap_or(d.spp);
    check_spp(spp).map_err(|e| {
        bad(
            name,
            format!("invalid render {}", e.trim_start_matches("invalid ")),
        )
    })?;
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
    let transport = r.transport.unwrap_or(d.transport);
    let core_depth = r
        .core_depth
        .map(crate::method::check_core_depth)
        .transpose()
        .map_err(|e| bad(name, format!("invalid render {e}")))?;
    Ok(RenderSettings {
        method,
        spp,
        seed: r.seed.unwrap_or(d.seed),
        max_events,
        shadow_roulette,
        transport,
        core_depth,
    })
}
