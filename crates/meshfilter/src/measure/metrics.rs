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

use crate::error::{Error, Result};
pub use crate::measure::closest::{closest_point_on_triangle, Closest, TriangleTree};
use crate::mesh::geometry::{
    area_vector, face_normal, mean_edge_length, normalize_or_zero, signed_volume, EdgeSum,
};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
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
    /// A closed mesh whose result lies in a plane where the input did not:
    /// its [`thickness`] fell below [`FLAT_FRACTION`] of the input's.
    pub flattened: bool,
}

impl Change {
    /// How the result collapsed, one phrase per sign, none when it did not
    /// (`faces`: the mesh's face count): most faces left without area,
    /// the volume down by more than half, the shape flattened to a plane,
    /// a figure that is not a number.
    pub fn collapse_signs(&self, faces: usize) -> Vec<String> {
        let mut signs = Vec::new();
        if self.collapsed_faces * 2 > faces.max(1) {
            signs.push(format!(
                "{} of {faces} faces have (almost) no area left",
                self.collapsed_faces
            ));
        }
        match self.volume_change {
            Some(v) if !v.is_finite() => signs.push("its volume change is not a number".into()),
            Some(v) if v < -0.5 => signs.push(format!("its volume fell by {:.1} %", -100.0 * v)),
            _ => {}
        }
        if self.flattened {
            signs.push("it was flattened to a plane".into());
        }
        if !self.max_displacement.is_finite() || !self.escape.is_finite() {
            signs.push("its displacements are not numbers".into());
        }
        signs
    }
}

/// [`Change::flattened`]: the result's thickness below this fraction of
/// the input's.
pub const FLAT_FRACTION: f64 = 1e-3;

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
fn neighbour_normals(dual: &crate::mesh::graph::Csr, normals: &[DVec3], f: usize) -> DVec3 {
    dual.row(f).iter().map(|&g| normals[g as usize]).sum()
}

/// Per-face facts of [`change`], summed over the faces in the fixed order
/// of [`crate::mesh::reduce`].
#[derive(Debug, Default, Clone, Copy)]
struct FaceSums {
    /// Σ of the input's face areas.
    area: f64,
    /// Σ of six times the cone volumes before and after (see
    /// [`crate::mesh::geometry::signed_volume`]).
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
    use crate::mesh::geometry::{centroid, six_volume_term};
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
    let chunk = crate::mesh::reduce::CHUNK;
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
            true => crate::mesh::orientation::created_flips_among(
                mesh, topology, before, after, &turned,
            )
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
    // Only a closed surface collapses into a plane: an open one may be
    // smoothed flat (a noisy sheet), and a flat input is never flattened.
    let flattened = usable && topology.is_closed() && {
        let thick_before = thickness(before);
        thick_before > FLAT_FRACTION && thickness(after) < FLAT_FRACTION * thick_before
    };
    Change {
        moved,
        max_displacement: if edge > 0.0 { max_move / edge } else { 0.0 },
        flipped_faces,
        collapsed_faces,
        volume_change,
        escape,
        flattened,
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
    let tally = crate::mesh::reduce::sum_by(result.face_count(), |f| {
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
fn vertex_face_lists(mesh: &Mesh) -> crate::mesh::graph::Csr {
    let corners = crate::mesh::graph::Csr::group_indices(mesh.vertex_count(), mesh.face_indices());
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
fn edge_summary(mesh: &Mesh, faces: &crate::mesh::graph::Csr) -> (f64, bool) {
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
    let s = crate::mesh::reduce::fixed_order_sum(mesh.vertex_count(), |range| {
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

mod thickness;
pub use thickness::thickness;

#[cfg(test)]
mod tests;
