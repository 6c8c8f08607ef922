//! The paper's algorithm on real and generated meshes: exact integration,
//! tangential drift, descent on ψ, robustness.

use glam::DVec3;
use meshfilter::denoise::{denoise, presmooth_boundary, BoundaryPresmoothing, DenoiseOptions};
use meshfilter::filter::smooth::{apply_filter, LoopOptions};
use meshfilter::filter::{Filter, TAUBIN_LAMBDA, TAUBIN_MU};
use meshfilter::integrate::{
    integrate_normals, minimise_psi, psi, Convergence, Integration, SolveOptions,
};
use meshfilter::laplacian::constraints::Constraints;
use meshfilter::laplacian::constraints::FaceConstraints;
use meshfilter::laplacian::sphere::{FaceNeighbours, NormalWeights};
use meshfilter::laplacian::{AnisotropicLaplacian, EdgeCost, IsotropicLaplacian, Smoother};
use meshfilter::measure::metrics::compare;
use meshfilter::measure::noise::{add_noise, NoiseDirection};
use meshfilter::mesh::geometry::boundary_length;
use meshfilter::mesh::geometry::face_normals;
use meshfilter::{shapes, Mesh, Topology};
use meshfilter_testkit::{load, models};

fn options(normal_steps: usize, vertex_steps: usize) -> DenoiseOptions {
    DenoiseOptions::new(
        Filter::laplacian(0.5, normal_steps).unwrap(),
        Filter::laplacian(0.5, vertex_steps).unwrap(),
    )
}

fn max_move(a: &[DVec3], b: &[DVec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (*p - *q).length())
        .fold(0.0, f64::max)
}

#[test]
fn own_normals_are_integrated_exactly_on_every_triangle_model() {
    let mut checked = 0;
    for name in models() {
        let mesh = load(&name);
        let topology = Topology::new(&mesh);
        let diag = mesh.bounding_box_diagonal();
        let out = denoise(&mesh, &topology, &options(0, 50), &mut |_, _| {}).unwrap();
        let moved = max_move(&out.positions, mesh.positions());
        if mesh.is_triangle_mesh() {
            assert!(
                moved <= 1e-9 * diag,
                "{name}: moved {moved:e} (diagonal {diag})"
            );
            checked += 1;
        } else {
            // Non-planar polygons are not exactly integrable: they move, but
            // stay finite and close.
            eprintln!(
                "{name} (polygons): largest move {:.3e} of the diagonal",
                moved / diag
            );
            assert!(moved.is_finite() && moved < 0.05 * diag, "{name}: {moved}");
        }
    }
    assert!(checked >= 10, "only {checked} triangle meshes");
}

/// An irregularly tessellated clean sphere: icosphere vertices slid along
/// the surface by up to 0.35 edge lengths, then put back on the sphere.
fn irregular_sphere() -> Mesh {
    let m = shapes::icosphere(4);
    let t = Topology::new(&m);
    let jitter = add_noise(&m, &t, 0.35, NoiseDirection::Random, None, 11).unwrap();
    m.with_positions(jitter.into_iter().map(|p| p.normalize()).collect())
        .unwrap()
}

fn taubin(mesh: &Mesh, steps: usize) -> Vec<DVec3> {
    let t = Topology::new(mesh);
    let c = Constraints::none();
    let mut op = IsotropicLaplacian::new(mesh, &t, EdgeCost::Uniform, &c).unwrap();
    let mut x = mesh.positions().to_vec();
    let f = Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, steps).unwrap();
    apply_filter(&mut op, &mut x, &f, LoopOptions::default(), &mut |_| {}).unwrap();
    x
}

