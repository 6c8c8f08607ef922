//! Constraints on smoothing: fixed vertices, boundary modes and creases
//! (paper §1.2, §6; docs/DESIGN.md §4).
//!
//! Constraints are imposed without changing the smoothing algorithm, by
//! changing neighbourhoods (Taubin 1995, hierarchical smoothing):
//!
//! * a **fixed** vertex does not move (Δx_i := 0) but still acts as a
//!   neighbour of others;
//! * a **feature** vertex — on exactly two feature edges (crease edges, and
//!   boundary edges in [`BoundaryMode::Curve`]) — uses only its two feature
//!   neighbours, so it is smoothed as a point of a curve;
//! * a **corner** — on one or three or more feature edges — is fixed;
//! * in [`BoundaryMode::Project`] a boundary vertex's Laplacian is projected
//!   on its vertex normal n_i, i.e. `W_ij = w_ij n_i n_iᵀ` (paper §6), which
//!   removes the inward pull that shrinks boundaries.

use crate::error::{Error, Result};
use crate::mesh::geometry::{face_normals, vertex_normals};
use crate::mesh::graph::Csr;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;
use rayon::prelude::*;
use std::borrow::Cow;

/// What boundary vertices do during vertex smoothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BoundaryMode {
    /// Boundary vertices use all their neighbours, like interior ones.
    #[default]
    Free,
    /// Boundary vertices do not move.
    Fixed,
    /// The Laplacian of a boundary vertex is projected on its vertex normal
    /// (paper §6): the vertex moves only along the normal.
    Project,
    /// Boundary vertices are smoothed along their boundary neighbours only
    /// (as curves); boundary corners (≠ 2 boundary edges) are fixed.
    Curve,
}

/// The constraints of one smoothing run (default: none, every vertex free,
/// boundary [`BoundaryMode::Free`]).
#[derive(Debug, Clone, Default)]
#[non_exhaustive]
pub struct Constraints {
    /// Vertices that must not move (by index).
    pub fixed: Vec<bool>,
    /// What boundary vertices do.
    pub boundary: BoundaryMode,
    /// Crease edges (by edge id of the [`Topology`]), possibly empty.
    pub creases: Vec<bool>,
}

impl Constraints {
    /// No constraints: every vertex free, boundary [`BoundaryMode::Free`].
    pub fn none() -> Self {
        Self::default()
    }

    /// Sets the boundary mode.
    pub fn with_boundary(mut self, mode: BoundaryMode) -> Self {
        self.boundary = mode;
        self
    }

    /// Fixes the given vertices.
    ///
    /// Shapes: `vertices` are indices below `vertex_count`.
    ///
    /// # Errors
    /// [`Error::IndexOutOfRange`] for an index ≥ `vertex_count`.
    pub fn with_fixed(mut self, vertex_count: usize, vertices: &[usize]) -> Result<Self> {
        mark_fixed(&mut self.fixed, vertex_count, vertices, "vertex")?;
        Ok(self)
    }

    /// Tags crease edges (a mask over the topology's edges).
    pub fn with_creases(mut self, creases: Vec<bool>) -> Self {
        self.creases = creases;
        self
    }
}

/// The constraints of normal filtering (the sphere Laplacian, phase 1 of
/// [`crate::denoise`]): fixed faces and crease cuts, built and checked as
/// [`Constraints`] are.
///
/// Default: none.
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct FaceConstraints {
    /// Faces whose normals must not change (by face index); may be empty.
    pub fixed: Vec<bool>,
    /// Crease edges (by edge id), cut out of the neighbourhoods; may be empty.
    pub creases: Vec<bool>,
}

impl FaceConstraints {
    /// No constraints.
    pub fn none() -> Self {
        Self::default()
    }

    /// Fixes the listed faces.
    ///
    /// Shapes: `faces` are indices below `face_count`.
    ///
    /// # Errors
    /// [`Error::IndexOutOfRange`] for an index `>= face_count`.
    pub fn with_fixed(mut self, face_count: usize, faces: &[usize]) -> Result<Self> {
        mark_fixed(&mut self.fixed, face_count, faces, "fixed face")?;
        Ok(self)
    }

    /// Fixes every face that touches a boundary edge.
    pub fn with_boundary_fixed(mut self, topology: &Topology) -> Self {
        let boundary = topology.boundary_faces();
        if self.fixed.len() != boundary.len() {
            self.fixed = boundary.to_vec();
        } else {
            self.fixed
                .iter_mut()
                .zip(boundary)
                .for_each(|(f, &b)| *f |= b);
        }
        self
    }

    /// Sets the crease-edge mask.
    pub fn with_creases(mut self, creases: Vec<bool>) -> Self {
        self.creases = creases;
        self
    }
}

/// Sets `mask[k]` for every listed index, first making `mask` one flag
/// per element (all clear) unless it already is: the one check both
/// constraint builders make.
///
/// # Errors
/// [`Error::IndexOutOfRange`] (naming `what`) for an index `>= count`;
/// nothing is marked then.
fn mark_fixed(
    mask: &mut Vec<bool>,
    count: usize,
    indices: &[usize],
    what: &'static str,
) -> Result<()> {
    if let Some(&bad) = indices.iter().find(|&&k| k >= count) {
        return Err(Error::IndexOutOfRange {
            what,
            index: bad,
            count,
        });
    }
    if mask.len() != count {
        *mask = vec![false; count];
    }
    for &k in indices {
        mask[k] = true;
    }
    Ok(())
}

