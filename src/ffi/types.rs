//! The plain-data types and constants of the C ABI.

use crate::model::{
    Distribution, Flags, Form, Fresnel, Lobe, Masking, Material, Multiscatter, Sample, Terms,
    abi_enums, material_fields,
};
use glam::Vec3;
use std::ffi::c_void;
use std::mem::{align_of, offset_of, size_of};
use std::os::raw::c_float;

/// The result of every fallible function. Values are never reused or renumbered.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum cook_torrance_status {
    /// Success.
    Ok = 0,
    /// A required pointer was NULL.
    NullPointer = 1,
    /// A non-material argument is invalid: non-finite or zero vector, overlapping or misaligned
    /// buffers, bad size, unknown name or file extension.
    InvalidArgument = 2,
    /// A material field is out of range (see `cook_torrance_material`).
    InvalidMaterial = 3,
    /// A file could not be written.
    Io = 4,
    /// An internal error was caught; please report it.
    Panic = 5,
}

/// Declares the `COOK_TORRANCE_*` constant of every value of the table of `abi_enums!`, and
/// their Rust declarations as text for cbindgen (which does not expand macros).
macro_rules! define_c_constants {
    ($(
        $(#[doc = $doc:literal])*
        $ty:ident { $($(#[doc = $vdoc:literal])* $variant:ident = $value:literal => $c_name:ident,)+ }
    )+) => {
        $($(
            $(#[doc = $vdoc])*
            pub const $c_name: u32 = $value;
            const _: () = assert!($ty::$variant as u32 == $c_name);
        )+)+

        /// The Rust declarations of the enumeration constants, as text.
        const ENUM_CONSTANTS_DECLARATION: &str = concat!($($(
            $("///", $vdoc, "\n",)* "pub const ", stringify!($c_name), ": u32 = ",
            stringify!($value), ";\n",
        )+)+);
    };
}
abi_enums!(define_c_constants);

/// Flag bit: if `n·v < 0`, `n` is negated before evaluation.
pub const COOK_TORRANCE_FLAG_TWO_SIDED: u32 = 1;
const _: () = assert!(Flags::TWO_SIDED.bits() == COOK_TORRANCE_FLAG_TWO_SIDED);

/// The version of the ABI described by this header; `cook_torrance_abi_version()` returns the
/// version of the library actually loaded.
pub const COOK_TORRANCE_ABI_VERSION: u32 = 2;

/// A direction or position, 12 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct cook_torrance_vec3 {
    /// x.
    pub x: c_float,
    /// y.
    pub y: c_float,
    /// z.
    pub z: c_float,
}

/// A linear RGB colour, 12 bytes. Nothing is clamped to [0, 1].
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct cook_torrance_rgb {
    /// Red.
    pub r: c_float,
    /// Green.
    pub g: c_float,
    /// Blue.
    pub b: c_float,
}

/// The C type of a material field of kind `$kind` (see `FieldKind`), and the text of it.
macro_rules! c_type {
    (Enum) => {
        u32
    };
    (Flags) => {
        u32
    };
    (Float) => {
        c_float
    };
    (Rgb) => {
        cook_torrance_rgb
    };
    (name Enum) => {
        "u32"
    };
    (name Flags) => {
        "u32"
    };
    (name Float) => {
        "c_float"
    };
    (name Rgb) => {
        "cook_torrance_rgb"
    };
}

/// The C value of a model field of kind `$kind`.
macro_rules! to_c {
    (Enum, $value:expr) => {
        $value as u32
    };
    (Flags, $value:expr) => {
        $value.bits()
    };
    (Float, $value:expr) => {
        $value
    };
    (Rgb, $value:expr) => {
        cook_torrance_rgb::from($value)
    };
}

/// The raw value of a C field of kind `$kind` that its model type `$ty` cannot hold (an
/// unknown enumeration value or flag bit); floats and colours always fit (their ranges are for
/// validation).
macro_rules! unknown_raw {
    (Enum, $ty:ty, $raw:expr) => {
        <$ty>::from_u32($raw).is_none().then_some($raw)
    };
    (Flags, $ty:ty, $raw:expr) => {
        <$ty>::from_bits($raw).is_none().then_some($raw)
    };
    (Float, $ty:ty, $raw:expr) => {
        None
    };
    (Rgb, $ty:ty, $raw:expr) => {
        None
    };
}

/// Declares `cook_torrance_material`, documented by the literals in brackets, and what goes
/// with it, from the table of `material_fields!`: the conversion from the model's `Material`,
/// the assertion that the two layouts agree field for field (which makes the validated view of
/// `boundary::material` sound), the check of enumerations and flags, and the struct's Rust
/// declaration as text, since cbindgen does not expand macros (`tests/header.rs` hands it the
/// text).
macro_rules! define_c_material {
    (
        [$($struct_doc:literal)+]
        $($(#[doc = $doc:literal])* $field:ident: $ty:ty [$kind:ident],)+
    ) => {
        $(#[doc = $struct_doc])+
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct cook_torrance_material {
            $($(#[doc = $doc])* pub $field: c_type!($kind),)+
        }

        impl cook_torrance_material {
            /// This struct's Rust declaration, for cbindgen.
            const RUST_DECLARATION: &'static str = concat!(
                $("///", $struct_doc, "\n",)+
                "#[repr(C)]\npub struct cook_torrance_material {\n",
                $($("    ///", $doc, "\n",)* "    pub ", stringify!($field), ": ",
                  c_type!(name $kind), ",\n",)+
                "}\n"
            );

            /// The first enumeration or flags field holding a value the model does not know:
            /// its name and value.
            #[inline]
            pub(crate) fn unknown_value(&self) -> Option<(&'static str, u32)> {
                $(if let Some(raw) = unknown_raw!($kind, $ty, self.$field) {
                    return Some((stringify!($field), raw));
                })+
                None
            }
        }

        impl From<&Material> for cook_torrance_material {
            #[inline]
            fn from(m: &Material) -> Self {
                cook_torrance_material { $($field: to_c!($kind, m.$field),)+ }
            }
        }

        const _: () = {
            assert!(size_of::<cook_torrance_material>() == size_of::<Material>());
            assert!(align_of::<cook_torrance_material>() == align_of::<Material>());
            $(assert!(
                offset_of!(cook_torrance_material, $field) == offset_of!(Material, $field)
            );)+
        };
    };
}

material_fields!(
    define_c_material,
    " A material: 88 bytes, 4-byte aligned (ABI 2 appends `roughness_y` and `multiscatter` to"
    " the 80 bytes of version 1). Get one from `cook_torrance_material_default` or"
    " `cook_torrance_material_preset`, then change fields."
    ""
    " Validation (`COOK_TORRANCE_STATUS_INVALID_MATERIAL`, checked by every function that takes"
    " a material): any non-finite float; `roughness <= 0`; `weight2` outside [0, 1];"
    " `roughness2 <= 0` when `weight2 > 0`; negative `diffuse`, `specular` or `k`; `eta <= 0`;"
    " `roughness_y < 0`, or neither 0 nor `roughness` with `BLINN_PHONG`; `multiscatter` not `NONE`"
    " with `BLINN_PHONG` or a form other than `PHYSICAL`; unknown `form`, `distribution`,"
    " `masking`, `fresnel` or `multiscatter`; unknown flag bits."
    ""
    " Evaluation clamps (documented, not errors): roughness to [1e-4, 1e4]; `eta` to [1e-3, 1e3]"
    " and `k` to [0, 1e3] inside the Fresnel term."
);

/// The factors of one evaluation, for debugging and teaching (60 bytes). Below the horizon only
/// the four cosines are set and the rest is 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct cook_torrance_terms {
    /// `n·l` after normalization and the two-sided flip.
    pub n_dot_l: c_float,
    /// `n·v` after normalization and the two-sided flip.
    pub n_dot_v: c_float,
    /// `n·h`; 0 when `l = −v`.
    pub n_dot_h: c_float,
    /// `v·h`; 0 when `l = −v`.
    pub v_dot_h: c_float,
    /// The microfacet distribution as the form uses it (`D_n`, `π·D_n` for TOG1982,
    /// `(π/4)·D_n` for LECTURE), mixed over the two lobes.
    pub d: c_float,
    /// Shadowing–masking: `G` for V-cavity, the `D`-weighted mean of the lobes' `G` for Smith.
    pub g: c_float,
    /// Fresnel reflectance at `v·h`.
    pub f: cook_torrance_rgb,
    /// The specular part of the result.
    pub specular: cook_torrance_rgb,
    /// The diffuse part of the result (`specular + diffuse` is what `cook_torrance_eval`
    /// returns).
    pub diffuse: cook_torrance_rgb,
}

/// Three arrays of coordinates (structure of arrays), each of `count` floats.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct cook_torrance_vec3_soa {
    /// x coordinates.
    pub x: *const c_float,
    /// y coordinates.
    pub y: *const c_float,
    /// z coordinates.
    pub z: *const c_float,
}

/// Three arrays of output channels (structure of arrays), each of `count` floats.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct cook_torrance_rgb_soa {
    /// Red.
    pub r: *mut c_float,
    /// Green.
    pub g: *mut c_float,
    /// Blue.
    pub b: *mut c_float,
}

/// One importance sample (32 bytes): see `cook_torrance_sample`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct cook_torrance_sample_result {
    /// The sampled direction towards the light, unit length (the normal when the sample failed).
    pub l: cook_torrance_vec3,
    /// `eval(l) / pdf`; (0, 0, 0) when the sample failed.
    pub weight: cook_torrance_rgb,
    /// The solid-angle density of `l`; 0 when the sample failed.
    pub pdf: c_float,
    /// `COOK_TORRANCE_LOBE_DIFFUSE`, `COOK_TORRANCE_LOBE_SPECULAR` or (ABI 2, `LOBE` materials)
    /// `COOK_TORRANCE_LOBE_MULTISCATTER`.
    pub lobe: u32,
}

/// A strided input stream (ABI 2), Embree's buffer convention: element `i` is at
/// `(const char *)data + i * stride`. `data` NULL: the stream is not given. `stride` 0 repeats
/// element 0 for every `i`; otherwise a multiple of 4, with `data` aligned to 4.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct cook_torrance_stream {
    /// The first element, or NULL.
    pub data: *const c_void,
    /// Bytes from one element to the next.
    pub stride: usize,
}

/// The per-element inputs of one `cook_torrance_*_hits` call (ABI 2). A streamed value
/// replaces the material's field for that element; everything else comes from
/// `materials[material_id[i]]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct cook_torrance_hits {
    /// `cook_torrance_vec3` normals, required.
    pub n: cook_torrance_stream,
    /// `cook_torrance_vec3` tangents (any vector not parallel to `n`); NULL allowed when no
    /// element is anisotropic. Given, it fixes the sampling frame of every element.
    pub t: cook_torrance_stream,
    /// `cook_torrance_vec3` towards the light; required by eval and pdf, ignored by sample.
    pub l: cook_torrance_stream,
    /// `cook_torrance_vec3` towards the viewer, required.
    pub v: cook_torrance_stream,
    /// `uint32_t` index into the materials; NULL: every element uses `materials[0]`.
    pub material_id: cook_torrance_stream,
    /// `float` roughness (`m` along `t`); NULL: each material's `roughness`.
    pub roughness: cook_torrance_stream,
    /// `float` roughness along `n × t`; NULL: each material's `roughness_y`.
    pub roughness_y: cook_torrance_stream,
    /// `cook_torrance_rgb` Lambertian albedo; NULL: each material's `diffuse`.
    pub diffuse: cook_torrance_stream,
    /// `cook_torrance_rgb` specular scale; NULL: each material's `specular`.
    pub specular: cook_torrance_stream,
    /// Three `float`s `(u0, u1, u2)` per element; required by sample, ignored otherwise.
    pub u: cook_torrance_stream,
}

impl From<Sample> for cook_torrance_sample_result {
    #[inline]
    fn from(s: Sample) -> Self {
        cook_torrance_sample_result {
            l: s.l.into(),
            weight: s.weight.into(),
            pdf: s.pdf,
            lobe: s.lobe as u32,
        }
    }
}

// The FFI structs are seen as the model's types through pointer casts (after validation): the
// layouts must agree field for field.
macro_rules! assert_same_layout {
    ($c:ty, $rust:ty, [$($field:ident),*]) => {
        const _: () = {
            assert!(size_of::<$c>() == size_of::<$rust>());
            assert!(align_of::<$c>() == align_of::<$rust>());
            $(assert!(offset_of!($c, $field) == offset_of!($rust, $field));)*
        };
    };
}
assert_same_layout!(cook_torrance_vec3, Vec3, [x, y, z]);
assert_same_layout!(cook_torrance_rgb, Vec3, []);
assert_same_layout!(cook_torrance_sample_result, Sample, [l, weight, pdf, lobe]);
const _: () = assert!(size_of::<cook_torrance_material>() == 88);
const _: () = assert!(size_of::<cook_torrance_terms>() == 60);
const _: () = assert!(size_of::<cook_torrance_sample_result>() == 32);

impl From<cook_torrance_vec3> for Vec3 {
    #[inline]
    fn from(v: cook_torrance_vec3) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

impl From<Vec3> for cook_torrance_rgb {
    #[inline]
    fn from(v: Vec3) -> Self {
        cook_torrance_rgb {
            r: v.x,
            g: v.y,
            b: v.z,
        }
    }
}

impl From<Vec3> for cook_torrance_vec3 {
    #[inline]
    fn from(v: Vec3) -> Self {
        cook_torrance_vec3 {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<cook_torrance_rgb> for Vec3 {
    #[inline]
    fn from(c: cook_torrance_rgb) -> Self {
        Vec3::new(c.r, c.g, c.b)
    }
}

impl From<Terms> for cook_torrance_terms {
    #[inline]
    fn from(t: Terms) -> Self {
        cook_torrance_terms {
            n_dot_l: t.n_dot_l,
            n_dot_v: t.n_dot_v,
            n_dot_h: t.n_dot_h,
            v_dot_h: t.v_dot_h,
            d: t.d,
            g: t.g,
            f: t.f.into(),
            specular: (t.specular + t.multiscatter).into(),
            diffuse: t.diffuse.into(),
        }
    }
}

/// The Rust text of what this module declares through macros (the enumeration constants and
/// `cook_torrance_material`), which cbindgen cannot see: `tests/header.rs` hands it to cbindgen
/// with the module's own source.
#[doc(hidden)]
#[must_use]
pub fn generated_declarations() -> String {
    format!(
        "{ENUM_CONSTANTS_DECLARATION}\n{}",
        cook_torrance_material::RUST_DECLARATION
    )
}
