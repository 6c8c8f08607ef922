//! The Fourier view on real meshes: spectra, Lanczos, integrability.

use glam::DVec3;
use meshfilter::laplacian::EdgeCost;
use meshfilter::mesh::geometry::face_normals;
use meshfilter::spectral::{
    dense_eigen, integrability_singular_values, lanczos, End, SymmetricMatrix, DENSE_LIMIT,
};
use meshfilter::Topology;
use meshfilter_testkit::{load, models};

#[test]
fn uniform_spectra_lie_in_0_2_with_one_zero_per_component() {
    let mut checked = 0;
    for name in models() {
        let mesh = load(&name);
        if mesh.vertex_count() > DENSE_LIMIT {
            continue;
        }
        let topology = Topology::new(&mesh);
        // The dense solve costs n³: above 3,000 vertices only the meshes
        // of several components (the teapot's four) add to what is checked.
        if mesh.vertex_count() > 3000 && topology.component_count() == 1 {
            continue;
        }
        let k = SymmetricMatrix::isotropic(&mesh, &topology, EdgeCost::Uniform, &[]).unwrap();
        let (s, _) = dense_eigen(&k, false).unwrap();
        assert!(
            s.iter().all(|&x| (-1e-12..=2.0 + 1e-12).contains(&x)),
            "{name}: {:?}..{:?}",
            s.first(),
            s.last()
        );
        let zeros = s.iter().filter(|&&x| x.abs() < 1e-9).count();
        assert_eq!(zeros, topology.component_count(), "{name}");
        checked += 1;
    }
    assert!(checked >= 11, "{checked}");
}

#[test]
fn lanczos_matches_dense_on_a_real_mesh() {
    let mesh = load("models/decimated-knight.off");
    let topology = Topology::new(&mesh);
    for cost in [EdgeCost::Fujiwara, EdgeCost::Cotangent] {
        let k = SymmetricMatrix::isotropic(&mesh, &topology, cost, topology.boundary_vertices())
            .unwrap();
        let (dense, _) = dense_eigen(&k, false).unwrap();
        for end in [End::Lowest, End::Highest] {
            let r = lanczos(&k, 6, end, 1e-11, 502).unwrap();
            let reference = match end {
                End::Lowest => &dense[..6],
                End::Highest => &dense[dense.len() - 6..],
            };
            for (a, b) in r.values.iter().zip(reference) {
                assert!(
                    (a - b).abs() < 1e-8,
                    "{cost:?} {end:?}: {a} vs {b} ({} iterations)",
                    r.iterations
                );
            }
        }
    }
}

#[test]
fn real_normals_are_integrable_and_random_ones_are_not() {
    let mesh = load("models/decimated-knight.off");
    let relative = |normals: &[DVec3]| {
        let s = integrability_singular_values(&mesh, normals).unwrap();
        s[s.len() - 4] / s[0]
    };
    let own = relative(&face_normals(&mesh));
    let random: Vec<DVec3> = (0..mesh.face_count())
        .map(|f| {
            let t = f as f64;
            DVec3::new(
                (t * 12.9898).sin(),
                (t * 78.233).cos(),
                (t * 3.71).sin() + 0.1,
            )
            .normalize()
        })
        .collect();
    let rand = relative(&random);
    eprintln!("knight: fourth smallest / largest singular value: own normals {own:.2e}, random {rand:.2e}");
    assert!(own <= 1e-10);
    assert!(rand > 1e-3);
}
