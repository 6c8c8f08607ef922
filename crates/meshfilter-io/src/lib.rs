//! # meshfilter-io
//!
//! Reading and writing meshes for meshfilter: OBJ, PLY (ascii, binary little-
//! and big-endian), OFF and STL (ascii and binary).
//!
//! * Vertex and face order are kept exactly, and coordinates are written in
//!   shortest round-trip form (text) or as `f64` (binary PLY), so a mesh read
//!   back is bit-identical. Binary STL is the one lossy target (`f32`).
//! * Every error names the file, the line (text) or byte offset (binary),
//!   what was expected and what was found.
//! * Writes are atomic: the data goes to a temporary file in the destination
//!   folder, which is then renamed over the destination.
//!
//! ```no_run
//! use meshfilter_io::{read_mesh, write_mesh, WriteOptions};
//! let input = read_mesh("bunny.obj".as_ref(), None)?;
//! write_mesh("bunny.ply".as_ref(), &input.mesh, &WriteOptions::default())?;
//! # Ok::<(), meshfilter_io::Error>(())
//! ```

pub mod error;
pub mod gltf;
mod gzip;
pub mod obj;
pub mod off;
pub mod ply;
pub mod stl;
mod text;

mod atomic;
pub use atomic::{check_writable, remove_temporary_files, stage_atomic, write_atomic, Staged};
pub use error::{At, Error, ErrorKind, FormatError};
pub use gzip::{gunzip, gunzip_within, gzip, is_gzip, ReadLimits, MAX_GZIP_RATIO};

use meshfilter::glam::DVec3;
use meshfilter::Mesh;
use std::path::Path;

/// A mesh file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// Stanford PLY.
    Ply,
    /// Object File Format.
    Off,
    /// Stereolithography.
    Stl,
    /// glTF 2.0 JSON (`.gltf`).
    Gltf,
    /// glTF 2.0 binary container (`.glb`).
    Glb,
}

impl Format {
    /// The format named by a file's extension (case-insensitive); for a
    /// gzip-compressed file (`.obj.gz`) the extension before `.gz`.
    pub fn from_path(path: &Path) -> Option<Self> {
        let path = match is_gzip(path) {
            true => Path::new(path.file_stem()?),
            false => path,
        };
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Self::from_name(&ext)
    }

    /// The format with this name or extension: `obj`, `ply`, `off`, `stl`.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name.to_ascii_lowercase().as_str() {
            "obj" => Format::Obj,
            "ply" => Format::Ply,
            "off" => Format::Off,
            "stl" => Format::Stl,
            "gltf" => Format::Gltf,
            "glb" => Format::Glb,
            _ => return None,
        })
    }

    /// The usual extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Obj => "obj",
            Format::Ply => "ply",
            Format::Off => "off",
            Format::Stl => "stl",
            Format::Gltf => "gltf",
            Format::Glb => "glb",
        }
    }
}

/// A mesh read from a file, with what else the file carried.
#[derive(Debug, Clone)]
pub struct MeshFile {
    /// The mesh.
    pub mesh: Mesh,
    /// Per-face normals stored in the file (PLY face `nx ny nz`), if any.
    pub face_normals: Option<Vec<DVec3>>,
    /// Things the reader changed or skipped that the user should know.
    pub warnings: Vec<String>,
    /// The format the file was read as.
    pub format: Format,
    /// The file's own contents when it holds more than the mesh (an OBJ's
    /// texture coordinates, normals, groups, materials; a binary PLY's
    /// vertex colours, other properties and elements): pass it in
    /// [`WriteOptions::layout`] to write a filtered mesh with all of it.
    pub layout: Option<Layout>,
    /// What a PLY file holds beyond positions, faces and face normals
    /// ("vertex red", "element edge"): lost when the mesh is written
    /// without its `layout`.
    pub skipped: Vec<String>,
}

/// A file's own contents, to write a filtered mesh back into (see
/// [`MeshFile::layout`]).
#[derive(Debug, Clone)]
pub enum Layout {
    /// An OBJ file's text.
    Obj(obj::ObjLayout),
    /// A PLY file's bytes.
    Ply(ply::PlyLayout),
    /// A glTF document and its buffers.
    Gltf(gltf::GltfLayout),
}

impl Layout {
    /// The format the layout writes.
    pub fn format(&self) -> Format {
        match self {
            Layout::Obj(_) => Format::Obj,
            Layout::Ply(_) => Format::Ply,
            Layout::Gltf(l) if l.is_binary() => Format::Glb,
            Layout::Gltf(_) => Format::Gltf,
        }
    }

    /// True when `mesh` has the layout's vertex and face counts.
    pub fn fits(&self, mesh: &Mesh) -> bool {
        match self {
            Layout::Obj(l) => l.fits(mesh),
            Layout::Ply(l) => l.fits(mesh),
            Layout::Gltf(l) => l.fits(mesh),
        }
    }

