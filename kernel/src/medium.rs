//! A homogeneous scattering medium and its derived quantities (method §1).
//!
//! The medium is validated once, at construction; everything downstream takes a
//! `&Medium` and may assume σt > 0, |g| < 1 and η > 0. The derived quantities are computed
//! once, in f64, and stored as f32 so that the walks read them without recomputation.

use core::fmt;

use crate::fresnel;

/// Which diffuse Fresnel reflectance F_dr the dipole uses (method §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DiffuseFresnel {
    /// The Egan & Hilgeman polynomial fit used by Jensen et al. 2001 (the default, so that
    /// results match the literature; it gives F_dr = 0.0016 at η = 1, not 0).
    #[default]
    Fit,
    /// The exact hemispherical integral 2∫₀¹ F_r(1/η, μ) μ dμ (0 at η = 1).
    Exact,
}

/// The parameter of [`Medium::new`] that failed validation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MediumParameter {
    /// σa, the absorption coefficient.
    SigmaA,
    /// σs, the scattering coefficient.
    SigmaS,
    /// g, the Henyey-Greenstein mean cosine.
    G,
    /// η, the relative index of refraction.
    Eta,
    /// k, the core depth in units of ℓ'.
    CoreDepthFactor,
}

impl MediumParameter {
    /// The parameter's name as the command line spells it.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::SigmaA => "sigma_a",
            Self::SigmaS => "sigma_s",
            Self::G => "g",
            Self::Eta => "eta",
            Self::CoreDepthFactor => "core_depth",
        }
    }

    /// What a valid value of the parameter is.
    #[must_use]
    pub const fn expected(self) -> &'static str {
        match self {
            Self::SigmaA | Self::SigmaS => "a finite number >= 0",
            Self::G => "a finite number with -1 < g < 1",
            Self::Eta => "a finite number > 0",
            Self::CoreDepthFactor => "a finite number > 0",
        }
    }
}

/// Why a medium was rejected: the parameter, its value and what was expected.
///
/// Displays as one line, e.g. `invalid g = 1: expected a finite number with -1 < g < 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MediumError {
    /// One parameter is outside its domain.
    Invalid {
        /// Which parameter.
        parameter: MediumParameter,
        /// The value given.
        value: f32,
    },
    /// σa + σs = 0 (both coefficients zero): the medium does not interact with light.
    ZeroExtinction,
    /// A derived quantity overflowed f32 (σa + σs or σtr is infinite, or ℓ = 1/σt or
    /// ℓ' = 1/σt' is, when σt or σt' is below about 3e-39).
    Overflow,
}

impl fmt::Display for MediumError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Invalid { parameter, value } => write!(
                f,
                "invalid {} = {}: expected {}",
                parameter.name(),
                value,
                parameter.expected()
            ),
            Self::ZeroExtinction => {
                f.write_str("invalid medium: sigma_a + sigma_s = 0, expected sigma_t > 0")
            }
            Self::Overflow => f.write_str(
                "invalid medium: a derived quantity overflows f32, expected sigma_a + sigma_s \
                 below 1e38 and sigma_a + sigma_s (1 - g) and sigma_a + sigma_s above 3e-39",
            ),
        }
    }
}

impl core::error::Error for MediumError {}

/// A homogeneous medium: σa, σs [1/length], g, η, and the derived quantities of method §1.
///
/// Construct with [`Medium::new`]; the fields are private so that an invalid medium cannot
/// exist. All lengths are in the medium's length unit (the inverse of σ's unit).
///
/// ```
/// use sss_kernel::{Medium, MediumError, MediumParameter};
///
/// let medium = Medium::new(0.5, 1.5, 0.5, 1.5)?; // σa, σs [1/mm], g, η
/// assert_eq!(medium.sigma_t(), 2.0); // σa + σs
/// assert_eq!(medium.albedo(), 0.75); // σs / σt
/// assert_eq!(medium.mean_free_path(), 0.5); // 1 / σt [mm]
/// assert_eq!(medium.reduced_sigma_t(), 1.25); // σa + σs (1 − g)
/// assert_eq!(medium.transport_mfp(), 0.8); // ℓ' = 1 / σt' [mm]
/// assert_eq!(medium.core_depth(), 0.8); // the hybrid's core depth, 1 × ℓ' by default
///
/// // Invalid parameters are rejected, with the parameter and its value.
/// let error = Medium::new(0.5, 1.5, 1.0, 1.5).unwrap_err();
/// assert_eq!(
///     error,
///     MediumError::Invalid {
///         parameter: MediumParameter::G,
///         value: 1.0
///     }
/// );
/// assert_eq!(
///     error.to_string(),
///     "invalid g = 1: expected a finite number with -1 < g < 1"
/// );
/// assert_eq!(
///     Medium::new(0.0, 0.0, 0.0, 1.0),
///     Err(MediumError::ZeroExtinction)
/// );
/// # Ok::<(), MediumError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Medium {
    sigma_a: f32,
    sigma_s: f32,
    g: f32,
    eta: f32,
    diffuse_fresnel: DiffuseFresnel,
    core_depth_factor: f32,
    // Derived, computed in f64 and rounded once.
    sigma_t: f32,
    mean_free_path: f32,
    albedo: f32,
    reduced_sigma_s: f32,
    reduced_sigma_t: f32,
    reduced_albedo: f32,
    transport_mfp: f32,
    sigma_tr: f32,
    f_dr: f32,
    boundary_a: f32,
}

