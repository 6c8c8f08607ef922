//! [`denoise`] tile by tile ([`crate::mesh::tiles`]): the same result, bit
//! for bit, with the filter's working memory (operators, neighbourhoods,
//! buffers) that of one tile at a time.
//!
//! A schedule runs in one pass over the tiles when each of its steps reads
//! a bounded neighbourhood: normal steps over the dual graph (uniform, area
//! or bilateral weights; edge or vertex neighbours, not a radius), vertex
//! steps (the anisotropic Laplacian or Sun et al.'s update), boundary
//! pre-smoothing, any number of rounds (with a bilateral scale given, not
//! the default one: a mean over the whole mesh, recomputed every round). A
//! normal step reaches one vertex ring further per step (a face's
//! neighbours share a corner with it), a face's own corners one ring
//! beyond its nearest one, so a round needs `normal steps + vertex steps +
//! 2` rings and the halo is that times the rounds, plus the pre-smoothing's
//! steps and two rings of margin ([`depth`]).
//!
//! Guided weights (`--preset cad`), radius neighbourhoods and the default
//! bilateral scale over several rounds run instead in passes of one round
//! each, the tiles exchanging their positions between rounds (`rounds`):
//! their reach per round is wide and what they take from the whole mesh
//! changes every round. The cad preset's choice of scale runs both scales
//! so, or judges a large mesh on its sample as in one piece. Not in tiles:
//! the exact solve (one linear system over the whole mesh).
//!
//! What a schedule takes from the whole mesh is handed to each tile: the
//! masks of fixed vertices and faces, pinned vertices and crease edges,
//! gathered for the tile's vertices, faces and edges; the bilateral
//! spatial scale, measured on the whole mesh. The repair of faces the
//! filter turned over ([`DenoiseOptions::keep_orientation`]) runs once,
//! on the whole mesh, after the tiles: its passes spread from the faces
//! they fix, a reach no halo bounds, and on the whole mesh it is the
//! in-core repair itself.

mod rounds;

use super::{denoise, scale, BoundaryPresmoothing, DenoiseOptions, Denoised};
use crate::error::{invalid, Result};
use crate::filter::Filter;
use crate::integrate::{psi, Integration};
use crate::laplacian::sphere::{mean_adjacent_centroid_distance, FaceNeighbours, NormalWeights};
use crate::mesh::geometry::face_centroids_into;
use crate::mesh::tiles::{Tile, Tiling};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;
use rounds::RoundTiles;

/// Rings of halo `options` needs for its tiles to give the whole mesh's
/// bits in one pass, each tile running the whole schedule (see the module
/// docs): what [`TiledRun`] runs.
///
/// # Errors
/// [`crate::Error::InvalidParameter`] naming what does not run in one
/// pass.
pub fn depth(options: &DenoiseOptions) -> Result<usize> {
    if matches!(options.integration, Integration::Solve(_)) {
        return Err(invalid(
            "tiles",
            "the exact solve (one system over the whole mesh) does not run in tiles; run it on \
             the whole mesh"
                .to_string(),
        ));
    }
    let refuse = |what: &str| {
        Err(invalid(
            "tiles",
            format!(
                "{what} runs in tiles only in passes of one round, the tiles exchanging their \
                 positions after each (meshfilter denoise --tiles), not in one pass of one task \
                 per tile"
            ),
        ))
    };
    if matches!(options.normal_weights, NormalWeights::Guided { .. }) || options.choose_scale {
        return refuse("guided filtering (--preset cad)");
    }
    let default_scale = matches!(
        options.normal_weights,
        NormalWeights::Bilateral { sigma_c: None, .. }
    );
    let presmoothed = options.boundary_presmoothing.is_some() || options.presmooth.is_some();
    if default_scale && (options.rounds > 1 || presmoothed) {
        // The default spatial scale is a mean over the whole mesh as it
        // moves: it would have to be exchanged between tiles every round.
        return refuse(
            "bilateral weights at the default spatial scale over several rounds or after \
             pre-smoothing",
        );
    }
    if matches!(options.neighbours, FaceNeighbours::Radius(_)) {
        return refuse("a radius neighbourhood of faces");
    }
    let round = options.normal_filter.step_count() + options.vertex_filter.step_count() + 2;
    // Each pre-smoothing step (of the boundary, then of the whole mesh)
    // reads one ring further.
    let presmoothing = options
        .boundary_presmoothing
        .as_ref()
        .map_or(0, |p| p.filter.step_count())
        + options.presmooth.as_ref().map_or(0, Filter::step_count);
    Ok(options.rounds * round + presmoothing + 2)
}

