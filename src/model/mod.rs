//! The reflectance model in pure Rust: no `unsafe`, no FFI types.
//!
//! Conventions: `n` is the surface normal, `l` points from the surface towards the light, `v`
//! towards the viewer. In the notation of pbrt, `θ_i` is the angle of `l` from `n`, `θ_o` that
//! of `v` and `θ_m` that of the half vector `h = normalize(l + v)`.

pub mod distribution;
pub mod eval;
pub mod fresnel;
pub mod geometry;
pub mod masking;
pub mod material;
pub mod math;
pub mod presets;
pub mod sample;

pub(crate) use eval::eval_geometry_channels;
pub use eval::{Terms, eval, eval_geometry, eval_terms};
pub use fresnel::is_grey;
pub use geometry::{Geometry, is_valid_direction};
pub(crate) use material::material_fields;
pub use material::{
    Distribution, Field, FieldKind, Flags, Form, Fresnel, Masking, Material, MaterialError,
};
pub use presets::{PRESETS, Preset};
pub use sample::{Lobe, Sample, is_valid_u, pdf, sample};
