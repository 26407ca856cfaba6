//! The material: which form, distribution, masking and Fresnel term to evaluate, and with which
//! parameters.
//!
//! Every field is declared once, in the table `material_fields!`: it generates this module's
//! [`Material`] and its [`Material::FIELDS`], and, in the FFI layer, the C struct
//! `cook_torrance_material` (with the same layout, enumerations as raw `uint32_t`), its
//! conversion, its layout assertions and the enumeration checks that run before a C material is
//! seen as a [`Material`]. So a value of this type always holds known enum values.

pub use super::enums::{Distribution, Form, Fresnel, Masking, Multiscatter};
use glam::Vec3;
use std::fmt;
use std::mem::offset_of;

/// Flag bits of a material.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Flags(u32);

impl Flags {
    /// No flag set.
    pub const NONE: Flags = Flags(0);
    /// If `n·v < 0`, `n` is negated before evaluation.
    pub const TWO_SIDED: Flags = Flags(1);
    /// Every bit that has a meaning.
    pub const ALL: Flags = Flags(1);

    /// The flags of `bits`, or `None` when a bit outside [`Flags::ALL`] is set.
    #[inline]
    #[must_use]
    pub const fn from_bits(bits: u32) -> Option<Self> {
        if bits & !Self::ALL.0 == 0 {
            Some(Flags(bits))
        } else {
            None
        }
    }

    /// The raw bits.
    #[inline]
    #[must_use]
    pub const fn bits(self) -> u32 {
        self.0
    }

    /// Whether every bit of `other` is set in `self`.
    #[inline]
    #[must_use]
    pub const fn contains(self, other: Flags) -> bool {
        self.0 & other.0 == other.0
    }
}

/// The fields of a material, in the order of the ABI, each declared once: its documentation
/// (for Rust and for the C header alike), its name, its type in the model and its
/// [`FieldKind`]. `material_fields!(callback, tokens…)` hands `[tokens…]` and the whole table
/// to the macro `callback`, which generates what it needs from them: [`Material`] here, the C struct and everything around
/// it in `crate::ffi::types`.
macro_rules! material_fields {
    ($callback:ident $(, $($pass:tt)*)?) => {
        $callback! {
            [$($($pass)*)?]
            /// What `eval` returns, a `COOK_TORRANCE_FORM_*` value (Rust: `Form`). Default
            /// PHYSICAL.
            form: Form [Enum],
            /// Microfacet distribution, a `COOK_TORRANCE_DISTRIBUTION_*` value (Rust:
            /// `Distribution`). Default BECKMANN.
            distribution: Distribution [Enum],
            /// Shadowing–masking, a `COOK_TORRANCE_MASKING_*` value (Rust: `Masking`). Default
            /// V_CAVITY.
            masking: Masking [Enum],
            /// Fresnel term, a `COOK_TORRANCE_FRESNEL_*` value (Rust: `Fresnel`). Default
            /// DIELECTRIC.
            fresnel: Fresnel [Enum],
            /// `COOK_TORRANCE_FLAG_*` bits (Rust: `Flags`). Default none.
            flags: Flags [Flags],
            /// `m`: the Beckmann RMS slope; α for GGX; `e = 2/m² − 2` for Blinn–Phong. > 0.
            /// Default 0.3.
            roughness: f32 [Float],
            /// `m` of the second lobe; > 0 when `weight2 > 0`. Default 0.3.
            roughness2: f32 [Float],
            /// Weight of the second lobe, in [0, 1]: the specular term is
            /// `(1 − weight2)·spec(roughness) + weight2·spec(roughness2)`. Default 0.
            weight2: f32 [Float],
            /// Lambertian albedo `kd` per channel, >= 0. Default (0.5, 0.5, 0.5).
            diffuse: Vec3 [Rgb],
            /// Specular scale `ks` per channel, >= 0. Default (1, 1, 1).
            specular: Vec3 [Rgb],
            /// Refractive index per channel, > 0. Default (1.5, 1.5, 1.5).
            eta: Vec3 [Rgb],
            /// Extinction coefficient per channel (conductors), >= 0. Default (0, 0, 0).
            k: Vec3 [Rgb],
            /// `m` along the bitangent `n × t` (ABI 2), >= 0; 0 means isotropic (equal to
            /// `roughness`). With `roughness_y > 0`, `roughness` is `m` along the tangent `t`;
            /// anisotropic for Beckmann and GGX only. Default 0.
            roughness_y: f32 [Float],
            /// Energy compensation, a `COOK_TORRANCE_MULTISCATTER_*` value (Rust:
            /// `Multiscatter`; ABI 2). Default NONE.
            multiscatter: Multiscatter [Enum],
        }
    };
}
pub(crate) use material_fields;

