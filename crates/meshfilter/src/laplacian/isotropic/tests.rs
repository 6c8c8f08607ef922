//! Unit tests of [`super`].

use super::*;
use crate::filter::smooth::{apply_filter, LoopOptions};
use crate::filter::{Filter, Window};
use crate::laplacian::constraints::BoundaryMode;
use crate::shapes;

fn run(op: &mut IsotropicLaplacian, x: &[DVec3], f: &Filter) -> Vec<DVec3> {
    let mut y = x.to_vec();
    apply_filter(op, &mut y, f, LoopOptions::default(), &mut |_| {}).unwrap();
    y
}

fn max_diff(a: &[DVec3], b: &[DVec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (*p - *q).length())
        .fold(0.0, f64::max)
}

fn filters() -> Vec<Filter> {
    vec![
        Filter::laplacian(0.5, 5).unwrap(),
        Filter::taubin(0.6307, -0.6732, 6).unwrap(),
        Filter::list(vec![0.2, -0.3, 0.9]).unwrap(),
        Filter::windowed_sinc(0.1, 10, Window::Nuttall).unwrap(),
    ]
}

fn noisy_sphere() -> Mesh {
    let m = shapes::icosphere(2);
    let p = m
        .positions()
        .iter()
        .enumerate()
        .map(|(i, p)| *p * (1.0 + 0.05 * ((i * 7919 % 13) as f64 / 13.0 - 0.5)))
        .collect();
    m.with_positions(p).unwrap()
}

/// The loop's fused λ|μ pairs give exactly the steps taken one by one,
/// for every weight source and constraint kind, on a mesh large enough
/// for several pipeline parts and with "far" edges (the torus wraps
/// around, joining the first and last rings).
#[test]
fn fused_pairs_equal_single_steps() {
    let m = shapes::torus(120, 500);
    let t = Topology::new(&m);
    assert!(t.far_star_entries() > 0);
    assert!(pipeline::worth_fusing(
        t.far_star_entries(),
        t.stars().nnz()
    ));
    let mut fixed = vec![false; m.vertex_count()];
    fixed.iter_mut().step_by(97).for_each(|f| *f = true);
    let constrained = Constraints {
        fixed,
        ..Constraints::none()
    };
    let lambdas = [0.6307, -0.6732, 0.6307, -0.6732, 0.5];
    for c in [Constraints::none(), constrained] {
        for (cost, nonlinear) in [
            (EdgeCost::Uniform, false),
            (EdgeCost::Cotangent, false),
            (EdgeCost::Fujiwara, true),
        ] {
            let mut op = IsotropicLaplacian::new(&m, &t, cost, &c)
                .unwrap()
                .with_nonlinear(nonlinear);
            let mut fused = m.positions().to_vec();
            crate::filter::smooth::run_schedule(
                &mut op,
                &mut fused,
                &lambdas,
                LoopOptions::default(),
                &mut |_| {},
            )
            .unwrap();
            let mut single = m.positions().to_vec();
            let mut next = single.clone();
            for &l in &lambdas {
                op.refresh_and_step(&single, l, &mut next);
                std::mem::swap(&mut single, &mut next);
            }
            assert_eq!(fused, single, "{cost:?}");
        }
    }
}

