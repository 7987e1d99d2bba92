//! The sampler and table parts of the workload: everything below the walks, over fixed
//! grids of inputs (edges included), each output hashed by its bit pattern.

use sss_kernel::dipole::{
    sample_source_radius, source_ccdf, source_cdf, source_radius_pdf, source_ring, source_term,
    source_total, Dipole, DipolePair, DipoleTerm, RadiusSample,
};
use sss_kernel::flight::{free_flight_pdf, invert_free_flight, sample_free_flight, transmittance};
use sss_kernel::frame::{unit_or_z, Frame};
use sss_kernel::fresnel::{
    boundary_mismatch, diffuse_reflectance_exact, diffuse_reflectance_fit, fresnel_dielectric,
    fresnel_transmittance, reflect, refract,
};
use sss_kernel::geometry::{HalfSpace, Slab, Surface, SurfacePoint, Wedge};
use sss_kernel::hybrid::{
    isotropic_source_position, isotropic_weight, rda, IsotropicSource, SourcePlacement, SwitchRule,
};
use sss_kernel::lambert_w::{lambert_w0, wright_omega};
use sss_kernel::phase::{
    hg_eval, hg_eval_from_ends, hg_eval_one_minus_cos, hg_pdf, invert_hg_cos, invert_hg_from_ends,
    sample_hg, sample_hg_cos, G_LIMIT, XI_MAX,
};
use sss_kernel::rng::{mix64, stream, stream_state, unit_f32, unit_f64};
use sss_kernel::walk::refract_in;
use sss_kernel::{DiffuseFresnel, Medium, MediumError, MediumParameter, Rng, Vec3};

use crate::hash::{canonical_bits_f32, Hasher};
use crate::media::{medium_or_hash_error, MEDIA};

/// Seeds of the sampler parts' random inputs (distinct from the walks' seeds).
const SAMPLER_SEED: u64 = 0x0005_EED0_0000_0001;

/// The anisotropies every HG function is evaluated at: both signs, the small-|g| and the
/// |g| → 1 regimes of method §2, and the clamp limit.
pub const G_GRID: [f32; 17] = [
    -G_LIMIT, -0.999_999, -0.999, -0.9, -0.5, -0.1, -1e-3, -1e-7, 0.0, 1e-7, 1e-3, 0.1, 0.3, 0.5,
    0.9, 0.999, 0.999_999,
];

/// Calls `f` with the ξ grid: 0, the largest ξ, k/64 (dyadic), (k + 0.3)/64 (not dyadic)
/// and 32 draws of `unit_f32` from a fixed stream: 161 values in [0, 1).
fn for_each_xi(mut f: impl FnMut(f32)) {
    f(0.0);
    f(XI_MAX);
    for k in 1..64_u16 {
        f(f32::from(k) / 64.0);
    }
    for k in 0..64_u16 {
        f((f32::from(k) + 0.3) / 64.0);
    }
    let mut rng = stream(SAMPLER_SEED, 0);
    for _ in 0..32 {
        f(unit_f32(&mut rng));
    }
}

/// A coarse ξ grid for the two-dimensional samplers: 0, k/8 and the largest ξ.
const XI_COARSE: [f32; 10] = [
    0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 0.99, XI_MAX,
];

/// Direction-like vectors, unit and not (the walks feed unit ones; the rest exercise the
/// normalisation and the +z fallback).
fn test_vectors() -> [Vec3; 10] {
    [
        Vec3::Z,
        Vec3::NEG_Z,
        Vec3::X,
        Vec3::new(0.0, -1.0, 0.0),
        Vec3::new(1.0, 2.0, 3.0),
        Vec3::new(-0.3, 0.1, -0.9),
        Vec3::new(1e-20, -3e-21, 2e-20),
        Vec3::new(3e30, 1e30, -2e30),
        Vec3::ZERO,
        Vec3::new(0.577_350_3, 0.577_350_3, -0.577_350_3),
    ]
}