/// How a schedule runs in tiles on a mesh ([`halo`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct TileHalo {
    /// Rings of halo around each core (the deepest of the runs).
    pub depth: usize,
    /// Passes over the tiles in one run: 1 when each tile runs the whole
    /// schedule, else its rounds (the tiles exchange their positions after
    /// each).
    pub passes: usize,
    /// Runs of the schedule: 2 when the cad preset's choice of scale runs
    /// both scales in tiles (a mesh it judges whole), else 1.
    pub runs: usize,
    /// Passes over the tiles in all (at most, for a plan that may stop
    /// short: [`crate::denoise::Plan::tile_halo`]).
    pub all_passes: usize,
}

impl TileHalo {
    /// The calls of `tile_done` in [`denoise_tiled`] with `tiles` tiles on
    /// a mesh of `vertex_count` vertices (the total of a progress bar).
    pub fn tile_runs(&self, tiles: usize, vertex_count: usize) -> usize {
        tiles.clamp(1, vertex_count.max(1)) * self.all_passes
    }
}

/// How `options` runs in tiles on `mesh` (see the module docs).
///
/// # Errors
/// [`crate::Error::InvalidParameter`] for the exact solve, which does not
/// run in tiles, and as [`denoise`].
pub fn halo(mesh: &Mesh, topology: &Topology, options: &DenoiseOptions) -> Result<TileHalo> {
    if let Some(wide) = scale::wide(options) {
        let standard = scale::at_standard_scale(options);
        let (a, b) = (
            halo(mesh, topology, &standard)?,
            halo(mesh, topology, &wide)?,
        );
        let runs = if mesh.face_count() > super::AUTO_SAMPLE_ABOVE {
            1
        } else {
            2
        };
        return Ok(TileHalo {
            depth: a.depth.max(b.depth),
            runs,
            all_passes: runs * a.passes.max(b.passes),
            ..a
        });
    }
    if in_rounds(options)? {
        let run = RoundTiles::new(mesh, topology, options, 1, None)?;
        return Ok(TileHalo {
            depth: run.depth(),
            passes: options.rounds,
            runs: 1,
            all_passes: options.rounds,
        });
    }
    Ok(TileHalo {
        depth: depth(options)?,
        passes: 1,
        runs: 1,
        all_passes: 1,
    })
}

/// True when `options` runs in passes of one round ([`rounds`]), false
/// when in one pass ([`TiledRun`]).
///
/// # Errors
/// As [`depth`] for the exact solve.
fn in_rounds(options: &DenoiseOptions) -> Result<bool> {
    match depth(options) {
        Ok(_) => Ok(false),
        Err(e) if matches!(options.integration, Integration::Solve(_)) => Err(e),
        Err(_) => Ok(true),
    }
}

/// One pass over the tiles of a run: what every tile computes from, the
/// same for each (a distributed run sends it to every tile's task with
/// the whole mesh's positions; [`tile_of_pass`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct Pass {
    /// Rings of halo around each core.
    pub depth: usize,
    /// `None`: the whole schedule in one pass, every tile from the input;
    /// `Some(r)`: round `r`, every tile from the positions given.
    pub round: Option<usize>,
    /// The radius neighbourhoods' unit, measured on the whole mesh the run
    /// starts from (rounds with a radius neighbourhood).
    pub radius_unit: Option<f64>,
    /// The spatial kernel's unit for this round, measured on the whole
    /// mesh at the round's start (guided weights, the default bilateral
    /// scale).
    pub spatial_unit: Option<f64>,
}

