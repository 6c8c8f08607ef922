//! Quality of a filtered mesh against a ground truth with the same vertices
//! and faces (docs/DESIGN.md §6): normal error, vertex-to-surface distances,
//! Hausdorff distance, volume change, tangential drift and flipped faces;
//! and what a filter did to its input ([`change`]): moved vertices, flipped
//! and collapsed faces, volume change, escape from the bounding box.
//!
//! Distances to a surface are exact point-to-triangle distances (polygons
//! are split into fans) found through a bounding-volume hierarchy, queried
//! in parallel.

pub use crate::closest::{closest_point_on_triangle, Closest, TriangleTree};
use crate::error::{Error, Result};
use crate::geometry::{
    area_vector, face_normals, mean_edge_length, normalize_or_zero, signed_volume,
};
use crate::mesh::Mesh;
use crate::topology::Topology;
use glam::DVec3;
use rayon::prelude::*;

/// The metrics of [`compare`]; JSON keys are the field names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// Mean angle between matching face normals, in degrees (unweighted;
    /// faces where either normal is 0 are skipped).
    pub mean_angle_deg: f64,
    /// `E_v` (Sun et al. 2007): `sqrt(Σ A_i d_i² / Σ A_i)`, `d_i` the distance
    /// from result vertex i to the truth surface, `A_i` the area of the
    /// result's faces around i.
    pub ev: f64,
    /// `ev` / the truth's mean edge length.
    pub ev_rel: f64,
    /// Plain mean of the `d_i`.
    pub mean_dist: f64,
    /// Symmetric vertex-to-surface Hausdorff distance.
    pub hausdorff: f64,
    /// `V(result)/V(truth) − 1` for closed meshes, `None` otherwise.
    pub volume_change: Option<f64>,
    /// RMS over vertices of the part of `x_i − t_i` tangent to the truth
    /// surface at the point closest to `x_i`.
    pub tangential_rms: f64,
    /// Faces of the result whose normal is more than 90° from the truth's.
    pub flipped_faces: usize,
    /// Faces of the result with a zero area vector.
    pub degenerate_faces: usize,
}

/// What a filter did to a mesh ([`change`]); the facts a one-line summary
/// and its warnings are made of.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Change {
    /// Vertices whose position changed.
    pub moved: usize,
    /// Largest vertex displacement, in mean edge lengths of the input.
    pub max_displacement: f64,
    /// Faces the filter flipped: the normal turned by more than 90° from
    /// the input's and also points away from the mean input normal of the
    /// face and its edge neighbours (a face that noise had flipped and the
    /// filter turned back is not counted).
    pub flipped_faces: usize,
    /// Faces left with (almost) no area: at most 10⁻¹⁰ of the input's
    /// mean face area, where they had more.
    pub collapsed_faces: usize,
    /// `V(after)/V(before) − 1` for closed meshes, `None` otherwise.
    pub volume_change: Option<f64>,
    /// How far the result leaves the input's bounding box, in diagonals of
    /// that box (0 when it stays inside).
    pub escape: f64,
}

/// Faces whose normal turned by more than 90° between `before` and `after`
/// (faces with a zero normal on either side are not counted).
///
/// Shapes: `before` and `after` have one normal per face.
pub fn flipped_faces(before: &[DVec3], after: &[DVec3]) -> usize {
    before
        .par_iter()
        .zip(after)
        .filter(|(a, b)| a.dot(**b) < 0.0)
        .count()
}

/// Folded faces: faces whose normal is more than 90° from the sum of their
/// edge neighbours' normals (a face turned over against the surface around
/// it, or a fold). Faces with a zero normal or no neighbour are not counted.
///
/// Shapes: `normals` has one entry per face of `topology`'s mesh.
pub fn folded_faces(topology: &Topology, normals: &[DVec3]) -> usize {
    if normals.len() != topology.face_count() {
        return 0;
    }
    // The dual graph is built (in parallel) on first use: build it here,
    // not inside the parallel loop, where a worker waiting for another
    // thread's build can be the one that build needs (a deadlock).
    let dual = topology.dual_graph();
    (0..normals.len())
        .into_par_iter()
        .filter(|&f| normals[f].dot(neighbour_normals(dual, normals, f)) < 0.0)
        .count()
}

