//! Shading points (ABI 2): per-element inputs read through strided streams (a pointer and a
//! byte stride, Embree's buffer convention), each element with its own material id and, where
//! given, its own roughness, roughness along the bitangent, diffuse and specular colours and
//! tangent.
//!
//! Evaluation reads `CHUNK` elements at a time: each element is read and checked once, its
//! material substituted, and the valid ones are grouped by material into a [`Packet`] (a
//! structure of arrays on the stack) that the vectorized kernel of that material evaluates
//! ([`super::kernel::select_packet`]); the values are scattered back. The density and the
//! sampler are computed element by element. Nothing allocates.

use super::kernel::{self, CHUNK, Packet, PacketElement};
use super::{group_by_id, runs};
use crate::model::{self, Azimuths, Distribution, Lobe, Material, Sample, is_valid_direction};
use glam::Vec3;
use std::fmt;
use std::marker::PhantomData;

/// A read-only strided view of `count` values of type `T`: element `i` at byte `i · stride`
/// from the start (stride 0 repeats element 0).
#[derive(Clone, Copy, Debug)]
pub struct Stream<'a, T> {
    data: *const u8,
    stride: usize,
    count: usize,
    _values: PhantomData<&'a T>,
}

impl<'a, T: Copy> Stream<'a, T> {
    /// The view of `count` values at `data` with the byte stride `stride`.
    ///
    /// # Safety
    /// For every `i < count`, `data + i · stride` points to a readable, aligned `T` holding a
    /// valid value of the type, which nothing writes during `'a`.
    #[must_use]
    pub unsafe fn new(data: *const T, stride: usize, count: usize) -> Self {
        Self {
            data: data.cast(),
            stride,
            count,
            _values: PhantomData,
        }
    }

    /// Element `i`.
    ///
    /// # Panics
    /// If `i` is not below the count.
    #[inline(always)]
    #[must_use]
    pub fn get(&self, i: usize) -> T {
        assert!(i < self.count, "stream index {i} out of range");
        // SAFETY: `new`'s contract, for an index below the count (`i · stride` was checked by
        // the caller of `new` not to overflow, as the address of the last element).
        unsafe { self.data.add(i * self.stride).cast::<T>().read() }
    }

    /// Whether every element is element 0 (stride 0).
    #[must_use]
    pub fn is_uniform(&self) -> bool {
        self.stride == 0
    }
}

/// The per-element inputs of one call; `None` is a stream not given.
#[derive(Clone, Copy, Debug)]
pub struct Hits<'a> {
    /// Normals.
    pub n: Stream<'a, Vec3>,
    /// Tangents (for anisotropic elements; they fix the sampling frame of every element).
    pub t: Option<Stream<'a, Vec3>>,
    /// Directions towards the light (eval and pdf).
    pub l: Option<Stream<'a, Vec3>>,
    /// Directions towards the viewer.
    pub v: Stream<'a, Vec3>,
    /// Indices into the materials; all 0 when not given.
    pub material_id: Option<Stream<'a, u32>>,
    /// Roughness replacing the material's.
    pub roughness: Option<Stream<'a, f32>>,
    /// Roughness along the bitangent replacing the material's.
    pub roughness_y: Option<Stream<'a, f32>>,
    /// Diffuse colour replacing the material's.
    pub diffuse: Option<Stream<'a, Vec3>>,
    /// Specular colour replacing the material's.
    pub specular: Option<Stream<'a, Vec3>>,
    /// Uniform numbers of the sampler.
    pub u: Option<Stream<'a, [f32; 3]>>,
}

/// The first invalid element of a call, and how many there were.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidHits {
    /// Index of the first invalid element.
    pub first: usize,
    /// The field of `cook_torrance_hits` at fault (`"roughness"`, `"t"`, …).
    pub field: &'static str,
    /// What is wrong with it.
    pub reason: &'static str,
    /// How many elements were invalid (and set to zero).
    pub count: usize,
}

impl fmt::Display for InvalidHits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let plural = if self.count == 1 { "" } else { "s" };
        write!(
            f,
            "hits->{}[{}] {} ({} invalid element{plural} set to 0)",
            self.field, self.first, self.reason, self.count
        )
    }
}

impl std::error::Error for InvalidHits {}

/// What a function reads besides `n` and `v`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Reads {
    /// `l` (eval, pdf).
    Light,
    /// `u` (sample).
    Numbers,
}

/// One element, read and checked: its material with the streamed fields substituted.
#[derive(Clone, Copy, Debug)]
struct Element {
    material: Material,
    id: u32,
    n: Vec3,
    t: Option<Vec3>,
    l: Vec3,
    v: Vec3,
    u: [f32; 3],
}

