//! Stanford PLY: ascii, binary little-endian and binary big-endian.
//!
//! Reads the `vertex` element's `x y z` (any numeric type; float and double
//! in practice) and the `face` element's `vertex_indices` (or
//! `vertex_index`) list with any integer count and index types. Other
//! properties and elements are skipped; per-face `nx ny nz`, when present,
//! are returned as face normals (the form `meshfilter normals` writes).
//! Written by hand rather than with `ply-rs-bw` so that errors carry the
//! line or byte offset and element number, and the binary paths are a
//! straight pass over the buffer.

use crate::error::{show, At, FormatError};
use crate::text::{parse_int, write_f64, write_point};
use meshfilter::glam::DVec3;
use meshfilter::{Mesh, MeshError};
use rayon::prelude::*;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &[u8]) -> Option<Self> {
        Some(match name {
            b"char" | b"int8" => Scalar::I8,
            b"uchar" | b"uint8" => Scalar::U8,
            b"short" | b"int16" => Scalar::I16,
            b"ushort" | b"uint16" => Scalar::U16,
            b"int" | b"int32" => Scalar::I32,
            b"uint" | b"uint32" => Scalar::U32,
            b"float" | b"float32" => Scalar::F32,
            b"double" | b"float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// Decodes one value from exactly `self.size()` bytes.
    #[inline]
    fn decode(self, b: &[u8], big: bool) -> f64 {
        macro_rules! get {
            ($t:ty, $n:expr) => {{
                let a: [u8; $n] = b[..$n].try_into().unwrap();
                (if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }) as f64
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => get!(i16, 2),
            Scalar::U16 => get!(u16, 2),
            Scalar::I32 => get!(i32, 4),
            Scalar::U32 => get!(u32, 4),
            Scalar::F32 => get!(f32, 4),
            Scalar::F64 => get!(f64, 8),
        }
    }

    #[inline]
    fn decode_int(self, b: &[u8], big: bool) -> i64 {
        macro_rules! get {
            ($t:ty, $n:expr) => {{
                let a: [u8; $n] = b[..$n].try_into().unwrap();
                (if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }) as i64
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as i64,
            Scalar::U8 => b[0] as i64,
            Scalar::I16 => get!(i16, 2),
            Scalar::U16 => get!(u16, 2),
            Scalar::I32 => get!(i32, 4),
            Scalar::U32 => get!(u32, 4),
            // Not reached: list counts and indices are checked to be integers.
            Scalar::F32 | Scalar::F64 => self.decode(b, big) as i64,
        }
    }
}

#[derive(Debug, Clone)]
enum Property {
    Scalar(Scalar, Vec<u8>),
    List(Scalar, Scalar, Vec<u8>),
}

impl Property {
    fn name(&self) -> &[u8] {
        match self {
            Property::Scalar(_, n) | Property::List(_, _, n) => n,
        }
    }
}

#[derive(Debug, Clone)]
struct Element {
    name: Vec<u8>,
    count: usize,
    props: Vec<Property>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Binary { big: bool },
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset where the body starts.
    body: usize,
    /// Line number of the first body line (ascii).
    body_line: usize,
}

fn parse_header(bytes: &[u8]) -> Result<Header, FormatError> {
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        line_no += 1;
        if pos >= bytes.len() {
            let expected = if line_no == 1 {
                "\"ply\""
            } else {
                "end_header"
            };
            let found = if bytes.is_empty() {
                "an empty file"
            } else {
                "end of file"
            };
            return Err(FormatError::syntax(At::Line(line_no), expected, found));
        }
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |e| pos + e);
        let raw = &bytes[pos..end];
        let line = raw.strip_suffix(b"\r").unwrap_or(raw);
        pos = (end + 1).min(bytes.len().max(end + 1));
        let mut toks = line
            .split(|b| *b == b' ' || *b == b'\t')
            .filter(|t| !t.is_empty());
        let kw = toks.next().unwrap_or(b"");
        let at = At::Line(line_no);
        if line_no == 1 {
            if line != b"ply" {
                return Err(FormatError::syntax(at, "\"ply\"", show(line)));
            }
            continue;
        }
        match kw {
            b"format" => {
                let f = toks.next().unwrap_or(b"");
                encoding = Some(match f {
                    b"ascii" => Encoding::Ascii,
                    b"binary_little_endian" => Encoding::Binary { big: false },
                    b"binary_big_endian" => Encoding::Binary { big: true },
                    _ => {
                        return Err(FormatError::syntax(
                            at,
                            "ascii, binary_little_endian or binary_big_endian",
                            show(f),
                        ))
                    }
                });
            }
            b"comment" | b"obj_info" | b"" => {}
            b"element" => {
                let name = toks
                    .next()
                    .ok_or_else(|| FormatError::syntax(at, "an element name", "end of line"))?;
                let count = toks
                    .next()
                    .and_then(parse_int)
                    .filter(|&c| c >= 0)
                    .ok_or_else(|| FormatError::syntax(at, "an element count", show(line)))?;
                elements.push(Element {
                    name: name.to_vec(),
                    count: count as usize,
                    props: Vec::new(),
                });
            }
            b"property" => {
                let el = elements.last_mut().ok_or_else(|| {
                    FormatError::syntax(at, "an element before its properties", show(line))
                })?;
                let t = toks.next().unwrap_or(b"");
                let prop = if t == b"list" {
                    let ct = toks
                        .next()
                        .and_then(Scalar::parse)
                        .filter(|s| s.is_integer());
                    let it = toks.next().and_then(Scalar::parse);
                    let name = toks.next();
                    match (ct, it, name) {
                        (Some(ct), Some(it), Some(name)) => Property::List(ct, it, name.to_vec()),
                        _ => {
                            return Err(FormatError::syntax(
                                at,
                                "property list <integer type> <type> <name>",
                                show(line),
                            ))
                        }
                    }
                } else {
                    match (Scalar::parse(t), toks.next()) {
                        (Some(s), Some(name)) => Property::Scalar(s, name.to_vec()),
                        _ => {
                            return Err(FormatError::syntax(
                                at,
                                "property <type> <name>",
                                show(line),
                            ))
                        }
                    }
                };
                el.props.push(prop);
            }
            b"end_header" => break,
            _ => return Err(FormatError::syntax(at, "a header keyword", show(line))),
        }
    }
    let encoding = encoding.ok_or_else(|| {
        FormatError::syntax(At::Line(2), "a format line", "none before end_header")
    })?;
    Ok(Header {
        encoding,
        elements,
        body: pos,
        body_line: line_no + 1,
    })
}

/// What the reader takes from each property of an element.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    Skip,
    Coord(usize),
    Normal(usize),
    Indices,
}

/// Parsed content: mesh plus optional per-face normals.
pub struct PlyContent {
    /// The mesh.
    pub mesh: Mesh,
    /// Per-face `nx ny nz`, when the file has them.
    pub face_normals: Option<Vec<DVec3>>,
    /// What the file holds beyond positions, faces and face normals
    /// ("vertex red", "face flags", "element edge"), in header order
    /// (kept by `layout`, when there is one and it is used).
    pub skipped: Vec<String>,
    /// The file's own bytes, when it is binary and its vertices carry more
    /// than x, y, z (colours, quality, normals): see [`write_in_layout`].
    pub layout: Option<PlyLayout>,
}

/// Where a binary PLY's fixed-size vertex records and their x, y, z are.
#[derive(Debug, Clone, Copy)]
struct VertexBlock {
    start: usize,
    stride: usize,
    offsets: [usize; 3],
    types: [Scalar; 3],
    big: bool,
}

/// A binary PLY file's own bytes, kept so that a filtered mesh can be
/// written back with every other property and element of the file
/// (colours, quality, texture coordinates, edges): only the x, y, z of
/// each vertex are replaced, in the file's own type (a `float` file stays
/// `float`).
#[derive(Debug, Clone)]
pub struct PlyLayout {
    source: Vec<u8>,
    block: VertexBlock,
    vertices: usize,
    faces: usize,
    has_vertex_normals: bool,
}

impl PlyLayout {
    /// True when `mesh` has the layout's vertex and face counts.
    pub fn fits(&self, mesh: &Mesh) -> bool {
        mesh.vertex_count() == self.vertices && mesh.face_count() == self.faces
    }

    /// The layout with the bytes it was read from.
    pub(crate) fn with_source(self, source: Vec<u8>) -> Self {
        Self { source, ..self }
    }

    /// True when the vertices carry normals (`nx ny nz`): written back as
    /// they are, they no longer match moved vertices.
    pub fn has_vertex_normals(&self) -> bool {
        self.has_vertex_normals
    }
}

/// The file's bytes with each vertex's x, y, z replaced by `mesh`'s
/// positions, in the file's types and byte order.
///
/// # Panics
/// When the layout does not fit the mesh ([`PlyLayout::fits`]).
pub fn write_in_layout(mesh: &Mesh, layout: &PlyLayout) -> Vec<u8> {
    assert!(layout.fits(mesh), "the mesh does not fit the PLY layout");
    let b = layout.block;
    let mut out = layout.source.clone();
    let records = &mut out[b.start..b.start + b.stride * layout.vertices];
    records
        .par_chunks_exact_mut(b.stride.max(1))
        .zip(mesh.positions().par_iter())
        .with_min_len(4096)
        .for_each(|(rec, p)| {
            for (a, v) in p.to_array().into_iter().enumerate() {
                let at = &mut rec[b.offsets[a]..];
                match (b.types[a], b.big) {
                    (Scalar::F32, false) => at[..4].copy_from_slice(&(v as f32).to_le_bytes()),
                    (Scalar::F32, true) => at[..4].copy_from_slice(&(v as f32).to_be_bytes()),
                    (_, false) => at[..8].copy_from_slice(&v.to_le_bytes()),
                    (_, true) => at[..8].copy_from_slice(&v.to_be_bytes()),
                }
            }
        });
    out
}

/// Parses a PLY file's bytes.
pub fn read(bytes: &[u8]) -> Result<PlyContent, FormatError> {
    let mut content = read_layout_without_source(bytes)?;
    content.layout = content.layout.map(|l| l.with_source(bytes.to_vec()));
    Ok(content)
}

/// [`read`] with the layout's bytes left empty, for a caller that owns the
/// file's bytes and moves them in ([`PlyLayout::with_source`]).
pub(crate) fn read_layout_without_source(bytes: &[u8]) -> Result<PlyContent, FormatError> {
    let header = parse_header(bytes)?;
    let vertex_el = header
        .elements
        .iter()
        .position(|e| e.name == b"vertex")
        .ok_or_else(|| {
            FormatError::syntax(At::Line(2), "an element vertex", "none in the header")
        })?;
    for e in &header.elements {
        if e.name == b"tristrips" {
            return Err(FormatError::Unsupported {
                at: At::Line(2),
                what: "element tristrips".into(),
            });
        }
    }
    // Roles of each element's properties.
    let roles: Vec<Vec<Role>> = header
        .elements
        .iter()
        .map(|e| {
            e.props
                .iter()
                .map(|p| match (e.name.as_slice(), p) {
                    (b"vertex", Property::Scalar(_, n)) => match n.as_slice() {
                        b"x" => Role::Coord(0),
                        b"y" => Role::Coord(1),
                        b"z" => Role::Coord(2),
                        _ => Role::Skip,
                    },
                    (b"face", Property::List(_, it, n))
                        if (n == b"vertex_indices" || n == b"vertex_index") && it.is_integer() =>
                    {
                        Role::Indices
                    }
                    (b"face", Property::Scalar(_, n)) => match n.as_slice() {
                        b"nx" => Role::Normal(0),
                        b"ny" => Role::Normal(1),
                        b"nz" => Role::Normal(2),
                        _ => Role::Skip,
                    },
                    _ => Role::Skip,
                })
                .collect()
        })
        .collect();
    for axis in 0..3 {
        if !roles[vertex_el].contains(&Role::Coord(axis)) {
            return Err(FormatError::syntax(
                At::Line(2),
                format!("a vertex property {}", ["x", "y", "z"][axis]),
                "none in the header",
            ));
        }
    }
    let face_el = header.elements.iter().position(|e| e.name == b"face");
    if let Some(f) = face_el {
        if !roles[f].contains(&Role::Indices) {
            return Err(FormatError::syntax(
                At::Line(2),
                "a face property list vertex_indices with an integer index type",
                "none in the header",
            ));
        }
    }
    let has_normals = face_el.is_some_and(|f| (0..3).all(|a| roles[f].contains(&Role::Normal(a))));

    let face_count = face_el.map_or(0, |f| header.elements[f].count);
    let mut sink = Sink {
        vertex_block: None,
        positions: Vec::with_capacity(header.elements[vertex_el].count.min(1 << 26)),
        offsets: Vec::with_capacity(face_count.min(1 << 26) + 1),
        indices: Vec::with_capacity(3 * face_count.min(1 << 26)),
        normals: Vec::new(),
        want_normals: has_normals,
    };
    sink.offsets.push(0);
    match header.encoding {
        Encoding::Binary { big } => read_binary(bytes, &header, &roles, big, &mut sink)?,
        Encoding::Ascii => read_ascii(bytes, &header, &roles, &mut sink)?,
    }
    let mesh = Mesh::new(sink.positions, sink.offsets, sink.indices)
        .map_err(|source| FormatError::Mesh { at: None, source })?;
    let mut skipped = Vec::new();
    for (e, roles) in header.elements.iter().zip(&roles) {
        let name = String::from_utf8_lossy(&e.name);
        if e.count == 0 {
            continue;
        }
        if e.name != b"vertex" && e.name != b"face" {
            skipped.push(format!("element {name}"));
            continue;
        }
        for (p, role) in e.props.iter().zip(roles) {
            if *role == Role::Skip || (matches!(role, Role::Normal(_)) && !has_normals) {
                skipped.push(format!("{name} {}", String::from_utf8_lossy(p.name())));
            }
        }
    }
    // A binary file whose vertex records carry more than floating-point
    // x, y, z can be written back in its own layout.
    let layout = sink
        .vertex_block
        .filter(|b| b.types.iter().all(|t| !t.is_integer()))
        .filter(|_| !skipped.is_empty() && !has_normals)
        .map(|block| PlyLayout {
            source: Vec::new(),
            block,
            vertices: mesh.vertex_count(),
            faces: mesh.face_count(),
            has_vertex_normals: skipped.iter().any(|s| s == "vertex nx"),
        });
    Ok(PlyContent {
        mesh,
        face_normals: has_normals.then_some(sink.normals),
        skipped,
        layout,
    })
}

struct Sink {
    /// Where the vertex records are, when they have a fixed size (binary).
    vertex_block: Option<VertexBlock>,
    positions: Vec<DVec3>,
    offsets: Vec<u32>,
    indices: Vec<u32>,
    normals: Vec<DVec3>,
    want_normals: bool,
}

fn element_label(e: &Element, k: usize) -> String {
    format!("{} {k} (of {})", String::from_utf8_lossy(&e.name), e.count)
}

fn finish_face(sink: &mut Sink, face: usize, start: usize, at: At) -> Result<(), FormatError> {
    crate::obj::check_face(face, &sink.indices[start..], at)?;
    if sink.indices.len() > meshfilter::mesh::MAX_CORNERS {
        return Err(FormatError::Mesh {
            at: Some(at),
            source: MeshError::TooLarge {
                what: "face corners",
                count: sink.indices.len(),
                max: meshfilter::mesh::MAX_CORNERS,
            },
        });
    }
    sink.offsets.push(sink.indices.len() as u32);
    Ok(())
}

fn check_coord(v: f64, at: At, what: impl Fn() -> String) -> Result<f64, FormatError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(FormatError::syntax(
            at,
            format!("a finite {}", what()),
            format!("{v}"),
        ))
    }
}

