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

use super::kernel::{self, CHUNK, Column, Packet};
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

/// One element, read and checked: its inputs, its material and the parameters that replace the
/// material's (the material's own where their stream is not given).
#[derive(Clone, Copy, Debug)]
struct Element<'m> {
    material: &'m Material,
    n: Vec3,
    t: Option<Vec3>,
    l: Vec3,
    v: Vec3,
    u: [f32; 3],
    roughness: f32,
    roughness_y: f32,
    diffuse: Vec3,
    specular: Vec3,
}

impl Element<'_> {
    /// The material with the streamed parameters substituted, for the per-call functions.
    fn substituted(&self) -> Material {
        Material {
            roughness: self.roughness,
            roughness_y: self.roughness_y,
            diffuse: self.diffuse,
            specular: self.specular,
            ..*self.material
        }
    }

    /// `eval_tangent` (with `t`) or `eval` (without) of the substituted material.
    fn eval(&self) -> Vec3 {
        let m = self.substituted();
        match self.t {
            Some(t) => model::eval_tangent(&m, self.n, t, self.l, self.v),
            None => model::eval(&m, self.n, self.l, self.v),
        }
    }

    /// `pdf_tangent` or `pdf` of the substituted material.
    fn pdf(&self) -> f32 {
        let m = self.substituted();
        match self.t {
            Some(t) => model::pdf_tangent(&m, self.n, t, self.l, self.v),
            None => model::pdf(&m, self.n, self.l, self.v),
        }
    }

    /// `sample_tangent` or `sample` of the substituted material with the numbers `u`.
    fn sample(&self) -> Sample {
        let m = self.substituted();
        match self.t {
            Some(t) => model::sample_tangent(&m, self.n, t, self.v, self.u),
            None => model::sample(&m, self.n, self.v, self.u),
        }
    }
}

/// `(field, reason)` of an invalid element.
type Invalid = (&'static str, &'static str);

const NOT_FINITE: &str = "is zero or not finite";

/// Element `i` of `hits`, or why it is invalid (the first field at fault, in the order of
/// `cook_torrance_hits`).
#[inline(always)]
fn element<'m>(
    materials: &'m [Material],
    hits: &Hits<'_>,
    i: usize,
    reads: Reads,
) -> Result<Element<'m>, Invalid> {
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
    let material = usize::try_from(id)
        .ok()
        .and_then(|id| materials.get(id))
        .ok_or(("material_id", "is not below material_count"))?;
    let roughness = match hits.roughness {
        Some(s) => Some(s.get(i))
            .filter(|&m| is_valid_roughness(m))
            .ok_or(("roughness", "is not > 0 and finite"))?,
        None => material.roughness,
    };
    let roughness_y = match hits.roughness_y {
        Some(s) => Some(s.get(i))
            .filter(|&m| is_valid_roughness_y(m))
            .ok_or(("roughness_y", "is not >= 0 and finite"))?,
        None => material.roughness_y,
    };
    let diffuse = colour("diffuse", hits.diffuse, i, material.diffuse)?;
    let specular = colour("specular", hits.specular, i, material.specular)?;
    if is_anisotropic(roughness, roughness_y) {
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
        n,
        t,
        l,
        v,
        u,
        roughness,
        roughness_y,
        diffuse,
        specular,
    })
}

/// Whether a streamed roughness is valid: `> 0` and finite (on the bits, branch-free: the
/// positive finite numbers are the bit patterns `1 ..= 0x7f7f_ffff`).
#[inline(always)]
fn is_valid_roughness(m: f32) -> bool {
    m.to_bits().wrapping_sub(1) < 0x7f7f_ffff
}

/// Whether a streamed roughness along the bitangent is valid: `>= 0` and finite (0 is
/// isotropic; −0 too).
#[inline(always)]
fn is_valid_roughness_y(m: f32) -> bool {
    let b = m.to_bits();
    (b < 0x7f80_0000) | (b == 0x8000_0000)
}

/// Whether an element of these roughnesses is anisotropic (as `Material::is_anisotropic`).
#[inline(always)]
fn is_anisotropic(roughness: f32, roughness_y: f32) -> bool {
    roughness_y > 0.0 && roughness_y != roughness
}

/// Whether a streamed colour is valid: every channel `>= 0` and finite.
#[inline(always)]
fn is_valid_colour(c: Vec3) -> bool {
    is_valid_roughness_y(c.x) & is_valid_roughness_y(c.y) & is_valid_roughness_y(c.z)
}

/// `w`, checked as a direction.
#[inline(always)]
fn direction(field: &'static str, w: Vec3) -> Result<Vec3, Invalid> {
    if is_valid_direction(w) {
        Ok(w)
    } else {
        Err((field, NOT_FINITE))
    }
}

