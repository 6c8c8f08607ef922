//! The dual mesh and dual mesh resampling (paper §12, "Vertex normal
//! fields"; Taubin, *Dual Mesh Resampling*, Pacific Graphics 2001): how a
//! field of normals given at the *vertices* is integrated with the machinery
//! built for face normals.
//!
//! * [`dual_mesh`]: one dual vertex per primal face, at its centroid; one
//!   dual face per interior manifold primal vertex, the cycle of its faces'
//!   centroids in the primal orientation (so the dual face's normal points
//!   the way the vertex's does).
//! * A vertex-normal field is a face-normal field of the dual mesh:
//!   [`integrate_vertex_normals`] integrates it there with the anisotropic
//!   Laplacian ([`crate::integrate::integrate_normals`]), moving the dual
//!   vertices.
//! * [`resample_primal`] recovers the primal vertices from the dual ones:
//!   the positions that make every dual vertex the centroid of its primal
//!   face, in least squares,
//!
//! ```text
//! min_X Σ_f ‖ (1/|f|) Σ_{i ∈ f} x_i − d_f ‖²
//! ```
//!
//! solved through its normal equations `AᵀA X = Aᵀ D` (a V×V sparse
//! system, the same for x, y and z) by a sparse Cholesky factorisation.
//! Closed triangle meshes have about twice as many faces as vertices and
//! the system is usually full rank: primal → dual → primal returns the
//! mesh. Some meshes have centroid-free patterns (a regular quad torus: ±1
//! in a checkerboard makes every quad's centroid zero; a triangulation whose
//! vertices can be 3-coloured, every valence even as in a regular grid:
//! 1, −1, 0 on the colours), so `AᵀA` is singular;
//! [`resample_primal`] measures the smallest eigenvalue of the scaled
//! system, and below [`RANK_TOLERANCE`] reports it and regularises towards
//! the starting positions with weight [`REGULARISATION`] (relative to each
//! vertex's own row), which fixes exactly the undetermined patterns.
//!
//! Boundaries: a boundary vertex has no dual face, so no normal is given
//! for it. Vertices marked fixed (by default the boundary, as in
//! `integrate`) keep their starting positions in the resampling and are
//! moved to the right-hand side; in the dual mesh, a dual vertex whose
//! primal face touches a fixed vertex is fixed.

use crate::error::{Error, Result};
use crate::filter::Filter;
use crate::integrate::sparse::SparseLlt;
use crate::integrate::{integrate_normals, Integrated, Integration};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use faer::sparse::Triplet;
use faer::Mat;
use glam::DVec3;
use rayon::prelude::*;

/// Below this smallest eigenvalue of the diagonally scaled normal equations
/// `D^{-1/2} AᵀA D^{-1/2}` the centroid system counts as rank-deficient.
pub const RANK_TOLERANCE: f64 = 1e-8;

/// The weight of `Σ_i a_ii ‖x_i − x_i⁰‖²` added to a rank-deficient
/// centroid system (`a_ii` the diagonal of `AᵀA`).
pub const REGULARISATION: f64 = 1e-3;

/// A dual mesh and which primal vertex each dual face stands for.
#[derive(Debug, Clone)]
pub struct DualMesh {
    /// Dual vertices (primal face centroids, in face order) and dual faces.
    pub mesh: Mesh,
    /// Per dual face: its primal vertex.
    pub primal_vertex: Vec<u32>,
}

/// The dual of `mesh`: a vertex per face at its centroid, a face per
/// interior manifold vertex (boundary and non-manifold vertices have none).
///
/// # Errors
/// [`crate::MeshError`] when the dual cannot be built as a mesh.
///
/// # Examples
/// ```
/// use meshfilter::{shapes, Topology, design::dual::dual_mesh};
/// let ico = shapes::icosphere(0);
/// let dual = dual_mesh(&ico, &Topology::new(&ico))?;
/// // The dual of the icosahedron is a dodecahedron: 20 vertices, 12 pentagons.
/// assert_eq!((dual.mesh.vertex_count(), dual.mesh.face_count()), (20, 12));
/// assert!(dual.mesh.faces().all(|f| f.len() == 5));
/// # Ok::<(), meshfilter::Error>(())
/// ```
pub fn dual_mesh(mesh: &Mesh, topology: &Topology) -> Result<DualMesh> {
    let p = mesh.positions();
    let centroids: Vec<DVec3> = mesh
        .faces()
        .map(|f| f.iter().map(|&i| p[i as usize]).sum::<DVec3>() / f.len().max(1) as f64)
        .collect();
    let vertex_faces = topology.vertex_faces();
    let boundary = topology.boundary_vertices();
    let cycles: Vec<Option<Vec<u32>>> = (0..mesh.vertex_count())
        .into_par_iter()
        .with_min_len(1024)
        .map(|v| {
            if boundary[v] {
                return None;
            }
            fan(mesh, v as u32, vertex_faces.row(v))
        })
        .collect();
    let mut offsets = vec![0u32];
    let mut indices = Vec::new();
    let mut primal_vertex = Vec::new();
    for (v, cycle) in cycles.into_iter().enumerate() {
        if let Some(c) = cycle {
            indices.extend_from_slice(&c);
            offsets.push(indices.len() as u32);
            primal_vertex.push(v as u32);
        }
    }
    Ok(DualMesh {
        mesh: Mesh::new(centroids, offsets, indices)?,
        primal_vertex,
    })
}

