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
