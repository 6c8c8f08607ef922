//! glTF 2.0: `.gltf` (JSON, buffers embedded as `data:` URIs or in files
//! beside it) and `.glb` (the binary container).
//!
//! Reading takes every triangle primitive (`mode` 4, and strips and fans
//! as triangles) of every mesh, in order. glTF splits a vertex wherever
//! its texture coordinates or normals differ (seams), and primitives may
//! share a vertex buffer or not; so vertices at exactly the same position
//! are welded into one mesh vertex (filtering a seam would otherwise tear
//! it open), and each is written back to all its copies. Positions are the meshes' own coordinates: node transforms
//! and the scene are not applied (they are kept when a result is written
//! back). Points and lines are skipped with a warning.
//!
//! A result in the input's format is written back in its layout
//! ([`GltfLayout`]): the same JSON (scene, nodes, materials, textures,
//! other attributes) and buffers, with each `POSITION` accessor's values
//! and its `min`/`max` replaced. Otherwise a minimal file is written: one
//! mesh, one triangle primitive (polygons as fans), `f32` positions and
//! `u32` indices. glTF stores positions as 32-bit floats.
//!
//! Errors name where in the document they are (`meshes[0].primitives[1]`)
//! or the byte of the container, with the JSON parser's line for syntax.

mod buffers;
mod patch;

use crate::error::{At, FormatError};
use crate::ReadLimits;
#[cfg(test)]
use buffers::split_glb;
use buffers::{base64_encode, load};
use meshfilter::glam::DVec3;
use meshfilter::Mesh;
#[cfg(test)]
use patch::find_value;
use patch::{patch, Key};
use serde_json::{json, Value};
use std::collections::HashMap;
use std::path::Path;

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;
const FLOAT: u64 = 5126;

/// What a glTF file holds besides the mesh, kept to write a result back
/// into: the document, its buffers, and where each `POSITION` accessor's
/// vertices are in the mesh.
#[derive(Debug, Clone)]
pub struct GltfLayout {
    doc: Value,
    /// The JSON as it was in the file, patched in place when written back.
    text: Vec<u8>,
    buffers: Vec<Vec<u8>>,
    glb: bool,
    /// Each `POSITION` accessor and the mesh vertex of each of its elements.
    positions: Vec<(usize, Vec<u32>)>,
    vertices: usize,
    faces: usize,
    has_normals: bool,
}

impl GltfLayout {
    /// True when `mesh` has the layout's vertex and face counts.
    pub fn fits(&self, mesh: &Mesh) -> bool {
        mesh.vertex_count() == self.vertices && mesh.face_count() == self.faces
    }

    /// True when a primitive has `NORMAL`s, written back unchanged.
    pub fn has_vertex_normals(&self) -> bool {
        self.has_normals
    }

    /// True for a `.glb` file.
    pub fn is_binary(&self) -> bool {
        self.glb
    }
}

/// The mesh of a glTF file, its layout and warnings.
pub struct GltfContent {
    /// Vertices of every position accessor, faces of every primitive.
    pub mesh: Mesh,
    /// The document and buffers, to write a result back.
    pub layout: GltfLayout,
    /// What was skipped.
    pub warnings: Vec<String>,
}

/// `array[index]` of the document.
fn at(array: &'static str, index: usize) -> At {
    At::Json {
        array,
        index: index as u32,
        inner: None,
    }
}

/// `meshes[m].primitives[p]`.
fn primitive(m: usize, p: usize) -> At {
    At::Json {
        array: "meshes",
        index: m as u32,
        inner: Some(("primitives", p as u32)),
    }
}

/// The document itself.
const DOCUMENT: At = At::Json {
    array: "",
    index: 0,
    inner: None,
};

fn bad(at: At, expected: impl Into<String>, found: impl Into<String>) -> FormatError {
    FormatError::syntax(at, expected, found)
}

fn array<'a>(doc: &'a Value, key: &str) -> &'a [Value] {
    doc.get(key)
        .and_then(Value::as_array)
        .map_or(&[], Vec::as_slice)
}

