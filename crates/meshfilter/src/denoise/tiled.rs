//! [`denoise`] tile by tile ([`crate::mesh::tiles`]): the same result, bit
//! for bit, with the filter's working memory (operators, neighbourhoods,
//! buffers) that of one tile at a time.
//!
//! A schedule runs in tiles when each of its steps reads a bounded
//! neighbourhood: normal steps over the dual graph (uniform, area or
//! bilateral weights; edge or vertex neighbours, not a radius), vertex steps
//! (the anisotropic Laplacian or Sun et al.'s update), boundary
//! pre-smoothing, any number of rounds (with a bilateral scale given, not
//! the default one: a mean over the whole mesh, recomputed every round). A normal step reaches one vertex
//! ring further per step (a face's neighbours share a corner with it), a
//! face's own corners one ring beyond its nearest one, so a round needs
//! `normal steps + vertex steps + 2` rings and the halo is that times the
//! rounds, plus the pre-smoothing's steps and two rings of margin
//! ([`depth`]). Not in tiles: the exact solve (one linear system over the
//! whole mesh), guided weights (patches and radius neighbourhoods, whose
//! reach is not counted yet) and the choice of scale.
//!
//! What a schedule takes from the whole mesh is handed to each tile: the
//! masks of fixed vertices and faces, pinned vertices and crease edges,
//! gathered for the tile's vertices, faces and edges; the bilateral
//! spatial scale, measured on the whole mesh. The repair of faces the
//! filter turned over ([`DenoiseOptions::keep_orientation`]) runs once,
//! on the whole mesh, after the tiles: its passes spread from the faces
//! they fix, a reach no halo bounds, and on the whole mesh it is the
//! in-core repair itself.

use super::{denoise, BoundaryPresmoothing, DenoiseOptions, Denoised};
use crate::error::{invalid, Result};
use crate::integrate::{psi, Integration};
use crate::laplacian::sphere::{mean_adjacent_centroid_distance, FaceNeighbours, NormalWeights};
use crate::mesh::geometry::face_centroids_into;
use crate::mesh::tiles::{Tile, Tiling};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;

/// Rings of halo `options` needs for its tiles to give the whole mesh's
/// bits (see the module docs).
///
/// # Errors
/// [`crate::Error::InvalidParameter`] naming what does not run in tiles.
pub fn depth(options: &DenoiseOptions) -> Result<usize> {
    let refuse = |what: &str| {
        Err(invalid(
            "tiles",
            format!("{what} does not run in tiles; run it on the whole mesh"),
        ))
    };
    if matches!(options.normal_weights, NormalWeights::Guided { .. }) || options.choose_scale {
        return refuse("guided filtering (--preset cad)");
    }
    if matches!(options.integration, Integration::Solve(_)) {
        return refuse("the exact solve (one system over the whole mesh)");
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

/// [`denoise`] on `mesh` in `tiles` tiles (see the module docs);
/// `tile_done(k)` is called after each of the tiles, `k` of them done.
/// `topology` is the whole mesh's: the crease mask, the bilateral scale
/// and the orientation repair read it.
///
/// # Errors
/// As [`depth`] and [`denoise`].
pub fn denoise_tiled(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    tiles: usize,
    tile_done: &mut dyn FnMut(usize),
) -> Result<Denoised> {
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
        // A face belongs to the tile of its first corner: at no distance
        // from that core, its filtered normal is exact there.
        let (mut faces, mut normals) = (Vec::new(), Vec::new());
        for (local, &f) in tile.faces.iter().enumerate() {
            if tile
                .core
                .contains(&(self.mesh.face(f as usize)[0] as usize))
            {
                faces.push(f);
                normals.push(d.normals[local]);
            }
        }
        Ok(TilePart {
            start: tile.core.start,
            positions: d.positions[tile.core_local()].to_vec(),
            faces,
            normals,
        })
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
        assert_eq!(done, tiles);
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
    fn schedules_that_read_the_whole_mesh_are_refused_by_name() {
        for (o, what) in [
            (DenoiseOptions::cad(), "guided"),
            (
                DenoiseOptions {
                    integration: Integration::Solve(Default::default()),
                    ..DenoiseOptions::default()
                },
                "exact solve",
            ),
        ] {
            let e = depth(&o).unwrap_err().to_string();
            assert!(e.contains(what), "{e}");
        }
        let d = depth(&DenoiseOptions::default()).unwrap();
        assert_eq!(d, 4 + 10 + 2 + 2);
    }
}