/// The neighbourhoods a vertex operator uses once constraints are applied.
/// Without creases or curve boundaries they are the topology's stars,
/// borrowed, not copied.
#[derive(Debug, Clone)]
pub struct Neighbourhoods<'a> {
    /// Restricted stars: the neighbours each vertex averages over.
    pub graph: Cow<'a, Csr>,
    /// Edge ids of the entries of `graph` when it is restricted (`None`: the
    /// topology's star edges).
    restricted_edges: Option<Vec<u32>>,
    topology: &'a Topology,
    /// Vertices that do not move: user-fixed, boundary-fixed, corners and
    /// vertices with no neighbour.
    pub fixed: Vec<bool>,
    /// Vertices smoothed as curve points (feature neighbours only).
    pub curve: Vec<bool>,
    /// Per-vertex unit direction the Laplacian is projected on
    /// ([`BoundaryMode::Project`]; `Some(0)` when the vertex normal is 0, so
    /// the vertex stays); empty when no vertex is projected.
    pub projection: Vec<Option<DVec3>>,
}

/// Applies `constraints` to the vertex graph of `mesh` (docs/DESIGN.md §4).
///
/// # Errors
/// [`Error::SizeMismatch`] when the fixed or crease masks do not match the mesh.
pub fn neighbourhoods<'a>(
    mesh: &Mesh,
    topology: &'a Topology,
    constraints: &Constraints,
) -> Result<Neighbourhoods<'a>> {
    let n = topology.vertex_count();

    if !constraints.fixed.is_empty() && constraints.fixed.len() != n {
        return Err(Error::SizeMismatch {
            what: "fixed-vertex mask",
            found: constraints.fixed.len(),
            expected: n,
        });
    }
    if !constraints.creases.is_empty() && constraints.creases.len() != topology.edges().len() {
        return Err(Error::SizeMismatch {
            what: "crease-edge mask",
            found: constraints.creases.len(),
            expected: topology.edges().len(),
        });
    }
    let projection = if constraints.boundary == BoundaryMode::Project {
        let vn = vertex_normals(topology, &face_normals(mesh));
        let boundary = topology.boundary_vertices();
        (0..n).map(|v| boundary[v].then_some(vn[v])).collect()
    } else {
        Vec::new()
    };
    let has_features = constraints.creases.iter().any(|&c| c)
        || (constraints.boundary == BoundaryMode::Curve && !topology.is_closed());
    if !has_features {
        let stars = topology.stars();
        let boundary = topology.boundary_vertices();
        let boundary_fixed = constraints.boundary == BoundaryMode::Fixed;
        let fixed = (0..n)
            .into_par_iter()
            .with_min_len(4096)
            .map(|v| {
                constraints.fixed.get(v).copied().unwrap_or(false)
                    || (boundary_fixed && boundary[v])
                    || stars.degree(v) == 0
            })
            .collect();
        return Ok(Neighbourhoods {
            graph: Cow::Borrowed(stars),
            restricted_edges: None,
            topology,
            fixed,
            curve: vec![false; n],
            projection,
        });
    }
    let ef = topology.edge_faces();
    let is_feature = |e: usize| {
        constraints.creases.get(e).copied().unwrap_or(false)
            || (constraints.boundary == BoundaryMode::Curve && ef.degree(e) == 1)
    };
    let stars = topology.stars();
    let star_edges = topology.star_edges();
    let boundary = topology.boundary_vertices();

    let mut fixed = vec![false; n];
    let mut curve = vec![false; n];
    let mut offsets = Vec::with_capacity(n + 1);
    let mut targets = Vec::with_capacity(stars.nnz());
    let mut entry_edges = Vec::with_capacity(stars.nnz());
    offsets.push(0);
    for v in 0..n {
        let range = stars.row_range(v);
        let features = range
            .clone()
            .filter(|&k| is_feature(star_edges[k] as usize))
            .count();
        let user_fixed = constraints.fixed.get(v).copied().unwrap_or(false);
        let boundary_fixed = constraints.boundary == BoundaryMode::Fixed && boundary[v];
        match features {
            0 => {
                for k in range {
                    targets.push(stars.targets()[k]);
                    entry_edges.push(star_edges[k]);
                }
            }
            2 => {
                curve[v] = true;
                for k in range.filter(|&k| is_feature(star_edges[k] as usize)) {
                    targets.push(stars.targets()[k]);
                    entry_edges.push(star_edges[k]);
                }
            }
            // Corners keep their full star (they act as neighbours only
            // through other vertices' stars, so the list is irrelevant).
            _ => {
                fixed[v] = true;
                for k in range {
                    targets.push(stars.targets()[k]);
                    entry_edges.push(star_edges[k]);
                }
            }
        }
        if user_fixed || boundary_fixed || stars.degree(v) == 0 {
            fixed[v] = true;
        }
        offsets.push(targets.len());
    }
    Ok(Neighbourhoods {
        graph: Cow::Owned(Csr::from_parts(offsets, targets)),
        restricted_edges: Some(entry_edges),
        topology,
        fixed,
        curve,
        projection,
    })
}

impl Neighbourhoods<'_> {
    /// Edge id of every entry of `graph` (aligned with its targets).
    pub fn entry_edges(&self) -> &[u32] {
        match &self.restricted_edges {
            Some(e) => e,
            None => self.topology.star_edges(),
        }
    }
}
