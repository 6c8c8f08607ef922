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

/// Shape design far from the start (§12): a flat grid given other normals
/// and integrated with --fidelity 0 (the exact minimiser, rigidity 0.01 by
/// default) lands on the analytic shape.
#[test]
fn integrate_with_fidelity_zero_bends_a_flat_grid_onto_the_analytic_shape() {
    use meshfilter::glam::DVec3;
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    run_ok(&[
        "generate",
        "grid",
        "--resolution",
        "41",
        "-o",
        &p("flat.ply"),
    ]);
    let flat = read_mesh(p("flat.ply"));
    let write_normals = |name: &str, normals: &[DVec3]| {
        let options = meshfilter_io::WriteOptions::default().with_face_normals(normals);
        meshfilter_io::write_mesh(Path::new(&p(name)), &flat, &options).unwrap();
    };
    let read = |name: &str| read_mesh(p(name));

    // A half cylinder of radius 1/π along y: x ∈ [0, 1] bends to θ = πx,
    // the side x = 0 (on the axis line z = 0) held.
    let r = 1.0 / std::f64::consts::PI;
    let bend = |q: DVec3| DVec3::new(r * (q.x / r).sin(), q.y, r * (1.0 - (q.x / r).cos()));
    let cylinder = flat
        .with_positions(flat.positions().iter().map(|&q| bend(q)).collect())
        .unwrap();
    write_normals(
        "cylinder.ply",
        &meshfilter::mesh::geometry::face_normals(&cylinder),
    );
    let side: String = (0..flat.vertex_count())
        .filter(|&v| flat.positions()[v].x == 0.0)
        .map(|v| format!("{v}\n"))
        .collect();
    std::fs::write(p("side.txt"), side).unwrap();
    let out = run_ok(&[
        "integrate",
        &p("flat.ply"),
        "--normals",
        &p("cylinder.ply"),
        "--fix",
        &p("side.txt"),
        "--fidelity",
        "0",
        "--boundary",
        "free",
        "-o",
        &p("bent.ply"),
    ]);
    assert!(
        out.contains("sparse Cholesky") && !out.contains("not converged"),
        "{out}"
    );
    let bent = read("bent.ply");
    let diagonal = cylinder.bounding_box_diagonal();
    let off_surface = bent
        .positions()
        .iter()
        .map(|q| ((q.x * q.x + (q.z - r) * (q.z - r)).sqrt() - r).abs())
        .fold(0.0, f64::max);
    let off_target = bent
        .positions()
        .iter()
        .zip(cylinder.positions())
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    eprintln!(
        "half cylinder: {:.2e} of the diagonal off the surface, {:.2e} off the analytic vertex",
        off_surface / diagonal,
        off_target / diagonal
    );
    assert!(off_surface <= 0.005 * diagonal && off_target <= 0.005 * diagonal);
    // ψ alone (--rigidity 0) has a whole family of minimisers: it does
    // not find the cylinder, which is why the default keeps the edges.
    run_ok(&[
        "integrate",
        &p("flat.ply"),
        "--normals",
        &p("cylinder.ply"),
        "--fix",
        &p("side.txt"),
        "--fidelity",
        "0",
        "--rigidity",
        "0",
        "--boundary",
        "free",
        "-o",
        &p("loose.ply"),
    ]);
    let loose = read("loose.ply");
    let off = loose
        .positions()
        .iter()
        .map(|q| ((q.x * q.x + (q.z - r) * (q.z - r)).sqrt() - r).abs())
        .fold(0.0, f64::max);
    assert!(off > 0.1 * diagonal, "{off}");

    // The Gaussian bump of scripts/design_example.py, boundary fixed.
    let (cx, cy, amplitude, s) = (0.5, 0.5, 0.15, 0.12);
    let height =
        |x: f64, y: f64| amplitude * (-((x - cx).powi(2) + (y - cy).powi(2)) / (2.0 * s * s)).exp();
    let bump: Vec<DVec3> = flat
        .faces()
        .map(|f| {
            let c = f
                .iter()
                .map(|&i| flat.positions()[i as usize])
                .sum::<DVec3>()
                / f.len() as f64;
            let z = height(c.x, c.y);
            DVec3::new(z * (c.x - cx) / (s * s), z * (c.y - cy) / (s * s), 1.0).normalize()
        })
        .collect();
    write_normals("bump.ply", &bump);
    let out = run_ok(&[
        "integrate",
        &p("flat.ply"),
        "--normals",
        &p("bump.ply"),
        "--fidelity",
        "0",
        "-o",
        &p("dome.ply"),
    ]);
    assert!(!out.contains("not converged"), "{out}");
    let dome = read("dome.ply");
    let worst = dome
        .positions()
        .iter()
        .map(|q| (q.z - height(q.x, q.y)).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "bump: height within {:.2e} of the diagonal",
        worst / flat.bounding_box_diagonal()
    );
    assert!(worst <= 0.01 * flat.bounding_box_diagonal());
}

