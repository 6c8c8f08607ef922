//! Smoothing throughput on a generated 10⁶-vertex torus: topology, operator
//! build and 10 Taubin steps (uniform weights; 1/edge-length weights
//! recomputed before every step), and single steps; the topology also on an
//! open grid, and the topology and the uniform job on the torus in shuffled
//! order (scan-like), also renumbered for locality as the CLI does; six
//! steps in one pass. Run with
//! `cargo bench -p meshfilter-testkit --bench smooth`. Also the kernels' exponential
//! alone (`exp_in_place_160k`).

use meshfilter::filter::smooth::{filtered, LoopOptions};
use meshfilter::filter::{Filter, TAUBIN_LAMBDA, TAUBIN_MU};
use meshfilter::laplacian::constraints::Constraints;
use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian, Smoother};
use meshfilter::mesh::reorder::Reordering;
use meshfilter::{shapes, Mesh, Topology};
use std::sync::LazyLock;

static TORUS: LazyLock<Mesh> = LazyLock::new(|| shapes::torus(1000, 1000));
/// An open mesh of the same size (boundary edges on its four sides).
static GRID: LazyLock<Mesh> = LazyLock::new(|| shapes::grid(1000, 1000));
/// The torus with its vertices and faces in a pseudo-random order, as in
/// many scanned meshes: the stars' rows are no longer all alike.
static SHUFFLED: LazyLock<Mesh> = LazyLock::new(|| shapes::shuffled(&TORUS, 0));

/// The torus with one face flipped: two edges become inconsistently
/// oriented, and the stars take the general builder after the
/// one-entry-per-corner one gives up.
static FLIPPED: LazyLock<Mesh> = LazyLock::new(|| {
    let torus = &*TORUS;
    let mut faces: Vec<Vec<u32>> = torus.faces().map(<[u32]>::to_vec).collect();
    let middle = faces.len() / 2;
    faces[middle].reverse();
    Mesh::from_faces(torus.positions().to_vec(), &faces).unwrap()
});

fn main() {
    divan::main();
}

fn taubin(mesh: &Mesh, cost: EdgeCost, nonlinear: bool) -> Vec<glam::DVec3> {
    let topology = Topology::new(mesh);
    let c = Constraints::none();
    let mut op = IsotropicLaplacian::new(mesh, &topology, cost, &c)
        .unwrap()
        .with_nonlinear(nonlinear);
    let f = Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, 10).unwrap();
    filtered(
        &mut op,
        mesh.positions(),
        &f,
        LoopOptions::default(),
        &mut |_| {},
    )
    .unwrap()
}

#[divan::bench(sample_count = 10)]
fn topology_1m(b: divan::Bencher) {
    let mesh = &*TORUS;
    b.bench(|| Topology::new(divan::black_box(mesh)));
}

#[divan::bench(sample_count = 10)]
fn topology_open_1m(b: divan::Bencher) {
    let mesh = &*GRID;
    b.bench(|| Topology::new(divan::black_box(mesh)));
}

#[divan::bench(sample_count = 10)]
fn topology_flipped_face_1m(b: divan::Bencher) {
    let mesh = &*FLIPPED;
    b.bench(|| Topology::new(divan::black_box(mesh)));
}

#[divan::bench(sample_count = 10)]
fn topology_shuffled_1m(b: divan::Bencher) {
    let mesh = &*SHUFFLED;
    b.bench(|| Topology::new(divan::black_box(mesh)));
}

#[divan::bench(sample_count = 10)]
fn taubin10_uniform_1m(b: divan::Bencher) {
    let mesh = &*TORUS;
    b.bench(|| taubin(divan::black_box(mesh), EdgeCost::Uniform, false));
}

#[divan::bench(sample_count = 10)]
fn taubin10_uniform_shuffled_1m(b: divan::Bencher) {
    let mesh = &*SHUFFLED;
    b.bench(|| taubin(divan::black_box(mesh), EdgeCost::Uniform, false));
}

