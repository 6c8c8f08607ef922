//! Tests that run the built `meshfilter` binary: exit codes, messages, files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn meshfilter(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshfilter"))
        .args(args)
        .output()
        .expect("run meshfilter")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs meshfilter, asserts success, returns its standard output.
fn run_ok(args: &[&str]) -> String {
    let o = meshfilter(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Asserts exit code 1 and a one-line message naming the file and the problem.
fn assert_bad_file(path: &Path, expected: &str) {
    let o = meshfilter(&["info", path.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{}: {err}", path.display());
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains(&path.display().to_string()),
        "message must name the file: {err}"
    );
    assert!(err.contains(expected), "expected {expected:?} in: {err}");
}

fn ply_binary(vertices: &[[f32; 3]], faces: &[&[i32]]) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        vertices.len(),
        faces.len()
    )
    .into_bytes();
    for v in vertices {
        for c in v {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    for f in faces {
        b.push(f.len() as u8);
        for i in *f {
            b.extend_from_slice(&i.to_le_bytes());
        }
    }
    b
}

const TRI: &[[f32; 3]] = &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

#[test]
fn bad_files_give_exit_1_and_a_located_message() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        // Empty files.
        ("empty.obj", vec![], "line 1: expected OBJ statements (v, f), found an empty file"),
        ("empty.ply", vec![], "line 1: expected \"ply\", found an empty file"),
        ("empty.off", vec![], "line 1: expected \"OFF\", found an empty file"),
        ("empty.stl", vec![], "byte 0: expected an STL header, found an empty file"),
        // Wrong or truncated headers.
        ("wrong.ply", b"PLY\nformat ascii 1.0\n".to_vec(), "line 1: expected \"ply\", found \"PLY\""),
        ("wrong.off", b"OF\n3 1 0\n".to_vec(), "line 1: expected \"OFF\", found \"OF\""),
        ("header.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n".to_vec(), "line 5: expected end_header, found end of file"),
        ("format.ply", b"ply\nformat binary_middle_endian 1.0\nend_header\n".to_vec(), "line 2: expected ascii, binary_little_endian or binary_big_endian, found \"binary_middle_endian\""),
        ("header.stl", b"\x00\x01binary".to_vec(), "byte 8: expected an 84-byte binary STL header, found end of file after 8 bytes"),
        ("counts.off", b"OFF\n".to_vec(), "line 2: expected vertex and face counts, found end of file"),
        // Truncated binary bodies.
        ("body.ply", { let mut b = ply_binary(TRI, &[&[0, 1, 2]]); b.truncate(b.len() - 2); b }, "byte 206: expected 12 more bytes of face 0 (of 1), found end of file"),
        ("vbody.ply", { let mut b = ply_binary(TRI, &[&[0, 1, 2]]); b.truncate(b.len() - 20); b }, "expected 12 more bytes of vertex 2 (of 3), found end of file"),
        ("body.stl", { let mut b = vec![0u8; 80]; b.extend_from_slice(&2u32.to_le_bytes()); b.extend_from_slice(&[0u8; 70]); b }, "byte 134: expected 50 bytes of triangle 1 (of 2), found end of file"),
        // Non-numeric and NaN coordinates.
        ("text.obj", b"v 0 0 0\nv 1 zero 0\n".to_vec(), "line 2: expected a y coordinate, found \"zero\""),
        ("text.off", b"OFF\n3 1 0\n0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n".to_vec(), "line 4: expected a z coordinate, found \"x\""),
        ("text.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 one 0\n".to_vec(), "line 8: expected a number for y of vertex 0 (of 1), found \"one\""),
        ("nan.obj", b"v 0 0 0\nv 1 NaN 0\n".to_vec(), "line 2: expected a y coordinate (a finite number), found \"NaN\""),
        ("nan.off", b"OFF\n3 1 0\n0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n".to_vec(), "line 4: expected a z coordinate (a finite number), found \"nan\""),
        ("nan.ply", ply_binary(&[[0.0, 0.0, 0.0], [1.0, f32::NAN, 0.0], [0.0, 1.0, 0.0]], &[&[0, 1, 2]]), "expected a finite y coordinate of vertex 1, found NaN"),
        ("nan.stl", b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 inf\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n".to_vec(), "line 5: expected a z coordinate (a finite number), found \"inf\""),
        // Coordinates whose squared areas would overflow.
        ("huge.obj", b"v 0 0 0\nv 0 -2e300 0\nv 0 1 0\nf 1 2 3\n".to_vec(), "vertex 1: coordinate y is -2e300, beyond the supported ±1e75 (squared face areas would overflow): rescale the mesh"),
        // Indices out of range.
        ("range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n".to_vec(), "line 4: face 0: vertex index 4 is out of range (the mesh has 3 vertices)"),
        ("negative.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n".to_vec(), "line 4: expected a vertex index in 1..=3 or -3..=-1, found \"-4\""),
        ("range.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n".to_vec(), "line 6: face 0: vertex index 3 is out of range (the mesh has 3 vertices)"),
        ("range.ply", ply_binary(TRI, &[&[0, 1, 7]]), "face 0: vertex index 7 is out of range (the mesh has 3 vertices)"),
        // Faces with two vertices.
        ("two.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n".to_vec(), "line 4: face 0: has 2 vertices, a face needs at least 3"),
        ("two.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n".to_vec(), "line 6: face 0: has 2 vertices, a face needs at least 3"),
        ("two.ply", ply_binary(TRI, &[&[0, 1]]), "face 0: has 2 vertices, a face needs at least 3"),
        // Repeated vertex in a face.
        ("repeat.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 1\n".to_vec(), "line 4: face 0: vertex 0 appears more than once"),
    ];
    for (name, bytes, expected) in cases {
        let p = write(d, name, &bytes);
        assert_bad_file(&p, expected);
    }
}

#[test]
fn missing_file_and_unknown_extension() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nope.obj");
    let o = meshfilter(&["info", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("nope.obj"), "{err}");
    // The operating system's reason, once (not repeated by the error chain).
    assert_eq!(err.matches("os error").count(), 1, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    let q = write(dir.path(), "mesh.xyz", b"v 0 0 0\n");
    let o = meshfilter(&["info", q.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("cannot tell the format"),
        "{}",
        stderr(&o)
    );
    // A directory, or a missing file without an extension, is reported as
    // such (not as an unknown format).
    let o = meshfilter(&["info", dir.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("directory"), "{}", stderr(&o));
    let o = meshfilter(&["info", dir.path().join("nothing").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("os error"), "{}", stderr(&o));
    // `-` reads standard input (with --input-format); `-o -` is refused
    // up front instead of creating a file named "-".
    let tri = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let mut child = Command::new(env!("CARGO_BIN_EXE_meshfilter"))
        .args(["info", "-", "--input-format", "obj"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::io::Write::write_all(&mut child.stdin.take().unwrap(), tri).unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains("faces                  1"));
    let o = meshfilter(&["info", "-"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--input-format"), "{}", stderr(&o));
    let r0 = write(dir.path(), "t.obj", tri);
    let o = Command::new(env!("CARGO_BIN_EXE_meshfilter"))
        .current_dir(dir.path())
        .args(["smooth", r0.to_str().unwrap(), "-o", "-"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.path().join("-").exists());
    // --input-format overrides the extension.
    let r = write(
        dir.path(),
        "tri.txt",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let o = meshfilter(&["info", r.to_str().unwrap(), "--input-format", "obj"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn usage_errors_exit_2() {
    assert_eq!(meshfilter(&["info"]).status.code(), Some(2));
    assert_eq!(meshfilter(&["frobnicate"]).status.code(), Some(2));
    assert_eq!(
        meshfilter(&["info", "x.obj", "--input-format", "dwg"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(meshfilter(&["--help"]).status.code(), Some(0));
}

#[test]
fn convert_is_atomic_and_protects_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let src = write(
        dir.path(),
        "tri.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let s = src.to_str().unwrap();
    let out = dir.path().join("tri.ply");
    let o = meshfilter(&["convert", s, out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read(&out)
        .unwrap()
        .starts_with(b"ply\nformat binary_little_endian"));
    let o = meshfilter(&["convert", s, out.to_str().unwrap(), "--ascii"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(std::fs::read(&out)
        .unwrap()
        .starts_with(b"ply\nformat ascii"));
    // No temporary files are left behind.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // The input is never overwritten without --force.
    let before = std::fs::read(&src).unwrap();
    let o = meshfilter(&["convert", s, s]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--force"));
    assert_eq!(std::fs::read(&src).unwrap(), before);
    let o = meshfilter(&["convert", s, s, "--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // A failed read leaves an existing output untouched.
    let bad = write(dir.path(), "bad.obj", b"v 0 0\n");
    let kept = std::fs::read(&out).unwrap();
    let o = meshfilter(&["convert", bad.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read(&out).unwrap(), kept);
    // An unwritable destination is a runtime error naming it.
    let o = meshfilter(&["convert", s, "/nonexistent-dir/x.ply"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("/nonexistent-dir/x.ply"));
}

/// A directory, an unknown extension or a missing directory as output is
/// reported before the input is even read (so a long job never ends on an
/// output it cannot write): here the input is malformed, and the message
/// is still about the output.
#[test]
fn outputs_are_checked_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let bad_input = write(dir.path(), "bad.obj", b"v 0 0\n");
    let input = bad_input.to_str().unwrap();
    let d = dir.path().to_str().unwrap();
    let unknown = dir.path().join("out.xyz");
    let missing = dir.path().join("no-such-dir").join("out.obj");
    let cases: [(&str, i32, &str); 3] = [
        (d, 2, "is a directory"),
        (unknown.to_str().unwrap(), 2, "--output-format"),
        (missing.to_str().unwrap(), 1, "does not exist"),
    ];
    for (output, code, expected) in cases {
        for args in [
            vec!["smooth", input, "-o", output],
            vec!["denoise", input, "-o", output],
            vec!["generate", "cube", "-o", output],
        ] {
            let o = meshfilter(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
            assert!(
                err.contains(output) && err.contains(expected),
                "{args:?}: {err}"
            );
        }
    }
    // --output-format makes any name writable.
    let plain = dir.path().join("result");
    run_ok(&[
        "generate",
        "cube",
        "-o",
        plain.to_str().unwrap(),
        "--output-format",
        "off",
    ]);
    assert!(std::fs::read(&plain).unwrap().starts_with(b"OFF"));
}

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
/// is named in a warning when a result is written, never dropped silently.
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
        vec!["smooth", s, "-o", out.to_str().unwrap(), "--force"],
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

#[test]
fn info_matches_independent_counts() {
    let golden: serde_json::Value =
        serde_json::from_str(include_str!("golden/info_counts.json")).unwrap();
    let root = meshfilter_testkit::test_meshes();
    let map = golden.as_object().unwrap();
    assert!(map.len() >= 20);
    for (rel, expected) in map {
        let p = root.join(rel);
        let o = meshfilter(&["info", "--json", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{rel}: {}", stderr(&o));
        let got: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for key in [
            "vertices",
            "faces",
            "edges",
            "boundary_edges",
            "singular_edges",
            "components",
        ] {
            assert_eq!(got[key], expected[key], "{rel}: {key}");
        }
        for key in [
            "regular_edges",
            "boundary_loops",
            "degenerate_faces",
            "mean_edge_length",
        ] {
            assert!(!got[key].is_null(), "{rel}: missing {key}");
        }
    }
}

#[test]
fn round_trip_through_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/suzanne.obj");
    let chain = ["a.ply", "b.ply", "c.off", "d.obj"];
    let mut prev = src.clone();
    for (k, name) in chain.iter().enumerate() {
        let next = dir.path().join(name);
        let mut args = vec!["convert", prev.to_str().unwrap(), next.to_str().unwrap()];
        if k == 1 {
            args.push("--ascii");
        }
        let o = meshfilter(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        prev = next;
    }
    let a = meshfilter_io::read_mesh(&src, None).unwrap().mesh;
    let b = meshfilter_io::read_mesh(&prev, None).unwrap().mesh;
    assert_eq!(a, b);
}

/// Runs `smooth` with `args` on `input`, returns the output mesh.
fn smooth_cli(input: &Path, out: &Path, args: &[&str]) -> meshfilter::Mesh {
    let mut all = vec![
        "smooth",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    let o = meshfilter(&all);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    meshfilter_io::read_mesh(out, None).unwrap().mesh
}

#[test]
fn smooth_defaults_are_the_papers_taubin_filter() {
    use meshfilter::filter::Filter;
    use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
    use meshfilter::smooth::{apply_filter, LoopOptions};
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/face.obj");
    let cli = smooth_cli(&src, &dir.path().join("s.ply"), &[]);
    let mesh = meshfilter_io::read_mesh(&src, None).unwrap().mesh;
    let topology = meshfilter::Topology::new(&mesh);
    let constraints = meshfilter::constraints::Constraints::none();
    let mut op =
        IsotropicLaplacian::new(&mesh, &topology, EdgeCost::Uniform, &constraints).unwrap();
    let mut x = mesh.positions().to_vec();
    let filter = Filter::taubin(0.6307, -0.6732, 10).unwrap();
    apply_filter(
        &mut op,
        &mut x,
        &filter,
        LoopOptions::default(),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(
        cli.positions(),
        &x[..],
        "default smooth must be Taubin 0.6307|-0.6732, 10 steps"
    );
    assert_eq!(cli.face_indices(), mesh.face_indices());
}

/// Runs `smooth --fix fix`, asserts exit 1, returns the message.
fn smooth_fix_fails(src: &Path, out: &Path, fix: &Path) -> String {
    let o = meshfilter(&[
        "smooth",
        src.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--force",
        "--fix",
        fix.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    err
}

#[test]
fn smooth_fixed_vertices_do_not_move_and_bad_fix_files_are_located() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/face.obj");
    let fix = write(dir.path(), "fix.txt", b"# anchors\n0\n17 # nose\n\n250\n");
    let out = dir.path().join("f.obj");
    let a = meshfilter_io::read_mesh(&src, None).unwrap().mesh;
    let b = smooth_cli(
        &src,
        &out,
        &["--fix", fix.to_str().unwrap(), "--filter", "laplacian"],
    );
    for v in [0usize, 17, 250] {
        assert_eq!(a.positions()[v], b.positions()[v], "vertex {v} moved");
    }
    assert_ne!(a.positions()[1], b.positions()[1]);
    for (name, text, expected) in [
        (
            "bad.txt",
            &b"0\n1\n99999999\n"[..],
            ["line 3", "out of range"],
        ),
        ("junk.txt", &b"0\nseven\n"[..], ["line 2", "\"seven\""]),
    ] {
        let file = write(dir.path(), name, text);
        let err = smooth_fix_fails(&src, &out, &file);
        assert!(
            err.contains(name) && expected.iter().all(|e| err.contains(e)),
            "{err}"
        );
    }
}

#[test]
fn fix_accepts_a_selection_mesh_matched_by_position() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/face.obj");
    let a = meshfilter_io::read_mesh(&src, None).unwrap().mesh;
    // A selection as MeshLab would save it: a separate point set (here PLY,
    // float32 like most exports) holding some of the mesh's vertices.
    let chosen = [3usize, 40, 41, 300];
    let mut text = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        chosen.len()
    );
    for &v in &chosen {
        let p = a.positions()[v].as_vec3();
        text += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    let selection = write(dir.path(), "selection.ply", text.as_bytes());
    let out = dir.path().join("s.obj");
    let b = smooth_cli(
        &src,
        &out,
        &[
            "--fix",
            selection.to_str().unwrap(),
            "--filter",
            "laplacian",
        ],
    );
    for v in chosen {
        assert_eq!(a.positions()[v], b.positions()[v], "vertex {v} moved");
    }
    let moved = (0..a.vertex_count())
        .filter(|&v| a.positions()[v] != b.positions()[v])
        .count();
    assert!(moved + chosen.len() >= a.vertex_count() - 5, "{moved}");
    // A point that is not on the mesh is named with its file and index.
    let stray = write(dir.path(), "stray.obj", b"v 0 0 0\nv 1000 1000 1000\n");
    let err = smooth_fix_fails(&src, &out, &stray);
    assert!(
        err.contains("stray.obj") && err.contains("not a vertex of the mesh"),
        "{err}"
    );
}

#[test]
fn smooth_rejects_impossible_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/face.obj");
    let out = dir.path().join("o.obj");
    let run = |extra: &[&str]| {
        let mut all = vec!["smooth", src.to_str().unwrap(), "-o", out.to_str().unwrap()];
        all.extend_from_slice(extra);
        meshfilter(&all)
    };
    for (args, expected) in [
        (&["--filter", "laplacian", "--lambda", "-0.5"][..], "lambda"),
        (&["--filter", "laplacian", "--lambda", "0"][..], "lambda"),
        (&["--lambda", "0.6", "--mu", "-0.5"][..], "mu"),
        (&["--steps", "-3"][..], "steps"),
        (&["--steps", "99999999999999"][..], "at most 10000000 steps"),
        (
            &["--filter", "laplacian", "--mu", "-0.7"][..],
            "--mu does not apply",
        ),
        (&["--filter", "list"][..], "--lambdas"),
        (&["--filter", "sinc", "--pass-band", "2.5"][..], "pass"),
        (&["--filter", "sinc", "--nonlinear"][..], "--nonlinear"),
        (&["--lambda", "NaN", "--filter", "laplacian"][..], "lambda"),
        (&["--weights", "magic"][..], "magic"),
    ] {
        let o = run(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.to_lowercase().contains(&expected.to_lowercase()),
            "{args:?}: {err}"
        );
        assert!(!out.exists(), "{args:?} wrote an output");
    }
    // An unstable explicit schedule runs, with a warning.
    let o = run(&["--filter", "list", "--lambdas", "1.5,1.5"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("amplifies"), "{}", stderr(&o));
}

#[test]
fn smooth_every_option_combination_runs_without_nan() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/face.obj");
    let out = dir.path().join("o.ply");
    for args in [
        &["--weights", "fujiwara", "--nonlinear"][..],
        &["--weights", "cotan", "--boundary", "project"][..],
        &["--boundary", "curve", "--crease-angle", "60"][..],
        &[
            "--boundary",
            "fixed",
            "--filter",
            "sinc",
            "--window",
            "hamming",
        ][..],
        &["--filter", "taubin", "--pass-band", "0.1", "--steps", "20"][..],
        &[
            "--filter",
            "list",
            "--lambdas",
            "0.5,-0.53",
            "--weights",
            "cotan",
            "--nonlinear",
            "--refresh-every",
            "2",
        ][..],
    ] {
        let mut all = args.to_vec();
        all.push("--force");
        let m = smooth_cli(&src, &out, &all);
        assert!(m.positions().iter().all(|p| p.is_finite()), "{args:?}");
    }
}

#[test]
fn normals_writes_unit_face_normals_as_ply_and_keeps_fixed_faces() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/face.obj");
    let out = dir.path().join("n.ply");
    let o = meshfilter(&[
        "normals",
        src.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--fix-faces",
        "boundary",
        "--normal-weights",
        "bilateral",
        "--normal-steps",
        "10",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("mean angular change"));
    let file = meshfilter_io::read_mesh(&out, None).unwrap();
    let input = meshfilter_io::read_mesh(&src, None).unwrap().mesh;
    assert_eq!(file.mesh, input, "the mesh itself is unchanged");
    let n = file.face_normals.expect("per-face nx ny nz");
    let n0 = meshfilter::geometry::face_normals(&input);
    let topology = meshfilter::Topology::new(&input);
    let mut changed = 0;
    for f in 0..n.len() {
        assert!((n[f].length() - 1.0).abs() < 1e-12 || n0[f] == glam::DVec3::ZERO);
        if topology.boundary_faces()[f] {
            assert_eq!(n[f], n0[f], "boundary face {f} is fixed");
        } else if n[f] != n0[f] {
            changed += 1;
        }
    }
    assert!(changed > n.len() / 2);
    // Not PLY, unknown flags for the filter, bad face file: clear errors.
    for (args, code, expected) in [
        (vec!["-o", "x.obj"], 2, "PLY"),
        (vec!["-o", "x.ply", "--normal-mu", "-0.5"], 2, "--normal-mu"),
        (
            vec!["-o", "x.ply", "--normal-filter", "list"],
            2,
            "--normal-lambdas",
        ),
        (vec!["-o", "x.ply", "--normal-lambda", "0"], 2, "lambda"),
        (
            vec![
                "-o",
                "x.ply",
                "--sigma-s",
                "-1",
                "--normal-weights",
                "bilateral",
            ],
            2,
            "sigma",
        ),
    ] {
        let mut all = vec!["normals", src.to_str().unwrap()];
        let target = dir.path().join(args[1]);
        all.push(args[0]);
        all.push(target.to_str().unwrap());
        all.extend_from_slice(&args[2..]);
        let o = meshfilter(&all);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
    }
    let bad = write(dir.path(), "faces.txt", b"3\n-1\n");
    let o = meshfilter(&[
        "normals",
        src.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--force",
        "--fix-faces",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("faces.txt: line 2"), "{}", stderr(&o));
}

#[test]
fn noise_denoise_compare_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let clean = dir.path().join("clean.ply");
    let noisy = dir.path().join("noisy.ply");
    let out = dir.path().join("out.ply");
    let p = |x: &PathBuf| x.to_str().unwrap().to_string();
    let ok = run_ok;
    ok(&[
        "generate",
        "icosphere",
        "--resolution",
        "4",
        "-o",
        &p(&clean),
    ]);
    ok(&[
        "noise",
        &p(&clean),
        "-o",
        &p(&noisy),
        "--sigma",
        "0.3",
        "--seed",
        "4",
    ]);
    let again = dir.path().join("again.ply");
    ok(&[
        "noise",
        &p(&clean),
        "-o",
        &p(&again),
        "--sigma",
        "0.3",
        "--seed",
        "4",
    ]);
    assert_eq!(
        std::fs::read(&noisy).unwrap(),
        std::fs::read(&again).unwrap(),
        "--seed is deterministic"
    );
    let metric = |file: &PathBuf| -> serde_json::Value {
        serde_json::from_str(&ok(&["compare", &p(file), &p(&clean), "--json"])).unwrap()
    };
    let before = metric(&noisy);
    for key in [
        "mean_angle_deg",
        "ev",
        "ev_rel",
        "mean_dist",
        "hausdorff",
        "volume_change",
        "tangential_rms",
    ] {
        assert!(before[key].is_number(), "{key} missing: {before}");
    }
    let text = ok(&["denoise", &p(&noisy), "-o", &p(&out)]);
    assert!(text.contains("psi"), "{text}");
    let after = metric(&out);
    assert!(
        after["mean_angle_deg"].as_f64().unwrap()
            < 0.5 * before["mean_angle_deg"].as_f64().unwrap()
    );
    let text = ok(&[
        "denoise",
        &p(&noisy),
        "-o",
        &p(&out),
        "--force",
        "--integrate",
        "solve",
    ]);
    assert!(
        text.contains("conjugate-gradient iterations") && text.contains("integrability"),
        "{text}"
    );
    ok(&[
        "denoise",
        &p(&noisy),
        "-o",
        &p(&out),
        "--force",
        "--preset",
        "fig1",
        "--normal-weights",
        "bilateral",
    ]);
    // Errors.
    let tetra = write(
        dir.path(),
        "t.off",
        b"OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n",
    );
    let o = meshfilter(&["compare", &p(&tetra), &p(&clean)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("vertices"), "{}", stderr(&o));
    for args in [
        vec![
            "noise",
            &p(&clean),
            "-o",
            &p(&out),
            "--force",
            "--sigma",
            "-1",
        ],
        vec![
            "noise",
            &p(&clean),
            "-o",
            &p(&out),
            "--force",
            "--sigma",
            "0.1",
            "--impulsive",
            "1.5",
        ],
        vec![
            "denoise",
            &p(&noisy),
            "-o",
            &p(&out),
            "--force",
            "--fidelity",
            "0.1",
        ],
        vec![
            "denoise",
            &p(&noisy),
            "-o",
            &p(&out),
            "--force",
            "--vertex-lambda",
            "0",
        ],
    ] {
        let o = meshfilter(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
}

/// Decodes a PNG into (width, height, RGB bytes).
fn read_png(path: &Path) -> (usize, usize, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width as usize, info.height as usize, buf)
}

#[test]
fn render_frames_every_model() {
    let dir = tempfile::tempdir().unwrap();
    for name in meshfilter_testkit::models() {
        let src = meshfilter_testkit::mesh_path(&name);
        let out = dir.path().join("m.png");
        let o = meshfilter(&[
            "render",
            src.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "160x184",
            "--force",
        ]);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        let (w, h, px) = read_png(&out);
        assert_eq!((w, h), (160, 184));
        // Below the title: the mesh covers a reasonable part and its
        // bounding box spans most of the panel in one direction.
        let (mut n, mut bbox) = (0usize, [w, h, 0, 0]);
        for y in 24..h {
            for x in 0..w {
                let p = &px[3 * (y * w + x)..3 * (y * w + x) + 3];
                if p != [255, 255, 255] {
                    n += 1;
                    bbox = [
                        bbox[0].min(x),
                        bbox[1].min(y),
                        bbox[2].max(x),
                        bbox[3].max(y),
                    ];
                }
            }
        }
        let cover = n as f64 / (w * (h - 24)) as f64;
        let span = ((bbox[2] - bbox[0]) as f64 / w as f64)
            .max((bbox[3] - bbox[1]) as f64 / (h - 24) as f64);
        assert!(cover > 0.08, "{name}: covers {cover:.3}");
        assert!(span > 0.8 && span <= 1.0, "{name}: spans {span:.3}");
    }
}

#[test]
fn render_options_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let a = meshfilter_testkit::mesh_path("denoising/Fandisk0.3/Noisy.obj");
    let b = meshfilter_testkit::mesh_path("denoising/Fandisk0.3/Original.obj");
    let out = dir.path().join("x.png");
    let o = meshfilter(&[
        "render",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--titles",
        "noisy,truth",
        "--color-by",
        "error",
        "--truth",
        b.to_str().unwrap(),
        "--view",
        "side",
        "--edges",
        "--crease-angle",
        "40",
        "--fix-faces",
        "boundary",
        "--size",
        "200x150",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (w, h, _) = read_png(&out);
    assert_eq!((w, h), (400, 150 + 40), "two panels and a colour bar");
    for (args, expected) in [
        (vec!["--size", "10x10"], "--size"),
        (vec!["--titles", "one"], "titles"),
        (vec!["--color-by", "error"], "--truth"),
    ] {
        let mut all = vec![
            "render",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--force",
        ];
        all.extend_from_slice(&args);
        let o = meshfilter(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
    }
    let o = meshfilter(&[
        "render",
        a.to_str().unwrap(),
        "-o",
        dir.path().join("x.jpg").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn demo_writes_picture_and_metrics_and_reproduces_the_claims() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let t = std::time::Instant::now();
    let o = meshfilter(&["demo", "-o", out.to_str().unwrap(), "--panel-size", "200"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(t.elapsed().as_secs() < 60);
    let (w, h, _) = read_png(&out.join("demo.png"));
    assert_eq!((w, h), (800, 240));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let get = |method: &str, key: &str| m[method][key].as_f64().unwrap();
    // Laplacian shrinks; Taubin keeps the volume but drifts tangentially;
    // the paper's algorithm drifts least at comparable smoothness.
    assert!(get("laplacian", "volume_change") < get("taubin", "volume_change") - 0.002);
    assert!((get("taubin", "volume_change") - get("noisy", "volume_change")).abs() < 0.002);
    assert!(get("taubin", "tangential_rms") > 2.0 * get("paper", "tangential_rms"));
    assert!(get("laplacian", "tangential_rms") > 2.0 * get("paper", "tangential_rms"));
    assert!(get("paper", "mean_angle_deg") <= get("taubin", "mean_angle_deg"));
    for f in ["clean", "noisy", "laplacian", "taubin", "paper"] {
        assert!(out.join(format!("{f}.obj")).exists());
    }
}

#[test]
fn spectrum_json_plot_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let knight = meshfilter_testkit::mesh_path("models/decimated-knight.off");
    let k = knight.to_str().unwrap();
    let o = meshfilter(&[
        "spectrum",
        k,
        "--json",
        "--filter",
        "laplacian",
        "--lambda",
        "0.5",
        "--steps",
        "10",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let eig: Vec<f64> = j["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let tr: Vec<f64> = j["transfer"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(eig.len(), 502);
    assert!(eig.windows(2).all(|w| w[0] <= w[1]), "ascending");
    for (k, f) in eig.iter().zip(&tr) {
        assert!((f - (1.0 - 0.5 * k).powi(10)).abs() < 1e-12);
    }
    let svg = dir.path().join("s.svg");
    let o = meshfilter(&["spectrum", k, "--plot", svg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "eigenvalues of K",
        "transfer function",
        "energy of the vertex positions",
        "frequency k",
        "mesh eigenvalues",
        "after the filter",
    ] {
        assert!(text.contains(label), "{label} missing from the plot");
    }
    let o = meshfilter(&["spectrum", k, "--modes", "5", "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["method"], "lanczos");
    assert_eq!(j["eigenvalues"].as_array().unwrap().len(), 5);
    let o = meshfilter(&["spectrum", k, "--normals", "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(j["integrability"].as_f64().unwrap() < 1e-10);
    let png = dir.path().join("s.png");
    let o = meshfilter(&["spectrum", k, "--plot", png.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (w, h, px) = read_png(&png);
    assert_eq!((w, h), (900, 990));
    let drawn = px.chunks(3).filter(|p| p != &[255, 255, 255]).count();
    assert!(drawn > w * h / 50, "the PNG plot is blank");
    for args in [
        vec!["--boundary", "curve"],
        vec!["--nonlinear"],
        vec!["--plot", "x.jpg"],
        vec!["--modes", "0"],
    ] {
        let mut all = vec!["spectrum", k];
        all.extend_from_slice(&args);
        let o = meshfilter(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn every_command_handles_meshes_without_faces_and_single_triangles() {
    let dir = tempfile::tempdir().unwrap();
    let empty = write(
        dir.path(),
        "empty.off",
        b"OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n",
    );
    let tri = write(
        dir.path(),
        "tri.off",
        b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    );
    for f in [&empty, &tri] {
        let f = f.to_str().unwrap();
        let o = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
        let runs: Vec<Vec<String>> = vec![
            vec!["smooth".into(), f.into(), "-o".into(), o("s.off")],
            vec!["normals".into(), f.into(), "-o".into(), o("n.ply")],
            vec!["denoise".into(), f.into(), "-o".into(), o("d.off")],
            vec![
                "denoise".into(),
                f.into(),
                "-o".into(),
                o("d.off"),
                "--integrate".into(),
                "solve".into(),
            ],
            vec!["spectrum".into(), f.into(), "--json".into()],
            vec!["spectrum".into(), f.into(), "--normals".into()],
            vec!["render".into(), f.into(), "-o".into(), o("r.png")],
            vec!["compare".into(), f.into(), f.into(), "--json".into()],
            vec![
                "noise".into(),
                f.into(),
                "-o".into(),
                o("z.off"),
                "--sigma".into(),
                "0.1".into(),
            ],
        ];
        for mut args in runs {
            args.push("--force".into());
            if args[0] == "spectrum" || args[0] == "compare" {
                args.pop();
            }
            let refs: Vec<&str> = args.iter().map(String::as_str).collect();
            let out = meshfilter(&refs);
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
            let stdout = String::from_utf8_lossy(&out.stdout);
            assert!(!stdout.contains("NaN"), "{args:?}");
            // An empty f64 sum is −0.0: it must not reach the reports.
            assert!(!stdout.contains("-0.0"), "{args:?}: {stdout}");
        }
    }
}

/// `denoise --presmooth-boundary`: the boundary of a grid with in-plane
/// noise gets shorter (the noise is smoothed away along the boundary), the
/// interior is denoised as before, and the flags are checked.
#[test]
fn denoise_presmooths_the_boundary_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    for args in [
        vec![
            "generate",
            "grid",
            "--resolution",
            "30",
            "-o",
            &p("grid.obj"),
        ],
        vec![
            "noise",
            &p("grid.obj"),
            "-o",
            &p("noisy.obj"),
            "--sigma",
            "0.3",
            "--direction",
            "random",
        ],
    ] {
        let o = meshfilter(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    }
    let boundary_length = |path: &str| {
        let m = meshfilter_io::read_mesh(Path::new(path), None)
            .unwrap()
            .mesh;
        let t = meshfilter::Topology::new(&m);
        meshfilter::geometry::boundary_length(&t, m.positions())
    };
    let noisy = p("noisy.obj");
    let run = |out: &str, extra: &[&str]| {
        let mut args = vec!["denoise", noisy.as_str(), "-o", out, "-q"];
        args.extend_from_slice(extra);
        meshfilter(&args)
    };
    assert_eq!(run(&p("plain.obj"), &[]).status.code(), Some(0));
    for filter in ["laplacian", "taubin"] {
        let o = run(
            &p("pre.obj"),
            &[
                "--presmooth-boundary",
                "2",
                "--presmooth-filter",
                filter,
                "--force",
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let (plain, pre) = (
            boundary_length(&p("plain.obj")),
            boundary_length(&p("pre.obj")),
        );
        // The clean grid's boundary is 4 units long.
        assert!(
            (pre - 4.0).abs() < 0.5 * (plain - 4.0).abs(),
            "{filter}: boundary length {pre} vs {plain} without pre-smoothing"
        );
    }
    let o = run(&p("x.obj"), &["--presmooth-filter", "taubin"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--presmooth-boundary"),
        "{}",
        stderr(&o)
    );
}

/// `integrate`: a mesh's own normals change nothing; filtered normals
/// (written by `normals`) move the mesh and lower psi; missing or
/// mismatched normals and misplaced flags are clear errors.
#[test]
fn integrate_follows_the_given_normals() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let ok = run_ok;
    ok(&[
        "generate",
        "icosphere",
        "--resolution",
        "3",
        "-o",
        &p("s.ply"),
    ]);
    ok(&[
        "noise",
        &p("s.ply"),
        "-o",
        &p("noisy.ply"),
        "--sigma",
        "0.2",
    ]);
    ok(&[
        "normals",
        &p("noisy.ply"),
        "-o",
        &p("own.ply"),
        "--normal-steps",
        "0",
    ]);
    ok(&[
        "normals",
        &p("noisy.ply"),
        "-o",
        &p("smooth.ply"),
        "--normal-steps",
        "10",
    ]);
    let read = |path: &str| {
        meshfilter_io::read_mesh(Path::new(path), None)
            .unwrap()
            .mesh
    };
    // Own normals: psi is already 0.
    ok(&[
        "integrate",
        &p("noisy.ply"),
        "--normals",
        &p("own.ply"),
        "-o",
        &p("a.ply"),
    ]);
    let (noisy, a) = (read(&p("noisy.ply")), read(&p("a.ply")));
    let moved = |m: &meshfilter::Mesh| {
        m.positions()
            .iter()
            .zip(noisy.positions())
            .map(|(x, y)| (*x - *y).length())
            .fold(0.0, f64::max)
    };
    assert!(moved(&a) < 1e-9, "{}", moved(&a));
    // Filtered normals, from the normals file itself (it holds the mesh).
    let out = ok(&[
        "integrate",
        &p("smooth.ply"),
        "-o",
        &p("b.ply"),
        "--integrate",
        "steps",
    ]);
    assert!(out.contains("psi"), "{out}");
    assert!(moved(&read(&p("b.ply"))) > 1e-3);
    // Errors.
    let o = meshfilter(&["integrate", &p("s.ply"), "-o", &p("c.ply")]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--normals"), "{}", stderr(&o));
    ok(&[
        "generate",
        "icosphere",
        "--resolution",
        "2",
        "-o",
        &p("small.ply"),
    ]);
    ok(&["normals", &p("small.ply"), "-o", &p("small_n.ply")]);
    let o = meshfilter(&[
        "integrate",
        &p("s.ply"),
        "--normals",
        &p("small_n.ply"),
        "-o",
        &p("c.ply"),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("face normals, but"), "{}", stderr(&o));
    // A non-finite normal in the file is named with the file and face.
    ok(&["normals", &p("small.ply"), "-o", &p("nan.ply"), "--ascii"]);
    let text = std::fs::read_to_string(p("nan.ply")).unwrap();
    let body = text.find("end_header\n").unwrap() + "end_header\n".len();
    let vertices: usize = text
        .lines()
        .find_map(|l| l.strip_prefix("element vertex "))
        .unwrap()
        .parse()
        .unwrap();
    let mut lines: Vec<String> = text[body..].lines().map(String::from).collect();
    let mut face: Vec<String> = lines[vertices + 2].split(' ').map(String::from).collect();
    let last = face.len() - 1;
    face[last] = "nan".into();
    lines[vertices + 2] = face.join(" ");
    let bad = format!("{}{}\n", &text[..body], lines.join("\n"));
    std::fs::write(p("nan.ply"), bad).unwrap();
    let o = meshfilter(&["integrate", &p("nan.ply"), "-o", &p("c.ply")]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("nan.ply: face 2 has a non-finite normal"),
        "{}",
        stderr(&o)
    );
    // spectrum --normals reads the field the same way (it printed NaN).
    let o = meshfilter(&["spectrum", &p("small.ply"), "--normals", &p("nan.ply")]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("non-finite normal"), "{}", stderr(&o));
    let (smooth, c) = (p("smooth.ply"), p("c.ply"));
    for flags in [
        vec!["--fidelity", "0.1", "--integrate", "steps"],
        vec!["--steps", "3"],
        vec!["--integrate", "steps", "--lambda", "-1"],
    ] {
        let mut args = vec!["integrate", smooth.as_str(), "-o", c.as_str()];
        args.extend(flags.iter().copied());
        assert_eq!(meshfilter(&args).status.code(), Some(2), "{flags:?}");
    }
}
