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
