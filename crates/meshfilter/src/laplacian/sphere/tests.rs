//! Unit tests of [`super`].

use super::*;
use crate::filter::smooth::{apply_filter, LoopOptions};
use crate::filter::Filter;
use crate::shapes;

fn schedules() -> Vec<Filter> {
    vec![
        Filter::laplacian(0.5, 10).unwrap(),
        Filter::laplacian(1.0, 7).unwrap(),
        Filter::taubin(0.6307, -0.6732, 10).unwrap(),
        Filter::list(vec![1.5, -2.0, 0.3]).unwrap(),
    ]
}

fn all_weights() -> Vec<NormalWeights> {
    vec![
        NormalWeights::Uniform,
        NormalWeights::Area,
        NormalWeights::Bilateral {
            sigma_c: None,
            sigma_s: DEFAULT_SIGMA_S,
        },
    ]
}

fn filter(op: &mut SphereLaplacian, n: &[DVec3], f: &Filter) -> Vec<DVec3> {
    let mut x = n.to_vec();
    apply_filter(op, &mut x, f, LoopOptions::default(), &mut |_| {}).unwrap();
    x
}

fn uniform_op(mesh: &Mesh, t: &Topology) -> SphereLaplacian {
    SphereLaplacian::new(
        mesh,
        t,
        NormalWeights::Uniform,
        FaceNeighbours::Edge,
        &FaceConstraints::none(),
    )
    .unwrap()
}

/// Deterministic pseudo-random numbers in [−1, 1).
fn noise(k: usize) -> f64 {
    let mut z = (k as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn perturbed(normals: &[DVec3], amount: f64) -> Vec<DVec3> {
    normals
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let d = DVec3::new(noise(3 * i), noise(3 * i + 1), noise(3 * i + 2));
            (*n + amount * d).normalize()
        })
        .collect()
}

fn mean_angle_deg(a: &[DVec3], b: &[DVec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| p.dot(*q).clamp(-1.0, 1.0).acos().to_degrees())
        .sum::<f64>()
        / a.len() as f64
}

/// Rodrigues' rotation `R(ω)` with `‖ω‖ = sin α` (paper eq. 17), built
/// as a matrix: `I + [ω]× + [ω]×² / (1 + cos α)`, a reference for the
/// closed form of [`rotate_towards`].
fn rodrigues(omega: DVec3) -> glam::DMat3 {
    let s2 = omega.length_squared().min(1.0);
    let omega = if omega.length_squared() > 1.0 {
        omega.normalize()
    } else {
        omega
    };
    let w = glam::DMat3::from_cols(
        DVec3::new(0.0, omega.z, -omega.y),
        DVec3::new(-omega.z, 0.0, omega.x),
        DVec3::new(omega.y, -omega.x, 0.0),
    );
    glam::DMat3::IDENTITY + w + (w * w) * (1.0 / (1.0 + (1.0 - s2).sqrt()))
}

#[test]
fn closed_form_step_is_the_rodrigues_rotation_of_the_paper() {
    // §9: n ← R(λ n × m) n, for means of any length and both signs of λ.
    let n = DVec3::new(0.2, -0.4, 0.9).normalize();
    for k in 0..60 {
        let t = k as f64 * 0.37;
        let m = DVec3::new(t.cos(), t.sin(), 0.5 * (2.0 * t).cos()) * (0.2 + 0.03 * k as f64);
        for lambda in [0.5, 0.6307, -0.6732, 1.0] {
            let omega = lambda * n.cross(m);
            if omega.length_squared() >= 1.0 {
                continue; // beyond a quarter turn the step is clamped
            }
            let expected = rodrigues(omega) * n;
            let got = rotate_towards(n, m, lambda);
            assert!(
                (got - expected).length() < 1e-14,
                "k {k} λ {lambda}: {got} vs {expected}"
            );
        }
    }
    let r = rodrigues(DVec3::ZERO);
    assert_eq!(r, glam::DMat3::IDENTITY);
}

