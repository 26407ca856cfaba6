//! Shading points (ABI 2): per-element inputs read through strided streams (a pointer and a
//! byte stride, Embree's buffer convention), each element with its own material id and, where
//! given, its own roughness, roughness along the bitangent, diffuse and specular colours and
//! tangent.
//!
//! Evaluation groups the elements of a window by material id (unless its runs of one id are
//! long already, as with sorted ids or a single one: they are taken in order), and reads each
//! material's run, a stream at a time, into a [`Packet`] (a structure of arrays on the stack)
//! that the vectorized kernel of that material checks and evaluates
//! ([`super::kernel::select_packet`]); the values are scattered back, and the rows the kernel
//! rejected are read once more, as one element, for the report's reason. The sampler runs the same way through its own packet
//! kernels; the density is computed element by element. Nothing allocates.
//!
//! The reader and the scatter use AVX2 loads and stores: a run in order whose stream's elements
//! are adjacent (a stride of the element's size) is transposed a vector at a time; the vectors
//! of another stride (fields of hit records) or of a grouped run are read a row at a time with
//! the four bytes after each where those are still the stream's ([`Memory::load_rows`]), the
//! floats alone where they are not; a parameter that is not streamed gets no column (the kernel
//! takes the material's).

use super::grouping::{group_by_id, grouped_runs, has_long_runs};
use super::kernel::{self, CHUNK, Column, Op, Packet, PacketKernel, Streamed};
use crate::lanes::{self, Lanes, Memory, Records, V3};
use crate::model::geometry::is_valid_lanes;
use crate::model::sample::is_valid_u_lanes;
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
    /// valid value of the type; the stream's bytes `[data, data + (count − 1) · stride +
    /// size_of::<T>())` are readable (the readers load a 12-byte vector with the four bytes
    /// after it where those are the stream's), and nothing writes them during `'a`.
    #[must_use]
    pub unsafe fn new(data: *const T, stride: usize, count: usize) -> Self {
        Self {
            data: data.cast(),
            stride,
            count,
            _values: PhantomData,
        }
    }

    /// The stream of the elements of `values`, adjacent.
    #[must_use]
    pub fn of(values: &'a [T]) -> Self {
        // SAFETY: the elements of a slice are readable, aligned and valid, its bytes are
        // readable, and the shared borrow keeps them from being written during 'a.
        unsafe { Self::new(values.as_ptr(), size_of::<T>(), values.len()) }
    }

    /// Element `i`.
    ///
    /// # Panics
    /// If `i` is not below the count.
    #[inline(always)]
    #[must_use]
    pub fn get(&self, i: usize) -> T {
        assert!(i < self.count, "stream index {i} out of range");
        // SAFETY: checked just above.
        unsafe { self.get_unchecked(i) }
    }

    /// Element `i`, which the caller checked.
    ///
    /// # Safety
    /// `i` is below the count.
    #[inline(always)]
    unsafe fn get_unchecked(&self, i: usize) -> T {
        // SAFETY: the address of an element, readable, aligned and valid (`new`).
        unsafe { self.address_unchecked(i).read() }
    }

    /// The address of element `i`, which the caller checked.
    ///
    /// # Safety
    /// `i` is below the count.
    #[inline(always)]
    unsafe fn address_unchecked(&self, i: usize) -> *const T {
        // SAFETY: an offset within the stream's bytes for an index below the count (`i ·
        // stride` was checked by the caller of `new` not to overflow, as the address of the
        // last element).
        unsafe { self.data.add(i * self.stride).cast() }
    }

    /// The elements of `run` (in order) in this stream, checked against the count once, here.
    ///
    /// # Panics
    /// If an element of the run is not below the count.
    #[inline(always)]
    fn in_order(self, run: Run<'_>) -> InOrder<'a, T> {
        assert!(run.end <= self.count, "stream rows out of range");
        InOrder {
            stream: self,
            first: run.first(),
            len: run.rows.len(),
        }
    }

    /// The elements of `run` (through its rows) in this stream, checked against the count
    /// once, here.
    ///
    /// # Panics
    /// If an element of the run is not below the count.
    #[inline(always)]
    fn indexed<'r>(self, run: Run<'r>) -> Indexed<'a, 'r, T> {
        assert!(run.end <= self.count, "stream rows out of range");
        Indexed { stream: self, run }
    }

    /// Elements `first..first + len` as a slice when they are adjacent (the stride is the size
    /// of `T`), else `None`.
    ///
    /// # Panics
    /// If an element is not below the count.
    #[inline(always)]
    fn adjacent(&self, first: usize, len: usize) -> Option<&'a [T]> {
        assert!(first + len <= self.count, "stream rows out of range");
        (self.stride == size_of::<T>()).then(|| {
            // SAFETY: `new`'s contract: readable, aligned, valid values that nothing writes
            // during 'a; adjacent, the elements below the count are an array.
            unsafe { std::slice::from_raw_parts(self.data.add(first * self.stride).cast(), len) }
        })
    }

    /// Whether every element is element 0 (stride 0).
    #[must_use]
    pub fn is_uniform(&self) -> bool {
        self.stride == 0
    }
}