/// A shuffled vertex order has mostly far edges: the operator declines
/// to fuse (the loop then takes single steps), with the same result as
/// the unshuffled mesh, permuted.
#[test]
fn shuffled_order_is_not_fused_and_gives_the_same_result() {
    let m = shapes::torus(60, 80);
    let n = m.vertex_count();
    // A fixed pseudo-random permutation: new index of old vertex v.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&v| (v * 7919 + 13) % 104_729);
    let mut new_of = vec![0u32; n];
    for (new, &old) in order.iter().enumerate() {
        new_of[old] = new as u32;
    }
    let positions: Vec<DVec3> = order.iter().map(|&old| m.positions()[old]).collect();
    let faces: Vec<[u32; 3]> = m
        .face_indices()
        .chunks(3)
        .map(|f| {
            [
                new_of[f[0] as usize],
                new_of[f[1] as usize],
                new_of[f[2] as usize],
            ]
        })
        .collect();
    let shuffled = Mesh::from_faces(positions, &faces).unwrap();
    let t = Topology::new(&shuffled);
    assert!(!pipeline::worth_fusing(
        t.far_star_entries(),
        t.stars().nnz()
    ));
    let mut op =
        IsotropicLaplacian::new(&shuffled, &t, EdgeCost::Uniform, &Constraints::none()).unwrap();
    let mut out = vec![DVec3::ZERO; n];
    assert!(!op.fused_pair(shuffled.positions(), [0.6, -0.6], false, &mut out));
    let f = Filter::taubin(0.6307, -0.6732, 4).unwrap();
    let a = run(&mut op, shuffled.positions(), &f);
    let t0 = Topology::new(&m);
    let mut op0 =
        IsotropicLaplacian::new(&m, &t0, EdgeCost::Uniform, &Constraints::none()).unwrap();
    let b = run(&mut op0, m.positions(), &f);
    for (old, p) in b.iter().enumerate() {
        // Same neighbours, summed in another order: equal to rounding.
        assert!(
            (a[new_of[old] as usize] - *p).length() < 1e-14,
            "vertex {old}"
        );
    }
}

#[test]
fn hand_worked_square() {
    // Square split along 0–3; vertex 0 sees 1, 2, 3.
    let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)];
    let m = Mesh::from_faces(p, &[[0u32, 1, 3], [0, 3, 2]]).unwrap();
    let t = Topology::new(&m);
    let op = IsotropicLaplacian::new(&m, &t, EdgeCost::Uniform, &Constraints::none()).unwrap();
    let mut out = vec![DVec3::ZERO; 4];
    op.step(m.positions(), 0.5, &mut out);
    // Δx_0 = (x1 + x2 + x3)/3 − x0 = (2/3, 2/3, 0).
    assert!((out[0] - DVec3::new(1.0 / 3.0, 1.0 / 3.0, 0.0)).length() < 1e-15);
    // Vertex 1 sees 0 and 3: Δx_1 = ((0,0) + (1,1))/2 − (1,0) = (−0.5, 0.5).
    assert!((out[1] - DVec3::new(0.75, 0.25, 0.0)).length() < 1e-15);
    // Cotangent weights: edge 0–1 is opposite the 45° angle at 3 → cot 1;
    // edge 0–3 is opposite two right angles → 0. So vertex 1 sees 0 and 3
    // with costs cot(45°) (from face 013, angle at 3) and cot(45°) (angle at 0).
    let op = IsotropicLaplacian::new(&m, &t, EdgeCost::Cotangent, &Constraints::none()).unwrap();
    let w = op.weights();
    let r0 = op.graph().row_range(0);
    let to3 = r0.clone().find(|&k| op.graph().targets()[k] == 3).unwrap();
    assert_eq!(w[to3], 0.0);
    assert!((w[r0].iter().sum::<f64>() - 1.0).abs() < 1e-15);
}

#[test]
fn constant_signal_is_unchanged_and_translation_equivariant() {
    let m = noisy_sphere();
    let t = Topology::new(&m);
    let shift = DVec3::new(3.0, -2.0, 1e3);
    for cost in [EdgeCost::Uniform, EdgeCost::Fujiwara, EdgeCost::Cotangent] {
        let mut op = IsotropicLaplacian::new(&m, &t, cost, &Constraints::none()).unwrap();
        let constant = vec![DVec3::new(1.5, -2.0, 0.25); m.vertex_count()];
        let moved: Vec<DVec3> = m.positions().iter().map(|p| *p + shift).collect();
        for f in filters() {
            let y = run(&mut op, &constant, &f);
            assert!(max_diff(&y, &constant) < 1e-13, "{cost:?} {f:?}");
            let a = run(&mut op, m.positions(), &f);
            let b = run(&mut op, &moved, &f);
            let back: Vec<DVec3> = b.iter().map(|p| *p - shift).collect();
            assert!(max_diff(&a, &back) < 1e-10, "{cost:?} {f:?}");
        }
    }
}

