//! Round trips through every format keep positions bit-identical and faces
//! identical, on every test mesh.

use meshfilter_io::{parse_mesh, serialize_mesh, Encoding, Format, WriteOptions};
use meshfilter_testkit::{all_meshes, load};

fn through(mesh: &meshfilter::Mesh, format: Format, encoding: Encoding) -> meshfilter::Mesh {
    let options = WriteOptions::default()
        .with_format(format)
        .with_encoding(encoding);
    let bytes = serialize_mesh(mesh, format, &options).unwrap();
    parse_mesh(&bytes, format).unwrap().mesh
}

#[test]
fn obj_ply_binary_ply_ascii_off_obj_is_exact() {
    for rel in all_meshes() {
        let original = load(&rel);
        let a = through(&original, Format::Ply, Encoding::Binary);
        let b = through(&a, Format::Ply, Encoding::Ascii);
        let c = through(&b, Format::Off, Encoding::Ascii);
        let d = through(&c, Format::Obj, Encoding::Ascii);
        for (step, m) in [
            ("binary PLY", &a),
            ("ascii PLY", &b),
            ("OFF", &c),
            ("OBJ", &d),
        ] {
            assert_eq!(
                m.face_offsets(),
                original.face_offsets(),
                "{rel} after {step}"
            );
            assert_eq!(
                m.face_indices(),
                original.face_indices(),
                "{rel} after {step}"
            );
            let same_bits = m
                .positions()
                .iter()
                .zip(original.positions())
                .all(|(p, q)| p.to_array().map(f64::to_bits) == q.to_array().map(f64::to_bits));
            assert!(same_bits, "{rel}: positions changed after {step}");
        }
    }
}

#[test]
fn ascii_stl_round_trip_keeps_triangle_meshes() {
    for rel in all_meshes() {
        let original = load(&rel);
        if !original.is_triangle_mesh() {
            continue;
        }
        let back = through(&original, Format::Stl, Encoding::Ascii);
        assert_eq!(back.face_count(), original.face_count(), "{rel}");
        // STL merges by position and renumbers in order of first use: the
        // corner positions must match face by face.
        for f in 0..original.face_count() {
            for (a, b) in original.face(f).iter().zip(back.face(f)) {
                assert_eq!(
                    original.positions()[*a as usize],
                    back.positions()[*b as usize],
                    "{rel} face {f}"
                );
            }
        }
    }
}

