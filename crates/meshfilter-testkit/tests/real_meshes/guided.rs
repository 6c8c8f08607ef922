//! Guided normal filtering (Zhang et al. 2015) through `denoise`: the
//! reference quality on the benchmark pairs, sharp cube edges kept where
//! bilateral filtering rounds them, invariance under rotation and scale,
//! finite results on degenerate input.

use glam::{DMat3, DVec3};
use meshfilter::denoise::{denoise, denoise_auto, DenoiseOptions, AUTO_SAMPLE_ABOVE};
use meshfilter::filter::Filter;
use meshfilter::laplacian::sphere::{
    FaceNeighbours, NormalWeights, DEFAULT_GUIDED_RADIUS, DEFAULT_GUIDED_SIGMA_S, DEFAULT_SIGMA_R,
};
use meshfilter::measure::metrics::compare;
use meshfilter::measure::noise::{add_noise, NoiseDirection};
use meshfilter::mesh::geometry::face_normals;
use meshfilter::{design::subdivide::subdivide, shapes, Mesh, Topology};
use meshfilter_testkit::load;

/// The CLI's `--preset cad --spatial-sigma 1`: the reference code's defaults.
fn guided() -> DenoiseOptions {
    DenoiseOptions::guided()
}

/// The cube [-1, 1]³ triangulated and refined to 3,072 triangles.
fn fine_cube() -> Mesh {
    let cube = shapes::cube();
    let mut triangles = Vec::new();
    for f in cube.faces() {
        triangles.push([f[0], f[1], f[2]]);
        triangles.push([f[0], f[2], f[3]]);
    }
    let coarse = Mesh::from_faces(cube.positions().to_vec(), &triangles).unwrap();
    subdivide(&coarse, 4).unwrap().mesh
}

/// Worst |dihedral − 90°| over the edges of `mesh` whose faces lie on two
/// different sides of the clean cube (`sides`: each face's clean normal),
/// the eight corner vertices' edges left out (`corners`: where three
/// sides meet, the dihedral angle along an edge is not defined).
fn worst_cube_edge(mesh: &Mesh, topology: &Topology, sides: &[DVec3], corners: &[bool]) -> f64 {
    let n = face_normals(mesh);
    let mut worst = 0.0f64;
    for (e, [p, q]) in topology.edges().iter().enumerate() {
        if corners[*p as usize] || corners[*q as usize] {
            continue;
        }
        if let [a, b] = topology.edge_faces().row(e) {
            let (a, b) = (*a as usize, *b as usize);
            if sides[a].dot(sides[b]) < 0.5 {
                let angle = n[a].dot(n[b]).clamp(-1.0, 1.0).acos().to_degrees();
                worst = worst.max((angle - 90.0).abs());
            }
        }
    }
    worst
}

#[test]
fn guided_filtering_beats_the_reference_gmnf_on_the_benchmark_pairs() {
    // The reference C++ of Zhang et al. 2015 (GuidedDenoising, defaults).
    let gmnf = [
        ("Fandisk0.3", 2.93),
        ("Block0.4", 4.09),
        ("SharpSphere0.3", 8.17),
        ("Twelve0.5Impulsive", 3.84),
    ];
    for (pair, target) in gmnf {
        let noisy = load(&format!("denoising/{pair}/Noisy.obj"));
        let truth = load(&format!("denoising/{pair}/Original.obj"));
        let topology = Topology::new(&noisy);
        let out = denoise(&noisy, &topology, &guided(), &mut |_, _| {}).unwrap();
        let c = compare(&noisy.with_positions(out.positions).unwrap(), &truth).unwrap();
        eprintln!(
            "{pair}: guided mean angle error {:.3}° (GMNF {target}°)",
            c.mean_angle_deg
        );
        assert!(c.mean_angle_deg <= target, "{pair}: {}°", c.mean_angle_deg);
    }
}

#[test]
fn the_cad_preset_beats_the_reference_gmnf_and_reaches_the_best_known_errors() {
    // GMNF's mean angle error (issue 18's table) and E_v / mean edge (the
    // reference C++ with its defaults, measured by bench/gmnf.sh), and the
    // best known mean angle error (issue 18's table; Fandisk0.3's 2.20° is
    // He & Schaefer's L0 result, not reached: 2.46°).
    let pairs = [
        ("Fandisk0.3", 2.93, 0.06539, None),
        ("Block0.4", 4.09, 0.08887, Some(4.09)),
        ("SharpSphere0.3", 8.17, 0.11263, Some(8.17)),
        ("Twelve0.5Impulsive", 3.84, 0.07910, Some(3.50)),
    ];
    for (pair, angle, ev, best) in pairs {
        let noisy = load(&format!("denoising/{pair}/Noisy.obj"));
        let truth = load(&format!("denoising/{pair}/Original.obj"));
        let topology = Topology::new(&noisy);
        let out = denoise(&noisy, &topology, &DenoiseOptions::cad(), &mut |_, _| {}).unwrap();
        let scale = out.scale.expect("the cad preset chooses its scale");
        let c = compare(&noisy.with_positions(out.positions).unwrap(), &truth).unwrap();
        eprintln!(
            "{pair}: cad {:.3}°, E_v {:.4} (GMNF {angle}°, {ev}), {} scale, discrepancy {:.3}",
            c.mean_angle_deg,
            c.ev_rel,
            if scale.wide { "wide" } else { "standard" },
            scale.discrepancy()
        );
        assert!(c.mean_angle_deg <= angle, "{pair}: {}°", c.mean_angle_deg);
        assert!(c.ev_rel <= ev, "{pair}: E_v {}", c.ev_rel);
        if let Some(best) = best {
            assert!(c.mean_angle_deg <= best, "{pair}: {}°", c.mean_angle_deg);
        }
        // The curved pair keeps the standard scale; the CAD parts widen.
        assert_eq!(scale.wide, pair != "SharpSphere0.3", "{pair}: {scale:?}");
    }
}

