//! Dual mesh resampling and vertex-normal integration on the carried meshes.

use meshfilter::design::dual::{dual_mesh, integrate_vertex_normals, resample_primal};
use meshfilter::filter::Filter;
use meshfilter::integrate::{Integration, SolveOptions};
use meshfilter::measure::metrics::compare;
use meshfilter::measure::noise::{add_noise, NoiseDirection};
use meshfilter::mesh::geometry::face_normals;
use meshfilter::{glam::DVec3, Mesh, Topology};
use meshfilter_testkit::{all_meshes, load};

/// Area-weighted vertex normals: the sum of the faces' cross products.
fn area_vertex_normals(mesh: &Mesh) -> Vec<DVec3> {
    let p = mesh.positions();
    let mut n = vec![DVec3::ZERO; mesh.vertex_count()];
    for f in mesh.faces() {
        let mut a = DVec3::ZERO;
        for (k, &i) in f.iter().enumerate() {
            a += p[i as usize].cross(p[f[(k + 1) % f.len()] as usize]);
        }
        for &i in f {
            n[i as usize] += a;
        }
    }
    n.into_iter().map(|v| v.normalize_or_zero()).collect()
}

#[test]
fn primal_dual_primal_round_trip_returns_every_closed_triangle_mesh() {
    let mut checked = 0;
    for rel in all_meshes() {
        let mesh = load(&rel);
        let topology = Topology::new(&mesh);
        if !mesh.is_triangle_mesh()
            || !topology.is_closed()
            || !topology.non_manifold_vertices().is_empty()
        {
            continue;
        }
        let dual = dual_mesh(&mesh, &topology).unwrap();
        let back = resample_primal(&mesh, dual.mesh.positions(), &[]).unwrap();
        let worst = back
            .positions
            .iter()
            .zip(mesh.positions())
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f64::max);
        let diagonal = mesh.bounding_box_diagonal();
        eprintln!(
            "{rel}: round trip {:.2e} of the diagonal, smallest eigenvalue {:.2e}",
            worst / diagonal,
            back.smallest_eigenvalue
        );
        assert!(worst <= 1e-8 * diagonal, "{rel}: {worst:e}");
        // A 3-colourable triangulation (every valence even, e.g. the
        // regular 3holes.off) has centroid-free patterns: (1, -1, 0) on
        // the three colours. It is reported and regularised.
        if back.rank_deficient {
            assert!(back.smallest_eigenvalue < 1e-10, "{rel}");
        } else {
            checked += 1;
        }
    }
    assert!(
        checked >= 5,
        "only {checked} full-rank closed triangle meshes"
    );
}

#[test]
fn vertex_normals_integrate_through_the_dual_mesh() {
    let integration = Integration::Solve(SolveOptions::default());
    let steps = Filter::laplacian(0.5, 10).unwrap();
    // A smooth closed mesh keeps its shape with its own vertex normals.
    let mesh = load("models/spot.obj");
    let topology = Topology::new(&mesh);
    let own = area_vertex_normals(&mesh);
    let out = integrate_vertex_normals(
        &mesh,
        &topology,
        &own,
        &[],
        &steps,
        integration,
        &mut |_| {},
    )
    .unwrap();
    let moved = out
        .resampled
        .positions
        .iter()
        .zip(mesh.positions())
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    let diagonal = mesh.bounding_box_diagonal();
    eprintln!(
        "spot, own vertex normals: moved at most {:.3e} of the diagonal",
        moved / diagonal
    );
    assert!(moved <= 0.01 * diagonal);
    // A noisy mesh given the clean mesh's vertex normals gets closer to it.
    let noisy = mesh
        .with_positions(add_noise(&mesh, &topology, 0.3, NoiseDirection::Normal, None, 3).unwrap())
        .unwrap();
    let out = integrate_vertex_normals(
        &noisy,
        &topology,
        &own,
        &[],
        &steps,
        integration,
        &mut |_| {},
    )
    .unwrap();
    let result = noisy.with_positions(out.resampled.positions).unwrap();
    let before = compare(&noisy, &mesh).unwrap().mean_angle_deg;
    let after = compare(&result, &mesh).unwrap().mean_angle_deg;
    eprintln!("spot + noise 0.3, clean vertex normals: normal error {before:.2}° -> {after:.2}°");
    assert!(after < before);
    assert!(face_normals(&result).iter().all(|n| n.is_finite()));
}