fn read_binary(
    bytes: &[u8],
    header: &Header,
    roles: &[Vec<Role>],
    big: bool,
    sink: &mut Sink,
) -> Result<(), FormatError> {
    let mut pos = header.body;
    let truncated = |pos: usize, need: usize, what: String| {
        FormatError::syntax(
            At::Byte(pos as u64),
            format!("{need} more bytes of {what}"),
            format!(
                "end of file ({} bytes left)",
                bytes.len().saturating_sub(pos)
            ),
        )
    };
    for (ei, el) in header.elements.iter().enumerate() {
        let is_vertex = el.name == b"vertex";
        let is_face = el.name == b"face";
        let all_scalar = el.props.iter().all(|p| matches!(p, Property::Scalar(..)));
        if all_scalar {
            // Fixed-size records: one bounds check for the whole element.
            let stride: usize = el
                .props
                .iter()
                .map(|p| match p {
                    Property::Scalar(s, _) => s.size(),
                    Property::List(..) => 0,
                })
                .sum();
            let total = stride.saturating_mul(el.count);
            if bytes.len().saturating_sub(pos) < total {
                let done = (bytes.len() - pos) / stride.max(1);
                return Err(truncated(
                    pos + done * stride,
                    stride,
                    element_label(el, done),
                ));
            }
            if is_vertex {
                let mut offs = [0usize; 3];
                let mut tys = [Scalar::F32; 3];
                let mut o = 0;
                for (p, r) in el.props.iter().zip(&roles[ei]) {
                    if let (Role::Coord(a), Property::Scalar(s, _)) = (r, p) {
                        offs[*a] = o;
                        tys[*a] = *s;
                    }
                    if let Property::Scalar(s, _) = p {
                        o += s.size();
                    }
                }
                sink.vertex_block = Some(VertexBlock {
                    start: pos,
                    stride,
                    offsets: offs,
                    types: tys,
                    big,
                });
                let body = &bytes[pos..pos + total];
                let decode = |rec: &[u8]| {
                    DVec3::new(
                        tys[0].decode(&rec[offs[0]..], big),
                        tys[1].decode(&rec[offs[1]..], big),
                        tys[2].decode(&rec[offs[2]..], big),
                    )
                };
                sink.positions = body
                    .par_chunks_exact(stride.max(1))
                    .with_min_len(4096)
                    .map(decode)
                    .collect();
                if let Some(k) = sink.positions.iter().position(|p| !p.is_finite()) {
                    let c = sink.positions[k].to_array();
                    let a = (0..3).find(|&a| !c[a].is_finite()).unwrap_or(0);
                    return Err(check_coord(
                        c[a],
                        At::Byte((pos + k * stride + offs[a]) as u64),
                        || format!("{} coordinate of vertex {k}", ["x", "y", "z"][a]),
                    )
                    .unwrap_err());
                }
            }
            pos += total;
            continue;
        }
        if is_face && el.props.len() == 1 && !sink.want_normals {
            if let Property::List(ct, it, _) = el.props[0] {
                // Indices are checked here when the vertices came first (the
                // usual order), otherwise by the mesh validation afterwards.
                let vertices_first = header.elements[..ei].iter().any(|e| e.name == b"vertex");
                let limit = if vertices_first {
                    sink.positions.len() as i64
                } else {
                    u32::MAX as i64
                };
                pos = read_binary_faces(bytes, pos, el, (ct, it), big, limit, sink)?;
                continue;
            }
        }
        for k in 0..el.count {
            let start = sink.indices.len();
            let rec_start = pos;
            let mut normal = [0.0; 3];
            for (p, r) in el.props.iter().zip(&roles[ei]) {
                match p {
                    Property::Scalar(s, _) => {
                        if bytes.len() - pos < s.size() {
                            return Err(truncated(pos, s.size(), element_label(el, k)));
                        }
                        match r {
                            Role::Coord(a) if is_vertex => {
                                let v = s.decode(&bytes[pos..], big);
                                normal[*a] = check_coord(v, At::Byte(pos as u64), || {
                                    format!("coordinate of vertex {k}")
                                })?;
                            }
                            Role::Normal(a) => normal[*a] = s.decode(&bytes[pos..], big),
                            _ => {}
                        }
                        pos += s.size();
                    }
                    Property::List(ct, it, _) => {
                        if bytes.len() - pos < ct.size() {
                            return Err(truncated(pos, ct.size(), element_label(el, k)));
                        }
                        let n = ct.decode_int(&bytes[pos..], big);
                        if n < 0 {
                            return Err(FormatError::syntax(
                                At::Byte(pos as u64),
                                format!("a list length for {}", element_label(el, k)),
                                n.to_string(),
                            ));
                        }
                        pos += ct.size();
                        let n = n as usize;
                        let need = n * it.size();
                        if bytes.len() - pos < need {
                            return Err(truncated(pos, need, element_label(el, k)));
                        }
                        if *r == Role::Indices {
                            for j in 0..n {
                                let i = it.decode_int(&bytes[pos + j * it.size()..], big);
                                if i < 0 || i >= u32::MAX as i64 {
                                    return Err(FormatError::Mesh {
                                        at: Some(At::Byte((pos + j * it.size()) as u64)),
                                        source: MeshError::IndexOutOfRange {
                                            face: k,
                                            index: i as u64,
                                            vertex_count: sink.positions.len(),
                                        },
                                    });
                                }
                                sink.indices.push(i as u32);
                            }
                        }
                        pos += need;
                    }
                }
            }
            if is_vertex {
                sink.positions.push(DVec3::from_array(normal));
            } else if is_face {
                finish_face(sink, k, start, At::Byte(rec_start as u64))?;
                if sink.want_normals {
                    sink.normals.push(DVec3::from_array(normal));
                }
            }
        }
    }
    Ok(())
}