fn index_of(v: &Value, key: &str) -> Option<usize> {
    v.get(key).and_then(Value::as_u64).map(|i| i as usize)
}

/// Where an accessor's elements are: buffer, first byte, stride, count,
/// component type and components per element.
struct Span {
    buffer: usize,
    start: usize,
    stride: usize,
    count: usize,
    component: u64,
    width: usize,
}

fn span(doc: &Value, buffers: &[Vec<u8>], accessor: usize) -> Result<Span, FormatError> {
    let path = at("accessors", accessor);
    let a = array(doc, "accessors")
        .get(accessor)
        .ok_or_else(|| bad(path, "an accessor", "no such index"))?;
    if a.get("sparse").is_some() {
        return Err(FormatError::Unsupported {
            at: path,
            what: "a sparse accessor".into(),
        });
    }
    let component = a.get("componentType").and_then(Value::as_u64).unwrap_or(0);
    let size = match component {
        5120 | 5121 => 1,
        5122 | 5123 => 2,
        5125 | 5126 => 4,
        c => return Err(bad(path, "a componentType of glTF", c.to_string())),
    };
    let width = match a.get("type").and_then(Value::as_str) {
        Some("SCALAR") => 1,
        Some("VEC2") => 2,
        Some("VEC3") => 3,
        Some("VEC4") => 4,
        t => return Err(bad(path, "a type SCALAR or VEC2..4", format!("{t:?}"))),
    };
    let count = a.get("count").and_then(Value::as_u64).unwrap_or(0) as usize;
    let view_index = index_of(a, "bufferView").ok_or_else(|| FormatError::Unsupported {
        at: path,
        what: "an accessor without a bufferView".into(),
    })?;
    let vpath = at("bufferViews", view_index);
    let view = array(doc, "bufferViews")
        .get(view_index)
        .ok_or_else(|| bad(path, "a bufferView that exists", view_index.to_string()))?;
    let buffer = index_of(view, "buffer").unwrap_or(usize::MAX);
    let data = buffers
        .get(buffer)
        .ok_or_else(|| bad(vpath, "a buffer that exists", buffer.to_string()))?;
    let view_start = index_of(view, "byteOffset").unwrap_or(0);
    let view_len = index_of(view, "byteLength").unwrap_or(0);
    let element = size * width;
    let stride = index_of(view, "byteStride").unwrap_or(element).max(element);
    let start = view_start.saturating_add(index_of(a, "byteOffset").unwrap_or(0));
    let end = if count == 0 {
        start
    } else {
        start
            .saturating_add(stride.saturating_mul(count - 1))
            .saturating_add(element)
    };
    if end > view_start.saturating_add(view_len) || end > data.len() {
        return Err(bad(
            path,
            format!("{count} elements inside its bufferView and buffer"),
            "an accessor that runs past them",
        ));
    }
    Ok(Span {
        buffer,
        start,
        stride,
        count,
        component,
        width,
    })
}

fn read_scalar(data: &[u8], component: u64) -> u64 {
    match component {
        5121 => data[0] as u64,
        5123 => u16::from_le_bytes([data[0], data[1]]) as u64,
        _ => u32::from_le_bytes([data[0], data[1], data[2], data[3]]) as u64,
    }
}

/// Reads a glTF or GLB file's bytes (`base`: the folder of a `.gltf`, for
/// buffers in other files).
pub fn read(bytes: &[u8], base: Option<&Path>) -> Result<GltfContent, FormatError> {
    read_within(bytes, base, &ReadLimits::default())
}

