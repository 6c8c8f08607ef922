//! The PLY header: format line, elements and their properties, and the
//! scalar types' sizes and decoding.

use super::*;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Scalar {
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
    pub(super) fn parse(name: &[u8]) -> Option<Self> {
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

    pub(super) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    pub(super) fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// Decodes one value from exactly `self.size()` bytes.
    #[inline]
    pub(super) fn decode(self, b: &[u8], big: bool) -> f64 {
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
    pub(super) fn decode_int(self, b: &[u8], big: bool) -> i64 {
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
pub(super) enum Property {
    Scalar(Scalar, Vec<u8>),
    List(Scalar, Scalar, Vec<u8>),
}

impl Property {
    pub(super) fn name(&self) -> &[u8] {
        match self {
            Property::Scalar(_, n) | Property::List(_, _, n) => n,
        }
    }
}

#[derive(Debug, Clone)]
pub(super) struct Element {
    pub(super) name: Vec<u8>,
    pub(super) count: usize,
    pub(super) props: Vec<Property>,
    /// 1-based line of the header's `element` line.
    pub(super) line: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Encoding {
    Ascii,
    Binary { big: bool },
}

pub(super) struct Header {
    pub(super) encoding: Encoding,
    pub(super) elements: Vec<Element>,
    /// Byte offset where the body starts.
    pub(super) body: usize,
    /// Line number of the first body line (ascii).
    pub(super) body_line: usize,
}

pub(super) fn parse_header(bytes: &[u8]) -> Result<Header, FormatError> {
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
                    line: line_no,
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