fn check(parameter: MediumParameter, value: f32, ok: bool) -> Result<(), MediumError> {
    if ok {
        Ok(())
    } else {
        Err(MediumError::Invalid { parameter, value })
    }
}

impl Medium {
    /// Validates (σa, σs, g, η) and computes the derived quantities.
    ///
    /// Domain (method §1): σa, σs finite and ≥ 0 with σa + σs > 0; −1 < g < 1; η finite and
    /// > 0. `-0.0` is accepted as 0. The core depth defaults to 1 × ℓ' and F_dr to the fit.
    ///
    /// # Errors
    /// [`MediumError::Invalid`] names the first bad parameter (in the order σa, σs, g, η)
    /// and its value; [`MediumError::ZeroExtinction`] if σa = σs = 0;
    /// [`MediumError::Overflow`] if σa + σs overflows f32.
    pub fn new(sigma_a: f32, sigma_s: f32, g: f32, eta: f32) -> Result<Self, MediumError> {
        use MediumParameter as P;
        check(P::SigmaA, sigma_a, sigma_a.is_finite() && sigma_a >= 0.0)?;
        check(P::SigmaS, sigma_s, sigma_s.is_finite() && sigma_s >= 0.0)?;
        check(P::G, g, g.is_finite() && g > -1.0 && g < 1.0)?;
        check(P::Eta, eta, eta.is_finite() && eta > 0.0)?;
        // Canonicalise -0.0 so that every derived bit pattern is the same for ±0.
        let (sigma_a, sigma_s, g) = (sigma_a + 0.0, sigma_s + 0.0, g + 0.0);
        if sigma_a == 0.0 && sigma_s == 0.0 {
            return Err(MediumError::ZeroExtinction);
        }
        Self::derive(sigma_a, sigma_s, g, eta, DiffuseFresnel::Fit, 1.0)
    }

    /// The same medium with another diffuse Fresnel reflectance (method §4).
    ///
    /// # Errors
    /// Never in practice (the medium was valid); kept a `Result` for uniformity.
    pub fn with_diffuse_fresnel(
        self,
        diffuse_fresnel: DiffuseFresnel,
    ) -> Result<Self, MediumError> {
        Self::derive(
            self.sigma_a,
            self.sigma_s,
            self.g,
            self.eta,
            diffuse_fresnel,
            self.core_depth_factor,
        )
    }

    /// The same medium with the core depth set to `k` × ℓ' (method §6; default k = 1).
    ///
    /// # Errors
    /// [`MediumError::Invalid`] with [`MediumParameter::CoreDepthFactor`] unless `k` is
    /// finite and > 0 and the core depth k·ℓ' is a finite, normal f32.
    pub fn with_core_depth_factor(self, k: f32) -> Result<Self, MediumError> {
        // k·ℓ' itself must be a positive normal f32 (neither overflow nor underflow).
        let depth = k * self.transport_mfp;
        check(
            MediumParameter::CoreDepthFactor,
            k,
            k.is_finite() && k > 0.0 && depth.is_finite() && depth >= f32::MIN_POSITIVE,
        )?;
        Ok(Self {
            core_depth_factor: k,
            ..self
        })
    }

