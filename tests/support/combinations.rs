//! Every value of every enumeration of a material, for tests that sweep them all.

use cook_torrance::model::{Distribution, Form, Fresnel, Masking};

/// Every form.
pub const FORMS: [Form; 3] = [Form::Physical, Form::Tog1982, Form::Lecture];
/// Every distribution.
pub const DISTRIBUTIONS: [Distribution; 3] = [
    Distribution::Beckmann,
    Distribution::Ggx,
    Distribution::BlinnPhong,
];
/// Every masking term.
pub const MASKINGS: [Masking; 2] = [Masking::VCavity, Masking::Smith];
/// Every Fresnel term.
pub const FRESNELS: [Fresnel; 4] = [
    Fresnel::Dielectric,
    Fresnel::Conductor,
    Fresnel::Schlick,
    Fresnel::One,
];

/// Every (form, distribution, masking, Fresnel), form slowest.
pub fn all() -> impl Iterator<Item = (Form, Distribution, Masking, Fresnel)> {
    FORMS.into_iter().flat_map(|form| {
        DISTRIBUTIONS.into_iter().flat_map(move |d| {
            MASKINGS
                .into_iter()
                .flat_map(move |g| FRESNELS.into_iter().map(move |f| (form, d, g, f)))
        })
    })
}