/// `(field, reason)` of an invalid element.
type Invalid = (&'static str, &'static str);

const NOT_FINITE: &str = "is zero or not finite";

/// Element `i` of `hits`, or why it is invalid (the first field at fault, in the order of
/// `cook_torrance_hits`).
#[inline(always)]
fn element(
    materials: &[Material],
    hits: &Hits<'_>,
    i: usize,
    reads: Reads,
) -> Result<Element, Invalid> {
    let direction = |field, w: Vec3| {
        if is_valid_direction(w) {
            Ok(w)
        } else {
            Err((field, NOT_FINITE))
        }
    };
    let n = direction("n", hits.n.get(i))?;
    let t = match hits.t {
        Some(t) => {
            let t = direction("t", t.get(i))?;
            if !Azimuths::is_valid_tangent(n, t) {
                return Err(("t", "is parallel to n (within 1e-6 rad)"));
            }
            Some(t)
        }
        None => None,
    };
    let l = match (reads, hits.l) {
        (Reads::Light, Some(l)) => direction("l", l.get(i))?,
        _ => Vec3::Z,
    };
    let v = direction("v", hits.v.get(i))?;
    let id = hits.material_id.map_or(0, |s| s.get(i));
    let mut material = *usize::try_from(id)
        .ok()
        .and_then(|id| materials.get(id))
        .ok_or(("material_id", "is not below material_count"))?;
    if let Some(s) = hits.roughness {
        material.roughness = s.get(i);
        if !(material.roughness > 0.0 && material.roughness.is_finite()) {
            return Err(("roughness", "is not > 0 and finite"));
        }
    }
    if let Some(s) = hits.roughness_y {
        material.roughness_y = s.get(i);
        if !(material.roughness_y >= 0.0 && material.roughness_y.is_finite()) {
            return Err(("roughness_y", "is not >= 0 and finite"));
        }
    }
    let colour = |field, c: Vec3| {
        if c.is_finite() && c.min_element() >= 0.0 {
            Ok(c)
        } else {
            Err((field, "has a channel that is negative or not finite"))
        }
    };
    if let Some(s) = hits.diffuse {
        material.diffuse = colour("diffuse", s.get(i))?;
    }
    if let Some(s) = hits.specular {
        material.specular = colour("specular", s.get(i))?;
    }
    if material.is_anisotropic() {
        if material.distribution == Distribution::BlinnPhong {
            return Err((
                "roughness_y",
                "makes a BLINN_PHONG material anisotropic (defined for BECKMANN and GGX)",
            ));
        }
        if t.is_none() {
            return Err(("t", "is not given, and the element is anisotropic"));
        }
    }
    let u = match (reads, hits.u) {
        (Reads::Numbers, Some(s)) => {
            let u = s.get(i);
            if !model::is_valid_u(u) {
                return Err(("u", "has a number outside [0, 1]"));
            }
            u
        }
        _ => [0.0; 3],
    };
    Ok(Element {
        material,
        id,
        n,
        t,
        l,
        v,
        u,
    })
}

/// Counts the invalid elements and remembers the first.
#[derive(Default)]
struct Report {
    first: Option<(usize, Invalid)>,
    count: usize,
}

impl Report {
    fn add(&mut self, i: usize, why: Invalid) {
        self.first.get_or_insert((i, why));
        self.count += 1;
    }

    fn finish(self) -> Result<(), InvalidHits> {
        match self.first {
            None => Ok(()),
            Some((first, (field, reason))) => Err(InvalidHits {
                first,
                field,
                reason,
                count: self.count,
            }),
        }
    }
}

