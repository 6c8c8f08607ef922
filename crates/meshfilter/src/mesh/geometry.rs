//! Geometric quantities computed from positions: normals, areas, centroids,
//! edge lengths and cotangent weights (docs/DESIGN.md §1, paper eq. 21).
//!
//! No NaN ever leaves this module: a degenerate face (zero area vector) has
//! normal exactly 0 (paper eq. 21), a vertex whose face normals cancel has
//! normal 0, and a cotangent of a zero-area angle contributes 0.

use crate::mesh::reduce::sum_by;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;
use rayon::prelude::*;

/// Area vector of a polygon by Newell's formula: half the sum of cross
/// products of consecutive corners, taken relative to the first corner for
/// accuracy far from the origin. Its length is the polygon's area (exact
/// for planar polygons), its direction the normal.
///
/// Shapes: `positions` per vertex; `face` is one face's vertex cycle (indices into `positions`).
#[inline]
pub fn area_vector(positions: &[DVec3], face: &[u32]) -> DVec3 {
    let o = positions[face[0] as usize];
    let mut sum = DVec3::ZERO;
    let mut prev = positions[face[1] as usize] - o;
    for &v in &face[2..] {
        let cur = positions[v as usize] - o;
        sum += prev.cross(cur);
        prev = cur;
    }
    0.5 * sum
}

/// Normalises `v`, returning exactly 0 for a zero (or non-finite) vector.
#[inline]
pub fn normalize_or_zero(v: DVec3) -> DVec3 {
    let len = v.length();
    if len > 0.0 && len.is_finite() {
        let n = v / len;
        if n.is_finite() {
            return n;
        }
    }
    // Fall back on rescaling for vectors whose squared length under- or
    // overflows.
    let m = v.abs().max_element();
    if m > 0.0 && m.is_finite() {
        let w = v / m;
        return w / w.length();
    }
    DVec3::ZERO
}

/// Unit normal of one face (0 when degenerate).
///
/// Shapes: `positions` per vertex; `face` is one face's vertex cycle (indices into `positions`).
#[inline]
pub fn face_normal(positions: &[DVec3], face: &[u32]) -> DVec3 {
    normalize_or_zero(area_vector(positions, face))
}

/// Unit face normals (Newell), one per face; degenerate faces get 0.
pub fn face_normals(mesh: &Mesh) -> Vec<DVec3> {
    face_normals_of(mesh, mesh.positions())
}

/// Face normals of `mesh`'s faces with other `positions` (same vertex count).
///
/// Shapes: `positions` has one entry per vertex of `mesh`; the result one per face.
pub fn face_normals_of(mesh: &Mesh, positions: &[DVec3]) -> Vec<DVec3> {
    (0..mesh.face_count())
        .into_par_iter()
        .map(|f| face_normal(positions, mesh.face(f)))
        .collect()
}

/// [`face_normals`] written into `out` (resized to the face count), so
/// that a loop over rounds reuses one buffer.
pub fn face_normals_into(mesh: &Mesh, out: &mut Vec<DVec3>) {
    let positions = mesh.positions();
    fill_per_face(mesh, out, |f| face_normal(positions, mesh.face(f)));
}

/// [`face_areas`] written into `out` (resized to the face count).
pub fn face_areas_into(mesh: &Mesh, out: &mut Vec<f64>) {
    let positions = mesh.positions();
    fill_per_face(mesh, out, |f| area_vector(positions, mesh.face(f)).length());
}

/// [`face_centroids`] written into `out` (resized to the face count).
pub fn face_centroids_into(mesh: &Mesh, out: &mut Vec<DVec3>) {
    let positions = mesh.positions();
    fill_per_face(mesh, out, |f| face_centroid(positions, mesh.face(f)));
}

/// The mean of a face's corners.
///
/// Shapes: `positions` per vertex; `face` is one face's vertex cycle.
#[inline]
pub fn face_centroid(positions: &[DVec3], face: &[u32]) -> DVec3 {
    face.iter().map(|&v| positions[v as usize]).sum::<DVec3>() / face.len() as f64
}

/// `out[f] = value(f)` for every face, in parallel, `out` resized first.
fn fill_per_face<T: Copy + Default + Send + Sync>(
    mesh: &Mesh,
    out: &mut Vec<T>,
    value: impl Fn(usize) -> T + Sync,
) {
    out.resize(mesh.face_count(), T::default());
    out.par_iter_mut()
        .enumerate()
        .with_min_len(2048)
        .for_each(|(f, o)| *o = value(f));
}

/// Face areas (length of Newell's area vector).
pub fn face_areas(mesh: &Mesh) -> Vec<f64> {
    face_areas_of(mesh, mesh.positions())
}