/// Part `rng`: SplitMix64 mixing, stream states, the first raw outputs and unit floats of
/// several streams (method §8).
pub fn part_rng(h: &mut Hasher) {
    for seed in [0_u64, 1, 0x5eed, 0x0123_4567_89ab_cdef, u64::MAX] {
        for index in [0_u64, 1, 2, 1000, u64::MAX] {
            h.u64(mix64(seed ^ index));
            for word in stream_state(seed, index) {
                h.u64(word);
            }
            let mut rng = stream(seed, index);
            for _ in 0..4 {
                h.u64(rng.next_u64());
            }
            for _ in 0..4 {
                h.u32(rng.next_u32());
            }
            for _ in 0..8 {
                h.f32(unit_f32(&mut rng));
                h.f64(unit_f64(&mut rng));
            }
        }
    }
}

/// Part `phase`: the HG cosine sampler and its inverse and pdf over the (g, ξ) grid, and
/// the direction sampler around several incoming directions (method §2).
pub fn part_phase(h: &mut Hasher) {
    for &g in &G_GRID {
        for_each_xi(|xi| {
            let s = sample_hg_cos(g, xi);
            h.f32(s.cos_theta);
            h.f32(s.one_minus_cos);
            h.f32(s.one_plus_cos);
            h.f32(s.sin2_theta);
            h.f32(hg_eval_from_ends(g, s.one_minus_cos, s.one_plus_cos));
            h.f32(hg_eval_one_minus_cos(g, s.one_minus_cos));
            h.f32(hg_eval(g, s.cos_theta));
            h.f32(invert_hg_from_ends(g, s.one_minus_cos, s.one_plus_cos));
            h.f32(invert_hg_cos(g, s.cos_theta));
        });
    }
    // Out-of-domain inputs are clamped, never NaN.
    for g in [f32::NAN, f32::INFINITY, -1.0, 1.0, 2.0] {
        for xi in [f32::NAN, -1.0, -0.0, 0.5, 1.0, 7.0] {
            let s = sample_hg_cos(g, xi);
            h.f32(s.cos_theta);
            h.f32(s.sin2_theta);
            h.f32(hg_eval(g, xi));
        }
    }
    let vectors = test_vectors();
    for &g in &G_GRID {
        for &incoming in &vectors {
            for &xi1 in &XI_COARSE {
                for xi2 in [0.0, 0.3, 0.5, 0.77, XI_MAX] {
                    let s = sample_hg(g, incoming, xi1, xi2);
                    h.vec3(s.direction);
                    h.f32(s.cos_theta);
                    h.f32(s.pdf);
                    h.f32(hg_pdf(g, incoming, s.direction));
                }
            }
        }
    }
}

/// Part `flight`: free-flight distances and their transmittance, pdf and inverse
/// (method §3), for several σt including an invalid one.
pub fn part_flight(h: &mut Hasher) {
    for sigma_t in [1e-3_f32, 0.1, 1.0, 2.5, 100.0, 1e6, 0.0, -1.0] {
        for_each_xi(|xi| {
            let t = sample_free_flight(sigma_t, xi);
            h.f32(t);
            h.f32(invert_free_flight(sigma_t, t));
            h.f32(transmittance(sigma_t, t));
            h.f32(free_flight_pdf(sigma_t, t));
        });
        h.f32(sample_free_flight(sigma_t, 1.0));
        h.f32(sample_free_flight(sigma_t, f32::NAN));
        h.f32(transmittance(sigma_t, -1.0));
        h.f32(free_flight_pdf(sigma_t, -1.0));
    }
}

/// Part `frame`: unit vectors and the Duff et al. orthonormal frames (method §2).
pub fn part_frame(h: &mut Hasher) {
    let vectors = test_vectors();
    for &v in &vectors {
        h.vec3(unit_or_z(v));
        let frame = Frame::from_direction_or_z(v);
        h.vec3(frame.tangent);
        h.vec3(frame.bitangent);
        h.vec3(frame.normal);
        for &w in &vectors {
            h.vec3(frame.to_world(w));
            h.vec3(frame.to_local(w));
        }
    }
    h.vec3(unit_or_z(Vec3::new(f32::NAN, 0.0, 1.0)));
    h.vec3(unit_or_z(Vec3::new(f32::INFINITY, 0.0, 1.0)));
}