/// An ASCII PLY of `mesh` with per-vertex normals.
fn ply_with_vertex_normals(mesh: &meshfilter::Mesh, normals: &[meshfilter::glam::DVec3]) -> String {
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
         property double nx\nproperty double ny\nproperty double nz\nelement face {}\n\
         property list uchar int vertex_indices\nend_header\n",
        mesh.vertex_count(),
        mesh.face_count()
    );
    for (p, n) in mesh.positions().iter().zip(normals) {
        s += &format!(
            "{:?} {:?} {:?} {:?} {:?} {:?}\n",
            p.x, p.y, p.z, n.x, n.y, n.z
        );
    }
    for f in mesh.faces() {
        s += &format!(
            "{} {}\n",
            f.len(),
            f.iter()
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    s
}

/// `integrate --vertex-normals` and `dual`: the clean sphere's vertex
/// normals bring a noisy sphere closer to it; bad normal files are clear
/// errors.
#[test]
fn integrate_vertex_normals_through_the_dual_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    run_ok(&[
        "generate",
        "icosphere",
        "--resolution",
        "3",
        "-o",
        &p("s.ply"),
    ]);
    run_ok(&[
        "noise",
        &p("s.ply"),
        "-o",
        &p("noisy.ply"),
        "--sigma",
        "0.3",
    ]);
    let read = |name: &str| read_mesh(p(name));
    let (clean, noisy) = (read("s.ply"), read("noisy.ply"));
    let normals: Vec<_> = clean.positions().iter().map(|q| q.normalize()).collect();
    std::fs::write(p("noisy_vn.ply"), ply_with_vertex_normals(&noisy, &normals)).unwrap();
    let out = run_ok(&[
        "integrate",
        &p("noisy_vn.ply"),
        "--vertex-normals",
        "input",
        "-o",
        &p("out.ply"),
    ]);
    assert!(out.contains("dual mesh: 642 faces"), "{out}");
    let compare = |name: &str| -> f64 {
        let o = run_ok(&["compare", &p(name), &p("s.ply"), "--json"]);
        let v: serde_json::Value = serde_json::from_str(&o).unwrap();
        v["mean_angle_deg"].as_f64().unwrap()
    };
    let (before, after) = (compare("noisy.ply"), compare("out.ply"));
    assert!(after < 0.5 * before, "{before} -> {after}");
    // The same normals from a separate file.
    run_ok(&[
        "integrate",
        &p("noisy.ply"),
        "--vertex-normals",
        &p("noisy_vn.ply"),
        "-o",
        &p("out2.ply"),
    ]);
    assert_eq!(read("out2.ply").positions(), read("out.ply").positions());
    // Errors: no vertex normals, a count mismatch.
    let o = meshfilter(&[
        "integrate",
        &p("noisy.ply"),
        "--vertex-normals",
        "input",
        "-o",
        &p("x.ply"),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("no per-vertex normals"),
        "{}",
        stderr(&o)
    );
    run_ok(&[
        "generate",
        "icosphere",
        "--resolution",
        "1",
        "-o",
        &p("small.ply"),
    ]);
    let small = read("small.ply");
    let n: Vec<_> = small.positions().iter().map(|q| q.normalize()).collect();
    std::fs::write(p("small_vn.ply"), ply_with_vertex_normals(&small, &n)).unwrap();
    let o = meshfilter(&[
        "integrate",
        &p("noisy.ply"),
        "--vertex-normals",
        &p("small_vn.ply"),
        "-o",
        &p("x.ply"),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("42 vertex normals, but"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("x.ply").exists());
    // The dual of the cube is an octahedron.
    let cube = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/meshes/models/cube.off"
    );
    let out = run_ok(&["dual", cube, "-o", &p("octahedron.off")]);
    assert!(out.contains("6 vertices (one per face), 8 faces"), "{out}");
    let octahedron = read("octahedron.off");
    assert!(octahedron.faces().all(|f| f.len() == 3));
}