/// Face areas with other `positions`.
///
/// Shapes: `positions` has one entry per vertex of `mesh`; the result one per face.
pub fn face_areas_of(mesh: &Mesh, positions: &[DVec3]) -> Vec<f64> {
    (0..mesh.face_count())
        .into_par_iter()
        .map(|f| area_vector(positions, mesh.face(f)).length())
        .collect()
}

/// Face centroids (mean of the corners).
pub fn face_centroids(mesh: &Mesh) -> Vec<DVec3> {
    face_centroids_of(mesh, mesh.positions())
}

/// Face centroids with other `positions`.
///
/// Shapes: `positions` has one entry per vertex of `mesh`; the result one per face.
pub fn face_centroids_of(mesh: &Mesh, positions: &[DVec3]) -> Vec<DVec3> {
    (0..mesh.face_count())
        .into_par_iter()
        .map(|f| face_centroid(positions, mesh.face(f)))
        .collect()
}

/// True when a face's area vector is exactly zero (paper eq. 21).
pub fn degenerate_faces(mesh: &Mesh) -> Vec<bool> {
    face_normals(mesh)
        .iter()
        .map(|n| *n == DVec3::ZERO)
        .collect()
}

/// Vertex normals: the normalised sum of the incident unit face normals, 0
/// when that sum is 0 or the vertex has no face.
///
/// Shapes: `face_normals` has one entry per face; the result one per vertex.
pub fn vertex_normals(topology: &Topology, face_normals: &[DVec3]) -> Vec<DVec3> {
    let vf = topology.vertex_faces();
    (0..topology.vertex_count())
        .into_par_iter()
        .map(|v| {
            normalize_or_zero(
                vf.row(v)
                    .iter()
                    .map(|&f| face_normals[f as usize])
                    .sum::<DVec3>(),
            )
        })
        .collect()
}

/// Length of every edge of `topology`.
///
/// Shapes: `positions` has one entry per vertex; the result one per edge of `topology`.
pub fn edge_lengths(topology: &Topology, positions: &[DVec3]) -> Vec<f64> {
    topology
        .edges()
        .par_iter()
        .map(|&[a, b]| (positions[b as usize] - positions[a as usize]).length())
        .collect()
}

/// Mean edge length (0 when there are no edges).
///
/// Shapes: `positions` has one entry per vertex.
pub fn mean_edge_length(topology: &Topology, positions: &[DVec3]) -> f64 {
    // Over the vertex stars (always built), each edge once from its lower
    // vertex, in edge-id order: the same terms as over `edges()` without
    // building the edge list, which a filter often never needs; summed in
    // the fixed-order chunks of `crate::mesh::reduce` (in parallel, the same on
    // any thread count; bit for bit the plain sum below 4096 vertices).
    let stars = topology.stars();
    let vertices = topology.vertex_count().min(positions.len());
    let EdgeSum { length, count, .. } = crate::mesh::reduce::fixed_order_sum(vertices, |range| {
        let mut s = EdgeSum::default();
        for v in range {
            let p = positions[v];
            for &u in stars.row(v).iter().filter(|&&u| u as usize > v) {
                s.length += (positions[u as usize] - p).length();
                s.count += 1;
            }
        }
        s
    });
    if count == 0 {
        return 0.0;
    }
    length / count as f64
}

/// Partial edge sums for [`crate::mesh::reduce::fixed_order_sum`]: total length,
/// number of edges, whether any is a boundary edge (used by
/// [`mean_edge_length`] and `metrics::compare`'s edge summary).
#[derive(Default)]
pub(crate) struct EdgeSum {
    pub length: f64,
    pub count: usize,
    pub open: bool,
}

impl std::ops::Add for EdgeSum {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        EdgeSum {
            length: self.length + o.length,
            count: self.count + o.count,
            open: self.open | o.open,
        }
    }
}

/// Signed volume enclosed by the faces, `Σ_f (1/6) Σ_fan p_0 · (p_k × p_{k+1})`
/// (positive for a closed mesh with outward orientation; meaningful only for
/// closed, consistently oriented meshes). Taken relative to the centroid of
/// the positions for accuracy.
///
/// Shapes: `positions` has one entry per vertex of `mesh`.
pub fn signed_volume(mesh: &Mesh, positions: &[DVec3]) -> f64 {
    let c = centroid(positions);
    sum_by(mesh.face_count(), |f| {
        six_volume_term(positions, mesh.face(f), c)
    }) / 6.0
}

/// The mean of `positions` (0 for none), summed in order: the centre
/// [`signed_volume`] takes its terms about.
pub(crate) fn centroid(positions: &[DVec3]) -> DVec3 {
    let n = positions.len().max(1) as f64;
    positions.iter().sum::<DVec3>() / n
}

