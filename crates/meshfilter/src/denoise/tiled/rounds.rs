//! Tiles that exchange their positions after every round: how schedules
//! whose rounds read more than a few rings, or a mean over the whole mesh
//! as it moves, run in tiles with the whole mesh's bits.
//!
//! Guided filtering (`--preset cad`: 20 rounds of one guided normal step
//! and 10 vertex steps) reaches, in one normal step, every face of a
//! radius neighbourhood (up to [`radius_reach`] steps through faces
//! sharing a vertex) and, through the guidance normals, two steps beyond
//! each of them (the most consistent patch around a face of its own
//! patch). A halo covering all its rounds would be hundreds of rings
//! deep. Instead the tiles run one round at a time: every tile runs the
//! round from the whole mesh's positions at the round's start, its core
//! is kept, and the next round starts from the cores put together. The
//! halo is one round's dependency cone ([`round_depth`]), and what a round
//! takes from the whole mesh is measured on it and handed to every tile:
//! the spatial kernel's unit (the mean distance between adjacent face
//! centroids as the mesh moves, every round) and the radius's unit (on
//! the mesh the run starts from). Neighbourhoods and patches come from
//! that starting mesh, as in one piece ([`super::super::one_round`]).
//!
//! The boundary pre-smoothing runs first on the whole mesh (it moves only
//! boundary curves), and the repair of turned faces last, as in
//! [`super`].

use super::{for_tile, owned_part, put_together, Pass, PassRunner, TilePart};
use crate::denoise::{check_rounds, one_round, DenoiseOptions, Denoised};
use crate::error::Result;
use crate::integrate::psi;
use crate::laplacian::guidance::radius_reach;
use crate::laplacian::ring::vertex_ring_graph;
use crate::laplacian::sphere::{
    mean_adjacent_centroid_distance, FaceNeighbours, NormalWeights, WholeMeshUnits,
};
use crate::mesh::geometry::{face_centroids, face_centroids_of};
use crate::mesh::tiles::Tiling;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;
use std::borrow::Cow;

/// A denoise whose tiles exchange their positions after every round.
#[derive(Debug)]
pub(super) struct RoundTiles<'a> {
    input: &'a Mesh,
    topology: &'a Topology,
    options: &'a DenoiseOptions,
    /// The mesh the rounds start from: the input, its boundary curves
    /// pre-smoothed when the options ask.
    start: Cow<'a, Mesh>,
    /// One round of `options`: no pre-smoothing, no repair.
    inner: DenoiseOptions,
    /// The radius neighbourhoods' unit, measured on `start`.
    radius_unit: Option<f64>,
    /// True when the spatial kernel's unit is a mean over the moving mesh.
    spatial_unit: bool,
    tiling: Tiling<'a>,
}

/// Rings of halo one round of `options` needs when its radius
/// neighbourhoods reach `reach` steps through faces sharing a vertex
/// (1 for edge and vertex neighbours), and the radius's unit measured on
/// `start` (for a radius neighbourhood).
fn round_halo(start: &Mesh, topology: &Topology, options: &DenoiseOptions) -> (usize, Option<f64>) {
    let (reach, unit) = match options.neighbours {
        FaceNeighbours::Radius(r) => {
            let centroids = face_centroids(start);
            let unit = mean_adjacent_centroid_distance(topology, &centroids);
            let creases = &options.face_constraints.creases;
            let cut = |e: usize| creases.get(e).copied().unwrap_or(false);
            let ring = vertex_ring_graph(topology, &cut);
            (radius_reach(&ring, &centroids, r * unit), Some(unit))
        }
        FaceNeighbours::Edge | FaceNeighbours::Vertex => (1, None),
    };
    (round_depth(options, reach), unit)
}

/// Rings of halo for one round (see the module docs): a face's normal
/// after a step reads the faces `reach` steps away and, guided, the
/// guidance of each, two steps beyond; each step through faces sharing a
/// vertex is at most one ring further. Then a vertex step reads one ring,
/// the faces' corners one ring more, and two rings of margin, as a round
/// of [`super::depth`].
fn round_depth(options: &DenoiseOptions, reach: usize) -> usize {
    let guidance = match options.normal_weights {
        NormalWeights::Guided { .. } => 2,
        _ => 0,
    };
    let normal = options.normal_filter.step_count() * (reach.max(1) + guidance);
    normal + options.vertex_filter.step_count() + 2 + 2
}