impl<'a> Stream<'a, [f32; 3]> {
    /// The same elements as vectors (of the same layout).
    fn as_vectors(self) -> Stream<'a, Vec3> {
        Stream {
            data: self.data,
            stride: self.stride,
            count: self.count,
            _values: PhantomData,
        }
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

impl<'a> Hits<'a> {
    /// The normals `n` and views `v`, and no other stream.
    #[must_use]
    pub fn new(n: Stream<'a, Vec3>, v: Stream<'a, Vec3>) -> Self {
        Self {
            n,
            t: None,
            l: None,
            v,
            material_id: None,
            roughness: None,
            roughness_y: None,
            diffuse: None,
            specular: None,
            u: None,
        }
    }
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

/// Whether a streamed roughness is valid: `> 0` and finite.
#[inline(always)]
fn is_valid_roughness<R: Lanes>(m: R) -> R::Mask {
    m.gt(R::splat(0.0)) & m.lt(R::splat(f32::INFINITY))
}

/// Whether a streamed roughness along the bitangent is valid: `>= 0` and finite (0 is
/// isotropic; −0 too).
#[inline(always)]
fn is_valid_roughness_y<R: Lanes>(m: R) -> R::Mask {
    m.ge(R::splat(0.0)) & m.lt(R::splat(f32::INFINITY))
}

/// Whether an element of these roughnesses is anisotropic (as `Material::is_anisotropic`).
#[inline(always)]
fn is_anisotropic<R: Lanes>(roughness: R, roughness_y: R) -> R::Mask {
    roughness_y.gt(R::splat(0.0)) & !roughness_y.eq(roughness)
}

/// Whether a streamed colour is valid: every channel `>= 0` and finite.
#[inline(always)]
fn is_valid_colour<R: Lanes>(c: V3<R>) -> R::Mask {
    is_valid_roughness_y(c.x) & is_valid_roughness_y(c.y) & is_valid_roughness_y(c.z)
}

/// Rows of one material, one per lane, as a packet kernel loads them: the streamed values, or
/// the material's where a stream is not given.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rows<R> {
    /// Normals.
    pub n: V3<R>,
    /// Tangents, for the kernels of a call with a tangent stream.
    pub t: Option<V3<R>>,
    /// Directions towards the light, or the sampler's numbers `u`.
    pub l: V3<R>,
    /// Directions towards the viewer.
    pub v: V3<R>,
    /// Roughness.
    pub roughness: R,
    /// Roughness along the bitangent (0: isotropic).
    pub roughness_y: R,
    /// Diffuse colour.
    pub diffuse: V3<R>,
    /// Specular colour.
    pub specular: V3<R>,
}

/// The lanes of `rows` (of `material`) that [`element`] accepts: the same checks, one per lane,
/// so that the kernels check the rows they compute; `rows.l` holds numbers `u` when
/// `sampling`. A value that is the (valid) material's passes.
#[inline(always)]
pub(super) fn accepted<R: Lanes>(material: &Material, rows: &Rows<R>, sampling: bool) -> R::Mask {
    let anisotropic = is_anisotropic(rows.roughness, rows.roughness_y);
    let l_or_u = if sampling {
        is_valid_u_lanes(rows.l)
    } else {
        is_valid_lanes(rows.l)
    };
    let mut accepted = is_valid_lanes(rows.n)
        & l_or_u
        & is_valid_lanes(rows.v)
        & is_valid_roughness(rows.roughness)
        & is_valid_roughness_y(rows.roughness_y)
        & is_valid_colour(rows.diffuse)
        & is_valid_colour(rows.specular);
    if rows.t.is_none() || material.distribution == Distribution::BlinnPhong {
        accepted = accepted & !anisotropic;
    }
    if let Some(t) = rows.t {
        accepted = accepted & is_valid_lanes(t) & Azimuths::is_valid_tangent_lanes(rows.n, t);
    }
    accepted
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
            .filter(|&c| is_valid_colour(V3::from(c)))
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

/// Elements grouped by material id at a time: several packets, so that a material's run of a
/// mixed call fills whole vectors but for its last one.
const WINDOW: usize = 8 * CHUNK;

/// `out[i]` = `eval_tangent` (with `t`) or `eval` (without) of the material of element `i`
/// with its streamed fields substituted. Every material must be valid, `out` as long as the
/// streams.
///
/// A window of 2048 elements (`WINDOW`) is put in order of material id first (only the ids are
/// read for it); then each run of one id is read into packets of its material's kernel, which
/// checks and evaluates them, and whose values are scattered back.
///
/// # Errors
/// The invalid elements, which are set to zero while the others are evaluated.
pub fn eval_hits(
    materials: &[Material],
    hits: &Hits<'_>,
    out: &mut [Vec3],
) -> Result<(), InvalidHits> {
    let through = Through {
        op: Op::Eval,
        per_call: Element::eval,
        invalid: |_| Vec3::ZERO,
    };
    shade(materials, hits, out, &through)
}

/// How [`shade`] computes one function: its packet kernels, its per-call function of an
/// element and what an invalid element `i` gets.
struct Through<P, I> {
    op: Op,
    per_call: P,
    invalid: I,
}

/// A result of the shading points' functions, and how a packet's results reach `out`.
trait Output: Sized {
    /// Writes each row's result to `out[index]`, a vector of `R` at a time where it can
    /// (`in_order`: the indices are consecutive).
    fn scatter<R: Records>(packet: &Packet, out: &mut [Self], in_order: bool);
}

impl Output for Vec3 {
    #[inline(always)]
    fn scatter<R: Records>(packet: &Packet, out: &mut [Self], in_order: bool) {
        packet.scatter::<R>(out, in_order);
    }
}

impl Output for Sample {
    #[inline(always)]
    fn scatter<R: Records>(packet: &Packet, out: &mut [Self], in_order: bool) {
        packet.scatter_samples::<R>(out, in_order);
    }
}

/// `out[i]` = the per-call function of element `i` through packets of its material's kernels,
/// as [`eval_hits`] describes.
#[inline(always)]
fn shade<'m, T, P, I>(
    materials: &'m [Material],
    hits: &Hits<'_>,
    out: &mut [T],
    through: &Through<P, I>,
) -> Result<(), InvalidHits>
where
    T: Output,
    P: Fn(&Element<'m>) -> T,
    I: Fn(usize) -> T,
{
    let reads = match through.op {
        Op::Eval => Reads::Light,
        Op::Sample => Reads::Numbers,
    };
    let mut report = Report::default();
    let mut ids = [0u32; WINDOW];
    let mut order = [0u16; WINDOW];
    let mut packet = Packet::new();
    let isa = kernel::active();
    let mixed = hits.material_id.filter(|s| !s.is_uniform());
    // Whether `order` is 0, 1, 2, …: the order of a window that is not grouped.
    let mut identity = false;
    for start in (0..out.len()).step_by(WINDOW) {
        let len = WINDOW.min(out.len() - start);
        let out = &mut out[start..start + len];
        // Runs of one id that fill kernel blocks on average (one id, sorted ids) are read and
        // written in order, found by comparing neighbours; shorter ones are grouped by id.
        let grouped = match mixed {
            Some(stream) => {
                match stream.adjacent(start, len) {
                    Some(window) => ids[..len].copy_from_slice(window),
                    None => {
                        for (k, id) in ids[..len].iter_mut().enumerate() {
                            *id = stream.get(start + k);
                        }
                    }
                }
                !has_long_runs(&ids[..len])
            }
            None => {
                ids[0] = hits.material_id.map_or(0, |s| s.get(start));
                false
            }
        };
        if !grouped && !identity {
            for (k, o) in order.iter_mut().enumerate() {
                *o = k as u16;
            }
        }
        identity = !grouped;
        let order = &mut order[..len];
        let starts = if grouped {
            group_by_id(&ids[..len], order)
        } else {
            None
        };
        let id_at = |k: usize| match mixed {
            Some(_) if grouped => ids[usize::from(order[k])],
            Some(_) => ids[k],
            None => ids[0],
        };
        // Element k of the window, through the per-call function.
        let per_call = |out: &mut [T], report: &mut Report, k: u16| {
            let i = start + usize::from(k);
            out[usize::from(k)] = match element(materials, hits, i, reads) {
                Ok(e) => (through.per_call)(&e),
                Err(why) => {
                    report.add(i, why);
                    (through.invalid)(i)
                }
            };
        };
        for (id, rows) in grouped_runs(starts, len, id_at) {
            let rows = &order[rows];
            let material = usize::try_from(id).ok().and_then(|id| materials.get(id));
            let kernels = material.and_then(|m| kernel::select_packet(isa, m, through.op));
            let (Some(material), Some(kernels)) = (material, kernels) else {
                // An id out of range (every element invalid), or the portable path: the
                // per-call functions, which it equals bit for bit.
                for &k in rows {
                    per_call(out, &mut report, k);
                }
                continue;
            };
            for rows in rows.chunks(CHUNK) {
                let run = Run::new(start, rows, !grouped);
                let kernel = kernels[usize::from(hits.t.is_some())];
                let step = Step {
                    material,
                    hits,
                    reads,
                    run,
                    kernel,
                };
                // SAFETY: `active` only chooses instruction sets this CPU supports, and
                // `select_packet` has kernels only for paths with AVX2 and FMA.
                unsafe { step.on(&mut packet, out) };
                // The rejected rows are read again for the report (and their invalid result).
                // Were the kernel's checks ever to differ from element()'s, element() would
                // have the last word, and the element its per-call result.
                for k in packet.rejected() {
                    per_call(out, &mut report, k);
                }
            }
        }
    }
    report.finish()
}

/// One packet of [`shade`]: the elements of `run`, all of `material`, computed by `kernel`.
struct Step<'s, 'h, 'm> {
    material: &'m Material,
    hits: &'s Hits<'h>,
    reads: Reads,
    run: Run<'s>,
    kernel: PacketKernel,
}

impl Step<'_, '_, '_> {
    /// Reads the packet, computes it and writes its results to `out`, with AVX2 loads and
    /// stores (every path with packet kernels has them).
    ///
    /// # Safety
    /// The CPU supports AVX2 and FMA, and what `kernel` needs.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn on<T: Output>(&self, packet: &mut Packet, out: &mut [T]) {
        // SAFETY: the caller's.
        unsafe { self.on_lanes::<crate::lanes::avx2::F32x8, T>(packet, out) }
    }

    /// [`Step::on`] elsewhere (no path there has packet kernels yet).
    ///
    /// # Safety
    /// The CPU supports what `kernel` needs.
    #[cfg(not(target_arch = "x86_64"))]
    unsafe fn on<T: Output>(&self, packet: &mut Packet, out: &mut [T]) {
        // SAFETY: the caller's.
        unsafe { self.on_lanes::<f32, T>(packet, out) }
    }

    /// [`Step::on`] with the loads and stores of `R`.
    ///
    /// # Safety
    /// The CPU supports `R`'s instructions and what `kernel` needs.
    #[inline(always)]
    unsafe fn on_lanes<R: Records, T: Output>(&self, packet: &mut Packet, out: &mut [T]) {
        read_packet::<R>(packet, self.hits, self.reads, self.run);
        // SAFETY: the caller's.
        unsafe { (self.kernel)(self.material, packet) };
        T::scatter::<R>(packet, out, self.run.in_order);
    }
}