#[test]
fn constant_field_is_unchanged_by_any_schedule() {
    let mesh = shapes::grid(7, 6);
    let t = Topology::new(&mesh);
    let n = face_normals(&mesh);
    for w in all_weights() {
        for nb in [FaceNeighbours::Edge, FaceNeighbours::Vertex] {
            let mut op = SphereLaplacian::new(&mesh, &t, w, nb, &FaceConstraints::none()).unwrap();
            for f in schedules() {
                let out = filter(&mut op, &n, &f);
                for (a, b) in out.iter().zip(&n) {
                    assert!((*a - *b).length() < 1e-15, "{w:?} {nb:?} {f:?}: {a:?}");
                }
            }
        }
    }
}

#[test]
fn antipodal_neighbours_and_zero_normals_give_no_nan() {
    // Two coplanar triangles with opposite orientation: antipodal normals.
    let p = vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::new(0.5, 0.0, 0.0),
    ];
    let mesh = Mesh::from_faces(p, &[[0u32, 1, 2], [0, 1, 3]]).unwrap();
    let t = Topology::new(&mesh);
    let n = face_normals(&mesh);
    assert!((n[0] + n[1]).length() < 1e-15);
    for w in all_weights() {
        let mut op =
            SphereLaplacian::new(&mesh, &t, w, FaceNeighbours::Edge, &FaceConstraints::none())
                .unwrap();
        for f in schedules() {
            let out = filter(&mut op, &n, &f);
            assert!(
                out.iter()
                    .all(|v| v.is_finite() && (v.length() - 1.0).abs() < 1e-12),
                "{w:?} {f:?}: {out:?}"
            );
        }
    }
    // A degenerate face (normal exactly 0) is filled from its neighbours
    // and does not disturb them.
    let mesh = shapes::grid(4, 4);
    let mut p = mesh.positions().to_vec();
    p[5] = p[4]; // collapses the faces on edge 4–5 to zero area
    let mesh = mesh.with_positions(p).unwrap();
    let t = Topology::new(&mesh);
    let n = face_normals(&mesh);
    let zero: Vec<usize> = (0..n.len()).filter(|&i| n[i] == DVec3::ZERO).collect();
    assert!(!zero.is_empty());
    let mut op = uniform_op(&mesh, &t);
    let out = filter(&mut op, &n, &Filter::laplacian(0.5, 1).unwrap());
    for &i in &zero {
        assert!(
            (out[i] - DVec3::Z).length() < 1e-12,
            "face {i}: {:?}",
            out[i]
        );
    }
    for i in (0..n.len()).filter(|i| !zero.contains(i)) {
        assert!((out[i] - n[i]).length() < 1e-12);
    }
}

#[test]
fn noisy_sphere_normals_approach_the_truth_and_fixed_faces_stay() {
    let mesh = shapes::icosphere(4);
    let t = Topology::new(&mesh);
    let truth = face_normals(&mesh);
    let noisy = perturbed(&truth, 0.15);
    let mut errors = vec![mean_angle_deg(&noisy, &truth)];
    let op = uniform_op(&mesh, &t);
    let mut x = noisy.clone();
    let mut next = vec![DVec3::ZERO; x.len()];
    for _ in 0..10 {
        op.step(&x, 0.5, &mut next);
        std::mem::swap(&mut x, &mut next);
        errors.push(mean_angle_deg(&x, &truth));
    }
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    assert!(errors[10] < 0.5 * errors[0], "{errors:?}");
    // Fixed faces: bit-for-bit.
    let fixed: Vec<usize> = (0..truth.len()).step_by(7).collect();
    let c = FaceConstraints::none()
        .with_fixed(truth.len(), &fixed)
        .unwrap();
    for w in all_weights() {
        let mut op = SphereLaplacian::new(&mesh, &t, w, FaceNeighbours::Vertex, &c).unwrap();
        let out = filter(&mut op, &noisy, &Filter::taubin(0.5, -0.53, 20).unwrap());
        for &f in &fixed {
            assert_eq!(
                out[f].to_array().map(f64::to_bits),
                noisy[f].to_array().map(f64::to_bits)
            );
        }
        assert_ne!(out[1], noisy[1]);
    }
}

