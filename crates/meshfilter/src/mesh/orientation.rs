//! Keeping a filter from turning faces over.
//!
//! Integrating filtered normals (phase 2) moves every vertex by a few
//! steps of a descent on ψ; on slivers of a thin rim or at a sharp fold a
//! vertex can pass over the opposite edge of a small face, which then
//! points inwards: a flipped face, visible as a dark speck and wrong for
//! everything downstream (rendering, offsets, booleans). docs/quality.md
//! ("Flipped faces") counts them on the repository's models.
//!
//! A face counts as flipped by a filter when its normal turned by more
//! than 90° from the input's *and* points away from the mean input normal
//! of the face and its edge neighbours: a face that noise had turned over
//! and the filter turned back is not counted ([`created_flip`], the test
//! of [`crate::measure::metrics::Change::flipped_faces`]).
//!
//! `denoise` adds a second test ([`restore_towards_normals`]): the face
//! must also point away from the filtered normal it was integrated
//! towards, where the input's did not. On noisy input the neighbourhood
//! test alone also catches faces that noise had turned over and the filter
//! turned back, and moving those back made the results worse.
//!
//! [`restore_orientation`] removes them after the fact, locally: the
//! vertices of flipped faces are moved along their vertex normal to the
//! level of their neighbours' mean ([`RELAXATIONS`] rounds), then back
//! towards their input positions (half the way, up to [`HALVINGS`] times,
//! then all the way), and only the faces around moved vertices are
//! checked again. At the input positions no face is flipped, so this
//! ends, and every vertex away from a flipped face keeps the filter's
//! result exactly. The rounds work on sorted vertex sets, so the result
//! does not depend on the thread count. Moving them freely to their neighbours' mean would
//! slide vertices along the surface, the tangential drift the paper's
//! algorithm is free of: along the normal only, there is none.
use crate::mesh::geometry::{area_vector, normalize_or_zero};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;
use rayon::prelude::*;

/// Rounds that move the offending vertices half-way back before the
/// remaining ones are put back at their input positions.
pub const HALVINGS: usize = 6;

/// Rounds that first move the offending vertices along their normal to
/// the level of their neighbours' mean.
pub const RELAXATIONS: usize = 3;

/// True when face `f` is flipped from `before` to `after` (see the module
/// docs); `dual` is the mesh's dual graph (edge neighbours).
pub fn created_flip(
    mesh: &Mesh,
    dual: &crate::mesh::graph::Csr,
    before: &[DVec3],
    after: &[DVec3],
    f: usize,
) -> bool {
    created_flip_with(mesh, dual.row(f), before, after, f)
}

/// [`created_flip`] with face `f`'s dual-graph row given.
fn created_flip_with(
    mesh: &Mesh,
    neighbours: &[u32],
    before: &[DVec3],
    after: &[DVec3],
    f: usize,
) -> bool {
    let normal = |p: &[DVec3], g: usize| normalize_or_zero(area_vector(p, mesh.face(g)));
    let (n0, n1) = (normal(before, f), normal(after, f));
    if n0.dot(n1) >= 0.0 {
        return false;
    }
    let around: DVec3 = neighbours.iter().map(|&g| normal(before, g as usize)).sum();
    (n0 + around).dot(n1) < 0.0
}

