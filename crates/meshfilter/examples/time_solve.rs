//! The exact integration's two solvers on tori, for `bench/solve.sh`:
//!
//! ```text
//! time_solve VERTICES [FIDELITY] [RIGIDITY] [CG_BUDGET]
//! ```
//!
//! A torus of about VERTICES vertices (10 of them fixed) with noise along
//! its normals integrates its clean normals (ε = FIDELITY, default 0; η =
//! RIGIDITY, default the CLI's: 0.01 at ε = 0, else 0; η = 0 is the system
//! of meshfilter before the direct solver). Printed, one `key value` per line:
//! the direct solver's analysis, first solve (factorisation + iterations),
//! solves after an edit of 2 % of the normals by 2° (the kept factor as
//! preconditioner) and by 10°, one with new normals everywhere (a new
//! factorisation on the same analysis); then CG to the
//! same residual, given at most CG_BUDGET (default 10) times the direct
//! solver's whole time: if it has not converged by then, the direct solver
//! is more than CG_BUDGET times faster.

use meshfilter::integrate::{minimise_psi, PsiSolver, SolveMethod, SolveOptions};
use meshfilter::laplacian::AnisotropicLaplacian;
use meshfilter::measure::noise::{add_noise, NoiseDirection};
use meshfilter::mesh::geometry::face_normals;
use meshfilter::{glam::DMat3, shapes, Topology};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let vertices: f64 = args
        .get(1)
        .and_then(|a| a.parse().ok())
        .expect("usage: time_solve VERTICES [FIDELITY] [RIGIDITY] [CG_BUDGET]");
    let fidelity: f64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(0.0);
    let rigidity: Option<f64> = args.get(3).and_then(|a| a.parse().ok());
    let budget: f64 = args.get(4).and_then(|a| a.parse().ok()).unwrap_or(10.0);
    let major = (2.0 * vertices).sqrt().round() as usize;
    let mesh = shapes::torus(major, major / 2);
    let topology = Topology::new(&mesh);
    let start = add_noise(&mesh, &topology, 0.3, NoiseDirection::Normal, None, 1).unwrap();
    let normals = face_normals(&mesh);
    let n = mesh.vertex_count();
    let mut fixed = vec![false; n];
    for k in 0..10 {
        fixed[k * n / 10] = true;
    }
    let options = SolveOptions::default()
        .with_fidelity(fidelity)
        .with_default_rigidity()
        .with_max_iterations(1_000_000);
    let options = match rigidity {
        Some(eta) => options.with_rigidity(eta),
        None => options,
    };
    println!("vertices {n}");
    println!("fidelity {fidelity}");
    println!("rigidity {}", options.rigidity);
    let op = AnisotropicLaplacian::new(&topology, &normals, &fixed).unwrap();
    let t = Instant::now();
    let mut solver = PsiSolver::new(&op).unwrap();
    let analysis = t.elapsed().as_secs_f64();
    let mut x = start.clone();
    let first = solver
        .solve(&topology, &normals, &op, &mut x, options)
        .unwrap();
    let direct = t.elapsed().as_secs_f64();
    println!("factor_mb {}", solver.factor_bytes() >> 20);
    println!(
        "factor_bytes_per_vertex {}",
        solver.factor_bytes() / n as u64
    );
    println!("analysis_s {analysis:.3}");
    println!("first_solve_s {:.3}", direct - analysis);
    println!("direct_total_s {direct:.3}");
    println!("direct_iterations {}", first.iterations);
    println!("direct_residual {:.3e}", first.relative_residual);
    // New normals on the same connectivity: 2 % of the faces turned by 2°
    // (a step of an interactive drag: the kept factor serves), then by 10°
    // (a new factorisation).
    for degrees in [2.0f64, 10.0] {
        let turn = DMat3::from_rotation_x(degrees.to_radians());
        let edited: Vec<_> = normals
            .iter()
            .enumerate()
            .map(|(f, m)| {
                if f < normals.len() / 50 {
                    turn * *m
                } else {
                    *m
                }
            })
            .collect();
        let op2 = AnisotropicLaplacian::new(&topology, &edited, &fixed).unwrap();
        let mut y = start.clone();
        let t2 = Instant::now();
        let second = solver
            .solve(&topology, &edited, &op2, &mut y, options)
            .unwrap();
        let again = t2.elapsed().as_secs_f64();
        println!("edit_{degrees}deg_solve_s {again:.3}");
        println!("edit_{degrees}deg_iterations {}", second.iterations);
        println!("edit_{degrees}deg_factor_reused {}", second.factor_reused);
        println!("edit_{degrees}deg_over_first {:.3}", again / direct);
    }
    // New normals everywhere (the noisy start's own): the kept factor does
    // not serve, the solver factorises again.
    let noisy = face_normals(&mesh.with_positions(start.clone()).unwrap());
    let op3 = AnisotropicLaplacian::new(&topology, &noisy, &fixed).unwrap();
    let mut w = mesh.positions().to_vec();
    let t5 = Instant::now();
    let third = solver
        .solve(&topology, &noisy, &op3, &mut w, options)
        .unwrap();
    let global = t5.elapsed().as_secs_f64();
    println!("global_solve_s {global:.3}");
    println!("global_iterations {}", third.iterations);
    println!("global_factor_reused {}", third.factor_reused);
    println!("global_over_first {:.3}", global / direct);
    drop(solver);
    // CG: the time per iteration, then as many as the budget allows.
    let cg = options
        .with_method(SolveMethod::ConjugateGradient)
        .with_tolerance(first.relative_residual.max(1e-10));
    let mut z = start.clone();
    let t3 = Instant::now();
    minimise_psi(
        &topology,
        &normals,
        &op,
        &mut z,
        cg.with_max_iterations(200),
    )
    .unwrap();
    let per_iteration = t3.elapsed().as_secs_f64() / 200.0;
    // Iteration times vary: allow 1.5× the budget's estimate, then report
    // the time it took.
    let allowed = (1.5 * (budget * direct) / per_iteration).max(200.0) as usize;
    let mut z = start;
    let t4 = Instant::now();
    let report = minimise_psi(
        &topology,
        &normals,
        &op,
        &mut z,
        cg.with_max_iterations(allowed),
    )
    .unwrap();
    let cg_time = t4.elapsed().as_secs_f64();
    println!("cg_iterations {}", report.iterations);
    println!("cg_s {cg_time:.3}");
    println!("cg_residual {:.3e}", report.relative_residual);
    println!("cg_converged {}", report.converged());
    println!(
        "cg_over_direct {}{:.1}",
        if report.converged() { "" } else { ">" },
        cg_time / direct
    );
}
