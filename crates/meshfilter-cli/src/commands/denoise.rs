//! `meshfilter denoise`: the paper's two-phase algorithm.

use super::shared::{
    build_creases, face_constraints, fixed_and_pinned, integration, normal_filter, normal_weights,
    parameter_errors_as_usage, print_integration_report, product_filter,
};
use crate::args::{
    DenoiseArgs, DenoiseBoundaryArg, NormalWeightsArg, PresetArg, PresmoothFilterArg,
    VertexUpdateArg,
};
use crate::ui::{usage, Timings, Ui};
use anyhow::Result;
use meshfilter::denoise::{denoise, BoundaryPresmoothing, DenoiseOptions, ModeDefaults};
use meshfilter::filter::{Filter, TAUBIN_LAMBDA, TAUBIN_MU};
use meshfilter::integrate::Integration;

pub fn run(ui: &Ui, mut a: DenoiseArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    if a.preset == Some(PresetArg::Cad) {
        a.normals
            .normal_weights
            .get_or_insert(NormalWeightsArg::Guided);
    }
    let mode = ModeDefaults::for_mode(a.normals.weights() == NormalWeightsArg::Guided);
    let sun = match a.vertex_update {
        Some(update) => update == VertexUpdateArg::Sun,
        None => mode.sun_update,
    };
    let integration = match integration(ui, a.integrate, a.fidelity, a.solver, a.rigidity)? {
        Integration::Steps if sun => Integration::SunSteps,
        Integration::Solve(_) if a.vertex_update == Some(VertexUpdateArg::Sun) => {
            return Err(usage(
                "--vertex-update sun applies to --integrate steps only",
            ))
        }
        other => other,
    };
    let rounds = a.rounds.unwrap_or(mode.rounds);
    if rounds == 0 {
        return Err(usage("--rounds must be at least 1"));
    }
    // The defaults are Fig. 1's except for 10 normal steps (see --help).
    let default_normal_steps = match a.preset {
        Some(PresetArg::Fig1) => 4,
        _ => 10,
    };
    let normal_filter = normal_filter(&a.normals, default_normal_steps)?;
    let vertex_filter = product_filter(
        "vertex",
        a.vertex_filter,
        // λ = 1 is Sun et al.'s own update.
        a.vertex_lambda.unwrap_or(if sun { 1.0 } else { 0.5 }),
        a.vertex_mu,
        a.vertex_steps,
        &a.vertex_lambdas,
    )?;
    if a.presmooth_filter.is_some() && a.presmooth_boundary == 0 {
        return Err(usage(
            "--presmooth-filter needs --presmooth-boundary STEPS (a number of steps > 0)",
        ));
    }
    let presmooth_filter = match (a.presmooth_boundary, a.presmooth_filter) {
        (0, _) => None,
        (steps, Some(PresmoothFilterArg::Taubin)) => Some(
            Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, steps).map_err(|e| usage(e.to_string()))?,
        ),
        (steps, _) => Some(Filter::laplacian(0.5, steps).map_err(|e| usage(e.to_string()))?),
    };
    super::job::protect_other_inputs(
        &a.files,
        &[
            a.fix.as_deref(),
            a.creases.creases.as_deref(),
            a.normals.fix_faces.as_deref().map(std::path::Path::new),
        ],
    )?;
    let (job, options) = super::job::Job::open(ui, &mut t, &a.files, true, crate::memory::DENOISE)?;
    let topology = &job.topology;
    if presmooth_filter.is_some() && topology.is_closed() {
        ui.warn(&format!(
            "{}: the mesh is closed, --presmooth-boundary has no boundary to smooth",
            a.files.input.display()
        ));
    }
    let creases = build_creases(ui, &job, &a.creases)?;
    let (weights, neighbours) = normal_weights(&a.normals)?;
    let mut faces = face_constraints(&job, &a.normals, creases)?;
    let boundary_fixed = a.boundary == DenoiseBoundaryArg::Fixed;
    if boundary_fixed {
        faces = faces.with_boundary_fixed(topology);
    }
    let (fixed, pinned) = fixed_and_pinned(&job, boundary_fixed, a.fix.as_deref())?;
    let mut options_d = DenoiseOptions::new(normal_filter, vertex_filter);
    options_d.normal_weights = weights;
    options_d.neighbours = neighbours;
    options_d.face_constraints = faces;
    options_d.fixed_vertices = fixed;
    options_d.integration = integration;
    options_d.rounds = rounds;
    options_d.boundary_presmoothing =
        presmooth_filter.map(|filter| BoundaryPresmoothing::new(filter).with_pinned(pinned));
    let total =
        rounds * (options_d.normal_filter.step_count() + options_d.vertex_filter.step_count());
    let bar = ui.progress(total as u64, "denoising");
    let mut done = [0; 2];
    let out = denoise(job.mesh(), topology, &options_d, &mut |phase, k| {
        done[phase.min(1)] = k;
        bar.set_position((done[0] + done[1]) as u64)
    })
    .map_err(|e| parameter_errors_as_usage(job.error(e)))?;
    bar.finish_and_clear();
    t.mark("filter");
    job.save(
        ui,
        &a.files.input,
        &a.files.output,
        out.positions,
        &options,
        "denoising",
    )?;
    t.mark("write");
    if !ui.quiet {
        print_integration_report(
            "the filtered normals",
            out.psi_before,
            out.psi_after,
            out.solve,
        );
    }
    t.report();
    Ok(())
}