/// True when the spatial kernel of `options` takes its unit from the
/// mesh as it moves: guided weights (σ_s of that unit) and bilateral
/// weights at the default scale.
fn spatial_unit_moves(options: &DenoiseOptions) -> bool {
    matches!(
        options.normal_weights,
        NormalWeights::Guided { .. } | NormalWeights::Bilateral { sigma_c: None, .. }
    )
}

impl<'a> RoundTiles<'a> {
    /// The run of `options` on `mesh` in `tiles` tiles, its halo measured
    /// on the mesh, or as `pass` gives it (a tile's task of a distributed
    /// run, which does not measure it again).
    ///
    /// # Errors
    /// As [`crate::denoise::denoise`] (the rounds, the pre-smoothing).
    pub(super) fn new(
        mesh: &'a Mesh,
        topology: &'a Topology,
        options: &'a DenoiseOptions,
        tiles: usize,
        pass: Option<&Pass>,
    ) -> Result<Self> {
        check_rounds(options)?;
        let start = options.presmoothed(mesh, topology)?;
        let (depth, radius_unit) = match pass {
            Some(p) => (p.depth, p.radius_unit),
            None => round_halo(&start, topology, options),
        };
        let mut inner = options.clone();
        inner.keep_orientation = false;
        inner.boundary_presmoothing = None;
        inner.presmooth = None;
        inner.rounds = 1;
        Ok(Self {
            input: mesh,
            topology,
            options,
            start,
            inner,
            radius_unit,
            spatial_unit: spatial_unit_moves(options),
            tiling: Tiling::new(mesh, topology, tiles, depth),
        })
    }

    /// Rings of halo around each core.
    pub(super) fn depth(&self) -> usize {
        self.tiling.depth()
    }

    /// Tile `k` of the round `pass`, which starts from the whole mesh's
    /// `now`.
    pub(super) fn tile_round(&self, k: usize, now: &[DVec3], pass: &Pass) -> Result<TilePart> {
        let tile = self.tiling.tile(&self.start, k)?;
        let tile_topology = Topology::new(&tile.mesh);
        let o = for_tile(&self.inner, &tile, self.topology, &tile_topology);
        let at_round = tile
            .mesh
            .with_positions(tile.vertices.iter().map(|&v| now[v as usize]).collect())?;
        let units = WholeMeshUnits {
            radius: pass.radius_unit,
            spatial: pass.spatial_unit,
        };
        let (positions, normals) = one_round(&tile.mesh, &at_round, &tile_topology, &o, units)?;
        Ok(owned_part(&tile, self.input, &positions, &normals))
    }

    /// The whole run: every round a pass over the tiles made by `runner`,
    /// then the repair on the whole mesh when the options ask for it.
    ///
    /// # Errors
    /// As [`crate::denoise::denoise`], and what `runner` returns.
    pub(super) fn run(&self, runner: &mut PassRunner<'_>) -> Result<Denoised> {
        let (nv, nf) = (self.input.vertex_count(), self.input.face_count());
        let mut now = self.start.positions().to_vec();
        let mut round_start = Vec::new();
        let mut normals = vec![DVec3::NAN; nf];
        for round in 0..self.options.rounds {
            let spatial_unit = self.spatial_unit.then(|| {
                let centroids = face_centroids_of(&self.start, &now);
                mean_adjacent_centroid_distance(self.topology, &centroids)
            });
            let pass = Pass {
                depth: self.depth(),
                round: Some(round),
                radius_unit: self.radius_unit,
                spatial_unit,
            };
            let parts = runner(self.options, &pass, &now, &|k| {
                self.tile_round(k, &now, &pass)
            })?;
            let mut next = vec![DVec3::NAN; nv];
            put_together(&self.tiling, &parts, &mut next, &mut normals)?;
            round_start = std::mem::replace(&mut now, next);
        }
        // ψ of the last round against its own filtered normals, as in one
        // piece.
        let mut out = Denoised {
            psi_before: psi(self.topology, &normals, &round_start),
            psi_after: psi(self.topology, &normals, &now),
            positions: now,
            restored: Default::default(),
            normals,
            solve: None,
            scale: None,
        };
        if self.options.keep_orientation {
            out.keep_orientation(self.input, self.topology);
        }
        Ok(out)
    }
}
