//! The vertex stars and boundary flags of `Topology` against a brute-force
//! computation, on every test mesh and on shuffled copies (so that both
//! star builders, the one-entry-per-corner one and the general one, are
//! checked on real data).

use meshfilter::{shapes, Mesh, Topology};
use meshfilter_testkit::{all_meshes, load};
use std::collections::{BTreeMap, BTreeSet};

/// Stars and boundary flags from the face edges, the slow obvious way.
fn brute_force(mesh: &Mesh) -> (Vec<Vec<u32>>, Vec<bool>) {
    let n = mesh.vertex_count();
    let mut stars = vec![BTreeSet::new(); n];
    let mut faces_per_edge: BTreeMap<(u32, u32), usize> = BTreeMap::new();
    for face in mesh.faces() {
        for k in 0..face.len() {
            let (a, b) = (face[k], face[(k + 1) % face.len()]);
            stars[a as usize].insert(b);
            stars[b as usize].insert(a);
            *faces_per_edge.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut boundary = vec![false; n];
    for (&(a, b), &count) in &faces_per_edge {
        if count == 1 {
            boundary[a as usize] = true;
            boundary[b as usize] = true;
        }
    }
    (
        stars.into_iter().map(|s| s.into_iter().collect()).collect(),
        boundary,
    )
}

#[test]
fn stars_and_boundary_match_brute_force_on_every_mesh() {
    let mut checked = 0;
    for name in all_meshes() {
        let mesh = load(&name);
        for (label, m) in [
            ("as stored", mesh.clone()),
            ("shuffled", shapes::shuffled(&mesh, 5)),
        ] {
            let t = Topology::new(&m);
            let (stars, boundary) = brute_force(&m);
            for (v, star) in stars.iter().enumerate() {
                assert_eq!(
                    t.stars().row(v),
                    star.as_slice(),
                    "{name} ({label}): star of {v}"
                );
            }
            assert_eq!(
                t.boundary_vertices(),
                boundary.as_slice(),
                "{name} ({label})"
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} meshes checked");
}
