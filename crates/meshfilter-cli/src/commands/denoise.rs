//! `meshfilter denoise`: the paper's two-phase algorithm.

use super::shared::{
    build_creases, face_constraints, fixed_and_pinned, integration, normal_filter, normal_weights,
    parameter_errors_as_usage, print_integration_report, product_filter,
};
use crate::args::{
    DenoiseArgs, DenoiseBoundaryArg, IntegrateArg, NormalFilterArg, NormalOptions,
    NormalWeightsArg, PresetArg, PresmoothFilterArg, VertexUpdateArg,
};
use crate::ui::{usage, Timings, Ui};
use anyhow::Result;
use meshfilter::denoise::{
    denoise, denoise_auto, judge_on_sample, AutoChoice, BoundaryPresmoothing, DenoiseOptions,
    ModeDefaults, ScaleChoice, AUTO_EXCESS_TURN, AUTO_FLAT_EXCESS, AUTO_FLAT_RATIO,
    AUTO_SAMPLE_ABOVE, WIDE_GUIDED_RADIUS, WIDE_GUIDED_SIGMA_R, WIDE_GUIDED_SIGMA_S,
    WIDE_SCALE_DISCREPANCY,
};
use meshfilter::filter::{Filter, TAUBIN_LAMBDA, TAUBIN_MU};
use meshfilter::integrate::Integration;

/// The mode-dependent part of the options: the two schedules, phase 2's
/// kind and the rounds, for `normals` (the `--normal-*` flags with the
/// preset's weights filled in).
struct Schedule {
    normals: NormalOptions,
    normal_filter: Filter,
    vertex_filter: Filter,
    integration: Integration,
    rounds: usize,
    /// The cad preset with no option of the spatial scale given: guided
    /// filtering chooses its scale ([`DenoiseOptions::choose_scale`]).
    choose_scale: bool,
}

fn schedule(ui: &Ui, a: &DenoiseArgs, preset: Option<PresetArg>) -> Result<Schedule> {
    let mut normals = a.normals.clone();
    if preset == Some(PresetArg::Cad) {
        normals
            .normal_weights
            .get_or_insert(NormalWeightsArg::Guided);
    }
    let n = &a.normals;
    let choose_scale = preset == Some(PresetArg::Cad)
        && n.sigma_s.is_none()
        && n.sigma_r.is_none()
        && n.neighbours.is_none()
        && n.radius == meshfilter::laplacian::sphere::DEFAULT_GUIDED_RADIUS;
    let mode = ModeDefaults::for_mode(normals.weights() == NormalWeightsArg::Guided);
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
    let default_normal_steps = match preset {
        Some(PresetArg::Fig1) => 4,
        _ => 10,
    };
    let normal_filter = normal_filter(&normals, default_normal_steps)?;
    let vertex_filter = product_filter(
        "vertex",
        a.vertex_filter,
        // λ = 1 is Sun et al.'s own update.
        a.vertex_lambda.unwrap_or(if sun { 1.0 } else { 0.5 }),
        a.vertex_mu,
        a.vertex_steps,
        &a.vertex_lambdas,
    )?;
    Ok(Schedule {
        normals,
        normal_filter,
        vertex_filter,
        integration,
        rounds,
        choose_scale,
    })
}

/// The preset in effect: the one given, else `auto` when no option of the
/// filters is given (they all keep their defaults), else none (the
/// organic defaults under the options given).
fn preset_in_effect(a: &DenoiseArgs) -> Option<PresetArg> {
    let n = &a.normals;
    let untouched = n.normal_filter == NormalFilterArg::Laplacian
        && n.normal_steps.is_none()
        && n.normal_lambda.is_none()
        && n.normal_mu.is_none()
        && n.normal_lambdas.is_none()
        && n.normal_weights.is_none()
        && n.sigma_c.is_none()
        && n.sigma_s.is_none()
        && n.sigma_r.is_none()
        && n.neighbours.is_none()
        && n.radius == meshfilter::laplacian::sphere::DEFAULT_GUIDED_RADIUS
        && a.vertex_filter == NormalFilterArg::Laplacian
        && a.vertex_steps == 10
        && a.vertex_lambda.is_none()
        && a.vertex_mu.is_none()
        && a.vertex_lambdas.is_none()
        && a.vertex_update.is_none()
        && a.rounds.is_none()
        && a.integrate == IntegrateArg::Steps
        && a.fidelity.is_none()
        && a.solver.is_none()
        && a.rigidity.is_none();
    a.preset.or(untouched.then_some(PresetArg::Auto))
}