/// The common face element, a single index list: a tight loop.
fn read_binary_faces(
    bytes: &[u8],
    pos: usize,
    el: &Element,
    (ct, it): (Scalar, Scalar),
    big: bool,
    limit: i64,
    sink: &mut Sink,
) -> Result<usize, FormatError> {
    let le_i32 = |b: &[u8]| i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as i64;
    let le_u32 = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as i64;
    let u8_ = |b: &[u8]| b[0] as i64;
    // Monomorphic loops for the layouts nearly every file uses.
    match (ct, it, big) {
        (Scalar::U8, Scalar::I32, false) => {
            faces_loop(bytes, pos, el, (1, 4), u8_, le_i32, limit, sink)
        }
        (Scalar::U8, Scalar::U32, false) => {
            faces_loop(bytes, pos, el, (1, 4), u8_, le_u32, limit, sink)
        }
        _ => faces_loop(
            bytes,
            pos,
            el,
            (ct.size(), it.size()),
            |b| ct.decode_int(b, big),
            |b| it.decode_int(b, big),
            limit,
            sink,
        ),
    }
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn faces_loop(
    bytes: &[u8],
    mut pos: usize,
    el: &Element,
    (cs, is): (usize, usize),
    count: impl Fn(&[u8]) -> i64 + Sync,
    index: impl Fn(&[u8]) -> i64 + Sync,
    limit: i64,
    sink: &mut Sink,
) -> Result<usize, FormatError> {
    let vertex_count = sink.positions.len();
    // All triangles, fixed-size records filling the rest of the file: decode
    // and check in parallel. Any failure falls back to the serial loop below,
    // which reports the first bad record precisely.
    let rec = cs + 3 * is;
    if bytes.len() - pos == el.count.saturating_mul(rec) && sink.indices.is_empty() {
        let body = &bytes[pos..];
        let mut indices = vec![0u32; 3 * el.count];
        let ok = indices
            .par_chunks_mut(3)
            .zip(body.par_chunks_exact(rec))
            .with_min_len(4096)
            .all(|(out, r)| {
                let (a, b, c) = (
                    index(&r[cs..]),
                    index(&r[cs + is..]),
                    index(&r[cs + 2 * is..]),
                );
                out[0] = a as u32;
                out[1] = b as u32;
                out[2] = c as u32;
                count(&r[..cs]) == 3
                    && (0..limit).contains(&a)
                    && (0..limit).contains(&b)
                    && (0..limit).contains(&c)
                    && a != b
                    && b != c
                    && a != c
            });
        if ok {
            sink.indices = indices;
            sink.offsets = (0..=el.count as u32).map(|k| 3 * k).collect();
            return Ok(bytes.len());
        }
    }
    for k in 0..el.count {
        let rec_start = pos;
        let Some(count_bytes) = bytes.get(pos..pos + cs) else {
            return Err(truncated_at(bytes, pos, cs, el, k));
        };
        let n = count(count_bytes);
        pos += cs;
        let need = (n.max(0) as usize).saturating_mul(is);
        let Some(list) = bytes.get(pos..pos.saturating_add(need)) else {
            return Err(truncated_at(bytes, pos, need, el, k));
        };
        let start = sink.indices.len();
        for (j, chunk) in list.chunks_exact(is).enumerate() {
            let i = index(chunk);
            if i < 0 || i >= limit {
                return Err(FormatError::Mesh {
                    at: Some(At::Byte((pos + j * is) as u64)),
                    source: MeshError::IndexOutOfRange {
                        face: k,
                        index: i as u64,
                        vertex_count,
                    },
                });
            }
            sink.indices.push(i as u32);
        }
        pos += need;
        finish_face(sink, k, start, At::Byte(rec_start as u64))?;
    }
    Ok(pos)
}

fn truncated_at(bytes: &[u8], pos: usize, need: usize, el: &Element, k: usize) -> FormatError {
    FormatError::syntax(
        At::Byte(pos as u64),
        format!("{need} more bytes of {}", element_label(el, k)),
        format!(
            "end of file ({} bytes left)",
            bytes.len().saturating_sub(pos)
        ),
    )
}

fn read_ascii(
    bytes: &[u8],
    header: &Header,
    roles: &[Vec<Role>],
    sink: &mut Sink,
) -> Result<(), FormatError> {
    let body = &bytes[header.body.min(bytes.len())..];
    let mut toks = AsciiTokens {
        lines: crate::text::lines(body),
        current: None,
        line_offset: header.body_line - 1,
        last_line: header.body_line,
    };
    for (ei, el) in header.elements.iter().enumerate() {
        let is_vertex = el.name == b"vertex";
        let is_face = el.name == b"face";
        for k in 0..el.count {
            let start = sink.indices.len();
            let mut vals = [0.0; 3];
            let mut first_line = 0;
            for (pi, (p, r)) in el.props.iter().zip(&roles[ei]).enumerate() {
                let what = || {
                    format!(
                        "{} of {}",
                        String::from_utf8_lossy(p.name()),
                        element_label(el, k)
                    )
                };
                match p {
                    Property::Scalar(s, _) => {
                        let (line, tok) = toks.next_token(&what)?;
                        if pi == 0 {
                            first_line = line;
                        }
                        let v = parse_number(tok, *s, line, &what)?;
                        match r {
                            Role::Coord(a) => {
                                vals[*a] = check_coord(v, At::Line(line), what)?;
                            }
                            Role::Normal(a) => vals[*a] = v,
                            _ => {}
                        }
                    }
                    Property::List(ct, it, _) => {
                        let (line, tok) = toks.next_token(&what)?;
                        if pi == 0 {
                            first_line = line;
                        }
                        let n = parse_number(tok, *ct, line, &|| format!("length of {}", what()))?;
                        if n < 0.0 {
                            return Err(FormatError::syntax(
                                At::Line(line),
                                format!("a length of {}", what()),
                                show(tok),
                            ));
                        }
                        for _ in 0..n as usize {
                            let (line, tok) = toks.next_token(&what)?;
                            let v = parse_number(tok, *it, line, &what)?;
                            if *r == Role::Indices {
                                if v < 0.0 || v >= u32::MAX as f64 {
                                    return Err(FormatError::Mesh {
                                        at: Some(At::Line(line)),
                                        source: MeshError::IndexOutOfRange {
                                            face: k,
                                            index: v as i64 as u64,
                                            vertex_count: sink.positions.len(),
                                        },
                                    });
                                }
                                sink.indices.push(v as u32);
                            }
                        }
                    }
                }
            }
            // One element per line: a value left on the line means the
            // line does not match the header (and would be misread as the
            // start of the next element).
            toks.end_of_record(&|| element_label(el, k))?;
            if is_vertex {
                sink.positions.push(DVec3::from_array(vals));
            } else if is_face {
                finish_face(sink, k, start, At::Line(first_line))?;
                if sink.want_normals {
                    sink.normals.push(DVec3::from_array(vals));
                }
            }
        }
    }
    Ok(())
}

fn parse_number(
    tok: &[u8],
    s: Scalar,
    line: usize,
    what: &dyn Fn() -> String,
) -> Result<f64, FormatError> {
    let bad = || {
        FormatError::syntax(
            At::Line(line),
            format!("a number for {}", what()),
            show(tok),
        )
    };
    if s.is_integer() {
        parse_int(tok).map(|v| v as f64).ok_or_else(bad)
    } else {
        std::str::from_utf8(tok)
            .ok()
            .and_then(|t| t.parse::<f64>().ok())
            .ok_or_else(bad)
    }
}

type LineTokens<'a> =
    std::iter::Filter<std::slice::Split<'a, u8, fn(&u8) -> bool>, fn(&&'a [u8]) -> bool>;