    /// True when the file has vertex normals, which a layout writes back
    /// unchanged (and so no longer matching moved vertices).
    pub fn has_vertex_normals(&self) -> bool {
        match self {
            Layout::Obj(l) => l.has_normals(),
            Layout::Ply(l) => l.has_vertex_normals(),
            Layout::Gltf(l) => l.has_vertex_normals(),
        }
    }

    /// True when a result written as `format` with `encoding` can be
    /// written in this layout: the same format, and for PLY the same
    /// encoding (or the default, which then keeps the file's).
    pub fn usable_for(&self, format: Option<Format>, encoding: Encoding) -> bool {
        if Some(self.format()) != format {
            return false;
        }
        match (self, encoding) {
            (Layout::Ply(_), Encoding::Default) | (Layout::Obj(_) | Layout::Gltf(_), _) => true,
            (Layout::Ply(l), Encoding::Ascii) => l.is_ascii(),
            (Layout::Ply(l), Encoding::Binary) => !l.is_ascii(),
        }
    }
}

/// The formats meshfilter reads and writes, as a user types them.
pub const SUPPORTED: &str =
    ".obj, .ply, .off, .stl, .gltf and .glb, each also gzip-compressed (.obj.gz, ...)";

/// Why `path`'s extension names no format: "format .xyz is not supported"
/// or "no extension", and the list of what is.
pub fn unsupported_extension(path: &Path) -> String {
    let inner = if is_gzip(path) {
        path.file_stem().map(Path::new)
    } else {
        Some(path)
    };
    match inner.and_then(|p| p.extension()) {
        Some(ext) => format!(
            "format .{} is not supported: meshfilter reads and writes {SUPPORTED}",
            ext.to_string_lossy()
        ),
        None => format!(
            "the name has no extension to tell the format: meshfilter reads and writes {SUPPORTED}"
        ),
    }
}

fn resolve_format(path: &Path, format: Option<Format>) -> Result<Format, Error> {
    format
        .or_else(|| Format::from_path(path))
        .ok_or_else(|| Error {
            path: path.to_path_buf(),
            kind: ErrorKind::UnknownFormat(format!(
                "{} (or name the format)",
                unsupported_extension(path)
            )),
        })
}

/// Reads a mesh from `path`, in `format` or the one its extension names.
///
/// # Errors
/// [`Error`] with the path and the line or byte of the problem.
pub fn read_mesh(path: &Path, format: Option<Format>) -> Result<MeshFile, Error> {
    read_mesh_with(path, format, &ReadLimits::default())
}

/// [`read_mesh`] holding at most what `limits` allow: the file, its
/// decompressed content and a glTF file's buffer files together.
///
/// # Errors
/// As [`read_mesh`]; an [`ErrorKind::Io`] error when the data exceed the
/// limit (before they are read, where the size is known).
pub fn read_mesh_with(
    path: &Path,
    format: Option<Format>,
    limits: &ReadLimits,
) -> Result<MeshFile, Error> {
    let (bytes, format) = read_file(path, format, limits)?;
    let remaining = ReadLimits {
        max_bytes: limits
            .max_bytes
            .map(|max| max.saturating_sub(bytes.len() as u64)),
    };
    parse_with(
        std::borrow::Cow::Owned(bytes),
        format,
        path.parent(),
        &remaining,
    )
    .map_err(|e| Error {
        path: path.to_path_buf(),
        kind: ErrorKind::Format(e),
    })
}

/// A file's bytes (decompressed when gzip) and its format. The file is
/// read first: a missing file or a directory is reported as such, not as a
/// name without a known extension.
fn read_file(
    path: &Path,
    format: Option<Format>,
    limits: &ReadLimits,
) -> Result<(Vec<u8>, Format), Error> {
    let io = |e: std::io::Error| Error {
        path: path.to_path_buf(),
        kind: ErrorKind::Io(e),
    };
    let bytes = read_bounded(path, limits.max_bytes).map_err(io)?;
    let format = resolve_format(path, format)?;
    let bytes = if is_gzip(path) {
        gunzip_within(&bytes, limits)
            .map_err(|s| io(std::io::Error::new(std::io::ErrorKind::InvalidData, s)))?
    } else {
        bytes
    };
    Ok((bytes, format))
}

/// Reads a whole file, refusing more than `max` bytes (a regular file's
/// size is known before reading; a pipe or device is read up to the
/// limit).
fn read_bounded(path: &Path, max: Option<u64>) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let Some(max) = max else {
        return std::fs::read(path);
    };
    let too_large = || {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than the memory limit of {max} bytes (--max-memory SIZE raises it)"),
        )
    };
    let file = std::fs::File::open(path)?;
    let meta = file.metadata()?;
    if meta.is_file() && meta.len() > max {
        return Err(too_large());
    }
    let mut bytes = Vec::with_capacity(if meta.is_file() {
        meta.len() as usize
    } else {
        0
    });
    file.take(max.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Err(too_large());
    }
    Ok(bytes)
}

