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

/// A closed thin plate (16 × 16 cells, 1/25 of a cell thick): its rim of
/// slivers is where `denoise` flips faces (averaging normals across the
/// rim mixes the two sides). With `--allow-flips` the summary reports
/// exactly the flips counted here from the two files, and a warning says
/// so; by default they are repaired: none is left, by the same count.
#[test]
fn flipped_faces_on_a_thin_rim_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let (n, t) = (16usize, 0.02);
    let h = 1.0 / n as f64;
    let id = |s: usize, i: usize, j: usize| s * (n + 1) * (n + 1) + i * (n + 1) + j;
    let mut obj = String::new();
    for (_, z) in [(0, t), (1, -t)] {
        for i in 0..=n {
            for j in 0..=n {
                obj += &format!("v {} {} {z}\n", i as f64 * h, j as f64 * h);
            }
        }
    }
    let mut faces = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (
                id(0, i, j),
                id(0, i + 1, j),
                id(0, i + 1, j + 1),
                id(0, i, j + 1),
            );
            faces.extend([[a, b, c], [a, c, d]]);
            let (a, b, c, d) = (
                id(1, i, j),
                id(1, i + 1, j),
                id(1, i + 1, j + 1),
                id(1, i, j + 1),
            );
            faces.extend([[a, c, b], [a, d, c]]);
        }
    }
    let mut ring: Vec<(usize, usize)> = (0..n).map(|i| (i, 0)).collect();
    ring.extend((0..n).map(|j| (n, j)));
    ring.extend((1..=n).rev().map(|i| (i, n)));
    ring.extend((1..=n).rev().map(|j| (0, j)));
    for k in 0..ring.len() {
        let ((i0, j0), (i1, j1)) = (ring[k], ring[(k + 1) % ring.len()]);
        let (a, b, c, d) = (id(0, i0, j0), id(0, i1, j1), id(1, i1, j1), id(1, i0, j0));
        faces.extend([[a, d, c], [a, c, b]]);
    }
    for f in &faces {
        obj += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    let src = write(dir.path(), "plate.obj", obj.as_bytes());
    let out = dir.path().join("out.obj");
    let run = |extra: &[&str]| {
        // Ten normal steps (organic's count before it chose from the
        // noise) turn the rim over; fewer, as the noise there asks for,
        // do not.
        let mut args = vec![
            "denoise",
            src.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--normal-steps",
            "10",
        ];
        args.extend_from_slice(extra);
        let o = meshfilter(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        o
    };
    // Independent count: normals by cross products of the two files.
    let read = |p: &std::path::Path| meshfilter_io::read_mesh(p, None).unwrap().mesh;
    let normal = |m: &meshfilter::Mesh, f: &[usize; 3]| {
        let p = |k: usize| m.positions()[f[k]];
        (p(1) - p(0)).cross(p(2) - p(0))
    };
    let count_flips = || {
        let (before, after) = (read(&src), read(&out));
        faces
            .iter()
            .filter(|f| normal(&before, f).dot(normal(&after, f)) < 0.0)
            .count()
    };
    let o = run(&["-v"]);
    assert_eq!(count_flips(), 0, "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("; 0 faces flipped"));
    assert!(
        stderr(&o).contains("kept the faces' orientation"),
        "{}",
        stderr(&o)
    );
    let o = run(&["--allow-flips", "-v"]);
    let flipped = count_flips();
    assert!(
        flipped > 0,
        "the thin rim no longer flips: find another case"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(&format!(
            "; {flipped} {} flipped",
            if flipped == 1 { "face" } else { "faces" }
        )),
        "{flipped} flips: {stdout}"
    );
    assert!(
        stderr(&o).contains(&format!(
            "flipped {flipped} {}",
            if flipped == 1 { "face" } else { "faces" }
        )),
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
fn angle_error(out: &Path, truth: &Path) -> f64 {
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
fn preset_auto_keeps_cad_on_a_cad_part_and_organic_on_a_scan() {
    let dir = tempfile::tempdir().unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/meshes");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let noisy_bunny = dir.path().join("bunny.ply");
    run_ok(&[
        "noise",
        &s(&data.join("models/stanford-bunny.obj")),
        "-o",
        &s(&noisy_bunny),
        "--sigma",
        "0.2",
    ]);
    for (input, chosen) in [
        (data.join("denoising/Fandisk0.3/Noisy.obj"), "cad"),
        (noisy_bunny, "organic"),
    ] {
        let (auto, preset) = (dir.path().join("auto.ply"), dir.path().join("preset.ply"));
        let r = meshfilter(&[
            "-v",
            "denoise",
            &s(&input),
            "-o",
            &s(&auto),
            "--preset",
            "auto",
        ]);
        assert!(r.status.success(), "{}", stderr(&r));
        assert!(
            stderr(&r).contains(&format!("preset auto chose {chosen}")),
            "{}",
            stderr(&r)
        );
        run_ok(&["denoise", &s(&input), "-o", &s(&preset), "--preset", chosen]);
        assert_eq!(read_mesh(&auto).positions(), read_mesh(&preset).positions());
        // With no preset and no filter option the mesh chooses, the same
        // way; constraints keep it choosing.
        let plain = dir.path().join("plain.ply");
        for extra in [&[][..], &["--boundary", "free", "--allow-flips"][..]] {
            let mut args = vec![
                "-v".to_string(),
                "denoise".to_string(),
                s(&input),
                "-o".into(),
                s(&plain),
                "--force".into(),
            ];
            args.extend(extra.iter().map(|a| a.to_string()));
            let r = meshfilter(&args.iter().map(String::as_str).collect::<Vec<_>>());
            assert!(
                stderr(&r).contains(&format!("preset auto chose {chosen}")),
                "{extra:?}: {}",
                stderr(&r)
            );
        }
        run_ok(&["denoise", &s(&input), "-o", &s(&plain), "--force"]);
        assert_eq!(read_mesh(&auto).positions(), read_mesh(&plain).positions());
    }
}

#[test]
fn the_default_keeps_cad_on_a_refined_part_where_the_turn_alone_would_not() {
    // Twelve refined once with noise 0.3: the sharp result turns the
    // input's normals by 6.7 % more than the smooth one (above 6 %), but
    // leaves 4.5× the flat edges; cad is the better result by far.
    let dir = tempfile::tempdir().unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let (clean, noisy) = refined_with_noise(dir.path(), "Twelve0.5Impulsive", 1);
    let out = dir.path().join("out.ply");
    let r = meshfilter(&["-v", "denoise", &s(&noisy), "-o", &s(&out)]);
    assert!(r.status.success(), "{}", stderr(&r));
    let message = stderr(&r);
    assert!(message.contains("preset auto chose cad"), "{message}");
    assert!(
        String::from_utf8_lossy(&r.stdout).starts_with("denoising (auto chose cad): "),
        "the summary line names the choice"
    );
    assert!(
        !message.contains("(+5.") && !message.contains("(+4."),
        "{message}"
    );
    let organic = dir.path().join("organic.ply");
    run_ok(&[
        "denoise",
        &s(&noisy),
        "-o",
        &s(&organic),
        "--preset",
        "organic",
    ]);
    let (kept, smooth) = (angle_error(&out, &clean), angle_error(&organic, &clean));
    assert!(kept < 0.5 * smooth, "cad {kept}°, organic {smooth}°");
}

#[test]
fn on_a_large_mesh_kept_cad_comes_with_the_hint_that_organic_is_faster() {
    // Fandisk refined twice (207k faces, noise 0.3): judged on a sample,
    // cad kept (said before the long run), with the hint that the organic
    // preset is the faster one.
    let dir = tempfile::tempdir().unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let (_, noisy) = refined_with_noise(dir.path(), "Fandisk0.3", 2);
    let out = dir.path().join("out.ply");
    let r = meshfilter(&["denoise", &s(&noisy), "-o", &s(&out)]);
    assert!(r.status.success(), "{}", stderr(&r));
    let message = stderr(&r);
    assert!(
        message.starts_with("meshfilter: preset auto chose cad"),
        "{message}"
    );
    assert!(message.contains("judged on"), "{message}");
    assert!(
        message.contains("6-15 times as long as --preset organic"),
        "{message}"
    );
}

/// A benchmark pair's clean part refined `levels` times (linear
/// quadrisection) into `dir`/clean.ply, and with noise 0.3 into
/// `dir`/noisy.ply.
fn refined_with_noise(dir: &Path, pair: &str, levels: usize) -> (PathBuf, PathBuf) {
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let original = meshfilter_testkit::mesh_path(&format!("denoising/{pair}/Original.obj"));
    let (clean, noisy) = (dir.join("clean.ply"), dir.join("noisy.ply"));
    let levels = levels.to_string();
    run_ok(&[
        "subdivide",
        &s(&original),
        "-o",
        &s(&clean),
        "--levels",
        &levels,
    ]);
    run_ok(&["noise", &s(&clean), "-o", &s(&noisy), "--sigma", "0.3"]);
    (clean, noisy)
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
