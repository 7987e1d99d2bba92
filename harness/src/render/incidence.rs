//! Sampling the incidence point x_i on the surface around a centre c (method §7), the way
//! pbrt-v3's `SeparableBSSRDF::Sample_Sp` / `Pdf_Sp` do, with the exact radial profile of
//! the kernel's dipole pair.
//!
//! 1. Pick a projection axis in the frame around the normal at c: the normal with
//!    probability 1/2, each tangent with 1/4.
//! 2. Sample r exactly from the profile ([`DipolePair::sample_radius`]) and φ uniformly;
//!    the disc point is c + r (cos φ · v_x + sin φ · v_y) in the plane perpendicular to
//!    the axis.
//! 3. Cast a probe segment along the axis through the disc point, bounded by the sphere of
//!    radius r_max around c: half-length sqrt(r_max² − r²). A radius r ≥ r_max gives no
//!    sample.
//! 4. Choose one of the probe's hits uniformly.
//! 5. Weight by the multiple-importance pdf over the three axes (one-sample MIS with the
//!    balance heuristic, i.e. the mixture density):
//!    `pdf(x_i) = Σ_a P(a) · area_pdf(r_a) · |n_i · a| / N_a`, with r_a the distance from
//!    c to x_i projected along axis a and N_a the number of hits on the probe along a
//!    through x_i.
//!
//! **Choice (hit counts):** pbrt-v3 divides every axis's term by the hit count of the
//! probe that was cast; here each axis's own count N_a is used (the other two axes are
//! probed through x_i), which is the exact density of the procedure. On a plane only the
//! normal axis finds hits and N = 1, so the density is ½ · area_pdf(r): exact sampling
//! with probability ½, no sample otherwise, the same expectation as the kernel's
//! `PlanarHandoff`.
//!
//! **Choice (r_max):** the radius where each term's complementary CDF falls to
//! [`PROFILE_TAIL`] = 1e-4 (the larger of the real and virtual terms), found by the
//! kernel's exact inverse CDF. The profile mass beyond it, at most 1e-4 of the total, is
//! dropped (pbrt-v3 uses the 0.999 quantile).

use sss_kernel::dipole::{sample_source_radius, DipolePair};
use sss_kernel::frame::Frame;
use sss_kernel::geometry::SurfacePoint;
use sss_kernel::rng::unit_f32;
use sss_kernel::{Rng, Vec3};

use super::geometry::Geometry;

/// The profile's tail mass beyond r_max (see the module docs).
pub const PROFILE_TAIL: f64 = 1e-4;

/// The probabilities of the three projection axes: normal, tangent, bitangent.
pub const AXIS_PROBABILITY: [f64; 3] = [0.5, 0.25, 0.25];

/// r_max of a profile: the larger of the two terms' radii with complementary CDF
/// [`PROFILE_TAIL`].
#[must_use]
pub fn profile_reach(pair: &DipolePair) -> f64 {
    let s = pair.sigma_tr();
    sample_source_radius(s, pair.z_r(), PROFILE_TAIL).max(sample_source_radius(
        s,
        pair.z_v(),
        PROFILE_TAIL,
    ))
}

/// A sampled incidence point with its density per unit surface area.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IncidenceSample {
    /// x_i with its outward normal.
    pub point: SurfacePoint,
    /// The MIS density per unit area (module docs), > 0.
    pub pdf: f64,
    /// ‖x_i − c‖, the distance at which the profile is evaluated.
    pub distance: f64,
}

/// The axes of the frame around `normal`, in the order normal, tangent, bitangent.
fn axes(normal: Vec3) -> [Vec3; 3] {
    let frame = Frame::from_normal(normal);
    [frame.normal, frame.tangent, frame.bitangent]
}

/// The sampler, with a scratch buffer for the probe hits.
#[derive(Debug, Default)]
pub struct IncidenceSampler {
    hits: Vec<SurfacePoint>,
    recount: Vec<SurfacePoint>,
}