#[test]
fn denoise_does_not_drift_tangentially_where_taubin_does() {
    let clean = irregular_sphere();
    let topology = Topology::new(&clean);
    // On the clean surface.
    let tau = clean.with_positions(taubin(&clean, 10)).unwrap();
    let tau_drift = compare(&tau, &clean).unwrap().tangential_rms;
    let den = denoise(&clean, &topology, &options(0, 10), &mut |_, _| {}).unwrap();
    let den_drift = compare(&clean.with_positions(den.positions).unwrap(), &clean)
        .unwrap()
        .tangential_rms;
    eprintln!("clean irregular sphere: tangential RMS drift Taubin x10 {tau_drift:.3e}, denoise {den_drift:.3e}");
    assert!(tau_drift > 1e-4, "{tau_drift}");
    assert!(den_drift <= 1e-9, "{den_drift}");
    // With noise along the true normals, at about the same smoothing: the
    // denoise schedule whose normal error is closest to 50 Taubin steps'.
    let noisy_x = add_noise(&clean, &topology, 0.3, NoiseDirection::Normal, None, 3).unwrap();
    let noisy = clean.with_positions(noisy_x).unwrap();
    let tau = noisy.with_positions(taubin(&noisy, 50)).unwrap();
    let ct = compare(&tau, &clean).unwrap();
    let cd = [(1, 4), (2, 5), (2, 10), (4, 10), (10, 10), (20, 20)]
        .into_iter()
        .map(|(ns, vs)| {
            let out = denoise(&noisy, &topology, &options(ns, vs), &mut |_, _| {}).unwrap();
            (
                ns,
                vs,
                compare(&noisy.with_positions(out.positions).unwrap(), &clean).unwrap(),
            )
        })
        .min_by(|a, b| {
            (a.2.mean_angle_deg - ct.mean_angle_deg)
                .abs()
                .total_cmp(&(b.2.mean_angle_deg - ct.mean_angle_deg).abs())
        })
        .unwrap();
    let cn = compare(&noisy, &clean).unwrap();
    eprintln!(
        "noisy irregular sphere: mean angle error noisy {:.2}°, Taubin x50 {:.2}°, denoise {}+{} {:.2}°; \
         tangential drift Taubin {:.3e}, denoise {:.3e}",
        cn.mean_angle_deg, ct.mean_angle_deg, cd.0, cd.1, cd.2.mean_angle_deg, ct.tangential_rms, cd.2.tangential_rms
    );
    let cd = cd.2;
    assert!(cd.mean_angle_deg < 0.6 * cn.mean_angle_deg);
    assert!(
        (cd.mean_angle_deg - ct.mean_angle_deg).abs() < 0.15 * ct.mean_angle_deg,
        "not comparable smoothing"
    );
    assert!(
        cd.tangential_rms <= 0.25 * ct.tangential_rms,
        "{} vs {}",
        cd.tangential_rms,
        ct.tangential_rms
    );
}

#[test]
fn anisotropic_steps_descend_on_psi_and_the_solve_goes_lower() {
    let mesh = load("denoising/Fandisk0.3/Noisy.obj");
    let topology = Topology::new(&mesh);
    let o = options(10, 0);
    let normals = denoise(&mesh, &topology, &o, &mut |_, _| {})
        .unwrap()
        .normals;
    let op = AnisotropicLaplacian::new(&topology, &normals, &[]).unwrap();
    let mut x = mesh.positions().to_vec();
    let mut next = x.clone();
    let mut values = vec![psi(&topology, &normals, &x)];
    for _ in 0..50 {
        op.step(&x, 0.5, &mut next);
        std::mem::swap(&mut x, &mut next);
        values.push(psi(&topology, &normals, &x));
    }
    assert!(
        values.windows(2).all(|w| w[1] <= w[0]),
        "ψ not monotone: {values:?}"
    );
    let after10 = values[10];
    let mut y = mesh.positions().to_vec();
    let report = minimise_psi(&topology, &normals, &op, &mut y, SolveOptions::default()).unwrap();
    eprintln!(
        "Fandisk0.3: ψ {:.4e} → 10 steps {:.4e} → 50 steps {:.4e}; solve {:.4e} in {} iterations (residual {:.1e}, ψ/|X|² {:.2e})",
        values[0], after10, values[50], report.psi, report.iterations, report.relative_residual, report.integrability
    );
    assert!(report.psi < after10);
    assert_eq!(report.outcome, Convergence::Converged);
}

