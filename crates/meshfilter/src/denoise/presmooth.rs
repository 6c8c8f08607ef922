//! Smoothing before phase 1: of the boundary curves (paper Fig. 10,
//! [`presmooth_boundary`]), and Taubin smoothing of the whole mesh (the
//! knob `presmooth_steps`, off by default), both with the uniform
//! isotropic Laplacian.
//!
//! Phase 1 filters face normals, and a face normal is a ratio of position
//! differences: under heavy noise the noisy normals scatter far more than
//! the positions do (folded and sliver faces point anywhere), and their
//! mean is biased towards zero length and away from the surface's normal.
//! A few low-pass steps on the positions first (Taubin's λ|μ, which does
//! not shrink) give phase 1 normals of less noisy faces. Measured
//! (docs/quality.md, "Taubin steps before organic"): 8 steps before
//! organic at its own counts help under heavy noise and hurt coarse meshes
//! under light noise, so no preset takes them by default yet.

use super::BoundaryPresmoothing;
use crate::error::Error;
use crate::error::Result;
use crate::filter::smooth::{filtered, LoopOptions};
use crate::filter::Filter;
use crate::laplacian::constraints::{BoundaryMode, Constraints};
use crate::laplacian::{EdgeCost, IsotropicLaplacian};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;

/// `mesh`'s positions after `filter` with uniform weights, the vertices
/// of `fixed` (one flag per vertex, or empty) held.
///
/// # Errors
/// A mask of the wrong length; a non-finite result.
pub(super) fn whole(
    mesh: &Mesh,
    topology: &Topology,
    filter: &Filter,
    fixed: &[bool],
) -> Result<Vec<DVec3>> {
    let constraints = Constraints {
        fixed: fixed.to_vec(),
        ..Constraints::none()
    };
    uniform(mesh, topology, filter, &constraints)
}

/// `mesh`'s positions after `filter` with the uniform isotropic
/// Laplacian under `constraints`: both pre-smoothings' one loop.
fn uniform(
    mesh: &Mesh,
    topology: &Topology,
    filter: &Filter,
    constraints: &Constraints,
) -> Result<Vec<DVec3>> {
    let mut op = IsotropicLaplacian::new(mesh, topology, EdgeCost::Uniform, constraints)?;
    filtered(
        &mut op,
        mesh.positions(),
        filter,
        LoopOptions::default(),
        &mut |_| {},
    )
}

/// The pre-smoothing of `steps` Taubin steps with the paper's λ and μ
/// (`None` for 0).
///
/// # Errors
/// More steps than a filter takes.
pub(super) fn taubin_steps(steps: usize) -> Result<Option<Filter>> {
    use crate::filter::{TAUBIN_LAMBDA, TAUBIN_MU};
    match steps {
        0 => Ok(None),
        n => Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, n).map(Some),
    }
}

/// The positions after smoothing the boundary curves of `mesh` with
/// `p.filter`, every interior and pinned vertex held fixed (see
/// [`BoundaryPresmoothing`]). A closed mesh comes back unchanged.
///
/// # Errors
/// A pin mask of the wrong length; a non-finite result.
///
/// # Examples
/// ```
/// use meshfilter::{mesh::geometry::boundary_length, shapes, Topology};
/// use meshfilter::denoise::{presmooth_boundary, BoundaryPresmoothing};
/// use meshfilter::filter::Filter;
/// let mesh = shapes::grid(8, 8);
/// let topology = Topology::new(&mesh);
/// let p = BoundaryPresmoothing::new(Filter::laplacian(0.5, 2)?);
/// let x = presmooth_boundary(&mesh, &topology, &p)?;
/// // A square's sides are already straight: only its corners round off.
/// assert!(boundary_length(&topology, &x) < boundary_length(&topology, mesh.positions()));
/// # Ok::<(), meshfilter::Error>(())
/// ```
pub fn presmooth_boundary(
    mesh: &Mesh,
    topology: &Topology,
    p: &BoundaryPresmoothing,
) -> Result<Vec<DVec3>> {
    let n = mesh.vertex_count();
    if !p.pinned.is_empty() && p.pinned.len() != n {
        return Err(Error::SizeMismatch {
            what: "pinned vertices",
            found: p.pinned.len(),
            expected: n,
        });
    }
    let boundary = topology.boundary_vertices();
    if !boundary.contains(&true) {
        return Ok(mesh.positions().to_vec());
    }
    let fixed = (0..n)
        .map(|v| !boundary[v] || p.pinned.get(v).copied().unwrap_or(false))
        .collect();
    let constraints = Constraints {
        fixed,
        ..Constraints::none()
    }
    .with_boundary(BoundaryMode::Curve);
    uniform(mesh, topology, &p.filter, &constraints)
}
