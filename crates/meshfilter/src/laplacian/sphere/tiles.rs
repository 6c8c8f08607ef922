//! The sphere filter (face normals alone, `meshfilter normals`) tile by
//! tile ([`crate::mesh::tiles`]): the same bits as on the whole mesh, with
//! the operator's working memory (neighbourhoods, patches, weights) that of
//! one tile at a time.
//!
//! A normal step reads, for face i, its neighbours: faces sharing an edge
//! or a vertex (one vertex ring further out), or the faces of its radius
//! neighbourhood (as many steps through faces sharing a vertex as the
//! search takes on the whole mesh, [`guidance::radius_reach`]); guided
//! weights also read each neighbour's guidance, from the patches of the
//! faces around it (two steps beyond). So after `s` steps a face's normal
//! depends only on faces within `s · (reach + guidance)` rings of it, and
//! a halo that deep (plus a margin) makes every face of a tile's core
//! exact: its rows, weights and the values they read are the whole mesh's,
//! summed in the same order (a tile keeps the whole mesh's order).
//!
//! What the weights take from the whole mesh is measured once on it and
//! handed to every tile: the unit of a radius neighbourhood and of the
//! spatial kernel (the mean distance between adjacent centroids, for the
//! guided σ_s and the default bilateral scale), the fixed faces (with the
//! boundary's, when the caller fixed them) and the crease edges. A face
//! belongs to the tile of its first corner.

use super::{guidance, mean_adjacent_centroid_distance, FaceNeighbours, NormalWeights};
use super::{SphereLaplacian, WholeMeshUnits};
use crate::error::Result;
use crate::filter::smooth::{apply_filter, LoopOptions};
use crate::filter::Filter;
use crate::laplacian::constraints::FaceConstraints;
use crate::laplacian::ring::vertex_ring_graph;
use crate::mesh::geometry::{face_centroids, face_normals};
use crate::mesh::tiles::Tiling;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;

/// The filtered normals of a tiled run and how it was tiled.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct TiledNormals {
    /// One filtered unit normal per face of the whole mesh.
    pub normals: Vec<DVec3>,
    /// Tiles run.
    pub tiles: usize,
    /// Rings of halo around each tile's core.
    pub depth: usize,
}

/// What a sphere operator is built from besides the mesh
/// ([`SphereLaplacian::new`]'s other arguments), for a run in tiles.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereSetup {
    /// The weights of the neighbours.
    pub weights: NormalWeights,
    /// Which faces are neighbours.
    pub neighbours: FaceNeighbours,
    /// The whole mesh's fixed faces and crease edges.
    pub constraints: FaceConstraints,
}