struct AsciiTokens<'a, I: Iterator<Item = (usize, &'a [u8])>> {
    lines: I,
    current: Option<(usize, LineTokens<'a>)>,
    line_offset: usize,
    last_line: usize,
}

impl<'a, I: Iterator<Item = (usize, &'a [u8])>> AsciiTokens<'a, I> {
    /// Fails if the current line holds another value after `what`'s.
    fn end_of_record(&mut self, what: &dyn Fn() -> String) -> Result<(), FormatError> {
        if let Some((line, it)) = &mut self.current {
            if let Some(t) = it.next() {
                return Err(FormatError::syntax(
                    At::Line(*line),
                    format!(
                        "the end of the line after the values of {} declared by the header",
                        what()
                    ),
                    show(t),
                ));
            }
        }
        Ok(())
    }

    fn next_token(&mut self, what: &dyn Fn() -> String) -> Result<(usize, &'a [u8]), FormatError> {
        loop {
            if let Some((line, it)) = &mut self.current {
                if let Some(t) = it.next() {
                    return Ok((*line, t));
                }
            }
            match self.lines.next() {
                Some((l, text)) => {
                    let line = l + self.line_offset;
                    self.last_line = line;
                    let ws: fn(&u8) -> bool = |b| b.is_ascii_whitespace();
                    let ne: fn(&&[u8]) -> bool = |t| !t.is_empty();
                    self.current = Some((line, text.split(ws).filter(ne)));
                }
                None => {
                    return Err(FormatError::syntax(
                        At::Line(self.last_line),
                        what(),
                        "end of file",
                    ));
                }
            }
        }
    }
}