/// Fills `packet` with the elements of `run` (at most [`CHUNK`]; their offsets in the window
/// become the rows' indices), column by column: each stream is read in a loop of its own, a
/// vector of `R` at a time. A parameter not streamed gets no column (the kernel takes its
/// material's); `l` (or `u`) not given is `z` (or 0), as [`element`] has it. Nothing is
/// checked.
#[inline(always)]
fn read_packet<R: Memory>(packet: &mut Packet, hits: &Hits<'_>, reads: Reads, run: Run<'_>) {
    let len = run.rows.len();
    packet.len = len;
    packet.index[..len].copy_from_slice(run.rows);
    read_vectors::<R>(&mut packet.n, hits.n, run);
    // The kernels without tangents do not read the column.
    if let Some(t) = hits.t {
        read_vectors::<R>(&mut packet.t, t, run);
    }
    let (l_or_u, none) = match reads {
        Reads::Light => (hits.l, Vec3::Z),
        Reads::Numbers => (hits.u.map(Stream::as_vectors), Vec3::ZERO),
    };
    match l_or_u {
        Some(s) => read_vectors::<R>(&mut packet.l, s, run),
        None => {
            let [x, y, z] = &mut packet.l;
            x[..len].fill(none.x);
            y[..len].fill(none.y);
            z[..len].fill(none.z);
        }
    }
    read_vectors::<R>(&mut packet.v, hits.v, run);
    packet.streamed = Streamed {
        roughness: hits.roughness.is_some(),
        roughness_y: hits.roughness_y.is_some(),
        diffuse: hits.diffuse.is_some(),
        specular: hits.specular.is_some(),
    };
    if let Some(s) = hits.roughness {
        read_scalars::<R>(&mut packet.roughness, s, run);
    }
    if let Some(s) = hits.roughness_y {
        read_scalars::<R>(&mut packet.roughness_y, s, run);
    }
    if let Some(s) = hits.diffuse {
        read_vectors::<R>(&mut packet.diffuse, s, run);
    }
    if let Some(s) = hits.specular {
        read_vectors::<R>(&mut packet.specular, s, run);
    }
}

