//! The direct (sparse Cholesky) integration against the conjugate-gradient
//! one on every carried triangle mesh: the same minimiser of
//! ψ + ε Σ‖x − x⁰‖², to 1e-8 of the bounding-box diagonal.

use meshfilter::integrate::{minimise_psi, PsiSolver, SolveMethod, SolveOptions};
use meshfilter::laplacian::AnisotropicLaplacian;
use meshfilter::measure::noise::{add_noise, NoiseDirection};
use meshfilter::mesh::geometry::face_normals;
use meshfilter::Topology;
use meshfilter_testkit::{all_meshes, load};

#[test]
fn cholesky_equals_conjugate_gradients_on_the_triangle_meshes() {
    let mut checked = 0;
    for rel in all_meshes() {
        let mesh = load(&rel);
        // Up to 15,000 vertices: CG to 1e-13 on the bunny and the face
        // took most of this test's time and adds no case.
        if mesh.faces().any(|f| f.len() != 3) || mesh.vertex_count() > 15_000 {
            continue;
        }
        let topology = Topology::new(&mesh);
        // Integrate the clean normals from a noisy start.
        let start = add_noise(&mesh, &topology, 0.3, NoiseDirection::Normal, None, 7).unwrap();
        let normals = face_normals(&mesh);
        let op = AnisotropicLaplacian::new(&topology, &normals, &[]).unwrap();
        let diagonal = mesh.bounding_box_diagonal();
        for fidelity in [0.3, 0.01] {
            let options = SolveOptions::default()
                .with_fidelity(fidelity)
                .with_tolerance(1e-13)
                .with_max_iterations(20_000);
            let mut cg = start.clone();
            let a = minimise_psi(
                &topology,
                &normals,
                &op,
                &mut cg,
                options.with_method(SolveMethod::ConjugateGradient),
            )
            .unwrap();
            let mut direct = start.clone();
            let b = minimise_psi(
                &topology,
                &normals,
                &op,
                &mut direct,
                options.with_method(SolveMethod::Cholesky),
            )
            .unwrap();
            assert_eq!(b.method, SolveMethod::Cholesky);
            assert!(b.factor_bytes > 0);
            let worst = cg
                .iter()
                .zip(&direct)
                .map(|(p, q)| (*p - *q).length())
                .fold(0.0, f64::max);
            eprintln!(
                "{rel} ε={fidelity}: cg {} iterations, cholesky {} ({} KB factor), max difference {:.2e} of the diagonal",
                a.iterations,
                b.iterations,
                b.factor_bytes >> 10,
                worst / diagonal
            );
            assert!(a.converged() && b.converged(), "{rel}: {a:?} {b:?}");
            assert!(b.iterations <= 5, "{rel}: {b:?}");
            assert!(worst <= 1e-8 * diagonal, "{rel} ε={fidelity}: {worst:e}");
        }
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} triangle meshes");
}