/// The per-vertex normals stored in a PLY file (`vertex` properties `nx ny
/// nz`, gzip-compressed or not), or `None` when the file has none or is
/// not a PLY file (the other formats' normals are per corner or absent).
///
/// # Errors
/// As [`read_mesh`]: the file cannot be read or is malformed.
pub fn read_vertex_normals(path: &Path) -> Result<Option<Vec<DVec3>>, Error> {
    let (bytes, format) = read_file(path, None, &ReadLimits::default())?;
    if format != Format::Ply {
        return Ok(None);
    }
    ply::read_vertex_normals(&bytes).map_err(|e| Error {
        path: path.to_path_buf(),
        kind: ErrorKind::Format(e),
    })
}

/// Parses a mesh from bytes in a known format.
///
/// Shapes: `bytes` is a whole file.
///
/// # Errors
/// [`FormatError`] with the line or byte of the problem.
pub fn parse_mesh(bytes: &[u8], format: Format) -> Result<MeshFile, FormatError> {
    parse_with(
        std::borrow::Cow::Borrowed(bytes),
        format,
        None,
        &ReadLimits::default(),
    )
}

/// [`parse_mesh`]; a layout takes the bytes, moved when they are owned
/// (a file read whole) rather than copied. `folder` is where a `.gltf`
/// file's other buffer files are; `limits` bound what they may add.
fn parse_with(
    bytes: std::borrow::Cow<'_, [u8]>,
    format: Format,
    folder: Option<&Path>,
    limits: &ReadLimits,
) -> Result<MeshFile, FormatError> {
    let mut warnings = Vec::new();
    let mut layout = None;
    let mut skipped = Vec::new();
    let (mesh, face_normals) = match format {
        Format::Obj => {
            let (mesh, obj) = obj::read_layout_without_source(&bytes)?;
            layout = obj.map(Layout::Obj);
            (mesh, None)
        }
        Format::Off => (off::read(&bytes)?, None),
        Format::Ply => {
            let c = ply::read_layout_without_source(&bytes)?;
            skipped = c.skipped;
            layout = c.layout.map(Layout::Ply);
            (c.mesh, c.face_normals)
        }
        Format::Stl => {
            let c = stl::read(&bytes)?;
            if c.dropped_triangles > 0 {
                warnings.push(format!(
                    "dropped {} triangles whose corners coincide after merging vertices",
                    c.dropped_triangles
                ));
            }
            (c.mesh, None)
        }
        Format::Gltf | Format::Glb => {
            let folder = folder.map(|f| {
                if f.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    f
                }
            });
            let c = gltf::read_within(&bytes, folder, limits)?;
            warnings = c.warnings;
            layout = Some(Layout::Gltf(c.layout));
            (c.mesh, None)
        }
    };
    let layout = layout.map(|l| match l {
        Layout::Obj(l) => Layout::Obj(l.with_source(bytes.into_owned())),
        Layout::Ply(l) => Layout::Ply(l.with_source(bytes.into_owned())),
        Layout::Gltf(l) => Layout::Gltf(l),
    });
    Ok(MeshFile {
        mesh,
        face_normals,
        warnings,
        format,
        layout,
        skipped,
    })
}

/// Text or binary encoding, for the formats that have both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Encoding {
    /// The format's default: binary for PLY and STL.
    #[default]
    Default,
    /// Text.
    Ascii,
    /// Binary.
    Binary,
}

/// How to write a mesh (default: the format from the extension, its
/// default encoding, no face normals, no layout).
#[derive(Debug, Clone, Default)]
#[non_exhaustive]
pub struct WriteOptions<'a> {
    /// Format; `None` takes it from the extension.
    pub format: Option<Format>,
    /// Text or binary (PLY, STL).
    pub encoding: Encoding,
    /// Per-face normals to store (PLY only: face properties `nx ny nz`).
    pub face_normals: Option<&'a [DVec3]>,
    /// Write into the layout of the file the mesh was read from (all else
    /// it holds kept, the coordinates replaced): the format must be the
    /// layout's, and the mesh must fit it ([`Layout::fits`]).
    pub layout: Option<&'a Layout>,
}

impl<'a> WriteOptions<'a> {
    /// Writes this format, whatever the extension.
    pub fn with_format(mut self, format: Format) -> Self {
        self.format = Some(format);
        self
    }

    /// Writes text or binary (PLY, STL).
    pub fn with_encoding(mut self, encoding: Encoding) -> Self {
        self.encoding = encoding;
        self
    }

