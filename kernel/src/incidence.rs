//! Sampling the incidence point x_i on the surface around a centre c (method §7), the way
//! pbrt-v3's `SeparableBSSRDF::Sample_Sp` / `Pdf_Sp` do, with the exact radial profile of
//! the dipole pair (method §5.4). The host answers the probes through
//! [`ProbeSurface`]; nothing is allocated.
//!
//! 1. Pick a projection axis in the frame (method §2.6) around the outward normal at c:
//!    the normal with probability ½, each tangent with ¼ ([`AXIS_PROBABILITY`]).
//! 2. Sample r exactly from the profile ([`DipolePair::sample_radius_only`]) and φ
//!    uniformly; the disc point is c + r (cos φ · v_x + sin φ · v_y) in the plane through c
//!    perpendicular to the axis. A radius r ≥ r_max ([`profile_reach`]) gives no sample.
//! 3. Cast a probe segment along the axis through the disc point, bounded by the sphere of
//!    radius r_max around c: from disc + axis·h to disc − axis·h, h = sqrt(r_max² − r²).
//!    Its crossings go into a [`HitBuffer`], which orders them by distance from the
//!    segment's start (so the choice depends on the geometry only, not on the host's
//!    traversal order) and keeps at most [`MAX_PROBE_HITS`](crate::geometry::MAX_PROBE_HITS).
//! 4. Choose one of the N crossings kept uniformly (index ⌊ξN⌋, clamped); none gives no
//!    sample.
//! 5. Weight by the one-sample multiple-importance density over the three axes with the
//!    balance heuristic, i.e. the mixture density (method §7.2):
//!    `pdf(x_i) = Σ_a P(a) · area_pdf(r_a) · |n_i · a| / N_a`, with r_a the distance from
//!    c to x_i projected along axis a and N_a the number of crossings kept on the probe
//!    along a through x_i. The chosen axis's N_a is the probe's own; the other two are
//!    probed through x_i.
//!
//! **Capacity rule (method §7.3).** A probe with more than [`MAX_PROBE_HITS`](crate::geometry::MAX_PROBE_HITS) crossings
//! keeps the [`MAX_PROBE_HITS`](crate::geometry::MAX_PROBE_HITS) nearest to its start (the end at +axis·h) and drops the
//! rest; x_i is chosen among the kept ones only. The density uses the same rule, so that
//! it stays the exact density of what is sampled: N_a counts the kept crossings, and on a
//! truncated probe an axis's term counts only if x_i is among the kept ones, that is, if
//! its distance from the probe's start is at most the farthest kept crossing's (at that
//! boundary, rounding decides). A point that no axis keeps is never sampled and its share
//! of the integral is lost; [`IncidenceSampler::truncated_probes`] counts the probes that
//! were cut, so a renderer can tell whether that ever happens.
//!
//! **Choice (hit counts):** pbrt-v3 divides every axis's term by the hit count of the
//! probe that was cast; here each axis's own count N_a is used, which is the exact density
//! of the procedure. On a plane only the normal axis finds crossings and N = 1, so the
//! density is ½ · area_pdf(r): exact sampling with probability ½, no sample otherwise, the
//! same expectation as [`crate::walk::PlanarHandoff`].
//!
//! **Choice (r_max):** the radius where each term's complementary CDF falls to
//! [`PROFILE_TAIL`] = 1e-4 (the larger of the real and virtual terms), found by the exact
//! inverse CDF. The profile mass beyond it, at most 1e-4 of the total, is dropped (pbrt-v3
//! uses the 0.999 quantile).

use glam::Vec3;
use rand_core::Rng;

use crate::dipole::{sample_source_radius, DipolePair};
use crate::frame::Frame;
use crate::geometry::{HitBuffer, ProbeSurface, SurfacePoint};
use crate::rng::unit_f32;

/// The profile's tail mass beyond r_max: 1e-4 (method §7.3; module docs).
pub const PROFILE_TAIL: f64 = 1e-4;

/// The probabilities of the three projection axes, in the order normal, tangent,
/// bitangent: ½, ¼, ¼ (method §7.1).
pub const AXIS_PROBABILITY: [f64; 3] = [0.5, 0.25, 0.25];