/// What kind of value a material field holds, and so how C sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldKind {
    /// An enumeration, a `uint32_t` in C checked against its known values.
    Enum,
    /// Flag bits, a `uint32_t` in C checked against the known bits.
    Flags,
    /// One `float`.
    Float,
    /// Three `float`s, `cook_torrance_rgb` in C.
    Rgb,
}

/// One field of [`Material`]: what tests and tools need to walk the layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    /// The name, the same in Rust and C.
    pub name: &'static str,
    /// Its offset in bytes, the same in Rust and C.
    pub offset: usize,
    /// What it holds.
    pub kind: FieldKind,
}

/// Declares [`Material`] from the table of [`material_fields!`].
macro_rules! define_material {
    ([] $($(#[doc = $doc:literal])* $field:ident: $ty:ty [$kind:ident],)+) => {
        /// A Cook–Torrance material. Field order and layout are those of the C
        /// `cook_torrance_material`; both are generated from one table.
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Material {
            $($(#[doc = $doc])* pub $field: $ty,)+
        }

        impl Material {
            /// Every field, in declaration order.
            pub const FIELDS: &'static [Field] = &[$(Field {
                name: stringify!($field),
                offset: offset_of!(Material, $field),
                kind: FieldKind::$kind,
            },)+];
        }
    };
}
material_fields!(define_material);

impl Material {
    /// Roughness below this is evaluated as this (the distributions blow up in `f32` towards 0).
    pub const MIN_ROUGHNESS: f32 = 1e-4;
    /// Roughness above this is evaluated as this: the distributions are then as wide as they
    /// get, and `m²` stays far from overflow.
    pub const MAX_ROUGHNESS: f32 = 1e4;

    /// The roughness a lobe of roughness `m` is evaluated (and sampled) with: `m` clamped to
    /// [[`Material::MIN_ROUGHNESS`], [`Material::MAX_ROUGHNESS`]].
    #[inline(always)]
    #[must_use]
    pub fn evaluated_roughness<R: crate::lanes::Lanes>(m: R) -> R {
        m.clamp(Self::MIN_ROUGHNESS, Self::MAX_ROUGHNESS)
    }

    /// The default material: physical form, Beckmann, V-cavity, dielectric with `eta = 1.5`,
    /// `m = 0.3`, diffuse 0.5 and specular 1.
    pub const DEFAULT: Material = Material {
        form: Form::Physical,
        distribution: Distribution::Beckmann,
        masking: Masking::VCavity,
        fresnel: Fresnel::Dielectric,
        flags: Flags::NONE,
        roughness: 0.3,
        roughness2: 0.3,
        weight2: 0.0,
        diffuse: Vec3::splat(0.5),
        specular: Vec3::ONE,
        eta: Vec3::splat(1.5),
        k: Vec3::ZERO,
        roughness_y: 0.0,
        multiscatter: Multiscatter::None,
    };

    /// Checks every numeric field against the ranges of the contract.
    ///
    /// # Errors
    /// The first field out of range, in field order.
    #[inline]
    pub fn validate(&self) -> Result<(), MaterialError> {
        if self.is_in_range() {
            return Ok(());
        }
        self.check_fields()
    }

    /// The field-by-field checks behind [`Material::validate`], which name the first field out
    /// of range: the same verdict as `validate`, without its fast path.
    ///
    /// # Errors
    /// The first field out of range, in field order.
    #[cold]
    #[inline(never)]
    pub fn check_fields(&self) -> Result<(), MaterialError> {
        check_scalar("roughness", self.roughness, |x| x > 0.0, "must be > 0")?;
        if self.weight2 > 0.0 {
            check_scalar(
                "roughness2",
                self.roughness2,
                |x| x > 0.0,
                "must be > 0 when weight2 > 0",
            )?;
        } else {
            check_scalar("roughness2", self.roughness2, |_| true, "")?;
        }
        check_scalar(
            "weight2",
            self.weight2,
            |x| (0.0..=1.0).contains(&x),
            "must be in [0, 1]",
        )?;
        check_rgb("diffuse", self.diffuse, |x| x >= 0.0, "must be >= 0")?;
        check_rgb("specular", self.specular, |x| x >= 0.0, "must be >= 0")?;
        check_rgb("eta", self.eta, |x| x > 0.0, "must be > 0")?;
        check_rgb("k", self.k, |x| x >= 0.0, "must be >= 0")?;
        check_scalar(
            "roughness_y",
            self.roughness_y,
            |x| x >= 0.0,
            "must be >= 0",
        )?;
        if self.distribution == Distribution::BlinnPhong {
            check_scalar(
                "roughness_y",
                self.roughness_y,
                |_| !self.is_anisotropic(),
                "must be 0 or equal to roughness with BLINN_PHONG (anisotropy is defined for \
                 BECKMANN and GGX)",
            )?;
        }
        check_scalar(
            "multiscatter",
            self.multiscatter as u32 as f32,
            |_| self.has_valid_compensation(),
            "must be NONE with BLINN_PHONG and with the TOG1982 and LECTURE forms (energy \
             compensation is defined for the PHYSICAL form of BECKMANN and GGX)",
        )
    }

    /// Whether `multiscatter` is `NONE`, or compensation on a material it is defined for (the
    /// physical form of Beckmann or GGX).
    #[inline]
    fn has_valid_compensation(&self) -> bool {
        self.multiscatter == Multiscatter::None
            || (self.form == Form::Physical && self.distribution != Distribution::BlinnPhong)
    }

    /// Whether [`Material::validate`] succeeds, in a few branch-free comparisons (every one
    /// false for NaN): the fast path of validation, which the single-evaluation entry points
    /// run on every call.
    #[inline]
    #[must_use]
    pub fn is_in_range(&self) -> bool {
        // Every check is `x > above`, `x >= from` and `x <= to`, false for NaN: sixteen
        // numbers against three rows of bounds, a few vector comparisons. (`x > 0` stays a
        // comparison with 0, not `x >= ` the smallest subnormal, which a caller's
        // denormals-are-zero mode would turn into `x >= 0`.)
        const INF: f32 = f32::INFINITY;
        let (d, s, eta, k) = (self.diffuse, self.specular, self.eta, self.k);
        let values = [
            self.roughness,
            self.roughness2,
            self.weight2,
            d.x,
            d.y,
            d.z,
            s.x,
            s.y,
            s.z,
            eta.x,
            eta.y,
            eta.z,
            k.x,
            k.y,
            k.z,
            self.roughness_y,
        ];
        // Positive: roughness, eta, and roughness2 when the second lobe is on (else any
        // finite number); every other number non-negative, weight2 at most 1.
        let second = self.weight2 > 0.0;
        let mut above = [-INF; 16];
        for i in [0, 9, 10, 11] {
            above[i] = 0.0;
        }
        let mut from = [0.0; 16];
        (above[1], from[1]) = if second { (0.0, 0.0) } else { (-INF, f32::MIN) };
        let mut to = [f32::MAX; 16];
        to[2] = 1.0;
        let mut in_range = true;
        for (((&x, &above), &from), &to) in values.iter().zip(&above).zip(&from).zip(&to) {
            in_range &= (x > above) & (x >= from) & (x <= to);
        }
        in_range
            & !(self.distribution == Distribution::BlinnPhong && self.is_anisotropic())
            & self.has_valid_compensation()
    }

    /// Whether the two roughnesses differ: `roughness_y > 0` and not equal to `roughness`.
    /// Such a material needs a tangent.
    #[inline]
    #[must_use]
    pub fn is_anisotropic(&self) -> bool {
        self.roughness_y > 0.0 && self.roughness_y != self.roughness
    }

    /// `m` along the bitangent: `roughness_y`, or `roughness` when it is 0.
    #[inline]
    #[must_use]
    pub fn roughness_along_bitangent(&self) -> f32 {
        if self.roughness_y > 0.0 {
            self.roughness_y
        } else {
            self.roughness
        }
    }

    /// Whether [`Flags::TWO_SIDED`] is set.
    #[inline]
    #[must_use]
    pub const fn two_sided(&self) -> bool {
        self.flags.contains(Flags::TWO_SIDED)
    }
}

impl Default for Material {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A material field out of range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialError {
    /// The field's name, as in C and Rust (`"roughness"`, `"eta"`, …).
    pub field: &'static str,
    /// The channel (0 = r, 1 = g, 2 = b) for colour fields.
    pub channel: Option<usize>,
    /// The offending value.
    pub value: f32,
    /// What the field must be.
    pub requirement: &'static str,
}

impl fmt::Display for MaterialError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.field)?;
        if let Some(c) = self.channel {
            write!(f, ".{}", ["r", "g", "b"][c])?;
        }
        if self.value.is_finite() {
            write!(f, " = {} {}", self.value, self.requirement)
        } else {
            write!(f, " = {} must be finite", self.value)
        }
    }
}

impl std::error::Error for MaterialError {}

fn check_scalar(
    field: &'static str,
    value: f32,
    ok: impl Fn(f32) -> bool,
    requirement: &'static str,
) -> Result<(), MaterialError> {
    check_channel(field, None, value, ok, requirement)
}

fn check_rgb(
    field: &'static str,
    value: Vec3,
    ok: impl Fn(f32) -> bool,
    requirement: &'static str,
) -> Result<(), MaterialError> {
    for (c, x) in value.to_array().into_iter().enumerate() {
        check_channel(field, Some(c), x, &ok, requirement)?;
    }
    Ok(())
}

fn check_channel(
    field: &'static str,
    channel: Option<usize>,
    value: f32,
    ok: impl Fn(f32) -> bool,
    requirement: &'static str,
) -> Result<(), MaterialError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(MaterialError {
            field,
            channel,
            value,
            requirement,
        })
    }
}
