//! The C ABI: the functions and types of `include/cook_torrance.h`, generated from this module
//! by cbindgen.
//!
//! Every exported function is a thin, checked translation into [`crate::model`] and
//! [`crate::batch`]: its body runs inside `ffi_boundary!` (no panic crosses into C), every
//! pointer goes through the checks of [`boundary`] (NULL, alignment, size, overlap) before it is
//! dereferenced, enumerations arrive as `uint32_t` and are checked, and failures set this
//! thread's last-error message, naming the argument.

#![allow(non_camel_case_types)]

// Declared in the order the header presents them: types, versions and errors, materials,
// evaluation.
pub mod types;
pub mod info;
pub mod material;
pub mod eval;
pub mod sample;
pub mod hits;
pub mod picture;
pub mod boundary;
pub(crate) mod error;
#[cfg(feature = "test-hooks")]
pub mod test_hooks;

pub use eval::*;
pub use hits::*;
pub use info::*;
pub use material::*;
pub use picture::*;
pub use sample::*;
pub use types::*;
