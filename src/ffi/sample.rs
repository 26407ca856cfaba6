//! Importance sampling and its density.

use super::boundary::{
    Span, check_directions, check_tangent, ensure_disjoint, ffi_boundary, isotropic_material,
    material, slice, slice_mut, span, try_out, try_ref,
};
use super::error::{Failure, Place};
use super::types::{
    cook_torrance_material, cook_torrance_sample_result, cook_torrance_status, cook_torrance_vec3,
};
use crate::batch;
use crate::model::{self, Sample};
use glam::Vec3;
use std::os::raw::c_float;

/// Samples a light direction for material `*m`, normal `n` and view direction `v` (any frame,
/// any lengths) with the numbers `u0` (which lobe), `u1`, `u2` (the direction), each in [0, 1],
/// and writes it to `*out`.
///
/// Lobes and strategies: the diffuse lobe is chosen with probability `Y(kd)/(Y(kd) +
/// Y(ks·F(n·v)))` (luminances; 1 when both are 0) and sampled cosine-weighted; a specular lobe
/// (of two, by `weight2`) samples the visible normals for Smith masking with Beckmann (Jakob
/// 2014) or GGX (Heitz 2018), and `D(h)(n·h)` otherwise. A `COOK_TORRANCE_MULTISCATTER_LOBE`
/// material adds its multiscatter lobe (`out->lobe` `COOK_TORRANCE_LOBE_MULTISCATTER`),
/// sampled cosine-weighted; its three lobes are chosen in proportion to `Y(kd)`, `Y(ks·F(n·v))
/// E(n·v)` and the multiscatter lobe's albedo `Y(ks·F_ms (1 − E(n·v)))` (the README's
/// "Importance sampling"). `out->pdf` is the exact density of
/// `out->l` over solid angle, lobe choices included: exactly `cook_torrance_pdf(m, n, out->l,
/// v)` at the caller's own `n` and `v`, and `out->weight = eval(m, n, out->l, v)/pdf`, whatever
/// their lengths (they are normalized in double precision). A lobe of probability 0 is never
/// chosen, whatever `u0`. A sample below the surface, or a `v` below it, is a failed sample
/// (`pdf` 0, `weight` 0, `l` the unit normal): not an error.
///
/// Errors: NULL `m` or `out`; invalid material; zero or non-finite `n` or `v`, a `u` outside
/// [0, 1], or an anisotropic material (use `cook_torrance_sample_tangent`)
/// (`COOK_TORRANCE_STATUS_INVALID_ARGUMENT`). `*out` is written only on success.
///
/// # Safety
/// `m` is NULL or points to a readable material; `out` is NULL or points to a writable
/// `cook_torrance_sample_result`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_sample(
    m: *const cook_torrance_material,
    n: cook_torrance_vec3,
    v: cook_torrance_vec3,
    u0: c_float,
    u1: c_float,
    u2: c_float,
    out: *mut cook_torrance_sample_result,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_sample", {
        let m = isotropic_material(
            try_ref!(m),
            Place::Single("m"),
            "cook_torrance_sample_tangent",
        )?;
        let out = try_out!(out);
        let u = check_sample_inputs(n, None, v, [u0, u1, u2])?;
        let s = batch::single::sample(m, n.into(), None, v.into(), u);
        // SAFETY: checked non-NULL and aligned; writable by the caller's promise.
        unsafe { out.write(s.into()) };
        Ok(())
    })
}

/// Writes to `*out` the solid-angle density with which `cook_torrance_sample` returns `l` for
/// material `*m`, normal `n` and view direction `v`; 0 below the surface. It integrates to the
/// probability of a valid sample, which can be below 1.
///
/// Errors: NULL `m` or `out`; invalid material; zero or non-finite `n`, `l` or `v`; an
/// anisotropic material (use `cook_torrance_pdf_tangent`).
///
/// # Safety
/// `m` is NULL or points to a readable material; `out` is NULL or points to a writable float.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_pdf(
    m: *const cook_torrance_material,
    n: cook_torrance_vec3,
    l: cook_torrance_vec3,
    v: cook_torrance_vec3,
    out: *mut c_float,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_pdf", {
        let m = isotropic_material(try_ref!(m), Place::Single("m"), "cook_torrance_pdf_tangent")?;
        let out = try_out!(out);
        check_directions(&[("n", n), ("l", l), ("v", v)])?;
        let p = batch::single::pdf(m, n.into(), None, l.into(), v.into());
        // SAFETY: checked non-NULL and aligned; writable by the caller's promise.
        unsafe { out.write(p) };
        Ok(())
    })
}