/// The elements of a run of one material: `start + k` for `k` in `rows`.
#[derive(Clone, Copy)]
struct Run<'a> {
    start: usize,
    rows: &'a [u16],
    /// `rows` is consecutive.
    in_order: bool,
    /// One past the largest element read (`start` when there is none): what
    /// [`Stream::in_order`] and [`Stream::indexed`] check.
    end: usize,
}

impl<'a> Run<'a> {
    /// The run of the elements `start + k`, `k` in `rows` (consecutive if `in_order`).
    #[inline(always)]
    fn new(start: usize, rows: &'a [u16], in_order: bool) -> Self {
        // Read are rows[0] + j for j < len in order ([`InOrder`]), the rows themselves else
        // ([`Indexed`], in any order). The largest row by a fold, which vectorizes
        // (`Iterator::max` did not, and cost a fifth of the reading of random ids).
        let end = match rows.first() {
            None => start,
            Some(&first) if in_order => start + usize::from(first) + rows.len(),
            Some(_) => start + usize::from(rows.iter().fold(0, |m, &k| m.max(k))) + 1,
        };
        Self {
            start,
            rows,
            in_order,
            end,
        }
    }

    /// The element of the first row.
    #[inline(always)]
    fn first(&self) -> usize {
        self.start + self.rows.first().map_or(0, |&k| usize::from(k))
    }

