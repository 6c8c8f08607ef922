//! The built-in shapes: closed, consistently oriented, outward, of the
//! sizes their parameters say (an integration test: the shapes are checked
//! with the geometry and topology the filters use, from outside the crate,
//! so that no module of the crate depends on another both ways).

use meshfilter::mesh::geometry::{edge_lengths, face_centroids, face_normals};
use meshfilter::shapes::{bumpy_patch, cube, grid, icosphere, torus};
use meshfilter::{Mesh, Topology};

fn outward(m: &Mesh) -> bool {
    face_normals(m)
        .iter()
        .zip(face_centroids(m))
        .all(|(n, c)| n.dot(c) > 0.0)
}

#[test]
fn shapes_are_closed_oriented_and_sized() {
    let t = torus(12, 8);
    let top = Topology::new(&t);
    assert_eq!(t.vertex_count(), 96);
    assert_eq!(top.euler_characteristic(), 0);
    assert!(top.is_closed() && top.inconsistently_oriented_edges().is_empty());
    let s = icosphere(2);
    assert_eq!(s.vertex_count(), 162);
    let top = Topology::new(&s);
    assert_eq!(top.euler_characteristic(), 2);
    assert!(outward(&s) && top.inconsistently_oriented_edges().is_empty());
    let c = cube();
    assert!(outward(&c));
    assert_eq!(Topology::new(&c).euler_characteristic(), 2);
    let g = grid(4, 3);
    let top = Topology::new(&g);
    assert_eq!(top.boundary_loops().node_count(), 1);
    assert_eq!(top.boundary_loops().row(0).len(), 10);
}

#[test]
fn bumpy_patch_is_an_upward_terrain_with_one_boundary() {
    let m = bumpy_patch(10);
    let t = Topology::new(&m);
    assert_eq!(t.boundary_loops().node_count(), 1);
    assert!(t.inconsistently_oriented_edges().is_empty());
    assert!(face_normals(&m).iter().all(|n| n.y > 0.0));
    let l = edge_lengths(&t, m.positions());
    let (lo, hi) = l
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(hi > 3.0 * lo, "irregular edge lengths: {lo}..{hi}");
}