#[test]
fn linear_steps_commute() {
    let m = noisy_sphere();
    let t = Topology::new(&m);
    for cost in [EdgeCost::Uniform, EdgeCost::Cotangent] {
        let mut op = IsotropicLaplacian::new(&m, &t, cost, &Constraints::none()).unwrap();
        let a = run(
            &mut op,
            m.positions(),
            &Filter::list(vec![0.3, -0.5, 0.7, 0.2, -0.33]).unwrap(),
        );
        let b = run(
            &mut op,
            m.positions(),
            &Filter::list(vec![-0.33, 0.7, 0.2, 0.3, -0.5]).unwrap(),
        );
        assert!(max_diff(&a, &b) < 1e-12, "{cost:?}: {}", max_diff(&a, &b));
    }
}

#[test]
fn negative_cotangents_zero_edges_and_isolated_vertices_stay_finite() {
    // A very obtuse triangle pair (negative cotangent), a zero-length edge
    // (vertices 4 and 5 coincide) and an isolated vertex 6.
    let p = vec![
        DVec3::new(-1.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 0.05, 0.0),
        DVec3::new(0.0, -0.05, 0.0),
        DVec3::new(2.0, 1.0, 0.0),
        DVec3::new(2.0, 1.0, 0.0),
        DVec3::new(9.0, 9.0, 9.0),
    ];
    let m = Mesh::from_faces(p, &[[0u32, 3, 1], [0, 1, 2], [1, 4, 5], [1, 5, 2]]).unwrap();
    let t = Topology::new(&m);
    assert!(
        crate::mesh::geometry::cotangent_weights(&m, &t, m.positions())
            .iter()
            .any(|&c| c < 0.0)
    );
    for cost in [EdgeCost::Uniform, EdgeCost::Fujiwara, EdgeCost::Cotangent] {
        for nonlinear in [false, true] {
            let mut op = IsotropicLaplacian::new(&m, &t, cost, &Constraints::none())
                .unwrap()
                .with_nonlinear(nonlinear);
            assert!(op.weights().iter().all(|w| w.is_finite() && *w >= 0.0));
            for v in 0..6 {
                let s: f64 = op.graph().row_range(v).map(|k| op.weights()[k]).sum();
                assert!((s - 1.0).abs() < 1e-12, "{cost:?} vertex {v}: {s}");
            }
            let f = Filter::taubin(0.6307, -0.6732, 20).unwrap();
            let y = run(&mut op, m.positions(), &f);
            assert!(y.iter().all(|p| p.is_finite()));
            assert_eq!(y[6], m.positions()[6], "isolated vertex moved");
        }
    }
}

