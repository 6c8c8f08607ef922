//! Tests of the noise estimate on generated shapes: exact zeros on a plane,
//! the unit (mean edge lengths) independent of scale and position, known
//! noise recovered.

use super::fit::{cholesky6, solve6};
use super::*;
use crate::measure::noise::{add_noise, NoiseDirection};
use crate::shapes;

fn estimate(mesh: &Mesh) -> NoiseLevel {
    estimate_noise(mesh, &Topology::new(mesh)).expect("a fit")
}

fn noisy(mesh: &Mesh, sigma: f64, impulsive: Option<f64>) -> Mesh {
    let t = Topology::new(mesh);
    let p = add_noise(mesh, &t, sigma, NoiseDirection::Normal, impulsive, 7).unwrap();
    mesh.with_positions(p).unwrap()
}

#[test]
fn a_plane_has_no_noise() {
    let level = estimate(&shapes::grid(30, 30));
    assert!(level.sigma < 1e-12, "{level:?}");
    assert!(level.normal_spread_degrees < 1e-6, "{level:?}");
    // All but the corners of valence 2 and 3 (too few points for a quadric).
    assert!(level.samples >= 896, "{level:?}");
}

#[test]
fn a_smooth_sphere_has_almost_none() {
    let level = estimate(&shapes::icosphere(4));
    assert!(level.sigma < 0.01, "{level:?}");
}

#[test]
fn the_unit_is_the_mesh_not_the_coordinates() {
    // Few enough vertices that all are sampled (which ones are sampled
    // depends on the coordinates' bits).
    let mesh = noisy(&shapes::icosphere(3), 0.2, None);
    assert!(mesh.vertex_count() <= FIRST_SAMPLES);
    let base = estimate(&mesh);
    let moved: Vec<DVec3> = mesh
        .positions()
        .iter()
        .map(|&p| 7.5 * p + DVec3::new(1e3, -2e3, 5e2))
        .collect();
    let other = estimate(&mesh.with_positions(moved).unwrap());
    assert!(
        (other.sigma - base.sigma).abs() < 1e-9 * base.sigma,
        "{base:?} {other:?}"
    );
    assert!((other.normal_spread_degrees - base.normal_spread_degrees).abs() < 1e-6);
}

#[test]
fn known_noise_is_recovered_on_a_fine_sphere() {
    let sphere = shapes::icosphere(5);
    for sigma in [0.05, 0.1, 0.3, 0.5, 1.0] {
        let level = estimate(&noisy(&sphere, sigma, None));
        let ratio = level.sigma / sigma;
        assert!(
            (0.8..1.2).contains(&ratio),
            "σ {sigma}: estimated {level:?}"
        );
    }
}

#[test]
fn more_noise_spreads_the_normals_more() {
    let sphere = shapes::icosphere(4);
    let spreads: Vec<f64> = [0.05, 0.2, 0.6]
        .iter()
        .map(|&s| estimate(&noisy(&sphere, s, None)).normal_spread_degrees)
        .collect();
    assert!(
        spreads[0] < spreads[1] && spreads[1] < spreads[2],
        "{spreads:?}"
    );
}

#[test]
fn a_tetrahedron_supports_no_fit() {
    let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
    let m = Mesh::from_faces(p, &[[0u32, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]).unwrap();
    assert_eq!(estimate_noise(&m, &Topology::new(&m)), None);
}

#[test]
fn the_six_by_six_solve_is_exact() {
    // A = M Mᵀ + I, b = A x for a known x.
    let a: [[f64; 6]; 6] = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            (0..6)
                .map(|k| ((i + k) % 5) as f64 * ((j + k) % 5) as f64)
                .sum::<f64>()
                + if i == j { 1.0 } else { 0.0 }
        })
    });
    let x = [1.0, -2.0, 0.5, 3.0, 0.0, -1.0];
    let b: Vec<f64> = (0..6)
        .map(|i| a[i].iter().zip(x).map(|(a, x)| a * x).sum())
        .collect();
    let l = cholesky6(&a).unwrap();
    let got = solve6(&l, &b.try_into().unwrap());
    for (g, want) in got.iter().zip(x) {
        assert!((g - want).abs() < 1e-10, "{got:?}");
    }
    assert!(cholesky6(&[[0.0; 6]; 6]).is_none());
}

#[test]
fn the_numbering_of_the_mesh_changes_no_bit() {
    let mesh = noisy(&shapes::torus(90, 60), 0.3, None);
    let base = estimate(&mesh);
    let other = estimate(&shapes::shuffled(&mesh, 11));
    assert_eq!(base, other);
    // Noise on every vertex: measured on the first samples.
    assert_eq!(base.samples, FIRST_SAMPLES);
}

#[test]
fn the_order_free_sum_is_the_same_bits_in_any_order() {
    // Terms of mixed signs and magnitudes, whose floating-point sum
    // depends on the order.
    let terms: Vec<DVec3> = (0..200)
        .map(|i| {
            let t = i as f64;
            DVec3::new(
                (t * 0.37).sin() * 10f64.powi(i % 7 - 3),
                1.0 / (1.0 + t),
                -(t * 1.3).cos() * 1e-3,
            )
        })
        .collect();
    let forward = order_free_sum(&terms);
    let mut reversed = terms.clone();
    reversed.reverse();
    let mut shuffled = terms.clone();
    shuffled.sort_by(|a, b| (a.y * 7919.0).fract().total_cmp(&(b.y * 7919.0).fract()));
    assert_eq!(forward.to_array(), order_free_sum(&reversed).to_array());
    assert_eq!(forward.to_array(), order_free_sum(&shuffled).to_array());
    // As accurate as a floating-point sum: within an ulp of the largest
    // term per term.
    let naive: DVec3 = terms.iter().sum();
    let largest = terms
        .iter()
        .map(|v| v.abs().max_element())
        .fold(0.0, f64::max);
    assert!((forward - naive).abs().max_element() <= 200.0 * largest * f64::EPSILON);
    // Tiny and subnormal terms scale like any others; zeros and
    // non-finite values are handled.
    let tiny: Vec<DVec3> = terms.iter().map(|v| *v * 1e-310).collect();
    let tiny_sum = order_free_sum(&tiny);
    assert!(tiny_sum.is_finite());
    assert!(((tiny_sum / 1e-310) - naive).abs().max_element() < 1e-3 * naive.abs().max_element());
    assert_eq!(order_free_sum(&[DVec3::ZERO; 3]), DVec3::ZERO);
    assert_eq!(order_free_sum(&[]), DVec3::ZERO);
    assert!(order_free_sum(&[DVec3::X, DVec3::new(f64::NAN, 0.0, 0.0)]).is_nan());
    assert!(order_free_sum(&[DVec3::X, DVec3::new(0.0, f64::INFINITY, 0.0)]).is_nan());
}

#[test]
fn impulsive_noise_is_measured_on_all_the_samples() {
    let mesh = noisy(&shapes::torus(90, 60), 0.5, Some(0.2));
    let base = estimate(&mesh);
    assert!(base.impulsive_fraction.is_some(), "{base:?}");
    assert_eq!(base.samples, SAMPLES);
    assert_eq!(base, estimate(&shapes::shuffled(&mesh, 5)));
}
