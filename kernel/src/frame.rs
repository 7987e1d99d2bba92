//! Orthonormal frames around a unit vector (method §2, direction sampling).
//!
//! The construction is the branch-light one of Duff, Burgess, Christensen, Hery, Kensler,
//! Liani and Villemin, "Building an Orthonormal Basis, Revisited" (JCGT 6(1), 2017):
//! it fixes the singularity of Frisvad's 2012 method at n = −z by reflecting
//! through the sign of n.z, and it is accurate to a few ulps for every unit normal.
//!
//! All arithmetic is plain f32 multiplication and addition (no fused multiply-add), so a
//! frame has the same bits on every target (method §8).

use glam::Vec3;

/// Largest accepted deviation of |v|² from 1 in [`unit_or_z`], 2⁻²¹ ≈ 4.8e-7.
///
/// A vector inside it is used as given (|v| within 2.4e-7 of 1). The directions that
/// [`crate::phase::sample_hg`] returns are unit to a few ulps, so a walk that feeds each
/// sampled direction back in never pays for a normalisation; one whose rounding errors
/// accumulate past the tolerance is renormalised, so the norm cannot drift.
pub const UNIT_NORM2_TOLERANCE: f32 = 1.0 / 2_097_152.0;

/// `v` as a unit vector, or +z where `v` has no direction.
///
/// If ||v|² − 1| ≤ [`UNIT_NORM2_TOLERANCE`], returns `v` unchanged (bit for bit), so a
/// unit input costs no square root and keeps its bits. Otherwise returns `v / |v|`,
/// computed as `w / |w|` with `w = v / max(|vₓ|, |v_y|, |v_z|)` so that neither the square
/// nor the norm can overflow or underflow; the result is unit within about 2 ulps.
///
/// # Edge cases
/// Returns [`Vec3::Z`] if any component is NaN or infinite, or if `v` is zero (±0 in
/// every component). Tiny and huge finite vectors (subnormal, or near `f32::MAX`) are
/// normalised, not replaced.
///
/// See also [`Frame::from_direction_or_z`], which builds its frame on this.
#[must_use]
#[inline]
pub fn unit_or_z(v: Vec3) -> Vec3 {
    // The common case first: a NaN or infinite component makes len2 NaN or infinite and
    // fails this test, so a vector that passes it is finite (no separate check needed).
    let len2 = v.x * v.x + v.y * v.y + v.z * v.z;
    if libm::fabsf(len2 - 1.0) <= UNIT_NORM2_TOLERANCE {
        return v;
    }
    if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
        return Vec3::Z;
    }
    // Scale by the largest component first: w has max |wᵢ| = 1, so 1 ≤ |w|² ≤ 3.
    let m = libm::fmaxf(
        libm::fabsf(v.x),
        libm::fmaxf(libm::fabsf(v.y), libm::fabsf(v.z)),
    );
    if m == 0.0 {
        return Vec3::Z;
    }
    let w = Vec3::new(v.x / m, v.y / m, v.z / m);
    let len = libm::sqrtf(w.x * w.x + w.y * w.y + w.z * w.z);
    Vec3::new(w.x / len, w.y / len, w.z / len)
}

/// The unit vector at polar angle θ and azimuth φ around the unit vector `n`:
/// [`Frame::from_normal`]`(n).to_world((sin θ cos φ, sin θ sin φ, cos θ))`, factored so
/// that no frame is built (the walks' hot path for g ≠ 0).
///
/// With s = sign(n.z), a = −1/(s + n.z), p = sin θ cos φ, q = sin θ sin φ and
/// γ = s·n.x·p + n.y·q, the Duff et al. frame gives exactly (in real arithmetic)
///
/// ```text
/// ω' = (p + n.x·(a·γ + cos θ),  s·q + n.y·(a·γ + cos θ),  n.z·cos θ − γ).
/// ```
///
/// |a| ≤ 1 and |γ| ≤ |sin θ|, so every term is bounded and the result is within a few ulps
/// of the frame's (measured against it in f64: `kernel/tests/phase.rs`); about 16
/// operations where the frame and its product take about 35. For |n| = 1 the result is
/// unit to about 1e-7 when (sin θ, cos θ) and (sin φ, cos φ) are unit pairs.
///
/// # Precondition
/// `n` is unit, as for [`Frame::from_normal`] (not checked; NaN propagates). n = +z gives
/// (p, q, cos θ) and n = −z gives (p, −q, −cos θ), the frame's axes (x, −y, −z).
///
/// See also [`Frame::from_normal`], [`unit_or_z`].
#[must_use]
#[inline]
pub fn spherical_around(
    n: Vec3,
    cos_theta: f32,
    sin_theta: f32,
    sin_phi: f32,
    cos_phi: f32,
) -> Vec3 {
    // s = copysign(1, n.z) by its bits; s·x below is x with its sign flipped where s < 0.
    let sign = n.z.to_bits() & 0x8000_0000;
    let s = f32::from_bits(0x3f80_0000 | sign);
    let a = -1.0 / (s + n.z);
    let p = sin_theta * cos_phi;
    let q = sin_theta * sin_phi;
    let s_nx = f32::from_bits(n.x.to_bits() ^ sign);
    let gamma = s_nx * p + n.y * q;
    let delta = a * gamma + cos_theta;
    let s_q = f32::from_bits(q.to_bits() ^ sign);
    Vec3::new(p + n.x * delta, s_q + n.y * delta, n.z * cos_theta - gamma)
}