/// Six times the signed volume of the cone from `c` over `face` (its fan
/// of triangles): one term of [`signed_volume`].
#[inline]
pub(crate) fn six_volume_term(positions: &[DVec3], face: &[u32], c: DVec3) -> f64 {
    let p0 = positions[face[0] as usize] - c;
    (1..face.len() - 1)
        .map(|k| {
            let a = positions[face[k] as usize] - c;
            let b = positions[face[k + 1] as usize] - c;
            p0.dot(a.cross(b))
        })
        .sum::<f64>()
}

/// Total length of the boundary edges.
///
/// Shapes: `positions` has one entry per vertex.
pub fn boundary_length(topology: &Topology, positions: &[DVec3]) -> f64 {
    let ef = topology.edge_faces();
    topology
        .edges()
        .iter()
        .enumerate()
        .filter(|(e, _)| ef.degree(*e) == 1)
        .map(|(_, &[a, b])| (positions[a as usize] - positions[b as usize]).length())
        .sum()
}

/// Cotangent of the angle at `apex` between the rays to `a` and `b`; 0 when
/// the angle is degenerate (zero-length side or collinear points).
#[inline]
pub fn cotangent(apex: DVec3, a: DVec3, b: DVec3) -> f64 {
    let u = a - apex;
    let v = b - apex;
    let sin_scaled = u.cross(v).length();
    let cos_scaled = u.dot(v);
    let cot = cos_scaled / sin_scaled;
    if sin_scaled > 0.0 && cot.is_finite() {
        cot
    } else {
        0.0
    }
}

/// Cotangent edge weights `cot α_ij + cot β_ij` (Desbrun et al.), summed
/// over the edge's faces: for a triangle the angle is at the opposite corner;
/// for a polygon it is taken at the face centroid (the polygon split into a
/// fan around its centroid). May be negative on obtuse triangles; a
/// degenerate angle contributes 0.
///
/// Shapes: `positions` has one entry per vertex of `mesh`; the result one per edge of `topology`.
pub fn cotangent_weights(mesh: &Mesh, topology: &Topology, positions: &[DVec3]) -> Vec<f64> {
    let mut w = vec![0.0; topology.edges().len()];
    let corner_edges = topology.corner_edges();
    for f in 0..mesh.face_count() {
        let face = mesh.face(f);
        let base = mesh.face_offsets()[f] as usize;
        let n = face.len();
        let centroid = if n == 3 {
            DVec3::ZERO
        } else {
            face.iter().map(|&v| positions[v as usize]).sum::<DVec3>() / n as f64
        };
        for k in 0..n {
            let a = positions[face[k] as usize];
            let b = positions[face[(k + 1) % n] as usize];
            let apex = if n == 3 {
                positions[face[(k + 2) % 3] as usize]
            } else {
                centroid
            };
            w[corner_edges[base + k] as usize] += cotangent(apex, a, b);
        }
    }
    w
}