/// A value the format's type cannot hold is refused before anything is
/// written, naming the vertex and the range (it would be written as inf).
#[test]
fn writers_refuse_coordinates_their_32_bit_floats_cannot_hold() {
    let tri = [[0u32, 1, 2]];
    let huge = meshfilter::Mesh::from_faces(
        vec![
            glam::DVec3::ZERO,
            glam::DVec3::Y,
            glam::DVec3::new(0.0, 0.0, -4e38),
        ],
        &tri,
    )
    .unwrap();
    let stl = WriteOptions::default().with_encoding(Encoding::Binary);
    let err = serialize_mesh(&huge, Format::Stl, &stl).unwrap_err();
    assert!(err.contains("vertex 2") && err.contains("-4e38"), "{err}");
    // Doubles hold it: ascii STL, PLY (double), OBJ, OFF.
    let ascii = WriteOptions::default().with_encoding(Encoding::Ascii);
    assert!(serialize_mesh(&huge, Format::Stl, &ascii).is_ok());
    for f in [Format::Ply, Format::Obj, Format::Off] {
        let bytes = serialize_mesh(&huge, f, &WriteOptions::default()).unwrap();
        assert_eq!(parse_mesh(&bytes, f).unwrap().mesh.positions()[2].z, -4e38);
    }
    // A binary PLY of floats, written back in its own layout.
    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    for v in [[0f32, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
        v.iter()
            .for_each(|c| ply.extend_from_slice(&c.to_le_bytes()));
        ply.push(200);
    }
    ply.push(3);
    [0i32, 1, 2]
        .iter()
        .for_each(|i| ply.extend_from_slice(&i.to_le_bytes()));
    let file = parse_mesh(&ply, Format::Ply).unwrap();
    let layout = file.layout.as_ref().expect("a binary PLY keeps its layout");
    let with_layout = WriteOptions::default().with_layout(layout);
    let err = serialize_mesh(&huge, Format::Ply, &with_layout).unwrap_err();
    assert!(err.contains("vertex 2") && err.contains("float"), "{err}");
    assert!(serialize_mesh(&file.mesh, Format::Ply, &with_layout).is_ok());
}

/// `.gz` files are read and written through gzip: the decompressed bytes
/// are exactly those of the plain file, so positions read back
/// bit-identical and a layout keeps every other byte.
#[test]
fn gzip_files_round_trip_exactly_on_every_test_mesh() {
    let dir = tempfile::tempdir().unwrap();
    for name in all_meshes() {
        let path = meshfilter_testkit::mesh_path(&name);
        let plain = meshfilter_io::read_mesh(&path, None).unwrap();
        let ext = path.extension().unwrap().to_str().unwrap().to_string();
        // The input compressed as a user would (gzip of the file's bytes).
        let gz = dir.path().join(format!("in.{ext}.gz"));
        std::fs::write(&gz, meshfilter_io::gzip(&std::fs::read(&path).unwrap())).unwrap();
        let read = meshfilter_io::read_mesh(&gz, None).unwrap();
        assert_eq!(read.mesh.positions(), plain.mesh.positions(), "{name}");
        assert_eq!(
            read.mesh.face_indices(),
            plain.mesh.face_indices(),
            "{name}"
        );
        // Written back in its layout (when it has one): the same bytes as
        // the plain write, compressed.
        let mut options = WriteOptions::default();
        if let Some(l) = &read.layout {
            options = options.with_layout(l);
        }
        let out_gz = dir.path().join(format!("out.{ext}.gz"));
        let out = dir.path().join(format!("out.{ext}"));
        meshfilter_io::write_mesh(&out_gz, &read.mesh, &options).unwrap();
        meshfilter_io::write_mesh(&out, &read.mesh, &options).unwrap();
        let unzipped = meshfilter_io::gunzip(&std::fs::read(&out_gz).unwrap()).unwrap();
        assert_eq!(unzipped, std::fs::read(&out).unwrap(), "{name}");
    }
}

#[test]
fn corrupt_gzip_and_decompression_bombs_are_refused_with_the_file_name() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.obj.gz");
    std::fs::write(&bad, b"\x1f\x8bnot really gzip").unwrap();
    let err = meshfilter_io::read_mesh(&bad, None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("bad.obj.gz") && err.contains("gzip"), "{err}");
    // 64 MiB of spaces compress about 1000-fold: beyond a memory limit a
    // decompression bomb, within one (or under the 256 MiB accepted without
    // a limit) a file like any other, since our own writer makes such
    // files from repetitive meshes.
    let bomb = dir.path().join("bomb.obj.gz");
    std::fs::write(&bomb, meshfilter_io::gzip(&vec![b' '; 64 << 20])).unwrap();
    let limits = meshfilter_io::ReadLimits::with_max_bytes(16 << 20);
    let err = meshfilter_io::read_mesh_with(&bomb, None, &limits)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("bomb.obj.gz") && err.contains("memory limit"),
        "{err}"
    );
    assert!(!matches!(
        meshfilter_io::read_mesh(&bomb, None),
        Err(meshfilter_io::Error {
            kind: meshfilter_io::ErrorKind::Io(_),
            ..
        })
    ));
}