/// The relative indices the Fresnel functions are evaluated at.
const ETA_GRID: [f32; 12] = [
    0.5,
    0.75,
    0.769_230_8,
    0.9,
    1.0,
    1.1,
    1.3,
    1.33,
    1.4,
    1.5,
    2.0,
    3.0,
];

/// Part `fresnel`: exact Fresnel over an (η, cos θ) grid, refraction and reflection, the
/// F_dr fit and exact integral, and A (method §4).
pub fn part_fresnel(h: &mut Hasher) {
    for &eta in &ETA_GRID {
        for k in 0..=64_u16 {
            let cos_i = f32::from(k) / 64.0;
            let terms = fresnel_dielectric(eta, cos_i);
            h.f32(terms.reflectance);
            h.f32(terms.cos_t);
            h.f32(fresnel_transmittance(eta, cos_i));
        }
        for cos_i in [1e-6_f32, 1e-3, 0.999_999, f32::NAN, -0.5, 1.5] {
            let terms = fresnel_dielectric(eta, cos_i);
            h.f32(terms.reflectance);
            h.f32(terms.cos_t);
        }
        let fit = diffuse_reflectance_fit(eta);
        let exact = diffuse_reflectance_exact(eta);
        h.f32(fit);
        h.f32(exact);
        h.f32(boundary_mismatch(fit));
        h.f32(boundary_mismatch(exact));
        for &v in &test_vectors() {
            let d = unit_or_z(v);
            h.vec3(reflect(d, Vec3::Z));
            match refract(d, Vec3::Z, eta) {
                Some(t) => h.vec3(t),
                None => h.u32(0xdead),
            }
            let r = refract_in(d, Vec3::Z, eta);
            h.vec3(r.direction);
            h.f32(r.transmittance);
            h.f32(r.specular);
        }
    }
    for eta in [f32::NAN, 0.0, -1.0, f32::INFINITY] {
        h.f32(fresnel_dielectric(eta, 0.5).reflectance);
        h.f32(diffuse_reflectance_fit(eta));
        h.f32(diffuse_reflectance_exact(eta));
    }
    h.f32(boundary_mismatch(f32::NAN));
    h.f32(boundary_mismatch(2.0));
}

fn parameter_code(p: MediumParameter) -> u32 {
    match p {
        MediumParameter::SigmaA => 1,
        MediumParameter::SigmaS => 2,
        MediumParameter::G => 3,
        MediumParameter::Eta => 4,
        MediumParameter::CoreDepthFactor => 5,
    }
}

/// Hashes a medium error: its kind, the parameter and the value.
pub fn hash_medium_error(h: &mut Hasher, e: MediumError) {
    match e {
        MediumError::Invalid { parameter, value } => {
            h.u32(0xe001);
            h.u32(parameter_code(parameter));
            // The rejected input, echoed: its bits, NaN canonicalised but not counted as
            // a NaN output.
            h.u32(canonical_bits_f32(value));
        }
        MediumError::ZeroExtinction => h.u32(0xe002),
        MediumError::Overflow => h.u32(0xe003),
    }
}

/// Hashes every derived quantity of a medium (method §1).
pub fn hash_medium(h: &mut Hasher, m: &Medium) {
    h.f32(m.sigma_a());
    h.f32(m.sigma_s());
    h.f32(m.g());
    h.f32(m.eta());
    h.u32(match m.diffuse_fresnel() {
        DiffuseFresnel::Fit => 0,
        DiffuseFresnel::Exact => 1,
    });
    h.f32(m.sigma_t());
    h.f32(m.albedo());
    h.f32(m.reduced_sigma_s());
    h.f32(m.reduced_sigma_t());
    h.f32(m.reduced_albedo());
    h.f32(m.mean_free_path());
    h.f32(m.transport_mfp());
    h.f32(m.diffusion_coefficient());
    h.f32(m.sigma_tr());
    h.f32(m.diffuse_fresnel_reflectance());
    h.f32(m.boundary_a());
    h.f32(m.core_depth_factor());
    h.f32(m.core_depth());
}