/// `cook_torrance_sample` in the frame of the tangent `t` (any vector not parallel to `n`),
/// which fixes the sampling frame even for an isotropic material: the frame of an anisotropic
/// one (`roughness` along `t`, `roughness_y` along `n × t`), whose visible normals are sampled
/// stretched (Heitz 2018 for GGX, Jakob 2014 for Beckmann, in the space of roughness 1).
/// `out->pdf` is `cook_torrance_pdf_tangent(m, n, t, out->l, v)` and `out->weight`
/// `cook_torrance_eval_tangent(…)/pdf`.
///
/// Errors: those of `cook_torrance_sample` (an anisotropic material is valid here), and a
/// zero, non-finite or parallel `t` (`COOK_TORRANCE_STATUS_INVALID_ARGUMENT`).
///
/// # Safety
/// `m` is NULL or points to a readable material; `out` is NULL or points to a writable
/// `cook_torrance_sample_result`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_sample_tangent(
    m: *const cook_torrance_material,
    n: cook_torrance_vec3,
    t: cook_torrance_vec3,
    v: cook_torrance_vec3,
    u0: c_float,
    u1: c_float,
    u2: c_float,
    out: *mut cook_torrance_sample_result,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_sample_tangent", {
        let m = material(try_ref!(m), Place::Single("m"))?;
        let out = try_out!(out);
        let u = check_sample_inputs(n, Some(t), v, [u0, u1, u2])?;
        let s = batch::single::sample(m, n.into(), Some(t.into()), v.into(), u);
        // SAFETY: checked non-NULL and aligned; writable by the caller's promise.
        unsafe { out.write(s.into()) };
        Ok(())
    })
}

/// `cook_torrance_pdf` in the frame of the tangent `t`: the density of
/// `cook_torrance_sample_tangent`.
///
/// Errors: those of `cook_torrance_pdf` (an anisotropic material is valid here), and a zero,
/// non-finite or parallel `t`.
///
/// # Safety
/// `m` is NULL or points to a readable material; `out` is NULL or points to a writable float.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_pdf_tangent(
    m: *const cook_torrance_material,
    n: cook_torrance_vec3,
    t: cook_torrance_vec3,
    l: cook_torrance_vec3,
    v: cook_torrance_vec3,
    out: *mut c_float,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_pdf_tangent", {
        let m = material(try_ref!(m), Place::Single("m"))?;
        let out = try_out!(out);
        check_directions(&[("n", n), ("l", l), ("v", v)])?;
        check_tangent(n, t)?;
        let p = batch::single::pdf(m, n.into(), Some(t.into()), l.into(), v.into());
        // SAFETY: checked non-NULL and aligned; writable by the caller's promise.
        unsafe { out.write(p) };
        Ok(())
    })
}

/// `cook_torrance_sample` for `count` elements: `out[i]` samples `n[i]`, `v[i]` with the numbers
/// `u[3i]`, `u[3i+1]`, `u[3i+2]`. An invalid element (zero or non-finite vector, number outside
/// [0, 1]) gets a failed sample (all zero) while the others are sampled, and the call returns
/// `COOK_TORRANCE_STATUS_INVALID_ARGUMENT` with the first bad index in the last error. A NULL or
/// misaligned pointer, an invalid material, or an `out` overlapping an input writes nothing.
/// `count == 0` succeeds at once.
///
/// # Safety
/// `n`, `v` and `out` are NULL or hold `count` elements, `u` is NULL or holds `3 * count`
/// floats; readable (`out` writable), and not written by another thread during the call.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_sample_batch(
    m: *const cook_torrance_material,
    n: *const cook_torrance_vec3,
    v: *const cook_torrance_vec3,
    u: *const c_float,
    out: *mut cook_torrance_sample_result,
    count: usize,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_sample_batch", {
        if count == 0 {
            return Ok(());
        }
        let m = isotropic_material(try_ref!(m), Place::Single("m"), "cook_torrance_sample_hits")?;
        let u_count = count.checked_mul(3).ok_or(Failure::TooLarge("u"))?;
        let inputs: [Span; 3] = [
            span(n, count, "n")?,
            span(v, count, "v")?,
            span(u, u_count, "u")?,
        ];
        ensure_disjoint(&[span(out, count, "out")?], &inputs)?;
        // SAFETY: every span was checked and `out` is disjoint from the inputs; the vectors
        // have the layout of `Vec3`, three floats that of `[f32; 3]`, and a sample result that
        // of `Sample` (asserted in `types`), into which only valid values are written.
        let (n, v, u, out) = unsafe {
            (
                slice(n.cast::<Vec3>(), count),
                slice(v.cast::<Vec3>(), count),
                slice(u.cast::<[f32; 3]>(), count),
                slice_mut(out.cast::<Sample>(), count),
            )
        };
        batch::sample_aos(m, n, v, u, out).map_err(Failure::Elements)
    })
}

/// The checks of the per-call samplers' inputs, in the order of their parameters: `n` and `v`
/// directions, `t` (where there is one) a tangent of `n`, `u` each in [0, 1]. Returns `u`.
fn check_sample_inputs(
    n: cook_torrance_vec3,
    t: Option<cook_torrance_vec3>,
    v: cook_torrance_vec3,
    u: [f32; 3],
) -> Result<[f32; 3], Failure> {
    check_directions(&[("n", n), ("v", v)])?;
    if let Some(t) = t {
        check_tangent(n, t)?;
    }
    if model::is_valid_u(u) {
        Ok(u)
    } else {
        Err(Failure::Argument("u0, u1, u2", "must each be in [0, 1]"))
    }
}