/// The shuffled torus renumbered along a Morton curve: neighbours are
/// near in index but, unlike the generated torus, rows do not all look
/// alike (as in real meshes).
static REORDERED: LazyLock<Mesh> = LazyLock::new(|| Reordering::spatial(&SHUFFLED).0);

#[divan::bench(sample_count = 10)]
fn topology_reordered_1m(b: divan::Bencher) {
    let mesh = &*REORDERED;
    b.bench(|| Topology::new(divan::black_box(mesh)));
}

/// Renumbering the shuffled torus along a Morton curve (what the CLI does
/// to meshes whose order has no locality).
#[divan::bench(sample_count = 10)]
fn reorder_shuffled_1m(b: divan::Bencher) {
    let mesh = &*SHUFFLED;
    b.bench(|| Reordering::spatial(divan::black_box(mesh)));
}

/// The shuffled torus's uniform job as the CLI runs it: renumbered, then
/// topology, operator and 10 Taubin steps, then the result put back in the
/// input order.
#[divan::bench(sample_count = 10)]
fn taubin10_uniform_shuffled_reordered_1m(b: divan::Bencher) {
    let mesh = &*SHUFFLED;
    b.bench(|| {
        let (internal, order) = Reordering::for_locality(divan::black_box(mesh)).unwrap();
        order.vertices_to_input(&taubin(&internal, EdgeCost::Uniform, false))
    });
}

#[divan::bench(sample_count = 10)]
fn taubin10_fujiwara_nonlinear_1m(b: divan::Bencher) {
    let mesh = &*TORUS;
    b.bench(|| taubin(divan::black_box(mesh), EdgeCost::Fujiwara, true));
}

#[divan::bench(args = [EdgeCost::Uniform, EdgeCost::Fujiwara, EdgeCost::Cotangent], sample_count = 20)]
fn one_step_1m(b: divan::Bencher, cost: EdgeCost) {
    let mesh = &*TORUS;
    let topology = Topology::new(mesh);
    let c = Constraints::none();
    let op = IsotropicLaplacian::new(mesh, &topology, cost, &c).unwrap();
    let mut out = vec![glam::DVec3::ZERO; mesh.vertex_count()];
    op.step(mesh.positions(), 0.5, &mut out); // builds stored weights
    b.bench_local(|| op.step(divan::black_box(mesh.positions()), 0.5, &mut out));
}

/// One fused λ|μ pair (two steps in one cache-blocked pass); Fujiwara
/// weights recomputed before each of the two steps.
#[divan::bench(args = [EdgeCost::Uniform, EdgeCost::Fujiwara], sample_count = 20)]
fn fused_pair_1m(b: divan::Bencher, cost: EdgeCost) {
    let mesh = &*TORUS;
    let topology = Topology::new(mesh);
    let c = Constraints::none();
    let nonlinear = cost == EdgeCost::Fujiwara;
    let mut op = IsotropicLaplacian::new(mesh, &topology, cost, &c)
        .unwrap()
        .with_nonlinear(nonlinear);
    let mut out = vec![glam::DVec3::ZERO; mesh.vertex_count()];
    b.bench_local(|| {
        let x = divan::black_box(mesh.positions());
        assert!(op.fused_pair(x, [TAUBIN_LAMBDA, TAUBIN_MU], nonlinear, &mut out));
    });
}

/// The torus's shuffled copy renumbered as the CLI does (2.5 % of the
/// star entries far apart: no fused pairs, passes of several steps).
static RENUMBERED: LazyLock<Mesh> = LazyLock::new(|| Reordering::spatial(&SHUFFLED).0);