#[test]
fn fixed_and_boundary_modes() {
    let g = shapes::grid(6, 6);
    let bumped: Vec<DVec3> = g
        .positions()
        .iter()
        .enumerate()
        .map(|(i, p)| *p + DVec3::new(0.0, 0.0, 0.1 * ((i * 31 % 7) as f64 - 3.0)))
        .collect();
    let m = g.with_positions(bumped).unwrap();
    let t = Topology::new(&m);
    let boundary = t.boundary_vertices();
    let f = Filter::laplacian(0.5, 10).unwrap();
    for filter in [
        f.clone(),
        Filter::windowed_sinc(0.1, 10, Window::Hanning).unwrap(),
    ] {
        let c = Constraints::none().with_boundary(BoundaryMode::Fixed);
        let mut op = IsotropicLaplacian::new(&m, &t, EdgeCost::Uniform, &c).unwrap();
        let y = run(&mut op, m.positions(), &filter);
        for v in 0..m.vertex_count() {
            if boundary[v] {
                assert_eq!(y[v], m.positions()[v]);
            }
        }
    }
    // Fixed vertices from a list.
    let c = Constraints::none()
        .with_fixed(m.vertex_count(), &[14, 15])
        .unwrap();
    let mut op = IsotropicLaplacian::new(&m, &t, EdgeCost::Fujiwara, &c).unwrap();
    let y = run(&mut op, m.positions(), &f);
    assert_eq!(y[14], m.positions()[14]);
    assert_ne!(y[20], m.positions()[20]);
    assert!(Constraints::none().with_fixed(3, &[3]).is_err());
    // Curve: boundary vertices are smoothed along the boundary only, so
    // their result does not depend on the interior vertices at all.
    let c = Constraints::none().with_boundary(BoundaryMode::Curve);
    let mut op = IsotropicLaplacian::new(&m, &t, EdgeCost::Cotangent, &c).unwrap();
    let y = run(&mut op, m.positions(), &f);
    let other: Vec<DVec3> = m
        .positions()
        .iter()
        .enumerate()
        .map(|(v, p)| {
            if boundary[v] {
                *p
            } else {
                *p + DVec3::splat(0.3)
            }
        })
        .collect();
    let z = run(&mut op, &other, &f);
    for v in 0..m.vertex_count() {
        if boundary[v] {
            assert_eq!(y[v], z[v], "boundary vertex {v} depends on the interior");
        }
    }
    // Topological corners (three crease edges, as on a cube) are fixed.
    let cube = shapes::cube();
    let ct = Topology::new(&cube);
    let creases = crate::laplacian::creases::creases_by_angle(&cube, &ct, 30.0).unwrap();
    assert!(creases.iter().all(|&c| c));
    let c = Constraints::none().with_creases(creases);
    let mut op = IsotropicLaplacian::new(&cube, &ct, EdgeCost::Uniform, &c).unwrap();
    assert!(op.fixed().iter().all(|&f| f));
    assert_eq!(run(&mut op, cube.positions(), &f), cube.positions());
    // Project: boundary vertices move only along their vertex normal.
    let c = Constraints::none().with_boundary(BoundaryMode::Project);
    let mut op = IsotropicLaplacian::new(&m, &t, EdgeCost::Uniform, &c).unwrap();
    let y = run(&mut op, m.positions(), &Filter::laplacian(0.5, 1).unwrap());
    let normals =
        crate::mesh::geometry::vertex_normals(&t, &crate::mesh::geometry::face_normals(&m));
    for v in 0..m.vertex_count() {
        if boundary[v] {
            let d = y[v] - m.positions()[v];
            assert!(d.cross(normals[v]).length() < 1e-12);
        }
    }
}

/// The fused non-linear Fujiwara step (6 and 8 lanes, or per edge for
/// longer rows) equals a refresh of the stored weights followed by a
/// step, on wheels whose centres have 3 to 12 neighbours.
#[test]
fn fused_fujiwara_rows_equal_stored_weights_for_every_row_length() {
    let (mut p, mut faces) = (Vec::new(), Vec::new());
    for (w, n) in [3u32, 4, 5, 6, 7, 8, 9, 12].into_iter().enumerate() {
        let centre = p.len() as u32;
        p.push(DVec3::new(10.0 * w as f64, 0.1 * n as f64, 0.0));
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let r = 1.0 + 0.3 * ((k * 7 + n) % 5) as f64;
            p.push(DVec3::new(
                10.0 * w as f64 + r * a.cos(),
                r * a.sin(),
                0.2 * k as f64,
            ));
            faces.push([centre, centre + 1 + k, centre + 1 + (k + 1) % n]);
        }
    }
    let m = Mesh::from_faces(p, &faces).unwrap();
    let t = Topology::new(&m);
    let x = m.positions();
    let mut op = IsotropicLaplacian::new(&m, &t, EdgeCost::Fujiwara, &Constraints::none())
        .unwrap()
        .with_nonlinear(true);
    let mut fused = vec![DVec3::ZERO; x.len()];
    op.refresh_and_step(x, 0.6307, &mut fused);
    op.refresh(x);
    let mut stored = vec![DVec3::ZERO; x.len()];
    op.step(x, 0.6307, &mut stored);
    for v in 0..x.len() {
        assert!(
            (fused[v] - stored[v]).length() < 1e-13,
            "vertex {v} (degree {})",
            t.stars().degree(v)
        );
    }
    assert!(max_diff(&fused, x) > 0.1);
}

