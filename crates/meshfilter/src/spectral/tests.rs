//! Unit tests of [`super`].

use super::*;

fn cycle(n: usize) -> Csr {
    Csr::from_pairs(n, || {
        (0..n as u32)
            .flat_map(move |i| [(i, (i + 1) % n as u32), (i, (i + n as u32 - 1) % n as u32)])
    })
}

#[test]
fn cycle_graph_matches_the_analytic_spectrum() {
    for n in [5, 12, 31] {
        let g = cycle(n);
        let k = SymmetricMatrix::from_graph(&g, &vec![1.0; g.nnz()], &[]).unwrap();
        let (s, _) = dense_eigen(&k, false).unwrap();
        let mut expected: Vec<f64> = (0..n)
            .map(|j| 1.0 - (std::f64::consts::TAU * j as f64 / n as f64).cos())
            .collect();
        expected.sort_by(f64::total_cmp);
        for (a, b) in s.iter().zip(&expected) {
            assert!((a - b).abs() < 1e-12, "n = {n}: {a} vs {b}");
        }
    }
}

#[test]
fn lanczos_matches_dense_on_both_ends() {
    // Symmetric meshes have multiple eigenvalues, which single-vector
    // Lanczos finds once each: break the symmetry with 1/length costs
    // of a jittered torus.
    let m = crate::shapes::torus(24, 16);
    let t = crate::Topology::new(&m);
    let p: Vec<DVec3> = m
        .positions()
        .iter()
        .enumerate()
        .map(|(i, q)| {
            *q + 0.05
                * DVec3::new(
                    (i as f64 * 1.7).sin(),
                    (i as f64 * 2.3).cos(),
                    (i as f64 * 0.9).sin(),
                )
        })
        .collect();
    let g = t.stars();
    let costs: Vec<f64> = (0..g.node_count())
        .flat_map(|v| g.row(v).iter().map(move |&j| (v, j as usize)))
        .map(|(v, j)| 1.0 / (p[v] - p[j]).length())
        .collect();
    let k = SymmetricMatrix::from_graph(g, &costs, &[]).unwrap();
    let (dense, _) = dense_eigen(&k, false).unwrap();
    for end in [End::Lowest, End::Highest] {
        let r = lanczos(&k, 8, end, 1e-10, 384).unwrap();
        assert!(r.converged, "{end:?}");
        let reference = match end {
            End::Lowest => &dense[..8],
            End::Highest => &dense[dense.len() - 8..],
        };
        for (a, b) in r.values.iter().zip(reference) {
            assert!((a - b).abs() < 1e-8, "{end:?}: {a} vs {b}");
        }
    }
}
