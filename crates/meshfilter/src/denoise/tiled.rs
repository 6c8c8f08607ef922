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
    if default_scale && (options.rounds > 1 || options.boundary_presmoothing.is_some()) {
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
    let presmoothing = options
        .boundary_presmoothing
        .as_ref()
        .map_or(0, |p| p.filter.step_count());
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
}

impl TileHalo {
    /// The calls of `tile_done` in [`denoise_tiled`] with `tiles` tiles on
    /// a mesh of `vertex_count` vertices (the total of a progress bar).
    pub fn tile_runs(&self, tiles: usize, vertex_count: usize) -> usize {
        tiles.clamp(1, vertex_count.max(1)) * self.passes * self.runs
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
            ..a
        });
    }
    if in_rounds(options)? {
        let run = RoundTiles::new(mesh, topology, options, 1)?;
        return Ok(TileHalo {
            depth: run.depth(),
            passes: options.rounds,
            runs: 1,
        });
    }
    Ok(TileHalo {
        depth: depth(options)?,
        passes: 1,
        runs: 1,
    })
}

/// True when `options` runs in passes of one round ([`rounds`]), false
/// when in one pass ([`TiledRun`]).
///
/// # Errors
/// As [`depth`] for the exact solve.
fn in_rounds(options: &DenoiseOptions) -> Result<bool> {
    if matches!(options.integration, Integration::Solve(_)) {
        return depth(options).map(|_| false);
    }
    Ok(depth(options).is_err())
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
    if let Some(wide) = scale::wide(options) {
        let mut done = 0;
        return scale::choosing_scale_with(mesh, topology, options, &wide, &mut |o| {
            let base = done;
            let out = RoundTiles::new(mesh, topology, o, tiles)?.run(&mut |k| {
                done = base + k;
                tile_done(done)
            })?;
            Ok(out)
        });
    }
    if in_rounds(options)? {
        return RoundTiles::new(mesh, topology, options, tiles)?.run(tile_done);
    }
    let run = TiledRun::new(mesh, topology, options, tiles)?;
    let mut parts = Vec::with_capacity(run.count());
    for k in 0..run.count() {
        crate::cancel::check()?;
        parts.push(run.tile(k)?);
        tile_done(k + 1);
    }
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
        let mut seen = vec![false; self.count()];
        for part in parts {
            let k = (0..self.count()).find(|&k| self.tiling.core(k).start == part.start);
            let fits = k.is_some_and(|k| {
                self.tiling.core(k).len() == part.positions.len()
                    && part.faces.len() == part.normals.len()
                    && part.faces.iter().all(|&f| (f as usize) < mesh.face_count())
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
            positions[self.tiling.core(k)].copy_from_slice(&part.positions);
            for (&f, &n) in part.faces.iter().zip(&part.normals) {
                normals[f as usize] = n;
            }
        }
        if let Some(k) = seen.iter().position(|&s| !s) {
            return Err(invalid(
                "tiles",
                format!("tile {k} of {} is missing", self.count()),
            ));
        }
        // ψ as the in-core run reports it when its start is the input
        // (one round, no pre-smoothing); NaN otherwise (not reported).
        let starts_from_input = options.rounds == 1 && options.boundary_presmoothing.is_none();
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
mod tests {
    use super::*;
    use crate::filter::Filter;
    use crate::laplacian::constraints::FaceConstraints;
    use crate::measure::noise::{add_noise, NoiseDirection};
    use crate::shapes;

    fn noisy_patch(n: usize, sigma: f64) -> (Mesh, Topology) {
        let clean = shapes::bumpy_patch(n);
        let t = Topology::new(&clean);
        let p = add_noise(&clean, &t, sigma, NoiseDirection::Random, None, 11).unwrap();
        let mesh = clean.with_positions(p).unwrap();
        let topology = Topology::new(&mesh);
        (mesh, topology)
    }

    fn bits(p: &[DVec3]) -> Vec<[u64; 3]> {
        p.iter().map(|v| v.to_array().map(f64::to_bits)).collect()
    }

    fn same_bits(
        mesh: &Mesh,
        topology: &Topology,
        options: &DenoiseOptions,
        tiles: usize,
    ) -> Denoised {
        let whole = denoise(mesh, topology, options, &mut |_, _| {}).unwrap();
        let mut done = 0;
        let tiled = denoise_tiled(mesh, topology, options, tiles, &mut |k| done = k).unwrap();
        let h = halo(mesh, topology, options).unwrap();
        assert_eq!(done, h.tile_runs(tiles, mesh.vertex_count()));
        assert_eq!(bits(&whole.positions), bits(&tiled.positions));
        assert_eq!(bits(&whole.normals), bits(&tiled.normals));
        whole
    }

    #[test]
    fn presets_in_tiles_give_the_whole_meshs_bits_repairs_included() {
        let (mesh, topology) = noisy_patch(48, 0.8);
        let organic = DenoiseOptions::organic(&mesh, &topology).unwrap();
        let whole = same_bits(&mesh, &topology, &organic, 6);
        // The orientation repair ran (and ran on the whole mesh).
        assert!(whole.restored.flipped_faces > 0, "{:?}", whole.restored);
        same_bits(&mesh, &topology, &DenoiseOptions::fig1(&topology), 7);
    }

    #[test]
    fn bilateral_rounds_presmoothing_and_every_mask_tile_exactly() {
        let (mesh, topology) = noisy_patch(40, 0.3);
        let creases: Vec<bool> = (0..topology.edges().len()).map(|e| e % 17 == 0).collect();
        let fixed_faces: Vec<usize> = (0..mesh.face_count()).step_by(97).collect();
        let (fixed, pinned) =
            crate::denoise::fixed_and_pinned(&topology, true, &[5, 300, 801]).unwrap();
        let mut o = DenoiseOptions::new(
            Filter::laplacian(0.5, 5).unwrap(),
            Filter::taubin(0.5, -0.53, 6).unwrap(),
        );
        o.normal_weights = NormalWeights::Bilateral {
            sigma_c: Some(0.04),
            sigma_s: 0.35,
        };
        o.neighbours = FaceNeighbours::Vertex;
        o.face_constraints = FaceConstraints::none()
            .with_fixed(mesh.face_count(), &fixed_faces)
            .unwrap()
            .with_creases(creases);
        o.fixed_vertices = fixed;
        o.boundary_presmoothing =
            Some(BoundaryPresmoothing::new(Filter::laplacian(0.5, 2).unwrap()).with_pinned(pinned));
        o.rounds = 2;
        o.integration = Integration::SunSteps;
        same_bits(&mesh, &topology, &o, 5);
        // The default spatial scale: measured on the whole mesh, one round.
        o.normal_weights = NormalWeights::Bilateral {
            sigma_c: None,
            sigma_s: 0.35,
        };
        o.rounds = 1;
        o.boundary_presmoothing = None;
        same_bits(&mesh, &topology, &o, 4);
        o.rounds = 2;
        assert!(depth(&o)
            .unwrap_err()
            .to_string()
            .contains("default spatial scale"));
    }

    #[test]
    fn the_exact_solve_is_refused_and_one_pass_schedules_refuse_guided_weights() {
        let solve = DenoiseOptions {
            integration: Integration::Solve(Default::default()),
            ..DenoiseOptions::default()
        };
        let (mesh, topology) = noisy_patch(12, 0.3);
        for e in [
            depth(&solve).unwrap_err(),
            halo(&mesh, &topology, &solve).unwrap_err(),
            denoise_tiled(&mesh, &topology, &solve, 3, &mut |_| {}).unwrap_err(),
        ] {
            assert!(e.to_string().contains("exact solve"), "{e}");
        }
        let e = depth(&DenoiseOptions::cad()).unwrap_err().to_string();
        assert!(e.contains("guided") && e.contains("one round"), "{e}");
        let d = depth(&DenoiseOptions::default()).unwrap();
        assert_eq!(d, 4 + 10 + 2 + 2);
    }

    #[test]
    fn guided_filtering_in_rounds_of_tiles_gives_the_whole_meshs_bits() {
        let (mesh, topology) = noisy_patch(36, 0.4);
        // The reference's scale (a radius neighbourhood), three rounds.
        let mut guided = DenoiseOptions::guided();
        guided.rounds = 3;
        let h = halo(&mesh, &topology, &guided).unwrap();
        assert_eq!((h.passes, h.runs), (3, 1));
        let mut calls = 0;
        let whole = denoise(&mesh, &topology, &guided, &mut |_, _| {}).unwrap();
        let tiled = denoise_tiled(&mesh, &topology, &guided, 5, &mut |k| calls = k).unwrap();
        assert_eq!(calls, h.tile_runs(5, mesh.vertex_count()));
        assert_eq!(bits(&whole.positions), bits(&tiled.positions));
        assert_eq!(bits(&whole.normals), bits(&tiled.normals));
        assert!(
            (whole.psi_after - tiled.psi_after).abs() <= 1e-9 * whole.psi_after.abs(),
            "{} {}",
            whole.psi_after,
            tiled.psi_after
        );
        // Guided over vertex neighbours, creases cut, a fixed face.
        let mut o = DenoiseOptions::guided();
        o.rounds = 2;
        o.neighbours = FaceNeighbours::Vertex;
        let creases: Vec<bool> = (0..topology.edges().len()).map(|e| e % 13 == 0).collect();
        o.face_constraints = FaceConstraints::none()
            .with_fixed(mesh.face_count(), &[7, 400])
            .unwrap()
            .with_creases(creases);
        same_bits(&mesh, &topology, &o, 4);
        // Bilateral at the default scale over several rounds: the scale is
        // the whole mesh's, every round.
        let mut b = DenoiseOptions::new(
            Filter::laplacian(0.5, 3).unwrap(),
            Filter::laplacian(0.5, 4).unwrap(),
        );
        b.normal_weights = NormalWeights::Bilateral {
            sigma_c: None,
            sigma_s: 0.35,
        };
        b.rounds = 3;
        assert_eq!(halo(&mesh, &topology, &b).unwrap().passes, 3);
        same_bits(&mesh, &topology, &b, 6);
    }

    #[test]
    fn the_cad_preset_in_tiles_chooses_its_scale_and_repairs_as_in_one_piece() {
        let (mesh, topology) = noisy_patch(32, 0.8);
        let cad = DenoiseOptions::cad();
        let whole = denoise(&mesh, &topology, &cad, &mut |_, _| {}).unwrap();
        let mut calls = 0;
        let tiled = denoise_tiled(&mesh, &topology, &cad, 3, &mut |k| calls = k).unwrap();
        let h = halo(&mesh, &topology, &cad).unwrap();
        assert_eq!((h.passes, h.runs), (cad.rounds, 2));
        assert_eq!(calls, h.tile_runs(3, mesh.vertex_count()));
        assert_eq!(bits(&whole.positions), bits(&tiled.positions));
        assert_eq!(bits(&whole.normals), bits(&tiled.normals));
        assert_eq!(whole.scale, tiled.scale);
        assert_eq!(whole.restored, tiled.restored);
    }
}
