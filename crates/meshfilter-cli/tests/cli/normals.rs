//! `meshfilter normals`: unit face normals, fixed faces.

use crate::common::*;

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
    let n0 = meshfilter::mesh::geometry::face_normals(&input);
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
                "--range-sigma",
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
