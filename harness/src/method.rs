//! The harness's one method vocabulary: [`Method`] (which estimator runs) and
//! [`Placement`] (where the hybrid's corrected dipole sits: the kernel's
//! [`SourcePlacement`](sss_kernel::hybrid::SourcePlacement), reused as it is).
//!
//! Every layer speaks these types: the command line (clap, through [`Method`]'s
//! [`ValueEnum`] and [`placement_parser`]), the TOML scene (serde, through
//! [`FromStr`]), the renderer, the experiments and the JSON output. A method or a
//! placement is a string only at the edges of the program, and each has exactly one name,
//! defined here beside its variant:
//!
//! | method | name | family |
//! |---|---|---|
//! | pure Monte Carlo | `mc` | `mc` |
//! | hybrid, nearest placement, diffusion exit, core depth 5ℓ' | `hybrid` | `hybrid` |
//! | hybrid, paper placement, diffusion exit, core depth 5ℓ' | `hybrid-paper-diffusion` | `hybrid` |
//! | the paper's hybrid: paper placement, diffuse exit | `hybrid-paper` | `hybrid` |
//! | hybrid, nearest placement, diffuse exit | `hybrid-nearest` | `hybrid` |
//! | Jensen et al. 2001, S⁽¹⁾ connected per sample point | `jensen` | `jensen` |
//! | Jensen, S⁽¹⁾'s light taken at the entry point | `jensen-at-entry` | `jensen` |
//! | the dipole's closed form alone (E1) | `dipole` | `dipole` |
//!
//! The exit model (method §6.14) says with which angular distribution the hand-off's light
//! crosses the surface; it matters to eye paths only, so E1 and E2, which tally photon
//! exitance, take the diffuse-exit hybrids. A separate `--placement` (or the scene's
//! `placement` key) replaces a hybrid's placement ([`Method::with_placement`]), and
//! `--core-depth` its core depth ([`Method::core_depth`] is the default). The *family* is
//! what the E1 and E2 JSON print as `"method"`, beside a separate `"placement"`.

use std::fmt;
use std::str::FromStr;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::ValueEnum;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub use sss_kernel::exit::ExitModel;
pub use sss_kernel::hybrid::SourcePlacement as Placement;

/// The core depth factor of the diffusion-exit hybrids: the core is 5ℓ' deep (the
/// accuracy/speed frontier of method §9.8 chose it).
pub const DIFFUSION_CORE_DEPTH: f32 = 5.0;

/// Where Jensen's single-scattering term S⁽¹⁾ meets the light.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SingleScatter {
    /// Method §5: each sample point connects straight toward the light and finds its own
    /// x_i, whose visibility and F_t count (the shared straight-line connection). Equal
    /// in expectation to pure MC's first next-event estimate.
    #[default]
    Connected,
    /// The common BRDF-style shortcut: the light's direction, visibility, emission and
    /// F_t are taken at the eye ray's entry point x_o; inside, the refracted light
    /// direction from x_o's light is followed back from the sample point to the surface
    /// for the attenuation e^(−σt s_i). A shadow edge on the surface then becomes a step
    /// in S⁽¹⁾ (the discontinuity the paper reports for Jensen's method in E3).
    AtEntry,
}

/// Which subsurface estimator runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Pure Monte Carlo: paths run until they leave, are absorbed or are truncated.
    MonteCarlo,
    /// The hybrid method (method §6) with the given source placement and the paper's
    /// diffuse exit, at core depth ℓ'.
    Hybrid(Placement),
    /// The hybrid with the given source placement and the diffusion exit of method
    /// §6.14, at core depth [`DIFFUSION_CORE_DEPTH`]·ℓ'.
    HybridDiffusionExit(Placement),
    /// Jensen et al. 2001: S⁽¹⁾ + S_d, with S⁽¹⁾'s light evaluated as given.
    Jensen(SingleScatter),
    /// The Jensen dipole's diffusion term alone, in closed form (no paths): E1's
    /// reference curve.
    Dipole,
}

impl Method {
    /// Every method, in the order of the table in the module docs.
    pub const ALL: [Self; 8] = [
        Self::MonteCarlo,
        Self::HybridDiffusionExit(Placement::Nearest),
        Self::HybridDiffusionExit(Placement::Paper),
        Self::Hybrid(Placement::Paper),
        Self::Hybrid(Placement::Nearest),
        Self::Jensen(SingleScatter::Connected),
        Self::Jensen(SingleScatter::AtEntry),
        Self::Dipole,
    ];

