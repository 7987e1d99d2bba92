//! The C ABI called from Rust, through the rlib: the fixed layouts of its value types,
//! walks on several threads at once and a walk started from inside a callback (no global
//! state, nothing locked), each giving the bits of the kernel's own walk.

use std::ffi::c_void;
use std::mem::{align_of, size_of};
use std::ptr;

use sss_capi::*;
use sss_kernel::geometry::{HalfSpace, Slab};
use sss_kernel::hybrid::SourcePlacement;
use sss_kernel::walk::{photon_walk, Method, PathStart, WalkConfig};
use sss_kernel::{rng, Medium};

#[test]
fn value_types_have_fixed_layouts() {
    // The layouts of the header's value types, the same on every target: part of the ABI.
    let sizes = [
        (
            "SssVec3",
            size_of::<SssVec3>(),
            12,
            align_of::<SssVec3>(),
            4,
        ),
        (
            "SssSurfacePoint",
            size_of::<SssSurfacePoint>(),
            28,
            align_of::<SssSurfacePoint>(),
            4,
        ),
        (
            "SssMedium",
            size_of::<SssMedium>(),
            24,
            align_of::<SssMedium>(),
            4,
        ),
        (
            "SssMediumError",
            size_of::<SssMediumError>(),
            12,
            align_of::<SssMediumError>(),
            4,
        ),
        (
            "SssMediumDerived",
            size_of::<SssMediumDerived>(),
            48,
            align_of::<SssMediumDerived>(),
            4,
        ),
        (
            "SssStream",
            size_of::<SssStream>(),
            32,
            align_of::<SssStream>(),
            8,
        ),
        (
            "SssRadiusSample",
            size_of::<SssRadiusSample>(),
            16,
            align_of::<SssRadiusSample>(),
            4,
        ),
        (
            "SssDipolePair",
            size_of::<SssDipolePair>(),
            72,
            align_of::<SssDipolePair>(),
            8,
        ),
        (
            "SssWalkConfig",
            size_of::<SssWalkConfig>(),
            20,
            align_of::<SssWalkConfig>(),
            4,
        ),
        (
            "SssPathStart",
            size_of::<SssPathStart>(),
            44,
            align_of::<SssPathStart>(),
            4,
        ),
        (
            "SssRefraction",
            size_of::<SssRefraction>(),
            20,
            align_of::<SssRefraction>(),
            4,
        ),
        (
            "SssIsotropicSource",
            size_of::<SssIsotropicSource>(),
            48,
            align_of::<SssIsotropicSource>(),
            4,
        ),
        (
            "SssLightSample",
            size_of::<SssLightSample>(),
            16,
            align_of::<SssLightSample>(),
            4,
        ),
        (
            "SssLedger",
            size_of::<SssLedger>(),
            48,
            align_of::<SssLedger>(),
            8,
        ),
        (
            "SssWalkSummary",
            size_of::<SssWalkSummary>(),
            64,
            align_of::<SssWalkSummary>(),
            8,
        ),
        (
            "SssEyeSummary",
            size_of::<SssEyeSummary>(),
            80,
            align_of::<SssEyeSummary>(),
            8,
        ),
    ];
    for (name, size, expected_size, align, expected_align) in sizes {
        assert_eq!((size, align), (expected_size, expected_align), "{name}");
    }
    // Callback tables: a u32 size and pointers, so their sizes scale with the pointer.
    let p = size_of::<*const c_void>();
    assert_eq!(
        size_of::<SssSurface>(),
        3 * 4 + 4 * p + if p == 8 { 4 } else { 0 }
    );
    assert_eq!(size_of::<SssTally>(), p + 6 * p);
    assert_eq!(size_of::<SssEyeCallbacks>(), 8 + 4 * p);
}

fn medium() -> SssMedium {
    let mut m = SssMedium {
        sigma_a: 0.0,
        sigma_s: 0.0,
        g: 0.0,
        eta: 0.0,
        core_depth_factor: 0.0,
        diffuse_fresnel: 0,
    };
    // SAFETY: `m` is a live local, written by the call.
    let status = unsafe { sss_medium_new(0.05, 1.95, 0.5, 1.3, &mut m, ptr::null_mut()) };
    assert_eq!(status, SSS_OK);
    m
}

fn built_in(kind: u32, parameter: f32) -> SssSurface {
    SssSurface {
        size: size_of::<SssSurface>() as u32,
        kind,
        parameter,
        user: ptr::null_mut(),
        intersect: None,
        ball_is_free: None,
        closest_point: None,
    }
}

fn config(method: u32) -> SssWalkConfig {
    let mut c = SssWalkConfig {
        method: 0,
        absorption: 0,
        max_events: 0,
        roulette_threshold: 0.0,
        roulette_survival: 0.0,
    };
    // SAFETY: `c` is a live local, written by the call.
    assert_eq!(unsafe { sss_walk_config_default(method, &mut c) }, SSS_OK);
    c
}

fn pencil_beam(eta: f32) -> SssPathStart {
    let (start, _) = PathStart::pencil_beam(eta);
    SssPathStart {
        entry: SssSurfacePoint {
            point: start.entry.point.into(),
            normal: start.entry.normal.into(),
            distance: 0.0,
        },
        direction: start.direction.into(),
        weight: start.weight,
    }
}

