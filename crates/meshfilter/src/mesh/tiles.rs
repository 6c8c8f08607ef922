//! Tiles of a mesh with halos deep enough for a filter to give, on each
//! tile's own vertices, the same bits as on the whole mesh.
//!
//! A filter of `n` steps of a vertex Laplacian reads, for vertex `i`, only
//! the vertices within `n` rings of it: a step's row `i` reads the star of
//! `i` (its incident faces, their corners), and `n` steps compose `n`
//! stars. A tile is therefore a contiguous range of vertex indices (its
//! *core*; in a renumbered mesh, a compact region of space) plus a *halo*:
//! every face incident to a vertex within `depth − 1` rings of the core,
//! and those faces' vertices (within `depth` rings). By induction on the
//! steps, after `s ≤ depth` steps every vertex within `depth − s` rings of
//! the core has its true value: its star is complete in the tile, so its
//! row (weights, boundary flag, constraints) is the whole mesh's, and it
//! reads neighbours one ring further out, which were right one step
//! before. With `depth ≥ n` the core is exact.
//!
//! Exact here means bit-identical, not close: the tile's vertices and
//! faces keep the order they have in the whole mesh (local index increases
//! with global index), so every star lists its neighbours in the same
//! order, every sum is formed in the same order, and the core's results
//! are the same `f64`s. Vertices at the halo's outer edge have truncated
//! stars (they look like boundary vertices to the tile); their values are
//! wrong and are never used.
//!
//! Values a filter takes from the whole mesh rather than from a star are
//! given to each tile by its caller: Fujiwara weights' shortest length
//! ([`crate::laplacian::IsotropicLaplacian::with_length_floor`]), and the
//! indices of fixed vertices and crease edges, mapped with [`Tile::local`].
//!
//! The denoise schedules tile the same way (tested for `fig1` and
//! `organic`): a normal step over the dual graph reaches one ring further
//! per step, so their depth is normal steps + vertex steps + a margin for
//! the faces' corners and the orientation repair (docs/DESIGN.md §8).
//!
//! The halos are found by a breadth-first search over the faces incident
//! to each vertex, the whole mesh's [`Topology::vertex_faces`].

use crate::error::MeshError;
use crate::mesh::graph::Csr;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;
use std::ops::Range;

/// The split of a mesh's vertices into tiles, and the faces of each vertex
/// the halos are grown over.
#[derive(Debug, Clone)]
pub struct Tiling<'t> {
    cores: Vec<Range<usize>>,
    depth: usize,
    /// The faces of each vertex, increasing.
    vertex_faces: &'t Csr,
}

/// One tile: a mesh of the core's vertices and its halo (see the module
/// docs), and where its vertices are in the whole mesh.
#[derive(Debug, Clone)]
pub struct Tile {
    /// The tile's mesh: vertices and faces in the whole mesh's order.
    pub mesh: Mesh,
    /// The whole mesh's index of each of the tile's vertices (increasing).
    pub vertices: Vec<u32>,
    /// The whole mesh's index of each of the tile's faces (increasing).
    pub faces: Vec<u32>,
    /// The core: whole-mesh vertex indices whose results this tile gives.
    pub core: Range<usize>,
}

impl<'t> Tiling<'t> {
    /// `count` tiles of about equal vertex counts (contiguous index
    /// ranges; at least one, at most one per vertex) of `mesh`, whose
    /// topology is `topology`, with halos `depth` rings deep.
    pub fn new(mesh: &Mesh, topology: &'t Topology, count: usize, depth: usize) -> Self {
        let n = mesh.vertex_count();
        let count = count.clamp(1, n.max(1));
        let cores = (0..count)
            .map(|k| n * k / count..n * (k + 1) / count)
            .collect();
        Self {
            cores,
            depth,
            vertex_faces: topology.vertex_faces(),
        }
    }

    /// Number of tiles.
    pub fn count(&self) -> usize {
        self.cores.len()
    }

    /// Rings of halo around each core.
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// The core of tile `k` (whole-mesh vertex indices).
    pub fn core(&self, k: usize) -> Range<usize> {
        self.cores[k].clone()
    }