/// Serialises a mesh as PLY (binary little-endian or ascii) with double
/// coordinates, keeping vertex and face order; optional per-face normals are
/// written as face properties `nx ny nz`.
pub fn write(mesh: &Mesh, binary: bool, face_normals: Option<&[DVec3]>) -> Vec<u8> {
    let max_degree = mesh.faces().map(|f| f.len()).max().unwrap_or(3);
    let count_type = if max_degree <= 255 { "uchar" } else { "uint" };
    let mut out =
        Vec::with_capacity(256 + mesh.vertex_count() * 24 + mesh.face_indices().len() * 5);
    let mut header = format!(
        "ply\nformat {} 1.0\ncomment written by meshfilter\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\nelement face {}\nproperty list {count_type} int vertex_indices\n",
        if binary { "binary_little_endian" } else { "ascii" },
        mesh.vertex_count(),
        mesh.face_count()
    );
    if face_normals.is_some() {
        header.push_str("property double nx\nproperty double ny\nproperty double nz\n");
    }
    header.push_str("end_header\n");
    out.extend_from_slice(header.as_bytes());
    if binary {
        for p in mesh.positions() {
            for c in p.to_array() {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        for (f, face) in mesh.faces().enumerate() {
            if max_degree <= 255 {
                out.push(face.len() as u8);
            } else {
                out.extend_from_slice(&(face.len() as u32).to_le_bytes());
            }
            for &v in face {
                out.extend_from_slice(&(v as i32).to_le_bytes());
            }
            if let Some(n) = face_normals {
                for c in n[f].to_array() {
                    out.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
    } else {
        for p in mesh.positions() {
            write_point(&mut out, *p);
        }
        let mut buf = crate::obj::itoa_buf();
        for (f, face) in mesh.faces().enumerate() {
            out.extend_from_slice(crate::obj::fmt_u32(&mut buf, face.len() as u32));
            for &v in face {
                out.push(b' ');
                out.extend_from_slice(crate::obj::fmt_u32(&mut buf, v));
            }
            if let Some(n) = face_normals {
                for c in n[f].to_array() {
                    out.push(b' ');
                    write_f64(&mut out, c);
                }
            }
            out.push(b'\n');
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_and_tri() -> Mesh {
        Mesh::from_faces(
            vec![
                DVec3::new(0.1, 0.2, 0.3),
                DVec3::X,
                DVec3::new(1.0, 1.0, 1e-300),
                DVec3::Y,
                DVec3::new(-2.0, 0.5, 7.25),
            ],
            &[vec![0u32, 1, 2, 3], vec![0, 3, 4]],
        )
        .unwrap()
    }

    #[test]
    fn round_trips_bit_identical() {
        let m = quad_and_tri();
        for binary in [true, false] {
            let back = read(&write(&m, binary, None)).unwrap();
            assert_eq!(back.mesh, m);
            assert!(back.face_normals.is_none());
        }
        let normals = vec![DVec3::Z, DVec3::X];
        let back = read(&write(&m, true, Some(&normals))).unwrap();
        assert_eq!(back.face_normals.unwrap(), normals);
    }

    #[test]
    fn big_endian_float_and_extra_properties() {
        let mut b = b"ply\r\nformat binary_big_endian 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty uchar red\r\nproperty float y\r\nproperty float z\r\nelement face 1\r\nproperty uchar flags\r\nproperty list ushort uint vertex_index\r\nend_header\r\n".to_vec();
        for (x, y, z) in [(0.0f32, 0.0f32, 0.0f32), (1.0, 0.0, 0.0), (0.0, 1.0, 0.5)] {
            b.extend_from_slice(&x.to_be_bytes());
            b.push(7);
            b.extend_from_slice(&y.to_be_bytes());
            b.extend_from_slice(&z.to_be_bytes());
        }
        b.push(1);
        b.extend_from_slice(&3u16.to_be_bytes());
        for i in [0u32, 1, 2] {
            b.extend_from_slice(&i.to_be_bytes());
        }
        let content = read(&b).unwrap();
        let m = content.mesh;
        assert_eq!(m.positions()[2], DVec3::new(0.0, 1.0, 0.5));
        assert_eq!(m.face(0), &[0, 1, 2]);
        assert_eq!(content.skipped, ["vertex red", "face flags"]);

        // Written back in its layout: x, y, z replaced (as big-endian
        // float, between the colours), every other byte kept.
        let layout = content.layout.unwrap();
        assert!(!layout.has_vertex_normals());
        let moved = m
            .with_positions(vec![
                DVec3::new(0.25, -2.0, 8.0),
                DVec3::new(1.0, 0.5, 0.0),
                DVec3::new(1.0 / 3.0, 1.0, 0.5),
            ])
            .unwrap();
        let out = write_in_layout(&moved, &layout);
        assert_eq!(out.len(), b.len());
        let back = read(&out).unwrap().mesh;
        for (p, q) in back.positions().iter().zip(moved.positions()) {
            assert_eq!(*p, q.as_vec3().as_dvec3());
        }
        let changed: Vec<usize> = (0..b.len()).filter(|&i| b[i] != out[i]).collect();
        let body = b.len() - 3 * 13 - 15;
        for i in changed {
            assert!((body..body + 39).contains(&i), "byte {i} changed");
            assert_ne!((i - body) % 13, 4, "the colour of a vertex changed");
        }
        // A file with nothing beyond x, y, z and faces keeps no layout.
        let plain = write(&m, true, None);
        assert!(read(&plain).unwrap().layout.is_none());
    }

    #[test]
    fn errors() {
        let e = |b: &[u8]| read(b).err().unwrap().to_string();
        assert_eq!(e(b""), "line 1: expected \"ply\", found an empty file");
        assert_eq!(e(b"plx\n"), "line 1: expected \"ply\", found \"plx\"");
        assert!(e(b"ply\nformat ascii 1.0\nelement vertex 3\n")
            .contains("expected end_header, found end of file"));
        let mut bin = write(&quad_and_tri(), true, None);
        bin.truncate(bin.len() - 3);
        assert!(
            e(&bin).contains("more bytes of face 1 (of 2), found end of file"),
            "{}",
            e(&bin)
        );
        let good = String::from_utf8(write(&quad_and_tri(), false, None)).unwrap();
        let bad = good.replace("-2.0 0.5 7.25", "-2.0 abc 7.25");
        assert!(
            e(bad.as_bytes())
                .contains("line 15: expected a number for y of vertex 4 (of 5), found \"abc\""),
            "{}",
            e(bad.as_bytes())
        );
        let bad = good.replace("3 0 3 4", "3 0 3 9");
        assert!(
            e(bad.as_bytes()).contains("vertex index 9 is out of range"),
            "{}",
            e(bad.as_bytes())
        );
        let bad = good.replace("3 0 3 4", "2 0 3");
        assert!(
            e(bad.as_bytes()).contains("has 2 vertices"),
            "{}",
            e(bad.as_bytes())
        );
        // A value left over on a line: the line does not match the header.
        let bad = good.replace("-2.0 0.5 7.25", "-2.0 0.5 7.25 1");
        assert!(
            e(bad.as_bytes()).contains(
                "line 15: expected the end of the line after the values of vertex 4 (of 5) declared by the header, found \"1\""
            ),
            "{}",
            e(bad.as_bytes())
        );
        let bad = good.replace("-2.0 0.5 7.25", "-2.0 nan 7.25");
        assert!(
            e(bad.as_bytes()).contains("finite"),
            "{}",
            e(bad.as_bytes())
        );
    }
}