/// `out[i]` = `eval_tangent` (with `t`) or `eval` (without) of the material of element `i`
/// with its streamed fields substituted. Every material must be valid, `out` as long as the
/// streams.
///
/// # Errors
/// The invalid elements, which are set to zero while the others are evaluated.
pub fn eval_hits(
    materials: &[Material],
    hits: &Hits<'_>,
    out: &mut [Vec3],
) -> Result<(), InvalidHits> {
    let mut report = Report::default();
    let mut elements = [None; CHUNK];
    let mut ids = [0u32; CHUNK];
    let mut order = [0u16; CHUNK];
    let mut packet = Packet::new();
    let isa = kernel::active();
    for start in (0..out.len()).step_by(CHUNK) {
        let len = CHUNK.min(out.len() - start);
        for k in 0..len {
            elements[k] = match element(materials, hits, start + k, Reads::Light) {
                Ok(e) => Some(e),
                Err(why) => {
                    report.add(start + k, why);
                    None
                }
            };
            // Invalid elements sort after every material.
            ids[k] = elements[k].map_or(u32::MAX, |e| e.id);
        }
        let single = hits.material_id.is_none_or(|s| s.is_uniform());
        if single {
            for (k, o) in order[..len].iter_mut().enumerate() {
                *o = k as u16;
            }
        } else {
            group_by_id(&ids[..len], &mut order[..len]);
        }
        let out = &mut out[start..start + len];
        for (id, run) in runs(len, |k| ids[usize::from(order[k])]) {
            let index = &order[run];
            let Some(material) = usize::try_from(id).ok().and_then(|id| materials.get(id)) else {
                // The invalid elements (their id is u32::MAX).
                for &k in index {
                    out[usize::from(k)] = Vec3::ZERO;
                }
                continue;
            };
            let valid = index
                .iter()
                .filter_map(|&k| elements[usize::from(k)].map(|e| (k, e)));
            let Some(kernels) = kernel::select_packet(isa, material) else {
                // The portable path: the per-call functions, which it equals bit for bit.
                for (k, e) in valid {
                    out[usize::from(k)] = match e.t {
                        Some(t) => model::eval_tangent(&e.material, e.n, t, e.l, e.v),
                        None => model::eval(&e.material, e.n, e.l, e.v),
                    };
                }
                continue;
            };
            packet.clear();
            for e in valid {
                packet.push(&packet_element(e));
            }
            // SAFETY: `active` only chooses instruction sets this CPU supports.
            unsafe { kernels[usize::from(hits.t.is_some())](material, &mut packet) };
            packet.scatter(out);
        }
    }
    report.finish()
}

/// The packet row of element `k` of a chunk.
#[inline(always)]
fn packet_element((k, e): (u16, Element)) -> PacketElement {
    PacketElement {
        index: k,
        n: e.n,
        t: e.t.unwrap_or(Vec3::X),
        l: e.l,
        v: e.v,
        roughness: e.material.roughness,
        roughness_y: e.material.roughness_along_bitangent(),
        diffuse: e.material.diffuse,
        specular: e.material.specular,
    }
}

/// `out[i]` = `pdf_tangent` or `pdf` of element `i`, as [`eval_hits`].
///
/// # Errors
/// The invalid elements, which get 0 while the others are computed.
pub fn pdf_hits(
    materials: &[Material],
    hits: &Hits<'_>,
    out: &mut [f32],
) -> Result<(), InvalidHits> {
    per_element(materials, hits, Reads::Light, out, 0.0, |e| match e.t {
        Some(t) => model::pdf_tangent(&e.material, e.n, t, e.l, e.v),
        None => model::pdf(&e.material, e.n, e.l, e.v),
    })
}

/// `out[i]` = `sample_tangent` or `sample` of element `i` with its numbers `u`, as
/// [`eval_hits`]; an invalid element gets a failed sample (`l` the unit normal, or `z` when
/// the normal is invalid; weight and pdf 0).
///
/// # Errors
/// The invalid elements, which get a failed sample while the others are sampled.
pub fn sample_hits(
    materials: &[Material],
    hits: &Hits<'_>,
    out: &mut [Sample],
) -> Result<(), InvalidHits> {
    let mut report = Report::default();
    for (i, o) in out.iter_mut().enumerate() {
        *o = match element(materials, hits, i, Reads::Numbers) {
            Ok(e) => match e.t {
                Some(t) => model::sample_tangent(&e.material, e.n, t, e.v, e.u),
                None => model::sample(&e.material, e.n, e.v, e.u),
            },
            Err(why) => {
                report.add(i, why);
                let n = hits.n.get(i);
                Sample {
                    l: if is_valid_direction(n) {
                        n.as_dvec3().normalize().as_vec3()
                    } else {
                        Vec3::Z
                    },
                    weight: Vec3::ZERO,
                    pdf: 0.0,
                    lobe: Lobe::Diffuse,
                }
            }
        };
    }
    report.finish()
}

/// `out[i] = value(element i)`, or `invalid` for an invalid element.
fn per_element<T: Copy>(
    materials: &[Material],
    hits: &Hits<'_>,
    reads: Reads,
    out: &mut [T],
    invalid: T,
    value: impl Fn(&Element) -> T,
) -> Result<(), InvalidHits> {
    let mut report = Report::default();
    for (i, o) in out.iter_mut().enumerate() {
        *o = match element(materials, hits, i, reads) {
            Ok(e) => value(&e),
            Err(why) => {
                report.add(i, why);
                invalid
            }
        };
    }
    report.finish()
}