#[test]
fn guided_filtering_keeps_the_cube_edges_sharp_where_bilateral_rounds_them() {
    let clean = fine_cube();
    let topology = Topology::new(&clean);
    let sides = face_normals(&clean);
    let corners: Vec<bool> = clean
        .positions()
        .iter()
        .map(|p| p.abs() == DVec3::ONE)
        .collect();
    let noisy = add_noise(&clean, &topology, 0.2, NoiseDirection::Normal, None, 5).unwrap();
    let noisy = clean.with_positions(noisy).unwrap();
    let before = worst_cube_edge(&noisy, &topology, &sides, &corners);
    let worst_after = |o: &DenoiseOptions| {
        let out = denoise(&noisy, &topology, o, &mut |_, _| {}).unwrap();
        let worst = worst_cube_edge(
            &clean.with_positions(out.positions).unwrap(),
            &topology,
            &sides,
            &corners,
        );
        (worst, out.scale)
    };
    // The cad preset: guided filtering with its choice of scale.
    let (after, scale) = worst_after(&DenoiseOptions::cad());
    // The reference code's scale alone.
    let (reference, _) = worst_after(&guided());
    let mut bilateral = DenoiseOptions::new(
        Filter::laplacian(1.0, 20).unwrap(),
        Filter::laplacian(0.5, 10).unwrap(),
    );
    bilateral.normal_weights = NormalWeights::Bilateral {
        sigma_c: None,
        sigma_s: 0.35,
    };
    bilateral.neighbours = FaceNeighbours::Vertex;
    let b = denoise(&noisy, &topology, &bilateral, &mut |_, _| {}).unwrap();
    let rounded = worst_cube_edge(
        &clean.with_positions(b.positions).unwrap(),
        &topology,
        &sides,
        &corners,
    );
    eprintln!(
        "worst cube-edge dihedral off 90°: noisy {before:.1}°, cad {after:.2}° ({scale:?}), \
guided at the reference scale {reference:.2}°, bilateral {rounded:.1}°"
    );
    // Measured: cad 2.75° (the wide scale kept, 0.8 % further), the
    // reference scale 7.10° (the reference C++ itself 6.99° on this cube:
    // the planes next to the corners keep a slight tilt), bilateral 27.0°.
    assert!(scale.is_some_and(|s| s.wide), "{scale:?}");
    assert!(after <= 5.0, "cad: {after}°");
    assert!(reference <= 7.5, "guided: {reference}°");
    assert!(
        rounded > 3.0 * after,
        "bilateral {rounded}° vs guided {after}°"
    );
}

#[test]
fn guided_filtering_is_invariant_under_rotation_and_uniform_scale() {
    let noisy = load("denoising/Twelve0.5Impulsive/Noisy.obj");
    let topology = Topology::new(&noisy);
    let mut o = guided();
    o.rounds = 3;
    let base = denoise(&noisy, &topology, &o, &mut |_, _| {}).unwrap();
    let turn = DMat3::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 2.0);
    let scale = 7.5;
    let moved: Vec<DVec3> = noisy
        .positions()
        .iter()
        .map(|p| scale * (turn * *p))
        .collect();
    let other = denoise(
        &noisy.with_positions(moved).unwrap(),
        &topology,
        &o,
        &mut |_, _| {},
    )
    .unwrap();
    let back = turn.transpose() / scale;
    let diagonal = noisy.bounding_box_diagonal();
    let worst = base
        .positions
        .iter()
        .zip(&other.positions)
        .map(|(p, q)| (*p - back * *q).length())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-9 * diagonal, "{worst:e}");
}