    /// The methods that render an image: every one but the dipole's closed form (E1's).
    pub const RENDERED: [Self; 7] = [
        Self::MonteCarlo,
        Self::HybridDiffusionExit(Placement::Nearest),
        Self::HybridDiffusionExit(Placement::Paper),
        Self::Hybrid(Placement::Paper),
        Self::Hybrid(Placement::Nearest),
        Self::Jensen(SingleScatter::Connected),
        Self::Jensen(SingleScatter::AtEntry),
    ];

    /// The hybrid that renders by default (`hybrid`): nearest placement, diffusion exit.
    pub const HYBRID: Self = Self::HybridDiffusionExit(Placement::Nearest);

    /// The paper's hybrid (`hybrid-paper`): paper placement, diffuse exit, core depth ℓ'.
    pub const HYBRID_PAPER: Self = Self::Hybrid(Placement::Paper);

    /// The method's one name: `mc`, `hybrid`, `hybrid-paper-diffusion`, `hybrid-paper`,
    /// `hybrid-nearest`, `jensen`, `jensen-at-entry` or `dipole`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::MonteCarlo => "mc",
            Self::HybridDiffusionExit(Placement::Nearest) => "hybrid",
            Self::HybridDiffusionExit(Placement::Paper) => "hybrid-paper-diffusion",
            Self::Hybrid(Placement::Paper) => "hybrid-paper",
            Self::Hybrid(Placement::Nearest) => "hybrid-nearest",
            Self::Jensen(SingleScatter::Connected) => "jensen",
            Self::Jensen(SingleScatter::AtEntry) => "jensen-at-entry",
            Self::Dipole => "dipole",
        }
    }

    /// The family: `mc`, `hybrid`, `jensen` or `dipole` (the `"method"` of the E1 and E2
    /// JSON, which print the placement apart).
    #[must_use]
    pub const fn family(self) -> &'static str {
        match self {
            Self::MonteCarlo => "mc",
            Self::Hybrid(_) | Self::HybridDiffusionExit(_) => "hybrid",
            Self::Jensen(_) => "jensen",
            Self::Dipole => "dipole",
        }
    }

    /// The hybrid's placement (`None` for the others).
    #[must_use]
    pub const fn placement(self) -> Option<Placement> {
        match self {
            Self::Hybrid(p) | Self::HybridDiffusionExit(p) => Some(p),
            _ => None,
        }
    }

    /// The hybrid's exit model (`None` for the others).
    #[must_use]
    pub const fn exit(self) -> Option<ExitModel> {
        match self {
            Self::Hybrid(_) => Some(ExitModel::Diffuse),
            Self::HybridDiffusionExit(_) => Some(ExitModel::Diffusion),
            _ => None,
        }
    }

    /// The hybrid's default core depth factor k (the core is k·ℓ' deep, method §6.2): 1
    /// for the paper's diffuse-exit hybrids, [`DIFFUSION_CORE_DEPTH`] for the
    /// diffusion-exit ones; `None` for the others.
    #[must_use]
    pub const fn core_depth(self) -> Option<f32> {
        match self {
            Self::Hybrid(_) => Some(1.0),
            Self::HybridDiffusionExit(_) => Some(DIFFUSION_CORE_DEPTH),
            _ => None,
        }
    }

    /// The same method with a hybrid's placement replaced by `placement` (the others
    /// unchanged).
    #[must_use]
    pub const fn with_placement(self, placement: Placement) -> Self {
        match self {
            Self::Hybrid(_) => Self::Hybrid(placement),
            Self::HybridDiffusionExit(_) => Self::HybridDiffusionExit(placement),
            other => other,
        }
    }

    /// Whether the method traces paths (every method but the dipole's closed form).
    #[must_use]
    pub const fn traces_paths(self) -> bool {
        !matches!(self, Self::Dipole)
    }

    /// The kernel walk that traces the method's paths: pure MC or the hybrid (Jensen's
    /// renders and the dipole trace no kernel walk: `None`).
    #[must_use]
    pub const fn walk(self) -> Option<sss_kernel::walk::Method> {
        match self {
            Self::MonteCarlo => Some(sss_kernel::walk::Method::MonteCarlo),
            Self::Hybrid(p) | Self::HybridDiffusionExit(p) => {
                Some(sss_kernel::walk::Method::Hybrid(p))
            }
            Self::Jensen(_) | Self::Dipole => None,
        }
    }

    /// One line saying what the method is (the command line's help).
    #[must_use]
    pub const fn help(self) -> &'static str {
        match self {
            Self::MonteCarlo => "Pure Monte Carlo",
            Self::HybridDiffusionExit(Placement::Nearest) => {
                "Hybrid, centred on the surface point nearest the source, diffusion exit, core 5ℓ' deep (the default)"
            }
            Self::HybridDiffusionExit(Placement::Paper) => {
                "Hybrid, the paper's placement (centred on the entry point), diffusion exit, core 5ℓ' deep"
            }
            Self::Hybrid(Placement::Paper) => {
                "The paper's hybrid: centred on the entry point, diffuse exit, core ℓ' deep"
            }
            Self::Hybrid(Placement::Nearest) => {
                "Hybrid, centred on the surface point nearest the source, diffuse exit, core ℓ' deep"
            }
            Self::Jensen(SingleScatter::Connected) => {
                "Jensen et al. 2001 (S⁽¹⁾ + S_d), S⁽¹⁾ connected to the light per sample point (method §5)"
            }
            Self::Jensen(SingleScatter::AtEntry) => {
                "Jensen with S⁽¹⁾'s light taken at the entry point x_o (the BRDF-style shortcut)"
            }
            Self::Dipole => "The Jensen dipole's diffusion term alone, closed form",
        }
    }

    /// `invalid NAME = VALUE: expected one of …` for a method outside `accepted`.
    ///
    /// # Errors
    /// The one-line message, if `self` is not in `accepted`.
    pub fn accepted_in(self, what: &str, accepted: &[Self]) -> Result<Self, String> {
        if accepted.contains(&self) {
            Ok(self)
        } else {
            Err(format!(
                "invalid {what} = {self}: expected one of {}",
                names(accepted)
            ))
        }
    }
}