/// Σ of the normals of face `f`'s neighbours in `dual`.
fn neighbour_normals(dual: &crate::graph::Csr, normals: &[DVec3], f: usize) -> DVec3 {
    dual.row(f).iter().map(|&g| normals[g as usize]).sum()
}

/// Faces flipped from `before` to `after` that also point away from the
/// mean `before` normal of the face and its edge neighbours.
fn created_flips(topology: &Topology, before: &[DVec3], after: &[DVec3]) -> usize {
    if before.len() != topology.face_count() || after.len() != before.len() {
        return 0;
    }
    // The turned faces first: usually there are none, and then the dual
    // graph (built on first use) is not needed at all.
    let turned: Vec<usize> = (0..before.len())
        .into_par_iter()
        .filter(|&f| before[f].dot(after[f]) < 0.0)
        .collect();
    if turned.is_empty() {
        return 0;
    }
    // Built before the parallel loop (see folded_faces).
    let dual = topology.dual_graph();
    turned
        .into_par_iter()
        .filter(|&f| {
            let local = before[f] + neighbour_normals(dual, before, f);
            local.dot(after[f]) < 0.0
        })
        .count()
}

/// What moving `mesh`'s vertices to `after` did ([`Change`]).
///
/// Shapes: `after` has one position per vertex of `mesh`; `topology` is
/// `mesh`'s.
pub fn change(mesh: &Mesh, topology: &Topology, after: &[DVec3]) -> Change {
    let before = mesh.positions();
    let (moved, max_move) = before
        .par_iter()
        .zip(after)
        .map(|(a, b)| (usize::from(a != b), (*a - *b).length()))
        .reduce(|| (0, 0.0), |x, y| (x.0 + y.0, x.1.max(y.1)));
    let edge = mean_edge_length(topology, before);
    // Per face, before and after, from one area vector each: the unit
    // normal and the area (as face_normals and face_areas compute them).
    let usable = after.len() == before.len() && crate::mesh::validate_positions(after).is_ok();
    let faces: Vec<(DVec3, DVec3, f64, f64)> = match usable {
        true => (0..mesh.face_count())
            .into_par_iter()
            .map(|f| {
                let (v0, v1) = (
                    area_vector(before, mesh.face(f)),
                    area_vector(after, mesh.face(f)),
                );
                (
                    normalize_or_zero(v0),
                    normalize_or_zero(v1),
                    v0.length(),
                    v1.length(),
                )
            })
            .collect(),
        false => Vec::new(),
    };
    let mean_area = faces.iter().map(|f| f.2).sum::<f64>() / faces.len().max(1) as f64;
    let floor = 1e-10 * mean_area;
    let collapsed_faces = faces
        .par_iter()
        .filter(|f| f.2 > floor && f.3 <= floor)
        .count();
    let volume_change = match usable {
        true if topology.is_closed() && mesh.face_count() > 0 => {
            let v0 = signed_volume(mesh, before);
            (v0 != 0.0).then(|| signed_volume(mesh, after) / v0 - 1.0)
        }
        _ => None,
    };
    let escape = match (mesh.bounding_box(), after.is_empty()) {
        (Some((lo, hi)), false) => {
            let diag = (hi - lo).length();
            let out = after
                .par_iter()
                .map(|p| (lo - *p).max(*p - hi).max(DVec3::ZERO).length())
                .reduce(|| 0.0, f64::max);
            if diag > 0.0 {
                out / diag
            } else {
                0.0
            }
        }
        _ => 0.0,
    };
    let (n0, n1): (Vec<DVec3>, Vec<DVec3>) = faces.par_iter().map(|f| (f.0, f.1)).unzip();
    Change {
        moved,
        max_displacement: if edge > 0.0 { max_move / edge } else { 0.0 },
        flipped_faces: created_flips(topology, &n0, &n1),
        collapsed_faces,
        volume_change,
        escape,
    }
}