    /// Tile `k` of `mesh` (the mesh this tiling was made from).
    ///
    /// # Errors
    /// A [`MeshError`] if the tile's mesh cannot be built (it cannot: its
    /// faces are faces of a valid mesh).
    pub fn tile(&self, mesh: &Mesh, k: usize) -> Result<Tile, MeshError> {
        let core = self.core(k);
        let n = mesh.vertex_count();
        // Reached vertices and included faces, by breadth-first rings.
        let mut reached = vec![false; n];
        let mut included = vec![false; mesh.face_count()];
        let mut vertices: Vec<u32> = core.clone().map(|v| v as u32).collect();
        for v in core.clone() {
            reached[v] = true;
        }
        let mut faces = Vec::new();
        let mut frontier = 0..vertices.len();
        for _ in 0..self.depth {
            let end = vertices.len();
            for i in frontier.clone() {
                let v = vertices[i] as usize;
                for &f in self.vertex_faces.row(v) {
                    if std::mem::replace(&mut included[f as usize], true) {
                        continue;
                    }
                    faces.push(f);
                    for &u in mesh.face(f as usize) {
                        if !std::mem::replace(&mut reached[u as usize], true) {
                            vertices.push(u);
                        }
                    }
                }
            }
            frontier = end..vertices.len();
            if frontier.is_empty() {
                break;
            }
        }
        vertices.sort_unstable();
        faces.sort_unstable();
        // Whole-mesh index → tile index, for the reached vertices only.
        let mut local = vec![u32::MAX; n];
        for (i, &v) in vertices.iter().enumerate() {
            local[v as usize] = i as u32;
        }
        let positions: Vec<DVec3> = vertices
            .iter()
            .map(|&v| mesh.positions()[v as usize])
            .collect();
        let mut face_offsets = Vec::with_capacity(faces.len() + 1);
        let mut corners = Vec::new();
        face_offsets.push(0u32);
        for &f in &faces {
            corners.extend(mesh.face(f as usize).iter().map(|&v| local[v as usize]));
            face_offsets.push(corners.len() as u32);
        }
        let mesh = Mesh::new(positions, face_offsets, corners)?;
        Ok(Tile {
            mesh,
            vertices,
            faces,
            core,
        })
    }
}

impl Tile {
    /// The tile's index of whole-mesh vertex `v`, when the tile holds it.
    pub fn local(&self, v: usize) -> Option<usize> {
        self.vertices.binary_search(&(v as u32)).ok()
    }

    /// The tile's indices of its core vertices (a contiguous range: the
    /// core is a range of whole-mesh indices and the order is kept).
    pub fn core_local(&self) -> Range<usize> {
        let start = self
            .vertices
            .partition_point(|&v| (v as usize) < self.core.start);
        start..start + self.core.len()
    }

    /// A whole-mesh per-vertex mask (empty: none) for the tile's vertices.
    pub fn vertex_mask(&self, whole: &[bool]) -> Vec<bool> {
        gather_mask(whole, &self.vertices)
    }

    /// A whole-mesh per-face mask (empty: none) for the tile's faces.
    pub fn face_mask(&self, whole: &[bool]) -> Vec<bool> {
        gather_mask(whole, &self.faces)
    }

    /// A per-edge mask of the whole mesh (by edge id of `topology`;
    /// empty: none) for the edges of the tile (by edge id of
    /// `tile_topology`, the topology of [`Tile::mesh`]).
    pub fn edge_mask(
        &self,
        whole: &[bool],
        topology: &Topology,
        tile_topology: &Topology,
    ) -> Vec<bool> {
        if whole.is_empty() {
            return Vec::new();
        }
        tile_topology
            .edges()
            .iter()
            .map(|&[a, b]| {
                let (a, b) = (self.vertices[a as usize], self.vertices[b as usize]);
                topology.find_edge(a, b).is_some_and(|e| whole[e as usize])
            })
            .collect()
    }

    /// Copies the core's values of `local` (one per tile vertex) into
    /// `whole` (one per whole-mesh vertex).
    pub fn scatter_core<T: Copy>(&self, local: &[T], whole: &mut [T]) {
        let range = self.core_local();
        whole[self.core.clone()].copy_from_slice(&local[range]);
    }
}

