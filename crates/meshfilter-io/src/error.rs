//! Errors of the file readers and writers.
//!
//! Every parse error says where (file, line for text formats or byte offset for
//! binary ones), what was expected and what was found, in one line:
//! `bunny.ply: byte 1234: expected 3 more bytes of vertex 17, found end of file`.

use meshfilter::MeshError;
use std::fmt;
use std::path::PathBuf;

/// Where in a file a problem was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum At {
    /// 1-based line number of a text file.
    Line(usize),
    /// 0-based byte offset in a binary file.
    Byte(u64),
    /// A place in a glTF JSON document: `accessors[3]` (`array`,
    /// `index`), `meshes[0].primitives[1]` (with `inner`); the document
    /// itself when `array` is empty.
    Json {
        /// Top-level array (`accessors`, `meshes`, ...).
        array: &'static str,
        /// Index in it.
        index: u32,
        /// A nested array and index (`primitives`, 1).
        inner: Option<(&'static str, u32)>,
    },
}

impl fmt::Display for At {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            At::Line(l) => write!(f, "line {l}"),
            At::Byte(b) => write!(f, "byte {b}"),
            At::Json { array: "", .. } => f.write_str("the JSON document"),
            At::Json {
                array,
                index,
                inner,
            } => {
                write!(f, "{array}[{index}]")?;
                match inner {
                    Some((name, i)) => write!(f, ".{name}[{i}]"),
                    None => Ok(()),
                }
            }
        }
    }
}

/// A problem in a file's content, before the path is attached.
#[derive(Debug, Clone, PartialEq)]
pub enum FormatError {
    /// The content does not follow the format.
    Syntax {
        /// Location.
        at: At,
        /// What the reader expected.
        expected: String,
        /// What it found.
        found: String,
    },
    /// The content parses but does not make a valid mesh.
    Mesh {
        /// Location, when the reader knows it.
        at: Option<At>,
        /// The mesh validation error.
        source: MeshError,
    },
    /// A valid file using a feature this reader does not support.
    Unsupported {
        /// Location.
        at: At,
        /// What is not supported.
        what: String,
    },
}

impl FormatError {
    pub(crate) fn syntax(at: At, expected: impl Into<String>, found: impl Into<String>) -> Self {
        FormatError::Syntax {
            at,
            expected: expected.into(),
            found: found.into(),
        }
    }
}

impl fmt::Display for FormatError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FormatError::Syntax {
                at,
                expected,
                found,
            } => write!(f, "{at}: expected {expected}, found {found}"),
            FormatError::Mesh {
                at: Some(at),
                source,
            } => write!(f, "{at}: {source}"),
            FormatError::Mesh { at: None, source } => write!(f, "{source}"),
            FormatError::Unsupported { at, what } => write!(f, "{at}: {what} is not supported"),
        }
    }
}

/// What went wrong, without the path.
#[derive(Debug)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The operating system refused (missing file, permissions, disk full).
    Io(std::io::Error),
    /// The file's content is malformed.
    Format(FormatError),
    /// The format could not be determined or is not known.
    UnknownFormat(String),
    /// The mesh cannot be written in this format.
    CannotWrite(String),
}

/// An I/O error with the file it concerns.
#[derive(Debug)]
pub struct Error {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub kind: ErrorKind,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = self.path.display();
        match &self.kind {
            ErrorKind::Io(e) => write!(f, "{p}: {e}"),
            ErrorKind::Format(e) => write!(f, "{p}: {e}"),
            ErrorKind::UnknownFormat(s) => write!(f, "{p}: {s}"),
            ErrorKind::CannotWrite(s) => write!(f, "{p}: {s}"),
        }
    }
}

/// The message already contains the operating system's reason, so no
/// `source` is reported: error chains (`{:#}` in anyhow) would repeat it.
/// The `std::io::Error` itself stays available in [`Error::kind`].
impl std::error::Error for Error {}

/// Shows a token from a file safely: printable, quoted, at most 40 bytes.
pub(crate) fn show(token: &[u8]) -> String {
    if token.is_empty() {
        return "an empty field".into();
    }
    let s = String::from_utf8_lossy(&token[..token.len().min(40)]);
    let s: String = s
        .chars()
        .map(|c| if c.is_control() { '?' } else { c })
        .collect();
    if token.len() > 40 {
        format!("\"{s}…\"")
    } else {
        format!("\"{s}\"")
    }
}