#[test]
fn one_analysis_serves_new_normals_and_refuses_another_fixed_set() {
    let mesh = meshfilter::shapes::icosphere(3);
    let topology = Topology::new(&mesh);
    let normals = face_normals(&mesh);
    let mut fixed = vec![false; mesh.vertex_count()];
    fixed[0] = true;
    let op = AnisotropicLaplacian::new(&topology, &normals, &fixed).unwrap();
    let mut solver = PsiSolver::new(&op).unwrap();
    assert_eq!(solver.free_vertex_count(), mesh.vertex_count() - 1);
    // Normals of a sphere squashed along z: a second field on the same analysis.
    let squashed: Vec<_> = mesh
        .positions()
        .iter()
        .map(|p| glam::DVec3::new(p.x, p.y, 0.5 * p.z))
        .collect();
    let target = mesh.with_positions(squashed).unwrap();
    let second = face_normals(&target);
    let op2 = AnisotropicLaplacian::new(&topology, &second, &fixed).unwrap();
    // An edit: twenty faces' normals turned by 0.5° (the kept factor serves;
    // the squashed sphere's normals, everywhere different, need a new one).
    let turn = glam::DMat3::from_rotation_x(0.5f64.to_radians());
    let edited: Vec<_> = normals
        .iter()
        .enumerate()
        .map(|(f, n)| if f < 20 { turn * *n } else { *n })
        .collect();
    let op3 = AnisotropicLaplacian::new(&topology, &edited, &fixed).unwrap();
    let fields = [
        (&normals, &op, Some(false)),
        (&edited, &op3, Some(true)),
        (&second, &op2, Some(false)),
    ];
    for (n, op, reused) in fields {
        let mut x = mesh.positions().to_vec();
        let o = SolveOptions::default().with_fidelity(0.01);
        let direct = solver.solve(&topology, n, op, &mut x, o).unwrap();
        eprintln!("{direct:?}");
        if let Some(reused) = reused {
            assert_eq!(direct.factor_reused, reused, "{direct:?}");
        }
        let mut y = mesh.positions().to_vec();
        let cg = minimise_psi(
            &topology,
            n,
            op,
            &mut y,
            o.with_method(SolveMethod::ConjugateGradient),
        )
        .unwrap();
        assert!(direct.converged() && cg.converged());
        let worst = x
            .iter()
            .zip(&y)
            .map(|(p, q)| (*p - *q).length())
            .fold(0.0, f64::max);
        assert!(worst < 1e-7, "{worst:e}");
    }
    let other = AnisotropicLaplacian::new(&topology, &normals, &[]).unwrap();
    let mut x = mesh.positions().to_vec();
    let err = solver
        .solve(&topology, &normals, &other, &mut x, SolveOptions::default())
        .unwrap_err();
    assert!(err.to_string().contains("fixed vertices differ"), "{err}");
}

#[test]
fn the_direct_solver_handles_degenerate_and_tiny_systems() {
    use meshfilter::glam::DVec3;
    use meshfilter::Mesh;
    // Two squares sharing an edge with a third face on it (singular edge),
    // a collapsed face, an isolated vertex; then a single triangle; then a
    // mesh whose every vertex is fixed.
    let p = vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::new(1.0, 1.0, 0.1),
        DVec3::Y,
        DVec3::new(0.0, -1.0, 0.2),
        DVec3::new(0.5, 0.3, 1.0),
        DVec3::X,
        DVec3::splat(7.0),
    ];
    let faces: &[[u32; 3]] = &[[0, 1, 2], [0, 2, 3], [1, 0, 4], [0, 1, 5], [1, 6, 2]];
    let cases = [
        (Mesh::from_faces(p, faces).unwrap(), false),
        (
            Mesh::from_faces(vec![DVec3::ZERO, DVec3::X, DVec3::Y], &[[0u32, 1, 2]]).unwrap(),
            false,
        ),
        (meshfilter::shapes::icosphere(1), true),
    ];
    for (mesh, all_fixed) in cases {
        let topology = Topology::new(&mesh);
        let normals: Vec<DVec3> = face_normals(&mesh)
            .iter()
            .map(|n| (*n + 0.3 * DVec3::X).normalize_or_zero())
            .collect();
        let fixed = if all_fixed {
            vec![true; mesh.vertex_count()]
        } else {
            Vec::new()
        };
        let op = AnisotropicLaplacian::new(&topology, &normals, &fixed).unwrap();
        for fidelity in [0.0, 0.3] {
            let mut x = mesh.positions().to_vec();
            let options = SolveOptions::default()
                .with_fidelity(fidelity)
                .with_method(SolveMethod::Cholesky);
            let report = minimise_psi(&topology, &normals, &op, &mut x, options).unwrap();
            assert!(x.iter().all(|p| p.is_finite()), "{report:?}");
            if all_fixed {
                assert_eq!(x, mesh.positions());
            }
        }
    }
}
