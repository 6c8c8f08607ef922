//! Tiles give the whole mesh's bits: one pass and passes of one round, a
//! runner that makes the passes in any order, and what is refused.

use super::*;
use crate::denoise::{DenoiseRequest, Preset};
use crate::filter::Filter;
use crate::laplacian::constraints::FaceConstraints;
use crate::measure::noise::{add_noise, NoiseDirection};
use crate::shapes;

fn noisy_patch(n: usize, sigma: f64) -> (Mesh, Topology) {
    let clean = shapes::bumpy_patch(n);
    let t = Topology::new(&clean);
    let p = add_noise(&clean, &t, sigma, NoiseDirection::Random, None, 11).unwrap();
    let mesh = clean.with_positions(p).unwrap();
    let topology = Topology::new(&mesh);
    (mesh, topology)
}

fn bits(p: &[DVec3]) -> Vec<[u64; 3]> {
    p.iter().map(|v| v.to_array().map(f64::to_bits)).collect()
}

fn same_bits(mesh: &Mesh, topology: &Topology, options: &DenoiseOptions, tiles: usize) -> Denoised {
    let whole = denoise(mesh, topology, options, &mut |_, _| {}).unwrap();
    let mut done = 0;
    let tiled = denoise_tiled(mesh, topology, options, tiles, &mut |k| done = k).unwrap();
    let h = halo(mesh, topology, options).unwrap();
    assert_eq!(done, h.tile_runs(tiles, mesh.vertex_count()));
    assert_eq!(bits(&whole.positions), bits(&tiled.positions));
    assert_eq!(bits(&whole.normals), bits(&tiled.normals));
    whole
}

#[test]
fn presets_in_tiles_give_the_whole_meshs_bits_repairs_included() {
    let (mesh, topology) = noisy_patch(48, 0.8);
    let organic = DenoiseOptions::organic(&mesh, &topology).unwrap();
    let whole = same_bits(&mesh, &topology, &organic, 6);
    // The orientation repair ran (and ran on the whole mesh).
    assert!(whole.restored.flipped_faces > 0, "{:?}", whole.restored);
    same_bits(&mesh, &topology, &DenoiseOptions::fig1(&topology), 7);
}

#[test]
fn bilateral_rounds_presmoothing_and_every_mask_tile_exactly() {
    let (mesh, topology) = noisy_patch(40, 0.3);
    let creases: Vec<bool> = (0..topology.edges().len()).map(|e| e % 17 == 0).collect();
    let fixed_faces: Vec<usize> = (0..mesh.face_count()).step_by(97).collect();
    let (fixed, pinned) =
        crate::denoise::fixed_and_pinned(&topology, true, &[5, 300, 801]).unwrap();
    let mut o = DenoiseOptions::new(
        Filter::laplacian(0.5, 5).unwrap(),
        Filter::taubin(0.5, -0.53, 6).unwrap(),
    );
    o.normal_weights = NormalWeights::Bilateral {
        sigma_c: Some(0.04),
        sigma_s: 0.35,
    };
    o.neighbours = FaceNeighbours::Vertex;
    o.face_constraints = FaceConstraints::none()
        .with_fixed(mesh.face_count(), &fixed_faces)
        .unwrap()
        .with_creases(creases);
    o.fixed_vertices = fixed;
    o.boundary_presmoothing =
        Some(BoundaryPresmoothing::new(Filter::laplacian(0.5, 2).unwrap()).with_pinned(pinned));
    o.rounds = 2;
    o.integration = Integration::SunSteps;
    same_bits(&mesh, &topology, &o, 5);
    // The default spatial scale: measured on the whole mesh, one round.
    o.normal_weights = NormalWeights::Bilateral {
        sigma_c: None,
        sigma_s: 0.35,
    };
    o.rounds = 1;
    o.boundary_presmoothing = None;
    same_bits(&mesh, &topology, &o, 4);
    o.rounds = 2;
    assert!(depth(&o)
        .unwrap_err()
        .to_string()
        .contains("default spatial scale"));
}