/// A right-handed orthonormal frame: `tangent × bitangent = normal`.
///
/// Local coordinates (x, y, z) map to `x·tangent + y·bitangent + z·normal`, so the local
/// +z axis is the normal; [`Frame::to_local`] is the transpose map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// First tangent vector, the local +x axis.
    pub tangent: Vec3,
    /// Second tangent vector, the local +y axis (`normal × tangent`).
    pub bitangent: Vec3,
    /// The vector the frame was built around, the local +z axis.
    pub normal: Vec3,
}

impl Frame {
    /// The frame of Duff et al. 2017 around the unit vector `n`.
    ///
    /// With s = sign(n.z) (copysign, so s = −1 for n.z = −0.0) and a = −1/(s + n.z),
    /// b = n.x·n.y·a:
    /// `tangent = (1 + s·n.x²·a, s·b, −s·n.x)`, `bitangent = (b, s + n.y²·a, −n.y)`,
    /// `normal = n`. For |n| = 1 (to f32 rounding) the three vectors are orthonormal and
    /// right-handed to about 1e-7; there is no branch and no singular direction.
    /// n = +z gives the axes (x, y, z) and n = −z gives (x, −y, −z).
    ///
    /// # Precondition
    /// `n` is unit. This is not checked: a non-unit `n` gives vectors that are neither
    /// unit nor orthogonal, and NaN components propagate to NaN. For untrusted input use
    /// [`Frame::from_direction_or_z`].
    ///
    /// See also [`Frame::from_direction_or_z`] (total) and [`unit_or_z`].
    #[must_use]
    #[inline]
    pub fn from_normal(n: Vec3) -> Frame {
        // copysign(1, n.z) by its bits (libm's is an out-of-line call): ±1.0 exactly.
        let s = f32::from_bits(0x3f80_0000 | (n.z.to_bits() & 0x8000_0000));
        let a = -1.0 / (s + n.z);
        let b = n.x * n.y * a;
        Frame {
            tangent: Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
            bitangent: Vec3::new(b, s + n.y * n.y * a, -n.y),
            normal: n,
        }
    }

    /// The frame around the direction of `v`, for any `v`: `from_normal(unit_or_z(v))`.
    ///
    /// Unit inputs (within [`UNIT_NORM2_TOLERANCE`]) give exactly
    /// [`Frame::from_normal`]`(v)`; other finite non-zero inputs are normalised first.
    ///
    /// # Edge cases
    /// Zero, NaN or infinite components give the frame around +z, i.e. the identity
    /// frame (x, y, z).
    ///
    /// See also [`unit_or_z`].
    #[must_use]
    #[inline]
    pub fn from_direction_or_z(v: Vec3) -> Frame {
        Frame::from_normal(unit_or_z(v))
    }

    /// The world vector with local coordinates `local`:
    /// `local.x·tangent + local.y·bitangent + local.z·normal`, summed in that order.
    ///
    /// Preserves length (to rounding) because the frame is orthonormal.
    ///
    /// See also [`Frame::to_local`], its inverse.
    #[must_use]
    #[inline]
    pub fn to_world(&self, local: Vec3) -> Vec3 {
        self.tangent * local.x + self.bitangent * local.y + self.normal * local.z
    }

    /// The local coordinates of the world vector `world`:
    /// `(world·tangent, world·bitangent, world·normal)`.
    ///
    /// See also [`Frame::to_world`], its inverse.
    #[must_use]
    pub fn to_local(&self, world: Vec3) -> Vec3 {
        Vec3::new(
            world.dot(self.tangent),
            world.dot(self.bitangent),
            world.dot(self.normal),
        )
    }
}