/// [`read`], the buffers within `limits` (what is left of them after the
/// file itself).
pub fn read_within(
    bytes: &[u8],
    base: Option<&Path>,
    limits: &ReadLimits,
) -> Result<GltfContent, FormatError> {
    let (doc, text, buffers, glb) = load(bytes, base, limits)?;
    let mut positions: Vec<DVec3> = Vec::new();
    let mut welded: HashMap<[u64; 3], u32> = HashMap::new();
    let mut accessors: Vec<(usize, Vec<u32>)> = Vec::new();
    let mut offsets = vec![0u32];
    let mut indices: Vec<u32> = Vec::new();
    let mut warnings = Vec::new();
    let mut has_normals = false;
    let mut skipped = 0usize;
    for (m, mesh) in array(&doc, "meshes").iter().enumerate() {
        for (p, prim) in array(mesh, "primitives").iter().enumerate() {
            let path = primitive(m, p);
            let mode = prim.get("mode").and_then(Value::as_u64).unwrap_or(4);
            let attrs = prim.get("attributes");
            let Some(pos) = attrs.and_then(|a| index_of(a, "POSITION")) else {
                skipped += 1;
                continue;
            };
            if !(4..=6).contains(&mode) {
                skipped += 1;
                continue;
            }
            has_normals |= attrs.is_some_and(|a| a.get("NORMAL").is_some());
            let known = accessors.iter().position(|a| a.0 == pos);
            let which = match known {
                Some(k) => k,
                None => {
                    let s = span(&doc, &buffers, pos)?;
                    if s.component != FLOAT || s.width != 3 {
                        return Err(FormatError::Unsupported {
                            at: path,
                            what: "POSITION that is not float VEC3 (a quantized mesh)".into(),
                        });
                    }
                    let data = &buffers[s.buffer];
                    let mut map = Vec::with_capacity(s.count);
                    for k in 0..s.count {
                        let o = s.start + k * s.stride;
                        let c = |i: usize| {
                            f32::from_le_bytes(data[o + 4 * i..o + 4 * i + 4].try_into().unwrap())
                                as f64
                        };
                        let v = DVec3::new(c(0), c(1), c(2));
                        if !v.is_finite() {
                            return Err(FormatError::syntax(
                                at("accessors", pos),
                                format!("a finite position {k}"),
                                format!("{v}"),
                            ));
                        }
                        let key = v.to_array().map(f64::to_bits);
                        let next = positions.len() as u32;
                        let id = *welded.entry(key).or_insert(next);
                        if id == next {
                            positions.push(v);
                        }
                        map.push(id);
                    }
                    accessors.push((pos, map));
                    accessors.len() - 1
                }
            };
            let map = &accessors[which].1;
            let count = map.len();
            let list: Vec<u64> = match index_of(prim, "indices") {
                Some(ia) => {
                    let s = span(&doc, &buffers, ia)?;
                    if s.width != 1 || ![5121, 5123, 5125].contains(&s.component) {
                        return Err(bad(
                            at("accessors", ia),
                            "unsigned SCALAR indices",
                            "another type",
                        ));
                    }
                    let data = &buffers[s.buffer];
                    (0..s.count)
                        .map(|k| read_scalar(&data[s.start + k * s.stride..], s.component))
                        .collect()
                }
                None => (0..count as u64).collect(),
            };
            if let Some(&i) = list.iter().find(|&&i| i as usize >= count) {
                return Err(FormatError::Mesh {
                    at: Some(path),
                    source: meshfilter::MeshError::IndexOutOfRange {
                        face: offsets.len() - 1,
                        index: i as i64,
                        vertex_count: count,
                    },
                });
            }
            let mut push = |a: u64, b: u64, c: u64| {
                let [a, b, c] = [a, b, c].map(|i| map[i as usize]);
                // A triangle whose corners were welded together is dropped.
                if a != b && b != c && a != c {
                    indices.extend([a, b, c]);
                    offsets.push(indices.len() as u32);
                }
            };
            match mode {
                4 => list.chunks_exact(3).for_each(|t| push(t[0], t[1], t[2])),
                5 => (2..list.len()).for_each(|k| {
                    if k % 2 == 0 {
                        push(list[k - 2], list[k - 1], list[k])
                    } else {
                        push(list[k - 1], list[k - 2], list[k])
                    }
                }),
                _ => (2..list.len()).for_each(|k| push(list[0], list[k - 1], list[k])),
            }
        }
    }
    if skipped > 0 {
        warnings.push(format!(
            "skipped {skipped} primitives that are not triangles (points, lines) or have no POSITION"
        ));
    }
    let mesh = Mesh::new(positions, offsets, indices)
        .map_err(|source| FormatError::Mesh { at: None, source })?;
    let layout = GltfLayout {
        doc,
        text,
        buffers,
        glb,
        positions: accessors,
        vertices: mesh.vertex_count(),
        faces: mesh.face_count(),
        has_normals,
    };
    Ok(GltfContent {
        mesh,
        layout,
        warnings,
    })
}

