//! Helper of `bench/compare.py`: times meshfilter's filters on a mesh file,
//! in process (the file read is not timed; the operator build is).
//!
//! ```text
//! time_filters JOB FILE [REPEATS]   # prints the median time in seconds
//! ```
//!
//! Jobs: `taubin-uniform` (topology + uniform operator + 10 Taubin steps,
//! trimesh's `filter_taubin` job), `taubin-fujiwara` (the same with
//! 1/edge-length weights recomputed before every step, Open3D's
//! `filter_smooth_taubin` job) and `denoise` (topology + the default
//! `meshfilter denoise`: 10 normal steps, 10 anisotropic vertex steps).
//! `taubin-uniform-arrays` is `taubin-uniform` from arrays already in
//! memory: `Mesh::new` (validation) is timed too, on vectors moved in, as a
//! Rust caller holding its own arrays would build the mesh (the Python
//! binding's job, minus its copies out of numpy).
//! `taubin-uniform-reordered` and `denoise-reordered` first renumber a
//! mesh stored in an order with no locality, as the CLI does, and put the
//! result back in the input's order (both timed). `denoise-organic` and
//! `denoise-organic-reordered` are the two denoise jobs with `--preset
//! organic` (the linear defaults, the job of PyMeshLab's two-step
//! smoothing), whatever `auto` would choose.

use meshfilter::filter::smooth::{filtered, LoopOptions};
use meshfilter::filter::{Filter, TAUBIN_LAMBDA, TAUBIN_MU};
use meshfilter::laplacian::constraints::Constraints;
use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
use meshfilter::mesh::reorder::Reordering;
use meshfilter::{Mesh, Topology};
use std::path::Path;
use std::time::Instant;

fn taubin(mesh: &Mesh, cost: EdgeCost, nonlinear: bool) -> Vec<glam::DVec3> {
    let verbose = std::env::var_os("PROFILE").is_some();
    let t = Instant::now();
    let topology = Topology::new(mesh);
    let t_topo = t.elapsed().as_secs_f64();
    let constraints = Constraints::none();
    let mut op = IsotropicLaplacian::new(mesh, &topology, cost, &constraints)
        .expect("operator")
        .with_nonlinear(nonlinear);
    let t_op = t.elapsed().as_secs_f64();
    let filter = Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, 10).expect("filter");
    let x = filtered(
        &mut op,
        mesh.positions(),
        &filter,
        LoopOptions::default(),
        &mut |_| {},
    )
    .expect("smooth");
    if verbose {
        let t_all = t.elapsed().as_secs_f64();
        eprintln!(
            "topology {t_topo:.3} s, operator {:.3} s, steps {:.3} s",
            t_op - t_topo,
            t_all - t_op
        );
    }
    x
}

/// Topology + the default `meshfilter denoise` (`--preset auto`): the
/// organic preset (Fig. 1's options with 10 normal steps) or the cad one
/// (guided filtering choosing its spatial scale, the same constraints), as
/// the mesh chooses (on a
/// large mesh, judged on a sample), the faces it turns over repaired (the
/// CLI's default; `--allow-flips` turns it off).
fn denoise(mesh: &Mesh, auto: bool) -> Vec<glam::DVec3> {
    use meshfilter::denoise::{denoise_auto, DenoiseOptions};
    let topology = Topology::new(mesh);
    let mut organic = DenoiseOptions::fig1(&topology).with_keep_orientation(true);
    organic.normal_filter = Filter::laplacian(0.5, 10).expect("filter");
    if !auto {
        return meshfilter::denoise::denoise(mesh, &topology, &organic, &mut |_, _| {})
            .expect("denoise")
            .positions;
    }
    let mut cad = DenoiseOptions::cad();
    cad.face_constraints = organic.face_constraints.clone();
    cad.fixed_vertices = organic.fixed_vertices.clone();
    denoise_auto(mesh, &topology, &organic, &cad, &mut |_, _| {})
        .expect("denoise")
        .0
        .positions
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(job), Some(file)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: time_filters taubin-uniform|taubin-uniform-arrays|taubin-fujiwara|denoise|denoise-organic|taubin-uniform-reordered|denoise-reordered|denoise-organic-reordered FILE [REPEATS]");
        std::process::exit(2);
    };
    let repeats: usize = args.get(3).map_or(5, |r| r.parse().expect("REPEATS"));
    let mesh = meshfilter_io::read_mesh(Path::new(file), None)
        .expect("read")
        .mesh;
    let mut times: Vec<f64> = (0..repeats)
        .map(|_| {
            let arrays = (job == "taubin-uniform-arrays").then(|| {
                (
                    mesh.positions().to_vec(),
                    mesh.face_offsets().to_vec(),
                    mesh.face_indices().to_vec(),
                )
            });
            let t = Instant::now();
            let x = match job.as_str() {
                "taubin-uniform" => taubin(&mesh, EdgeCost::Uniform, false),
                "taubin-uniform-arrays" => {
                    let (p, o, i) = arrays.expect("arrays");
                    let built = Mesh::new(p, o, i).expect("mesh");
                    taubin(&built, EdgeCost::Uniform, false)
                }
                "taubin-fujiwara" => taubin(&mesh, EdgeCost::Fujiwara, true),
                "denoise" => denoise(&mesh, true),
                "denoise-organic" => denoise(&mesh, false),
                "taubin-uniform-reordered" | "denoise-reordered" | "denoise-organic-reordered" => {
                    let Some((internal, order)) = Reordering::for_locality(&mesh) else {
                        panic!("{file}: the order has locality, nothing to renumber");
                    };
                    let x = match job.as_str() {
                        "denoise-reordered" => denoise(&internal, true),
                        "denoise-organic-reordered" => denoise(&internal, false),
                        _ => taubin(&internal, EdgeCost::Uniform, false),
                    };
                    order.vertices_to_input(&x)
                }
                other => panic!("unknown job {other}"),
            };
            std::hint::black_box(x);
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    println!("{}", times[times.len() / 2]);
}
