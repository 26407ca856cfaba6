//! Shading points (ABI 2): evaluation, density and sampling over strided streams with one
//! material per element.

use super::boundary::{
    Span, checked, ensure_disjoint, ffi_boundary, material, slice, slice_mut, span, try_ref,
};
use super::error::{Failure, Place};
use super::types::{
    cook_torrance_hits, cook_torrance_material, cook_torrance_rgb, cook_torrance_sample_result,
    cook_torrance_status, cook_torrance_stream,
};
use crate::batch::{self, Hits, Stream};
use crate::model::{Material, Sample};
use glam::Vec3;
use std::mem::size_of;
use std::os::raw::c_float;

/// Which function a call is: what it reads.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Function {
    Eval,
    Pdf,
    Sample,
}

/// The byte ranges a call reads, for the overlap check: at most the ten streams and the
/// materials.
struct Spans {
    items: [Span; 11],
    len: usize,
}

impl Spans {
    fn new() -> Self {
        Self {
            items: [Span::EMPTY; 11],
            len: 0,
        }
    }

    fn push(&mut self, span: Span) {
        self.items[self.len] = span;
        self.len += 1;
    }

    fn as_slice(&self) -> &[Span] {
        &self.items[..self.len]
    }
}

/// The view of stream `s` named `hits->{name}` holding `count > 0` values of `T`, or `None`
/// when not given (`required` makes that a failure). Checks alignment, stride and the address
/// range.
///
/// # Safety
/// The caller of the exported function promises that a given stream holds `count` values at
/// its stride, and that its bytes `[data, data + (count − 1)·stride + size)` are readable and not
/// written during the call.
unsafe fn stream<'a, T: Copy>(
    s: cook_torrance_stream,
    name: &'static str,
    count: usize,
    required: bool,
    spans: &mut Spans,
) -> Result<Option<Stream<'a, T>>, Failure> {
    if s.data.is_null() {
        return if required {
            Err(Failure::Null(name))
        } else {
            Ok(None)
        };
    }
    if !(s.data as usize).is_multiple_of(4) {
        return Err(Failure::Misaligned(name));
    }
    if !s.stride.is_multiple_of(4) {
        return Err(Failure::Argument(
            name,
            "has a stride that is not a multiple of 4",
        ));
    }
    let last = (count - 1)
        .checked_mul(s.stride)
        .filter(|&b| b <= isize::MAX as usize)
        .ok_or(Failure::TooLarge(name))?;
    // The bytes read: [data, data + (count − 1)·stride + size).
    let data = s.data.cast::<u8>();
    spans.push(span(data, last + size_of::<T>(), name)?);
    // SAFETY: aligned to 4 (the alignment of every stream type), the range checked above, and
    // those bytes readable and not written during the call by the caller's promise (API.md:
    // the bytes of a read stream).
    Ok(Some(unsafe {
        Stream::new(s.data.cast::<T>(), s.stride, count)
    }))
}

/// The checked streams of `hits` for `function`: required ones non-NULL, ignored ones not read.
///
/// # Safety
/// As for [`stream`], for every stream `function` reads.
unsafe fn checked_hits<'a>(
    hits: &cook_torrance_hits,
    function: Function,
    count: usize,
    spans: &mut Spans,
) -> Result<Hits<'a>, Failure> {
    // SAFETY: the caller's promise, for each stream read.
    unsafe {
        let light = function != Function::Sample;
        Ok(Hits {
            n: stream(hits.n, "hits->n", count, true, spans)?.expect("required"),
            t: stream(hits.t, "hits->t", count, false, spans)?,
            l: if light {
                stream(hits.l, "hits->l", count, true, spans)?
            } else {
                None
            },
            v: stream(hits.v, "hits->v", count, true, spans)?.expect("required"),
            material_id: stream(hits.material_id, "hits->material_id", count, false, spans)?,
            roughness: stream(hits.roughness, "hits->roughness", count, false, spans)?,
            roughness_y: stream(hits.roughness_y, "hits->roughness_y", count, false, spans)?,
            diffuse: stream(hits.diffuse, "hits->diffuse", count, false, spans)?,
            specular: stream(hits.specular, "hits->specular", count, false, spans)?,
            u: if light {
                None
            } else {
                stream(hits.u, "hits->u", count, true, spans)?
            },
        })
    }
}

/// The validated materials of a call with `count > 0` elements.
///
/// # Safety
/// `materials` is non-NULL and points to `material_count` readable materials.
unsafe fn materials_of<'a>(
    materials: *const cook_torrance_material,
    material_count: usize,
    spans: &mut Spans,
) -> Result<&'a [Material], Failure> {
    if material_count == 0 {
        return Err(Failure::Argument(
            "material_count",
            "is 0: every element needs a material",
        ));
    }
    spans.push(span(materials, material_count, "materials")?);
    // SAFETY: checked by `span`; readable by the caller's promise.
    let raw = unsafe { slice(materials, material_count) };
    for (i, m) in raw.iter().enumerate() {
        material(m, Place::Indexed(i))?;
    }
    // SAFETY: every material was validated, and `Material` has the layout of
    // `cook_torrance_material` (see `boundary::material`).
    Ok(unsafe { slice(raw.as_ptr().cast::<Material>(), material_count) })
}