/// Computes every tile's part of one pass of the run of `options` (in
/// any order), from the whole mesh's positions at the pass's start: one
/// tile after the other with the last argument, which computes tile `k`
/// of this pass here from the run already set up ([`denoise_tiled`]), or
/// each as a task of a distributed engine calling [`tile_of_pass`].
pub type PassRunner<'r> =
    dyn FnMut(&DenoiseOptions, &Pass, &[DVec3], &LocalTile<'_>) -> Result<Vec<TilePart>> + 'r;

/// Tile `k` of a pass, computed from the run already set up.
pub type LocalTile<'t> = dyn Fn(usize) -> Result<TilePart> + 't;

/// Tile `k` of `tiles` of `pass` of the run of `options` on `mesh`, from
/// the whole mesh's `positions` at the pass's start (ignored by a one-pass
/// run): what a [`PassRunner`] computes for each tile.
///
/// # Errors
/// As [`denoise`]; [`crate::Error::InvalidParameter`] for a pass that does
/// not fit the run (positions of another mesh).
pub fn tile_of_pass(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    tiles: usize,
    pass: &Pass,
    positions: &[DVec3],
    k: usize,
) -> Result<TilePart> {
    match pass.round {
        None => TiledRun::new(mesh, topology, options, tiles)?.tile(k),
        Some(_) => {
            if positions.len() != mesh.vertex_count() {
                return Err(invalid(
                    "tiles",
                    format!(
                        "a pass from {} positions on a mesh of {} vertices",
                        positions.len(),
                        mesh.vertex_count()
                    ),
                ));
            }
            RoundTiles::new(mesh, topology, options, tiles, Some(pass))?
                .tile_round(k, positions, pass)
        }
    }
}

/// [`denoise`] on `mesh` in `tiles` tiles (see the module docs);
/// `tile_done(k)` is called after each tile, `k` of them done over every
/// pass and run ([`TileHalo::tile_runs`] in all). `topology` is the whole
/// mesh's: the crease mask, the whole mesh's units and the orientation
/// repair read it.
///
/// # Errors
/// As [`halo`] and [`denoise`].
pub fn denoise_tiled(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    tiles: usize,
    tile_done: &mut dyn FnMut(usize),
) -> Result<Denoised> {
    let mut done = 0;
    let count = tiles.clamp(1, mesh.vertex_count().max(1));
    denoise_tiled_with(mesh, topology, options, tiles, &mut |_, _, _, tile| {
        (0..count)
            .map(|k| {
                crate::cancel::check()?;
                let part = tile(k)?;
                done += 1;
                tile_done(done);
                Ok(part)
            })
            .collect()
    })
}

/// [`denoise_tiled`] with every pass over the tiles made by `runner` (for
/// a distributed engine: each tile's part a task of its own): the choice
/// of scale, the rounds, the assembly and the repair run here.
///
/// # Errors
/// As [`denoise_tiled`], and what `runner` returns.
pub fn denoise_tiled_with(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    tiles: usize,
    runner: &mut PassRunner<'_>,
) -> Result<Denoised> {
    match scale::wide(options) {
        Some(wide) => scale::choosing_scale_with(mesh, topology, options, &wide, &mut |o| {
            run_at_scale(mesh, topology, o, tiles, runner)
        }),
        None => run_at_scale(mesh, topology, options, tiles, runner),
    }
}

/// One run of `options` (no choice of scale) in tiles, its passes made by
/// `runner`.
fn run_at_scale(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    tiles: usize,
    runner: &mut PassRunner<'_>,
) -> Result<Denoised> {
    if in_rounds(options)? {
        return RoundTiles::new(mesh, topology, options, tiles, None)?.run(runner);
    }
    let run = TiledRun::new(mesh, topology, options, tiles)?;
    let pass = Pass {
        depth: run.depth(),
        round: None,
        radius_unit: None,
        spatial_unit: None,
    };
    let parts = runner(options, &pass, &[], &|k| run.tile(k))?;
    run.assemble(&parts)
}

/// A denoise in tiles, one tile at a time or each on its own worker: the
/// tiling and the schedule every tile runs ([`TiledRun::tile`]), and the
/// whole result put together from the tiles' parts
/// ([`TiledRun::assemble`]). Any process that builds a `TiledRun` from the
/// same mesh and options builds the same one, so the tiles of one run can
/// be computed by different processes.
#[derive(Debug)]
pub struct TiledRun<'a> {
    mesh: &'a Mesh,
    topology: &'a Topology,
    options: &'a DenoiseOptions,
    /// `options` without the repair, with the whole mesh's bilateral scale.
    inner: DenoiseOptions,
    tiling: Tiling<'a>,
}