/// Serialises a document and its buffers as GLB (buffer 0 in the binary
/// chunk) or as `.gltf` JSON with every buffer embedded as a `data:` URI.
fn container(mut doc: Value, buffers: &[Vec<u8>], glb: bool) -> Vec<u8> {
    if let Some(list) = doc.get_mut("buffers").and_then(Value::as_array_mut) {
        for (i, b) in list.iter_mut().enumerate() {
            let data = &buffers[i];
            b["byteLength"] = json!(data.len());
            if glb && i == 0 {
                if let Some(o) = b.as_object_mut() {
                    o.remove("uri");
                }
            } else {
                b["uri"] = json!(format!(
                    "data:application/octet-stream;base64,{}",
                    base64_encode(data)
                ));
            }
        }
    }
    let text = serde_json::to_vec(&doc).expect("a JSON value serialises");
    if !glb {
        return text;
    }
    glb_container(text, buffers.first().map(Vec::as_slice))
}

/// The GLB container of a JSON text and an optional binary chunk, each
/// padded to 4 bytes (the JSON with spaces, the binary with zeros).
fn glb_container(text: Vec<u8>, bin: Option<&[u8]>) -> Vec<u8> {
    let pad = |v: &mut Vec<u8>, fill: u8| {
        while v.len() % 4 != 0 {
            v.push(fill);
        }
    };
    let mut json_chunk = text;
    pad(&mut json_chunk, b' ');
    let mut chunk = bin.map(<[u8]>::to_vec).unwrap_or_default();
    pad(&mut chunk, 0);
    let total = 12 + 8 + json_chunk.len() + if bin.is_none() { 0 } else { 8 + chunk.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(GLB_MAGIC);
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_chunk.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(&json_chunk);
    if bin.is_some() {
        out.extend_from_slice(&(chunk.len() as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(&chunk);
    }
    out
}

/// `min` and `max` of positions, as glTF requires them for `POSITION`.
fn bounds(points: &[DVec3]) -> (Value, Value) {
    let (lo, hi) = points.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| {
            (
                lo.min(p.as_vec3().as_dvec3()),
                hi.max(p.as_vec3().as_dvec3()),
            )
        },
    );
    let v = |p: DVec3| json!([p.x as f32, p.y as f32, p.z as f32]);
    if points.is_empty() {
        (json!([0.0, 0.0, 0.0]), json!([0.0, 0.0, 0.0]))
    } else {
        (v(lo), v(hi))
    }
}

/// The file of the layout with every `POSITION` accessor's values (and
/// `min`/`max`) replaced by `mesh`'s positions.
///
/// # Panics
/// When the layout does not fit the mesh ([`GltfLayout::fits`]).
pub fn write_in_layout(mesh: &Mesh, layout: &GltfLayout) -> Vec<u8> {
    assert!(layout.fits(mesh), "the mesh does not fit the glTF layout");
    let mut doc = layout.doc.clone();
    let mut buffers = layout.buffers.clone();
    let mut edits: Vec<(Vec<Key>, String)> = Vec::new();
    for (accessor, map) in &layout.positions {
        let accessor = *accessor;
        // The layout was read from this document: the span is valid.
        let s = span(&layout.doc, &layout.buffers, accessor).expect("a span checked on reading");
        let points: Vec<DVec3> = map.iter().map(|&v| mesh.positions()[v as usize]).collect();
        let data = &mut buffers[s.buffer];
        for (k, p) in points.iter().enumerate() {
            let o = s.start + k * s.stride;
            for (i, c) in p.to_array().into_iter().enumerate() {
                data[o + 4 * i..o + 4 * i + 4].copy_from_slice(&(c as f32).to_le_bytes());
            }
        }
        let (lo, hi) = bounds(&points);
        edits.push((
            vec![
                Key::Name("accessors"),
                Key::Index(accessor),
                Key::Name("min"),
            ],
            lo.to_string(),
        ));
        edits.push((
            vec![
                Key::Name("accessors"),
                Key::Index(accessor),
                Key::Name("max"),
            ],
            hi.to_string(),
        ));
        doc["accessors"][accessor]["min"] = lo;
        doc["accessors"][accessor]["max"] = hi;
    }
    // Buffers outside the GLB chunk are (re)embedded: their bytes changed,
    // or lived in other files.
    // Buffer 0 of a GLB without a uri is the binary chunk.
    let in_chunk = |i: usize| layout.glb && i == 0 && layout.doc["buffers"][0].get("uri").is_none();
    for (i, data) in buffers.iter().enumerate() {
        if !in_chunk(i) {
            let uri = format!(
                "data:application/octet-stream;base64,{}",
                base64_encode(data)
            );
            edits.push((
                vec![Key::Name("buffers"), Key::Index(i), Key::Name("uri")],
                Value::String(uri).to_string(),
            ));
        }
    }
    // The file's own JSON text with only those values replaced; a document
    // where they cannot be found (a POSITION without min/max) is rewritten.
    match patch(&layout.text, &edits) {
        Some(text) if layout.glb => glb_container(
            text,
            buffers.first().filter(|_| in_chunk(0)).map(Vec::as_slice),
        ),
        Some(text) => text,
        None => container(doc, &buffers, layout.glb),
    }
}

/// A minimal glTF (or GLB) file of `mesh`: one mesh with one triangle
/// primitive (polygons as fans), `f32` positions and `u32` indices, one
/// node, one scene.
pub fn write(mesh: &Mesh, glb: bool) -> Vec<u8> {
    let p = mesh.positions();
    let mut buffer = Vec::with_capacity(12 * p.len() + 12 * mesh.face_count());
    for v in p {
        for c in v.to_array() {
            buffer.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
    let positions_len = buffer.len();
    let mut triangles = 0usize;
    for f in mesh.faces() {
        for k in 1..f.len() - 1 {
            for i in [f[0], f[k], f[k + 1]] {
                buffer.extend_from_slice(&i.to_le_bytes());
            }
            triangles += 1;
        }
    }
    let (lo, hi) = bounds(p);
    let doc = json!({
        "asset": { "version": "2.0", "generator": "meshfilter" },
        "scene": 0,
        "scenes": [ { "nodes": [0] } ],
        "nodes": [ { "mesh": 0 } ],
        "meshes": [ { "primitives": [ { "attributes": { "POSITION": 0 }, "indices": 1, "mode": 4 } ] } ],
        "accessors": [
            { "bufferView": 0, "componentType": FLOAT, "count": p.len(), "type": "VEC3", "min": lo, "max": hi },
            { "bufferView": 1, "componentType": 5125, "count": 3 * triangles, "type": "SCALAR" }
        ],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": positions_len, "target": 34962 },
            { "buffer": 0, "byteOffset": positions_len, "byteLength": buffer.len() - positions_len, "target": 34963 }
        ],
        "buffers": [ { "byteLength": buffer.len() } ]
    });
    container(doc, &[buffer], glb)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_and_triangle() -> Mesh {
        Mesh::from_faces(
            vec![
                DVec3::ZERO,
                DVec3::X,
                DVec3::new(1.0, 1.0, 0.0),
                DVec3::Y,
                DVec3::new(0.5, 0.5, 1.0),
            ],
            &[vec![0u32, 1, 2, 3], vec![0, 1, 4]],
        )
        .unwrap()
    }

    #[test]
    fn minimal_files_read_back_as_fans_in_both_containers() {
        let m = quad_and_triangle();
        for glb in [false, true] {
            let c = read(&write(&m, glb), None).unwrap();
            assert_eq!(c.mesh.positions(), m.positions());
            let faces: Vec<Vec<u32>> = c.mesh.faces().map(<[u32]>::to_vec).collect();
            assert_eq!(faces, vec![vec![0, 1, 2], vec![0, 2, 3], vec![0, 1, 4]]);
            assert_eq!(c.layout.is_binary(), glb);
        }
    }

    #[test]
    fn a_layout_keeps_the_document_and_replaces_positions_and_bounds() {
        let m = quad_and_triangle();
        let mut doc: Value = serde_json::from_slice(&write(&m, false)).unwrap();
        doc["nodes"][0]["name"] = json!("kept");
        doc["materials"] = json!([{ "name": "paint" }]);
        let bytes = serde_json::to_vec(&doc).unwrap();
        let c = read(&bytes, None).unwrap();
        let moved: Vec<DVec3> = m.positions().iter().map(|p| *p * 2.0).collect();
        let out = write_in_layout(&c.mesh.with_positions(moved.clone()).unwrap(), &c.layout);
        let back: Value = serde_json::from_slice(&out).unwrap();
        assert_eq!(back["nodes"][0]["name"], "kept");
        assert_eq!(back["materials"][0]["name"], "paint");
        assert_eq!(back["accessors"][0]["max"], json!([2.0, 2.0, 2.0]));
        assert_eq!(read(&out, None).unwrap().mesh.positions(), moved.as_slice());
    }

    /// The GLB JSON chunk of `bytes`.
    fn json_chunk(bytes: &[u8]) -> Vec<u8> {
        split_glb(bytes).unwrap().0.to_vec()
    }

    /// A trimesh-made GLB written back: its JSON text is the file's own,
    /// byte for byte, but for the POSITION accessor's min and max.
    #[test]
    fn a_layout_keeps_the_json_bytes_but_for_the_position_bounds() {
        let path = meshfilter_testkit::mesh_path("gltf/spot.glb");
        let original = std::fs::read(&path).unwrap();
        let c = read(&original, None).unwrap();
        let moved: Vec<DVec3> = c.mesh.positions().iter().map(|p| *p * 0.5).collect();
        let out = write_in_layout(&c.mesh.with_positions(moved).unwrap(), &c.layout);
        let (a, b) = (json_chunk(&original), json_chunk(&out));
        let position = c.layout.positions[0].0;
        // Put the original bounds back into the written text.
        let restore: Vec<(Vec<Key>, String)> = ["min", "max"]
            .into_iter()
            .map(|k| {
                let path = || vec![Key::Name("accessors"), Key::Index(position), Key::Name(k)];
                let r = find_value(&a, &path()).unwrap();
                (path(), String::from_utf8(a[r].to_vec()).unwrap())
            })
            .collect();
        let restored = patch(&b, &restore).unwrap();
        let trim = |v: &[u8]| {
            v.strip_suffix(b" ")
                .map_or(v.to_vec(), |t| t.trim_ascii_end().to_vec())
        };
        assert_eq!(trim(&restored), trim(&a));
    }

    #[test]
    fn malformed_files_are_located_errors() {
        let m = quad_and_triangle();
        let mut doc: Value = serde_json::from_slice(&write(&m, false)).unwrap();
        doc["accessors"][1]["count"] = json!(1000);
        let e = read(&serde_json::to_vec(&doc).unwrap(), None)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("accessors[1]"), "{e}");
        let e = read(b"{ \"asset\": ", None).err().unwrap().to_string();
        assert!(e.starts_with("line 1:"), "{e}");
        let glb = write(&m, true);
        let e = read(&glb[..40], None).err().unwrap().to_string();
        assert!(e.starts_with("byte "), "{e}");
    }
}