/// One photon through the C ABI: its summary and the stream's next output.
fn walk_through_c(
    surface: &SssSurface,
    method: u32,
    seed: u64,
    index: u64,
) -> (SssWalkSummary, u64) {
    let (m, c, s) = (medium(), config(method), pencil_beam(1.3));
    let mut stream = SssStream::default();
    let mut out = SssWalkSummary::default();
    // SAFETY: every pointer is to a live local or argument; no callbacks.
    unsafe {
        assert_eq!(sss_stream_init(seed, index, &mut stream), SSS_OK);
        let status = sss_photon_walk(&m, surface, &c, &s, ptr::null(), &mut stream, &mut out);
        assert_eq!(status, SSS_OK);
        (out, sss_stream_next_u64(&mut stream))
    }
}

/// The same photon through the kernel's Rust API on the slab of thickness 1.5.
fn walk_in_rust(method: Method, seed: u64, index: u64) -> (u32, f64, f64, u64) {
    use sss_kernel::Rng;
    let m = Medium::new(0.05, 1.95, 0.5, 1.3).unwrap();
    let (start, _) = PathStart::pencil_beam(m.eta());
    let mut g = rng::stream(seed, index);
    let s = photon_walk(
        &m,
        &Slab::new(1.5),
        &WalkConfig::with_method(method),
        &start,
        &mut (),
        &mut g,
    );
    (s.events, s.ledger.exited, s.ledger.dipole, g.next_u64())
}

#[test]
fn walks_on_many_threads_give_the_bits_of_one() {
    let photons = 256_u64;
    let results: Vec<Vec<(SssWalkSummary, u64)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..4_u64)
            .map(|t| {
                scope.spawn(move || {
                    // Each thread its own description of the same slab (the struct holds a
                    // `user` pointer, so Rust does not share it across threads).
                    let surface = built_in(SSS_SURFACE_SLAB, 1.5);
                    (0..photons)
                        .filter(|i| i % 4 == t)
                        .map(|i| walk_through_c(&surface, SSS_METHOD_HYBRID_NEAREST, 9, i))
                        .collect()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (t, walks) in results.iter().enumerate() {
        for (k, (summary, next)) in walks.iter().enumerate() {
            let i = (4 * k + t) as u64;
            let rust = walk_in_rust(Method::Hybrid(SourcePlacement::Nearest), 9, i);
            let c = (
                summary.events,
                summary.ledger.exited,
                summary.ledger.dipole,
                *next,
            );
            assert_eq!(c, rust, "photon {i}");
        }
    }
}

/// A tally whose exit callback runs a whole photon walk of its own through the C ABI.
struct Nested {
    inner: Vec<(SssWalkSummary, u64)>,
}

unsafe extern "C" fn exit_runs_a_walk(user: *mut c_void, _: SssVec3, _: SssVec3, _: f32) {
    // SAFETY: `user` is the `Nested` that the test passed, alive for the walk.
    let nested = unsafe { &mut *user.cast::<Nested>() };
    let surface = built_in(SSS_SURFACE_HALF_SPACE, 0.0);
    let index = nested.inner.len() as u64;
    nested
        .inner
        .push(walk_through_c(&surface, SSS_METHOD_MONTE_CARLO, 5, index));
}

#[test]
fn a_walk_inside_a_callback_is_the_walk_outside() {
    let mut nested = Nested { inner: vec![] };
    let tally = SssTally {
        size: size_of::<SssTally>() as u32,
        user: (&mut nested as *mut Nested).cast(),
        on_exit: Some(exit_runs_a_walk),
        on_switch: None,
        on_absorb: None,
        on_roulette: None,
        on_truncate: None,
    };
    let (m, c, s) = (medium(), config(SSS_METHOD_MONTE_CARLO), pencil_beam(1.3));
    let surface = built_in(SSS_SURFACE_HALF_SPACE, 0.0);
    let mut exits = 0;
    for i in 0..64 {
        let mut stream = SssStream::default();
        let mut out = SssWalkSummary::default();
        // SAFETY: every pointer is to a live local; the callback's `user` is `nested`,
        // which outlives the walk and is not touched by this function meanwhile.
        unsafe {
            sss_stream_init(3, i, &mut stream);
            let status = sss_photon_walk(&m, &surface, &c, &s, &tally, &mut stream, &mut out);
            assert_eq!(status, SSS_OK);
        }
        exits += u32::from(out.outcome == SSS_OUTCOME_EXITED);
    }
    assert!(exits > 10, "{exits} exits");
    assert_eq!(nested.inner.len(), exits as usize);
    for (i, inner) in nested.inner.iter().enumerate() {
        let outside = walk_through_c(&surface, SSS_METHOD_MONTE_CARLO, 5, i as u64);
        assert_eq!(*inner, outside, "nested walk {i}");
    }
    // And the half-space through the C ABI is the kernel's.
    let m = Medium::new(0.05, 1.95, 0.5, 1.3).unwrap();
    let (start, _) = PathStart::pencil_beam(m.eta());
    let mut g = rng::stream(5, 0);
    let rust = photon_walk(
        &m,
        &HalfSpace,
        &WalkConfig::default(),
        &start,
        &mut (),
        &mut g,
    );
    assert_eq!(nested.inner[0].0.events, rust.events);
    assert_eq!(nested.inner[0].0.ledger.exited, rust.ledger.exited);
}