/// Part `medium`: the derived quantities of the media, their variants, and the errors of
/// invalid ones.
pub fn part_medium(h: &mut Hasher) {
    for spec in &MEDIA {
        let Some(m) = medium_or_hash_error(h, spec) else {
            continue;
        };
        hash_medium(h, &m);
        match m.with_diffuse_fresnel(DiffuseFresnel::Exact) {
            Ok(e) => hash_medium(h, &e),
            Err(e) => hash_medium_error(h, e),
        }
        for k in [0.5_f32, 2.0, 0.0, f32::NAN] {
            match m.with_core_depth_factor(k) {
                Ok(e) => hash_medium(h, &e),
                Err(e) => hash_medium_error(h, e),
            }
        }
    }
    let invalid: [(f32, f32, f32, f32); 8] = [
        (f32::NAN, 1.0, 0.0, 1.0),
        (-1.0, 1.0, 0.0, 1.0),
        (0.1, f32::INFINITY, 0.0, 1.0),
        (0.1, 1.0, 1.0, 1.0),
        (0.1, 1.0, 0.0, 0.0),
        (0.0, 0.0, 0.0, 1.0),
        (3e38, 3e38, 0.0, 1.0),
        (0.0, 1e-40, 0.0, 1.0),
    ];
    for (a, s, g, eta) in invalid {
        match Medium::new(a, s, g, eta) {
            Ok(m) => hash_medium(h, &m),
            Err(e) => hash_medium_error(h, e),
        }
    }
}

/// The radii of the dipole tables: 0, then 1e-3 growing by 5/4 per step to about 84.
fn for_each_radius(mut f: impl FnMut(f32)) {
    f(0.0);
    let mut r = 1e-3_f32;
    for _ in 0..52 {
        f(r);
        r *= 1.25;
    }
}

fn term_code(t: DipoleTerm) -> u32 {
    match t {
        DipoleTerm::Real => 0,
        DipoleTerm::Virtual => 1,
    }
}

fn hash_radius_sample(h: &mut Hasher, s: &RadiusSample) {
    h.f32(s.radius);
    h.f32(s.pdf);
    h.f32(s.area_pdf);
    h.u32(term_code(s.term));
}

/// Hashes a unit-power dipole pair's table: densities, rings, CDFs, and radius samples
/// over the full ξ grid (`fine`) or the coarse one (the sampler's f64 Wright ω inversion
/// is the costliest call of the workload on a soft-float f64 target).
fn hash_pair(h: &mut Hasher, pair: &DipolePair, fine: bool) {
    h.f64(pair.sigma_tr());
    h.f64(pair.z_r());
    h.f64(pair.z_v());
    h.f64(pair.p_real());
    h.f64(pair.p_virtual());
    h.f64(pair.total());
    let mut previous = 0.0_f64;
    for_each_radius(|r| {
        let r = f64::from(r);
        h.f64(pair.eval(r));
        h.f64(pair.ring(previous, r));
        h.f64(pair.cdf(r));
        h.f64(pair.ccdf(r));
        h.f64(pair.area_pdf(r));
        h.f64(pair.radius_pdf(r));
        h.f64(pair.invert_radius(r, DipoleTerm::Real));
        h.f64(pair.invert_radius(r, DipoleTerm::Virtual));
        previous = r;
    });
    h.f64(pair.ring(previous, f64::INFINITY));
    if fine {
        for &xi_term in &[0.0, 0.3, 0.7, XI_MAX] {
            for_each_xi(|xi| hash_radius_sample(h, &pair.sample_radius(xi_term, xi)));
        }
    } else {
        for &xi_term in &[0.3, XI_MAX] {
            for &xi in &XI_COARSE {
                hash_radius_sample(h, &pair.sample_radius(xi_term, xi));
            }
        }
    }
}