/// Six steps in one pass over the parts of the rows and their rings
/// (`Smoother::fused_steps`; the parts are built before timing) on the
/// renumbered scan, against six single steps on the same mesh.
#[divan::bench(args = ["one pass", "single steps"], sample_count = 20)]
fn six_steps_renumbered_scan_1m(b: divan::Bencher, how: &str) {
    let mesh = &*RENUMBERED;
    let topology = Topology::new(mesh);
    let c = Constraints::none();
    let mut op = IsotropicLaplacian::new(mesh, &topology, EdgeCost::Uniform, &c).unwrap();
    let mut out = vec![glam::DVec3::ZERO; mesh.vertex_count()];
    let mut other = out.clone();
    let lambdas = [TAUBIN_LAMBDA, TAUBIN_MU].repeat(3);
    let depth = op.fused_steps(mesh.positions(), &lambdas, false, &mut out);
    assert_eq!(depth, 6, "steps in a pass");
    b.bench_local(|| {
        let x = divan::black_box(mesh.positions());
        match how {
            "one pass" => {
                op.fused_steps(x, &lambdas, false, &mut out);
            }
            _ => {
                op.step(x, lambdas[0], &mut out);
                for pair in lambdas[1..].chunks(2) {
                    op.step(&out, pair[0], &mut other);
                    if let Some(&l) = pair.get(1) {
                        op.step(&other, l, &mut out);
                    }
                }
            }
        }
    });
}

/// One sphere step over the 2·10⁶ faces of the torus (steps per second =
/// 1 / time); bilateral and guided include their weight refresh, as every
/// step does (guided: the cad preset's wide scale, radius 3, σ_s 2,
/// σ_r 0.2, the guidance normals computed in the refresh).
#[divan::bench(args = ["uniform", "bilateral", "guided"], sample_count = 10)]
fn normal_step_2m_faces(b: divan::Bencher, weights: &str) {
    use meshfilter::laplacian::constraints::FaceConstraints;
    use meshfilter::laplacian::sphere::{FaceNeighbours, NormalWeights, SphereLaplacian};
    let mesh = &*TORUS;
    let topology = Topology::new(mesh);
    let (w, neighbours) = match weights {
        "uniform" => (NormalWeights::Uniform, FaceNeighbours::Edge),
        "bilateral" => (
            NormalWeights::Bilateral {
                sigma_c: None,
                sigma_s: 0.35,
            },
            FaceNeighbours::Edge,
        ),
        _ => (
            NormalWeights::Guided {
                sigma_s: meshfilter::denoise::WIDE_GUIDED_SIGMA_S,
                sigma_r: meshfilter::denoise::WIDE_GUIDED_SIGMA_R,
            },
            FaceNeighbours::Radius(meshfilter::denoise::WIDE_GUIDED_RADIUS),
        ),
    };
    let mut op =
        SphereLaplacian::new(mesh, &topology, w, neighbours, &FaceConstraints::none()).unwrap();
    let n = meshfilter::mesh::geometry::face_normals(mesh);
    let mut out = vec![glam::DVec3::ZERO; n.len()];
    b.bench_local(|| {
        op.refresh_and_step(divan::black_box(&n), 0.5, &mut out);
    });
}

/// The torus's positions with noise of `sigma` mean edges along the
/// normals (seed 1); `topology` is the torus's.
fn noisy_torus(topology: &Topology, sigma: f64) -> Vec<glam::DVec3> {
    use meshfilter::measure::noise::{add_noise, NoiseDirection};
    add_noise(&TORUS, topology, sigma, NoiseDirection::Normal, None, 1).unwrap()
}

/// One step of Sun et al.'s vertex update (guided filtering's phase 2,
/// ten per round) on the 10⁶-vertex torus, towards normals of a noisy
/// copy: memory traffic, not arithmetic, bounds it.
#[divan::bench(sample_count = 20)]
fn sun_step_1m(b: divan::Bencher) {
    use meshfilter::laplacian::SunUpdate;
    let (topology, noisy, normals) = vertex_step_input();
    let sun = SunUpdate::new(&topology, &normals, &[]).unwrap();
    bench_vertex_step(b, &sun, &noisy, 1.0);
}

/// Times one `op.step(noisy, lambda, ·)`.
fn bench_vertex_step(
    b: divan::Bencher,
    op: &impl meshfilter::laplacian::Smoother,
    noisy: &[glam::DVec3],
    lambda: f64,
) {
    let mut out = vec![glam::DVec3::ZERO; noisy.len()];
    b.bench_local(|| op.step(divan::black_box(noisy), lambda, &mut out));
}

