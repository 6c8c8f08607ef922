//! Writing PLY (binary little-endian or ascii) with double coordinates.

use super::*;

/// Serialises a mesh as PLY (binary little-endian or ascii) with double
/// coordinates, keeping vertex and face order; optional per-face normals are
/// written as face properties `nx ny nz`.
pub fn write(mesh: &Mesh, binary: bool, face_normals: Option<&[DVec3]>) -> Vec<u8> {
    let max_degree = mesh
        .face_offsets()
        .par_windows(2)
        .map(|w| w[1] - w[0])
        .max()
        .unwrap_or(3);
    let count_type = if max_degree <= 255 { "uchar" } else { "uint" };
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
    if binary {
        return write_binary(mesh, header.as_bytes(), max_degree > 255, face_normals);
    }
    let mut out = header.into_bytes();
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
    out
}

/// Faces per block of the parallel binary writer.
const FACE_BLOCK: usize = 1 << 14;

/// The binary file: `header`, then the vertex records, then the face records.
/// Every record's place is known beforehand (a vertex takes 24 bytes; face
/// `f` starts at `f` × (count + normal bytes) + 4 × its first corner), so
/// blocks of records are written in parallel into their own slices of the
/// output: at 10⁶ vertices a sequential write took about as long as the
/// filter it saved.
fn write_binary(
    mesh: &Mesh,
    header: &[u8],
    wide_count: bool,
    normals: Option<&[DVec3]>,
) -> Vec<u8> {
    let count_bytes = if wide_count { 4 } else { 1 };
    let normal_bytes = if normals.is_some() { 24 } else { 0 };
    let (offsets, corners) = (mesh.face_offsets(), mesh.face_indices());
    let faces = mesh.face_count();
    let face_start = |f: usize| f * (count_bytes + normal_bytes) + 4 * offsets[f] as usize;
    let vertex_bytes = 24 * mesh.vertex_count();
    // Zeroed on allocation (pages mapped as they are first written, by
    // the parallel writers), so no sequential pass fills it first.
    let mut out = vec![0u8; header.len() + vertex_bytes + face_start(faces)];
    let (head, body) = out.split_at_mut(header.len());
    head.copy_from_slice(header);
    let (vertex_part, mut face_part) = body.split_at_mut(vertex_bytes);
    vertex_part
        .par_chunks_mut(24 * FACE_BLOCK)
        .zip(mesh.positions().par_chunks(FACE_BLOCK))
        .for_each(|(dst, points)| {
            for (d, p) in dst.chunks_exact_mut(24).zip(points) {
                for (slot, c) in d.chunks_exact_mut(8).zip(p.to_array()) {
                    slot.copy_from_slice(&c.to_le_bytes());
                }
            }
        });
    let mut blocks = Vec::with_capacity(faces.div_ceil(FACE_BLOCK));
    for first in (0..faces).step_by(FACE_BLOCK) {
        let end = (first + FACE_BLOCK).min(faces);
        let (block, rest) = face_part.split_at_mut(face_start(end) - face_start(first));
        blocks.push((first..end, block));
        face_part = rest;
    }
    blocks.into_par_iter().for_each(|(range, block)| {
        let mut at = 0;
        let mut put = |bytes: &[u8]| {
            block[at..at + bytes.len()].copy_from_slice(bytes);
            at += bytes.len();
        };
        for f in range {
            let face = &corners[offsets[f] as usize..offsets[f + 1] as usize];
            if wide_count {
                put(&(face.len() as u32).to_le_bytes());
            } else {
                put(&[face.len() as u8]);
            }
            for &v in face {
                put(&(v as i32).to_le_bytes());
            }
            if let Some(n) = normals {
                for c in n[f].to_array() {
                    put(&c.to_le_bytes());
                }
            }
        }
    });
    out
}
