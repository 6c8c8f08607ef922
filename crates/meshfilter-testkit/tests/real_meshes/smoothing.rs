//! Laplacian smoothing on real meshes: agreement with trimesh, the spectral
//! view of the filter, the paper's Fig. 2, and boundary shrinkage.

use faer::{Mat, Side};
use glam::DVec3;
use meshfilter::filter::smooth::{apply_filter, LoopOptions};
use meshfilter::filter::{Filter, Window, TAUBIN_LAMBDA, TAUBIN_MU};
use meshfilter::laplacian::constraints::{BoundaryMode, Constraints};
use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
use meshfilter::mesh::geometry::{boundary_length, signed_volume};
use meshfilter::{Mesh, Topology};
use meshfilter_testkit::load;

fn smooth(
    mesh: &Mesh,
    topology: &Topology,
    cost: EdgeCost,
    c: &Constraints,
    f: &Filter,
) -> Vec<DVec3> {
    let mut op = IsotropicLaplacian::new(mesh, topology, cost, c).unwrap();
    let mut x = mesh.positions().to_vec();
    apply_filter(&mut op, &mut x, f, LoopOptions::default(), &mut |_| {}).unwrap();
    x
}

fn golden(name: &str) -> Vec<DVec3> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    bytes
        .chunks_exact(24)
        .map(|c| {
            let f = |k: usize| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().unwrap());
            DVec3::new(f(0), f(1), f(2))
        })
        .collect()
}

#[test]
fn uniform_laplacian_and_taubin_agree_with_trimesh() {
    for name in ["fandisk", "cow", "spot"] {
        let mesh = load(&format!("models/{name}.obj"));
        let topology = Topology::new(&mesh);
        assert!(topology.is_closed() && topology.inconsistently_oriented_edges().is_empty());
        let diag = mesh.bounding_box_diagonal();
        for (filter_name, filter) in [
            ("laplacian", Filter::laplacian(TAUBIN_LAMBDA, 10).unwrap()),
            (
                "taubin",
                Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, 10).unwrap(),
            ),
        ] {
            let ours = smooth(
                &mesh,
                &topology,
                EdgeCost::Uniform,
                &Constraints::none(),
                &filter,
            );
            let theirs = golden(&format!("trimesh_{name}_{filter_name}.f64"));
            assert_eq!(ours.len(), theirs.len());
            let err = ours
                .iter()
                .zip(&theirs)
                .map(|(a, b)| (*a - *b).length())
                .fold(0.0, f64::max);
            assert!(
                err <= 1e-9 * diag,
                "{name} {filter_name}: max difference {err:e} (diagonal {diag})"
            );
        }
    }
}

/// Dense K = I − D⁻¹A of the uniform Laplacian, and its symmetrised form
/// S = D^{1/2} K D^{−1/2} = I − D^{−1/2} A D^{−1/2}.
fn symmetrised_uniform_k(topology: &Topology) -> Mat<f64> {
    let n = topology.vertex_count();
    let stars = topology.stars();
    Mat::from_fn(n, n, |i, j| {
        if i == j {
            return if stars.degree(i) > 0 { 1.0 } else { 0.0 };
        }
        if stars.row(i).binary_search(&(j as u32)).is_ok() {
            -1.0 / ((stars.degree(i) * stars.degree(j)) as f64).sqrt()
        } else {
            0.0
        }
    })
}

#[test]
fn filter_scales_each_eigenvector_of_k_by_its_transfer_function() {
    let mesh = load("models/decimated-knight.off");
    let topology = Topology::new(&mesh);
    let n = mesh.vertex_count();
    let evd = symmetrised_uniform_k(&topology)
        .self_adjoint_eigen(Side::Lower)
        .unwrap();
    let (u, s) = (evd.U(), evd.S().column_vector());
    let deg: Vec<f64> = (0..n).map(|i| topology.stars().degree(i) as f64).collect();
    let mut op =
        IsotropicLaplacian::new(&mesh, &topology, EdgeCost::Uniform, &Constraints::none()).unwrap();
    let filters = [
        Filter::laplacian(0.5, 10).unwrap(),
        Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, 10).unwrap(),
        Filter::windowed_sinc(0.1, 20, Window::Nuttall).unwrap(),
    ];
    for m in (0..n).step_by(7).chain([n - 1]) {
        let k = s[m];
        assert!((-1e-12..=2.0 + 1e-12).contains(&k));
        // Eigenvector of K: v = D^{−1/2} u, as a signal in the x coordinate.
        let v: Vec<DVec3> = (0..n)
            .map(|i| DVec3::new(u[(i, m)] / deg[i].sqrt(), 0.0, 0.0))
            .collect();
        let scale = v.iter().map(|p| p.x.abs()).fold(0.0, f64::max);
        for f in &filters {
            let mut y = v.clone();
            apply_filter(&mut op, &mut y, f, LoopOptions::default(), &mut |_| {}).unwrap();
            let expect = f.transfer(k);
            let err = y
                .iter()
                .zip(&v)
                .map(|(a, b)| (a.x - expect * b.x).abs())
                .fold(0.0, f64::max);
            assert!(
                err <= 1e-9 * scale,
                "mode {m} (k = {k}): {f:?} error {err:e}"
            );
        }
    }
}

