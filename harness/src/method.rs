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
//! | hybrid, paper placement | `hybrid-paper` (also `hybrid`) | `hybrid` |
//! | hybrid, nearest placement | `hybrid-nearest` | `hybrid` |
//! | Jensen et al. 2001, S⁽¹⁾ connected per sample point | `jensen` | `jensen` |
//! | Jensen, S⁽¹⁾'s light taken at the entry point | `jensen-at-entry` | `jensen` |
//! | the dipole's closed form alone (E1) | `dipole` | `dipole` |
//!
//! `hybrid` parses as the hybrid with the default placement (`paper`); a separate
//! `--placement` (or the scene's `placement` key) replaces a hybrid's placement
//! ([`Method::with_placement`]). The *family* is what the E1 and E2 JSON print as
//! `"method"`, beside a separate `"placement"`.

use std::fmt;
use std::str::FromStr;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::ValueEnum;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub use sss_kernel::hybrid::SourcePlacement as Placement;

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
    /// The hybrid method (method §6) with the given source placement.
    Hybrid(Placement),
    /// Jensen et al. 2001: S⁽¹⁾ + S_d, with S⁽¹⁾'s light evaluated as given.
    Jensen(SingleScatter),
    /// The Jensen dipole's diffusion term alone, in closed form (no paths): E1's
    /// reference curve.
    Dipole,
}

impl Method {
    /// Every method, in the order of the table in the module docs.
    pub const ALL: [Self; 6] = [
        Self::MonteCarlo,
        Self::Hybrid(Placement::Paper),
        Self::Hybrid(Placement::Nearest),
        Self::Jensen(SingleScatter::Connected),
        Self::Jensen(SingleScatter::AtEntry),
        Self::Dipole,
    ];

    /// The methods that render an image: every one but the dipole's closed form (E1's).
    pub const RENDERED: [Self; 5] = [
        Self::MonteCarlo,
        Self::Hybrid(Placement::Paper),
        Self::Hybrid(Placement::Nearest),
        Self::Jensen(SingleScatter::Connected),
        Self::Jensen(SingleScatter::AtEntry),
    ];

    /// The hybrid with the default placement.
    pub const HYBRID: Self = Self::Hybrid(Placement::Paper);

    /// The method's one name: `mc`, `hybrid-paper`, `hybrid-nearest`, `jensen`,
    /// `jensen-at-entry` or `dipole`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::MonteCarlo => "mc",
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
            Self::Hybrid(_) => "hybrid",
            Self::Jensen(_) => "jensen",
            Self::Dipole => "dipole",
        }
    }

    /// The hybrid's placement (`None` for the others).
    #[must_use]
    pub const fn placement(self) -> Option<Placement> {
        match self {
            Self::Hybrid(p) => Some(p),
            _ => None,
        }
    }

    /// The same method with a hybrid's placement replaced by `placement` (the others
    /// unchanged).
    #[must_use]
    pub const fn with_placement(self, placement: Placement) -> Self {
        match self {
            Self::Hybrid(_) => Self::Hybrid(placement),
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
            Self::Hybrid(p) => Some(sss_kernel::walk::Method::Hybrid(p)),
            Self::Jensen(_) | Self::Dipole => None,
        }
    }

    /// One line saying what the method is (the command line's help).
    #[must_use]
    pub const fn help(self) -> &'static str {
        match self {
            Self::MonteCarlo => "Pure Monte Carlo",
            Self::Hybrid(Placement::Paper) => {
                "Hybrid, the paper's source placement (centred on the entry point); also `hybrid`"
            }
            Self::Hybrid(Placement::Nearest) => {
                "Hybrid, centred on the surface point nearest the source"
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

    /// A method's name, or `hybrid` for the hybrid with the default placement.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "hybrid" {
            return Ok(Self::HYBRID);
        }
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownName {
                what: "method",
                value: s.to_string(),
                expected: format!("hybrid, {}", names(&Self::ALL)),
            })
    }
}

impl ValueEnum for Method {
    fn value_variants<'a>() -> &'a [Self] {
        &Self::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        let value = PossibleValue::new(self.name()).help(self.help());
        Some(if *self == Self::HYBRID {
            value.alias("hybrid")
        } else {
            value
        })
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

/// clap: a parser for an option that takes one of `accepted` (their names, with help, and
/// `hybrid` too where the hybrid with the default placement is accepted).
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
            Method::HYBRID.with_placement(Placement::Nearest),
            Method::Hybrid(Placement::Nearest)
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
            .accepted_in("method", &[Method::MonteCarlo, Method::HYBRID])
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