/// The faces around `v` in the primal orientation: after face f (where v is
/// followed by a and preceded by b) comes the face where v is followed by
/// b. `None` unless they form one cycle through every face of `v`.
fn fan(mesh: &Mesh, v: u32, faces: &[u32]) -> Option<Vec<u32>> {
    if faces.len() < 3 {
        return None;
    }
    // (face, next of v, previous of v) per incident face.
    let mut around: Vec<(u32, u32, u32)> = Vec::with_capacity(faces.len());
    for &f in faces {
        let c = mesh.face(f as usize);
        let k = c.iter().position(|&u| u == v)?;
        let n = c.len();
        around.push((f, c[(k + 1) % n], c[(k + n - 1) % n]));
    }
    let mut cycle = Vec::with_capacity(faces.len());
    let mut current = 0;
    for _ in 0..around.len() {
        let (f, _, previous) = around[current];
        cycle.push(f);
        let next: Vec<usize> = (0..around.len())
            .filter(|&k| around[k].1 == previous)
            .collect();
        match next.as_slice() {
            [k] => current = *k,
            _ => return None,
        }
    }
    (current == 0).then_some(cycle)
}

/// What [`resample_primal`] found.
#[derive(Debug, Clone)]
pub struct Resampled {
    /// The primal vertex positions.
    pub positions: Vec<DVec3>,
    /// The smallest eigenvalue of the scaled centroid system (0 when every
    /// vertex is fixed).
    pub smallest_eigenvalue: f64,
    /// True when it was below [`RANK_TOLERANCE`] and the system was
    /// regularised towards the starting positions.
    pub rank_deficient: bool,
}

/// The primal positions whose face centroids are nearest to `dual` (one
/// position per face of `mesh`) in least squares; `fixed` vertices (empty:
/// none) keep their positions in `mesh`, which are also the starting
/// positions of a rank-deficient system's regularisation (see the module
/// docs).
///
/// Shapes: `dual` has one entry per face; `fixed` is empty or one per vertex.
///
/// # Errors
/// [`Error::SizeMismatch`] for wrong lengths; [`Error::Numerical`] when the
/// factorisation fails.
pub fn resample_primal(mesh: &Mesh, dual: &[DVec3], fixed: &[bool]) -> Result<Resampled> {
    let n = mesh.vertex_count();
    if dual.len() != mesh.face_count() {
        return Err(Error::SizeMismatch {
            what: "dual vertices",
            found: dual.len(),
            expected: mesh.face_count(),
        });
    }
    if !fixed.is_empty() && fixed.len() != n {
        return Err(Error::SizeMismatch {
            what: "fixed-vertex mask",
            found: fixed.len(),
            expected: n,
        });
    }
    let x0 = mesh.positions();
    // Unknowns: vertices that are not fixed and belong to a face.
    let mut used = vec![false; n];
    for f in mesh.faces() {
        for &i in f {
            used[i as usize] = true;
        }
    }
    let mut unknown = vec![u32::MAX; n];
    let mut vertex_of = Vec::new();
    for v in 0..n {
        if used[v] && !fixed.get(v).copied().unwrap_or(false) {
            unknown[v] = vertex_of.len() as u32;
            vertex_of.push(v);
        }
    }
    let m = vertex_of.len();
    let mut positions = x0.to_vec();
    if m == 0 {
        return Ok(Resampled {
            positions,
            smallest_eigenvalue: 0.0,
            rank_deficient: false,
        });
    }
    // AᵀA and Aᵀ(D − A_fixed X_fixed), face by face: row f of A has 1/|f|
    // at each corner.
    let mut triplets = Vec::new();
    let mut rhs = vec![DVec3::ZERO; m];
    for (f, corners) in mesh.faces().enumerate() {
        let w = 1.0 / corners.len() as f64;
        let known: DVec3 = corners
            .iter()
            .filter(|&&i| unknown[i as usize] == u32::MAX)
            .map(|&i| w * x0[i as usize])
            .sum();
        for &i in corners {
            let a = unknown[i as usize];
            if a == u32::MAX {
                continue;
            }
            rhs[a as usize] += w * (dual[f] - known);
            for &j in corners {
                let b = unknown[j as usize];
                if b != u32::MAX && b <= a {
                    triplets.push(Triplet::new(a, b, w * w));
                }
            }
        }
    }
    let diagonal: Vec<f64> = {
        let mut d = vec![0.0; m];
        for t in &triplets {
            if t.row == t.col {
                d[t.row as usize] += t.val;
            }
        }
        d
    };
    let factor = |shift: f64| -> Result<SparseLlt> {
        let mut all = triplets.clone();
        all.extend((0..m as u32).map(|a| Triplet::new(a, a, shift * diagonal[a as usize])));
        SparseLlt::new(m, &all)
    };
    // A tiny shift makes the factor exist even when AᵀA is singular; the
    // smallest eigenvalue of the scaled system then shows whether it is.
    let probe = factor(1e-12)?;
    let smallest = smallest_eigenvalue(&probe, &diagonal);
    let rank_deficient = smallest < RANK_TOLERANCE;
    let (llt, shift) = if rank_deficient {
        (factor(REGULARISATION)?, REGULARISATION)
    } else {
        (probe, 1e-12)
    };
    let mut b = Mat::<f64>::zeros(m, 3);
    for a in 0..m {
        // The regularisation pulls towards the start: + shift·a_ii·x⁰.
        let r = rhs[a] + shift * diagonal[a] * x0[vertex_of[a]];
        b[(a, 0)] = r.x;
        b[(a, 1)] = r.y;
        b[(a, 2)] = r.z;
    }
    llt.solve_in_place(b.as_mut());
    for (a, &v) in vertex_of.iter().enumerate() {
        positions[v] = DVec3::new(b[(a, 0)], b[(a, 1)], b[(a, 2)]);
    }
    if positions.iter().any(|p| !p.is_finite()) {
        return Err(Error::Numerical(
            "resampling produced a non-finite position".into(),
        ));
    }
    Ok(Resampled {
        positions,
        smallest_eigenvalue: smallest,
        rank_deficient,
    })
}