/// r_max of a profile (method §7.3): the larger of the real and virtual terms' radii at
/// which the term's complementary CDF is [`PROFILE_TAIL`], by the exact inverse of
/// method §5.4. In the profile's length unit; finite and ≥ 0 for a valid pair.
#[must_use]
pub fn profile_reach(pair: &DipolePair) -> f64 {
    let s = pair.sigma_tr();
    sample_source_radius(s, pair.z_r(), PROFILE_TAIL).max(sample_source_radius(
        s,
        pair.z_v(),
        PROFILE_TAIL,
    ))
}

/// A sampled incidence point with its density per unit surface area (method §7.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IncidenceSample {
    /// x_i with its outward unit normal (`distance` as the probe reported it: the
    /// parameter along the probe segment).
    pub point: SurfacePoint,
    /// The MIS density per unit area (module docs), finite and > 0; in 1/length².
    pub pdf: f64,
    /// ‖x_i − c‖, the distance at which the profile is evaluated; in length units.
    pub distance: f64,
}

/// The axes of the frame around `normal`, in the order normal, tangent, bitangent.
fn axes(normal: Vec3) -> [Vec3; 3] {
    let frame = Frame::from_normal(normal);
    [frame.normal, frame.tangent, frame.bitangent]
}

/// The incidence-point sampler of method §7, with two inline [`HitBuffer`]s (about 3.6 KB
/// in all, no allocation) and counters of the probes it cast.
///
/// One sampler serves any number of samples, one at a time; a renderer keeps one per
/// thread. Its state between calls is only the counters, so reusing it does not change a
/// result.
#[derive(Clone, Debug, Default)]
pub struct IncidenceSampler {
    hits: HitBuffer,
    recount: HitBuffer,
    probes: u64,
    truncated_probes: u64,
}

impl IncidenceSampler {
    /// A sampler with empty buffers and zero counters.
    #[must_use]
    pub const fn new() -> Self {
        Self {
            hits: HitBuffer::new(),
            recount: HitBuffer::new(),
            probes: 0,
            truncated_probes: 0,
        }
    }

    /// Probe segments cast since the sampler was made (or its counters reset): the
    /// sampling probe of every [`Self::sample`] that reaches step 3 and every probe of a
    /// density evaluation. Saturating.
    #[must_use]
    pub const fn probes(&self) -> u64 {
        self.probes
    }

    /// How many of [`Self::probes`] had more than [`MAX_PROBE_HITS`](crate::geometry::MAX_PROBE_HITS) crossings and were
    /// cut by the capacity rule (module docs). Saturating.
    #[must_use]
    pub const fn truncated_probes(&self) -> u64 {
        self.truncated_probes
    }

    /// Sets both counters to zero.
    pub fn reset_counters(&mut self) {
        self.probes = 0;
        self.truncated_probes = 0;
    }

    /// Casts the probe from `a` to `b` into `buffer` (cleared first) and counts it.
    fn cast<S: ProbeSurface + ?Sized>(
        surface: &S,
        a: Vec3,
        b: Vec3,
        buffer: &mut HitBuffer,
        probes: &mut u64,
        truncated: &mut u64,
    ) {
        buffer.clear();
        surface.segment_hits(a, b, buffer);
        *probes = probes.saturating_add(1);
        if buffer.is_truncated() {
            *truncated = truncated.saturating_add(1);
        }
    }