/// Element `i` of the colour stream `stream`, checked, or `own` when it is not given.
#[inline(always)]
fn colour(
    field: &'static str,
    stream: Option<Stream<'_, Vec3>>,
    i: usize,
    own: Vec3,
) -> Result<Vec3, Invalid> {
    match stream {
        Some(s) => Some(s.get(i))
            .filter(|&c| is_valid_colour(c))
            .ok_or((field, "has a channel that is negative or not finite")),
        None => Ok(own),
    }
}

/// Counts the invalid elements and remembers the first (the one of the lowest index, whatever
/// the order they are met in).
#[derive(Default)]
struct Report {
    first: Option<(usize, Invalid)>,
    count: usize,
}

impl Report {
    fn add(&mut self, i: usize, why: Invalid) {
        if self.first.is_none_or(|(first, _)| i < first) {
            self.first = Some((i, why));
        }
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
/// A chunk's elements are put in order of material id first (only the ids are read for it);
/// then each run of one id is read, checked and pushed straight into the packet of its
/// material's kernel, whose values are scattered back.
///
/// # Errors
/// The invalid elements, which are set to zero while the others are evaluated.
pub fn eval_hits(
    materials: &[Material],
    hits: &Hits<'_>,
    out: &mut [Vec3],
) -> Result<(), InvalidHits> {
    let mut report = Report::default();
    let mut ids = [0u32; CHUNK];
    let mut order = [0u16; CHUNK];
    let mut packet = Packet::new();
    let isa = kernel::active();
    let mixed = hits.material_id.filter(|s| !s.is_uniform());
    for start in (0..out.len()).step_by(CHUNK) {
        let len = CHUNK.min(out.len() - start);
        let out = &mut out[start..start + len];
        // What invalid elements keep; the others are overwritten.
        out.fill(Vec3::ZERO);
        let order = &mut order[..len];
        match mixed {
            Some(stream) => {
                for (k, id) in ids[..len].iter_mut().enumerate() {
                    *id = stream.get(start + k);
                }
                group_by_id(&ids[..len], order);
            }
            None => {
                let id = hits.material_id.map_or(0, |s| s.get(start));
                ids[..len].fill(id);
                for (k, o) in order.iter_mut().enumerate() {
                    *o = k as u16;
                }
            }
        }
        for (id, run) in runs(len, |k| ids[usize::from(order[k])]) {
            let rows = &order[run];
            let material = usize::try_from(id).ok().and_then(|id| materials.get(id));
            let kernels = material.and_then(|m| kernel::select_packet(isa, m));
            let (Some(material), Some(kernels)) = (material, kernels) else {
                // An id out of range (every element invalid), or the portable path: the
                // per-call functions, which it equals bit for bit.
                for &k in rows {
                    let i = start + usize::from(k);
                    match element(materials, hits, i, Reads::Light) {
                        Ok(e) => out[usize::from(k)] = e.eval(),
                        Err(why) => report.add(i, why),
                    }
                }
                continue;
            };
            read_packet(&mut packet, material, hits, start, rows);
            drop_invalid_rows(&mut packet, material, materials, hits, start, &mut report);
            // SAFETY: `active` only chooses instruction sets this CPU supports.
            unsafe { kernels[usize::from(hits.t.is_some())](material, &mut packet) };
            packet.scatter(out);
        }
    }
    report.finish()
}

/// Fills `packet` with the elements `start + k` for `k` in `rows` (chunk offsets, which become
/// the rows' indices), all of `material`, column by column: each stream is read in a loop of its
/// own, and the material's value fills the column of a stream not given. Nothing is checked.
#[inline(always)]
fn read_packet(
    packet: &mut Packet,
    material: &Material,
    hits: &Hits<'_>,
    start: usize,
    rows: &[u16],
) {
    let len = rows.len();
    packet.len = len;
    packet.index[..len].copy_from_slice(rows);
    read_vectors(&mut packet.n, Some(hits.n), Vec3::Z, start, rows);
    read_vectors(&mut packet.t, hits.t, Vec3::X, start, rows);
    read_vectors(&mut packet.l, hits.l, Vec3::Z, start, rows);
    read_vectors(&mut packet.v, Some(hits.v), Vec3::Z, start, rows);
    read_scalars(
        &mut packet.roughness,
        hits.roughness,
        material.roughness,
        start,
        rows,
    );
    let own_y = material.roughness_y;
    read_scalars(
        &mut packet.roughness_y,
        hits.roughness_y,
        own_y,
        start,
        rows,
    );
    read_vectors(
        &mut packet.diffuse,
        hits.diffuse,
        material.diffuse,
        start,
        rows,
    );
    read_vectors(
        &mut packet.specular,
        hits.specular,
        material.specular,
        start,
        rows,
    );
}

/// Rows `0..rows.len()` of `columns`: the elements `start + k` of `stream` for `k` in `rows`,
/// or `own` for all when it is not given.
#[inline(always)]
fn read_vectors(
    columns: &mut [Column; 3],
    stream: Option<Stream<'_, Vec3>>,
    own: Vec3,
    start: usize,
    rows: &[u16],
) {
    let [x, y, z] = columns;
    let (x, y, z) = (
        &mut x[..rows.len()],
        &mut y[..rows.len()],
        &mut z[..rows.len()],
    );
    match stream {
        Some(s) => {
            let rows = rows.iter().map(|&k| s.get(start + usize::from(k)));
            for (((x, y), z), w) in x.iter_mut().zip(y.iter_mut()).zip(z.iter_mut()).zip(rows) {
                (*x, *y, *z) = (w.x, w.y, w.z);
            }
        }
        None => {
            x.fill(own.x);
            y.fill(own.y);
            z.fill(own.z);
        }
    }
}

/// [`read_vectors`] of one column.
#[inline(always)]
fn read_scalars(
    column: &mut Column,
    stream: Option<Stream<'_, f32>>,
    own: f32,
    start: usize,
    rows: &[u16],
) {
    let column = &mut column[..rows.len()];
    match stream {
        Some(s) => {
            for (c, &k) in column.iter_mut().zip(rows) {
                *c = s.get(start + usize::from(k));
            }
        }
        None => column.fill(own),
    }
}

/// Checks the rows of a packet of [`read_packet`] (all of `material`) as [`element`] does,
/// reports the invalid ones
/// (with [`element`]'s reason) and moves the valid ones together; sets the roughness along the
/// bitangent of isotropic rows to their roughness, as the kernels take it.
fn drop_invalid_rows(
    packet: &mut Packet,
    material: &Material,
    materials: &[Material],
    hits: &Hits<'_>,
    start: usize,
    report: &mut Report,
) {
    let given_t = hits.t.is_some();
    let row = |c: &[Column; 3], j| Packet::row(c, j);
    // Only what was streamed needs a check: the rest is the (valid) material's.
    let (given_m, given_m_y) = (hits.roughness.is_some(), hits.roughness_y.is_some());
    let (given_d, given_s) = (hits.diffuse.is_some(), hits.specular.is_some());
    let mut kept = 0;
    for j in 0..packet.len.min(CHUNK) {
        let (n, m, m_y) = (
            row(&packet.n, j),
            packet.roughness[j],
            packet.roughness_y[j],
        );
        let anisotropic = is_anisotropic(m, m_y);
        let valid = is_valid_direction(n)
            & (!given_t || is_valid_direction(row(&packet.t, j)))
            & is_valid_direction(row(&packet.l, j))
            & is_valid_direction(row(&packet.v, j))
            & (!given_m || is_valid_roughness(m))
            & (!given_m_y || is_valid_roughness_y(m_y))
            & (!given_d || is_valid_colour(row(&packet.diffuse, j)))
            & (!given_s || is_valid_colour(row(&packet.specular, j)))
            & (!anisotropic || given_t);
        // The tangent's angle, where there is one.
        let valid = valid
            && (!anisotropic || material.distribution != Distribution::BlinnPhong)
            && (!given_t || Azimuths::is_valid_tangent(n, row(&packet.t, j)));
        if !valid {
            // element() has the last word, and names the field at fault.
            let i = start + usize::from(packet.index[j]);
            if let Err(why) = element(materials, hits, i, Reads::Light) {
                report.add(i, why);
                continue;
            }
        }
        packet.roughness_y[j] = if m_y > 0.0 { m_y } else { m };
        if kept != j {
            packet.move_row(j, kept);
        }
        kept += 1;
    }
    packet.len = kept;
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
    per_element(materials, hits, Reads::Light, out, |_| 0.0, Element::pdf)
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
    let failed = |i| {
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
    };
    per_element(
        materials,
        hits,
        Reads::Numbers,
        out,
        failed,
        Element::sample,
    )
}

/// `out[i] = value(element i)`, or `invalid(i)` for an invalid element.
fn per_element<'m, T>(
    materials: &'m [Material],
    hits: &Hits<'_>,
    reads: Reads,
    out: &mut [T],
    invalid: impl Fn(usize) -> T,
    value: impl Fn(&Element<'m>) -> T,
) -> Result<(), InvalidHits> {
    let mut report = Report::default();
    for (i, o) in out.iter_mut().enumerate() {
        *o = match element(materials, hits, i, reads) {
            Ok(e) => value(&e),
            Err(why) => {
                report.add(i, why);
                invalid(i)
            }
        };
    }
    report.finish()
}

#[cfg(test)]
mod tests {
    use super::{is_valid_roughness, is_valid_roughness_y};

    /// The predicates on the bits are the comparisons they stand for, at every kind of value.
    #[test]
    fn bit_predicates_are_the_comparisons() {
        let values = [
            0.0,
            -0.0,
            f32::from_bits(1),
            -f32::from_bits(1),
            f32::MIN_POSITIVE,
            0.3,
            -0.3,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
        ];
        for m in values {
            assert_eq!(is_valid_roughness(m), m > 0.0 && m.is_finite(), "{m}");
            assert_eq!(is_valid_roughness_y(m), m >= 0.0 && m.is_finite(), "{m}");
        }
    }
}