/// The smallest eigenvalue of `D^{-1/2} N D^{-1/2}` by inverse iteration
/// with the factor of `N` (+ a negligible shift): 30 steps from a fixed
/// start, enough to tell 10⁻⁸ from a healthy 10⁻³.
fn smallest_eigenvalue(llt: &SparseLlt, diagonal: &[f64]) -> f64 {
    let m = diagonal.len();
    let scale: Vec<f64> = diagonal.iter().map(|d| d.sqrt()).collect();
    // y = D^{1/2} x is the scaled vector; iterate x ← N⁻¹ D x.
    let mut y = Mat::<f64>::from_fn(m, 1, |i, _| 1.0 + ((i * 7919) % 13) as f64 / 13.0);
    let mut lambda = f64::INFINITY;
    let mut scratch = Vec::new();
    for _ in 0..30 {
        let norm = (0..m).map(|i| y[(i, 0)] * y[(i, 0)]).sum::<f64>().sqrt();
        if norm == 0.0 || !norm.is_finite() {
            return 0.0;
        }
        let mut z: Vec<f64> = (0..m).map(|i| y[(i, 0)] / norm * scale[i]).collect();
        llt.solve_vector(&mut z, &mut scratch);
        let next = Mat::<f64>::from_fn(m, 1, |i, _| z[i] * scale[i]);
        // Rayleigh quotient of the inverse: yᵀ S⁻¹ y / yᵀy with S the scaled system.
        let dot: f64 = (0..m).map(|i| next[(i, 0)] * y[(i, 0)] / norm).sum();
        lambda = if dot > 0.0 { 1.0 / dot } else { 0.0 };
        y = next;
    }
    lambda
}

/// What [`integrate_vertex_normals`] produced.
#[derive(Debug, Clone)]
pub struct VertexIntegrated {
    /// The primal result: new vertex positions and the resampling's
    /// findings.
    pub resampled: Resampled,
    /// The dual mesh's integration: its moved vertices, ψ against the
    /// normals before and after, the solver's report.
    pub dual: Integrated,
    /// Dual faces (interior vertices whose normals were used).
    pub dual_faces: usize,
}

