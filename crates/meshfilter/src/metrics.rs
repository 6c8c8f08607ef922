//! Quality of a filtered mesh against a ground truth with the same vertices
//! and faces (docs/DESIGN.md §6): normal error, vertex-to-surface distances,
//! Hausdorff distance, volume change, tangential drift and flipped faces;
//! and what a filter did to its input ([`change`]): moved vertices, flipped
//! and collapsed faces, volume change, escape from the bounding box.
//!
//! Distances to a surface are exact point-to-triangle distances (polygons
//! are split into fans) found through a bounding-volume hierarchy, queried
//! in parallel, each query starting from the faces around the matching
//! vertex. The truth-to-result direction only feeds the Hausdorff
//! distance, a maximum: there the distance to the matching vertex bounds
//! every distance from above, and exact queries run only where that bound
//! exceeds the largest distance found.

pub use crate::closest::{closest_point_on_triangle, Closest, TriangleTree};
use crate::error::{Error, Result};
use crate::geometry::{
    area_vector, face_normal, mean_edge_length, normalize_or_zero, signed_volume, EdgeSum,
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

/// Per-face facts of [`change`], summed over the faces in the fixed order
/// of [`crate::reduce`].
#[derive(Debug, Default, Clone, Copy)]
struct FaceSums {
    /// Σ of the input's face areas.
    area: f64,
    /// Σ of six times the cone volumes before and after (see
    /// [`crate::geometry::signed_volume`]).
    volume: [f64; 2],
}

impl std::ops::Add for FaceSums {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            area: self.area + o.area,
            volume: [self.volume[0] + o.volume[0], self.volume[1] + o.volume[1]],
        }
    }
}

/// One pass over the faces for [`change`]: every area vector is computed
/// once, before and after, and nothing per face is kept but the faces whose
/// normal turned by more than 90° and the collapse candidates (usually
/// none of either). At 10⁶ faces a pass per quantity, with arrays of
/// per-face normals and areas, took longer than the filter's steps.
///
/// A face collapsed when its area after is at most 10⁻¹⁰ of the mean
/// area before, a floor known only after the pass; but the area vector of
/// a face of k corners inside a box of diagonal `diagonal` is a sum of k − 2
/// triangles of area at most `diagonal²`/2, so neither it nor the mean
/// exceeds (k − 2) `diagonal²`/2, and the faces with an area after below
/// 10⁻¹⁰ of that bound (k the largest face degree) are all the candidates:
/// their `(area before, area after)` are kept.
fn face_pass(
    mesh: &Mesh,
    before: &[DVec3],
    after: &[DVec3],
    diagonal: f64,
) -> (FaceSums, Vec<u32>, Vec<[f64; 2]>) {
    use crate::geometry::{centroid, six_volume_term};
    let centres = [centroid(before), centroid(after)];
    let triangles = mesh.is_triangle_mesh().then(|| mesh.face_indices());
    let largest_degree = match triangles {
        Some(_) => 3,
        None => mesh
            .face_offsets()
            .par_windows(2)
            .map(|w| w[1] - w[0])
            .max()
            .unwrap_or(3),
    };
    let largest_area = 0.5 * f64::from(largest_degree.max(3) - 2) * diagonal * diagonal;
    let candidate = COLLAPSE_FRACTION * largest_area;
    let faces = mesh.face_count();
    let chunk = crate::reduce::CHUNK;
    let partials: Vec<(FaceSums, Vec<u32>, Vec<[f64; 2]>)> = (0..faces.div_ceil(chunk))
        .into_par_iter()
        .map(|c| {
            let mut sums = FaceSums::default();
            let (mut turned, mut small) = (Vec::new(), Vec::new());
            let mut add = |f: usize, a0: DVec3, a1: DVec3, v: [f64; 2]| {
                let areas = [a0.length(), a1.length()];
                sums.area += areas[0];
                sums.volume[0] += v[0];
                sums.volume[1] += v[1];
                if areas[1] <= candidate {
                    small.push(areas);
                }
                if normalize_or_zero(a0).dot(normalize_or_zero(a1)) < 0.0 {
                    turned.push(f as u32);
                }
            };
            let range = c * chunk..((c + 1) * chunk).min(faces);
            match triangles {
                // The same arithmetic as area_vector and six_volume_term
                // on a triangle, with the corners read once.
                Some(corners) => {
                    for f in range {
                        let t = &corners[3 * f..3 * f + 3];
                        let side = |p: &[DVec3], centre: DVec3| {
                            let [x, y, z] = [t[0], t[1], t[2]].map(|v| p[v as usize]);
                            let area = 0.5 * (y - x).cross(z - x);
                            (area, (x - centre).dot((y - centre).cross(z - centre)))
                        };
                        let ((a0, v0), (a1, v1)) =
                            (side(before, centres[0]), side(after, centres[1]));
                        add(f, a0, a1, [v0, v1]);
                    }
                }
                None => {
                    for f in range {
                        let face = mesh.face(f);
                        let (a0, a1) = (area_vector(before, face), area_vector(after, face));
                        let v = [
                            six_volume_term(before, face, centres[0]),
                            six_volume_term(after, face, centres[1]),
                        ];
                        add(f, a0, a1, v);
                    }
                }
            }
            (sums, turned, small)
        })
        .collect();
    let mut total = FaceSums::default();
    let (mut turned, mut small) = (Vec::new(), Vec::new());
    for (sums, t, s) in partials {
        total = total + sums;
        turned.extend(t);
        small.extend(s);
    }
    (total, turned, small)
}