/// The 10⁶-vertex torus's topology, a noisy copy of its positions and
/// its clean face normals: what a vertex step moves, and towards what.
fn vertex_step_input() -> (Topology, Vec<glam::DVec3>, Vec<glam::DVec3>) {
    let mesh = &*TORUS;
    let topology = Topology::new(mesh);
    let noisy = noisy_torus(&topology, 0.3);
    (
        topology,
        noisy,
        meshfilter::mesh::geometry::face_normals(mesh),
    )
}

/// One step of the anisotropic Laplacian (the organic and fig1 presets'
/// phase 2, 5-160 steps a run) on the 10⁶-vertex torus, towards normals
/// of a noisy copy.
#[divan::bench(sample_count = 20)]
fn anisotropic_step_1m(b: divan::Bencher) {
    use meshfilter::laplacian::AnisotropicLaplacian;
    let (topology, noisy, normals) = vertex_step_input();
    let op = AnisotropicLaplacian::new(&topology, &normals, &[]).unwrap();
    bench_vertex_step(b, &op, &noisy, 0.5);
}

/// The full default `denoise` (topology, 10 sphere steps, anisotropic
/// weights, 10 vertex steps, flipped faces repaired, as the CLI runs it)
/// on the noisy 10⁶-vertex torus.
#[divan::bench(sample_count = 5)]
fn denoise_default_1m(b: divan::Bencher) {
    use meshfilter::denoise::{denoise, DenoiseOptions};
    let mesh = &*TORUS;
    let noisy = mesh
        .with_positions(noisy_torus(&Topology::new(mesh), 0.2))
        .unwrap();
    b.bench(|| {
        let topology = Topology::new(&noisy);
        let mut o = DenoiseOptions::fig1(&topology).with_keep_orientation(true);
        o.normal_filter = Filter::laplacian(0.5, 10).unwrap();
        denoise(&noisy, &topology, &o, &mut |_, _| {})
            .unwrap()
            .positions
    });
}

/// The noisy Fandisk0.3 of the benchmark pairs (6,475 vertices).
static FANDISK: LazyLock<Mesh> = LazyLock::new(|| {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/meshes/denoising/Fandisk0.3/Noisy.obj"
    );
    meshfilter_io::read_mesh(std::path::Path::new(path), None)
        .unwrap()
        .mesh
});

/// `denoise --preset cad --spatial-sigma 1` on Fandisk0.3 without the CLI around
/// it: guided normal filtering at the reference's scale, 20 rounds of one
/// normal step and 10 steps of Sun et al.'s update, as `bench/gmnf.sh`
/// times the whole process.
#[divan::bench(sample_count = 20)]
fn denoise_guided_fandisk(b: divan::Bencher) {
    bench_denoise_fandisk(b, &meshfilter::denoise::DenoiseOptions::guided());
}

/// `denoise --preset cad` on Fandisk0.3: the same at both spatial scales,
/// one kept.
#[divan::bench(sample_count = 10)]
fn denoise_cad_fandisk(b: divan::Bencher) {
    bench_denoise_fandisk(b, &meshfilter::denoise::DenoiseOptions::cad());
}

fn bench_denoise_fandisk(b: divan::Bencher, options: &meshfilter::denoise::DenoiseOptions) {
    let mesh = &*FANDISK;
    b.bench(|| {
        let topology = Topology::new(mesh);
        meshfilter::denoise::denoise(mesh, &topology, options, &mut |_, _| {})
            .unwrap()
            .positions
    });
}

/// Bilateral normal filtering in Zheng et al.'s schedule (20 sphere steps
/// of λ = 1 over vertex neighbours, 10 vertex steps) on Fandisk0.3.
#[divan::bench(sample_count = 20)]
fn denoise_bilateral_fandisk(b: divan::Bencher) {
    use meshfilter::denoise::{denoise, DenoiseOptions};
    use meshfilter::laplacian::sphere::{FaceNeighbours, NormalWeights, DEFAULT_SIGMA_S};
    let mesh = &*FANDISK;
    b.bench(|| {
        let topology = Topology::new(mesh);
        let mut o = DenoiseOptions::new(
            Filter::laplacian(1.0, 20).unwrap(),
            Filter::laplacian(0.5, 10).unwrap(),
        );
        o.normal_weights = NormalWeights::Bilateral {
            sigma_c: None,
            sigma_s: DEFAULT_SIGMA_S,
        };
        o.neighbours = FaceNeighbours::Vertex;
        denoise(mesh, &topology, &o, &mut |_, _| {})
            .unwrap()
            .positions
    });
}

