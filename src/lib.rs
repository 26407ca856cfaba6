//! # cook_torrance
//!
//! The Cook–Torrance reflectance model (Cook & Torrance, "A Reflectance Model for Computer
//! Graphics", ACM TOG 1(1), 1982), exact to the paper, with the energy-correct normalization of
//! Walter et al. 2007 and what modern renderers use beside it: GGX and Blinn–Phong
//! distributions, height-correlated Smith masking, conductors with a complex index, two
//! roughness lobes.
//!
//! - [`model`]: the formulas, in pure Rust on `glam` types.
//! - [`lanes`]: the number types the model is written over: `f32`, and SIMD vectors for the
//!   batch kernels.
//! - [`batch`]: evaluation over slices.
//! - [`picture`]: PNG, EXR and HDR output of rendered pictures.
//! - [`ffi`]: the C ABI of `include/cook_torrance.h`, a thin checked translation of the two.
//!
//! ```
//! use cook_torrance::model::{Material, eval};
//! use glam::Vec3;
//!
//! let gold = Material::preset("gold").unwrap();
//! let n = Vec3::Z;
//! let rgb = eval(&gold, n, Vec3::new(0.3, 0.0, 1.0), Vec3::new(-0.3, 0.0, 1.0));
//! assert!(rgb.x > rgb.z); // gold reflects red more than blue
//! ```

#![deny(missing_docs)]

pub mod batch;
pub mod lanes;
pub mod ffi;
pub mod model;
pub mod picture;
