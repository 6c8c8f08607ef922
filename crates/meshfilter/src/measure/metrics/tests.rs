//! Unit tests of [`super`].

use super::*;
use crate::mesh::geometry::face_normals;

#[test]
fn a_face_turned_over_is_folded() {
    let cube = crate::shapes::icosphere(1);
    let t = Topology::new(&cube);
    let mut n = face_normals(&cube);
    assert_eq!(folded_faces(&t, &n), 0);
    n[3] = -n[3];
    assert_eq!(folded_faces(&t, &n), 1);
}
use crate::shapes;

/// [`change`] by its definitions, with per-face arrays: the reference
/// the one-pass version must match.
fn change_by_definition(mesh: &Mesh, t: &Topology, after: &[DVec3]) -> (usize, usize) {
    let (before, faces) = (mesh.positions(), mesh.face_count());
    let area = |p: &[DVec3], f: usize| area_vector(p, mesh.face(f));
    let mean = (0..faces).map(|f| area(before, f).length()).sum::<f64>() / faces as f64;
    let collapsed = (0..faces)
        .filter(|&f| {
            area(before, f).length() > 1e-10 * mean && area(after, f).length() <= 1e-10 * mean
        })
        .count();
    let n0: Vec<DVec3> = (0..faces)
        .map(|f| normalize_or_zero(area(before, f)))
        .collect();
    let n1: Vec<DVec3> = (0..faces)
        .map(|f| normalize_or_zero(area(after, f)))
        .collect();
    let dual = t.dual_graph();
    let flipped = (0..faces)
        .filter(|&f| n0[f].dot(n1[f]) < 0.0)
        .filter(|&f| {
            (n0[f] + dual.row(f).iter().map(|&g| n0[g as usize]).sum::<DVec3>()).dot(n1[f]) < 0.0
        })
        .count();
    (collapsed, flipped)
}

#[test]
fn change_of_a_cube_scaled_about_its_centre() {
    // Every corner moves by half the diagonal of a unit cube, the
    // volume grows 8-fold, the result leaves the box by half a
    // diagonal; no face flips or collapses (quads: the polygon path).
    let cube = shapes::cube();
    let t = Topology::new(&cube);
    let (lo, hi) = cube.bounding_box().unwrap();
    let (c, side) = (0.5 * (lo + hi), (hi - lo).x);
    let after: Vec<DVec3> = cube
        .positions()
        .iter()
        .map(|&p| c + 2.0 * (p - c))
        .collect();
    let ch = change(&cube, &t, &after);
    assert_eq!((ch.moved, ch.flipped_faces, ch.collapsed_faces), (8, 0, 0));
    assert!((ch.max_displacement - 0.5 * 3f64.sqrt() * side / side).abs() < 1e-12);
    assert!((ch.volume_change.unwrap() - 7.0).abs() < 1e-12);
    assert!((ch.escape - 0.5).abs() < 1e-12, "{}", ch.escape);
}

#[test]
fn change_counts_match_their_definitions() {
    // A torus with large random moves (some faces flip), one edge
    // collapsed to a point (its two faces lose all area), and a
    // mirrored grid (every face flips, no volume: open).
    let torus = shapes::torus(40, 20);
    let t = Topology::new(&torus);
    let mut after: Vec<DVec3> = torus
        .positions()
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let h = |k: u64| ((i as u64 * 2_654_435_761 + k * 97) % 1000) as f64 / 1000.0 - 0.5;
            p + 0.12 * DVec3::new(h(1), h(2), h(3))
        })
        .collect();
    after[0] = after[1];
    let ch = change(&torus, &t, &after);
    let (collapsed, flipped) = change_by_definition(&torus, &t, &after);
    assert!(collapsed >= 2 && flipped > 0, "{collapsed} {flipped}");
    assert_eq!((ch.collapsed_faces, ch.flipped_faces), (collapsed, flipped));
    assert!(ch.volume_change.is_some());

    let grid = shapes::grid(12, 9);
    let t = Topology::new(&grid);
    let mirrored: Vec<DVec3> = grid
        .positions()
        .iter()
        .map(|p| DVec3::new(-p.x, p.y, p.z))
        .collect();
    let ch = change(&grid, &t, &mirrored);
    assert_eq!(ch.flipped_faces, grid.face_count());
    assert_eq!(
        change_by_definition(&grid, &t, &mirrored),
        (0, grid.face_count())
    );
    assert_eq!(ch.volume_change, None);
}

