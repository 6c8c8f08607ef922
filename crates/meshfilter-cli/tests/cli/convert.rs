//! `meshfilter convert`: atomic writes, protected inputs, round trips.

use crate::common::*;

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

#[test]
fn gzip_inputs_and_outputs_by_extension() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/spot.obj");
    let gz = dir.path().join("spot.obj.gz");
    std::fs::write(&gz, meshfilter_io::gzip(&std::fs::read(&src).unwrap())).unwrap();
    let plain = dir.path().join("plain.obj");
    let packed = dir.path().join("packed.obj.gz");
    for out in [&plain, &packed] {
        let o = run_ok(&["smooth", gz.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        let _ = o;
    }
    // The compressed result is the plain result, compressed (texture
    // coordinates and groups of the OBJ kept in both).
    let unzipped = meshfilter_io::gunzip(&std::fs::read(&packed).unwrap()).unwrap();
    assert_eq!(unzipped, std::fs::read(&plain).unwrap());
    assert!(String::from_utf8_lossy(&unzipped).contains("\nvt "));
    let info = run_ok(&["info", packed.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&info).unwrap();
    assert_eq!(v["vertices"], 2930, "{info}");
}

/// glTF in and out: a trimesh-made GLB smoothed into GLB keeps its
/// layout and stays closed along its texture seams; a .gltf with buffers in
/// other files is read beside it and written self-contained; converting
/// to another format names what is lost.
#[test]
fn gltf_and_glb_through_the_filters() {
    let dir = tempfile::tempdir().unwrap();
    let glb = meshfilter_testkit::mesh_path("gltf/spot.glb");
    let out = dir.path().join("spot.glb");
    let o = meshfilter(&["smooth", glb.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("2930 of 2930 vertices moved"));
    let info = run_ok(&["info", out.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&info).unwrap();
    assert_eq!(v["boundary_edges"], 0, "seams stay closed: {info}");
    // An external-buffer .gltf, written as one file.
    let gltf = meshfilter_testkit::mesh_path("gltf/fandisk/fandisk.gltf");
    let moved = dir.path().join("fandisk.gltf");
    run_ok(&[
        "denoise",
        gltf.to_str().unwrap(),
        "-o",
        moved.to_str().unwrap(),
        "-q",
    ]);
    let text = std::fs::read_to_string(&moved).unwrap();
    assert!(text.contains("data:application/octet-stream;base64,"));
    assert!(!text.contains("gltf_buffer_0.bin"));
    run_ok(&["info", moved.to_str().unwrap()]);
    // To OBJ: a warning names what is not kept.
    let obj = dir.path().join("spot.obj");
    let o = meshfilter(&["smooth", glb.to_str().unwrap(), "-o", obj.to_str().unwrap()]);
    assert!(
        stderr(&o).contains("scene, nodes, materials"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn convert_takes_its_output_as_an_argument_or_with_o_as_every_command_does() {
    let dir = tempfile::tempdir().unwrap();
    let input = meshfilter_testkit::test_meshes().join("models/cube.off");
    let (a, b) = (dir.path().join("a.ply"), dir.path().join("b.ply"));
    run_ok(&["convert", input.to_str().unwrap(), a.to_str().unwrap()]);
    run_ok(&[
        "convert",
        input.to_str().unwrap(),
        "-o",
        b.to_str().unwrap(),
    ]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // Both, or neither: a usage error, nothing written.
    let c = dir.path().join("c.ply");
    for args in [
        vec![
            "convert",
            input.to_str().unwrap(),
            c.to_str().unwrap(),
            "-o",
            c.to_str().unwrap(),
        ],
        vec!["convert", input.to_str().unwrap()],
    ] {
        let r = meshfilter(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        assert!(!c.exists());
    }
}