/// Volume under a terrain (a height field, y up) down to the plane
/// `y = y₀`, the lowest boundary vertex: Σ_f (area of f projected on the xz
/// plane) × (mean height of f above y₀), the divergence theorem with the
/// field (0, y − y₀, 0). Polygons are fanned from their first corner. The
/// volume change of an open patch with a fixed boundary (the demo's
/// shrinkage measure); 0 for a mesh without boundary vertices.
pub fn volume_under_terrain(mesh: &Mesh, topology: &Topology) -> f64 {
    let p = mesh.positions();
    let y0 = p
        .iter()
        .zip(topology.boundary_vertices())
        .filter(|(_, &b)| b)
        .map(|(q, _)| q.y)
        .fold(f64::INFINITY, f64::min);
    if !y0.is_finite() {
        return 0.0;
    }
    mesh.faces()
        .map(|f| {
            (1..f.len() - 1)
                .map(|k| {
                    let (a, b, c) = (p[f[0] as usize], p[f[k] as usize], p[f[k + 1] as usize]);
                    let projected = (b - a).cross(c - a).y / 2.0;
                    projected * ((a.y + b.y + c.y) / 3.0 - y0)
                })
                .sum::<f64>()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_into_versions_refill_a_used_buffer_of_another_size() {
        let (small, big) = (crate::shapes::cube(), crate::shapes::torus(13, 7));
        for (first, second) in [(&small, &big), (&big, &small)] {
            let (mut n, mut c, mut a) = (Vec::new(), Vec::new(), Vec::new());
            face_normals_into(first, &mut n);
            face_centroids_into(first, &mut c);
            face_areas_into(first, &mut a);
            face_normals_into(second, &mut n);
            face_centroids_into(second, &mut c);
            face_areas_into(second, &mut a);
            assert_eq!(n, face_normals(second));
            assert_eq!(c, face_centroids(second));
            assert_eq!(a, face_areas(second));
        }
    }

    #[test]
    fn mean_edge_length_is_the_mean_over_the_edge_list_bit_for_bit() {
        for mesh in [
            crate::shapes::torus(13, 7),
            crate::shapes::bumpy_patch(9),
            crate::shapes::cube(),
        ] {
            let t = Topology::new(&mesh);
            let lengths = edge_lengths(&t, mesh.positions());
            let expected = lengths.iter().sum::<f64>() / lengths.len() as f64;
            assert_eq!(
                mean_edge_length(&t, mesh.positions()).to_bits(),
                expected.to_bits()
            );
        }
    }

    #[test]
    fn volume_under_a_pyramid_terrain_is_a_third_of_base_times_height() {
        // Unit square base at y = 0 (the boundary), apex at height 1 above
        // its centre: V = 1/3 · 1 · 1. Faces wound so that normals point up.
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(0.5, 1.0, 0.5),
        ];
        let faces = [[0u32, 4, 1], [1, 4, 2], [2, 4, 3], [3, 4, 0]];
        let mesh = Mesh::from_faces(p, &faces).unwrap();
        let topology = Topology::new(&mesh);
        let v = volume_under_terrain(&mesh, &topology);
        assert!((v.abs() - 1.0 / 3.0).abs() < 1e-15, "{v}");
        // Translated along y, the volume above the lowest boundary vertex
        // is the same.
        let moved: Vec<DVec3> = mesh
            .positions()
            .iter()
            .map(|q| *q + DVec3::Y * 5.0)
            .collect();
        let mesh2 = Mesh::from_faces(moved, &faces).unwrap();
        assert!((volume_under_terrain(&mesh2, &topology) - v).abs() < 1e-14);
    }

    #[test]
    fn newell_normal_of_planar_quad_and_degenerate_face() {
        let p = vec![
            DVec3::ZERO,
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(2.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(4.0, 0.0, 0.0),
        ];
        let m = Mesh::from_faces(p, &[vec![0u32, 1, 2, 3], vec![0, 1, 4]]).unwrap();
        let n = face_normals(&m);
        assert_eq!(n[0], DVec3::Z);
        assert_eq!(n[1], DVec3::ZERO);
        let a = face_areas(&m);
        assert!((a[0] - 2.0).abs() < 1e-15);
        assert_eq!(a[1], 0.0);
        assert_eq!(degenerate_faces(&m), vec![false, true]);
    }

    #[test]
    fn tiny_and_huge_faces_have_unit_normals() {
        for s in [crate::mesh::MIN_EXTENT, 1.0, crate::mesh::MAX_COORDINATE] {
            let p = vec![DVec3::ZERO, DVec3::X * s, DVec3::Y * s];
            let m = Mesh::from_faces(p, &[[0u32, 1, 2]]).unwrap();
            let n = face_normals(&m)[0];
            assert!((n - DVec3::Z).length() < 1e-15, "scale {s}: {n}");
        }
        // Faces far smaller than a mesh accepts (a sliver inside a normal
        // mesh) still get unit normals, by the rescaling fallback.
        for s in [1e-160, 1e-100] {
            let p = [DVec3::ZERO, DVec3::X * s, DVec3::Y * s];
            let n = face_normal(&p, &[0, 1, 2]);
            assert!((n - DVec3::Z).length() < 1e-15, "scale {s}: {n}");
        }
        // Beyond what a mesh accepts, the rescaling fallback still works on
        // raw positions whose area vector's squared length overflows.
        let p = [DVec3::ZERO, DVec3::X * 1e150, DVec3::Y * 1e150];
        let n = face_normal(&p, &[0, 1, 2]);
        assert!((n - DVec3::Z).length() < 1e-15, "{n}");
    }

    #[test]
    fn cotangent_of_right_isoceles() {
        // Angles 90°, 45°, 45°: cot = 0, 1, 1.
        let c = cotangent(DVec3::ZERO, DVec3::X, DVec3::Y);
        assert!(c.abs() < 1e-15);
        let c = cotangent(DVec3::X, DVec3::ZERO, DVec3::Y);
        assert!((c - 1.0).abs() < 1e-15);
        assert_eq!(cotangent(DVec3::ZERO, DVec3::ZERO, DVec3::Y), 0.0);
    }

    #[test]
    fn cube_volume_and_square_boundary() {
        let c = crate::shapes::cube();
        assert!((signed_volume(&c, c.positions()) - 8.0).abs() < 1e-12);
        let g = crate::shapes::grid(3, 3);
        let t = Topology::new(&g);
        assert!((boundary_length(&t, g.positions()) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn vertex_normal_zero_when_cancelled() {
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        let m = Mesh::from_faces(p, &[[0u32, 1, 2], [0, 2, 1]]).unwrap();
        let t = Topology::new(&m);
        let vn = vertex_normals(&t, &face_normals(&m));
        assert!(vn.iter().all(|n| *n == DVec3::ZERO));
    }
}
