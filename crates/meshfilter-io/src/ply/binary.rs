//! The binary PLY body (little- and big-endian): a straight pass over the
//! buffer, with a tight loop for the common single-list face element.

use super::*;

pub(super) fn read_binary(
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
            let left = bytes.len().saturating_sub(pos);
            if left < total {
                let done = left / stride.max(1);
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
                let ok = |v: &f64| crate::text::in_coordinate_range(*v);
                if let Some(k) = sink
                    .positions
                    .iter()
                    .position(|p| !p.to_array().iter().all(ok))
                {
                    let c = sink.positions[k].to_array();
                    let a = (0..3).find(|&a| !ok(&c[a])).unwrap_or(0);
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
                let limit = index_limit(header, ei, sink);
                pos = read_binary_faces(bytes, pos, el, (ct, it), big, limit, sink)?;
                continue;
            }
        }
        let limit = index_limit(header, ei, sink);
        for k in 0..el.count {
            let start = sink.indices.len();
            let rec_start = pos;
            let mut normal = [0.0; 3];
            for (p, r) in el.props.iter().zip(&roles[ei]) {
                match p {
                    Property::Scalar(s, _) => {
                        if bytes.len().saturating_sub(pos) < s.size() {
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
                        if bytes.len().saturating_sub(pos) < ct.size() {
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
                        if bytes.len().saturating_sub(pos) < need {
                            return Err(truncated(pos, need, element_label(el, k)));
                        }
                        if *r == Role::Indices {
                            for j in 0..n {
                                let i = it.decode_int(&bytes[pos + j * it.size()..], big);
                                if i < 0 || i >= limit {
                                    return Err(FormatError::Mesh {
                                        at: Some(At::Byte((pos + j * it.size()) as u64)),
                                        source: MeshError::IndexOutOfRange {
                                            face: k,
                                            index: i,
                                            vertex_count: sink.positions.len(),
                                        },
                                    });
                                }
                                sink.indices.push(i as u32);
                            }
                        }
                        if *r == Role::Strip {
                            let strip: Vec<i64> = (0..n)
                                .map(|j| it.decode_int(&bytes[pos + j * it.size()..], big))
                                .collect();
                            push_strips(sink, &strip, limit, At::Byte(rec_start as u64))?;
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
pub(super) fn read_binary_faces(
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
            faces_loop(bytes, pos, el, (1, 4), (u8_, le_i32), limit, sink)
        }
        (Scalar::U8, Scalar::U32, false) => {
            faces_loop(bytes, pos, el, (1, 4), (u8_, le_u32), limit, sink)
        }
        _ => faces_loop(
            bytes,
            pos,
            el,
            (ct.size(), it.size()),
            (|b| ct.decode_int(b, big), |b| it.decode_int(b, big)),
            limit,
            sink,
        ),
    }
}

/// `(cs, is)`: the sizes of a face's count and of one index; `(count,
/// index)`: their decoders.
#[inline(always)]
pub(super) fn faces_loop<C, I>(
    bytes: &[u8],
    mut pos: usize,
    el: &Element,
    (cs, is): (usize, usize),
    (count, index): (C, I),
    limit: i64,
    sink: &mut Sink,
) -> Result<usize, FormatError>
where
    C: Fn(&[u8]) -> i64 + Sync,
    I: Fn(&[u8]) -> i64 + Sync,
{
    let vertex_count = sink.positions.len();
    // All triangles, fixed-size records filling the rest of the file: decode
    // and check in parallel. Any failure falls back to the serial loop below,
    // which reports the first bad record precisely.
    let rec = cs + 3 * is;
    if bytes.len().saturating_sub(pos) == el.count.saturating_mul(rec) && sink.indices.is_empty() {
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
                        index: i,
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

pub(super) fn truncated_at(
    bytes: &[u8],
    pos: usize,
    need: usize,
    el: &Element,
    k: usize,
) -> FormatError {
    FormatError::syntax(
        At::Byte(pos as u64),
        format!("{need} more bytes of {}", element_label(el, k)),
        format!(
            "end of file ({} bytes left)",
            bytes.len().saturating_sub(pos)
        ),
    )
}
