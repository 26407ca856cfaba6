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
/// `aluminium` (alias `aluminum`), `chromium`, `iron`, `titanium` (conductors), `glass`,
/// `water`, `plastic`, `diamond` (dielectrics). An unknown name gives
/// `COOK_TORRANCE_STATUS_INVALID_ARGUMENT`.
///
/// Conductors: `eta` and `k` at 650 / 550 / 450 nm (r, g, b) from refractiveindex.info —
/// Rakić et al. 1998 (Brendel–Bormann) for gold (n 0.1830 0.4211 1.3734, k 3.4242 2.3459
/// 1.7704), silver (n 0.1594 0.1451 0.1355, k 3.9291 3.1900 2.3808), copper (n 0.2711 0.6769
/// 1.3164, k 3.6092 2.6248 2.2921) and aluminium (n 1.3456 0.9652 0.6172, k 7.4746 6.3995
/// 5.3031); Johnson & Christy for chromium (n 3.1071 3.1812 2.3230, k 3.3314 3.3291 3.1350),
/// iron (n 2.9114 2.9497 2.5845, k 3.0893 2.9318 2.7670) and titanium (n 2.7407 2.5418 2.2670,
/// k 3.8143 3.4345 3.0385). All conductors: BECKMANN, SMITH, CONDUCTOR, `roughness = 0.2`,
/// `diffuse = 0`, `specular = 1`.
///
/// Dielectrics (DIELECTRIC Fresnel, BECKMANN, V_CAVITY, `k = 0`): glass = Schott N-BK7
/// (eta 1.5145 1.5185 1.5253, roughness 0.1, diffuse 0); water = Hale & Querry (eta 1.331
/// 1.333 1.337, roughness 0.05, diffuse 0); diamond = Phillip & Taft (eta 2.4093 2.4227
/// 2.4392, roughness 0.05, diffuse 0); plastic = eta 1.5, roughness 0.3, diffuse 0.5 (the
/// default material). Form PHYSICAL and no flags throughout.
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
