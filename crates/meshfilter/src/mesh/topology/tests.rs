//! Tests of the topology: hand-made meshes, both star builders, analyses.

use super::stars::{stars_from_face_neighbours, stars_from_next_vertices, CornerChunks};
use super::*;
use glam::DVec3;

fn grid_positions(n: usize) -> Vec<DVec3> {
    (0..n * n)
        .map(|i| DVec3::new((i % n) as f64, (i / n) as f64, 0.0))
        .collect()
}

#[test]
fn two_triangles_square() {
    let m = Mesh::from_faces(grid_positions(2), &[[0u32, 1, 3], [0, 3, 2]]).unwrap();
    let t = Topology::new(&m);
    assert_eq!(t.edges().len(), 5);
    assert_eq!(t.edge_kind_counts(), (4, 1, 0));
    assert_eq!(t.stars().row(0), &[1, 2, 3]);
    assert_eq!(t.stars().row(1), &[0, 3]);
    assert_eq!(t.dual_graph().row(0), &[1]);
    assert_eq!(t.boundary_loops().node_count(), 1);
    assert_eq!(t.boundary_loops().row(0).len(), 4);
    assert_eq!(t.closed_loops(), &[true]);
    assert_eq!(t.component_count(), 1);
    assert_eq!(t.euler_characteristic(), 1);
    assert!(t.non_manifold_vertices().is_empty());
    assert!(t.inconsistently_oriented_edges().is_empty());
    assert_eq!(t.find_edge(3, 0), Some(t.find_edge(0, 3).unwrap()));
    assert_eq!(t.find_edge(1, 2), None);
}

#[test]
fn tetrahedron_is_closed_sphere() {
    let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
    let m = Mesh::from_faces(p, &[[0u32, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]).unwrap();
    let t = Topology::new(&m);
    assert!(t.is_closed());
    assert_eq!(t.euler_characteristic(), 2);
    assert_eq!(t.edge_kind_counts(), (0, 6, 0));
    assert!(t.inconsistently_oriented_edges().is_empty());
    assert_eq!(t.boundary_loops().node_count(), 0);
}

#[test]
fn bowtie_and_singular_edge_are_reported() {
    // Two triangles sharing only vertex 0: a bow-tie.
    let p = vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::Y,
        -DVec3::X,
        -DVec3::Y,
        DVec3::Z,
    ];
    let m = Mesh::from_faces(p.clone(), &[[0u32, 1, 2], [0, 3, 4]]).unwrap();
    let t = Topology::new(&m);
    assert_eq!(t.non_manifold_vertices(), &[0]);
    assert_eq!(t.component_count(), 1);
    // Three triangles on edge (0,1).
    let m = Mesh::from_faces(p, &[[0u32, 1, 2], [1, 0, 4], [0, 1, 5]]).unwrap();
    let t = Topology::new(&m);
    assert_eq!(t.edge_kind_counts().2, 1);
    assert_eq!(t.non_manifold_vertices(), &[0, 1]);
    assert!(t.dual_graph().row(0).is_empty());
}

#[test]
fn flipped_face_is_inconsistent() {
    let m = Mesh::from_faces(grid_positions(2), &[[0u32, 1, 3], [0, 2, 3]]).unwrap();
    let t = Topology::new(&m);
    assert_eq!(t.inconsistently_oriented_edges().len(), 1);
}

#[test]
fn isolated_vertex_has_no_component() {
    let mut p = grid_positions(2);
    p.push(DVec3::splat(9.0));
    let m = Mesh::from_faces(p, &[[0u32, 1, 3]]).unwrap();
    let t = Topology::new(&m);
    assert_eq!(t.component_count(), 1);
    assert_eq!(t.vertex_component()[2], NO_COMPONENT);
    assert_eq!(t.referenced_vertex_count(), 3);
}

fn scrambled_mesh(mesh: &Mesh) -> bool {
    let (offsets, corners) = mesh.shared_faces();
    scrambled(&offsets, &corners)
}

/// The one-entry-per-corner stars equal the general ones wherever they
/// apply (closed and open, triangles and polygons, in any order,
/// several chunks), and give up on what they do not handle.
#[test]
fn next_vertex_stars_equal_face_neighbour_stars() {
    use crate::shapes;
    let p = grid_positions(3);
    let bowtie = Mesh::from_faces(p.clone(), &[[0u32, 1, 4], [4, 7, 8]]).unwrap();
    let singular = Mesh::from_faces(p.clone(), &[[0u32, 1, 4], [1, 0, 3], [0, 1, 5]]).unwrap();
    // Edge 4 → 0 in both faces.
    let flipped = Mesh::from_faces(p.clone(), &[[0u32, 1, 4], [0, 3, 4]]).unwrap();
    // Vertices 2, 5, 6, 7, 8 in no face.
    let isolated = Mesh::from_faces(p.clone(), &[[0u32, 1, 4], [0, 4, 3]]).unwrap();
    let polygons = Mesh::from_faces(p, &[vec![0u32, 1, 4, 3], vec![1, 2, 5, 8, 7, 4]]).unwrap();
    let cases: Vec<(&str, Mesh, bool)> = vec![
        ("torus", shapes::torus(300, 250), true),
        (
            "shuffled torus",
            shapes::shuffled(&shapes::torus(300, 250), 1),
            true,
        ),
        ("grid", shapes::grid(300, 250), true),
        (
            "shuffled grid",
            shapes::shuffled(&shapes::grid(300, 250), 2),
            true,
        ),
        ("icosphere", shapes::icosphere(3), true),
        ("cube", shapes::cube(), true),
        ("polygons", polygons, true),
        ("isolated vertices", isolated, true),
        ("bowtie", bowtie, false),
        ("singular edge", singular, false),
        ("flipped face", flipped, false),
    ];
    assert!(!scrambled_mesh(&shapes::torus(1000, 300)));
    assert!(scrambled_mesh(&shapes::shuffled(
        &shapes::torus(1000, 300),
        3
    )));
    for (name, mesh, fast) in cases {
        let (offsets, corners) = mesh.shared_faces();
        let chunks = CornerChunks::new(mesh.vertex_count(), &offsets, &corners);
        let general = stars_from_face_neighbours(&chunks);
        match stars_from_next_vertices(&chunks) {
            Some(got) => {
                assert!(fast, "{name}: expected the general path");
                assert_eq!(got.0, general.0, "{name}: stars");
                assert_eq!(got.1, general.1, "{name}: boundary");
                assert_eq!(got.2, general.2, "{name}: far entries");
            }
            None => assert!(!fast, "{name}: expected the fast path"),
        }
    }
}

/// A fan whose hub has more corners than the fast builder scans goes the
/// general way, with the same stars, and its build stays linear.
#[test]
fn a_fan_beyond_the_scanned_rows_has_the_same_stars() {
    let n = 2000;
    let m = crate::shapes::fan(n);
    let (o, c) = m.shared_faces();
    let chunks = CornerChunks::new(m.vertex_count(), &o, &c);
    assert!(stars_from_next_vertices(&chunks).is_none());
    let t = Topology::new(&m);
    assert_eq!(t.stars().row(0).len(), n);
    assert_eq!(t.stars().row(1), &[0, 2, n as u32]);
    assert!(!t.is_closed());
}