/// Part `dipole`: the Jensen dipole tables of the media (R_d, ring integrals, totals, the
/// exact radial sampler), the corrected pairs R_da at several depths, and the single
/// source terms at their edges (method §5–6).
pub fn part_dipole(h: &mut Hasher) {
    for spec in &MEDIA {
        let Some(m) = medium_or_hash_error(h, spec) else {
            continue;
        };
        for variant in [DiffuseFresnel::Fit, DiffuseFresnel::Exact] {
            let m = match m.with_diffuse_fresnel(variant) {
                Ok(m) => m,
                Err(e) => {
                    hash_medium_error(h, e);
                    continue;
                }
            };
            let dipole = Dipole::new(&m);
            h.f64(dipole.reduced_albedo());
            h.f64(dipole.four_a_d());
            h.f64(dipole.rd_total());
            let mut previous = 0.0_f32;
            for_each_radius(|r| {
                h.f32(dipole.rd(r));
                h.f64(dipole.rd_ring(previous, r));
                previous = r;
            });
            h.f64(dipole.rd_ring(previous, f32::INFINITY));
            h.f64(dipole.rd_ring(0.0, f32::INFINITY));
            for &xi_term in &XI_COARSE {
                for &xi_radius in &XI_COARSE {
                    hash_radius_sample(h, &dipole.sample_radius(xi_term, xi_radius));
                }
            }
            hash_pair(h, dipole.pair(), variant == DiffuseFresnel::Fit);
            let mfp = m.transport_mfp();
            for k in [1e-6_f32, 0.1, 1.0, 3.0, 10.0] {
                let z = k * mfp;
                hash_pair(h, &dipole.corrected(z), false);
                for_each_radius(|r| h.f32(rda(&dipole, r, z)));
            }
        }
    }
    // The single terms at their edges: σtr = 0, z = 0, deep sources, huge and invalid
    // arguments.
    let sigmas = [0.0_f64, 0.1, 1.0, 10.0, 1e3, 1e300, f64::INFINITY, f64::NAN];
    let depths = [0.0_f64, 1e-9, 0.5, 1.0, 30.0, 1e20, 1e300, -1.0];
    for &s in &sigmas {
        for &z in &depths {
            h.f64(source_total(s, z));
            for r in [0.0_f64, 1e-3, 1.0, 10.0, 1e10, f64::INFINITY, f64::NAN] {
                h.f64(source_term(s, z, r));
                h.f64(source_cdf(s, z, r));
                h.f64(source_ccdf(s, z, r));
                h.f64(source_radius_pdf(s, z, r));
                h.f64(source_ring(s, z, r, 2.0 * r + 1.0));
            }
            for u in [0.0_f64, 1e-300, 1e-9, 0.25, 0.5, 0.999, 1.0, 2.0, f64::NAN] {
                h.f64(sample_source_radius(s, z, u));
            }
        }
    }
}

/// Part `lambert`: the Wright omega function and W₀ over their whole range (method §5).
pub fn part_lambert(h: &mut Hasher) {
    let edges = [
        f64::NEG_INFINITY,
        -1000.0,
        -745.5,
        -745.0,
        -708.0,
        -100.0,
        -40.000_001,
        -40.0,
        -10.0,
        -2.000_001,
        -2.0,
        -1.0,
        -0.5,
        0.0,
        0.5,
        1.0,
        1.000_001,
        1.26,
        2.0,
        10.0,
        100.0,
        1e10,
        1e100,
        1e300,
        f64::MAX,
        f64::INFINITY,
    ];
    for &c in &edges {
        h.f64(wright_omega(c));
        h.f64(lambert_w0(c.abs()));
    }
    // The documented NaN results (ω(NaN), W₀ of a negative or NaN argument) are checked as
    // NaN without hashing a NaN.
    h.bool(wright_omega(f64::NAN).is_nan());
    h.bool(lambert_w0(-1.0).is_nan());
    h.bool(lambert_w0(f64::NAN).is_nan());
    for k in -300..=300_i32 {
        let c = f64::from(k) * 0.173;
        h.f64(wright_omega(c));
        h.f64(lambert_w0(c * c));
    }
    let mut rng = stream(SAMPLER_SEED, 1);
    for _ in 0..256 {
        let c = (unit_f64(&mut rng) - 0.5) * 2000.0;
        h.f64(wright_omega(c));
        h.f64(lambert_w0(unit_f64(&mut rng) * 100.0));
    }
}