/// What one tile gives: its core's positions and the filtered normals of
/// the faces it owns (those whose first corner is in its core).
#[derive(Debug, Clone, PartialEq)]
pub struct TilePart {
    /// The first vertex of the core.
    pub start: usize,
    /// The core's positions, from vertex `start` on.
    pub positions: Vec<DVec3>,
    /// The faces the tile owns, increasing.
    pub faces: Vec<u32>,
    /// Their filtered normals.
    pub normals: Vec<DVec3>,
}

impl<'a> TiledRun<'a> {
    /// The run of `options` on `mesh` in `tiles` tiles.
    ///
    /// # Errors
    /// As [`depth`].
    pub fn new(
        mesh: &'a Mesh,
        topology: &'a Topology,
        options: &'a DenoiseOptions,
        tiles: usize,
    ) -> Result<Self> {
        let depth = depth(options)?;
        let mut inner = options.clone();
        inner.keep_orientation = false;
        if let NormalWeights::Bilateral {
            sigma_c: sigma_c @ None,
            ..
        } = &mut inner.normal_weights
        {
            let mut centroids = Vec::new();
            face_centroids_into(mesh, &mut centroids);
            *sigma_c = Some(mean_adjacent_centroid_distance(topology, &centroids));
        }
        Ok(Self {
            mesh,
            topology,
            options,
            inner,
            tiling: Tiling::new(mesh, topology, tiles, depth),
        })
    }

    /// Number of tiles.
    pub fn count(&self) -> usize {
        self.tiling.count()
    }

    /// Rings of halo around each core.
    pub fn depth(&self) -> usize {
        self.tiling.depth()
    }

    /// Tile `k` denoised.
    ///
    /// # Errors
    /// As [`denoise`].
    pub fn tile(&self, k: usize) -> Result<TilePart> {
        let tile = self.tiling.tile(self.mesh, k)?;
        let tile_topology = Topology::new(&tile.mesh);
        let o = for_tile(&self.inner, &tile, self.topology, &tile_topology);
        let d = denoise(&tile.mesh, &tile_topology, &o, &mut |_, _| {})?;
        Ok(owned_part(&tile, self.mesh, &d.positions, &d.normals))
    }