#[test]
fn fig2_laplacian_shrinks_taubin_keeps_volume() {
    for name in ["models/spot.obj", "models/bumpy.off"] {
        let mesh = load(name);
        let topology = Topology::new(&mesh);
        let v0 = signed_volume(&mesh, mesh.positions());
        let c = Constraints::none();
        let lap = smooth(
            &mesh,
            &topology,
            EdgeCost::Uniform,
            &c,
            &Filter::laplacian(TAUBIN_LAMBDA, 10).unwrap(),
        );
        let tau = smooth(
            &mesh,
            &topology,
            EdgeCost::Uniform,
            &c,
            &Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, 10).unwrap(),
        );
        let lap_change = signed_volume(&mesh, &lap) / v0 - 1.0;
        let tau_change = signed_volume(&mesh, &tau) / v0 - 1.0;
        eprintln!(
            "{name}: volume change Laplacian {:.2} %, Taubin {:.3} %",
            100.0 * lap_change,
            100.0 * tau_change
        );
        assert!(
            lap_change < -0.02,
            "{name}: Laplacian changed the volume by only {lap_change}"
        );
        assert!(
            tau_change.abs() < 0.01,
            "{name}: Taubin changed the volume by {tau_change}"
        );
    }
}

/// Mean distance of boundary-loop vertices from their loop's centroid: a
/// measure of how much the loops shrink that, unlike length, is not changed
/// by straightening a zig-zag.
fn mean_loop_radius(topology: &Topology, x: &[DVec3]) -> f64 {
    let loops = topology.boundary_loops();
    let mut total = 0.0;
    for l in 0..loops.node_count() {
        let vs = loops.row(l);
        let c = vs.iter().map(|&v| x[v as usize]).sum::<DVec3>() / vs.len() as f64;
        total += vs
            .iter()
            .map(|&v| (x[v as usize] - c).length())
            .sum::<f64>();
    }
    total
}

#[test]
fn project_and_curve_boundaries_shrink_less_than_free() {
    // 10 Laplacian steps (the shrinking filter, where the effect is largest).
    let laplacian = Filter::laplacian(TAUBIN_LAMBDA, 10).unwrap();
    let taubin = Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, 10).unwrap();
    for name in ["models/face.obj", "models/camelhead.off"] {
        let mesh = load(name);
        let topology = Topology::new(&mesh);
        let l0 = boundary_length(&topology, mesh.positions());
        let r0 = mean_loop_radius(&topology, mesh.positions());
        let run = |mode: BoundaryMode, f: &Filter| {
            smooth(
                &mesh,
                &topology,
                EdgeCost::Uniform,
                &Constraints::none().with_boundary(mode),
                f,
            )
        };
        let length_change = |mode, f| (boundary_length(&topology, &run(mode, f)) / l0 - 1.0).abs();
        let radius_change = |mode, f| (mean_loop_radius(&topology, &run(mode, f)) / r0 - 1.0).abs();
        let [free, project, curve] = [
            BoundaryMode::Free,
            BoundaryMode::Project,
            BoundaryMode::Curve,
        ]
        .map(|m| length_change(m, &laplacian));
        let curve_taubin_radius = radius_change(BoundaryMode::Curve, &taubin);
        eprintln!(
            "{name}: Laplacian boundary length change free {free:.4}, project {project:.4}, curve {curve:.4}; \
             Taubin curve loop radius change {curve_taubin_radius:.4}"
        );
        assert!(project < free, "{name}: project {project} >= free {free}");
        if name == "models/face.obj" {
            // face.obj: free 6.0 %, project 0.95 %, curve 2.1 %.
            assert!(curve < free, "{name}: curve {curve} >= free {free}");
        } else {
            // camelhead's neck cut is a zig-zag: smoothing it as a curve
            // straightens it, so its length drops (Laplacian 9.6 %, Taubin
            // 3.9 %) while the loop itself keeps its size under Taubin.
            assert!(
                curve_taubin_radius < 0.005,
                "{name}: Taubin curve changed the loop radius by {curve_taubin_radius}"
            );
        }
    }
}
