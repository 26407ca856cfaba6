//! Named materials with measured optical constants.
//!
//! Conductors: `(n, k)` at 650 / 550 / 450 nm (the r, g, b channels), linearly interpolated from
//! the refractiveindex.info database (CC0): Rakić et al. 1998 (Brendel–Bormann model) for gold,
//! silver, copper and aluminium; Johnson & Christy 1972/1974 for chromium, iron and titanium.
//! Dielectrics: Schott N-BK7 (glass), Hale & Querry 1973 (water), Phillip & Taft 1964
//! (diamond), and the customary `n = 1.5` of plastics (`F0 = 0.04`).
//!
//! Every preset uses the physical form and Beckmann's distribution. Conductors: Smith masking,
//! conductor Fresnel, no diffuse term, `m = 0.2`. Glass, water and diamond: V-cavity masking,
//! dielectric Fresnel, no diffuse term (their colour comes from what they transmit, which a BRDF
//! does not model), `m` 0.1, 0.05 and 0.05. Plastic: V-cavity, dielectric, diffuse 0.5,
//! `m = 0.3` (the default material).

use super::material::{Fresnel, Masking, Material};
use glam::Vec3;

/// A named material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// The name, lower case.
    pub name: &'static str,
    /// The material.
    pub material: Material,
}

const fn conductor(name: &'static str, eta: [f32; 3], k: [f32; 3]) -> Preset {
    Preset {
        name,
        material: Material {
            masking: Masking::Smith,
            fresnel: Fresnel::Conductor,
            roughness: 0.2,
            diffuse: Vec3::ZERO,
            eta: Vec3::from_array(eta),
            k: Vec3::from_array(k),
            ..Material::DEFAULT
        },
    }
}

const fn dielectric(name: &'static str, eta: [f32; 3], roughness: f32, diffuse: f32) -> Preset {
    Preset {
        name,
        material: Material {
            roughness,
            diffuse: Vec3::splat(diffuse),
            eta: Vec3::from_array(eta),
            ..Material::DEFAULT
        },
    }
}

/// Every preset, in the order of the contract.
pub const PRESETS: [Preset; 11] = [
    conductor("gold", [0.1830, 0.4211, 1.3734], [3.4242, 2.3459, 1.7704]),
    conductor("silver", [0.1594, 0.1451, 0.1355], [3.9291, 3.1900, 2.3808]),
    conductor("copper", [0.2711, 0.6769, 1.3164], [3.6092, 2.6248, 2.2921]),
    conductor(
        "aluminium",
        [1.3456, 0.9652, 0.6172],
        [7.4746, 6.3995, 5.3031],
    ),
    conductor(
        "chromium",
        [3.1071, 3.1812, 2.3230],
        [3.3314, 3.3291, 3.1350],
    ),
    conductor("iron", [2.9114, 2.9497, 2.5845], [3.0893, 2.9318, 2.7670]),
    conductor(
        "titanium",
        [2.7407, 2.5418, 2.2670],
        [3.8143, 3.4345, 3.0385],
    ),
    dielectric("glass", [1.5145, 1.5185, 1.5253], 0.1, 0.0),
    dielectric("water", [1.331, 1.333, 1.337], 0.05, 0.0),
    dielectric("plastic", [1.5, 1.5, 1.5], 0.3, 0.5),
    dielectric("diamond", [2.4093, 2.4227, 2.4392], 0.05, 0.0),
];

/// Other spellings accepted by [`Material::preset`].
const ALIASES: [(&str, &str); 1] = [("aluminum", "aluminium")];

impl Material {
    /// The preset called `name`, compared case-insensitively (`"Gold"`, `"ALUMINUM"`, …).
    #[must_use]
    pub fn preset(name: &str) -> Option<Material> {
        let name = ALIASES
            .iter()
            .find(|(alias, _)| alias.eq_ignore_ascii_case(name))
            .map_or(name, |(_, canonical)| canonical);
        PRESETS
            .iter()
            .find(|p| p.name.eq_ignore_ascii_case(name))
            .map(|p| p.material)
    }
}
