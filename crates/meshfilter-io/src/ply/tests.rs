//! Tests of the PLY reader and writers.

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

#[test]
fn binary_header_ending_at_end_of_file_is_an_error_not_a_panic() {
    // Found by the mutation test: `end_header` without its newline put
    // the body start past the end of the file, and the size check
    // underflowed.
    let bytes = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty double x\n\
property double y\nproperty double z\nelement face 2\nproperty list uchar int vertex_indices\n\
end_header";
    assert!(read(bytes).is_err());
}

/// A 2 × 3 grid of vertices as two triangle strips joined by a restart:
/// `0 1 2 3` (two triangles) and `2 2 2 3 4 5`, whose two repeated
/// vertices make degenerate triangles (dropped) that keep the parity, as
/// strip joins do: two more triangles.
const STRIP_VERTICES: [[f32; 3]; 6] = [
    [0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [2.0, 0.0, 0.0],
    [2.0, 1.0, 0.0],
];
const STRIP: [i32; 11] = [0, 1, 2, 3, -1, 2, 2, 2, 3, 4, 5];

fn expected_strip_faces() -> Vec<Vec<u32>> {
    // Even positions as given, odd ones with the first two swapped.
    vec![vec![0, 1, 2], vec![2, 1, 3], vec![2, 3, 4], vec![4, 3, 5]]
}

#[test]
fn tristrips_are_read_as_consistently_oriented_triangles() {
    let header = |enc: &str| {
        format!("ply\nformat {enc} 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n")
    };
    let mut ascii = header("ascii");
    for v in STRIP_VERTICES {
        ascii.push_str(&format!("{} {} {}\n", v[0], v[1], v[2]));
    }
    ascii.push_str(&format!(
        "{} {}\n",
        STRIP.len(),
        STRIP.map(|i| i.to_string()).join(" ")
    ));
    let mut big = header("binary_big_endian").into_bytes();
    for c in STRIP_VERTICES.iter().flatten() {
        big.extend_from_slice(&c.to_be_bytes());
    }
    big.extend_from_slice(&(STRIP.len() as i32).to_be_bytes());
    for i in STRIP {
        big.extend_from_slice(&i.to_be_bytes());
    }
    for bytes in [ascii.into_bytes(), big] {
        let c = read(&bytes).unwrap();
        let faces: Vec<Vec<u32>> = c.mesh.faces().map(|f| f.to_vec()).collect();
        assert_eq!(faces, expected_strip_faces());
        // Every triangle faces the same way (-z for this winding).
        let n: Vec<f64> = c
            .mesh
            .faces()
            .map(|f| meshfilter::mesh::geometry::face_normal(c.mesh.positions(), f).z)
            .collect();
        assert!(n.iter().all(|z| *z == n[0] && z.abs() == 1.0), "{n:?}");
        assert!(
            !c.skipped.iter().any(|s| s.contains("tristrips")),
            "{:?}",
            c.skipped
        );
    }
}

#[test]
fn a_strip_index_out_of_range_names_its_line() {
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2 9\n";
    let e = match read(text.as_bytes()) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("index 9 of 3 vertices was accepted"),
    };
    assert!(
        e.starts_with("line 13:") && e.contains("vertex index 9"),
        "{e}"
    );
}
