//! Taubin smoothing of the whole mesh before phase 1 (the knob
//! `presmooth_steps`, off by default).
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

use crate::error::Result;
use crate::filter::smooth::{filtered, LoopOptions};
use crate::filter::Filter;
use crate::laplacian::constraints::Constraints;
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
    let mut op = IsotropicLaplacian::new(mesh, topology, EdgeCost::Uniform, &constraints)?;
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