    /// The run's elements in `stream` as a slice, when the run is in order and they are
    /// adjacent.
    #[inline(always)]
    fn adjacent_in<'s, T: Copy>(&self, stream: &Stream<'s, T>) -> Option<&'s [T]> {
        if self.in_order {
            stream.adjacent(self.first(), self.rows.len())
        } else {
            None
        }
    }
}

/// Rows `0..` of `columns`: the elements of `run` in `stream`.
#[inline(always)]
fn read_vectors<R: Memory>(columns: &mut [Column; 3], stream: Stream<'_, Vec3>, run: Run<'_>) {
    let len = run.rows.len();
    match run.adjacent_in(&stream) {
        Some(w) => {
            let whole = len - len % R::LANES;
            for start in (0..whole).step_by(R::LANES) {
                kernel::store_columns(columns, start, R::load_aos(&w[start..]));
            }
            for (k, &w) in w.iter().enumerate().skip(whole) {
                kernel::set(columns, k, w);
            }
        }
        None if run.in_order => gather_vectors::<R>(columns, &stream.in_order(run)),
        None => gather_vectors::<R>(columns, &stream.indexed(run)),
    }
}

/// Rows `0..` of `column`: the elements of `run` in `stream`.
#[inline(always)]
fn read_scalars<R: Memory>(column: &mut Column, stream: Stream<'_, f32>, run: Run<'_>) {
    let len = run.rows.len();
    match run.adjacent_in(&stream) {
        Some(m) => column[..len].copy_from_slice(m),
        None if run.in_order => gather_scalars::<R>(column, &stream.in_order(run)),
        None => gather_scalars::<R>(column, &stream.indexed(run)),
    }
}

