//! `meshfilter noise`, `denoise` and `compare` end to end; boundary pre-smoothing.

use crate::common::*;
use std::path::{Path, PathBuf};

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
        "volume_change_percent",
        "tangential_rms",
    ] {
        assert!(before[key].is_number(), "{key} missing: {before}");
    }
    let text = ok(&["denoise", &p(&noisy), "-o", &p(&out)]);
    assert!(!text.contains("psi"), "psi is for -v: {text}");
    let text = ok(&["-v", "denoise", &p(&noisy), "-o", &p(&out), "--force"]);
    assert!(text.contains("psi"), "{text}");
    let after = metric(&out);
    assert!(
        after["mean_angle_deg"].as_f64().unwrap()
            < 0.5 * before["mean_angle_deg"].as_f64().unwrap()
    );
    let text = ok(&[
        "-v",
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
        meshfilter::mesh::geometry::boundary_length(&t, m.positions())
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

/// `--crease-angle` on a noisy mechanical part marks real creases, not the
/// noise: the dihedral angles are measured on pre-filtered normals, so the
/// result is better with the creases than without (on the raw normals it
/// was 18.3° against 9.6°), and the number of crease edges is reported.
#[test]
fn crease_angle_on_a_noisy_part_helps_rather_than_hurts() {
    let dir = tempfile::tempdir().unwrap();
    let noisy = meshfilter_testkit::mesh_path("denoising/Fandisk0.3/Noisy.obj");
    let truth = meshfilter_testkit::mesh_path("denoising/Fandisk0.3/Original.obj");
    let error = |flags: &[&str]| {
        let out = dir.path().join("out.obj");
        let mut args = vec![
            "denoise",
            noisy.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--force",
        ];
        args.extend(flags);
        let stdout = run_ok(&args);
        let json = run_ok(&[
            "compare",
            out.to_str().unwrap(),
            truth.to_str().unwrap(),
            "--json",
        ]);
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        (v["mean_angle_deg"].as_f64().unwrap(), stdout)
    };
    let (plain, _) = error(&["--preset", "organic"]);
    let (creased, stdout) = error(&["--preset", "organic", "--crease-angle", "40"]);
    assert!(
        creased < plain,
        "with creases {creased:.2}°, without {plain:.2}°"
    );
    assert!(
        stdout.contains("creases: ") && stdout.contains(" of 19419 edges"),
        "{stdout}"
    );
}

/// Mean face-normal angle error of `out` against `truth`, in degrees.
pub(crate) fn angle_error(out: &Path, truth: &Path) -> f64 {
    let json: serde_json::Value = serde_json::from_str(&run_ok(&[
        "compare",
        out.to_str().unwrap(),
        truth.to_str().unwrap(),
        "--json",
    ]))
    .unwrap();
    json["mean_angle_deg"].as_f64().unwrap()
}

#[test]
fn preset_cad_is_guided_filtering_with_the_reference_schedule_at_the_scale_it_chose() {
    let dir = tempfile::tempdir().unwrap();
    let pair =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/meshes/denoising/Fandisk0.3");
    let noisy = pair.join("Noisy.obj");
    let (a, b) = (dir.path().join("a.obj"), dir.path().join("b.obj"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let said = meshfilter(&["-v", "denoise", &s(&noisy), "-o", &s(&a), "--preset", "cad"]);
    assert!(said.status.success(), "{}", stderr(&said));
    assert!(
        stderr(&said).contains("guided filtering kept the wide spatial scale"),
        "{}",
        stderr(&said)
    );
    // The reference's schedule, every parameter spelled out, at a scale.
    let spelled_out = |out: &Path, [radius, sigma_s, sigma_r]: [&str; 3]| {
        let r = meshfilter(&[
            "denoise",
            &s(&noisy),
            "-o",
            &s(out),
            "--force",
            "--normal-weights",
            "guided",
            "--neighbours",
            "radius",
            "--radius",
            radius,
            "--spatial-sigma",
            sigma_s,
            "--range-sigma",
            sigma_r,
            "--normal-steps",
            "1",
            "--normal-lambda",
            "1",
            "--rounds",
            "20",
            "--vertex-update",
            "sun",
            "--vertex-steps",
            "10",
            "--vertex-lambda",
            "1",
        ]);
        assert!(r.status.success(), "{}", stderr(&r));
        // A scale given is no choice to report.
        assert!(!stderr(&r).contains("spatial scale"), "{}", stderr(&r));
    };
    // On this CAD part it keeps the wide scale.
    spelled_out(&b, ["3", "2", "0.2"]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // The reference implementation's error (GuidedDenoising, defaults):
    // 2.93°; at the reference's own scale meshfilter gives 2.83°.
    let error = angle_error(&a, &pair.join("Original.obj"));
    assert!(error <= 2.5, "{error}°");
    spelled_out(&b, ["2", "1", "0.35"]);
    let reference_scale = dir.path().join("r.obj");
    run_ok(&[
        "denoise",
        &s(&noisy),
        "-o",
        &s(&reference_scale),
        "--preset",
        "cad",
        "--spatial-sigma",
        "1",
    ]);
    assert_eq!(
        std::fs::read(&reference_scale).unwrap(),
        std::fs::read(&b).unwrap()
    );
    let error = angle_error(&b, &pair.join("Original.obj"));
    assert!(error <= 2.93, "{error}°");
    // An option of the scale given with the preset: that scale, no choice.
    let given = dir.path().join("g.obj");
    run_ok(&[
        "denoise",
        &s(&noisy),
        "-o",
        &s(&given),
        "--preset",
        "cad",
        "--range-sigma",
        "0.35",
    ]);
    assert_eq!(std::fs::read(&given).unwrap(), std::fs::read(&b).unwrap());
    // Under auto (the default) an option applies to the preset auto
    // keeps, cad here (issue 38): cad's own value changes nothing, and
    // organic's value does not switch to organic.
    let (c, d, e) = (
        dir.path().join("c.obj"),
        dir.path().join("d.obj"),
        dir.path().join("e.obj"),
    );
    run_ok(&["denoise", &s(&noisy), "-o", &s(&c), "--preset", "organic"]);
    run_ok(&["denoise", &s(&noisy), "-o", &s(&e)]);
    run_ok(&["denoise", &s(&noisy), "-o", &s(&d), "--normal-steps", "1"]);
    assert_eq!(std::fs::read(&e).unwrap(), std::fs::read(&d).unwrap());
    let said = run_ok(&[
        "denoise",
        &s(&noisy),
        "-o",
        &s(&d),
        "--force",
        "--normal-steps",
        "10",
    ]);
    assert!(said.contains("auto chose cad"), "{said}");
    assert_ne!(std::fs::read(&c).unwrap(), std::fs::read(&d).unwrap());
    // A knob of one preset only runs that one, and the summary says so.
    let said = run_ok(&[
        "denoise",
        &s(&noisy),
        "-o",
        &s(&d),
        "--force",
        "--normal-weights",
        "bilateral",
    ]);
    assert!(
        said.contains("denoising (--normal-weights forced organic)"),
        "{said}"
    );
    // Explicit flags apply on top of the preset.
    run_ok(&[
        "denoise",
        &s(&noisy),
        "-o",
        &s(&c),
        "--preset",
        "cad",
        "--normal-weights",
        "uniform",
    ]);
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&c).unwrap());
}

#[test]
fn guided_flags_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write(
        dir.path(),
        "t.off",
        b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    );
    let m = mesh.to_str().unwrap();
    let out = dir.path().join("o.off");
    let o = out.to_str().unwrap();
    for (args, message) in [
        (
            &["--preset", "organic", "--range-sigma", "0.3"][..],
            "--range-sigma applies to --normal-weights bilateral and guided only",
        ),
        (
            &["--normal-weights", "area", "--spatial-sigma", "1"],
            "--spatial-sigma applies",
        ),
        (&["--rounds", "0"], "--rounds must be at least 1"),
        (
            &["--vertex-update", "sun", "--integrate", "solve"],
            "--vertex-update sun applies",
        ),
        (&["--normal-weights", "guided", "--radius", "-1"], "radius"),
        (
            &["--normal-weights", "guided", "--range-sigma", "0"],
            "--range-sigma must be a positive number",
        ),
        // Knobs that do not apply (issue 38): named, with what would make
        // them apply.
        (
            &["--preset", "organic", "--radius", "3"],
            "--radius applies to --neighbours radius only",
        ),
        (
            &["--integrate", "solve", "--vertex-steps", "5"],
            "--vertex-steps applies to --integrate steps only",
        ),
        (
            &[
                "--normal-filter",
                "list",
                "--normal-lambdas",
                "0.5",
                "--normal-steps",
                "3",
            ],
            "--normal-steps does not apply to --normal-filter list",
        ),
    ] {
        let mut all = vec!["denoise", m, "-o", o];
        all.extend_from_slice(args);
        let r = meshfilter(&all);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(message), "{args:?}: {}", stderr(&r));
        assert!(!out.exists());
    }
}

#[test]
fn the_default_denoise_says_what_it_did_in_one_line() {
    // Without -v: the summary line alone (what auto chose, vertices moved,
    // flips, volume); the measurements behind the choice come with -v.
    let dir = tempfile::tempdir().unwrap();
    let noisy = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/meshes/denoising/Fandisk0.3/Noisy.obj");
    let out = dir.path().join("out.obj");
    let r = meshfilter(&[
        "denoise",
        noisy.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let (stdout, stderr) = (String::from_utf8_lossy(&r.stdout), stderr(&r));
    let lines: Vec<&str> = stdout.lines().chain(stderr.lines()).collect();
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].starts_with("denoising (auto chose cad): "),
        "{lines:?}"
    );
}

/// Issue 38, item 9: a tetrahedron with a duplicated face is flattened by
/// the default; that is an error (exit 1, nothing written) naming the
/// signs and --allow-collapse, which writes it with a warning; no summary
/// shows an infinite ratio.
#[test]
fn a_collapsed_result_is_refused_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(
        dir.path(),
        "tetdup.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\nf 3 1 4\n",
    );
    let out = dir.path().join("out.obj");
    let (m, o) = (m.to_str().unwrap(), out.to_str().unwrap());
    let r = meshfilter(&["-v", "denoise", m, "-o", o]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    let err = stderr(&r);
    assert!(err.contains("collapsed the mesh"), "{err}");
    assert!(err.contains("flattened to a plane"), "{err}");
    assert!(err.contains("--allow-collapse"), "{err}");
    assert!(!err.contains("inf×") && !err.contains("NaN"), "{err}");
    assert!(!out.exists());
    let r = meshfilter(&["--allow-collapse", "denoise", m, "-o", o]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("written as --allow-collapse asked"),
        "{}",
        stderr(&r)
    );
    assert!(out.exists());
    // Smoothing a cube to a point: the same, with the smoothing remedy.
    let cube = dir.path().join("cube.obj");
    run_ok(&["generate", "cube", "-o", cube.to_str().unwrap()]);
    let r = meshfilter(&[
        "smooth",
        cube.to_str().unwrap(),
        "-o",
        o,
        "--force",
        "-f",
        "laplacian",
        "-n",
        "50",
    ]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("fewer or smaller steps"),
        "{}",
        stderr(&r)
    );
}

/// Issue 38: default `denoise` on the repository's meshes prints at most
/// two lines, standard output and error together, without -v.
#[test]
fn default_denoise_says_at_most_two_lines() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.obj");
    for mesh in [
        "denoising/Fandisk0.3/Noisy.obj",
        "denoising/Twelve0.5Impulsive/Noisy.obj",
        "models/face.obj",
        "models/stanford-bunny.obj",
        "models/3holes.off",
    ] {
        let path = meshfilter_testkit::mesh_path(mesh);
        let ext = path.extension().unwrap().to_str().unwrap().to_string();
        let out = out.with_extension(ext);
        let r = meshfilter(&[
            "denoise",
            path.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--force",
        ]);
        assert_eq!(r.status.code(), Some(0), "{mesh}: {}", stderr(&r));
        let said = format!("{}{}", String::from_utf8_lossy(&r.stdout), stderr(&r));
        assert!(said.lines().count() <= 2, "{mesh}:\n{said}");
        assert!(
            said.starts_with("denoising (auto chose "),
            "{mesh}:\n{said}"
        );
    }
}