/// A core depth factor k as the scene or the command line gives it: finite, from 0.1 to
/// 100 (in ℓ').
///
/// # Errors
/// `core_depth = VALUE: expected …` naming the value.
pub fn check_core_depth(k: f64) -> Result<f32, String> {
    if k.is_finite() && (0.1..=100.0).contains(&k) {
        Ok(k as f32)
    } else {
        Err(format!(
            "core_depth = {k}: expected a number of transport mean free paths from 0.1 to 100"
        ))
    }
}

/// A method's name as the photon-tracing experiments (E1's `sss slab`, the Python
/// `slab`) read it: there `hybrid` is the paper's hybrid, `hybrid-paper`. Their tallies
/// are exitance, in which the exit models of method §6.14 do not enter; the other names
/// as [`Method::from_str`].
///
/// # Errors
/// [`UnknownName`] naming the value.
pub fn parse_for_photons(name: &str) -> Result<Method, UnknownName> {
    if name == "hybrid" {
        Ok(Method::HYBRID_PAPER)
    } else {
        name.parse()
    }
}

/// `a, b or c` of the methods' names.
#[must_use]
pub fn names(methods: &[Method]) -> String {
    let list: Vec<&str> = methods.iter().map(|m| m.name()).collect();
    match list.split_last() {
        Some((last, [])) => (*last).to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a name is not a method or a placement: the one line names the value and what was
/// expected.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} \"{value}\": expected {expected}")]
pub struct UnknownName {
    /// `method` or `placement`.
    pub what: &'static str,
    /// The name given.
    pub value: String,
    /// The names accepted.
    pub expected: String,
}

impl FromStr for Method {
    type Err = UnknownName;

    /// A method's name.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownName {
                what: "method",
                value: s.to_string(),
                expected: names(&Self::ALL),
            })
    }
}

impl ValueEnum for Method {
    fn value_variants<'a>() -> &'a [Self] {
        &Self::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.name()).help(self.help()))
    }
}

