//! `meshfilter smooth`: defaults, fixed vertices, parameters, every option.

use crate::common::*;
use std::path::Path;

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
    use meshfilter::filter::smooth::{apply_filter, LoopOptions};
    use meshfilter::filter::Filter;
    use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/face.obj");
    let cli = smooth_cli(&src, &dir.path().join("s.ply"), &[]);
    let mesh = meshfilter_io::read_mesh(&src, None).unwrap().mesh;
    let topology = meshfilter::Topology::new(&mesh);
    let constraints = meshfilter::laplacian::constraints::Constraints::none();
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
        (&["--steps", "99999999999999"][..], "at most 100000 steps"),
        (
            &["--filter", "laplacian", "--mu", "-0.7"][..],
            "--mu does not apply",
        ),
        (&["--filter", "list"][..], "--lambdas"),
        (&["--filter", "sinc", "--pass-band", "2.5"][..], "pass"),
        (&["--filter", "sinc", "--nonlinear"][..], "--nonlinear"),
        (&["--lambda", "NaN", "--filter", "laplacian"][..], "lambda"),
        (&["--weights", "magic"][..], "magic"),
        // Flags that do not apply (issue 38).
        (
            &["--filter", "sinc", "--lambda", "0.5"][..],
            "--lambda does not apply to --filter sinc",
        ),
        (
            &["--window", "hamming"][..],
            "--window does not apply to --filter taubin",
        ),
        (
            &["--refresh-every", "3"][..],
            "--refresh-every applies to --nonlinear only",
        ),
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

/// Issue 38, item 5: warnings name only flags of the command that printed
/// them, a step count out of range says so (not a transfer function
/// blowing up), and batch reports a failed file once.
#[test]
fn messages_name_the_right_cause_and_flags() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/cow.obj");
    let out = dir.path().join("out.obj");
    let (s, o) = (src.to_str().unwrap(), out.to_str().unwrap());
    let r = meshfilter(&[
        "smooth",
        s,
        "-o",
        o,
        "-n",
        "30",
        "-f",
        "laplacian",
        "-l",
        "1",
    ]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    let err = stderr(&r);
    assert!(err.contains("smoothing flipped"), "{err}");
    assert!(
        !err.contains("--integrate"),
        "smooth has no --integrate: {err}"
    );
    assert_eq!(err.lines().count(), 1, "one sentence: {err}");
    let r = meshfilter(&["smooth", s, "-o", o, "--force", "--steps", "10000000"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains("at most 100000 steps"),
        "{}",
        stderr(&r)
    );
    assert!(!stderr(&r).contains("mu"), "{}", stderr(&r));
    let bad = write(dir.path(), "bad.obj", b"v 1 2\n");
    let r = meshfilter(&[
        "batch",
        s,
        bad.to_str().unwrap(),
        "-o",
        dir.path().join("b").to_str().unwrap(),
        "--op",
        "smooth",
    ]);
    assert_eq!(r.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&r.stdout);
    let mentions = stdout.matches("expected a z coordinate").count()
        + stderr(&r).matches("expected a z coordinate").count();
    assert_eq!(mentions, 1, "{stdout}{}", stderr(&r));
}