#[test]
fn the_whole_meshs_presmoothing_tiles_exactly_and_is_smoothing_first() {
    let (mesh, topology) = noisy_patch(40, 0.5);
    let (fixed, _) = crate::denoise::fixed_and_pinned(&topology, true, &[7, 400]).unwrap();
    let mut o = DenoiseOptions::organic(&mesh, &topology).unwrap();
    o.fixed_vertices = fixed.clone();
    o.presmooth = crate::denoise::presmooth::taubin_steps(6).unwrap();
    o.keep_orientation = false;
    let plain = DenoiseOptions {
        presmooth: None,
        ..o.clone()
    };
    assert_eq!(depth(&o).unwrap(), depth(&plain).unwrap() + 6);
    let whole = same_bits(&mesh, &topology, &o, 5);
    // The same as smoothing first (the fixed vertices held), then the
    // schedule without it.
    let x = crate::denoise::presmooth::whole(
        &mesh,
        &topology,
        &Filter::taubin(crate::filter::TAUBIN_LAMBDA, crate::filter::TAUBIN_MU, 6).unwrap(),
        &fixed,
    )
    .unwrap();
    assert!(fixed
        .iter()
        .zip(&x)
        .zip(mesh.positions())
        .all(|((&f, a), b)| !f || a == b));
    let first = mesh.with_positions(x).unwrap();
    let after = denoise(&first, &topology, &plain, &mut |_, _| {}).unwrap();
    assert_eq!(bits(&whole.positions), bits(&after.positions));
    // And it moved the result.
    let without = denoise(&mesh, &topology, &plain, &mut |_, _| {}).unwrap();
    assert_ne!(bits(&whole.positions), bits(&without.positions));
}

#[test]
fn the_exact_solve_is_refused_and_one_pass_schedules_refuse_guided_weights() {
    let solve = DenoiseOptions {
        integration: Integration::Solve(Default::default()),
        ..DenoiseOptions::default()
    };
    let (mesh, topology) = noisy_patch(12, 0.3);
    for e in [
        depth(&solve).unwrap_err(),
        halo(&mesh, &topology, &solve).unwrap_err(),
        denoise_tiled(&mesh, &topology, &solve, 3, &mut |_| {}).unwrap_err(),
    ] {
        assert!(e.to_string().contains("exact solve"), "{e}");
    }
    let e = depth(&DenoiseOptions::cad()).unwrap_err().to_string();
    assert!(e.contains("guided") && e.contains("one round"), "{e}");
    let d = depth(&DenoiseOptions::default()).unwrap();
    assert_eq!(d, 4 + 10 + 2 + 2);
}

#[test]
fn guided_filtering_in_rounds_of_tiles_gives_the_whole_meshs_bits() {
    let (mesh, topology) = noisy_patch(36, 0.4);
    // The reference's scale (a radius neighbourhood), three rounds.
    let mut guided = DenoiseOptions::guided();
    guided.rounds = 3;
    let h = halo(&mesh, &topology, &guided).unwrap();
    assert_eq!((h.passes, h.runs), (3, 1));
    let mut calls = 0;
    let whole = denoise(&mesh, &topology, &guided, &mut |_, _| {}).unwrap();
    let tiled = denoise_tiled(&mesh, &topology, &guided, 5, &mut |k| calls = k).unwrap();
    assert_eq!(calls, h.tile_runs(5, mesh.vertex_count()));
    assert_eq!(bits(&whole.positions), bits(&tiled.positions));
    assert_eq!(bits(&whole.normals), bits(&tiled.normals));
    assert!(
        (whole.psi_after - tiled.psi_after).abs() <= 1e-9 * whole.psi_after.abs(),
        "{} {}",
        whole.psi_after,
        tiled.psi_after
    );
    // Guided over vertex neighbours, creases cut, a fixed face.
    let mut o = DenoiseOptions::guided();
    o.rounds = 2;
    o.neighbours = FaceNeighbours::Vertex;
    let creases: Vec<bool> = (0..topology.edges().len()).map(|e| e % 13 == 0).collect();
    o.face_constraints = FaceConstraints::none()
        .with_fixed(mesh.face_count(), &[7, 400])
        .unwrap()
        .with_creases(creases);
    same_bits(&mesh, &topology, &o, 4);
    // Bilateral at the default scale over several rounds: the scale is
    // the whole mesh's, every round.
    let mut b = DenoiseOptions::new(
        Filter::laplacian(0.5, 3).unwrap(),
        Filter::laplacian(0.5, 4).unwrap(),
    );
    b.normal_weights = NormalWeights::Bilateral {
        sigma_c: None,
        sigma_s: 0.35,
    };
    b.rounds = 3;
    assert_eq!(halo(&mesh, &topology, &b).unwrap().passes, 3);
    same_bits(&mesh, &topology, &b, 6);
}

