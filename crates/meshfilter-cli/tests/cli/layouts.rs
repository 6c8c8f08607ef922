//! What a filtered file keeps of its input (OBJ attributes, PLY properties).

use crate::common::*;

/// A filtered OBJ keeps the input's texture coordinates, normals, groups
/// and materials (only `v` coordinates change), with a warning that `vn`
/// are stale; a PLY output says what it cannot keep.
#[test]
fn obj_attributes_survive_filtering() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("mtllib m.mtl\no cap\n");
    // A bumpy 5 × 5 grid, one texture coordinate per vertex.
    for j in 0..5 {
        for i in 0..5 {
            let z = if (i + j) % 2 == 0 { 0.1 } else { 0.0 };
            text += &format!("v {i} {j} {z}\nvt {} {}\n", i as f64 / 4.0, j as f64 / 4.0);
        }
    }
    text += "vn 0 0 1\nusemtl skin\ns 1\n";
    for j in 0..4 {
        for i in 0..4 {
            let v = |a: usize, b: usize| {
                let k = 5 * b + a + 1;
                format!("{k}/{k}/1")
            };
            text += &format!("f {} {} {}\n", v(i, j), v(i + 1, j), v(i + 1, j + 1));
            text += &format!("f {} {} {}\n", v(i, j), v(i + 1, j + 1), v(i, j + 1));
        }
    }
    let src = write(dir.path(), "cap.obj", text.as_bytes());
    let out = dir.path().join("smooth.obj");
    for command in ["smooth", "denoise", "noise"] {
        let mut args = vec![
            command,
            src.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--force",
        ];
        if command == "noise" {
            args.extend(["--sigma", "0.1"]);
        }
        let o = meshfilter(&args);
        assert_eq!(o.status.code(), Some(0), "{command}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("vertex normals are written unchanged"),
            "{}",
            stderr(&o)
        );
        let written = std::fs::read_to_string(&out).unwrap();
        let keep = |l: &&str| !l.starts_with("v ");
        let (a, b): (Vec<&str>, Vec<&str>) = (
            text.lines().filter(keep).collect(),
            written.lines().filter(keep).collect(),
        );
        assert_eq!(a, b, "{command}: every line but the v lines is kept");
        let moved = written
            .lines()
            .zip(text.lines())
            .filter(|(w, t)| w.starts_with("v ") && w != t)
            .count();
        assert!(moved > 0, "{command}: no vertex moved");
        // The result reads back as a mesh with the same faces.
        let back = meshfilter_io::read_mesh(&out, None).unwrap().mesh;
        assert_eq!(back.face_count(), 32);
    }
    let ply = dir.path().join("smooth.ply");
    let o = meshfilter(&["smooth", src.to_str().unwrap(), "-o", ply.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("are not written to"), "{}", stderr(&o));
}

