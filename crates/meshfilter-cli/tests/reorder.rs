//! The CLI renumbers large meshes stored in an order with no locality
//! before filtering them (`meshfilter::mesh::reorder`). These tests run the same
//! jobs on one mesh stored in two orders — generated (left alone) and
//! shuffled (renumbered internally) — and check that the results agree
//! vertex by vertex and face by face, and that indices read from files
//! (`--fix`, `--creases`, `--fix-faces`) and per-face normals
//! (`integrate --normals`) name the input's vertices and faces.

use meshfilter::glam::DVec3;
use meshfilter::{shapes, Mesh};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs meshfilter with `-v`, asserts success, returns its standard error.
fn run(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_meshfilter"))
        .arg("-v")
        .args(args)
        .output()
        .expect("run meshfilter");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
    err
}

/// A permutation of `0..n` (Fisher–Yates on xorshift64).
fn permutation(n: usize, seed: u64) -> Vec<usize> {
    let mut state = seed ^ 0x2545_F491_4F6C_DD1D;
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        p.swap(i, (state % (i as u64 + 1)) as usize);
    }
    p
}

fn inverse(p: &[usize]) -> Vec<usize> {
    let mut inv = vec![0; p.len()];
    for (k, &v) in p.iter().enumerate() {
        inv[v] = k;
    }
    inv
}

/// The two stored orders of one bumpy open grid: `vertex[k]` and `face[k]`
/// are the input vertex and face of the shuffled mesh's vertex and face `k`.
struct TwoOrders {
    ordered: Mesh,
    shuffled: Mesh,
    vertex: Vec<usize>,
    face: Vec<usize>,
}

fn two_orders() -> TwoOrders {
    // 202 500 vertices: large enough to be renumbered, and a random order
    // spreads most faces over more than 2^16 indices.
    let grid = shapes::grid(450, 450);
    let bumpy: Vec<DVec3> = grid
        .positions()
        .iter()
        .enumerate()
        .map(|(i, p)| *p + DVec3::Z * (0.002 * ((i * 7919) % 101) as f64 / 101.0))
        .collect();
    let ordered = grid.with_positions(bumpy).unwrap();
    let vertex = permutation(ordered.vertex_count(), 11);
    let face = permutation(ordered.face_count(), 12);
    let rank = inverse(&vertex);
    let positions = vertex.iter().map(|&v| ordered.positions()[v]).collect();
    let faces: Vec<Vec<u32>> = face
        .iter()
        .map(|&f| {
            ordered
                .face(f)
                .iter()
                .map(|&v| rank[v as usize] as u32)
                .collect()
        })
        .collect();
    let shuffled = Mesh::from_faces(positions, &faces).unwrap();
    TwoOrders {
        ordered,
        shuffled,
        vertex,
        face,
    }
}

fn write_mesh(dir: &Path, name: &str, mesh: &Mesh) -> PathBuf {
    let path = dir.join(name);
    let options =
        meshfilter_io::WriteOptions::default().with_encoding(meshfilter_io::Encoding::Binary);
    meshfilter_io::write_mesh(&path, mesh, &options).unwrap();
    path
}

fn read(path: &Path) -> meshfilter_io::MeshFile {
    meshfilter_io::read_mesh(path, None).unwrap()
}