/// Compares `result` with `truth` (same vertex count and faces).
///
/// # Errors
/// [`Error::SizeMismatch`] when the vertex or face counts differ.
pub fn compare(result: &Mesh, truth: &Mesh) -> Result<Comparison> {
    if result.vertex_count() != truth.vertex_count() {
        return Err(Error::SizeMismatch {
            what: "vertices of the result",
            found: result.vertex_count(),
            expected: truth.vertex_count(),
        });
    }
    if result.face_count() != truth.face_count() {
        return Err(Error::SizeMismatch {
            what: "faces of the result",
            found: result.face_count(),
            expected: truth.face_count(),
        });
    }
    let (nr, nt) = (face_normals(result), face_normals(truth));
    // In face order, without a vector of angles: the same sum as before.
    let (angle_sum, counted) = nr
        .iter()
        .zip(&nt)
        .filter(|(a, b)| a.length_squared() > 0.0 && b.length_squared() > 0.0)
        .fold((0.0, 0usize), |(s, c), (a, b)| {
            (s + angle_between(*a, *b).to_degrees(), c + 1)
        });
    // `+ 0.0`: an empty sum is −0.0, printed as "-0".
    let mean_angle_deg = angle_sum / counted.max(1) as f64 + 0.0;

    // The closest point to a vertex is usually on the faces around the
    // matching vertex of the other mesh: that candidate starts each query.
    // No Topology: the faces around each vertex and the edge summary are
    // all compare needs of one, at a fraction of its memory.
    // One tree at a time (each is freed before the next is built): the
    // truth surface from the result's vertices, then the other way.
    let vf = &vertex_face_lists(result);
    let nearest = |tree: &TriangleTree, mesh: &Mesh, faces: &[u32], p: DVec3| -> Closest {
        let hint = tree.closest_on_faces(mesh, faces, p);
        tree.closest(p, hint).unwrap_or(Closest {
            point: p,
            normal: DVec3::ZERO,
            distance_squared: 0.0,
        })
    };
    let used: Vec<u32> = (0..result.vertex_count() as u32)
        .filter(|&v| vf.degree(v as usize) > 0)
        .collect();
    let backward = {
        let result_tree = TriangleTree::new(result, &nr);
        used.par_iter()
            .map(|&v| {
                let v = v as usize;
                let t = truth.positions()[v];
                (t - nearest(&result_tree, result, vf.row(v), t).point).length()
            })
            .reduce(|| 0.0, f64::max)
    };
    let flipped = flipped_faces(&nr, &nt);
    let degenerate = nr.iter().filter(|n| **n == DVec3::ZERO).count();
    drop(nr);
    let truth_tree = TriangleTree::new(truth, &nt);
    let truth_vf = &vertex_face_lists(truth);
    let per_vertex: Vec<(f64, f64, f64)> = used
        .par_iter()
        .map(|&v| {
            let v = v as usize;
            let x = result.positions()[v];
            let c = nearest(&truth_tree, truth, truth_vf.row(v), x);
            let d = (x - c.point).length();
            // The areas of the faces around v (computed here: no array).
            let a: f64 = vf
                .row(v)
                .iter()
                .map(|&f| area_vector(result.positions(), result.face(f as usize)).length())
                .sum();
            let disp = x - truth.positions()[v];
            let tangential = disp - disp.dot(c.normal) * c.normal;
            (d, a, tangential.length_squared())
        })
        .collect();
    let n = per_vertex.len().max(1) as f64;
    // fold from +0.0: an empty f64 sum is −0.0, which would print as "-0".
    let area_sum: f64 = per_vertex.iter().fold(0.0, |s, p| s + p.1);
    let ev = if area_sum > 0.0 {
        (per_vertex.iter().map(|p| p.1 * p.0 * p.0).sum::<f64>() / area_sum).sqrt()
    } else {
        0.0
    };
    let mean_dist = per_vertex.iter().fold(0.0, |s, p| s + p.0) / n;
    let forward = per_vertex.iter().map(|p| p.0).fold(0.0, f64::max);
    let tangential_rms = (per_vertex.iter().fold(0.0, |s, p| s + p.2) / n).sqrt();
    let (mel, closed) = edge_summary(truth);
    let volume_change = (closed && truth.face_count() > 0).then(|| {
        let v0 = signed_volume(truth, truth.positions());
        if v0 != 0.0 {
            signed_volume(result, result.positions()) / v0 - 1.0
        } else {
            0.0
        }
    });
    Ok(Comparison {
        mean_angle_deg,
        ev,
        ev_rel: if mel > 0.0 { ev / mel } else { 0.0 },
        mean_dist,
        hausdorff: forward.max(backward),
        volume_change,
        tangential_rms,
        flipped_faces: flipped,
        degenerate_faces: degenerate,
    })
}

