//! Materials: one homogeneous medium per RGB channel, its dipoles, the first-surface gloss,
//! and Jensen et al. 2001's measured materials as presets.
//!
//! ## Presets
//! Table 2 of Jensen, Marschner, Levoy & Hanrahan, "A Practical Model for Subsurface
//! Light Transport" (SIGGRAPH 2001): the reduced scattering coefficient σs' and the
//! absorption coefficient σa in mm⁻¹ for the R, G, B channels, all with η = 1.3. The
//! numbers are as tabulated in pbrt-v3's `SubsurfaceParameterTable`
//! (src/core/medium.cpp, `GetMediumScatteringProperties`), which reproduces that table.
//!
//! **Choice (reduced coefficients):** the paper gives σs' = σs (1 − g) only, so a preset
//! medium has g = 0 and σs = σs'. That is exact for the dipole (which depends on σs' only)
//! and the similarity-theory stand-in for the walks (a medium with the same σs' and
//! isotropic scattering).

use sss_kernel::dipole::Dipole;
use sss_kernel::exit::{ExitModel, ExitWeight};
use sss_kernel::Medium;

use super::light::Gloss;

/// A measured material of Jensen et al. 2001 (Table 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// The name as the table spells it.
    pub name: &'static str,
    /// σs' [mm⁻¹] for R, G, B.
    pub sigma_s_reduced: [f32; 3],
    /// σa [mm⁻¹] for R, G, B.
    pub sigma_a: [f32; 3],
}

/// The relative index of refraction of every preset (Jensen et al. 2001 use η = 1.3).
pub const PRESET_ETA: f32 = 1.3;

/// Jensen et al. 2001, Table 2 (see the module docs for the source).
pub const PRESETS: [Preset; 12] = [
    Preset {
        name: "Apple",
        sigma_s_reduced: [2.29, 2.39, 1.97],
        sigma_a: [0.0030, 0.0034, 0.046],
    },
    Preset {
        name: "Chicken1",
        sigma_s_reduced: [0.15, 0.21, 0.38],
        sigma_a: [0.015, 0.077, 0.19],
    },
    Preset {
        name: "Chicken2",
        sigma_s_reduced: [0.19, 0.25, 0.32],
        sigma_a: [0.018, 0.088, 0.20],
    },
    Preset {
        name: "Cream",
        sigma_s_reduced: [7.38, 5.47, 3.15],
        sigma_a: [0.0002, 0.0028, 0.0163],
    },
    Preset {
        name: "Ketchup",
        sigma_s_reduced: [0.18, 0.07, 0.03],
        sigma_a: [0.061, 0.97, 1.45],
    },
    Preset {
        name: "Marble",
        sigma_s_reduced: [2.19, 2.62, 3.00],
        sigma_a: [0.0021, 0.0041, 0.0071],
    },
    Preset {
        name: "Potato",
        sigma_s_reduced: [0.68, 0.70, 0.55],
        sigma_a: [0.0024, 0.0090, 0.12],
    },
    Preset {
        name: "Skimmilk",
        sigma_s_reduced: [0.70, 1.22, 1.90],
        sigma_a: [0.0014, 0.0025, 0.0142],
    },
    Preset {
        name: "Skin1",
        sigma_s_reduced: [0.74, 0.88, 1.01],
        sigma_a: [0.032, 0.17, 0.48],
    },
    Preset {
        name: "Skin2",
        sigma_s_reduced: [1.09, 1.59, 1.79],
        sigma_a: [0.013, 0.070, 0.145],
    },
    Preset {
        name: "Spectralon",
        sigma_s_reduced: [11.6, 20.4, 14.9],
        sigma_a: [0.00, 0.00, 0.00],
    },
    Preset {
        name: "Wholemilk",
        sigma_s_reduced: [2.55, 3.21, 3.77],
        sigma_a: [0.0011, 0.0024, 0.014],
    },
];

/// The preset called `name` (ASCII case-insensitive).
#[must_use]
pub fn preset(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name.eq_ignore_ascii_case(name))
}

/// The names of the presets, comma-separated (for error messages).
#[must_use]
pub fn preset_names() -> String {
    PRESETS
        .iter()
        .map(|p| p.name.to_ascii_lowercase())
        .collect::<Vec<_>>()
        .join(", ")
}

/// One medium per RGB channel, their dipoles, and the gloss.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// The media of the R, G, B channels.
    pub media: [Medium; 3],
    /// Their dipoles.
    pub dipoles: [Dipole; 3],
    /// Their exit weights (method §6.14), the diffuse exit's and the diffusion exit's.
    pub exits: [[ExitWeight; 3]; 2],
    /// The first-surface Phong gloss.
    pub gloss: Gloss,
    /// Whether all three channels are the same medium (grey): then one eye path serves
    /// all three channels.
    pub grey: bool,
}

impl Material {
    /// A material from three media (which must share η: the surface has one index).
    #[must_use]
    pub fn new(media: [Medium; 3], gloss: Gloss) -> Self {
        let grey = media[0] == media[1] && media[1] == media[2];
        Self {
            media,
            dipoles: media.map(|m| Dipole::new(&m)),
            exits: [ExitModel::Diffuse, ExitModel::Diffusion]
                .map(|model| media.map(|m| ExitWeight::new(model, &m))),
            gloss,
            grey,
        }
    }

    /// A grey material: the same medium in every channel.
    #[must_use]
    pub fn grey(medium: Medium, gloss: Gloss) -> Self {
        Self::new([medium; 3], gloss)
    }

    /// The exit weight of `model` in `channel`'s medium.
    #[must_use]
    pub fn exit(&self, model: ExitModel, channel: usize) -> &ExitWeight {
        let row = match model {
            ExitModel::Diffuse => 0,
            ExitModel::Diffusion => 1,
        };
        &self.exits[row][channel.min(2)]
    }

    /// The channels whose eye paths are traced: `[0]` for grey, else `[0, 1, 2]`.
    #[must_use]
    pub fn traced_channels(&self) -> &'static [usize] {
        if self.grey {
            &[0]
        } else {
            &[0, 1, 2]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_found_case_insensitively_and_are_valid_media() {
        assert_eq!(
            preset("skimmilk").unwrap().sigma_a,
            [0.0014, 0.0025, 0.0142]
        );
        assert_eq!(
            preset("MARBLE").unwrap().sigma_s_reduced,
            [2.19, 2.62, 3.00]
        );
        assert!(preset("marble2").is_none());
        for p in &PRESETS {
            for c in 0..3 {
                Medium::new(p.sigma_a[c], p.sigma_s_reduced[c], 0.0, PRESET_ETA).unwrap();
            }
        }
    }
}