    /// Samples x_i around `centre` (outward unit `normal` there) from `profile` (module
    /// docs, method §7.1–7.2). Lengths in the profile's unit.
    ///
    /// Always draws five ξ (axis, term, radius, φ, hit), so the stream advances the same
    /// way whether or not a point is found. `None` if r ≥ r_max, the probe finds no
    /// crossing, or the density is not finite and > 0.
    pub fn sample<S: ProbeSurface + ?Sized, R: Rng + ?Sized>(
        &mut self,
        surface: &S,
        centre: Vec3,
        normal: Vec3,
        profile: &DipolePair,
        rng: &mut R,
    ) -> Option<IncidenceSample> {
        let xi_axis = unit_f32(rng);
        let (xi_term, xi_radius) = (unit_f32(rng), unit_f32(rng));
        let xi_phi = unit_f32(rng);
        let xi_hit = unit_f32(rng);

        let [n, t, b] = axes(normal);
        let (chosen, axis, vx, vy) = if xi_axis < 0.5 {
            (0, n, t, b)
        } else if xi_axis < 0.75 {
            (1, t, b, n)
        } else {
            (2, b, n, t)
        };
        let r_max = profile_reach(profile);
        let r = f64::from(profile.sample_radius_only(xi_term, xi_radius));
        if !(r < r_max) {
            return None;
        }
        let (sin_phi, cos_phi) = libm::sincosf(core::f32::consts::TAU * xi_phi);
        let rf = r as f32;
        let disc = centre + vx * (rf * cos_phi) + vy * (rf * sin_phi);
        let half = libm::sqrt(r_max * r_max - r * r) as f32;
        Self::cast(
            surface,
            disc + axis * half,
            disc - axis * half,
            &mut self.hits,
            &mut self.probes,
            &mut self.truncated_probes,
        );
        let count = self.hits.len();
        if count == 0 {
            return None;
        }
        let k = ((xi_hit * count as f32) as usize).min(count - 1);
        // `k < count`: `get` only keeps the code free of a panic path.
        let x_i = *self.hits.hits().get(k)?;
        // The chosen axis's probe passes through x_i and keeps it: its count is N_a.
        let pdf = self.density(
            surface,
            centre,
            normal,
            profile,
            &x_i,
            Some((chosen, count)),
        );
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(IncidenceSample {
            point: x_i,
            pdf,
            distance: f64::from((x_i.point - centre).length()),
        })
    }

    /// The MIS density per unit area (1/length²) of sampling `x_i` (a surface point with
    /// its outward unit normal) around `centre` with outward unit `normal` from `profile`
    /// (module docs): each axis's term with its own probe's kept count, under the capacity
    /// rule. 0 where no axis can reach x_i. Casts up to three probes.
    pub fn pdf<S: ProbeSurface + ?Sized>(
        &mut self,
        surface: &S,
        centre: Vec3,
        normal: Vec3,
        profile: &DipolePair,
        x_i: &SurfacePoint,
    ) -> f64 {
        self.density(surface, centre, normal, profile, x_i, None)
    }

    /// [`Self::pdf`], with the kept count of one axis already known (`(axis, N_a)`, axis
    /// 0 = normal, 1 = tangent, 2 = bitangent; x_i among its kept crossings) so that its
    /// probe is not cast again.
    fn density<S: ProbeSurface + ?Sized>(
        &mut self,
        surface: &S,
        centre: Vec3,
        normal: Vec3,
        profile: &DipolePair,
        x_i: &SurfacePoint,
        known: Option<(usize, usize)>,
    ) -> f64 {
        let r_max = profile_reach(profile);
        let d = x_i.point - centre;
        let mut pdf = 0.0;
        for (index, (axis, p_axis)) in axes(normal).into_iter().zip(AXIS_PROBABILITY).enumerate() {
            let cos = f64::from(x_i.normal.dot(axis).abs());
            if cos == 0.0 {
                continue;
            }
            let along = d.dot(axis);
            let disc = centre + (d - axis * along);
            let r = f64::from((disc - centre).length());
            if !(r < r_max) {
                continue;
            }
            let hits = match known {
                Some((k, count)) if k == index => count.max(1) as f64,
                _ => {
                    let half = libm::sqrt(r_max * r_max - r * r) as f32;
                    let start = disc + axis * half;
                    Self::cast(
                        surface,
                        start,
                        disc - axis * half,
                        &mut self.recount,
                        &mut self.probes,
                        &mut self.truncated_probes,
                    );
                    if self.recount.is_truncated() && !self.keeps(start, axis, x_i) {
                        continue;
                    }
                    self.recount.len().max(1) as f64
                }
            };
            pdf += p_axis * profile.area_pdf(r) * cos / hits;
        }
        pdf
    }

    /// Whether the truncated probe in `self.recount` (from `start` along −`axis`) keeps
    /// `x_i`: its distance from `start` is at most the farthest kept crossing's.
    fn keeps(&self, start: Vec3, axis: Vec3, x_i: &SurfacePoint) -> bool {
        let distance = (start - x_i.point).dot(axis);
        self.recount
            .hits()
            .last()
            .is_some_and(|farthest| distance <= farthest.distance)
    }
}
