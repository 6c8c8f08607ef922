//! Error types of the library.
//!
//! Every function that can fail on user input returns [`Result`]; each variant
//! names the offending element (vertex, face, edge, parameter) so that a caller
//! can report it precisely. A panic in meshfilter is a bug, never a user error.

use thiserror::Error;

/// A number as a person writes it in a message: `1e300`, `-2.5e-9`, not
/// three hundred digits or a string of zeros; ordinary magnitudes as
/// Rust prints them (`0.6307`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v != 0.0 && v.is_finite() && !(1e-5..1e16).contains(&v.abs()) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

/// Why a mesh could not be built: every variant names the element at fault.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MeshError {
    /// A face refers to a vertex index that does not exist.
    #[error(
        "face {face}: vertex index {index} is out of range (the mesh has {vertex_count} vertices)"
    )]
    IndexOutOfRange {
        /// Face index.
        face: usize,
        /// The offending vertex index.
        index: i64,
        /// Number of vertices in the mesh.
        vertex_count: usize,
    },
    /// A face has fewer than three vertices.
    #[error("face {face}: has {count} vertices, a face needs at least 3")]
    TooFewVertices {
        /// Face index.
        face: usize,
        /// Number of vertices in the face.
        count: usize,
    },
    /// A vertex appears twice in one face cycle.
    #[error("face {face}: vertex {vertex} appears more than once")]
    RepeatedVertex {
        /// Face index.
        face: usize,
        /// The repeated vertex.
        vertex: u32,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex}: coordinate {axis} is {value}, coordinates must be finite")]
    NonFiniteCoordinate {
        /// Vertex index.
        vertex: usize,
        /// Axis name, `x`, `y` or `z`.
        axis: char,
        /// The value found.
        value: f64,
    },
    /// A coordinate is so large that squared areas would overflow.
    #[error(
        "vertex {vertex}: coordinate {axis} is {value:e}, beyond the supported ±{limit:e} \
         (squared face areas would overflow): rescale the mesh"
    )]
    CoordinateOutOfRange {
        /// Vertex index.
        vertex: usize,
        /// Axis name, `x`, `y` or `z`.
        axis: char,
        /// The value found.
        value: f64,
        /// The largest magnitude accepted, [`crate::mesh::MAX_COORDINATE`].
        limit: f64,
    },
    /// The mesh is so small that squared areas would underflow.
    #[error(
        "the mesh is {extent:e} across, below the supported minimum size {limit:e} \
         (squared face areas would underflow and weights lose their digits): rescale the mesh"
    )]
    TooSmall {
        /// Largest side of the bounding box.
        extent: f64,
        /// The smallest size accepted, [`crate::mesh::MIN_EXTENT`].
        limit: f64,
    },
    /// The mesh is larger than the 32-bit indices used internally.
    #[error("{what}: {count} is more than the supported maximum of {max}")]
    TooLarge {
        /// What was counted (vertices, face corners).
        what: &'static str,
        /// How many there are.
        count: usize,
        /// The maximum supported.
        max: usize,
    },
    /// The face offsets are not a valid prefix-sum array.
    #[error("face offsets are malformed: {0}")]
    BadOffsets(String),
}

/// Errors of the filtering algorithms.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// The mesh itself is invalid.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A parameter is outside its valid range.
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// The parameter's name, as the user knows it.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A signal or index list does not match the mesh.
    #[error("size mismatch: {what} has {found} entries, expected {expected}")]
    SizeMismatch {
        /// What was given.
        what: &'static str,
        /// Its length.
        found: usize,
        /// The expected length.
        expected: usize,
    },
    /// An index (vertex, face, edge) given by the caller does not exist.
    #[error("{what} index {index} is out of range (there are {count})")]
    IndexOutOfRange {
        /// Which kind of element.
        what: &'static str,
        /// The index given.
        index: usize,
        /// How many elements exist.
        count: usize,
    },
    /// A computation produced a non-finite value (a bug or an unstable parameter).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// A filter's signal became non-finite at a node (a vertex, or a face
    /// for normal filtering): the schedule is unstable for the operator.
    #[error("numerical failure: node {node} became non-finite; the schedule is unstable for this operator")]
    NonFiniteNode {
        /// The first node, in the order the filter ran on.
        node: usize,
    },
    /// The run was stopped from outside ([`crate::cancel`]): cancelled, or
    /// past its time budget.
    #[error("stopped: {0}")]
    Cancelled(String),
    /// Knobs of a request that do not combine, or a value out of range
    /// ([`crate::denoise::DenoiseRequest`]); the message names the knobs
    /// so that each front end can spell them its own way.
    #[error("{0}")]
    Request(#[from] RequestError),
}

/// Why a request cannot be resolved, naming its knobs in braces
/// (`"{normal_mu} applies to {normal_filter} taubin only"`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RequestError {
    /// The knob at fault (the first named).
    pub knob: &'static str,
    template: String,
}

impl RequestError {
    /// An error about `knob`, its message `template` naming knobs in
    /// braces.
    pub fn new(knob: &'static str, template: impl Into<String>) -> Self {
        Self {
            knob,
            template: template.into(),
        }
    }

    /// The message with each `{knob}` written by `spell` (the CLI:
    /// `--normal-mu`; Python: `normal_mu`).
    pub fn spelled(&self, spell: impl Fn(&str) -> String) -> String {
        spell_template(&self.template, spell)
    }
}

/// `template` with each knob named in braces (`{normal_mu}`) written as
/// `spell` spells it: the one spelling of knob names in errors and help
/// lines, per front end.
pub fn spell_template(template: &str, spell: impl Fn(&str) -> String) -> String {
    let mut out = String::with_capacity(template.len());
    let mut rest = template;
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        match rest[open..].find('}') {
            Some(close) => {
                out.push_str(&spell(&rest[open + 1..open + close]));
                rest = &rest[open + close + 1..];
            }
            None => {
                out.push_str(&rest[open..]);
                rest = "";
            }
        }
    }
    out.push_str(rest);
    out
}

impl std::fmt::Display for RequestError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.spelled(str::to_string))
    }
}

impl std::error::Error for RequestError {}

/// Result with the library's [`Error`](enum@Error).
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Shorthand to build an [`Error::InvalidParameter`].
pub(crate) fn invalid(name: &'static str, reason: impl Into<String>) -> Error {
    Error::InvalidParameter {
        name,
        reason: reason.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::Num;

    #[test]
    fn numbers_in_messages_stay_short() {
        let shown = |v: f64| Num(v).to_string();
        assert_eq!(shown(-1e300), "-1e300");
        assert_eq!(shown(2.5e-9), "2.5e-9");
        assert_eq!(shown(0.6307), "0.6307");
        assert_eq!(shown(-0.6732), "-0.6732");
        assert_eq!(shown(1234.5), "1234.5");
        assert_eq!(shown(0.0), "0");
        assert_eq!(shown(f64::NAN), "NaN");
        assert_eq!(shown(f64::NEG_INFINITY), "-inf");
    }
}