/// The faces around each vertex (a CSR row per vertex, faces ascending).
fn vertex_face_lists(mesh: &Mesh) -> crate::graph::Csr {
    let n = mesh.vertex_count();
    let mut offsets = vec![0usize; n + 1];
    for &v in mesh.face_indices() {
        offsets[v as usize + 1] += 1;
    }
    for v in 0..n {
        offsets[v + 1] += offsets[v];
    }
    let mut next = offsets.clone();
    let mut faces = vec![0u32; mesh.face_indices().len()];
    for (f, face) in mesh.faces().enumerate() {
        for &v in face {
            faces[next[v as usize]] = f as u32;
            next[v as usize] += 1;
        }
    }
    crate::graph::Csr::from_parts(offsets, faces)
}

/// The mean length of the mesh's edges (each counted once) and whether it
/// is closed (no edge with a single face), as the topology defines them.
fn edge_summary(mesh: &Mesh) -> (f64, bool) {
    let mut keys: Vec<u64> = mesh
        .faces()
        .flat_map(|f| (0..f.len()).map(move |k| (f[k], f[(k + 1) % f.len()])))
        .filter(|(a, b)| a != b)
        .map(|(a, b)| ((a.min(b) as u64) << 32) | a.max(b) as u64)
        .collect();
    keys.par_sort_unstable();
    let p = mesh.positions();
    let (mut sum, mut count, mut closed) = (0.0, 0usize, true);
    for run in keys.chunk_by(|x, y| x == y) {
        let (a, b) = ((run[0] >> 32) as usize, (run[0] & 0xffff_ffff) as usize);
        sum += (p[a] - p[b]).length();
        count += 1;
        closed &= run.len() != 1;
    }
    (if count > 0 { sum / count as f64 } else { 0.0 }, closed)
}

/// The angle between two non-zero vectors in radians, accurate near 0 and
/// π (atan2 of |a × b| and a · b, not acos of a rounded cosine).
pub fn angle_between(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// Mean and largest angle in degrees between matching non-zero vectors of
/// `a` and `b` (normals before and after a filter); pairs with a zero
/// vector are left out, and (0, 0) is returned when none is left.
///
/// Shapes: `a` and `b` have the same length (extra entries of the longer
/// are ignored).
pub fn angular_change(a: &[DVec3], b: &[DVec3]) -> (f64, f64) {
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0usize);
    for (p, q) in a.iter().zip(b) {
        if p.length_squared() > 0.0 && q.length_squared() > 0.0 {
            let angle = p.dot(*q).clamp(-1.0, 1.0).acos().to_degrees();
            sum += angle;
            max = max.max(angle);
            n += 1;
        }
    }
    (if n > 0 { sum / n as f64 } else { 0.0 }, max)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
