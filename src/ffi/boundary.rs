//! The panic boundary and the checks every pointer goes through before it is dereferenced.

use super::error::{self, Failure, Place};
use super::types::{cook_torrance_material, cook_torrance_status, cook_torrance_vec3};
use crate::model::{Azimuths, Material, is_valid_direction};
use glam::Vec3;
use std::mem::size_of;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Wraps the body of an exported function: a caught panic becomes
/// `COOK_TORRANCE_STATUS_PANIC` (or the given neutral value), a `Failure` becomes its status
/// and this thread's last-error message, prefixed with the function's name.
///
/// - `ffi_boundary!("name", { body returning Result<(), Failure> })` returns a status.
/// - `ffi_boundary!("name", on_panic = value, { body returning T })` returns `T`.
///
/// The body is a `move` closure: it holds the arguments themselves (every one `Copy`: pointers,
/// numbers, small structs of numbers), which `catch_unwind` passes to it through memory once,
/// where a borrowing closure would hold pointers to copies of them.
macro_rules! ffi_boundary {
    ($function:literal, on_panic = $on_panic:expr, $body:block) => {
        $crate::ffi::boundary::run_value($function, $on_panic, move || $body)
    };
    ($function:literal, $body:block) => {
        $crate::ffi::boundary::run(
            $function,
            move || -> ::std::result::Result<(), $crate::ffi::error::Failure> { $body },
        )
    };
}
pub(crate) use ffi_boundary;

/// `&*ptr`, checked: NULL and misaligned pointers are failures naming the argument.
macro_rules! try_ref {
    ($ptr:ident) => {
        // SAFETY: the caller of the exported function promises that a non-NULL pointer points
        // to a readable object; NULL and misalignment are checked.
        unsafe { $crate::ffi::boundary::checked(($ptr).cast_mut(), stringify!($ptr)).map(|p| &*p)? }
    };
}
pub(crate) use try_ref;

/// A checked pointer to the output object of a single-result function.
macro_rules! try_out {
    ($ptr:ident) => {
        $crate::ffi::boundary::checked($ptr, stringify!($ptr))?
    };
}
pub(crate) use try_out;

#[doc(hidden)]
pub(crate) fn run(
    function: &'static str,
    body: impl FnOnce() -> Result<(), Failure>,
) -> cook_torrance_status {
    // The failure is recorded inside the unwinding boundary, so that what crosses it is the
    // 4-byte status: a `Result<(), Failure>` (72 bytes) is moved through memory out of
    // `catch_unwind` and tested there, a few dozen instructions of every call.
    catch_unwind(AssertUnwindSafe(|| {
        #[cfg(feature = "test-hooks")]
        super::test_hooks::maybe_panic();
        match body() {
            Ok(()) => cook_torrance_status::Ok,
            Err(failure) => failed(function, &failure),
        }
    }))
    .unwrap_or_else(|_| panicked(function, cook_torrance_status::Panic))
}

/// Records `failure` as this thread's last error and returns its status.
#[cold]
#[inline(never)]
fn failed(function: &'static str, failure: &Failure) -> cook_torrance_status {
    error::record(function, failure);
    failure.status()
}

/// Records a caught panic as this thread's last error and returns `on_panic`.
#[cold]
fn panicked<T>(function: &'static str, on_panic: T) -> T {
    error::record(
        function,
        &"internal error (a Rust panic was caught); please report it",
    );
    on_panic
}

#[doc(hidden)]
pub(crate) fn run_value<T>(function: &'static str, on_panic: T, body: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|_| panicked(function, on_panic))
}

/// `ptr` if it is non-NULL and aligned for `T`.
pub(crate) fn checked<T>(ptr: *mut T, name: &'static str) -> Result<*mut T, Failure> {
    if ptr.is_null() {
        Err(Failure::Null(name))
    } else if !ptr.is_aligned() {
        Err(Failure::Misaligned(name))
    } else {
        Ok(ptr)
    }
}

/// The bytes `[start, end)` of a caller's array, for overlap checks.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Span {
    start: usize,
    end: usize,
    name: &'static str,
}

/// The span of `count` elements at `ptr` (non-NULL, aligned, inside the address space).
pub(crate) fn span<T>(ptr: *const T, count: usize, name: &'static str) -> Result<Span, Failure> {
    let ptr = checked(ptr.cast_mut(), name)?;
    let start = ptr as usize;
    let end = count
        .checked_mul(size_of::<T>())
        .filter(|&bytes| bytes <= isize::MAX as usize)
        .and_then(|bytes| start.checked_add(bytes))
        .ok_or(Failure::TooLarge(name))?;
    Ok(Span { start, end, name })
}

impl Span {
    /// The span of no bytes, which overlaps nothing.
    pub(crate) const EMPTY: Span = Span {
        start: 0,
        end: 0,
        name: "",
    };