/// The filters `denoise` would run, by what they filter, for the
/// studio's transfer-function plot (`--preset auto`: the organic one's,
/// the cad preset's normal filter is the same kind).
pub(super) fn filters(ui: &Ui, a: &DenoiseArgs) -> Result<Vec<(&'static str, Filter)>> {
    let preset = match preset_in_effect(a) {
        Some(PresetArg::Auto) => Some(PresetArg::Organic),
        p => p,
    };
    let s = schedule(ui, a, preset)?;
    Ok(vec![
        ("face normals", s.normal_filter),
        ("vertex positions", s.vertex_filter),
    ])
}

pub fn run(ui: &Ui, a: DenoiseArgs) -> Result<()> {
    run_reporting(ui, a).map(|_| ())
}

/// What a `denoise` run chose, for the batch command's report.
#[derive(Debug, Default)]
pub(super) struct Chosen {
    /// What `--preset auto` chose (`None` for any other preset).
    pub auto: Option<AutoChoice>,
    /// The spatial scale the cad preset chose (`None` when it did not
    /// choose one).
    pub scale: Option<ScaleChoice>,
}

/// [`run`], returning what it chose: for the batch command's report.
pub(super) fn run_reporting(ui: &Ui, a: DenoiseArgs) -> Result<Chosen> {
    let mut t = Timings::new(ui);
    // --preset auto runs both and keeps one (denoise_auto).
    let presets = match preset_in_effect(&a) {
        Some(PresetArg::Auto) => vec![Some(PresetArg::Organic), Some(PresetArg::Cad)],
        p => vec![p],
    };
    let schedules = presets
        .iter()
        .map(|&p| schedule(ui, &a, p))
        .collect::<Result<Vec<_>>>()?;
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
    let guided = schedules
        .iter()
        .any(|s| s.normals.weights() == NormalWeightsArg::Guided);
    let cost = if guided {
        crate::memory::GUIDED
    } else {
        crate::memory::DENOISE
    };
    let (job, options) = super::job::Job::open(ui, &mut t, &a.files, true, cost)?;
    let topology = &job.topology;
    if presmooth_filter.is_some() && topology.is_closed() {
        ui.warn(&format!(
            "{}: the mesh is closed, --presmooth-boundary has no boundary to smooth",
            a.files.input.display()
        ));
    }
    let creases = build_creases(ui, &job, &a.creases)?;
    let mut faces = face_constraints(&job, &a.normals, creases)?;
    let boundary_fixed = a.boundary == DenoiseBoundaryArg::Fixed;
    if boundary_fixed {
        faces = faces.with_boundary_fixed(topology);
    }
    let (fixed, pinned) = fixed_and_pinned(&job, boundary_fixed, a.fix.as_deref())?;
    let mut runs = Vec::with_capacity(schedules.len());
    for s in schedules {
        let (weights, neighbours) = normal_weights(&s.normals)?;
        let mut o = DenoiseOptions::new(s.normal_filter, s.vertex_filter);
        o.normal_weights = weights;
        o.neighbours = neighbours;
        o.face_constraints = faces.clone();
        o.fixed_vertices = fixed.clone();
        o.integration = s.integration;
        o.rounds = s.rounds;
        o.choose_scale = s.choose_scale;
        o.keep_orientation = !a.allow_flips;
        o.boundary_presmoothing = presmooth_filter
            .clone()
            .map(|filter| BoundaryPresmoothing::new(filter).with_pinned(pinned.clone()));
        runs.push(o);
    }
    let faces = job.mesh().face_count();
    // A large mesh is judged on a sample first; only the chosen preset
    // then runs, with its own progress.
    let mut choice = None;
    if let [smooth, sharp] = runs.as_slice() {
        choice = judge_on_sample(job.mesh(), topology, smooth, sharp)
            .map_err(|e| parameter_errors_as_usage(job.error(e)))?;
        if let Some(c) = choice {
            runs.remove(usize::from(!c.sharp));
            // Said before the run, which on a large mesh takes a while.
            ui.info(&auto_message(&c, faces));
        }
    }
    let announced = choice.is_some();
    let steps = |o: &DenoiseOptions| {
        o.runs_reported(faces)
            * o.rounds
            * (o.normal_filter.step_count() + o.vertex_filter.step_count())
    };
    let total: usize = runs.iter().map(steps).sum();
    let bar = ui.progress(total as u64, "denoising");
    // Steps done: of finished runs, then phases 0 and 1 of the current one.
    let (mut finished, mut done, mut last) = (0, [0; 2], [0; 2]);
    let mut progress = |phase: usize, k: usize| {
        let phase = phase.min(1);
        if k < last[phase] {
            // A new run started: the previous one is finished.
            finished += done[0] + done[1];
            done = [0; 2];
        }
        last[phase] = k;
        done[phase] = k;
        bar.set_position((finished + done[0] + done[1]) as u64)
    };
    let fail = |e| parameter_errors_as_usage(job.error(e));
    let out = match runs.as_slice() {
        [smooth, sharp] => {
            let (out, c) =
                denoise_auto(job.mesh(), topology, smooth, sharp, &mut progress).map_err(fail)?;
            choice = Some(c);
            out
        }
        [only] => denoise(job.mesh(), topology, only, &mut progress).map_err(fail)?,
        _ => unreachable!("one or two runs"),
    };
    bar.finish_and_clear();
    t.mark("filter");
    if let (Some(c), false) = (choice, announced) {
        ui.info(&auto_message(&c, faces));
    }
    if let Some(s) = out.scale {
        ui.info(&scale_message(&s, faces));
    }
    let scale = out.scale;
    let r = out.restored;
    if r.flipped_faces > 0 {
        ui.info(&format!(
            "kept the faces' orientation: {} faces the filter turned over were repaired by moving {} \
vertices in {} rounds (--allow-flips leaves them)",
            r.flipped_faces, r.vertices, r.rounds
        ));
    }
    job.save(
        ui,
        &mut t,
        &a.files.input,
        &a.files.output,
        out.positions,
        &options,
        "denoising",
    )?;
    if !ui.quiet {
        print_integration_report(
            "the filtered normals",
            out.psi_before,
            out.psi_after,
            out.solve,
        );
    }
    t.report();
    Ok(Chosen {
        auto: choice,
        scale,
    })
}

