//! `meshfilter integrate`: following given normals.

use crate::common::*;
use std::path::Path;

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