#[test]
fn guided_filtering_gives_finite_results_on_degenerate_input() {
    // A singular edge (three faces), a collapsed face, an isolated vertex.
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
    let mesh = Mesh::from_faces(p, faces).unwrap();
    let topology = Topology::new(&mesh);
    for neighbours in [
        FaceNeighbours::Radius(DEFAULT_GUIDED_RADIUS),
        FaceNeighbours::Vertex,
        FaceNeighbours::Edge,
    ] {
        let mut o = guided();
        o.neighbours = neighbours;
        let out = denoise(&mesh, &topology, &o, &mut |_, _| {}).unwrap();
        assert!(out.positions.iter().all(|p| p.is_finite()));
        assert!(out.normals.iter().all(|n| n.is_finite()));
        assert_eq!(out.positions[7], DVec3::splat(7.0));
    }
    // A flat mesh where every centroid coincides (σ = 0) and one face.
    let tiny = Mesh::from_faces(vec![DVec3::ZERO, DVec3::X, DVec3::Y], &[[0u32, 1, 2]]).unwrap();
    let t = Topology::new(&tiny);
    let out = denoise(&tiny, &t, &guided(), &mut |_, _| {}).unwrap();
    assert_eq!(out.positions, tiny.positions());
}

#[test]
fn rounds_are_repeated_denoising_where_the_neighbourhoods_do_not_depend_on_the_geometry() {
    // Edge and vertex neighbourhoods depend on the connectivity only, so
    // `update_geometry` must give each round the operator a fresh build on
    // the moved mesh would: two rounds are two denoise calls, bit for bit.
    let noisy = load("denoising/Fandisk0.3/Noisy.obj");
    let topology = Topology::new(&noisy);
    for (weights, neighbours) in [
        (NormalWeights::Uniform, FaceNeighbours::Edge),
        (NormalWeights::Area, FaceNeighbours::Vertex),
        (
            NormalWeights::Bilateral {
                sigma_c: None,
                sigma_s: 0.35,
            },
            FaceNeighbours::Vertex,
        ),
        (
            NormalWeights::Guided {
                sigma_s: DEFAULT_GUIDED_SIGMA_S,
                sigma_r: DEFAULT_SIGMA_R,
            },
            FaceNeighbours::Vertex,
        ),
    ] {
        let mut o = DenoiseOptions::new(
            Filter::laplacian(0.5, 3).unwrap(),
            Filter::laplacian(0.5, 4).unwrap(),
        );
        o.normal_weights = weights;
        o.neighbours = neighbours;
        // The orientation repair runs once per call, after the last round.
        o.keep_orientation = false;
        let once = denoise(&noisy, &topology, &o, &mut |_, _| {}).unwrap();
        let once = noisy.with_positions(once.positions).unwrap();
        let twice = denoise(&once, &topology, &o, &mut |_, _| {}).unwrap();
        o.rounds = 2;
        let rounds = denoise(&noisy, &topology, &o, &mut |_, _| {}).unwrap();
        assert_eq!(rounds.positions, twice.positions, "{weights:?}");
        assert_eq!(rounds.normals, twice.normals, "{weights:?}");
    }
}

#[test]
fn auto_judges_a_large_mesh_on_a_sample_and_runs_only_the_chosen_preset_on_all() {
    // A smooth surface of 81,920 faces with noise: organic, chosen on a
    // sample, and the result is exactly the organic run on the whole mesh.
    let clean = shapes::icosphere(6);
    assert!(clean.face_count() > AUTO_SAMPLE_ABOVE);
    let topology = Topology::new(&clean);
    let noisy = add_noise(&clean, &topology, 0.2, NoiseDirection::Normal, None, 9).unwrap();
    let noisy = clean.with_positions(noisy).unwrap();
    let smooth = DenoiseOptions::default();
    let (out, choice) =
        denoise_auto(&noisy, &topology, &smooth, &guided(), &mut |_, _| {}).unwrap();
    eprintln!("{choice:?}, excess {:.3}", choice.excess());
    assert!(!choice.sharp, "{choice:?}");
    assert!(
        choice.judged_faces > 5_000 && choice.judged_faces < 16_000,
        "{choice:?}"
    );
    let alone = denoise(&noisy, &topology, &smooth, &mut |_, _| {}).unwrap();
    assert_eq!(out.positions, alone.positions);
}

#[test]
fn auto_judges_cad_at_the_reference_scale_and_keeps_its_choice_of_scale() {
    let noisy = load("denoising/Twelve0.5Impulsive/Noisy.obj");
    let topology = Topology::new(&noisy);
    // The organic preset (the CLI's) against cad.
    let smooth = DenoiseOptions::new(
        Filter::laplacian(0.5, 10).unwrap(),
        Filter::laplacian(0.5, 10).unwrap(),
    );
    let cad = DenoiseOptions::cad();
    let reference = guided();
    let (out, choice) = denoise_auto(&noisy, &topology, &smooth, &cad, &mut |_, _| {}).unwrap();
    let (_, judged) = denoise_auto(&noisy, &topology, &smooth, &reference, &mut |_, _| {}).unwrap();
    // The same judgement as at the reference scale alone.
    assert_eq!(choice, judged);
    assert!(choice.sharp, "{choice:?}");
    // And the cad preset's own result, its choice of scale included.
    let alone = denoise(&noisy, &topology, &cad, &mut |_, _| {}).unwrap();
    assert!(alone.scale.is_some());
    assert_eq!(out.scale, alone.scale);
    assert_eq!(out.positions, alone.positions);
}
