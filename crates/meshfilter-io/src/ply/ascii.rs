//! The ascii PLY body: token by token, errors naming the line.

use super::*;

pub(super) fn read_ascii(
    bytes: &[u8],
    header: &Header,
    roles: &[Vec<Role>],
    sink: &mut Sink,
) -> Result<(), FormatError> {
    let body = &bytes[header.body.min(bytes.len())..];
    check_counts_fit(body, header)?;
    let mut toks = AsciiTokens {
        lines: crate::text::lines(body),
        current: None,
        line_offset: header.body_line - 1,
        last_line: header.body_line,
    };
    let offset = |tok: &[u8]| tok.as_ptr() as usize - bytes.as_ptr() as usize;
    for (ei, el) in header.elements.iter().enumerate() {
        let is_vertex = el.name == b"vertex";
        let is_face = el.name == b"face";
        // Where the vertex records are, to write a result back in the
        // file's own text (only when each record is a fixed list of
        // scalars, so that x, y, z are at fixed token positions).
        let track =
            is_vertex && el.count > 0 && el.props.iter().all(|p| matches!(p, Property::Scalar(..)));
        let mut first_token = None;
        let mut last_token = None;
        if el.props.is_empty() && !is_vertex && !is_face {
            // Holds nothing and takes no bytes: skipped at once, whatever
            // its count.
            continue;
        }
        let limit = index_limit(header, ei, sink) as f64;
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
                        if track {
                            first_token.get_or_insert(offset(tok));
                            last_token = Some(offset(tok) + tok.len());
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
                        let mut strip = Vec::new();
                        for _ in 0..n as usize {
                            let (line, tok) = toks.next_token(&what)?;
                            let v = parse_number(tok, *it, line, &what)?;
                            if *r == Role::Strip {
                                strip.push(v as i64);
                            }
                            if *r == Role::Indices {
                                if v < 0.0 || v >= limit {
                                    return Err(FormatError::Mesh {
                                        at: Some(At::Line(line)),
                                        source: MeshError::IndexOutOfRange {
                                            face: k,
                                            index: v as i64,
                                            vertex_count: sink.positions.len(),
                                        },
                                    });
                                }
                                sink.indices.push(v as u32);
                            }
                        }
                        if *r == Role::Strip {
                            push_strips(sink, &strip, limit as i64, At::Line(line))?;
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
        if let (Some(first), Some(last)) = (first_token, last_token) {
            sink.ascii_vertices = Some(ascii_vertex_span(
                bytes, header, el, first, last, &roles[ei],
            ));
        }
    }
    Ok(())
}

/// The vertex records' lines `[start, end)` (from the start of the first
/// record's line to the end of the last one's, its newline included) and
/// where x, y, z are among each record's tokens.
fn ascii_vertex_span(
    bytes: &[u8],
    header: &Header,
    el: &Element,
    first: usize,
    last: usize,
    roles: &[Role],
) -> AsciiVertices {
    let body = header.body.min(bytes.len());
    let start = bytes[body..first]
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(body, |i| body + i + 1);
    let end = bytes[last..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(bytes.len(), |i| last + i + 1);
    let mut coords = [0usize; 3];
    let mut types = [Scalar::F64; 3];
    for (k, (p, r)) in el.props.iter().zip(roles).enumerate() {
        if let (Role::Coord(a), Property::Scalar(s, _)) = (r, p) {
            coords[*a] = k;
            types[*a] = *s;
        }
    }
    AsciiVertices {
        start,
        end,
        tokens_per_record: el.props.len(),
        coords,
        types,
    }
}

/// Each element with properties takes at least one line of its own, so
/// the header's counts cannot exceed the body's lines: checked up front,
/// naming the `element` line whose count does not fit, rather than found
/// after looping over billions of missing elements.
fn check_counts_fit(body: &[u8], header: &Header) -> Result<(), FormatError> {
    let lines = body.iter().filter(|&&b| b == b'\n').count()
        + usize::from(body.last().is_some_and(|&b| b != b'\n'));
    let mut needed = 0usize;
    for el in header.elements.iter().filter(|e| !e.props.is_empty()) {
        needed = needed.saturating_add(el.count);
        if needed > lines {
            return Err(FormatError::syntax(
                At::Line(el.line),
                format!(
                    "an element count that fits the file ({} line{} of data for all elements)",
                    lines,
                    if lines == 1 { "" } else { "s" }
                ),
                format!("element {} {}", String::from_utf8_lossy(&el.name), el.count),
            ));
        }
    }
    Ok(())
}

pub(super) fn parse_number(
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

pub(super) type LineTokens<'a> =
    std::iter::Filter<std::slice::Split<'a, u8, fn(&u8) -> bool>, fn(&&'a [u8]) -> bool>;

pub(super) struct AsciiTokens<'a, I: Iterator<Item = (usize, &'a [u8])>> {
    pub(super) lines: I,
    pub(super) current: Option<(usize, LineTokens<'a>)>,
    pub(super) line_offset: usize,
    pub(super) last_line: usize,
}

impl<'a, I: Iterator<Item = (usize, &'a [u8])>> AsciiTokens<'a, I> {
    /// Fails if the current line holds another value after `what`'s.
    pub(super) fn end_of_record(&mut self, what: &dyn Fn() -> String) -> Result<(), FormatError> {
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

    pub(super) fn next_token(
        &mut self,
        what: &dyn Fn() -> String,
    ) -> Result<(usize, &'a [u8]), FormatError> {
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
