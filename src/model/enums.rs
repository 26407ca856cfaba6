//! The enumerations of the ABI, declared once.
//!
//! The table `abi_enums!`: each enumeration with its documentation, and each value with its
//! documentation, its Rust variant, its explicit value and its C constant's name. It generates
//! the Rust enumerations here ([`Form`], [`Distribution`], [`Masking`], [`Fresnel`], [`Multiscatter`], [`Lobe`],
//! each with `ALL` and `from_u32`), and, in `crate::ffi::types`, the `COOK_TORRANCE_*`
//! constants of the header. A new value is one line of the table.

/// Hands the table of the ABI's enumerations to the macro `callback`: for each enumeration,
/// `Name { doc? Variant = value => C_NAME, … }`, the first doc line of a value saying what it
/// is, in the words of both languages.
macro_rules! abi_enums {
    ($callback:ident) => {
        $callback! {
            /// What `eval` returns: which normalization of the specular term, and how the
            /// diffuse term is scaled. See the crate documentation for the formulas.
            Form {
                /// `(n·l)·[kd/π + ks·F·D·G/(4 (n·l)(n·v))]`, the energy-correct form (Walter et
                /// al. 2007; Cook–Torrance's SIGGRAPH 1981 printing). The default.
                Physical = 0 => COOK_TORRANCE_FORM_PHYSICAL,
                /// `(n·l)·[kd/π + ks·(F/π)·D·G/((n·l)(n·v))]` with `D = π·D_n`, as printed in
                /// ACM TOG 1(1), 1982: four times the physical specular term.
                Tog1982 = 1 => COOK_TORRANCE_FORM_TOG1982,
                /// `kd·(n·l) + ks·F·D·G/(n·v)` with `D = (π/4)·D_n`: the lecture's
                /// `I = amb + dif + k_s I_s S`, `S = F·D·G/(n·v)`. Equals π × PHYSICAL.
                Lecture = 2 => COOK_TORRANCE_FORM_LECTURE,
            }
            /// The microfacet normal distribution.
            Distribution {
                /// Beckmann (1963), the distribution of Cook & Torrance,
                /// `D_n = exp(−tan²δ/m²)/(π m² cos⁴δ)`; `m` is the RMS slope of the facets. The
                /// default.
                Beckmann = 0 => COOK_TORRANCE_DISTRIBUTION_BECKMANN,
                /// GGX (Trowbridge–Reitz 1975, Walter et al. 2007),
                /// `D_n = m²/(π cos⁴δ (m² + tan²δ)²)`; `m` is α.
                Ggx = 1 => COOK_TORRANCE_DISTRIBUTION_GGX,
                /// Blinn–Phong (Blinn 1977), area-normalized, `D_n = (e + 2)/(2π) cos^e δ` with
                /// `e = max(0, 2/m² − 2)`.
                BlinnPhong = 2 => COOK_TORRANCE_DISTRIBUTION_BLINN_PHONG,
            }
            /// The shadowing–masking term.
            Masking {
                /// The V-cavity term of Torrance–Sparrow and Blinn 1977, used by Cook &
                /// Torrance: `G = min(1, 2(n·h)(n·v)/(v·h), 2(n·h)(n·l)/(v·h))`. The default.
                VCavity = 0 => COOK_TORRANCE_MASKING_V_CAVITY,
                /// Height-correlated Smith (Heitz 2014), `G = 1/(1 + Λ(v) + Λ(l))`, with the
                /// exact `Λ` of the distribution.
                Smith = 1 => COOK_TORRANCE_MASKING_SMITH,
            }
            /// The Fresnel term, evaluated per channel at `c = v·h`.
            Fresnel {
                /// Exact unpolarized Fresnel reflectance of a dielectric with real index `eta`.
                /// The default.
                Dielectric = 0 => COOK_TORRANCE_FRESNEL_DIELECTRIC,
                /// Exact unpolarized Fresnel reflectance of a conductor with complex index
                /// `eta + i k`.
                Conductor = 1 => COOK_TORRANCE_FRESNEL_CONDUCTOR,
                /// Schlick's `F0 + (1 − F0)(1 − c)⁵`, `F0 = ((η−1)² + k²)/((η+1)² + k²)`.
                Schlick = 2 => COOK_TORRANCE_FRESNEL_SCHLICK,
                /// `F = 1`, for energy tests and teaching.
                One = 3 => COOK_TORRANCE_FRESNEL_ONE,
            }
            /// Energy compensation of the specular lobes for light scattered more than once
            /// between microfacets (ABI 2): defined for the physical form of Beckmann and GGX,
            /// elsewhere `INVALID_MATERIAL`.
            Multiscatter {
                /// Single scattering, as in ABI 1. The default.
                None = 0 => COOK_TORRANCE_MULTISCATTER_NONE,
                /// The lobe scaled by `1 + F_ms (1 − E(μ_o))/E(μ_o)` (Turquin 2019).
                Scale = 1 => COOK_TORRANCE_MULTISCATTER_SCALE,
                /// An added reciprocal lobe (Kulla & Conty 2017).
                Lobe = 2 => COOK_TORRANCE_MULTISCATTER_LOBE,
            }
            /// The lobe a sample was drawn from.
            Lobe {
                /// The Lambertian lobe.
                Diffuse = 0 => COOK_TORRANCE_LOBE_DIFFUSE,
                /// One of the specular lobes.
                Specular = 1 => COOK_TORRANCE_LOBE_SPECULAR,
                /// The multiscatter lobe of `COOK_TORRANCE_MULTISCATTER_LOBE` (ABI 2).
                Multiscatter = 2 => COOK_TORRANCE_LOBE_MULTISCATTER,
            }
        }
    };
}
pub(crate) use abi_enums;

/// Declares the Rust enumerations of the table of `abi_enums!`.
macro_rules! define_enums {
    ($(
        $(#[doc = $doc:literal])*
        $ty:ident { $($(#[doc = $vdoc:literal])* $variant:ident = $value:literal => $c_name:ident,)+ }
    )+) => {$(
        $(#[doc = $doc])*
        #[repr(u32)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $ty { $($(#[doc = $vdoc])* $variant = $value,)+ }

        impl $ty {
            /// Every variant, in the order of the table.
            pub const ALL: &'static [$ty] = &[$($ty::$variant),+];

            /// The variant whose explicit value is `value`, or `None` for an unknown value.
            #[inline]
            #[must_use]
            pub const fn from_u32(value: u32) -> Option<Self> {
                $(if value == $value { return Some(Self::$variant); })+
                None
            }

            /// The name of the C constant of this value (`"COOK_TORRANCE_FORM_PHYSICAL"`, …).
            #[must_use]
            pub const fn c_name(self) -> &'static str {
                match self { $($ty::$variant => stringify!($c_name),)+ }
            }
        }
    )+};
}
abi_enums!(define_enums);