/// The elements of a run in a stream, checked once: what the reader's loops load without a
/// check per element. One type per kind of run, so that no load branches on it.
trait RowsOf<T> {
    /// The number of rows.
    fn len(&self) -> usize;

    /// The address of the element of row `j`.
    ///
    /// # Safety
    /// `j` is below [`RowsOf::len`].
    unsafe fn address(&self, j: usize) -> *const T;

    /// Whether the four bytes after every row's element are bytes of the stream (the run does
    /// not reach its last element, and the stride is not 0), which [`Stream::new`] has readable.
    fn padded(&self) -> bool;

    /// The element of row `j`.
    ///
    /// # Safety
    /// `j` is below [`RowsOf::len`].
    #[inline(always)]
    unsafe fn row(&self, j: usize) -> T {
        // SAFETY: `address` is that of an element, readable, aligned and valid (`Stream::new`).
        unsafe { self.address(j).read() }
    }
}

impl<T> Stream<'_, T> {
    /// Whether the four bytes after each element of a run that ends (one past its largest
    /// element) at `end` lie within `[data, data + (count − 1) · stride + size_of::<T>())`.
    #[inline(always)]
    fn padded_below(&self, end: usize) -> bool {
        // The four bytes after element i end at i · stride + size + 4, within the stream's
        // bytes (which end at (count − 1) · stride + size) for i < count − 1 and a stride of at
        // least 4 (aligned elements of 4 bytes: any stride but 0).
        self.stride >= 4 && end < self.count
    }
}

/// The elements `first..first + len` of a stream ([`Stream::in_order`]).
struct InOrder<'a, T> {
    stream: Stream<'a, T>,
    first: usize,
    len: usize,
}