#[test]
fn degenerate_isolated_and_non_manifold_inputs_give_finite_results() {
    // Two squares sharing an edge with a third face on it (singular edge), a
    // collapsed face, and an isolated vertex.
    let p = vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::new(1.0, 1.0, 0.1),
        DVec3::Y,
        DVec3::new(0.0, -1.0, 0.2),
        DVec3::new(0.5, 0.3, 1.0),
        DVec3::X,          // duplicate position → zero-area face
        DVec3::splat(7.0), // isolated
    ];
    let faces: &[[u32; 3]] = &[[0, 1, 2], [0, 2, 3], [1, 0, 4], [0, 1, 5], [1, 6, 2]];
    let mesh = Mesh::from_faces(p, faces).unwrap();
    let topology = Topology::new(&mesh);
    assert!(face_normals(&mesh).contains(&DVec3::ZERO));
    for o in [
        options(5, 5),
        {
            let mut o = options(5, 5);
            o.normal_weights = NormalWeights::Bilateral {
                sigma_c: None,
                sigma_s: 0.35,
            };
            o
        },
        {
            let mut o = options(5, 5);
            o.integration = Integration::Solve(SolveOptions::default());
            o
        },
        DenoiseOptions::fig1(&topology),
    ] {
        let out = denoise(&mesh, &topology, &o, &mut |_, _| {}).unwrap();
        assert!(out.positions.iter().all(|p| p.is_finite()));
        assert!(out.normals.iter().all(|n| n.is_finite()));
        assert_eq!(out.positions[7], DVec3::splat(7.0));
    }
}

#[test]
fn bilateral_schedule_reaches_the_reference_quality() {
    // Zheng et al. 2011's reference implementation, +10 %.
    let targets = [
        ("Fandisk0.3", 3.84),
        ("Block0.4", 7.77),
        ("SharpSphere0.3", 9.12),
        ("Twelve0.5Impulsive", 7.61),
    ];
    for (pair, target) in targets {
        let noisy = load(&format!("denoising/{pair}/Noisy.obj"));
        let truth = load(&format!("denoising/{pair}/Original.obj"));
        let topology = Topology::new(&noisy);
        let mut o = options(20, 10);
        o.normal_filter = Filter::laplacian(1.0, 20).unwrap();
        o.normal_weights = NormalWeights::Bilateral {
            sigma_c: None,
            sigma_s: 0.35,
        };
        o.neighbours = FaceNeighbours::Vertex;
        o.face_constraints = FaceConstraints::none().with_boundary_fixed(&topology);
        o.fixed_vertices = topology.boundary_vertices().to_vec();
        let out = denoise(&noisy, &topology, &o, &mut |_, _| {}).unwrap();
        let c = compare(&noisy.with_positions(out.positions).unwrap(), &truth).unwrap();
        eprintln!(
            "{pair}: bilateral mean angle error {:.2}° (target ≤ {target}°)",
            c.mean_angle_deg
        );
        assert!(
            c.mean_angle_deg <= target,
            "{pair}: {:.3}° > {target}°",
            c.mean_angle_deg
        );
    }
}

#[test]
fn paper_algorithm_matches_the_best_taubin_smoothing_of_the_grid() {
    for pair in [
        "Fandisk0.3",
        "Block0.4",
        "SharpSphere0.3",
        "Twelve0.5Impulsive",
    ] {
        let noisy = load(&format!("denoising/{pair}/Noisy.obj"));
        let truth = load(&format!("denoising/{pair}/Original.obj"));
        let topology = Topology::new(&noisy);
        let error = |x: Vec<DVec3>| {
            compare(&noisy.with_positions(x).unwrap(), &truth)
                .unwrap()
                .mean_angle_deg
        };
        let best_taubin = [2, 5, 10, 20]
            .map(|s| error(taubin(&noisy, s)))
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        let run = |ns: usize, vs: usize| {
            let mut o = options(ns, vs);
            o.face_constraints = FaceConstraints::none().with_boundary_fixed(&topology);
            o.fixed_vertices = topology.boundary_vertices().to_vec();
            error(
                denoise(&noisy, &topology, &o, &mut |_, _| {})
                    .unwrap()
                    .positions,
            )
        };
        let mut best_grid = f64::INFINITY;
        for ns in [4, 10, 20, 40] {
            for vs in [10, 20] {
                best_grid = best_grid.min(run(ns, vs));
            }
        }
        let defaults = run(10, 10);
        eprintln!("{pair}: best Taubin {best_taubin:.2}°, paper best of grid {best_grid:.2}°, defaults {defaults:.2}°");
        assert!(best_grid <= 1.10 * best_taubin, "{pair}");
        assert!(defaults <= 1.15 * best_taubin, "{pair}");
    }
}