impl IncidenceSampler {
    /// A sampler with empty buffers.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Samples x_i around `centre` (outward unit `normal` there) from `profile`
    /// (module docs). Always draws five ξ (axis, term, radius, φ, hit), so the stream
    /// advances the same way whether or not a point is found.
    pub fn sample<G: Geometry + ?Sized, R: Rng + ?Sized>(
        &mut self,
        geometry: &G,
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
        let (sin_phi, cos_phi) = libm::sincosf(std::f32::consts::TAU * xi_phi);
        let rf = r as f32;
        let disc = centre + vx * (rf * cos_phi) + vy * (rf * sin_phi);
        let half = libm::sqrt(r_max * r_max - r * r) as f32;
        self.hits.clear();
        geometry.probe(disc + axis * half, disc - axis * half, &mut self.hits);
        if self.hits.is_empty() {
            return None;
        }
        // The probe's own order may depend on the implementation; sort by distance so
        // that the choice is a function of the geometry only.
        self.hits.sort_by(|p, q| p.distance.total_cmp(&q.distance));
        let count = self.hits.len();
        let k = ((xi_hit * count as f32) as usize).min(count - 1);
        let x_i = self.hits[k];
        // The chosen axis's probe passes through x_i: its count is N_a, no recount.
        let pdf = self.density(
            geometry,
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

    /// The MIS density per unit area of sampling `x_i` around `centre` (module docs):
    /// each axis's term with its own probe's hit count.
    pub fn pdf<G: Geometry + ?Sized>(
        &mut self,
        geometry: &G,
        centre: Vec3,
        normal: Vec3,
        profile: &DipolePair,
        x_i: &SurfacePoint,
    ) -> f64 {
        self.density(geometry, centre, normal, profile, x_i, None)
    }

    /// [`Self::pdf`], with the hit count of one axis already known (`(axis, N_a)`, axis
    /// 0 = normal, 1 = tangent, 2 = bitangent) so that its probe is not cast again.
    fn density<G: Geometry + ?Sized>(
        &mut self,
        geometry: &G,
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
                    self.recount.clear();
                    geometry.probe(disc + axis * half, disc - axis * half, &mut self.recount);
                    self.recount.len().max(1) as f64
                }
            };
            pdf += p_axis * profile.area_pdf(r) * cos / hits;
        }
        pdf
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sss_kernel::geometry::HalfSpace;
    use sss_kernel::rng::stream;

    #[test]
    fn on_a_plane_the_density_is_half_the_profile() {
        let pair = DipolePair::new(0.17, 1.0, 3.0);
        let mut sampler = IncidenceSampler::new();
        let mut found = 0;
        let n = 4000;
        for i in 0..n {
            let mut rng = stream(7, i);
            if let Some(s) = sampler.sample(&HalfSpace, Vec3::ZERO, Vec3::Z, &pair, &mut rng) {
                found += 1;
                assert!(s.point.point.z.abs() < 1e-6);
                let expected = 0.5 * pair.area_pdf(s.distance);
                assert!(
                    (s.pdf - expected).abs() <= 1e-6 * expected,
                    "{} {expected}",
                    s.pdf
                );
            }
        }
        // About half the samples pick the normal axis.
        assert!((found as f64 / n as f64 - 0.5).abs() < 0.05, "{found}");
    }

    #[test]
    fn reach_leaves_the_stated_tail() {
        let pair = DipolePair::new(0.17, 1.0, 3.0);
        let r = profile_reach(&pair);
        let tail = pair.ccdf(r);
        assert!(
            tail <= PROFILE_TAIL * 1.0001 && tail > 0.2 * PROFILE_TAIL,
            "{tail}"
        );
    }

    #[test]
    fn on_a_wedge_the_estimator_integrates_the_profile_over_the_far_face() {
        // ∫ over the tilted face of R(‖x − c‖) dA, by the sampler and by quadrature.
        use sss_kernel::geometry::Wedge;
        let phi = 30f32.to_radians();
        let wedge = Wedge::new(phi).unwrap();
        let pair = DipolePair::new(0.172, 1.5, 2.83);
        let c = Vec3::new(3.0, 0.0, 0.0);
        let r_max = profile_reach(&pair);
        let mut sampler = IncidenceSampler::new();
        let n = 400_000u64;
        let (mut sum, mut sq) = (0.0, 0.0);
        for i in 0..n {
            let mut rng = stream(9, i);
            if let Some(s) = sampler.sample(&wedge, c, Vec3::Z, &pair, &mut rng) {
                if s.point.normal.z < 0.0 {
                    let v = pair.eval(s.distance) / s.pdf;
                    sum += v;
                    sq += v * v;
                }
            }
        }
        let mean = sum / n as f64;
        let se = ((sq / n as f64 - mean * mean) / n as f64).sqrt();
        // Quadrature over the face (s cos φ, y, −s sin φ), s ≥ 0, within the sphere.
        let (cp, sp) = (f64::from(phi.cos()), f64::from(phi.sin()));
        let h = 0.02;
        let mut exact = 0.0;
        let steps = (r_max / h) as i64 + 2;
        for i in 0..(2 * steps) {
            let s = (i as f64 + 0.5) * h;
            for j in -steps..steps {
                let y = (j as f64 + 0.5) * h;
                let d = ((s * cp - 3.0).powi(2) + y * y + (s * sp).powi(2)).sqrt();
                if d < r_max {
                    exact += pair.eval(d) * h * h;
                }
            }
        }
        assert!(
            (mean - exact).abs() < 4.0 * se,
            "sampled {mean} ± {se}, quadrature {exact}"
        );
    }
}
