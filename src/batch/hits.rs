//! Shading points (ABI 2): per-element inputs read through strided streams (a pointer and a
//! byte stride, Embree's buffer convention), each element with its own material id and, where
//! given, its own roughness, roughness along the bitangent, diffuse and specular colours and
//! tangent.
//!
//! Evaluation groups the elements of a window by material id, and reads each material's run,
//! a stream at a time, into a [`Packet`] (a structure of arrays on the stack) that the
//! vectorized kernel of that material checks and evaluates ([`super::kernel::select_packet`]);
//! the values are scattered back, and the rows the kernel rejected are read once more, as one
//! element, for the report's reason. The sampler runs the same way through its own packet
//! kernels; the density is computed element by element. Nothing allocates.

use super::kernel::{self, CHUNK, Column, Op, Packet};
use super::{group_by_id, runs};
use crate::lanes::{Lanes, V3};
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

    /// Calls `put(j, element start + rows[j])` for each `j`, in order. `in_order` says that
    /// `rows` is consecutive (`k, k + 1, …`): the elements are then read one stride after the
    /// other.
    ///
    /// # Panics
    /// If an element is not below the count.
    #[inline(always)]
    fn read_rows(&self, start: usize, rows: &[u16], in_order: bool, mut put: impl FnMut(usize, T)) {
        if in_order {
            let first = start + rows.first().map_or(0, |&k| usize::from(k));
            assert!(first + rows.len() <= self.count, "stream rows out of range");
            let mut at = self.data.wrapping_add(first * self.stride);
            for j in 0..rows.len() {
                // SAFETY: `new`'s contract, for the elements `first + j` below the count.
                put(j, unsafe { at.cast::<T>().read() });
                at = at.wrapping_add(self.stride);
            }
        } else {
            for (j, &k) in rows.iter().enumerate() {
                put(j, self.get(start + usize::from(k)));
            }
        }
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
const WINDOW: usize = 4 * CHUNK;

/// `out[i]` = `eval_tangent` (with `t`) or `eval` (without) of the material of element `i`
/// with its streamed fields substituted. Every material must be valid, `out` as long as the
/// streams.
///
/// A window of [`WINDOW`] elements is put in order of material id first (only the ids are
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
        scatter: Packet::scatter,
    };
    shade(materials, hits, out, &through)
}

/// How [`shade`] computes one function: its packet kernels, its per-call function of an
/// element, what an invalid element `i` gets, and how a packet's results reach `out`.
struct Through<P, I, S> {
    op: Op,
    per_call: P,
    invalid: I,
    scatter: S,
}

/// `out[i]` = the per-call function of element `i` through packets of its material's kernels,
/// as [`eval_hits`] describes.
#[inline(always)]
fn shade<'m, T, P, I, S>(
    materials: &'m [Material],
    hits: &Hits<'_>,
    out: &mut [T],
    through: &Through<P, I, S>,
) -> Result<(), InvalidHits>
where
    P: Fn(&Element<'m>) -> T,
    I: Fn(usize) -> T,
    S: Fn(&Packet, &mut [T]),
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
    // Without several ids, every window is one run, in order.
    for (k, o) in order.iter_mut().enumerate() {
        *o = k as u16;
    }
    for start in (0..out.len()).step_by(WINDOW) {
        let len = WINDOW.min(out.len() - start);
        let out = &mut out[start..start + len];
        let order = &mut order[..len];
        match mixed {
            Some(stream) => {
                for (k, id) in ids[..len].iter_mut().enumerate() {
                    *id = stream.get(start + k);
                }
                group_by_id(&ids[..len], order);
            }
            None => ids[0] = hits.material_id.map_or(0, |s| s.get(start)),
        }
        let id_at = |k: usize| match mixed {
            Some(_) => ids[usize::from(order[k])],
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
        for (id, rows) in runs(len, id_at) {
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
                let run = Run {
                    start,
                    rows,
                    in_order: mixed.is_none(),
                };
                read_packet(&mut packet, material, hits, reads, run);
                // SAFETY: `active` only chooses instruction sets this CPU supports.
                unsafe { kernels[usize::from(hits.t.is_some())](material, &mut packet) };
                (through.scatter)(&packet, out);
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

/// Fills `packet` with the elements of `run` (at most [`CHUNK`]; their offsets in the window
/// become the rows' indices), all of `material`, column by column: each stream is read in a
/// loop of its own, and the material's value fills the column of a stream not given. Nothing
/// is checked.
#[inline(always)]
fn read_packet(
    packet: &mut Packet,
    material: &Material,
    hits: &Hits<'_>,
    reads: Reads,
    run: Run<'_>,
) {
    let len = run.rows.len();
    packet.len = len;
    packet.index[..len].copy_from_slice(run.rows);
    read_vectors(&mut packet.n, Some(hits.n), Vec3::Z, run);
    // The kernels without tangents do not read the column.
    if hits.t.is_some() {
        read_vectors(&mut packet.t, hits.t, Vec3::X, run);
    }
    match reads {
        Reads::Light => read_vectors(&mut packet.l, hits.l, Vec3::Z, run),
        Reads::Numbers => read_vectors(&mut packet.l, hits.u, Vec3::ZERO, run),
    }
    read_vectors(&mut packet.v, Some(hits.v), Vec3::Z, run);
    read_scalars(
        &mut packet.roughness,
        hits.roughness,
        material.roughness,
        run,
    );
    let own_y = material.roughness_y;
    read_scalars(&mut packet.roughness_y, hits.roughness_y, own_y, run);
    read_vectors(&mut packet.diffuse, hits.diffuse, material.diffuse, run);
    read_vectors(&mut packet.specular, hits.specular, material.specular, run);
}

/// The elements of a run of one material: `start + k` for `k` in `rows`.
#[derive(Clone, Copy)]
struct Run<'a> {
    start: usize,
    rows: &'a [u16],
    /// `rows` is consecutive.
    in_order: bool,
}

/// Rows `0..` of `columns`: the elements of `run` in `stream`, or `own` for all when it is not
/// given.
#[inline(always)]
fn read_vectors<W: Copy + Into<Vec3>>(
    columns: &mut [Column; 3],
    stream: Option<Stream<'_, W>>,
    own: Vec3,
    run: Run<'_>,
) {
    let [x, y, z] = columns;
    match stream {
        Some(s) => s.read_rows(run.start, run.rows, run.in_order, |j, w| {
            let w: Vec3 = w.into();
            (x[j], y[j], z[j]) = (w.x, w.y, w.z);
        }),
        None => {
            let len = run.rows.len();
            x[..len].fill(own.x);
            y[..len].fill(own.y);
            z[..len].fill(own.z);
        }
    }
}

/// [`read_vectors`] of one column.
#[inline(always)]
fn read_scalars(column: &mut Column, stream: Option<Stream<'_, f32>>, own: f32, run: Run<'_>) {
    match stream {
        Some(s) => s.read_rows(run.start, run.rows, run.in_order, |j, m| column[j] = m),
        None => column[..run.rows.len()].fill(own),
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
    let through = Through {
        op: Op::Sample,
        per_call: Element::sample,
        invalid: failed,
        scatter: Packet::scatter_samples,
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