/// What the cad preset's choice of scale measured and kept, for the user.
fn scale_message(s: &ScaleChoice, face_count: usize) -> String {
    if s.standard_rms == 0.0 {
        return "guided filtering kept the standard spatial scale: it moved no vertex, so there \
was nothing to choose the scale by"
            .to_string();
    }
    let judged = if s.judged_vertices > 0 && face_count > AUTO_SAMPLE_ABOVE {
        format!(", judged on a sample of {} vertices", s.judged_vertices)
    } else {
        String::new()
    };
    let d = 100.0 * s.discrepancy();
    let how_far = if d >= 0.0 {
        format!("{d:.1} % further than")
    } else {
        format!("{:.1} % less far than", -d)
    };
    format!(
        "guided filtering kept the {} spatial scale: the wide one (radius {WIDE_GUIDED_RADIUS}, \
sigma_s {WIDE_GUIDED_SIGMA_S}, sigma_r {WIDE_GUIDED_SIGMA_R}) moved the vertices {how_far} the \
standard one ({:.3} against {:.3} mean edge lengths RMS; wide kept up to {:.0} % further, where \
it removes only noise){judged}",
        if s.wide { "wide" } else { "standard" },
        s.wide_rms,
        s.standard_rms,
        100.0 * WIDE_SCALE_DISCREPANCY,
    )
}

/// What `--preset auto` measured and chose, for the user: both tests'
/// numbers, and on a sampled (large) mesh where cad was kept, that
/// `--preset organic` is the faster choice.
fn auto_message(c: &AutoChoice, face_count: usize) -> String {
    if let Some(work) = &c.declined {
        return format!(
            "preset auto chose organic without trying cad: {}",
            work.explain(face_count)
        );
    }
    let sampled = c.judged_faces < face_count;
    format!(
        "preset auto chose {}: the sharp-feature result turns the input's normals by {:.2}° on \
average, the smooth one by {:.2}° ({:+.1} %; cad up to {:.0} %), and leaves {:.1}× as many edges \
flat ({:.0} % against {:.0} %; cad also from {:.1}× up to {:.0} %){}{}",
        if c.sharp { "cad" } else { "organic" },
        c.sharp_turn_deg,
        c.smooth_turn_deg,
        100.0 * c.excess(),
        100.0 * AUTO_EXCESS_TURN,
        c.flat_ratio(),
        100.0 * c.sharp_flat,
        100.0 * c.smooth_flat,
        AUTO_FLAT_RATIO,
        100.0 * AUTO_FLAT_EXCESS,
        if sampled {
            format!(
                ", judged on {} faces of a sample of the surface",
                c.judged_faces
            )
        } else {
            String::new()
        },
        if sampled && c.sharp {
            "; guided filtering takes 6-15 times as long as --preset organic"
        } else {
            ""
        }
    )
}
