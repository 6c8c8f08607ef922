//! The linear anisotropic Laplacian of paper §7 (eq. 13) and its energy ψ
//! (§10, eq. 22).
//!
//! From a face-normal field n_f (filtered, or the mesh's own), every
//! directed edge (i, j) gets the symmetric 3×3 weight
//!
//! ```text
//! W_ij = C_ij / c_i,   C_ij = Σ_{f ∈ F_ij} n_f n_fᵀ,   c_i = Σ_{j ∈ i*} |F_ij|
//! ```
//!
//! (`c_fij = 1`; F_ij the faces on the edge; for a polygon every edge of a
//! face uses that face's normal). `c_i` bounds the eigenvalues of Σ_j C_ij,
//! so Σ_j W_ij has eigenvalues in [0, 1] and steps with 0 < λ ≤ 1 are stable.
//! A step `x_i ← x_i + λ Σ_j W_ij (x_j − x_i)` is preconditioned gradient
//! descent on
//!
//! ```text
//! ψ(X) = Σ_f Σ_{(i,j) ∈ ∂f} (n_fᵀ (x_i − x_j))²
//! ```
//!
//! so it moves vertices only along their faces' normals: it *integrates* the
//! normal field, and with a triangle mesh's own normals (ψ = 0) nothing
//! moves. Non-planar polygons are not exactly integrable (their Newell
//! normal is not orthogonal to every edge), so they move a little even with
//! their own normals.
//!
//! Storage: instead of the 6 numbers of `C_ij` per directed edge (288 MB
//! for a 10⁶-vertex mesh, more memory traffic per step than everything
//! else), every star entry stores the (at most two) faces of its edge, and
//! `C_ij d = Σ_f n_f (n_f · d)` is applied from the face normals inside the
//! step. Exactly the same operator, ¼ of the memory, no build pass; edges
//! with three or more faces (non-manifold) fall back to the edge's face
//! list. A step is one parallel pass.

use super::{par_fill, Smoother};
use crate::error::{Error, Result};
use crate::mesh::graph::Csr;
use crate::mesh::topology::Topology;
use glam::DVec3;
use rayon::prelude::*;

/// Refuses a face-normal field or a fixed-vertex mask (empty, or one flag
/// per vertex) that does not match `topology`: the inputs of the vertex
/// operators built from normals ([`AnisotropicLaplacian`],
/// [`super::SunUpdate`]).
pub(crate) fn check_normals_and_fixed(
    topology: &Topology,
    face_normals: &[DVec3],
    fixed: &[bool],
) -> Result<()> {
    let n = topology.vertex_count();
    if face_normals.len() != topology.face_count() {
        return Err(Error::SizeMismatch {
            what: "face normals",
            found: face_normals.len(),
            expected: topology.face_count(),
        });
    }
    if !fixed.is_empty() && fixed.len() != n {
        return Err(Error::SizeMismatch {
            what: "fixed-vertex mask",
            found: fixed.len(),
            expected: n,
        });
    }
    Ok(())
}

/// A symmetric 3×3 matrix as (xx, yy, zz, xy, xz, yz).
pub type Sym3 = [f64; 6];

/// Marks a star entry whose edge has more than two faces (see `entry_faces`).
const MANY: u32 = u32::MAX;
/// Marks "no second face" (boundary edge).
const NONE: u32 = u32::MAX - 1;

/// The linear anisotropic Laplacian built once from a face-normal field.
#[derive(Debug, Clone)]
pub struct AnisotropicLaplacian<'a> {
    topology: &'a Topology,
    graph: &'a Csr,
    normals: Vec<DVec3>,
    /// Per star entry: the faces of its edge, `[f, NONE]` on a boundary
    /// edge, `[MANY, e]` for an edge `e` with three or more faces.
    entry_faces: Vec<[u32; 2]>,
    /// `1 / c_i` per vertex (0 for a vertex without faces).
    inv_c: Vec<f64>,
    fixed: Vec<bool>,
}