/// Integrates a field of vertex normals (§12): the dual mesh's faces get
/// the normals of their primal vertices, the dual vertices are moved by
/// [`integrate_normals`] with `vertex_filter` / `integration`, and the
/// primal vertices recovered by [`resample_primal`] (from `mesh`'s own
/// positions where the system needs it). `fixed` (empty: none) primal
/// vertices do not move, and dual vertices of faces touching them neither.
///
/// Shapes: `normals` has one entry per vertex; `fixed` is empty or one per vertex.
///
/// # Errors
/// A normal count that is not the vertex count, a non-finite normal
/// (naming the vertex), and the errors of the steps.
pub fn integrate_vertex_normals(
    mesh: &Mesh,
    topology: &Topology,
    normals: &[DVec3],
    fixed: &[bool],
    vertex_filter: &Filter,
    integration: Integration,
    progress: &mut dyn FnMut(usize),
) -> Result<VertexIntegrated> {
    crate::integrate::check_normal_field(normals, mesh.vertex_count(), "vertex")?;
    let dual = dual_mesh(mesh, topology)?;
    let dual_topology = Topology::new(&dual.mesh);
    let dual_normals: Vec<DVec3> = dual
        .primal_vertex
        .iter()
        .map(|&v| normals[v as usize])
        .collect();
    let dual_fixed: Vec<bool> = if fixed.is_empty() {
        Vec::new()
    } else {
        mesh.faces()
            .map(|f| f.iter().any(|&i| fixed[i as usize]))
            .collect()
    };
    let moved = integrate_normals(
        &dual.mesh,
        &dual_topology,
        &dual_normals,
        &dual_fixed,
        vertex_filter,
        integration,
        progress,
    )?;
    Ok(VertexIntegrated {
        resampled: resample_primal(mesh, &moved.positions, fixed)?,
        dual: moved,
        dual_faces: dual.mesh.face_count(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn the_dual_of_a_cube_is_an_octahedron_with_outward_faces() {
        let cube = shapes::cube();
        let dual = dual_mesh(&cube, &Topology::new(&cube)).unwrap();
        assert_eq!((dual.mesh.vertex_count(), dual.mesh.face_count()), (6, 8));
        assert!(dual.mesh.faces().all(|f| f.len() == 3));
        let normals = crate::mesh::geometry::face_normals(&dual.mesh);
        let centre = cube.positions().iter().sum::<DVec3>() / 8.0;
        for (f, &v) in dual.primal_vertex.iter().enumerate() {
            // The dual face of a cube corner points away from the centre, like the corner.
            let corner = cube.positions()[v as usize] - centre;
            assert!(normals[f].dot(corner.normalize()) > 0.99, "{f}");
        }
    }

    #[test]
    fn a_regular_quad_torus_is_rank_deficient_and_said_so() {
        // An 8 × 4 quad torus: the checkerboard ±1 has zero face centroids.
        let (nu, nv) = (8usize, 4usize);
        let mut p = Vec::new();
        for i in 0..nu {
            for j in 0..nv {
                let (u, v) = (
                    i as f64 / nu as f64 * std::f64::consts::TAU,
                    j as f64 / nv as f64 * std::f64::consts::TAU,
                );
                p.push(DVec3::new(
                    (2.0 + v.cos()) * u.cos(),
                    (2.0 + v.cos()) * u.sin(),
                    v.sin(),
                ));
            }
        }
        let id = |i: usize, j: usize| ((i % nu) * nv + j % nv) as u32;
        let faces: Vec<[u32; 4]> = (0..nu)
            .flat_map(|i| {
                (0..nv).map(move |j| [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)])
            })
            .collect();
        let torus = Mesh::from_faces(p, &faces).unwrap();
        let dual = dual_mesh(&torus, &Topology::new(&torus)).unwrap();
        let back = resample_primal(&torus, dual.mesh.positions(), &[]).unwrap();
        assert!(back.rank_deficient, "{}", back.smallest_eigenvalue);
        // Regularised towards the start, the round trip returns the mesh.
        let worst = back
            .positions
            .iter()
            .zip(torus.positions())
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "{worst:e}");
        // A triangle mesh is full rank.
        let ico = shapes::icosphere(2);
        let dual = dual_mesh(&ico, &Topology::new(&ico)).unwrap();
        let back = resample_primal(&ico, dual.mesh.positions(), &[]).unwrap();
        assert!(
            !back.rank_deficient && back.smallest_eigenvalue > 1e-4,
            "{}",
            back.smallest_eigenvalue
        );
    }

    #[test]
    fn open_meshes_hold_their_boundary_and_recover_the_interior() {
        let grid = shapes::bumpy_patch(12);
        let topology = Topology::new(&grid);
        let dual = dual_mesh(&grid, &topology).unwrap();
        let interior = topology.boundary_vertices().iter().filter(|&&b| !b).count();
        assert_eq!(dual.mesh.face_count(), interior);
        // Start from a squashed copy: the boundary stays where it starts,
        // the interior comes back from the centroids of the original.
        let fixed = topology.boundary_vertices().to_vec();
        let start: Vec<DVec3> = grid
            .positions()
            .iter()
            .zip(&fixed)
            .map(|(p, &b)| if b { *p } else { *p * 0.5 })
            .collect();
        let squashed = grid.with_positions(start).unwrap();
        let back = resample_primal(&squashed, dual.mesh.positions(), &fixed).unwrap();
        let worst = back
            .positions
            .iter()
            .zip(grid.positions())
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9 * grid.bounding_box_diagonal(), "{worst:e}");
    }
}