    fn derive(
        sigma_a: f32,
        sigma_s: f32,
        g: f32,
        eta: f32,
        diffuse_fresnel: DiffuseFresnel,
        core_depth_factor: f32,
    ) -> Result<Self, MediumError> {
        let (a, s, g64) = (f64::from(sigma_a), f64::from(sigma_s), f64::from(g));
        let t = a + s;
        let s_reduced = s * (1.0 - g64);
        let t_reduced = a + s_reduced; // > 0: a + s > 0 and 1 - g > 0
        let sigma_tr = libm::sqrt(3.0 * a * t_reduced);
        if !((t as f32).is_finite()
            && ((1.0 / t) as f32).is_finite()
            && (t_reduced as f32).is_finite()
            && (s_reduced as f32).is_finite()
            && (sigma_tr as f32).is_finite()
            && ((1.0 / t_reduced) as f32).is_finite())
        {
            return Err(MediumError::Overflow);
        }
        let f_dr = match diffuse_fresnel {
            DiffuseFresnel::Fit => fresnel::diffuse_reflectance_fit(eta),
            DiffuseFresnel::Exact => fresnel::diffuse_reflectance_exact(eta),
        };
        Ok(Self {
            sigma_a,
            sigma_s,
            g,
            eta,
            diffuse_fresnel,
            core_depth_factor,
            sigma_t: t as f32,
            mean_free_path: (1.0 / t) as f32,
            albedo: (s / t) as f32,
            reduced_sigma_s: s_reduced as f32,
            reduced_sigma_t: t_reduced as f32,
            reduced_albedo: (s_reduced / t_reduced) as f32,
            transport_mfp: (1.0 / t_reduced) as f32,
            sigma_tr: sigma_tr as f32,
            f_dr,
            boundary_a: fresnel::boundary_mismatch(f_dr),
        })
    }

    /// σa, the absorption coefficient [1/length].
    #[must_use]
    pub const fn sigma_a(&self) -> f32 {
        self.sigma_a
    }
    /// σs, the scattering coefficient [1/length].
    #[must_use]
    pub const fn sigma_s(&self) -> f32 {
        self.sigma_s
    }
    /// g, the Henyey-Greenstein mean cosine, in (−1, 1).
    #[must_use]
    pub const fn g(&self) -> f32 {
        self.g
    }
    /// η = n_medium / n_outside, > 0.
    #[must_use]
    pub const fn eta(&self) -> f32 {
        self.eta
    }
    /// Which F_dr the dipole uses.
    #[must_use]
    pub const fn diffuse_fresnel(&self) -> DiffuseFresnel {
        self.diffuse_fresnel
    }
    /// σt = σa + σs [1/length], > 0.
    #[must_use]
    pub const fn sigma_t(&self) -> f32 {
        self.sigma_t
    }
    /// α = σs / σt, the single-scattering albedo, in [0, 1] (1 when σa = 0).
    #[must_use]
    pub const fn albedo(&self) -> f32 {
        self.albedo
    }
    /// σs' = σs (1 − g), the reduced scattering coefficient [1/length].
    #[must_use]
    pub const fn reduced_sigma_s(&self) -> f32 {
        self.reduced_sigma_s
    }
    /// σt' = σa + σs', the reduced extinction coefficient [1/length], > 0.
    #[must_use]
    pub const fn reduced_sigma_t(&self) -> f32 {
        self.reduced_sigma_t
    }
    /// α' = σs' / σt', the reduced albedo, in [0, 1].
    #[must_use]
    pub const fn reduced_albedo(&self) -> f32 {
        self.reduced_albedo
    }
    /// ℓ = 1 / σt, the mean free path between events \[length\].
    #[must_use]
    pub const fn mean_free_path(&self) -> f32 {
        self.mean_free_path
    }
    /// ℓ' = 1 / σt', the transport mean free path \[length\] (Jensen's l_u; **Choice
    /// L_mfp** of method §1: the paper's L_mfp).
    #[must_use]
    pub const fn transport_mfp(&self) -> f32 {
        self.transport_mfp
    }
    /// D = 1 / (3 σt'), the diffusion coefficient \[length\].
    #[must_use]
    pub fn diffusion_coefficient(&self) -> f32 {
        (f64::from(self.transport_mfp) / 3.0) as f32
    }
    /// σtr = sqrt(3 σa σt'), the effective transport coefficient [1/length]; 0 when σa = 0.
    #[must_use]
    pub const fn sigma_tr(&self) -> f32 {
        self.sigma_tr
    }
    /// F_dr, the diffuse Fresnel reflectance (fit or exact, see [`DiffuseFresnel`]).
    #[must_use]
    pub const fn diffuse_fresnel_reflectance(&self) -> f32 {
        self.f_dr
    }
    /// A = (1 + F_dr) / (1 − F_dr), the boundary mismatch factor, ≥ 1 for F_dr ≥ 0.
    #[must_use]
    pub const fn boundary_a(&self) -> f32 {
        self.boundary_a
    }
    /// The core depth factor k: the core depth is k × ℓ'.
    #[must_use]
    pub const fn core_depth_factor(&self) -> f32 {
        self.core_depth_factor
    }
    /// The depth of the isotropic core region, k × ℓ' \[length\] (method §6).
    #[must_use]
    pub fn core_depth(&self) -> f32 {
        self.core_depth_factor * self.transport_mfp
    }
}
