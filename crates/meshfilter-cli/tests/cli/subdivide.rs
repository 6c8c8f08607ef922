//! `meshfilter subdivide`: hand-worked counts, exact midpoints, carried
//! creases and fixed vertices that the filter commands read back.

use crate::common::*;

#[test]
fn subdivide_counts_positions_and_carried_sets() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    // The icosahedron: 12 vertices, 30 edges, 20 triangles.
    run_ok(&[
        "generate",
        "icosphere",
        "--resolution",
        "0",
        "-o",
        &p("ico.ply"),
    ]);
    let out = run_ok(&[
        "subdivide",
        &p("ico.ply"),
        "-o",
        &p("ico2.ply"),
        "--levels",
        "2",
    ]);
    assert!(
        out.contains("12 -> 162 vertices, 20 -> 320 faces (triangles)"),
        "{out}"
    );
    let (ico, fine) = (read_mesh(p("ico.ply")), read_mesh(p("ico2.ply")));
    assert_eq!((fine.vertex_count(), fine.face_count()), (162, 320));
    assert_eq!(&fine.positions()[..12], ico.positions());
    // Every level-one vertex is the exact midpoint of two original ones.
    for m in &fine.positions()[12..42] {
        let found = (0..12)
            .any(|a| (a + 1..12).any(|b| *m == 0.5 * (ico.positions()[a] + ico.positions()[b])));
        assert!(found, "{m}");
    }
    // The cube (quads): a crease edge and a fixed vertex, carried two levels.
    let cube = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/meshes/models/cube.off"
    );
    let c = read_mesh(cube);
    let f0 = c.face(0);
    let (a, b) = (f0[0], f0[1]);
    std::fs::write(p("crease.txt"), format!("{a} {b}\n")).unwrap();
    std::fs::write(p("fix.txt"), "3\n").unwrap();
    let out = run_ok(&[
        "subdivide",
        cube,
        "-o",
        &p("cube2.off"),
        "--levels",
        "2",
        "--creases",
        &p("crease.txt"),
        "--write-creases",
        &p("c2.txt"),
        "--fix",
        &p("fix.txt"),
        "--write-fix",
        &p("f2.txt"),
    ]);
    assert!(
        out.contains("8 -> 98 vertices, 6 -> 96 faces (quads)"),
        "{out}"
    );
    let creases = std::fs::read_to_string(p("c2.txt")).unwrap();
    let pairs: Vec<&str> = creases.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(pairs.len(), 4, "{creases}");
    let fine = read_mesh(p("cube2.off"));
    let (pa, pb) = (c.positions()[a as usize], c.positions()[b as usize]);
    for pair in &pairs {
        for v in pair.split_whitespace() {
            let q = fine.positions()[v.parse::<usize>().unwrap()];
            assert!(
                (q - pa).cross(pb - pa).length() < 1e-12,
                "{pair}: off the crease"
            );
        }
    }
    let fixed = std::fs::read_to_string(p("f2.txt")).unwrap();
    assert_eq!(
        fixed
            .lines()
            .filter(|l| !l.starts_with('#'))
            .collect::<Vec<_>>(),
        ["3"]
    );
    // The carried files are what the filter commands read.
    run_ok(&[
        "smooth",
        &p("cube2.off"),
        "-o",
        &p("s.off"),
        "--creases",
        &p("c2.txt"),
        "--fix",
        &p("f2.txt"),
    ]);
    assert_eq!(read_mesh(p("s.off")).positions()[3], fine.positions()[3]);
}

#[test]
fn subdivide_refuses_impossible_requests() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    run_ok(&[
        "generate",
        "icosphere",
        "--resolution",
        "0",
        "-o",
        &p("ico.ply"),
    ]);
    for (args, message) in [
        (vec!["--levels", "9"], "more than 8"),
        (vec!["--write-fix", "f.txt"], "--write-fix needs --fix"),
        (
            vec!["--write-creases", "c.txt"],
            "needs --crease-angle or --creases",
        ),
    ] {
        let (input, output) = (p("ico.ply"), p("out.ply"));
        let mut all = vec!["subdivide", input.as_str(), "-o", output.as_str()];
        let owned: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        all.extend(owned.iter().map(|s| s.as_str()));
        let o = meshfilter(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(message), "{}", stderr(&o));
    }
    let o = meshfilter(&[
        "subdivide",
        &p("ico.ply"),
        "-o",
        &p("out.ply"),
        "--levels",
        "8",
        "--max-memory",
        "1M",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("need about"), "{}", stderr(&o));
    assert!(!dir.path().join("out.ply").exists());
}