#[test]
fn the_cad_preset_in_tiles_chooses_its_scale_and_repairs_as_in_one_piece() {
    let (mesh, topology) = noisy_patch(32, 0.8);
    let cad = DenoiseOptions::cad();
    let whole = denoise(&mesh, &topology, &cad, &mut |_, _| {}).unwrap();
    let mut calls = 0;
    let tiled = denoise_tiled(&mesh, &topology, &cad, 3, &mut |k| calls = k).unwrap();
    let h = halo(&mesh, &topology, &cad).unwrap();
    assert_eq!((h.passes, h.runs), (cad.rounds, 2));
    assert_eq!(calls, h.tile_runs(3, mesh.vertex_count()));
    assert_eq!(bits(&whole.positions), bits(&tiled.positions));
    assert_eq!(bits(&whole.normals), bits(&tiled.normals));
    assert_eq!(whole.scale, tiled.scale);
    assert_eq!(whole.restored, tiled.restored);
}

#[test]
fn a_runner_making_each_pass_in_any_order_gives_the_plans_bits() {
    let (mesh, topology) = noisy_patch(30, 0.5);
    for preset in [Preset::Cad, Preset::Organic, Preset::Auto] {
        let request = DenoiseRequest {
            preset: Some(preset),
            ..Default::default()
        };
        let plan = request.resolve(&mesh, &topology).unwrap();
        let whole = plan.run(&mesh, &topology, &mut |_, _| {}).unwrap();
        let runs = plan.tiled_runs();
        let mut passes = 0;
        // Each tile as a worker would run it: the schedule named by its
        // index, the tiles in reverse order.
        let mut runner = |o: &DenoiseOptions, pass: &Pass, positions: &[DVec3], _: &LocalTile| {
            let index = runs.iter().position(|r| r == o).expect("a listed schedule");
            passes += 1;
            (0..4)
                .rev()
                .map(|k| tile_of_pass(&mesh, &topology, &runs[index], 4, pass, positions, k))
                .collect()
        };
        let tiled = plan
            .run_tiled_with(&mesh, &topology, 4, &mut runner)
            .unwrap();
        assert!(passes >= 1);
        assert_eq!(
            bits(&whole.denoised.positions),
            bits(&tiled.denoised.positions),
            "{preset:?}"
        );
        assert_eq!(whole.auto, tiled.auto);
        assert_eq!(whole.scale, tiled.scale);
    }
    // A pass from the positions of another mesh is refused.
    let cad = DenoiseOptions::cad();
    let pass = Pass {
        depth: 10,
        round: Some(0),
        radius_unit: None,
        spatial_unit: None,
    };
    let e = tile_of_pass(&mesh, &topology, &cad, 4, &pass, &[DVec3::ZERO; 3], 0).unwrap_err();
    assert!(e.to_string().contains("positions"), "{e}");
}
