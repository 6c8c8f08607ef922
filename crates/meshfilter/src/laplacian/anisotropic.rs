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
//! Weights are stored as 6 numbers per directed edge (xx, yy, zz, xy, xz,
//! yz), aligned with the topology's stars; a step is one parallel pass.

use super::{par_fill, Smoother};
use crate::error::{Error, Result};
use crate::graph::Csr;
use crate::topology::Topology;
use glam::DVec3;
use rayon::prelude::*;

/// A symmetric 3×3 matrix as (xx, yy, zz, xy, xz, yz).
pub type Sym3 = [f64; 6];

/// `M v` for a symmetric `M`.
#[inline]
pub fn sym_mul(m: &Sym3, v: DVec3) -> DVec3 {
    DVec3::new(
        m[0] * v.x + m[3] * v.y + m[4] * v.z,
        m[3] * v.x + m[1] * v.y + m[5] * v.z,
        m[4] * v.x + m[5] * v.y + m[2] * v.z,
    )
}

/// The linear anisotropic Laplacian built once from a face-normal field.
#[derive(Debug, Clone)]
pub struct AnisotropicLaplacian<'a> {
    graph: &'a Csr,
    /// `C_ij` per star entry (not normalised).
    costs: Vec<Sym3>,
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
    /// # Errors
    /// [`Error::SizeMismatch`] when `face_normals` or `fixed` does not match.
    ///
    /// # Examples
    /// ```
    /// use meshfilter::{shapes, Topology, geometry};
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
        let graph = topology.stars();
        let star_edges = topology.star_edges();
        let edge_faces = topology.edge_faces();
        let mut costs = vec![[0.0; 6]; graph.nnz()];
        costs
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(k, c)| {
                for &f in edge_faces.row(star_edges[k] as usize) {
                    let m = face_normals[f as usize];
                    c[0] += m.x * m.x;
                    c[1] += m.y * m.y;
                    c[2] += m.z * m.z;
                    c[3] += m.x * m.y;
                    c[4] += m.x * m.z;
                    c[5] += m.y * m.z;
                }
            });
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
            graph,
            costs,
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

    /// `C_ij` per star entry (`W_ij = C_ij / c_i`).
    pub fn costs(&self) -> &[Sym3] {
        &self.costs
    }

    /// `1 / c_i` per vertex.
    pub fn inverse_valence(&self) -> &[f64] {
        &self.inv_c
    }

    /// `Σ_j C_ij (x_j − x_i)` at vertex `i` (the unnormalised Laplacian,
    /// −½ the gradient of ψ).
    #[inline]
    pub fn cost_laplacian_at(&self, x: &[DVec3], i: usize) -> DVec3 {
        let range = self.graph.row_range(i);
        let xi = x[i];
        let mut d = DVec3::ZERO;
        for (&j, c) in self.graph.targets()[range.clone()]
            .iter()
            .zip(&self.costs[range])
        {
            d += sym_mul(c, x[j as usize] - xi);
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

/// `ψ(X) = Σ_f Σ_{(i,j) ∈ ∂f} (n_fᵀ (x_i − x_j))²` (eq. 22): zero exactly
/// when every edge is orthogonal to its faces' normals.
pub fn psi(topology: &Topology, face_normals: &[DVec3], x: &[DVec3]) -> f64 {
    let edges = topology.edges();
    let edge_faces = topology.edge_faces();
    (0..edges.len())
        .into_par_iter()
        .with_min_len(4096)
        .map(|e| {
            let [a, b] = edges[e];
            let d = x[a as usize] - x[b as usize];
            edge_faces
                .row(e)
                .iter()
                .map(|&f| face_normals[f as usize].dot(d).powi(2))
                .sum::<f64>()
        })
        .sum()
}