/// `whole[i]` for each `i` of `ids` (empty when `whole` is).
fn gather_mask(whole: &[bool], ids: &[u32]) -> Vec<bool> {
    match whole.is_empty() {
        true => Vec::new(),
        false => ids.iter().map(|&i| whole[i as usize]).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::denoise::{denoise, DenoiseOptions};
    use crate::filter::smooth::{filtered, LoopOptions};
    use crate::filter::{Filter, Window};
    use crate::laplacian::constraints::{BoundaryMode, Constraints};
    use crate::laplacian::isotropic::fujiwara_length_floor;
    use crate::laplacian::{EdgeCost, IsotropicLaplacian};
    use crate::measure::noise::{add_noise, NoiseDirection};
    use crate::mesh::reorder::Reordering;
    use crate::mesh::topology::Topology;
    use crate::shapes;

    /// `filter` on `mesh` with `cost` weights, `boundary`, the vertices
    /// `fixed` (whole-mesh indices) held.
    fn smooth(
        mesh: &Mesh,
        filter: &Filter,
        cost: EdgeCost,
        nonlinear: bool,
        boundary: BoundaryMode,
        fixed: &[usize],
        floor: f64,
    ) -> Vec<DVec3> {
        let topology = Topology::new(mesh);
        let constraints = Constraints::none()
            .with_boundary(boundary)
            .with_fixed(mesh.vertex_count(), fixed)
            .unwrap();
        let mut op = IsotropicLaplacian::new(mesh, &topology, cost, &constraints)
            .unwrap()
            .with_nonlinear(nonlinear)
            .with_length_floor(floor);
        filtered(
            &mut op,
            mesh.positions(),
            filter,
            LoopOptions::default(),
            &mut |_| {},
        )
        .unwrap()
    }

    /// The same run tile by tile, `count` tiles `depth` rings deep.
    fn smooth_tiled(
        mesh: &Mesh,
        (count, depth): (usize, usize),
        filter: &Filter,
        cost: EdgeCost,
        nonlinear: bool,
        boundary: BoundaryMode,
        fixed: &[usize],
    ) -> Vec<DVec3> {
        let whole_topology = Topology::new(mesh);
        let tiling = Tiling::new(mesh, &whole_topology, count, depth);
        let floor = fujiwara_length_floor(mesh);
        let mut out = vec![DVec3::NAN; mesh.vertex_count()];
        for k in 0..tiling.count() {
            let tile = tiling.tile(mesh, k).unwrap();
            let local: Vec<usize> = fixed.iter().filter_map(|&v| tile.local(v)).collect();
            let y = smooth(&tile.mesh, filter, cost, nonlinear, boundary, &local, floor);
            tile.scatter_core(&y, &mut out);
        }
        out
    }

    fn bits(p: &[DVec3]) -> Vec<[u64; 3]> {
        p.iter().map(|v| v.to_array().map(f64::to_bits)).collect()
    }

    #[test]
    fn tiles_give_the_whole_meshs_bits_for_every_weight_boundary_and_filter() {
        let patch = shapes::bumpy_patch(41);
        let filters = [
            Filter::taubin(0.6307, -0.6732, 10).unwrap(),
            Filter::laplacian(0.5, 7).unwrap(),
            Filter::windowed_sinc(0.1, 12, Window::Nuttall).unwrap(),
        ];
        let fixed = [0, 77, 500, 1200, 1680];
        for filter in &filters {
            let depth = filter.step_count();
            for cost in [EdgeCost::Uniform, EdgeCost::Fujiwara, EdgeCost::Cotangent] {
                for boundary in [
                    BoundaryMode::Free,
                    BoundaryMode::Fixed,
                    BoundaryMode::Project,
                    BoundaryMode::Curve,
                ] {
                    let nonlinear = cost != EdgeCost::Uniform && filter.step_count() == 7;
                    let floor = fujiwara_length_floor(&patch);
                    let whole = smooth(&patch, filter, cost, nonlinear, boundary, &fixed, floor);
                    let tiled = smooth_tiled(
                        &patch,
                        (6, depth),
                        filter,
                        cost,
                        nonlinear,
                        boundary,
                        &fixed,
                    );
                    assert_eq!(bits(&whole), bits(&tiled), "{cost:?} {boundary:?}");
                }
            }
        }
    }

    #[test]
    fn a_halo_one_ring_short_of_the_steps_is_not_exact() {
        let patch = shapes::bumpy_patch(41);
        let filter = Filter::taubin(0.6307, -0.6732, 10).unwrap();
        let args = (EdgeCost::Uniform, false, BoundaryMode::Free);
        let whole = smooth(&patch, &filter, args.0, args.1, args.2, &[], 1e-300);
        let short = smooth_tiled(&patch, (6, 9), &filter, args.0, args.1, args.2, &[]);
        assert_ne!(bits(&whole), bits(&short));
        let exact = smooth_tiled(&patch, (6, 10), &filter, args.0, args.1, args.2, &[]);
        assert_eq!(bits(&whole), bits(&exact));
    }

    #[test]
    fn renumbered_closed_and_high_valence_meshes_tile_exactly() {
        let torus = shapes::shuffled(&shapes::torus(90, 40), 7);
        let (torus, _) = Reordering::spatial(&torus);
        let fan = shapes::fan(3000);
        let filter = Filter::taubin(0.6307, -0.6732, 10).unwrap();
        for mesh in [&torus, &fan] {
            let floor = fujiwara_length_floor(mesh);
            let whole = smooth(
                mesh,
                &filter,
                EdgeCost::Cotangent,
                false,
                BoundaryMode::Free,
                &[],
                floor,
            );
            for count in [1, 2, 9] {
                let tiled = smooth_tiled(
                    mesh,
                    (count, 10),
                    &filter,
                    EdgeCost::Cotangent,
                    false,
                    BoundaryMode::Free,
                    &[],
                );
                assert_eq!(bits(&whole), bits(&tiled), "{count} tiles");
            }
        }
    }

    #[test]
    fn the_tiles_cores_cover_every_vertex_once_and_halos_stop_at_depth() {
        let patch = shapes::bumpy_patch(21);
        let topology = Topology::new(&patch);
        let tiling = Tiling::new(&patch, &topology, 4, 2);
        let mut seen = vec![0; patch.vertex_count()];
        for k in 0..tiling.count() {
            let tile = tiling.tile(&patch, k).unwrap();
            for v in tile.core.clone() {
                seen[v] += 1;
            }
            assert!(tile.vertices.windows(2).all(|w| w[0] < w[1]));
            assert_eq!(tile.core_local().len(), tile.core.len());
            // A patch of 21 × 21: a core of about 5 rows, 2 rings each side.
            assert!(tile.vertices.len() <= tile.core.len() + 4 * 21 + 21);
        }
        assert!(seen.iter().all(|&s| s == 1));
        assert_eq!(
            Tiling::new(&patch, &topology, 10_000, 1).count(),
            patch.vertex_count()
        );
    }

    /// `options` for a tile: the whole mesh's per-vertex and per-face
    /// masks gathered for the tile's vertices and faces.
    fn options_for(whole: &DenoiseOptions, tile: &Tile) -> DenoiseOptions {
        let mut o = whole.clone();
        o.fixed_vertices = tile.vertex_mask(&whole.fixed_vertices);
        o.face_constraints.fixed = tile.face_mask(&whole.face_constraints.fixed);
        o
    }

    #[test]
    fn denoising_tiles_deep_enough_for_both_phases_give_the_whole_meshs_bits() {
        let clean = shapes::bumpy_patch(45);
        let topology = Topology::new(&clean);
        let noisy = add_noise(&clean, &topology, 0.3, NoiseDirection::Random, None, 3).unwrap();
        let mesh = clean.with_positions(noisy).unwrap();
        let topology = Topology::new(&mesh);
        for options in [
            DenoiseOptions::fig1(&topology),
            DenoiseOptions::organic(&mesh, &topology).unwrap(),
        ] {
            let whole = denoise(&mesh, &topology, &options, &mut |_, _| {}).unwrap();
            // Normal steps over the dual graph, vertex steps, two rings
            // for the faces' own corners, and the orientation repair's.
            let depth = options.normal_filter.step_count() + options.vertex_filter.step_count() + 6;
            let tiling = Tiling::new(&mesh, &topology, 5, depth);
            let mut out = vec![DVec3::NAN; mesh.vertex_count()];
            for k in 0..tiling.count() {
                let tile = tiling.tile(&mesh, k).unwrap();
                let t = Topology::new(&tile.mesh);
                let o = options_for(&options, &tile);
                let y = denoise(&tile.mesh, &t, &o, &mut |_, _| {}).unwrap();
                tile.scatter_core(&y.positions, &mut out);
            }
            assert_eq!(bits(&whole.positions), bits(&out));
        }
    }
}