/// The checked inputs of a call and its output slice of `count > 0` values of `T` (the
/// model's type of `Out`).
///
/// # Safety
/// As for the exported functions: every pointer is NULL or valid for the call.
unsafe fn inputs<'a, Out, T>(
    materials: *const cook_torrance_material,
    material_count: usize,
    hits: *const cook_torrance_hits,
    out: *mut Out,
    count: usize,
    function: Function,
) -> Result<(&'a [Material], Hits<'a>, &'a mut [T]), Failure> {
    const { assert!(size_of::<Out>() == size_of::<T>()) };
    if materials.is_null() {
        return Err(Failure::Null("materials"));
    }
    let hits = try_ref!(hits);
    checked(out, "out")?;
    let mut spans = Spans::new();
    // SAFETY: the caller's promise.
    let materials = unsafe { materials_of(materials, material_count, &mut spans)? };
    // SAFETY: the caller's promise.
    let hits = unsafe { checked_hits(hits, function, count, &mut spans)? };
    ensure_disjoint(&[span(out, count, "out")?], spans.as_slice())?;
    // SAFETY: checked by `span`, disjoint from every input; `Out` and `T` have one layout (the
    // model's types of the C structs, asserted in `types`), and only valid values are written.
    let out = unsafe { slice_mut(out.cast::<T>(), count) };
    Ok((materials, hits, out))
}

/// Evaluates `count` shading points: `out[i]` is `cook_torrance_eval_tangent` (when `hits->t`
/// is given) or `cook_torrance_eval` of `materials[hits->material_id[i]]` with the streamed
/// fields of element `i` substituted, within the accuracy bound (ABI 2).
///
/// Streams are Embree's buffer convention (`cook_torrance_stream`): fields of the caller's hit
/// records (stride `sizeof(record)`), separate arrays (stride `sizeof(element)`) or one value
/// for all (stride 0), without copies. `count == 0` succeeds at once.
///
/// Call errors, nothing written: `materials`, `hits`, `out` or a required stream's data NULL
/// (`COOK_TORRANCE_STATUS_NULL_POINTER`); `material_count == 0`; any of the materials invalid
/// (`COOK_TORRANCE_STATUS_INVALID_MATERIAL`, naming its index); a stream's data not aligned to
/// 4 bytes, a stride not a multiple of 4, a stream too long for the address space, or `out`
/// overlapping the bytes of a stream read or the materials
/// (`COOK_TORRANCE_STATUS_INVALID_ARGUMENT`). `hits->u` is not read.
///
/// Element errors, the others still computed: a zero or non-finite vector, a tangent parallel
/// to `n`, an id `>= material_count`, a streamed value invalid for its field (roughness `<= 0`,
/// `roughness_y < 0`, a negative colour, anything non-finite), an anisotropic element without
/// `t` or with `BLINN_PHONG`. The element's value is 0 and the call returns
/// `COOK_TORRANCE_STATUS_INVALID_ARGUMENT` naming the first (`hits->roughness[5] …`).
///
/// # Safety
/// `materials` is NULL or points to `material_count` readable materials, `hits` is NULL or
/// readable, each given stream holds `count` values at its stride and its bytes, from `data` to
/// the end of the last value, are readable, `out` is NULL or holds `count` writable values;
/// nothing is written by another thread during the call.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_eval_hits(
    materials: *const cook_torrance_material,
    material_count: usize,
    hits: *const cook_torrance_hits,
    out: *mut cook_torrance_rgb,
    count: usize,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_eval_hits", {
        if count == 0 {
            return Ok(());
        }
        // SAFETY: the caller's promise.
        let (materials, hits, out) = unsafe {
            inputs::<_, Vec3>(materials, material_count, hits, out, count, Function::Eval)?
        };
        batch::eval_hits(materials, &hits, out).map_err(Failure::Hits)
    })
}

/// The densities of `cook_torrance_sample_hits` at `hits->l`: `out[i]` is
/// `cook_torrance_pdf_tangent` (with `hits->t`) or `cook_torrance_pdf` of element `i`, with
/// the errors of `cook_torrance_eval_hits` (an invalid element gets 0).
///
/// # Safety
/// As for `cook_torrance_eval_hits`, with `count` writable floats at `out`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_pdf_hits(
    materials: *const cook_torrance_material,
    material_count: usize,
    hits: *const cook_torrance_hits,
    out: *mut c_float,
    count: usize,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_pdf_hits", {
        if count == 0 {
            return Ok(());
        }
        // SAFETY: the caller's promise.
        let (materials, hits, out) = unsafe {
            inputs::<_, f32>(materials, material_count, hits, out, count, Function::Pdf)?
        };
        batch::pdf_hits(materials, &hits, out).map_err(Failure::Hits)
    })
}

/// Samples `count` shading points: `out[i]` is `cook_torrance_sample_tangent` (with
/// `hits->t`, which fixes the sampling frame even of isotropic elements) or
/// `cook_torrance_sample` of element `i` with its numbers `hits->u[i]` (three floats in
/// [0, 1]), with the errors of `cook_torrance_eval_hits` (`hits->l` is not read, `hits->u` is
/// required); an invalid element gets a failed sample (`l` the unit normal, weight and pdf 0).
///
/// # Safety
/// As for `cook_torrance_eval_hits`, with `count` writable sample results at `out`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_sample_hits(
    materials: *const cook_torrance_material,
    material_count: usize,
    hits: *const cook_torrance_hits,
    out: *mut cook_torrance_sample_result,
    count: usize,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_sample_hits", {
        if count == 0 {
            return Ok(());
        }
        // SAFETY: the caller's promise.
        let (materials, hits, out) = unsafe {
            inputs::<_, Sample>(
                materials,
                material_count,
                hits,
                out,
                count,
                Function::Sample,
            )?
        };
        batch::sample_hits(materials, &hits, out).map_err(Failure::Hits)
    })
}