#[test]
fn presmooth_steps_smooth_the_whole_mesh_first_as_smooth_does() {
    // A closed torus (the boundary handling of `smooth` and `denoise`
    // cannot differ): Taubin steps before organic at given counts are
    // `smooth --filter taubin` followed by organic without them.
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let (t, n, a, s, b) = (p("t.ply"), p("n.ply"), p("a.ply"), p("s.ply"), p("b.ply"));
    run_ok(&["generate", "torus", "--resolution", "40", "-o", &t]);
    run_ok(&["noise", &t, "-o", &n, "--sigma", "0.6"]);
    let counts = [
        "--preset",
        "organic",
        "--normal-steps",
        "12",
        "--vertex-steps",
        "20",
    ];
    let mut with = vec!["denoise", &n, "-o", &a, "--presmooth-steps", "6"];
    with.extend(counts);
    run_ok(&with);
    run_ok(&["smooth", &n, "-o", &s, "--filter", "taubin", "-n", "6"]);
    let mut after = vec!["denoise", &s, "-o", &b];
    after.extend(counts);
    run_ok(&after);
    assert_eq!(
        read_mesh(Path::new(&a)).positions(),
        read_mesh(Path::new(&b)).positions()
    );
    let o = meshfilter(&["denoise", &n, "-o", &p("c.ply"), "--presmooth-steps", "x"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