impl<'a> AnisotropicLaplacian<'a> {
    /// Builds `W_ij = C_ij / c_i` from `face_normals` (one per face; zero
    /// normals of degenerate faces contribute nothing). `fixed` (empty, or
    /// one flag per vertex) marks vertices that do not move; vertices with
    /// no face never move.
    ///
    /// Shapes: `face_normals` has one entry per face; `fixed` is empty or has one flag per vertex.
    ///
    /// # Errors
    /// [`Error::SizeMismatch`] when `face_normals` or `fixed` does not match.
    ///
    /// # Examples
    /// ```
    /// use meshfilter::{shapes, Topology, mesh::geometry};
    /// use meshfilter::laplacian::{AnisotropicLaplacian, Smoother};
    /// let mesh = shapes::icosphere(2);
    /// let topology = Topology::new(&mesh);
    /// let op = AnisotropicLaplacian::new(&topology, &geometry::face_normals(&mesh), &[])?;
    /// // With the mesh's own normals, a triangle mesh does not move.
    /// let mut out = mesh.positions().to_vec();
    /// op.step(mesh.positions(), 0.5, &mut out);
    /// let moved = out.iter().zip(mesh.positions()).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
    /// assert!(moved < 1e-12);
    /// # Ok::<(), meshfilter::Error>(())
    /// ```
    pub fn new(topology: &'a Topology, face_normals: &[DVec3], fixed: &[bool]) -> Result<Self> {
        let n = topology.vertex_count();
        check_normals_and_fixed(topology, face_normals, fixed)?;
        let graph = topology.stars();
        let star_edges = topology.star_edges();
        let edge_faces = topology.edge_faces();
        let entry_faces: Vec<[u32; 2]> = star_edges
            .par_iter()
            .with_min_len(4096)
            .map(|&e| match edge_faces.row(e as usize) {
                [f] => [*f, NONE],
                [f, g] => [*f, *g],
                _ => [MANY, e],
            })
            .collect();
        let inv_c: Vec<f64> = (0..n)
            .into_par_iter()
            .with_min_len(4096)
            .map(|v| {
                let c: usize = graph
                    .row_range(v)
                    .map(|k| edge_faces.degree(star_edges[k] as usize))
                    .sum();
                if c > 0 {
                    1.0 / c as f64
                } else {
                    0.0
                }
            })
            .collect();
        let fixed = (0..n)
            .map(|v| fixed.get(v).copied().unwrap_or(false) || inv_c[v] == 0.0)
            .collect();
        Ok(Self {
            topology,
            graph,
            normals: face_normals.to_vec(),
            entry_faces,
            inv_c,
            fixed,
        })
    }

    /// Vertices that do not move.
    pub fn fixed(&self) -> &[bool] {
        &self.fixed
    }

    /// The vertex graph the weights are aligned with.
    pub fn graph(&self) -> &Csr {
        self.graph
    }

    /// `C_ij` of star entry `k` (`W_ij = C_ij / c_i`), as (xx, yy, zz, xy,
    /// xz, yz).
    pub fn cost(&self, k: usize) -> Sym3 {
        let mut c = [0.0; 6];
        self.for_faces(k, |m| {
            c[0] += m.x * m.x;
            c[1] += m.y * m.y;
            c[2] += m.z * m.z;
            c[3] += m.x * m.y;
            c[4] += m.x * m.z;
            c[5] += m.y * m.z;
        });
        c
    }

    /// Calls `f(n_f)` for the faces of star entry `k`'s edge.
    #[inline]
    fn for_faces(&self, k: usize, mut f: impl FnMut(DVec3)) {
        match self.entry_faces[k] {
            [MANY, e] => {
                for &g in self.topology.edge_faces().row(e as usize) {
                    f(self.normals[g as usize]);
                }
            }
            [a, NONE] => f(self.normals[a as usize]),
            [a, b] => {
                f(self.normals[a as usize]);
                f(self.normals[b as usize]);
            }
        }
    }

    /// `1 / c_i` per vertex.
    pub fn inverse_valence(&self) -> &[f64] {
        &self.inv_c
    }

    /// `Σ_j C_ij (x_j − x_i)` at vertex `i` (the unnormalised Laplacian,
    /// −½ the gradient of ψ).
    ///
    /// Shapes: `x` has one entry per vertex; `i` is a vertex.
    #[inline]
    pub fn cost_laplacian_at(&self, x: &[DVec3], i: usize) -> DVec3 {
        let range = self.graph.row_range(i);
        let xi = x[i];
        let mut d = DVec3::ZERO;
        for (k, &j) in range.clone().zip(&self.graph.targets()[range]) {
            let e = x[j as usize] - xi;
            // C_ij e = Σ_f n_f (n_f · e).
            self.for_faces(k, |m| d += m * m.dot(e));
        }
        d
    }
}

impl Smoother for AnisotropicLaplacian<'_> {
    fn node_count(&self) -> usize {
        self.fixed.len()
    }

    fn step(&self, x: &[DVec3], lambda: f64, out: &mut [DVec3]) {
        par_fill(out, |i| {
            if self.fixed[i] {
                x[i]
            } else {
                x[i] + (lambda * self.inv_c[i]) * self.cost_laplacian_at(x, i)
            }
        });
    }
}