/// Filters the face normals of `mesh` with `filter` and the sphere
/// operator of `setup`, in `tiles` tiles, one at a time, calling
/// `tile_done` after each with the number done and the count: the same
/// bits as [`SphereLaplacian::new`] and [`apply_filter`] on the whole mesh
/// (see the module header).
///
/// # Errors
/// As [`SphereLaplacian::new`] and [`apply_filter`].
pub fn filter_normals_tiled(
    mesh: &Mesh,
    topology: &Topology,
    setup: &SphereSetup,
    filter: &Filter,
    tiles: usize,
    tile_done: &mut dyn FnMut(usize, usize),
) -> Result<TiledNormals> {
    let SphereSetup {
        weights,
        neighbours,
        ref constraints,
    } = *setup;
    // The masks checked against the whole mesh (a tile gathers from them);
    // σ and the radius are checked by the first tile's operator.
    super::check_mask("fixed-face mask", &constraints.fixed, mesh.face_count())?;
    super::check_mask(
        "crease-edge mask",
        &constraints.creases,
        topology.edges().len(),
    )?;
    // The whole mesh's unit, measured only for the weights that take it.
    let radius = matches!(neighbours, FaceNeighbours::Radius(_));
    let spatial = matches!(
        weights,
        NormalWeights::Guided { .. } | NormalWeights::Bilateral { sigma_c: None, .. }
    );
    let centroids = (radius || spatial).then(|| face_centroids(mesh));
    let unit = centroids
        .as_ref()
        .map(|c| mean_adjacent_centroid_distance(topology, c));
    let units = WholeMeshUnits {
        radius: unit.filter(|_| radius),
        spatial: unit.filter(|_| spatial),
    };
    let reach = match (neighbours, &centroids, unit) {
        (FaceNeighbours::Radius(r), Some(c), Some(unit)) => {
            let creases = &constraints.creases;
            let cut = |e: usize| creases.get(e).copied().unwrap_or(false);
            let ring = vertex_ring_graph(topology, &cut);
            guidance::radius_reach(&ring, c, r * unit).max(1)
        }
        _ => 1,
    };
    let guided = if matches!(weights, NormalWeights::Guided { .. }) {
        2
    } else {
        0
    };
    let depth = filter.step_count() * (reach + guided) + 2;
    let tiling = Tiling::new(mesh, topology, tiles, depth);
    let mut normals = vec![DVec3::ZERO; mesh.face_count()];
    for k in 0..tiling.count() {
        crate::cancel::check()?;
        let tile = tiling.tile(mesh, k)?;
        let tile_topology = Topology::new(&tile.mesh);
        let c = FaceConstraints {
            fixed: tile.face_mask(&constraints.fixed),
            creases: tile.edge_mask(&constraints.creases, topology, &tile_topology),
        };
        let mut op = SphereLaplacian::build(
            &tile.mesh,
            &tile_topology,
            weights,
            neighbours,
            &c,
            true,
            units,
        )?;
        let mut n = face_normals(&tile.mesh);
        apply_filter(&mut op, &mut n, filter, LoopOptions::default(), &mut |_| {})?;
        for (local, &f) in tile.faces.iter().enumerate() {
            if tile.core.contains(&(mesh.face(f as usize)[0] as usize)) {
                normals[f as usize] = n[local];
            }
        }
        tile_done(k + 1, tiling.count());
    }
    Ok(TiledNormals {
        normals,
        tiles: tiling.count(),
        depth,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    fn whole(
        mesh: &Mesh,
        t: &Topology,
        w: NormalWeights,
        nb: FaceNeighbours,
        c: &FaceConstraints,
        filter: &Filter,
    ) -> Vec<DVec3> {
        let mut op = SphereLaplacian::new(mesh, t, w, nb, c).unwrap();
        let mut n = face_normals(mesh);
        apply_filter(&mut op, &mut n, filter, LoopOptions::default(), &mut |_| {}).unwrap();
        n
    }

    fn setup(w: NormalWeights, nb: FaceNeighbours, c: &FaceConstraints) -> SphereSetup {
        SphereSetup {
            weights: w,
            neighbours: nb,
            constraints: c.clone(),
        }
    }

    fn bits(n: &[DVec3]) -> Vec<[u64; 3]> {
        n.iter()
            .map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
            .collect()
    }

    fn noisy_torus() -> Mesh {
        let mesh = shapes::torus(48, 24);
        let t = Topology::new(&mesh);
        let p = crate::measure::noise::add_noise(
            &mesh,
            &t,
            0.3,
            crate::measure::noise::NoiseDirection::Normal,
            None,
            5,
        )
        .unwrap();
        mesh.with_positions(p).unwrap()
    }

    #[test]
    fn every_weight_mode_gives_the_whole_mesh_s_bits_in_tiles() {
        let mesh = noisy_torus();
        let t = Topology::new(&mesh);
        // A crease ring and a fixed face, gathered for each tile.
        let creases: Vec<bool> = t
            .edges()
            .iter()
            .map(|&[a, b]| a % 48 == 0 && b % 48 == 0)
            .collect();
        let mut fixed = vec![false; mesh.face_count()];
        fixed[100] = true;
        let c = FaceConstraints { fixed, creases };
        let modes = [
            (NormalWeights::Uniform, FaceNeighbours::Edge),
            (NormalWeights::Area, FaceNeighbours::Vertex),
            (
                NormalWeights::Bilateral {
                    sigma_c: None,
                    sigma_s: 0.35,
                },
                FaceNeighbours::Vertex,
            ),
            (
                NormalWeights::Guided {
                    sigma_s: 1.0,
                    sigma_r: 0.35,
                },
                FaceNeighbours::Radius(2.0),
            ),
        ];
        let filter = Filter::laplacian(0.5, 3).unwrap();
        for (w, nb) in modes {
            let want = whole(&mesh, &t, w, nb, &c, &filter);
            for tiles in [2, 5] {
                let got = filter_normals_tiled(
                    &mesh,
                    &t,
                    &setup(w, nb, &c),
                    &filter,
                    tiles,
                    &mut |_, _| {},
                )
                .unwrap();
                assert_eq!(got.tiles, tiles);
                assert_eq!(
                    bits(&got.normals),
                    bits(&want),
                    "{w:?} {nb:?} in {tiles} tiles"
                );
            }
        }
    }

    #[test]
    fn a_boundary_and_a_high_valence_vertex_keep_their_bits() {
        // A fan of 300 faces: one boundary loop around one vertex of
        // valence 300 (its rings windowed).
        let mesh = shapes::fan(300);
        let t = Topology::new(&mesh);
        let c = FaceConstraints::none().with_boundary_fixed(&t);
        let filter = Filter::taubin(0.5, -0.53, 4).unwrap();
        let w = NormalWeights::Uniform;
        for nb in [FaceNeighbours::Edge, FaceNeighbours::Vertex] {
            let want = whole(&mesh, &t, w, nb, &c, &filter);
            let got =
                filter_normals_tiled(&mesh, &t, &setup(w, nb, &c), &filter, 4, &mut |_, _| {})
                    .unwrap();
            assert_eq!(bits(&got.normals), bits(&want), "{nb:?}");
        }
    }
}