impl Serialize for Method {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Method {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

/// clap: a parser for an option that takes one of `accepted` (their names, with help).
#[must_use]
pub fn parser(accepted: &'static [Method]) -> impl TypedValueParser<Value = Method> {
    PossibleValuesParser::new(accepted.iter().filter_map(ValueEnum::to_possible_value))
        .try_map(|name| name.parse::<Method>())
}

/// The placement named `name` (`paper` or `nearest`).
///
/// # Errors
/// [`UnknownName`] naming the value.
pub fn parse_placement(name: &str) -> Result<Placement, UnknownName> {
    [Placement::Paper, Placement::Nearest]
        .into_iter()
        .find(|p| p.name() == name)
        .ok_or_else(|| UnknownName {
            what: "placement",
            value: name.to_string(),
            expected: "paper or nearest".to_string(),
        })
}

/// serde: a placement from its name (`#[serde(deserialize_with = …)]`).
///
/// # Errors
/// The deserializer's error carrying [`UnknownName`]'s line.
pub fn deserialize_placement<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<Option<Placement>, D::Error> {
    Option::<String>::deserialize(deserializer)?
        .map(|name| parse_placement(&name).map_err(serde::de::Error::custom))
        .transpose()
}

/// serde: a placement as its name (`#[serde(serialize_with = …)]`).
///
/// # Errors
/// The serializer's.
pub fn serialize_placement<S: Serializer>(
    placement: &Option<Placement>,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    match placement {
        Some(p) => serializer.serialize_some(p.name()),
        None => serializer.serialize_none(),
    }
}

/// clap: the `--placement` option's parser (values `paper` and `nearest`, with help).
#[must_use]
pub fn placement_parser() -> impl TypedValueParser<Value = Placement> {
    PossibleValuesParser::new([
        PossibleValue::new("paper").help("The paper's: centred on the entry point"),
        PossibleValue::new("nearest").help("Centred on the surface point nearest the source"),
    ])
    .try_map(|name| parse_placement(&name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_back_to_its_method() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>(), Ok(m));
            assert_eq!(m.to_string(), m.name());
        }
        assert_eq!("hybrid".parse::<Method>(), Ok(Method::HYBRID));
        assert_eq!(Method::HYBRID.exit(), Some(ExitModel::Diffusion));
        assert_eq!(Method::HYBRID_PAPER.name(), "hybrid-paper");
        assert_eq!(Method::HYBRID_PAPER.exit(), Some(ExitModel::Diffuse));
        assert_eq!(Method::HYBRID_PAPER.core_depth(), Some(1.0));
        assert_eq!(Method::HYBRID.core_depth(), Some(DIFFUSION_CORE_DEPTH));
        let e = "pt".parse::<Method>().unwrap_err().to_string();
        assert!(e.contains("\"pt\"") && e.contains("jensen-at-entry"), "{e}");
    }

    #[test]
    fn placements_parse_and_replace() {
        assert_eq!(parse_placement("nearest"), Ok(Placement::Nearest));
        assert!(parse_placement("far")
            .unwrap_err()
            .to_string()
            .contains("far"));
        assert_eq!(
            Method::HYBRID_PAPER.with_placement(Placement::Nearest),
            Method::Hybrid(Placement::Nearest)
        );
        assert_eq!(
            Method::HYBRID.with_placement(Placement::Paper).name(),
            "hybrid-paper-diffusion"
        );
        assert_eq!(
            Method::MonteCarlo.with_placement(Placement::Nearest),
            Method::MonteCarlo
        );
    }

    #[test]
    fn families_and_walks() {
        assert_eq!(Method::Hybrid(Placement::Nearest).family(), "hybrid");
        assert_eq!(Method::Jensen(SingleScatter::AtEntry).family(), "jensen");
        assert_eq!(Method::Dipole.walk(), None);
        assert!(!Method::Dipole.traces_paths());
        let e = Method::Dipole
            .accepted_in("method", &[Method::MonteCarlo, Method::HYBRID_PAPER])
            .unwrap_err();
        assert_eq!(
            e,
            "invalid method = dipole: expected one of mc or hybrid-paper"
        );
    }

    #[test]
    fn serde_uses_the_names() {
        let json = serde_json::to_string(&Method::Jensen(SingleScatter::AtEntry)).unwrap();
        assert_eq!(json, "\"jensen-at-entry\"");
        let back: Method = serde_json::from_str("\"hybrid\"").unwrap();
        assert_eq!(back, Method::HYBRID);
    }
}