#[test]
fn small_rotations_agree_with_euclidean_step_and_normalisation() {
    let mesh = shapes::icosphere(3);
    let t = Topology::new(&mesh);
    let n = perturbed(&face_normals(&mesh), 0.02);
    let op = uniform_op(&mesh, &t);
    for lambda in [0.05, 0.2, 0.5, -0.3] {
        let mut out = vec![DVec3::ZERO; n.len()];
        op.step(&n, lambda, &mut out);
        for i in 0..n.len() {
            let row = op.graph().row(i);
            let m = row.iter().map(|&j| n[j as usize]).sum::<DVec3>() / row.len() as f64;
            let euclid = (n[i] + lambda * (m - n[i])).normalize();
            // Both step along t = m − (m·n)n; they differ at second order
            // in λ: by ≤ λ²‖t‖(δ + ‖t‖²), δ = 1 − m·n (≈ ‖t‖²/2 for a
            // smooth field).
            let tt = m - m.dot(n[i]) * n[i];
            let delta = 1.0 - m.dot(n[i]);
            let bound = 1.5 * lambda * lambda * tt.length() * (delta + tt.length_squared());
            assert!(
                (out[i] - euclid).length() <= bound + 1e-15,
                "λ {lambda}, face {i}: {:e} > {bound:e}",
                (out[i] - euclid).length()
            );
        }
    }
}

#[test]
fn guidance_on_a_clean_cube_is_each_face_s_own_normal() {
    let mesh = crate::design::subdivide::subdivide(&shapes::fan_triangulated(&shapes::cube()), 3)
        .unwrap()
        .mesh;
    let t = Topology::new(&mesh);
    let weights = NormalWeights::Guided {
        sigma_s: DEFAULT_GUIDED_SIGMA_S,
        sigma_r: DEFAULT_SIGMA_R,
    };
    let op = SphereLaplacian::new(
        &mesh,
        &t,
        weights,
        FaceNeighbours::Radius(DEFAULT_GUIDED_RADIUS),
        &FaceConstraints::none(),
    )
    .unwrap();
    let n = face_normals(&mesh);
    // A face with a vertex at a cube corner may have no candidate patch
    // on one side only (all patches through it cross an edge).
    let corner = |f: usize| {
        mesh.face(f)
            .iter()
            .any(|&v| mesh.positions()[v as usize].abs() == DVec3::ONE)
    };
    let mut checked = 0;
    for (f, (g, m)) in op.guides.iter().zip(&n).enumerate() {
        if !corner(f) {
            assert!((*g - *m).length() < 1e-12, "face {f}: {g} vs {m}");
            checked += 1;
        }
    }
    assert!(checked > 700, "{checked}");
}

#[test]
fn rejects_bad_sigmas_and_masks() {
    let mesh = shapes::grid(3, 3);
    let t = Topology::new(&mesh);
    let c = FaceConstraints::none();
    for (sc, ss) in [
        (Some(-1.0), 0.35),
        (None, 0.0),
        (None, f64::NAN),
        (Some(f64::INFINITY), 0.3),
    ] {
        let w = NormalWeights::Bilateral {
            sigma_c: sc,
            sigma_s: ss,
        };
        assert!(SphereLaplacian::new(&mesh, &t, w, FaceNeighbours::Edge, &c).is_err());
    }
    let bad = FaceConstraints {
        fixed: vec![false; 3],
        creases: Vec::new(),
    };
    assert!(SphereLaplacian::new(
        &mesh,
        &t,
        NormalWeights::Uniform,
        FaceNeighbours::Edge,
        &bad
    )
    .is_err());
    assert!(FaceConstraints::none().with_fixed(8, &[8]).is_err());
}