/// The dual-graph rows of `faces` (faces across each of their edges that
/// has exactly two face incidences, in corner order: what
/// [`Topology::dual_graph`] holds for them) from one pass over the mesh's
/// corners, without building the edges of the whole mesh: for a few
/// faces, a hundred times cheaper than the graph.
fn local_dual_rows(mesh: &Mesh, faces: &[u32]) -> Vec<Vec<u32>> {
    use std::collections::HashMap;
    let mut wanted = vec![false; mesh.vertex_count()];
    for &f in faces {
        for &v in mesh.face(f as usize) {
            wanted[v as usize] = true;
        }
    }
    let touching: Vec<u32> = (0..mesh.face_count() as u32)
        .into_par_iter()
        .filter(|&g| mesh.face(g as usize).iter().any(|&v| wanted[v as usize]))
        .collect();
    let mut at: HashMap<u32, Vec<u32>> = HashMap::new();
    for &g in &touching {
        for &v in mesh.face(g as usize) {
            if wanted[v as usize] {
                let list = at.entry(v).or_default();
                if list.last() != Some(&g) {
                    list.push(g);
                }
            }
        }
    }
    // Incidences of the undirected edge {a, b} in face g.
    let incidences = |g: u32, a: u32, b: u32| {
        let face = mesh.face(g as usize);
        (0..face.len())
            .filter(|&k| {
                let (p, q) = (face[k], face[(k + 1) % face.len()]);
                (p == a && q == b) || (p == b && q == a)
            })
            .count()
    };
    faces
        .par_iter()
        .map(|&f| {
            let face = mesh.face(f as usize);
            let mut row = Vec::with_capacity(face.len());
            for k in 0..face.len() {
                let (a, b) = (face[k], face[(k + 1) % face.len()]);
                let mut seen = Vec::with_capacity(2);
                for &g in &at[&a] {
                    for _ in 0..incidences(g, a, b) {
                        seen.push(g);
                    }
                }
                if let [x, y] = seen[..] {
                    row.push(if x == f { y } else { x });
                }
            }
            row
        })
        .collect()
}

/// The faces among `candidates` flipped from `before` to `after`, in
/// parallel, in the order given.
pub fn created_flips_among(
    mesh: &Mesh,
    topology: &Topology,
    before: &[DVec3],
    after: &[DVec3],
    candidates: &[u32],
) -> Vec<u32> {
    if candidates.is_empty() {
        return Vec::new();
    }
    // A few candidates (a summary after smoothing) are judged from their
    // own neighbourhoods: building the edges of the whole mesh for them
    // took most of a large smoothing job's summary.
    if topology.dual_graph_if_built().is_none() && candidates.len() * 64 < mesh.face_count() {
        let rows = local_dual_rows(mesh, candidates);
        return candidates
            .par_iter()
            .zip(&rows)
            .filter(|&(&f, row)| created_flip_with(mesh, row, before, after, f as usize))
            .map(|(&f, _)| f)
            .collect();
    }
    // Built before the parallel loop: a worker waiting inside it for
    // another thread's build can be the one that build needs (a deadlock).
    let dual = topology.dual_graph();
    candidates
        .par_iter()
        .copied()
        .filter(|&f| created_flip(mesh, dual, before, after, f as usize))
        .collect()
}

/// What [`restore_orientation`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Restored {
    /// Faces flipped by the filter before the repair.
    pub flipped_faces: usize,
    /// Vertices moved back towards their input positions.
    pub vertices: usize,
    /// Rounds of moving back and checking again.
    pub rounds: usize,
}

/// Moves the vertices of faces flipped from `before` to `after` back
/// towards `before` until no face is flipped (see the module docs).
/// `flipped` are the flipped faces, when the caller already found them
/// (`None`: all faces are checked).
///
/// Shapes: `before` and `after` have one position per vertex of `mesh`;
/// `topology` is `mesh`'s.
pub fn restore_orientation(
    mesh: &Mesh,
    topology: &Topology,
    before: &[DVec3],
    after: &mut [DVec3],
    flipped: Option<Vec<u32>>,
) -> Restored {
    let dual = topology.dual_graph();
    let normals = crate::mesh::geometry::face_normals(mesh);
    let vertex_faces = topology.vertex_faces();
    restore(
        mesh,
        topology,
        before,
        after,
        flipped,
        |x, f| created_flip(mesh, dual, before, x, f),
        |v| vertex_normal(vertex_faces, &normals, v),
    )
}

/// Like [`restore_orientation`], with a face counted as turned over only
/// when it also points away from its target in `targets` (one unit normal
/// per face, e.g. the filtered normals a denoiser integrated) although the
/// input's did not: faces that noise had turned over and the filter turned
/// back are left alone even where the noisy neighbourhood would call them
/// flipped.
pub fn restore_towards_normals(
    mesh: &Mesh,
    topology: &Topology,
    before: &[DVec3],
    after: &mut [DVec3],
    targets: &[DVec3],
) -> Restored {
    let normal = |p: &[DVec3], f: usize| area_vector(p, mesh.face(f));
    let dual = topology.dual_graph();
    let vertex_faces = topology.vertex_faces();
    restore(
        mesh,
        topology,
        before,
        after,
        None,
        |x, f| {
            let t = targets[f];
            normal(x, f).dot(t) < 0.0
                && normal(before, f).dot(t) >= 0.0
                && created_flip(mesh, dual, before, x, f)
        },
        |v| vertex_normal(vertex_faces, targets, v),
    )
}