    /// The whole result from every tile's part (in any order), the
    /// orientation repair run on it when the options ask for it.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] when the parts are not one of
    /// each tile of this run.
    pub fn assemble(&self, parts: &[TilePart]) -> Result<Denoised> {
        let (mesh, topology, options) = (self.mesh, self.topology, self.options);
        let mut positions = vec![DVec3::NAN; mesh.vertex_count()];
        let mut normals = vec![DVec3::NAN; mesh.face_count()];
        put_together(&self.tiling, parts, &mut positions, &mut normals)?;
        // ψ as the in-core run reports it when its start is the input
        // (one round, no pre-smoothing); NaN otherwise (not reported).
        let starts_from_input = options.rounds == 1
            && options.boundary_presmoothing.is_none()
            && options.presmooth.is_none();
        let (psi_before, psi_after) = match starts_from_input {
            true => (
                psi(topology, &normals, mesh.positions()),
                psi(topology, &normals, &positions),
            ),
            false => (f64::NAN, f64::NAN),
        };
        let mut out = Denoised {
            positions,
            restored: Default::default(),
            normals,
            psi_before,
            psi_after,
            solve: None,
            scale: None,
        };
        if options.keep_orientation {
            out.keep_orientation(mesh, topology);
        }
        Ok(out)
    }
}

/// Every tile's part (in any order) put into the whole mesh's
/// `positions` and face `normals`.
///
/// # Errors
/// [`crate::Error::InvalidParameter`] when the parts are not one of each
/// tile of `tiling`.
fn put_together(
    tiling: &Tiling,
    parts: &[TilePart],
    positions: &mut [DVec3],
    normals: &mut [DVec3],
) -> Result<()> {
    let mut seen = vec![false; tiling.count()];
    for part in parts {
        let k = (0..tiling.count()).find(|&k| tiling.core(k).start == part.start);
        let fits = k.is_some_and(|k| {
            tiling.core(k).len() == part.positions.len()
                && part.faces.len() == part.normals.len()
                && part.faces.iter().all(|&f| (f as usize) < normals.len())
        });
        let Some(k) = k.filter(|_| fits) else {
            return Err(invalid(
                "tiles",
                format!(
                    "a part starting at vertex {} is not a tile of this run",
                    part.start
                ),
            ));
        };
        seen[k] = true;
        positions[tiling.core(k)].copy_from_slice(&part.positions);
        for (&f, &n) in part.faces.iter().zip(&part.normals) {
            normals[f as usize] = n;
        }
    }
    match seen.iter().position(|&s| !s) {
        Some(k) => Err(invalid(
            "tiles",
            format!("tile {k} of {} is missing", tiling.count()),
        )),
        None => Ok(()),
    }
}

/// What `tile` gives from its results (`positions` per tile vertex,
/// `normals` per tile face): its core's positions and the normals of the
/// faces it owns. A face belongs to the tile of its first corner (in
/// `mesh`, the whole mesh): at no distance from that core, its filtered
/// normal is exact there.
fn owned_part(tile: &Tile, mesh: &Mesh, positions: &[DVec3], normals: &[DVec3]) -> TilePart {
    let (mut faces, mut owned) = (Vec::new(), Vec::new());
    for (local, &f) in tile.faces.iter().enumerate() {
        if tile.core.contains(&(mesh.face(f as usize)[0] as usize)) {
            faces.push(f);
            owned.push(normals[local]);
        }
    }
    TilePart {
        start: tile.core.start,
        positions: positions[tile.core_local()].to_vec(),
        faces,
        normals: owned,
    }
}

/// `options` with the whole mesh's masks gathered for `tile`.
fn for_tile(
    options: &DenoiseOptions,
    tile: &Tile,
    topology: &Topology,
    tile_topology: &Topology,
) -> DenoiseOptions {
    let mut o = options.clone();
    o.fixed_vertices = tile.vertex_mask(&options.fixed_vertices);
    let faces = &options.face_constraints;
    o.face_constraints.fixed = tile.face_mask(&faces.fixed);
    o.face_constraints.creases = tile.edge_mask(&faces.creases, topology, tile_topology);
    if let Some(p) = &options.boundary_presmoothing {
        o.boundary_presmoothing = Some(
            BoundaryPresmoothing::new(p.filter.clone()).with_pinned(tile.vertex_mask(&p.pinned)),
        );
    }
    o
}

#[cfg(test)]
mod tests;