/// What a PLY holds beyond positions and faces (colours, an edge element)
/// is named in a warning when a result is written without it (in another
/// encoding, or by `convert`), never dropped silently.
#[test]
fn dropped_ply_properties_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let text = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
                property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 2\n\
                property list uchar int vertex_indices\nelement edge 1\nproperty int vertex1\nproperty int vertex2\n\
                end_header\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 9 9 9\n3 0 1 2\n3 0 2 3\n0 2\n";
    let src = write(dir.path(), "coloured.ply", text.as_bytes());
    let s = src.to_str().unwrap();
    let out = dir.path().join("out.ply");
    for args in [
        vec![
            "smooth",
            s,
            "-o",
            out.to_str().unwrap(),
            "--force",
            "--binary",
        ],
        vec!["convert", s, out.to_str().unwrap(), "--force"],
    ] {
        let o = meshfilter(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("vertex red, vertex green, vertex blue, element edge"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    // A plain PLY gives no such warning.
    let plain = dir.path().join("plain.ply");
    run_ok(&["convert", s, plain.to_str().unwrap(), "-q"]);
    let o = meshfilter(&[
        "smooth",
        plain.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--force",
    ]);
    assert!(!stderr(&o).contains("not written"), "{}", stderr(&o));
}

/// A binary PLY whose vertices carry colours is written back in its own
/// layout: every byte but the vertex coordinates is the input's (colours,
/// an edge element, the header), coordinates keep the file's `float` type;
/// an ascii output cannot keep them and says so.
#[test]
fn binary_ply_properties_survive_filtering() {
    let dir = tempfile::tempdir().unwrap();
    let (n, cells) = (6usize, 5usize);
    let mut bytes = format!(
        "ply\nformat binary_little_endian 1.0\ncomment scanner output\nelement vertex {}\n\
         property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n\
         property uchar blue\nelement face {}\nproperty list uchar int vertex_indices\n\
         element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n",
        n * n,
        2 * cells * cells
    )
    .into_bytes();
    for j in 0..n {
        for i in 0..n {
            let z = if (i + j) % 2 == 0 { 0.2f32 } else { 0.0 };
            for c in [i as f32, j as f32, z] {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
            bytes.extend_from_slice(&[(10 * i) as u8, (10 * j) as u8, 7]);
        }
    }
    for j in 0..cells {
        for i in 0..cells {
            let v = |a: usize, b: usize| (n * b + a) as i32;
            for tri in [
                [v(i, j), v(i + 1, j), v(i + 1, j + 1)],
                [v(i, j), v(i + 1, j + 1), v(i, j + 1)],
            ] {
                bytes.push(3);
                tri.iter()
                    .for_each(|k| bytes.extend_from_slice(&k.to_le_bytes()));
            }
        }
    }
    for k in [0i32, 7] {
        bytes.extend_from_slice(&k.to_le_bytes());
    }
    let src = write(dir.path(), "scan.ply", &bytes);
    let out = dir.path().join("smooth.ply");
    let o = meshfilter(&["smooth", src.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("not written"), "{}", stderr(&o));
    let written = std::fs::read(&out).unwrap();
    assert_eq!(written.len(), bytes.len());
    let body = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    assert_eq!(written[..body], bytes[..body], "the header is the input's");
    let (mut moved, record) = (0, 15);
    for k in 0..n * n {
        let (a, b) = (&bytes[body + record * k..], &written[body + record * k..]);
        assert_eq!(a[12..15], b[12..15], "vertex {k} keeps its colour");
        moved += usize::from(a[..12] != b[..12]);
    }
    assert!(moved > 0, "no vertex moved");
    let rest = body + record * n * n;
    assert_eq!(
        written[rest..],
        bytes[rest..],
        "faces and edges are the input's"
    );
    // The coordinates are the smoothing's, rounded to the file's float.
    let plain = dir.path().join("plain.ply");
    run_ok(&[
        "smooth",
        src.to_str().unwrap(),
        "-o",
        plain.to_str().unwrap(),
        "--ascii",
        "-q",
    ]);
    let exact = meshfilter_io::read_mesh(&plain, None).unwrap().mesh;
    let kept = meshfilter_io::read_mesh(&out, None).unwrap().mesh;
    for (p, q) in exact.positions().iter().zip(kept.positions()) {
        assert_eq!(p.as_vec3(), q.as_vec3());
    }
    let o = meshfilter(&[
        "smooth",
        src.to_str().unwrap(),
        "-o",
        plain.to_str().unwrap(),
        "--ascii",
        "--force",
    ]);
    assert!(
        stderr(&o).contains("vertex red, vertex green, vertex blue, element edge"),
        "{}",
        stderr(&o)
    );
}

/// An ascii PLY whose vertices carry colours is written back in its own
/// text: the header, the faces and the other elements byte for byte, each
/// vertex line with its colours and the new coordinates (the same values
/// as a plain result, bit for bit).
#[test]
fn ascii_ply_properties_survive_filtering() {
    let dir = tempfile::tempdir().unwrap();
    let header =
        "ply\nformat ascii 1.0\ncomment from a scanner\nelement vertex 5\nproperty float x\n\
                  property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n\
                  property uchar blue\nelement face 4\nproperty list uchar int vertex_indices\n\
                  element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
    let vertices = [
        "0 0 0 255 0 0",
        "1 0 0 0 255 0",
        "1 1 0 0 0 255",
        "0  1 0 9 9 9",
        "0.5 0.5 0.3 1 2 3",
    ];
    let rest = "3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4\n0 2\n";
    let text = format!("{header}{}\n{rest}", vertices.join("\n"));
    let src = write(dir.path(), "coloured.ply", text.as_bytes());
    let s = src.to_str().unwrap();
    let out = dir.path().join("out.ply");
    let o = meshfilter(&["smooth", s, "-o", out.to_str().unwrap(), "--steps", "4"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("not written"), "{}", stderr(&o));
    let written = String::from_utf8(std::fs::read(&out).unwrap()).unwrap();
    assert!(written.starts_with(header), "{written}");
    assert!(written.ends_with(rest), "{written}");
    let lines: Vec<&str> = written[header.len()..].lines().take(5).collect();
    for (line, before) in lines.iter().zip(vertices) {
        let (new, old): (Vec<&str>, Vec<&str>) = (
            line.split(' ').collect(),
            before.split_whitespace().collect(),
        );
        assert_eq!(new.len(), 6, "{line}");
        assert_eq!(new[3..], old[3..], "colours kept: {line}");
    }
    // The coordinates are exactly those of a plain (binary double) result.
    let plain = dir.path().join("plain.ply");
    let o = meshfilter(&[
        "smooth",
        s,
        "-o",
        plain.to_str().unwrap(),
        "--steps",
        "4",
        "-q",
        "--binary",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let kept = meshfilter_io::read_mesh(&out, None).unwrap();
    let exact = meshfilter_io::read_mesh(&plain, None).unwrap();
    assert_eq!(kept.mesh.positions(), exact.mesh.positions());
    assert!(
        kept.layout.is_some(),
        "the result is itself written back in its layout"
    );
}