impl<T: Copy> RowsOf<T> for InOrder<'_, T> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.len
    }

    #[inline(always)]
    unsafe fn address(&self, j: usize) -> *const T {
        // SAFETY: `first + j < first + len = run.end`, which `Stream::in_order` checked to be
        // within the count.
        unsafe { self.stream.address_unchecked(self.first + j) }
    }

    #[inline(always)]
    fn padded(&self) -> bool {
        self.stream.padded_below(self.first + self.len)
    }
}

/// The elements `start + rows[j]` of a stream ([`Stream::indexed`]).
struct Indexed<'a, 'r, T> {
    stream: Stream<'a, T>,
    run: Run<'r>,
}

impl<T: Copy> RowsOf<T> for Indexed<'_, '_, T> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.run.rows.len()
    }

    #[inline(always)]
    unsafe fn address(&self, j: usize) -> *const T {
        // SAFETY: `j` is below the rows' length, and `start + rows[j] < run.end` (`Run::new`),
        // which `Stream::indexed` checked to be within the count.
        unsafe {
            let k = *self.run.rows.get_unchecked(j);
            self.stream
                .address_unchecked(self.run.start + usize::from(k))
        }
    }

    #[inline(always)]
    fn padded(&self) -> bool {
        self.stream.padded_below(self.run.end)
    }
}

/// Rows `0..` of `columns`: the elements of `rows`, a vector of `R` at a time, read with
/// the four bytes after each (one 16-byte load, [`Memory::load_rows`]) where they are the
/// stream's, else a float at a time straight into its lane.
#[inline(always)]
fn gather_vectors<R: Memory>(columns: &mut [Column; 3], rows: &impl RowsOf<Vec3>) {
    let len = rows.len();
    let whole = len - len % R::LANES;
    let padded = rows.padded();
    // SAFETY (every `address` and `row`): `load_rows` and `load_lanes` ask for lanes
    // `k < R::LANES`, and `start + R::LANES <= whole <= len`; the tail's `j` is below `len`.
    // The vectors are readable and not written during the call (`Stream::new`), and so are
    // the four bytes of the stream after each, which `load_rows` reads too (`padded`).
    for start in (0..whole).step_by(R::LANES) {
        let row = |k| unsafe { rows.address(start + k) };
        let w = if padded {
            unsafe { R::load_rows(row) }
        } else {
            unsafe { lanes::load_lanes(row) }
        };
        kernel::store_columns(columns, start, w);
    }
    for j in whole..len {
        kernel::set(columns, j, unsafe { rows.row(j) });
    }
}

/// [`gather_vectors`] of one column.
#[inline(always)]
fn gather_scalars<R: Memory>(column: &mut Column, rows: &impl RowsOf<f32>) {
    let len = rows.len();
    let whole = len - len % R::LANES;
    // SAFETY (every `row` below): as in `gather_vectors`.
    for start in (0..whole).step_by(R::LANES) {
        R::from_fn(|k| unsafe { rows.row(start + k) }).store(&mut column[start..]);
    }
    for (j, m) in column.iter_mut().enumerate().take(len).skip(whole) {
        *m = unsafe { rows.row(j) };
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
    per_element(materials, hits, Reads::Light, out, |_| 0.0, Element::pdf)
}

/// `out[i]` = `sample_tangent` or `sample` of element `i` with its numbers `u`, through packets
/// as [`eval_hits`]; an invalid element gets a failed sample (`l` the unit normal, or `z` when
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
    sample_hits_with(materials, hits, out, failed)
}

/// [`sample_hits`], where an invalid element `i` gets `failed(i)`.
pub(crate) fn sample_hits_with(
    materials: &[Material],
    hits: &Hits<'_>,
    out: &mut [Sample],
    failed: impl Fn(usize) -> Sample,
) -> Result<(), InvalidHits> {
    let through = Through {
        op: Op::Sample,
        per_call: Element::sample,
        invalid: failed,
    };
    shade(materials, hits, out, &through)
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
