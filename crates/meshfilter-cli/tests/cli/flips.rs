//! `meshfilter denoise` on a thin closed plate: the faces it turns over
//! on the rim are counted, reported and repaired.

use crate::common::*;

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
        // Ten normal steps of organic (its count before it chose from the
        // noise) turn the rim over; fewer, as the noise there asks for,
        // do not. (Under auto this clean plate, whose rims the noise
        // estimate reads as impulsive noise, is judged a cad part.)
        let mut args = vec![
            "denoise",
            src.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--preset",
            "organic",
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