#[test]
fn angular_change_of_hand_picked_normals() {
    let a = [DVec3::Z, DVec3::Z, DVec3::ZERO, DVec3::X];
    let b = [
        DVec3::Z,
        DVec3::X,
        DVec3::Y,
        DVec3::new(1.0, 1.0, 0.0).normalize(),
    ];
    // 0° and 90° and 45°; the zero normal is left out.
    let (mean, max) = angular_change(&a, &b);
    assert!((mean - 45.0).abs() < 1e-12, "{mean}");
    assert!((max - 90.0).abs() < 1e-12, "{max}");
    assert_eq!(angular_change(&[DVec3::ZERO], &[DVec3::Z]), (0.0, 0.0));
}

#[test]
fn identical_meshes_compare_to_zero_and_counts_must_match() {
    let mesh = shapes::icosphere(2);
    let c = compare(&mesh, &mesh).unwrap();
    assert_eq!(c.mean_angle_deg, 0.0);
    assert!(c.ev < 1e-15 && c.hausdorff < 1e-15 && c.tangential_rms == 0.0);
    assert_eq!(c.volume_change, Some(0.0));
    assert!(compare(&mesh, &shapes::icosphere(1)).is_err());
    // A uniform scale by 1.01 of the unit sphere: distance ≈ 0.01.
    let scaled = mesh
        .with_positions(mesh.positions().iter().map(|p| *p * 1.01).collect())
        .unwrap();
    let c = compare(&scaled, &mesh).unwrap();
    assert!((c.hausdorff - 0.01).abs() < 2e-3 && c.mean_angle_deg < 1e-9);
    assert!((c.volume_change.unwrap() - (1.01f64.powi(3) - 1.0)).abs() < 1e-9);
    // Radial displacement is not tangential.
    assert!(c.tangential_rms < 2e-3);
}
/// Distance from `p` to `mesh`'s surface by testing every fan triangle.
fn brute_distance(mesh: &Mesh, p: DVec3) -> f64 {
    let x = mesh.positions();
    mesh.faces()
        .flat_map(|f| (1..f.len() - 1).map(move |k| [f[0], f[k], f[k + 1]]))
        .map(|[a, b, c]| {
            let q = closest_point_on_triangle(p, x[a as usize], x[b as usize], x[c as usize]);
            (q - p).length()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn distances_match_brute_force_on_a_polygon_mesh() {
    // The cube's quads (split into fans) against a jittered copy.
    let truth = shapes::cube();
    let moved: Vec<DVec3> = truth
        .positions()
        .iter()
        .enumerate()
        .map(|(i, p)| *p * (1.0 + 0.1 * (i as f64 * 1.7).sin()))
        .collect();
    let result = truth.with_positions(moved).unwrap();
    let c = compare(&result, &truth).unwrap();
    let forward: Vec<f64> = result
        .positions()
        .iter()
        .map(|p| brute_distance(&truth, *p))
        .collect();
    let backward = truth
        .positions()
        .iter()
        .map(|p| brute_distance(&result, *p))
        .fold(0.0, f64::max);
    let hausdorff = forward.iter().copied().fold(backward, f64::max);
    let mean = forward.iter().sum::<f64>() / forward.len() as f64;
    assert!(
        (c.hausdorff - hausdorff).abs() < 1e-12,
        "{} {hausdorff}",
        c.hausdorff
    );
    assert!((c.mean_dist - mean).abs() < 1e-12);
}

#[test]
fn the_largest_distance_is_found_with_few_exact_queries() {
    // exact(i) below upper(i) by a varying slack; the pruned search
    // returns the plain maximum and skips most exact queries.
    let exact = |i: u32| ((i as f64 * 0.7548).sin() + 1.0) * 0.5;
    let upper = |i: u32| exact(i) + 0.01 * ((i as f64 * 0.31).cos() + 1.0);
    let items: Vec<u32> = (0..20_000).collect();
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let found = largest_below_bounds(&items, upper, |i| {
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        exact(i)
    });
    let plain = items.iter().map(|&i| exact(i)).fold(0.0, f64::max);
    assert_eq!(found, plain);
    assert!(calls.into_inner() < 2_000);
    assert_eq!(largest_below_bounds(&[], upper, exact), 0.0);
}

#[test]
fn edge_summary_counts_each_edge_once_and_finds_boundaries() {
    // Against a plain count of the unique vertex pairs: an open grid,
    // the cube's quads, a closed sphere.
    for mesh in [shapes::grid(3, 2), shapes::cube(), shapes::icosphere(1)] {
        let mut pairs: Vec<(u32, u32, usize)> = Vec::new();
        for f in mesh.faces() {
            for k in 0..f.len() {
                let (a, b) = (f[k], f[(k + 1) % f.len()]);
                let key = (a.min(b), a.max(b));
                match pairs.iter_mut().find(|p| (p.0, p.1) == key) {
                    Some(p) => p.2 += 1,
                    None => pairs.push((key.0, key.1, 1)),
                }
            }
        }
        let x = mesh.positions();
        let mean = pairs
            .iter()
            .map(|p| (x[p.0 as usize] - x[p.1 as usize]).length())
            .sum::<f64>()
            / pairs.len() as f64;
        let closed = pairs.iter().all(|p| p.2 > 1);
        let (m, c) = edge_summary(&mesh, &vertex_face_lists(&mesh));
        assert!((m - mean).abs() < 1e-12 && c == closed, "{m} {mean} {c}");
    }
    assert!(!edge_summary(&shapes::grid(3, 2), &vertex_face_lists(&shapes::grid(3, 2))).1);
}

#[test]
fn thickness_is_zero_in_a_plane_one_for_a_sphere_and_rotation_invariant() {
    let sphere = shapes::icosphere(3);
    let t = thickness(sphere.positions());
    assert!((t - 1.0).abs() < 1e-9, "{t}");
    // A box of sides 1, 2, 4: the thinnest over the widest spread is 1/4.
    let corners: Vec<DVec3> = (0..8)
        .map(|i| {
            DVec3::new(
                (i & 1) as f64,
                2.0 * ((i >> 1) & 1) as f64,
                4.0 * ((i >> 2) & 1) as f64,
            )
        })
        .collect();
    assert!((thickness(&corners) - 0.25).abs() < 1e-12);
    // The same box turned about a skew axis, and a plane turned likewise.
    let turn = glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    let turned: Vec<DVec3> = corners.iter().map(|&p| turn * p).collect();
    assert!((thickness(&turned) - 0.25).abs() < 1e-9);
    let plane: Vec<DVec3> = sphere
        .positions()
        .iter()
        .map(|p| turn * DVec3::new(p.x, p.y, 0.0))
        .collect();
    assert!(thickness(&plane) < 1e-7);
    // Far from the origin: the moments are taken about a point of the set.
    let far: Vec<DVec3> = sphere
        .positions()
        .iter()
        .map(|&p| p + DVec3::new(1e6, -2e6, 3e6))
        .collect();
    assert!((thickness(&far) - 1.0).abs() < 1e-6, "{}", thickness(&far));
    let far_plane: Vec<DVec3> = plane.iter().map(|&p| p + DVec3::splat(1e6)).collect();
    assert!(thickness(&far_plane) < 1e-6);
    // Many points (several chunks of the parallel sum): the same value
    // as a box's corners repeated, which has the same covariance.
    let repeated: Vec<DVec3> = corners.iter().cycle().take(8 * 5000).copied().collect();
    assert!((thickness(&repeated) - 0.25).abs() < 1e-10);
}

#[test]
fn a_mesh_squashed_into_a_plane_is_flattened_and_a_shrunk_one_is_not() {
    let mesh = shapes::icosphere(2);
    let topology = Topology::new(&mesh);
    let flat: Vec<DVec3> = mesh
        .positions()
        .iter()
        .map(|p| DVec3::new(0.2, p.y, p.z))
        .collect();
    assert!(change(&mesh, &topology, &flat).flattened);
    let shrunk: Vec<DVec3> = mesh.positions().iter().map(|p| *p * 0.01).collect();
    let c = change(&mesh, &topology, &shrunk);
    assert!(!c.flattened);
    assert!(c.volume_change.unwrap() < -0.99);
}
