//! Writing PLY (binary little-endian or ascii) with double coordinates.

use super::*;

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
