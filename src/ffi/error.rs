//! Failures of FFI calls and the per-thread last-error message.
//!
//! The message lives in a fixed per-thread buffer: recording an error allocates nothing, and a
//! message longer than the buffer is cut at a character boundary.

use super::types::cook_torrance_status;
use crate::batch::{InvalidElements, InvalidHits};
use crate::model::MaterialError;
use crate::picture::PictureError;
use std::cell::RefCell;
use std::fmt::{self, Write};

/// Why a call failed. Each variant names the argument at fault.
#[derive(Debug)]
pub(crate) enum Failure {
    /// A required pointer was NULL.
    Null(&'static str),
    /// A pointer not aligned for its type.
    Misaligned(&'static str),
    /// An output buffer that overlaps an input buffer (or another output).
    Overlap(&'static str, &'static str),
    /// A buffer whose size in bytes does not fit the address space.
    TooLarge(&'static str),
    /// A zero or non-finite direction.
    Direction(&'static str),
    /// Invalid elements in a batch (the others were evaluated).
    Elements(InvalidElements),
    /// Invalid elements of a `_hits` call (the others were computed).
    Hits(InvalidHits),
    /// An enumerated material field with an unknown value.
    UnknownEnum {
        material: Place,
        field: &'static str,
        value: u32,
    },
    /// A material field out of range.
    Material(Place, MaterialError),
    /// An anisotropic material given to a function without a tangent.
    Anisotropic {
        material: Place,
        roughness: f32,
        roughness_y: f32,
        instead: &'static str,
    },
    /// Any other invalid argument, described in full.
    Argument(&'static str, &'static str),
    /// A picture that cannot be written as asked (size, extension, exposure).
    Picture(PictureError),
    /// A picture file that cannot be created or written.
    Io(PictureError),
}

/// Which material a material failure is about.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Place {
    /// The single material argument with this name.
    Single(&'static str),
    /// Element `i` of the `materials` array.
    Indexed(usize),
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Single(name) => write!(f, "{name}->"),
            Place::Indexed(i) => write!(f, "materials[{i}]."),
        }
    }
}

impl Failure {
    /// The status code of this failure.
    pub(crate) fn status(&self) -> cook_torrance_status {
        match self {
            Failure::Null(_) => cook_torrance_status::NullPointer,
            Failure::UnknownEnum { .. } | Failure::Material(..) => {
                cook_torrance_status::InvalidMaterial
            }
            Failure::Misaligned(_)
            | Failure::Overlap(..)
            | Failure::TooLarge(_)
            | Failure::Direction(_)
            | Failure::Elements(_)
            | Failure::Hits(_)
            | Failure::Argument(..)
            | Failure::Anisotropic { .. }
            | Failure::Picture(_) => cook_torrance_status::InvalidArgument,
            Failure::Io(_) => cook_torrance_status::Io,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Null(arg) => write!(f, "{arg} is NULL"),
            Failure::Misaligned(arg) => write!(f, "{arg} is not aligned to 4 bytes"),
            Failure::Overlap(out, input) => write!(f, "output {out} overlaps {input}"),
            Failure::TooLarge(arg) => write!(f, "{arg}: count is too large for the address space"),
            Failure::Direction(arg) => write!(f, "{arg} is zero or not finite"),
            Failure::Elements(e) => write!(f, "{e}"),
            Failure::Hits(e) => write!(f, "{e}"),
            Failure::UnknownEnum {
                material,
                field,
                value,
            } => {
                write!(f, "{material}{field} = {value} is not a known value")
            }
            Failure::Material(place, e) => write!(f, "{place}{e}"),
            Failure::Anisotropic {
                material,
                roughness,
                roughness_y,
                instead,
            } => write!(
                f,
                "{material}roughness_y = {roughness_y} differs from roughness = {roughness}: an \
                 anisotropic material needs a tangent; call {instead}"
            ),
            Failure::Argument(arg, what) => write!(f, "{arg} {what}"),
            Failure::Picture(e) | Failure::Io(e) => write!(f, "{e}"),
        }
    }
}

/// Capacity of the last-error message, in bytes including the terminating NUL.
const CAPACITY: usize = 512;

/// A fixed-capacity UTF-8 message.
struct Message {
    bytes: [u8; CAPACITY],
    len: usize,
}

impl Write for Message {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = CAPACITY - 1 - self.len;
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.bytes[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
        self.len += take;
        Ok(())
    }
}

thread_local! {
    static LAST_ERROR: RefCell<Message> = const {
        RefCell::new(Message { bytes: [0; CAPACITY], len: 0 })
    };
}

/// Makes `"{function}: {what}"` this thread's last error.
pub(crate) fn record(function: &str, what: &dyn fmt::Display) {
    LAST_ERROR.with_borrow_mut(|m| {
        m.len = 0;
        // Message::write_str never fails; a Display impl that does leaves a shorter message.
        let _ = write!(m, "{function}: {what}");
    });
}

/// Copies this thread's last error into `buf` (NUL-terminated, cut to `buf.len() − 1` bytes)
/// and returns its full length.
pub(crate) fn copy_last_error(buf: Option<&mut [u8]>) -> usize {
    LAST_ERROR.with_borrow(|m| {
        if let Some(buf) = buf.filter(|b| !b.is_empty()) {
            let n = m.len.min(buf.len() - 1);
            buf[..n].copy_from_slice(&m.bytes[..n]);
            buf[n] = 0;
        }
        m.len
    })
}
