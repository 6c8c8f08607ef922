//! Face-normal filtering on the unit sphere, on real meshes.

use meshfilter::filter::smooth::{apply_filter, LoopOptions};
use meshfilter::filter::Filter;
use meshfilter::laplacian::constraints::FaceConstraints;
use meshfilter::laplacian::sphere::{
    FaceNeighbours, NormalWeights, SphereLaplacian, DEFAULT_SIGMA_S,
};
use meshfilter::mesh::geometry::face_normals;
use meshfilter::Topology;
use meshfilter_testkit::load;

#[test]
fn unit_length_holds_after_1000_steps_on_real_meshes() {
    for name in ["models/fandisk.obj", "models/horse_quad.obj"] {
        let mesh = load(name);
        let topology = Topology::new(&mesh);
        let n0 = face_normals(&mesh);
        let cases = [
            (
                NormalWeights::Uniform,
                FaceNeighbours::Edge,
                Filter::laplacian(0.5, 1000).unwrap(),
            ),
            (
                NormalWeights::Area,
                FaceNeighbours::Vertex,
                Filter::taubin(0.6307, -0.6732, 1000).unwrap(),
            ),
            (
                NormalWeights::Bilateral {
                    sigma_c: None,
                    sigma_s: DEFAULT_SIGMA_S,
                },
                FaceNeighbours::Edge,
                Filter::laplacian(1.0, 1000).unwrap(),
            ),
        ];
        for (w, nb, f) in cases {
            let mut op =
                SphereLaplacian::new(&mesh, &topology, w, nb, &FaceConstraints::none()).unwrap();
            let mut n = n0.clone();
            apply_filter(&mut op, &mut n, &f, LoopOptions::default(), &mut |_| {}).unwrap();
            let worst = n
                .iter()
                .zip(&n0)
                .filter(|(_, a)| a.length() > 0.0)
                .map(|(v, _)| (v.length() - 1.0).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-12,
                "{name} {w:?} {nb:?}: |‖n‖ − 1| up to {worst:e}"
            );
        }
    }
}