/// The exact solve with its default fidelity stays as close to the truth
/// as the paper's 10 steps on every benchmark pair, keeps the volume, and
/// converges quickly. (With ε = 10⁻⁴ the minimiser wandered off: on
/// Fandisk0.3 the volume grew 29 % and the normal error reached 44°.)
#[test]
fn default_solve_matches_the_steps_on_the_benchmark_pairs() {
    for name in [
        "Fandisk0.3",
        "Block0.4",
        "SharpSphere0.3",
        "Twelve0.5Impulsive",
    ] {
        let noisy = load(&format!("denoising/{name}/Noisy.obj"));
        let truth = load(&format!("denoising/{name}/Original.obj"));
        let topology = Topology::new(&noisy);
        let mut o = options(10, 10);
        let steps = denoise(&noisy, &topology, &o, &mut |_, _| {}).unwrap();
        o.integration = Integration::Solve(SolveOptions::default());
        let solved = denoise(&noisy, &topology, &o, &mut |_, _| {}).unwrap();
        let report = solved.solve.unwrap();
        let error = |p: Vec<DVec3>| compare(&noisy.with_positions(p).unwrap(), &truth).unwrap();
        let (a, b) = (error(steps.positions), error(solved.positions));
        eprintln!(
            "{name}: steps {:.3}°, solve {:.3}° in {} iterations, volume change {:+.3} %",
            a.mean_angle_deg,
            b.mean_angle_deg,
            report.iterations,
            b.volume_change.unwrap() * 100.0
        );
        assert!(
            report.converged() && report.iterations < 500,
            "{name}: {report:?}"
        );
        assert!(b.mean_angle_deg <= 1.03 * a.mean_angle_deg, "{name}");
        let volume = b.volume_change.unwrap();
        assert!(volume.abs() < 0.01, "{name}: {volume}");
        assert!(solved.psi_after < steps.psi_before, "{name}");
    }
}

/// Paper Fig. 10: with boundary vertices fixed, a noisy boundary stays as
/// long as it was noisy; pre-smoothing the boundary curves (2 Laplacian or
/// 2 Taubin steps) brings its length back towards the clean one, moves no
/// interior vertex before phase 1, and keeps pinned vertices.
#[test]
fn boundary_presmoothing_recovers_the_boundary_length() {
    let clean = load("models/face.obj");
    let topology = Topology::new(&clean);
    let noisy_positions =
        add_noise(&clean, &topology, 0.3, NoiseDirection::Random, None, 7).unwrap();
    let noisy = clean.with_positions(noisy_positions).unwrap();
    let boundary = topology.boundary_vertices();
    let l_clean = boundary_length(&topology, clean.positions());
    let error = |x: &[DVec3]| (boundary_length(&topology, x) / l_clean - 1.0).abs();
    let fig1 = DenoiseOptions::fig1(&topology);
    let plain = denoise(&noisy, &topology, &fig1, &mut |_, _| {}).unwrap();
    let e_plain = error(&plain.positions);
    let pin = (0..clean.vertex_count()).find(|&v| boundary[v]).unwrap();
    let mut pinned = vec![false; clean.vertex_count()];
    pinned[pin] = true;
    for filter in [
        Filter::laplacian(0.5, 2).unwrap(),
        Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, 2).unwrap(),
    ] {
        let p = BoundaryPresmoothing::new(filter).with_pinned(pinned.clone());
        let pre = presmooth_boundary(&noisy, &topology, &p).unwrap();
        for v in 0..clean.vertex_count() {
            if !boundary[v] || v == pin {
                assert_eq!(pre[v], noisy.positions()[v], "vertex {v} moved");
            }
        }
        let mut o = fig1.clone();
        o.boundary_presmoothing = Some(p);
        let out = denoise(&noisy, &topology, &o, &mut |_, _| {}).unwrap();
        // Boundary vertices keep their pre-smoothed positions in phase 2.
        for v in (0..clean.vertex_count()).filter(|&v| boundary[v]) {
            assert_eq!(out.positions[v], pre[v]);
        }
        let e = error(&out.positions);
        eprintln!("face.obj boundary length error: fixed {e_plain:.4}, pre-smoothed {e:.4}");
        assert!(e < 0.5 * e_plain, "pre-smoothed {e} vs fixed {e_plain}");
    }
    // A closed mesh has no boundary to smooth; a wrong pin mask is refused.
    let sphere = shapes::icosphere(2);
    let st = Topology::new(&sphere);
    let p = BoundaryPresmoothing::new(Filter::laplacian(0.5, 2).unwrap());
    assert_eq!(
        presmooth_boundary(&sphere, &st, &p).unwrap(),
        sphere.positions()
    );
    let bad = p.with_pinned(vec![false; 3]);
    assert!(presmooth_boundary(&sphere, &st, &bad).is_err());
}