fn hash_surface_point(h: &mut Hasher, p: &SurfacePoint) {
    h.vec3(p.point);
    h.vec3(p.normal);
    h.f32(p.distance);
}

fn hash_surface<S: Surface>(h: &mut Hasher, surface: &S) {
    let points = [
        Vec3::ZERO,
        Vec3::new(1.0, 0.0, -0.1),
        Vec3::new(2.0, 0.5, -0.3),
        Vec3::new(5.0, -1.0, -1.0),
        Vec3::new(0.3, 0.2, -2.0),
        Vec3::new(10.0, 3.0, -2.5),
    ];
    for &p in &points {
        for &v in &test_vectors() {
            let d = unit_or_z(v);
            for t_max in [0.5_f32, 10.0, f32::MAX] {
                match surface.intersect(p, d, t_max) {
                    Some(hit) => hash_surface_point(h, &hit),
                    None => h.u32(0xface),
                }
            }
        }
        for radius in [0.0_f32, 0.1, 1.0, 3.0] {
            h.bool(surface.ball_is_free(p, radius));
        }
        hash_surface_point(h, &surface.closest_point(p));
    }
}

/// Part `hybrid`: the analytic surfaces' queries, the switch rule, p_iso, w_iso and both
/// source placements (method §6).
pub fn part_hybrid(h: &mut Hasher) {
    hash_surface(h, &HalfSpace);
    hash_surface(h, &Slab::new(2.0));
    hash_surface(h, &Slab::new(f32::NAN));
    match Wedge::new(0.3) {
        Ok(w) => hash_surface(h, &w),
        Err(e) => h.f32(e.opening_angle),
    }
    for angle in [1.2_f32, 0.0, core::f32::consts::PI, f32::NAN] {
        match Wedge::new(angle) {
            Ok(w) => hash_surface(h, &w),
            Err(e) => h.u32(canonical_bits_f32(e.opening_angle)),
        }
    }
    let mut rule = SwitchRule::new();
    for (k, in_core) in [false, true, false, true, true, true, false, true, true]
        .into_iter()
        .enumerate()
    {
        if k == 5 {
            rule.boundary();
        }
        h.bool(rule.event(in_core));
        h.bool(rule.previous_in_core());
    }
    let Some(m) = medium_or_hash_error(h, &MEDIA[1]) else {
        return;
    };
    let dipole = Dipole::new(&m);
    let entry = SurfacePoint {
        point: Vec3::new(1.0, 0.0, 0.0),
        normal: Vec3::Z,
        distance: 0.0,
    };
    let wedge = Wedge::new(0.3);
    for &v in &test_vectors() {
        let s = unit_or_z(v);
        let p = isotropic_source_position(Vec3::new(1.5, 0.2, -2.0), s, m.transport_mfp());
        h.vec3(p);
        let w = isotropic_weight(0.75, m.reduced_albedo());
        h.f32(w);
        for placement in [SourcePlacement::Paper, SourcePlacement::Nearest] {
            let mut sources = [None, None];
            sources[0] = Some(IsotropicSource::place(
                placement, &HalfSpace, &m, p, entry, w, 7,
            ));
            if let Ok(wedge) = &wedge {
                sources[1] = Some(IsotropicSource::place(placement, wedge, &m, p, entry, w, 7));
            }
            for source in sources.iter().flatten() {
                h.vec3(source.position);
                h.vec3(source.centre);
                h.vec3(source.normal);
                h.f32(source.depth);
                h.f32(source.weight);
                h.u32(source.events);
                let pair = source.dipole(&dipole);
                h.f64(pair.total());
                h.f64(pair.eval(0.5));
            }
        }
    }
}
