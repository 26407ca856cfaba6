//! Materials: the default, the presets, validation.

use super::boundary::{checked, ffi_boundary, material, try_out, try_ref};
use super::error::{Failure, Place};
use super::types::{cook_torrance_material, cook_torrance_status};
use crate::model::Material;
use std::ffi::CStr;
use std::os::raw::c_char;

/// Writes the default material to `*out`: PHYSICAL, BECKMANN, V_CAVITY, DIELECTRIC, no flags,
/// `roughness = roughness2 = 0.3`, `weight2 = 0`, `diffuse = 0.5`, `specular = 1`,
/// `eta = 1.5`, `k = 0`.
///
/// # Safety
/// `out` is NULL or points to a writable `cook_torrance_material`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_material_default(
    out: *mut cook_torrance_material,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_material_default", {
        let out = try_out!(out);
        // SAFETY: checked non-NULL and aligned; writable by the caller's promise.
        unsafe { out.write((&Material::DEFAULT).into()) };
        Ok(())
    })
}

/// Writes the preset `name` to `*out`. Names, case-insensitive: `gold`, `silver`, `copper`,
/// `aluminium` (alias `aluminum`), `chromium`, `iron`, `titanium` (conductors, with `eta` and
/// `k` measured at 650 / 550 / 450 nm for r, g, b), `glass`, `water`, `plastic`, `diamond`
/// (dielectrics). An unknown name gives `COOK_TORRANCE_STATUS_INVALID_ARGUMENT`. The README's
/// preset table lists every value with its source; the fields of `*out` are the values.
///
/// # Safety
/// `name` is NULL or a NUL-terminated string; `out` is NULL or points to a writable
/// `cook_torrance_material`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_material_preset(
    name: *const c_char,
    out: *mut cook_torrance_material,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_material_preset", {
        let name = checked(name.cast_mut(), "name")?;
        let out = try_out!(out);
        // SAFETY: non-NULL; NUL-terminated by the caller's promise.
        let name = unsafe { CStr::from_ptr(name) };
        let preset = name
            .to_str()
            .ok()
            .and_then(Material::preset)
            .ok_or(Failure::Argument(
                "name",
                "is not a known preset (see cook_torrance_material_preset)",
            ))?;
        // SAFETY: checked non-NULL and aligned; writable by the caller's promise.
        unsafe { out.write((&preset).into()) };
        Ok(())
    })
}

/// `COOK_TORRANCE_STATUS_OK` if `*m` passes validation (see `cook_torrance_material`), else
/// `COOK_TORRANCE_STATUS_INVALID_MATERIAL` with the first bad field in the last error.
///
/// # Safety
/// `m` is NULL or points to a readable `cook_torrance_material`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_material_validate(
    m: *const cook_torrance_material,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_material_validate", {
        material(try_ref!(m), Place::Single("m")).map(|_| ())
    })
}