/// The repair of [`restore_orientation`] for any test `turned(x, f)` that
/// holds for no face at `x = before`.
fn restore(
    mesh: &Mesh,
    topology: &Topology,
    before: &[DVec3],
    after: &mut [DVec3],
    flipped: Option<Vec<u32>>,
    turned: impl Fn(&[DVec3], usize) -> bool + Sync,
    normal_at: impl Fn(usize) -> DVec3,
) -> Restored {
    let among = |x: &[DVec3], faces: &[u32]| -> Vec<u32> {
        faces
            .par_iter()
            .copied()
            .filter(|&f| turned(x, f as usize))
            .collect()
    };
    let mut bad = match flipped {
        Some(f) => f,
        None => {
            let all: Vec<u32> = (0..mesh.face_count() as u32).collect();
            among(after, &all)
        }
    };
    let mut report = Restored {
        flipped_faces: bad.len(),
        ..Restored::default()
    };
    if bad.is_empty() {
        return report;
    }
    let vertex_faces = topology.vertex_faces();
    let mut moved = vec![false; after.len()];
    while !bad.is_empty() {
        let mut vertices: Vec<u32> = bad
            .iter()
            .flat_map(|&f| mesh.face(f as usize).iter().copied())
            .collect();
        vertices.sort_unstable();
        vertices.dedup();
        if report.rounds < RELAXATIONS {
            // First to the mean of their neighbours (the filter's result
            // around them, which a fold sits across).
            let stars = topology.stars();
            // Along the vertex normal only: no tangential drift.
            let means: Vec<DVec3> = vertices
                .iter()
                .map(|&v| {
                    let row = stars.row(v as usize);
                    let x = after[v as usize];
                    let mean = row.iter().map(|&u| after[u as usize]).sum::<DVec3>()
                        / row.len().max(1) as f64;
                    let n = normal_at(v as usize);
                    x + n * n.dot(mean - x)
                })
                .collect();
            for (&v, m) in vertices.iter().zip(means) {
                after[v as usize] = m;
                moved[v as usize] = true;
            }
        } else {
            // Then half-way back towards the input, then all the way: a
            // face whose corners are all at their input positions is the
            // input's.
            let keep = if report.rounds < RELAXATIONS + HALVINGS {
                0.5
            } else {
                0.0
            };
            for &v in &vertices {
                let v = v as usize;
                after[v] = before[v] + keep * (after[v] - before[v]);
                moved[v] = true;
            }
        }
        let mut around: Vec<u32> = vertices
            .iter()
            .flat_map(|&v| vertex_faces.row(v as usize).iter().copied())
            .collect();
        around.sort_unstable();
        around.dedup();
        bad = among(after, &around);
        report.rounds += 1;
    }
    report.vertices = moved.iter().filter(|&&m| m).count();
    report
}

