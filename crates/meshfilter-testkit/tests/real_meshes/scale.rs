//! Scale: a mesh scaled by s filters to s times the result, from the
//! smallest supported size to the largest (cotangent and Fujiwara weights,
//! area and bilateral normal weights, the exact solve), and a mesh below
//! the smallest size is refused rather than filtered wrongly.

use glam::DVec3;
use meshfilter::denoise::{denoise, DenoiseOptions};
use meshfilter::filter::smooth::{apply_filter, LoopOptions};
use meshfilter::filter::{Filter, TAUBIN_LAMBDA, TAUBIN_MU};
use meshfilter::integrate::{Integration, SolveOptions};
use meshfilter::laplacian::constraints::Constraints;
use meshfilter::laplacian::sphere::NormalWeights;
use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
use meshfilter::mesh::MIN_EXTENT;
use meshfilter::{Mesh, MeshError, Topology};
use meshfilter_testkit::load;

/// Every run, scaled back by 1/s.
fn runs(mesh: &Mesh, s: f64) -> Vec<(&'static str, Vec<DVec3>)> {
    let scaled: Vec<DVec3> = mesh.positions().iter().map(|p| *p * s).collect();
    let mesh = mesh.with_positions(scaled).unwrap();
    let topology = Topology::new(&mesh);
    let mut out = Vec::new();
    let c = Constraints::none();
    for (name, cost) in [
        ("cotan", EdgeCost::Cotangent),
        ("fujiwara", EdgeCost::Fujiwara),
    ] {
        let mut op = IsotropicLaplacian::new(&mesh, &topology, cost, &c).unwrap();
        let mut x = mesh.positions().to_vec();
        let f = Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, 10).unwrap();
        apply_filter(&mut op, &mut x, &f, LoopOptions::default(), &mut |_| {}).unwrap();
        out.push((name, x));
    }
    for (name, weights, integration) in [
        ("area", NormalWeights::Area, Integration::Steps),
        (
            "bilateral",
            NormalWeights::Bilateral {
                sigma_c: None,
                sigma_s: 0.35,
            },
            Integration::Steps,
        ),
        (
            "solve",
            NormalWeights::Uniform,
            Integration::Solve(SolveOptions::default()),
        ),
    ] {
        let mut o = DenoiseOptions::default();
        o.normal_weights = weights;
        o.integration = integration;
        out.push((
            name,
            denoise(&mesh, &topology, &o, &mut |_, _| {})
                .unwrap()
                .positions,
        ));
    }
    for (_, x) in &mut out {
        x.iter_mut().for_each(|p| *p /= s);
    }
    out
}

#[test]
fn filtering_commutes_with_scaling_over_the_supported_range() {
    let mesh = load("denoising/Fandisk0.3/Noisy.obj");
    let diag = mesh.bounding_box_diagonal();
    let reference = runs(&mesh, 1.0);
    for s in [MIN_EXTENT / 1e-2, 1e-30, 1e60] {
        for ((name, a), (_, b)) in runs(&mesh, s).iter().zip(&reference) {
            let err = a
                .iter()
                .zip(b)
                .map(|(p, q)| (*p - *q).length())
                .fold(0.0, f64::max);
            assert!(
                err <= 1e-9 * diag,
                "{name} at scale {s:e}: {:e} of the diagonal",
                err / diag
            );
        }
    }
}

#[test]
fn a_mesh_below_the_smallest_size_is_refused() {
    let mesh = load("denoising/Fandisk0.3/Noisy.obj");
    let tiny: Vec<DVec3> = mesh.positions().iter().map(|p| *p * 1e-80).collect();
    let offsets = mesh.face_offsets().to_vec();
    let indices = mesh.face_indices().to_vec();
    let err = Mesh::new(tiny, offsets, indices).unwrap_err();
    assert!(matches!(err, MeshError::TooSmall { .. }), "{err}");
}