    fn overlaps(&self, other: &Span) -> bool {
        self.start < other.end && other.start < self.end
    }
}

/// Every output disjoint from every input and from every other output.
pub(crate) fn ensure_disjoint(outputs: &[Span], inputs: &[Span]) -> Result<(), Failure> {
    for (i, out) in outputs.iter().enumerate() {
        let others = inputs.iter().chain(&outputs[i + 1..]);
        if let Some(other) = others.into_iter().find(|s| out.overlaps(s)) {
            return Err(Failure::Overlap(out.name, other.name));
        }
    }
    Ok(())
}

/// The slice behind a span checked by [`span`].
///
/// # Safety
/// `ptr` and `count` are those `span` checked, and the caller of the exported function promises
/// that they denote readable memory that nothing writes during the call.
pub(crate) unsafe fn slice<'a, T>(ptr: *const T, count: usize) -> &'a [T] {
    // SAFETY: non-NULL, aligned and sized as checked; readable by the caller's promise.
    unsafe { std::slice::from_raw_parts(ptr, count) }
}

/// The mutable slice behind a span checked by [`span`] and [`ensure_disjoint`].
///
/// # Safety
/// As for [`slice`], and writable; disjointness from every other slice of the call was checked.
pub(crate) unsafe fn slice_mut<'a, T>(ptr: *mut T, count: usize) -> &'a mut [T] {
    // SAFETY: as for `slice`; no other slice of this call aliases it.
    unsafe { std::slice::from_raw_parts_mut(ptr, count) }
}

/// The name of the first zero or non-finite vector of `vectors`, if any.
pub(crate) fn first_invalid_direction(
    vectors: &[(&'static str, cook_torrance_vec3)],
) -> Option<&'static str> {
    vectors
        .iter()
        .find(|(_, w)| !is_valid_direction(Vec3::from(*w)))
        .map(|(name, _)| *name)
}

/// `Failure::Direction` naming the first zero or non-finite vector of `vectors`.
pub(crate) fn check_directions(
    vectors: &[(&'static str, cook_torrance_vec3)],
) -> Result<(), Failure> {
    first_invalid_direction(vectors).map_or(Ok(()), |name| Err(Failure::Direction(name)))
}

/// The model's view of a C material, after checking its enumerations, flags and ranges.
///
/// Inlined where it is called, so that the material's address comes back in a register: the
/// common case is a few comparisons ([`Material::is_in_range`]); a material that fails them
/// goes to [`checked_material`], which names the first field at fault.
#[inline(always)]
pub(crate) fn material(raw: &cook_torrance_material, place: Place) -> Result<&Material, Failure> {
    if let Ok(m) = known(raw)
        && m.is_in_range()
    {
        return Ok(m);
    }
    checked_material(raw, place)
}

/// [`material`] field by field: the first unknown enumeration value or flag, else the first
/// field out of range ([`Material::validate`]).
#[cold]
#[inline(never)]
fn checked_material(raw: &cook_torrance_material, place: Place) -> Result<&Material, Failure> {
    let m = known(raw).map_err(|(field, value)| Failure::UnknownEnum {
        material: place,
        field,
        value,
    })?;
    m.validate().map_err(|e| Failure::Material(place, e))?;
    Ok(m)
}

/// `raw` as the model's material when every enumeration field holds a known value and the
/// flags known bits, else the first field that does not and its value.
#[inline(always)]
fn known(raw: &cook_torrance_material) -> Result<&Material, (&'static str, u32)> {
    if let Some(unknown) = raw.unknown_value() {
        return Err(unknown);
    }
    // SAFETY: the layouts agree field for field (asserted where both are generated, in
    // `types`), and every enumeration field was just checked to hold a discriminant of its Rust
    // enum and the flags known bits.
    Ok(unsafe { &*std::ptr::from_ref(raw).cast::<Material>() })
}

/// [`material`], refused when anisotropic: the version 1 functions have no tangent, and the
/// message names `instead`, the function that has one.
pub(crate) fn isotropic_material<'a>(
    raw: &'a cook_torrance_material,
    place: Place,
    instead: &'static str,
) -> Result<&'a Material, Failure> {
    let m = material(raw, place)?;
    if m.is_anisotropic() {
        return Err(Failure::Anisotropic {
            material: place,
            roughness: m.roughness,
            roughness_y: m.roughness_y,
            instead,
        });
    }
    Ok(m)
}

/// `Failure::Direction` for a zero or non-finite `t`, `Failure::Argument` for one parallel to
/// `n` (which must be valid).
pub(crate) fn check_tangent(n: cook_torrance_vec3, t: cook_torrance_vec3) -> Result<(), Failure> {
    check_directions(&[("t", t)])?;
    if Azimuths::is_valid_tangent(n.into(), t.into()) {
        Ok(())
    } else {
        Err(Failure::Argument(
            "t",
            "is parallel to n (within 1e-6 rad): no tangent frame",
        ))
    }
}
