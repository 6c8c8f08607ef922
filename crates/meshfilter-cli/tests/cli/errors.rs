//! Bad input and impossible requests, across commands: exit codes and located messages.

use crate::common::*;
use std::process::Command;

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
        ("huge.obj", b"v 0 0 0\nv 0 -2e300 0\nv 0 1 0\nf 1 2 3\n".to_vec(), "line 2: expected a y coordinate within the supported ±1e75, found \"-2e300\""),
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
    // An unknown extension is a usage error, for an input as for an
    // output (issue 38, item 10).
    let q = write(dir.path(), "mesh.xyz", b"v 0 0 0\n");
    let o = meshfilter(&["info", q.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(
            "is not supported: meshfilter reads and writes .obj, .ply, .off, .stl, .gltf"
        ),
        "{}",
        stderr(&o)
    );
    let out = dir.path().join("out.xyz");
    let o = meshfilter(&["convert", p.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // Standard input needs the format named, glTF included.
    let o = meshfilter(&["info", "-"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("obj|ply|off|stl|gltf|glb"),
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
            if f.ends_with("empty.off") && !["spectrum", "compare"].contains(&refs[0]) {
                // A filter of a mesh without faces is an error, not a no-op.
                assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
                assert!(err.contains("no faces"), "{args:?}: {err}");
                continue;
            }
            assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
            let stdout = String::from_utf8_lossy(&out.stdout);
            assert!(!stdout.contains("NaN"), "{args:?}");
            // An empty f64 sum is −0.0: it must not reach the reports.
            assert!(!stdout.contains("-0.0"), "{args:?}: {stdout}");
        }
    }
}

#[test]
fn a_point_cloud_is_an_error_for_every_filter() {
    let dir = tempfile::tempdir().unwrap();
    let src = write(
        dir.path(),
        "points.ply",
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
    );
    let s = src.to_str().unwrap();
    let out = dir.path().join("out.ply");
    let o = out.to_str().unwrap();
    let png = dir.path().join("out.png");
    for args in [
        vec!["smooth", s, "-o", o],
        vec!["normals", s, "-o", o],
        vec!["denoise", s, "-o", o],
        vec!["integrate", s, "-o", o],
        vec!["noise", s, "--sigma", "0.1", "-o", o],
        vec!["render", s, "-o", png.to_str().unwrap()],
    ] {
        let r = meshfilter(&args);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains("points.ply: no faces: meshfilter filters surfaces"),
            "{err}"
        );
        assert!(!out.exists() && !png.exists());
    }
    // Reading it is fine.
    let r = meshfilter(&["info", s]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
}