/// `denoise --preset organic` on Fandisk0.3 without the CLI around it: the
/// plan (the noise estimate and the choice of normal steps from it) and its
/// run, the yardstick of `estimate_noise_fandisk`.
#[divan::bench(sample_count = 20)]
fn denoise_organic_fandisk(b: divan::Bencher) {
    use meshfilter::denoise::{DenoiseRequest, Preset};
    let mesh = &*FANDISK;
    let mut request = DenoiseRequest::default();
    request.preset = Some(Preset::Organic);
    b.bench(|| {
        let topology = Topology::new(mesh);
        let plan = request.resolve(mesh, &topology).unwrap();
        plan.run(mesh, &topology, &mut |_, _| {}).unwrap()
    });
}

/// The noise estimate every preset's plan makes (4096 quadric fits, a
/// least-squares and a robust pass) on Fandisk0.3, topology included as
/// `denoise` builds it; issue 36 asks for at most a tenth of an organic
/// run.
#[divan::bench(sample_count = 30)]
fn estimate_noise_fandisk(b: divan::Bencher) {
    let mesh = &*FANDISK;
    b.bench(|| {
        let topology = Topology::new(mesh);
        meshfilter::measure::noise_level::estimate_noise(mesh, &topology)
    });
}

/// [`estimate_noise_fandisk`] with the topology built beforehand, as a
/// plan finds it: the estimate's own cost, what issue 36 bounds.
#[divan::bench(sample_count = 30)]
fn estimate_noise_only_fandisk(b: divan::Bencher) {
    let mesh = &*FANDISK;
    let topology = Topology::new(mesh);
    b.bench(|| meshfilter::measure::noise_level::estimate_noise(mesh, &topology));
}

/// The Gaussian kernels' exponential over 160,000 arguments in [−10, 0]
/// (about the entries of one bilateral step on Fandisk0.3 times twelve),
/// one thread: `meshfilter::laplacian::exp`'s vector loop.
#[divan::bench(sample_count = 50)]
fn exp_in_place_160k(b: divan::Bencher) {
    let args: Vec<f64> = (0..160_000).map(|k| -((k % 1000) as f64) * 0.01).collect();
    b.with_inputs(|| args.clone())
        .bench_local_refs(|xs| meshfilter::laplacian::exp::exp_in_place(xs));
}

/// The summary after a smoothing job on the shuffled (scan-like) torus:
/// `metrics::change` with a few faces turned over by the filter, on a
/// topology whose edges were never built (as after `smooth`). It judged
/// those faces by building the edges and dual graph of the whole mesh (2
/// of the 2.2M-vertex scan job's 4 seconds); now by their own
/// neighbourhoods.
#[divan::bench(sample_count = 10)]
fn summary_with_a_few_flips_1m(b: divan::Bencher) {
    let mesh = &*SHUFFLED;
    let mut after = mesh.positions().to_vec();
    // Turn a few faces over: one corner of every 100,000th face reflected
    // across the midpoint of the opposite edge.
    for f in (0..mesh.face_count()).step_by(100_000) {
        let face = mesh.face(f);
        let p = |k: usize| mesh.positions()[face[k] as usize];
        after[face[0] as usize] = p(1) + p(2) - p(0);
    }
    let flipped =
        meshfilter::measure::metrics::change(mesh, &Topology::new(mesh), &after).flipped_faces;
    assert!(flipped > 0, "no face turned over");
    b.with_inputs(|| Topology::new(mesh))
        .bench_local_refs(|topology| meshfilter::measure::metrics::change(mesh, topology, &after));
}