/// Shape design by normals: the face normals of an ellipsoid (the sphere
/// squashed to half its height), integrated from the sphere with its poles
/// held, turn the sphere's faces towards them; its own normals leave a mesh
/// unchanged; bad normal fields are refused.
#[test]
fn integrating_edited_normals_moves_faces_towards_them() {
    let sphere = shapes::icosphere(3);
    let topology = Topology::new(&sphere);
    let squash = DVec3::new(1.0, 1.0, 0.5);
    let ellipsoid = sphere
        .with_positions(sphere.positions().iter().map(|p| *p * squash).collect())
        .unwrap();
    let target = face_normals(&ellipsoid);
    let angle = |x: &[DVec3]| {
        let n = face_normals(&sphere.with_positions(x.to_vec()).unwrap());
        n.iter()
            .zip(&target)
            .map(|(a, b)| a.dot(*b).clamp(-1.0, 1.0).acos().to_degrees())
            .sum::<f64>()
            / n.len() as f64
    };
    // Hold the two poles (the extreme z vertices) so the scale is fixed.
    let z = |v: usize| sphere.positions()[v].z;
    let top = (0..sphere.vertex_count())
        .max_by(|&a, &b| z(a).total_cmp(&z(b)))
        .unwrap();
    let bottom = (0..sphere.vertex_count())
        .min_by(|&a, &b| z(a).total_cmp(&z(b)))
        .unwrap();
    let mut fixed = vec![false; sphere.vertex_count()];
    fixed[top] = true;
    fixed[bottom] = true;
    let steps = Filter::laplacian(0.5, 10).unwrap();
    let solve = Integration::Solve(SolveOptions::default().with_fidelity(0.0));
    let before = angle(sphere.positions());
    let out = integrate_normals(
        &sphere,
        &topology,
        &target,
        &fixed,
        &steps,
        solve,
        &mut |_| {},
    )
    .unwrap();
    let after = angle(&out.positions);
    eprintln!("mean angle to the ellipsoid's normals: {before:.2}° -> {after:.2}°");
    assert!(after < 0.1 * before, "{before} -> {after}");
    assert!(out.psi_after < 1e-3 * out.psi_before);
    assert_eq!(out.positions[top], sphere.positions()[top]);
    // Non-unit normals are normalised: scaling the field changes nothing.
    let scaled: Vec<DVec3> = target.iter().map(|n| 3.0 * *n).collect();
    let again = integrate_normals(
        &sphere,
        &topology,
        &scaled,
        &fixed,
        &steps,
        solve,
        &mut |_| {},
    )
    .unwrap();
    assert!(max_move(&again.positions, &out.positions) < 1e-9);
    // A mesh's own normals: nothing to do.
    let own = face_normals(&sphere);
    let same = integrate_normals(
        &sphere,
        &topology,
        &own,
        &[],
        &steps,
        Integration::Steps,
        &mut |_| {},
    )
    .unwrap();
    assert!(max_move(&same.positions, sphere.positions()) < 1e-12);
    // Wrong count, NaN.
    assert!(integrate_normals(
        &sphere,
        &topology,
        &own[1..],
        &[],
        &steps,
        Integration::Steps,
        &mut |_| {}
    )
    .is_err());
    let mut bad = own.clone();
    bad[5] = DVec3::new(f64::NAN, 0.0, 1.0);
    let e = integrate_normals(
        &sphere,
        &topology,
        &bad,
        &[],
        &steps,
        Integration::Steps,
        &mut |_| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("face 5"), "{e}");
}