#[test]
fn windowed_sinc_is_rejected_on_the_sphere() {
    let mesh = shapes::icosphere(1);
    let t = Topology::new(&mesh);
    let mut op = uniform_op(&mesh, &t);
    let mut n = face_normals(&mesh);
    let f = Filter::windowed_sinc(0.1, 10, crate::filter::Window::Nuttall).unwrap();
    assert!(apply_filter(&mut op, &mut n, &f, LoopOptions::default(), &mut |_| {}).is_err());
}

#[test]
fn a_big_fan_runs_with_every_neighbourhood_in_linear_size() {
    // 10⁴ faces around one vertex: the vertex neighbourhoods hold the
    // windows around the hub (48 faces each), not the whole fan (10⁸
    // pairs), and radius neighbourhoods and guided weights build too.
    let big = shapes::fan(10_000);
    let t = Topology::new(&big);
    let op = |weights, nb| SphereLaplacian::new(&big, &t, weights, nb, &FaceConstraints::none());
    let vertex = op(NormalWeights::Uniform, FaceNeighbours::Vertex).unwrap();
    assert_eq!(vertex.graph().nnz(), 10_000 * 48);
    assert!(op(NormalWeights::Uniform, FaceNeighbours::Edge).is_ok());
    assert!(op(NormalWeights::Uniform, FaceNeighbours::Radius(3.0)).is_ok());
    let guided = NormalWeights::Guided {
        sigma_s: 1.0,
        sigma_r: 0.35,
    };
    assert!(op(guided, FaceNeighbours::Radius(2.0)).is_ok());
}

#[test]
fn weights_computed_inside_the_step_give_the_refreshed_weights_bits() {
    // A noisy sphere with zero normals, a fixed face, short rows (edge and
    // vertex neighbours, radius 2) and rows longer than one piece of the
    // inline weights (radius 6: about 110 faces a row).
    let mesh = shapes::icosphere(3);
    let t = Topology::new(&mesh);
    let mut n = perturbed(&face_normals(&mesh), 0.3);
    n[5] = DVec3::ZERO;
    let constraints = FaceConstraints::none().with_fixed(n.len(), &[9]).unwrap();
    let cases = [
        (
            NormalWeights::Bilateral {
                sigma_c: None,
                sigma_s: DEFAULT_SIGMA_S,
            },
            FaceNeighbours::Vertex,
        ),
        (
            NormalWeights::Bilateral {
                sigma_c: None,
                sigma_s: DEFAULT_SIGMA_S,
            },
            FaceNeighbours::Edge,
        ),
        (
            NormalWeights::Guided {
                sigma_s: DEFAULT_GUIDED_SIGMA_S,
                sigma_r: DEFAULT_SIGMA_R,
            },
            FaceNeighbours::Radius(2.0),
        ),
        (
            NormalWeights::Guided {
                sigma_s: DEFAULT_GUIDED_SIGMA_S,
                sigma_r: DEFAULT_SIGMA_R,
            },
            FaceNeighbours::Radius(6.0),
        ),
    ];
    for (weights, neighbours) in cases {
        let mut op = SphereLaplacian::new(&mesh, &t, weights, neighbours, &constraints).unwrap();
        // Short rows share a run of exponentials; long ones go in pieces.
        let longest = (0..n.len()).map(|f| op.graph().row(f).len()).max().unwrap();
        assert_eq!(
            longest > weights::PIECE,
            neighbours == FaceNeighbours::Radius(6.0)
        );
        let (mut stored, mut inline) = (vec![DVec3::ZERO; n.len()], vec![DVec3::ZERO; n.len()]);
        op.refresh(&n);
        op.step(&n, 0.7, &mut stored);
        op.refresh_and_step(&n, 0.7, &mut inline);
        assert_eq!(stored, inline, "{weights:?}");
        // A step without a refresh uses the last refresh's weights either way.
        let m = perturbed(&stored, 0.1);
        op.step(&m, -0.4, &mut inline);
        op.refresh(&n);
        op.step(&m, -0.4, &mut stored);
        assert_eq!(stored, inline, "{weights:?}");
        assert_eq!(inline[9], m[9]);
    }
}