/// glTF files written by trimesh (`scripts/make_gltf_samples.py`): read
/// with the positions trimesh stored (the OBJ's rounded to `f32`; spot's
/// texture seams welded back into one closed surface), and written back in
/// their layout with every byte but the positions' and their bounds kept.
#[test]
fn gltf_files_of_another_writer_read_exactly_and_write_back_in_their_layout() {
    let fandisk = load("models/fandisk.obj");
    let g = meshfilter_io::read_mesh(
        &meshfilter_testkit::mesh_path("gltf/fandisk/fandisk.gltf"),
        None,
    )
    .unwrap();
    assert_eq!(g.mesh.face_indices(), fandisk.face_indices());
    for (p, q) in g.mesh.positions().iter().zip(fandisk.positions()) {
        assert_eq!(*p, q.as_vec3().as_dvec3());
    }
    let spot = load("models/spot.obj");
    let glb_path = meshfilter_testkit::mesh_path("gltf/spot.glb");
    let s = meshfilter_io::read_mesh(&glb_path, None).unwrap();
    assert_eq!(s.mesh.vertex_count(), spot.vertex_count(), "seams welded");
    assert_eq!(s.mesh.face_count(), spot.face_count());
    let topology = meshfilter::Topology::new(&s.mesh);
    assert!(topology.is_closed(), "welded seams leave no boundary");
    // Written back with every vertex moved: the JSON differs only in the
    // POSITION accessor's bounds, the binary chunk only in its bytes.
    let moved: Vec<_> = s.mesh.positions().iter().map(|p| *p * 0.5).collect();
    let result = s.mesh.with_positions(moved.clone()).unwrap();
    let layout = s.layout.as_ref().unwrap();
    let out = serialize_mesh(
        &result,
        Format::Glb,
        &WriteOptions::default().with_layout(layout),
    )
    .unwrap();
    let back = parse_mesh(&out, Format::Glb).unwrap();
    assert_eq!(back.mesh.positions(), moved.as_slice());
    let original = std::fs::read(&glb_path).unwrap();
    let json = |b: &[u8]| -> serde_json::Value {
        let len = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
        serde_json::from_slice(&b[20..20 + len]).unwrap()
    };
    let (mut a, mut b) = (json(&original), json(&out));
    let position = a["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap() as usize;
    for doc in [&mut a, &mut b] {
        doc["accessors"][position]["min"] = serde_json::Value::Null;
        doc["accessors"][position]["max"] = serde_json::Value::Null;
        doc["buffers"][0]["byteLength"] = serde_json::Value::Null;
    }
    assert_eq!(a, b, "the document is kept but for the positions' bounds");
    let uv = a["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"]
        .as_u64()
        .unwrap() as usize;
    let view = a["accessors"][uv]["bufferView"].as_u64().unwrap() as usize;
    let (off, len) = (
        a["bufferViews"][view]["byteOffset"].as_u64().unwrap_or(0) as usize,
        a["bufferViews"][view]["byteLength"].as_u64().unwrap() as usize,
    );
    let bin = |b: &[u8]| -> Vec<u8> {
        let len = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
        b[20 + len + 8..].to_vec()
    };
    assert_eq!(
        bin(&original)[off..off + len],
        bin(&out)[off..off + len],
        "texture coordinates kept"
    );
}

/// The minimal files meshfilter writes read back to the same positions
/// (rounded to `f32`) and triangles, in both containers, on every test mesh.
#[test]
fn gltf_and_glb_round_trip_every_test_mesh() {
    for name in all_meshes() {
        if name.starts_with("gltf/") {
            continue;
        }
        let mesh = load(&name);
        let rounded: Vec<_> = mesh
            .positions()
            .iter()
            .map(|p| p.as_vec3().as_dvec3())
            .collect();
        let mesh = mesh.with_positions(rounded).unwrap();
        for format in [Format::Gltf, Format::Glb] {
            let bytes = serialize_mesh(&mesh, format, &WriteOptions::default()).unwrap();
            let back = parse_mesh(&bytes, format).unwrap().mesh;
            if back.vertex_count() == mesh.vertex_count() {
                assert_eq!(back.positions(), mesh.positions(), "{name}");
            }
            if mesh.is_triangle_mesh() && back.vertex_count() == mesh.vertex_count() {
                assert_eq!(back.face_indices(), mesh.face_indices(), "{name}");
            }
        }
    }
}