/// The normalised sum of `normals` over the faces around `v` (0 when they
/// cancel).
fn vertex_normal(vertex_faces: &crate::mesh::graph::Csr, normals: &[DVec3], v: usize) -> DVec3 {
    normalize_or_zero(
        vertex_faces
            .row(v)
            .iter()
            .map(|&f| normals[f as usize])
            .sum(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    /// A vertex of a flat grid pushed across its neighbours turns the
    /// faces around it over; the repair leaves no flipped face, moves only
    /// vertices of those faces, and leaves every other vertex exactly.
    #[test]
    fn a_vertex_pushed_through_its_neighbours_is_brought_back() {
        let grid = shapes::grid(9, 9);
        let t = Topology::new(&grid);
        let before = grid.positions().to_vec();
        let centre = 4 * 9 + 4;
        let mut after = before.clone();
        // Every vertex moves a little; the centre moves 3 spacings along x.
        for (i, p) in after.iter_mut().enumerate() {
            p.z += 1e-3 * (i % 5) as f64;
        }
        let spacing = (before[1] - before[0]).length();
        after[centre].x += 3.0 * spacing;
        let filtered = after.clone();
        let all: Vec<u32> = (0..grid.face_count() as u32).collect();
        let flipped = created_flips_among(&grid, &t, &before, &after, &all);
        assert!(!flipped.is_empty());
        let r = restore_orientation(&grid, &t, &before, &mut after, None);
        assert_eq!(r.flipped_faces, flipped.len());
        assert!(r.rounds >= 1 && r.vertices >= 1);
        assert!(created_flips_among(&grid, &t, &before, &after, &all).is_empty());
        // Only vertices near the fold moved (the repair spreads by at most
        // one ring a round); everything else keeps the filter's result.
        let mut changed = 0;
        for v in 0..after.len() {
            if after[v] != filtered[v] {
                changed += 1;
                let reach = (r.rounds + 2) as f64 * 1.5 * spacing;
                assert!((before[v] - before[centre]).length() <= reach, "vertex {v}");
            }
        }
        assert!(changed >= 1 && changed <= r.vertices);
        // Given the flipped faces, the same repair.
        let mut once = filtered.clone();
        let r1 = restore_orientation(&grid, &t, &before, &mut once, Some(flipped));
        assert_eq!(once, after);
        assert_eq!(r1, r);
    }

    /// Against target normals: faces turned against them are repaired,
    /// a face the input already had against its target is left alone.
    #[test]
    fn target_normals_judge_what_is_turned_over() {
        let grid = shapes::grid(9, 9);
        let t = Topology::new(&grid);
        let before = grid.positions().to_vec();
        let up = crate::mesh::geometry::face_normals(&grid)[0];
        let mut targets = vec![up; grid.face_count()];
        // Face 0 "noisy": its target points the other way; the input
        // disagrees with it already, so nothing may be done about it.
        targets[0] = -up;
        let centre = 4 * 9 + 4;
        let spacing = (before[1] - before[0]).length();
        let mut after = before.clone();
        after[centre].x += 3.0 * spacing;
        let filtered = after.clone();
        let r = restore_towards_normals(&grid, &t, &before, &mut after, &targets);
        assert!(r.flipped_faces > 0 && r.vertices > 0);
        let n = crate::mesh::geometry::face_normals(&grid.with_positions(after.clone()).unwrap());
        assert!((1..grid.face_count()).all(|f| n[f].dot(targets[f]) >= 0.0));
        for &v in grid.face(0) {
            assert_eq!(after[v as usize], filtered[v as usize]);
        }
    }

    #[test]
    fn nothing_to_restore_leaves_the_result_alone() {
        let mesh = shapes::icosphere(2);
        let t = Topology::new(&mesh);
        let before = mesh.positions().to_vec();
        let mut after: Vec<DVec3> = before.iter().map(|p| 1.1 * *p).collect();
        let copy = after.clone();
        let r = restore_orientation(&mesh, &t, &before, &mut after, None);
        assert_eq!(r, Restored::default());
        assert_eq!(after, copy);
    }

    #[test]
    fn local_dual_rows_are_the_dual_graph_rows() {
        // A grid with a fin on one edge (three faces there: not regular),
        // a quad and a boundary.
        let p: Vec<DVec3> = (0..12)
            .map(|i| DVec3::new((i % 4) as f64, (i / 4) as f64, (i % 3) as f64 * 0.1))
            .collect();
        let list: Vec<Vec<u32>> = vec![
            vec![0, 1, 5],
            vec![0, 5, 4],
            vec![1, 2, 6, 5],
            vec![2, 3, 7],
            vec![2, 7, 6],
            vec![4, 5, 9],
            vec![4, 9, 8],
            vec![5, 6, 10],
            vec![5, 10, 9],
            vec![6, 7, 11],
            vec![6, 11, 10],
            vec![5, 1, 3],
        ];
        let mut offsets = vec![0u32];
        for f in &list {
            offsets.push(offsets.last().unwrap() + f.len() as u32);
        }
        let faces: Vec<u32> = list.concat();
        let mesh = Mesh::new(p, offsets, faces).expect("a valid mesh");
        let t = Topology::new(&mesh);
        let all: Vec<u32> = (0..mesh.face_count() as u32).collect();
        let rows = local_dual_rows(&mesh, &all);
        for (f, row) in rows.iter().enumerate() {
            assert_eq!(row.as_slice(), t.dual_graph().row(f), "face {f}");
        }
    }
}
