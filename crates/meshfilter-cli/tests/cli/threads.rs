//! The same bytes on any number of threads: every command that filters or
//! measures runs on a real mesh with 1, 2 and 3 worker threads, and its
//! outputs (files and standard output) must be identical. The mesh is
//! larger than the fixed reduction chunk, so a scheduling-dependent sum
//! would show.

use std::path::Path;
use std::process::Command;

/// Runs `args` (with `OUT` replaced by a per-run output path) on `threads`
/// threads and returns the bytes of the output file (if any) and stdout.
fn run(dir: &Path, name: &str, args: &[&str], threads: usize) -> Vec<u8> {
    let out = dir.join(format!("{name}.{threads}.ply"));
    let out_str = out.to_str().unwrap();
    let args: Vec<&str> = args
        .iter()
        .map(|a| if *a == "OUT" { out_str } else { a })
        .collect();
    let o = Command::new(env!("CARGO_BIN_EXE_meshfilter"))
        .args(&args)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .expect("run meshfilter");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut bytes = std::fs::read(&out).unwrap_or_default();
    bytes.extend_from_slice(&o.stdout);
    bytes
}

#[test]
fn every_filter_writes_the_same_bytes_on_1_2_and_3_threads() {
    let dir = tempfile::tempdir().unwrap();
    let noisy = meshfilter_testkit::mesh_path("denoising/Fandisk0.3/Noisy.obj");
    let original = meshfilter_testkit::mesh_path("denoising/Fandisk0.3/Original.obj");
    let m = noisy.to_str().unwrap();
    let g = original.to_str().unwrap();
    // Normals for `integrate`, and for `spectrum --normals`.
    let normals = dir.path().join("normals.ply");
    let n = normals.to_str().unwrap();
    super::common::run_ok(&["normals", m, "--normal-steps", "5", "-o", n]);
    let jobs: &[(&str, &[&str])] = &[
        (
            "smooth-uniform",
            &["smooth", m, "--weights", "uniform", "-o", "OUT"],
        ),
        (
            "smooth-fujiwara",
            &["smooth", m, "--weights", "fujiwara", "-o", "OUT"],
        ),
        (
            "smooth-cotan",
            &["smooth", m, "--weights", "cotan", "-o", "OUT"],
        ),
        (
            "smooth-nonlinear",
            &[
                "smooth",
                m,
                "--weights",
                "cotan",
                "--nonlinear",
                "-o",
                "OUT",
            ],
        ),
        (
            "smooth-laplacian",
            &["smooth", m, "--filter", "laplacian", "-o", "OUT"],
        ),
        ("normals-uniform", &["normals", m, "-o", "OUT"]),
        (
            "normals-area",
            &["normals", m, "--normal-weights", "area", "-o", "OUT"],
        ),
        (
            "normals-bilateral",
            &["normals", m, "--normal-weights", "bilateral", "-o", "OUT"],
        ),
        ("denoise", &["denoise", m, "-o", "OUT"]),
        (
            "denoise-bilateral",
            &["denoise", m, "--normal-weights", "bilateral", "-o", "OUT"],
        ),
        (
            "denoise-solve",
            &["denoise", m, "--integrate", "solve", "-o", "OUT"],
        ),
        (
            "denoise-cad",
            &[
                "denoise", m, "--preset", "cad", "--rounds", "3", "-o", "OUT",
            ],
        ),
        (
            "integrate-steps",
            &["integrate", m, "--normals", n, "-o", "OUT"],
        ),
        (
            "integrate-solve",
            &[
                "integrate",
                m,
                "--normals",
                n,
                "--integrate",
                "solve",
                "-o",
                "OUT",
            ],
        ),
        (
            "integrate-cholesky",
            &[
                "integrate",
                m,
                "--normals",
                n,
                "--fidelity",
                "0",
                "--solver",
                "cholesky",
                "-o",
                "OUT",
            ],
        ),
        ("dual", &["dual", m, "-o", "OUT"]),
        ("subdivide", &["subdivide", m, "--levels", "1", "-o", "OUT"]),
        ("spectrum", &["spectrum", m, "--modes", "4", "--json"]),
        (
            "spectrum-anisotropic",
            &[
                "spectrum",
                m,
                "--operator",
                "anisotropic",
                "--modes",
                "3",
                "--json",
            ],
        ),
        (
            "spectrum-normals",
            &["spectrum", m, "--normals", n, "--json"],
        ),
        ("compare", &["compare", m, g, "--json"]),
        ("info", &["info", m, "--json"]),
        (
            "noise",
            &["noise", g, "--sigma", "0.2", "--seed", "7", "-o", "OUT"],
        ),
    ];
    let mut failures = Vec::new();
    for (name, args) in jobs {
        let one = run(dir.path(), name, args, 1);
        assert!(!one.is_empty(), "{name}: no output");
        for threads in [2, 3] {
            if run(dir.path(), name, args, threads) != one {
                failures.push(format!("{name} on {threads} threads"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "bytes differ from 1 thread: {failures:?}"
    );
}