#[test]
fn nonlinear_weights_follow_the_signal() {
    let m = noisy_sphere();
    let t = Topology::new(&m);
    let f = Filter::laplacian(0.5, 10).unwrap();
    let mut lin =
        IsotropicLaplacian::new(&m, &t, EdgeCost::Fujiwara, &Constraints::none()).unwrap();
    let mut non = lin.clone().with_nonlinear(true);
    assert!(non.is_nonlinear() && !lin.is_nonlinear());
    let a = run(&mut lin, m.positions(), &f);
    let b = run(&mut non, m.positions(), &f);
    assert!(max_diff(&a, &b) > 1e-6);
    // The windowed sinc refuses a non-linear operator.
    let mut y = m.positions().to_vec();
    let sinc = Filter::windowed_sinc(0.1, 10, Window::Nuttall).unwrap();
    assert!(apply_filter(&mut non, &mut y, &sinc, LoopOptions::default(), &mut |_| {}).is_err());
}

/// Several steps in one pass ([`blocked`]) give exactly the steps taken
/// one by one, for every weight source, fixed vertices, each boundary
/// mode and sparse refreshes, on a patch big enough for parts (2¹⁶
/// vertices and more) in the order a scan is renumbered to; in the
/// scan's own order the rings do not pay and no pass is taken.
#[test]
fn passes_of_several_steps_equal_single_steps() {
    use crate::mesh::reorder::Reordering;
    let scan = shapes::shuffled(&shapes::bumpy_patch(260), 5);
    let (m, _) = Reordering::spatial(&scan);
    let t = Topology::new(&m);
    let mut fixed = vec![false; m.vertex_count()];
    fixed.iter_mut().step_by(97).for_each(|f| *f = true);
    let pinned = Constraints {
        fixed,
        ..Constraints::none()
    };
    let lambdas: Vec<f64> = (0..16)
        .map(|h| if h % 2 == 0 { 0.6307 } else { -0.6732 })
        .collect();
    let cases = [
        (EdgeCost::Uniform, false, 1),
        (EdgeCost::Cotangent, false, 1),
        (EdgeCost::Fujiwara, true, 1),
        (EdgeCost::Fujiwara, true, 5),
    ];
    for c in [
        pinned,
        Constraints::none().with_boundary(BoundaryMode::Project),
        Constraints::none().with_boundary(BoundaryMode::Curve),
    ] {
        for (cost, nonlinear, every) in cases {
            let op = || {
                IsotropicLaplacian::new(&m, &t, cost, &c)
                    .unwrap()
                    .with_nonlinear(nonlinear)
            };
            let mut blocked = m.positions().to_vec();
            let options = LoopOptions::default().with_refresh_every(every);
            crate::filter::smooth::run_schedule(
                &mut op(),
                &mut blocked,
                &lambdas,
                options,
                &mut |_| {},
            )
            .unwrap();
            let (mut single, mut one) = (m.positions().to_vec(), op());
            let mut next = single.clone();
            for (h, &l) in lambdas.iter().enumerate() {
                if every == 1 {
                    one.refresh_and_step(&single, l, &mut next);
                } else {
                    if h % every == 0 {
                        one.refresh(&single);
                    }
                    one.step(&single, l, &mut next);
                }
                std::mem::swap(&mut single, &mut next);
            }
            assert_eq!(blocked, single, "{cost:?}, refresh every {every}");
        }
        // The pass was taken, as deep as the rings allow.
        let mut op = IsotropicLaplacian::new(&m, &t, EdgeCost::Uniform, &c).unwrap();
        let mut out = vec![DVec3::ZERO; m.vertex_count()];
        let taken = op.fused_steps(m.positions(), &lambdas, false, &mut out);
        assert!(taken >= 4, "{taken} steps in a pass");
    }
    let ts = Topology::new(&scan);
    let mut op =
        IsotropicLaplacian::new(&scan, &ts, EdgeCost::Uniform, &Constraints::none()).unwrap();
    let mut out = vec![DVec3::ZERO; scan.vertex_count()];
    assert_eq!(
        op.fused_steps(scan.positions(), &lambdas, false, &mut out),
        0
    );
}