    /// Stores per-face normals (PLY only).
    pub fn with_face_normals(mut self, normals: &'a [DVec3]) -> Self {
        self.face_normals = Some(normals);
        self
    }

    /// Writes into the layout of the file the mesh was read from.
    pub fn with_layout(mut self, layout: &'a Layout) -> Self {
        self.layout = Some(layout);
        self
    }
}

/// Serialises a mesh to bytes.
///
/// # Errors
/// [`ErrorKind::CannotWrite`] when the format cannot hold what is asked
/// (face normals outside PLY, a binary OBJ).
pub fn serialize_mesh(
    mesh: &Mesh,
    format: Format,
    options: &WriteOptions,
) -> Result<Vec<u8>, String> {
    let binary = options.encoding != Encoding::Ascii;
    if options.face_normals.is_some() && format != Format::Ply {
        return Err("face normals can only be stored in PLY files".into());
    }
    if let Some(n) = options.face_normals {
        if n.len() != mesh.face_count() {
            return Err(format!(
                "{} face normals for {} faces",
                n.len(),
                mesh.face_count()
            ));
        }
    }
    if let Some(layout) = options.layout {
        if layout.format() != format {
            return Err(format!(
                "the input's {} layout cannot be written as {}",
                layout.format().extension().to_uppercase(),
                format.extension().to_uppercase()
            ));
        }
        if !layout.fits(mesh) {
            return Err("the mesh does not fit the layout it was given".into());
        }
        if let Layout::Ply(l) = layout {
            if l.stores_f32() {
                check_f32_range(mesh, "this PLY file's 32-bit float x, y, z (write ascii PLY to keep 64-bit coordinates)")?;
            }
        }
        if let Layout::Gltf(_) = layout {
            check_f32_range(mesh, "glTF's 32-bit float positions")?;
        }
        return Ok(match layout {
            Layout::Obj(l) => obj::write_in_layout(mesh, l),
            Layout::Ply(l) => ply::write_in_layout(mesh, l),
            Layout::Gltf(l) => gltf::write_in_layout(mesh, l),
        });
    }
    Ok(match format {
        Format::Obj | Format::Off | Format::Gltf if options.encoding == Encoding::Binary => {
            return Err(format!(
                "{} has no binary encoding",
                format.extension().to_uppercase()
            ))
        }
        Format::Obj => obj::write(mesh),
        Format::Off => off::write(mesh),
        Format::Ply => ply::write(mesh, binary, options.face_normals),
        Format::Stl => {
            if binary {
                check_f32_range(mesh, "binary STL's 32-bit floats (write ascii STL, PLY, OBJ or OFF to keep 64-bit coordinates)")?;
            }
            stl::write(mesh, binary)
        }
        Format::Gltf | Format::Glb => {
            check_f32_range(mesh, "glTF's 32-bit float positions")?;
            gltf::write(mesh, format == Format::Glb)
        }
    })
}

/// Refuses a mesh with a coordinate that a 32-bit float cannot hold (it
/// would be written as ±inf), naming the first such vertex, the value and
/// `target`, the type that cannot hold it.
fn check_f32_range(mesh: &Mesh, target: &str) -> Result<(), String> {
    let beyond = mesh.positions().iter().enumerate().find_map(|(v, p)| {
        p.to_array()
            .into_iter()
            .find(|c| !(*c as f32).is_finite())
            .map(|c| (v, c))
    });
    match beyond {
        None => Ok(()),
        Some((v, c)) => Err(format!(
            "vertex {v}: coordinate {c:e} is beyond the range ±{:e} of {target}",
            f32::MAX
        )),
    }
}

/// Writes a mesh to `path` atomically (temporary file + rename).
///
/// # Errors
/// [`Error`] naming the path: unknown format, unwritable folder, disk full.
pub fn write_mesh(path: &Path, mesh: &Mesh, options: &WriteOptions) -> Result<(), Error> {
    stage_mesh(path, mesh, options)?.commit()
}

/// [`write_mesh`] up to the rename: the file complete and synced under a
/// temporary name, put in place by [`Staged::commit`] (dropped, it is
/// removed: [`stage_atomic`]).
///
/// # Errors
/// As [`write_mesh`].
pub fn stage_mesh(path: &Path, mesh: &Mesh, options: &WriteOptions) -> Result<Staged, Error> {
    let format = resolve_format(path, options.format)?;
    let bytes = serialize_mesh(mesh, format, options).map_err(|s| Error {
        path: path.to_path_buf(),
        kind: ErrorKind::CannotWrite(s),
    })?;
    if is_gzip(path) {
        return stage_atomic(path, &gzip(&bytes));
    }
    stage_atomic(path, &bytes)
}