/// A face has collapsed when its area is at most this fraction of the
/// input's mean face area (and was above it before).
const COLLAPSE_FRACTION: f64 = 1e-10;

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
    let usable = after.len() == before.len() && crate::mesh::validate_positions(after).is_ok();
    let faces = mesh.face_count();
    let (mut collapsed_faces, mut flipped_faces, mut volume_change) = (0, 0, None);
    let bounds = mesh.bounding_box();
    if let (true, true, Some((lo, hi))) = (usable, faces > 0, bounds) {
        let (sums, turned, small) = face_pass(mesh, before, after, (hi - lo).length());
        let floor = COLLAPSE_FRACTION * sums.area / faces as f64;
        collapsed_faces = small
            .iter()
            .filter(|a| a[0] > floor && a[1] <= floor)
            .count();
        flipped_faces = match topology.face_count() == faces {
            true => crate::orientation::created_flips_among(mesh, topology, before, after, &turned)
                .len(),
            false => 0,
        };
        let [v0, v1] = sums.volume;
        if topology.is_closed() && v0 != 0.0 {
            volume_change = Some(v1 / v0 - 1.0);
        }
    }
    let escape = match (bounds, after.is_empty()) {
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
    Change {
        moved,
        max_displacement: if edge > 0.0 { max_move / edge } else { 0.0 },
        flipped_faces,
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
    // The normals' comparison in one pass over the faces, each normal
    // computed where it is used (no per-face arrays: on a 10⁶-vertex mesh
    // they were 48 MB each, in fresh pages). Angles are summed in fixed
    // chunks (the same on any number of threads; unusable faces add +0.0).
    let tally = crate::reduce::sum_by(result.face_count(), |f| {
        let nr = face_normal(result.positions(), result.face(f));
        let nt = face_normal(truth.positions(), truth.face(f));
        let usable = nr.length_squared() > 0.0 && nt.length_squared() > 0.0;
        NormalTally {
            angle_sum: match usable {
                true => angle_between(nr, nt).to_degrees(),
                false => 0.0,
            },
            counted: usable as usize,
            flipped: (nr.dot(nt) < 0.0) as usize,
            degenerate: (nr == DVec3::ZERO) as usize,
        }
    });
    // `+ 0.0`: an empty sum is −0.0, printed as "-0".
    let mean_angle_deg = tally.angle_sum / tally.counted.max(1) as f64 + 0.0;
    let (flipped, degenerate) = (tally.flipped, tally.degenerate);

    // The closest point to a vertex is usually on the faces around the
    // matching vertex of the other mesh: that candidate starts each query.
    // No Topology: the faces around each vertex and the edge summary are
    // all compare needs of one, at a fraction of its memory.
    let vf = &vertex_face_lists(result);
    let same_faces = truth.face_indices() == result.face_indices()
        && truth.face_offsets() == result.face_offsets();
    let truth_own;
    let truth_vf = if same_faces {
        vf
    } else {
        truth_own = vertex_face_lists(truth);
        &truth_own
    };
    let used: Vec<u32> = (0..result.vertex_count() as u32)
        .filter(|&v| vf.degree(v as usize) > 0)
        .collect();
    // One tree at a time: the truth surface from the result's vertices,
    // then the same tree refitted to the result (with the same faces; else
    // a tree of its own) the other way.
    let truth_tree = TriangleTree::new(truth);
    let per_vertex: Vec<(f64, f64, f64)> = used
        .par_iter()
        .map(|&v| {
            let v = v as usize;
            let x = result.positions()[v];
            let around = truth_vf.row(v);
            let hint = truth_tree.closest_on_faces(truth, around, x);
            let c = truth_tree
                .closest_beyond(x, hint, around)
                .unwrap_or(Closest {
                    point: x,
                    normal: DVec3::ZERO,
                    distance_squared: 0.0,
                });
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
    let result_tree = match same_faces {
        true => truth_tree.refit(result.positions()),
        false => {
            drop(truth_tree);
            TriangleTree::new(result)
        }
    };
    // Only the largest truth-to-result distance is needed (Hausdorff), and
    // the distance to the matching vertex (a corner of the result's faces,
    // so on its surface) bounds each one from above: exact queries run
    // only where that bound exceeds the largest distance found.
    let backward = {
        let distance = |v: u32, hint: Option<Closest>| -> f64 {
            let t = truth.positions()[v as usize];
            let c = result_tree.closest(t, hint).unwrap_or(Closest {
                point: t,
                normal: DVec3::ZERO,
                distance_squared: 0.0,
            });
            (t - c.point).length()
        };
        let hint = |v: u32| {
            result_tree.closest_on_faces(result, vf.row(v as usize), truth.positions()[v as usize])
        };
        largest_below_bounds(
            &used,
            |v| (truth.positions()[v as usize] - result.positions()[v as usize]).length(),
            |v| distance(v, hint(v)),
        )
    };
    drop(result_tree);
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
    let (mel, closed) = edge_summary(truth, truth_vf);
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

/// What [`compare`] counts of the face normals, summed over faces.
#[derive(Debug, Default, Clone, Copy)]
struct NormalTally {
    angle_sum: f64,
    counted: usize,
    flipped: usize,
    degenerate: usize,
}

impl std::ops::Add for NormalTally {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            angle_sum: self.angle_sum + o.angle_sum,
            counted: self.counted + o.counted,
            flipped: self.flipped + o.flipped,
            degenerate: self.degenerate + o.degenerate,
        }
    }
}

/// The largest `exact(i)` over `items`, where `upper(i) ≥ exact(i)` is a
/// cheap bound: the item with the largest bound is queried first, then
/// only the items whose bound is above the largest distance found yet, in
/// decreasing order of bound, until no bound is left above it. Equal to
/// the largest `exact` over all items (0 for none), up to the rounding of
/// the bounds.
fn largest_below_bounds(
    items: &[u32],
    upper: impl Fn(u32) -> f64 + Sync,
    exact: impl Fn(u32) -> f64 + Sync,
) -> f64 {
    let bounds: Vec<(f64, u32)> = items.par_iter().map(|&i| (upper(i), i)).collect();
    let Some(&(_, top)) = bounds.iter().max_by(|a, b| a.0.total_cmp(&b.0)) else {
        return 0.0;
    };
    let mut best = exact(top);
    let mut open: Vec<(f64, u32)> = bounds.into_par_iter().filter(|b| b.0 > best).collect();
    open.par_sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    for block in open.chunks(256) {
        if block[0].0 <= best {
            break;
        }
        let found = block
            .par_iter()
            .filter(|b| b.0 > best)
            .map(|b| exact(b.1))
            .reduce(|| 0.0, f64::max);
        best = best.max(found);
    }
    best
}

/// The faces around each vertex (a CSR row per vertex, faces ascending; a
/// face appears once per corner at the vertex), built in parallel.
fn vertex_face_lists(mesh: &Mesh) -> crate::graph::Csr {
    let corners = crate::graph::Csr::group_indices(mesh.vertex_count(), mesh.face_indices());
    let faces = if mesh.is_triangle_mesh() {
        corners.targets().par_iter().map(|&c| c / 3).collect()
    } else {
        let corner_face: Vec<u32> = (0..mesh.face_count() as u32)
            .into_par_iter()
            .flat_map_iter(|f| std::iter::repeat_n(f, mesh.face(f as usize).len()))
            .collect();
        corners
            .targets()
            .par_iter()
            .map(|&c| corner_face[c as usize])
            .collect()
    };
    corners.with_targets(faces)
}

/// The mean length of the mesh's edges (each counted once) and whether it
/// is closed (no edge with a single face), as the topology defines them.
/// Each edge is found at its lower vertex, among the faces around it
/// (`faces`, from [`vertex_face_lists`]): no global sort.
fn edge_summary(mesh: &Mesh, faces: &crate::graph::Csr) -> (f64, bool) {
    let p = mesh.positions();
    // Per vertex a: its edges {a, b} with b > a, each with its number of
    // occurrences in the faces' cycles (1: a boundary edge); `ends` is one
    // buffer per chunk of vertices.
    let at_vertex = |a: usize, ends: &mut Vec<u32>, s: &mut EdgeSum| {
        ends.clear();
        let row = faces.row(a);
        for (k, &f) in row.iter().enumerate() {
            if k > 0 && row[k - 1] == f {
                continue; // the same face again (a repeated corner)
            }
            let face = mesh.face(f as usize);
            for i in 0..face.len() {
                let (x, y) = (face[i], face[(i + 1) % face.len()]);
                if x != y && x.min(y) as usize == a {
                    ends.push(x.max(y));
                }
            }
        }
        ends.sort_unstable();
        for run in ends.chunk_by(|x, y| x == y) {
            s.length += (p[a] - p[run[0] as usize]).length();
            s.count += 1;
            s.open |= run.len() == 1;
        }
    };
    let s = crate::reduce::fixed_order_sum(mesh.vertex_count(), |range| {
        let (mut ends, mut s) = (Vec::new(), EdgeSum::default());
        range.for_each(|a| at_vertex(a, &mut ends, &mut s));
        s
    });
    let mean = if s.count > 0 {
        s.length / s.count as f64
    } else {
        0.0
    };
    (mean, !s.open)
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
    use crate::geometry::face_normals;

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
                (n0[f] + dual.row(f).iter().map(|&g| n0[g as usize]).sum::<DVec3>()).dot(n1[f])
                    < 0.0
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
}
