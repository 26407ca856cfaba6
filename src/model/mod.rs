//! The reflectance model in pure Rust: no `unsafe`, no FFI types.
//!
//! Names, the same in every file (the README maps them to the C API): `n` is the surface
//! normal, `l` points from the surface towards the light and `v` towards the viewer, in any
//! frame; in the local frame of a lobe (`z = n`) they are `wi` and `wo`, and the half vector
//! (a micro-normal) is `wm`. In the notation of pbrt, `θ_i` is the angle of `l` from `n`, `θ_o`
//! that of `v`, `θ_m` that of `wm` and `θ_d` the angle between `v` and `wm`. A [`Material`] is
//! called `material`; `m` is always a roughness (Cook & Torrance's symbol); the cosines of one
//! configuration are its `geometry` ([`Geometry`]); `g` is the masking term `G`.

pub(crate) mod anisotropy;
pub mod distribution;
pub mod enums;
pub mod eval;
pub mod fresnel;
pub mod geometry;
pub mod masking;
pub mod material;
pub mod math;
pub mod multiscatter;
pub mod presets;
pub mod sample;
pub mod slope_starts;

pub(crate) use enums::abi_enums;
pub use eval::{Terms, eval, eval_geometry, eval_tangent, eval_terms, eval_terms_tangent};
pub use fresnel::is_grey;
pub use geometry::{Azimuths, Geometry, is_valid_direction};
pub(crate) use material::material_fields;
pub use material::{
    Distribution, Field, FieldKind, Flags, Form, Fresnel, Masking, Material, MaterialError,
    Multiscatter,
};
pub use presets::{PRESETS, Preset};
pub use sample::{Lobe, Sample, is_valid_u, pdf, pdf_tangent, sample, sample_tangent};