fn write_lines(dir: &Path, name: &str, rows: &[Vec<usize>]) -> PathBuf {
    let text: String = rows
        .iter()
        .map(|r| {
            let r: Vec<String> = r.iter().map(usize::to_string).collect();
            r.join(" ") + "\n"
        })
        .collect();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Largest distance between the shuffled result's vertex `k` and the
/// ordered result's vertex `vertex[k]`.
fn vertex_gap(t: &TwoOrders, ordered: &[DVec3], shuffled: &[DVec3]) -> f64 {
    shuffled
        .iter()
        .zip(&t.vertex)
        .map(|(p, &v)| (*p - ordered[v]).length())
        .fold(0.0, f64::max)
}

#[test]
fn jobs_give_the_same_result_in_any_stored_order() {
    let t = two_orders();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ordered = write_mesh(d, "ordered.ply", &t.ordered);
    let shuffled = write_mesh(d, "shuffled.ply", &t.shuffled);
    let (o, s) = (ordered.to_str().unwrap(), shuffled.to_str().unwrap());
    let rank = inverse(&t.vertex);
    let face_rank = inverse(&t.face);

    // The same vertices, faces and crease edges, named in each order.
    let fixed = [0usize, 17, 1234, 50_000, 202_499];
    let fix_o = write_lines(d, "fix_o.txt", &fixed.map(|v| vec![v]));
    let fix_s = write_lines(d, "fix_s.txt", &fixed.map(|v| vec![rank[v]]));
    let crease: Vec<[usize; 2]> = (0..3)
        .map(|f| {
            let face = t.ordered.face(1000 + 900 * f);
            [face[0] as usize, face[1] as usize]
        })
        .collect();
    let creases_o = write_lines(
        d,
        "creases_o.txt",
        &crease.iter().map(|e| e.to_vec()).collect::<Vec<_>>(),
    );
    let creases_s = write_lines(
        d,
        "creases_s.txt",
        &crease
            .iter()
            .map(|e| vec![rank[e[0]], rank[e[1]]])
            .collect::<Vec<_>>(),
    );
    let fixed_faces = [3usize, 4000, 100_000];
    let ff_o = write_lines(d, "ff_o.txt", &fixed_faces.map(|f| vec![f]));
    let ff_s = write_lines(d, "ff_s.txt", &fixed_faces.map(|f| vec![face_rank[f]]));
    // The files each placeholder stands for, in the generated and the
    // shuffled order.
    let files = [
        ("FIX", &fix_o, &fix_s),
        ("CREASES", &creases_o, &creases_s),
        ("FACES", &ff_o, &ff_s),
    ];
    let fill = |flags: &[&str], shuffled: bool| -> Vec<String> {
        flags
            .iter()
            .map(|&f| match files.iter().find(|(name, ..)| *name == f) {
                Some((_, o, s)) => (if shuffled { s } else { o }).to_str().unwrap().to_owned(),
                None => f.to_owned(),
            })
            .collect()
    };

    let diagonal = t.ordered.bounding_box_diagonal();
    let jobs: [(&str, &[&str], f64); 4] = [
        ("smooth", &[], 1e-12),
        (
            "smooth",
            &[
                "--weights",
                "fujiwara",
                "--nonlinear",
                "--boundary",
                "fixed",
                "--fix",
                "FIX",
            ],
            1e-12,
        ),
        (
            "smooth",
            &[
                "--weights",
                "cotan",
                "--boundary",
                "curve",
                "--creases",
                "CREASES",
            ],
            1e-12,
        ),
        // The counts given: organic chooses its normal and vertex steps
        // on a sample seeded along the stored order, and the two orders'
        // samples differ (9,728 against 10,132 faces judged here), where
        // near-equal vertex counts can tie differently (160 against 40
        // steps); what is tested is that the filter itself ignores the
        // order.
        (
            "denoise",
            &[
                "--fix-faces",
                "FACES",
                "--fix",
                "FIX",
                "--normal-steps",
                "45",
                "--vertex-steps",
                "40",
            ],
            1e-7,
        ),
    ];
    for (k, (command, flags, tolerance)) in jobs.into_iter().enumerate() {
        let (extra_o, extra_s) = (fill(flags, false), fill(flags, true));
        let out_o = d.join(format!("out{k}_o.ply"));
        let out_s = d.join(format!("out{k}_s.ply"));
        let mut args_o = vec![command, o, "-o", out_o.to_str().unwrap()];
        args_o.extend(extra_o.iter().map(String::as_str));
        let mut args_s = vec![command, s, "-o", out_s.to_str().unwrap()];
        args_s.extend(extra_s.iter().map(String::as_str));
        let log_o = run(&args_o);
        let log_s = run(&args_s);
        assert!(!log_o.contains("spatial order"), "{log_o}");
        assert!(log_s.contains("spatial order"), "{log_s}");
        let (ro, rs) = (read(&out_o).mesh, read(&out_s).mesh);
        // Written in the input's order: the same faces as the input.
        assert_eq!(rs.face_indices(), t.shuffled.face_indices());
        let gap = vertex_gap(&t, ro.positions(), rs.positions());
        let moved = vertex_gap(&t, ro.positions(), t.shuffled.positions());
        assert!(moved > 1e-4 * diagonal, "{command} {k}: nothing moved");
        assert!(
            gap <= tolerance * diagonal,
            "{command} {k}: results differ by {gap:e}"
        );
        // Fixed vertices did not move, in either order.
        if flags.contains(&"--fix") {
            for &v in &fixed {
                assert_eq!(ro.positions()[v], t.ordered.positions()[v]);
                assert_eq!(rs.positions()[rank[v]], t.shuffled.positions()[rank[v]]);
            }
        }
    }

    // Per-face output and input: normals (with fixed faces), then
    // integrate from them.
    let n_o = d.join("normals_o.ply");
    let n_s = d.join("normals_s.ply");
    run(&[
        "normals",
        o,
        "-o",
        n_o.to_str().unwrap(),
        "--fix-faces",
        ff_o.to_str().unwrap(),
    ]);
    run(&[
        "normals",
        s,
        "-o",
        n_s.to_str().unwrap(),
        "--fix-faces",
        ff_s.to_str().unwrap(),
    ]);
    let (no, ns) = (read(&n_o), read(&n_s));
    let (no, ns) = (no.face_normals.unwrap(), ns.face_normals.unwrap());
    let before = meshfilter::mesh::geometry::face_normals(&t.ordered);
    let mut changed = 0;
    for (k, &f) in t.face.iter().enumerate() {
        assert!((ns[k] - no[f]).length() < 1e-12, "face {k}");
        changed += usize::from((no[f] - before[f]).length() > 1e-9);
    }
    assert!(changed > t.face.len() / 2, "the normals were filtered");
    for &f in &fixed_faces {
        assert!(
            (no[f] - before[f]).length() < 1e-15,
            "fixed face {f} kept its normal"
        );
    }
    let i_o = d.join("integrated_o.ply");
    let i_s = d.join("integrated_s.ply");
    run(&[
        "integrate",
        o,
        "--normals",
        n_o.to_str().unwrap(),
        "-o",
        i_o.to_str().unwrap(),
    ]);
    run(&[
        "integrate",
        s,
        "--normals",
        n_s.to_str().unwrap(),
        "-o",
        i_s.to_str().unwrap(),
    ]);
    let gap = vertex_gap(&t, read(&i_o).mesh.positions(), read(&i_s).mesh.positions());
    assert!(
        gap <= 1e-7 * diagonal,
        "integrate: results differ by {gap:e}"
    );
}
