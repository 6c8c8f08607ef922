//! `meshfilter denoise`: the paper's two-phase algorithm. The flags become
//! a [`DenoiseRequest`](meshfilter::denoise::DenoiseRequest) (in
//! [`super::request`]), the library resolves it into the plan, and this
//! command shows and runs that plan.

use super::request::{add_selections, denoise_request};
use super::shared::print_integration_report;
use super::shared::{cli_error, flag, spelled};
use crate::args::DenoiseArgs;
use crate::ui::{count, Timings, Ui};
use anyhow::Result;
use meshfilter::denoise::request::IntegrateMode;
use meshfilter::denoise::{preset_name, AutoChoice, DenoiseRequest, Plan, Report, ScaleChoice};
use meshfilter::filter::Filter;
use meshfilter::laplacian::creases::CREASE_PREFILTER_STEPS;

/// The filters `denoise` would run, by what they filter, for the
/// studio's transfer-function plot (auto: the organic candidate's; the
/// cad candidate's normal filter is the same kind).
pub(super) fn filters(_ui: &Ui, a: &DenoiseArgs) -> Result<Vec<(&'static str, Filter)>> {
    let request = denoise_request(a);
    request.check().map_err(cli_error)?;
    let (normal, vertex) = request.filters().map_err(cli_error)?;
    Ok(vec![("face normals", normal), ("vertex positions", vertex)])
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

/// The plan of `request` (the flags of `a`) on the job's mesh, with the
/// selections of the files `a` names.
fn plan(
    ui: &Ui,
    job: &super::job::Job,
    a: &DenoiseArgs,
    mut request: DenoiseRequest,
) -> Result<Plan> {
    add_selections(&mut request, job, a)?;
    if request.integrate == Some(IntegrateMode::Solve) {
        request.max_factor_bytes = ui
            .max_memory
            .or_else(crate::memory::available)
            .map(|l| l / 2);
    }
    request
        .resolve(job.mesh(), &job.topology)
        .map_err(|e| cli_error(job.error(e)))
}

/// Says how many crease edges the plan cuts, as `--crease-angle` and
/// `--creases` found them.
fn report_creases(plan: &Plan, edges: usize, from_file: bool) {
    let c = &plan.constraints;
    if c.crease_angle.is_none() && !from_file {
        return;
    }
    let how = match c.crease_angle {
        Some(angle) => format!(
            " (dihedral angle above {angle}° on normals pre-filtered by {CREASE_PREFILTER_STEPS} \
bilateral steps{})",
            if from_file { ", and the file's" } else { "" }
        ),
        None => " (from the file)".into(),
    };
    println!("creases: {} of {edges} edges{how}", c.crease_edges);
}

/// [`run`], returning what it chose: for the batch command's report.
pub(super) fn run_reporting(ui: &Ui, a: DenoiseArgs) -> Result<Chosen> {
    let mut t = Timings::new(ui);
    let request = denoise_request(&a);
    request.check().map_err(cli_error)?;
    let files = a.files.files();
    let cost = if request.may_use_guided() {
        crate::memory::GUIDED
    } else {
        crate::memory::DENOISE
    };
    if a.plan {
        // Resolved and shown; nothing is written, so no output is checked.
        let job = super::job::Job::open_input(ui, &mut t, &files, true, cost)?;
        let resolved = plan(ui, &job, &a, request.clone())?;
        let mut value = serde_json::to_value(&resolved)?;
        if a.tiling.tiles.is_some() || a.tiling.memory.is_some() {
            value["tiles"] = tiles_json(&a, &job, cost, &resolved)?;
        }
        let json = serde_json::to_string_pretty(&value)?;
        match ui.in_memory {
            Some(memory) => memory.set_plan(json),
            None => println!("{json}"),
        }
        return Ok(Chosen::default());
    }
    super::job::protect_other_inputs(
        &files,
        &[
            a.fix.as_deref(),
            a.creases.creases.as_deref(),
            a.normals.fix_faces.as_deref().map(std::path::Path::new),
        ],
    )?;
    let (file, options) = super::job::open(ui, &files)?;
    t.mark("load");
    let tiles = super::job::tile_count(&a.tiling, &file.mesh, cost)?;
    let job_cost = tiles.map_or(cost, |n| crate::memory::tiled(cost, n));
    let job = super::job::Job::new(ui, &mut t, file, true, job_cost)?;
    let plan = plan(ui, &job, &a, request)?;
    for note in &plan.notes {
        ui.warn(&format!("{}: {}", files.input.display(), spelled(note)));
    }
    if !ui.quiet {
        report_creases(
            &plan,
            job.topology.edges().len(),
            a.creases.creases.is_some(),
        );
    }
    let faces = job.mesh().face_count();
    if let Some(n) = &plan.noise {
        ui.detail(&super::info::noise_summary(n));
    }
    // A large mesh was judged on a sample while resolving: said before the
    // run, which on a large mesh takes a while.
    if let Some(c) = plan.auto_choice() {
        ui.info(&c.explain(faces));
    }
    let report = match tiles {
        Some(n) => run_in_tiles(ui, &plan, &job, (n as usize, job_cost, cost))?,
        None => run_whole(ui, &plan, &job)?,
    };
    t.mark("filter");
    if let (Some(c), None) = (&report.auto, plan.auto_choice()) {
        ui.detail(&c.explain(faces));
    }
    if let Some(s) = &report.scale {
        ui.detail(&s.explain(faces));
    }
    if let Some(s) = &plan.strength {
        if report.auto.is_none_or(|c| !c.sharp) {
            ui.detail(&format!("organic: {}", s.explain(faces)));
        }
    }
    if let Some(r) = &plan.cad_rounds {
        if report.auto.is_none_or(|c| c.sharp) {
            ui.detail(&format!("cad: {}", r.explain()));
        }
    }
    let out = report.denoised;
    let r = out.restored;
    if r.flipped_faces > 0 {
        ui.detail(&format!(
            "kept the faces' orientation: the filter turned over {}, repaired by moving {} in {} ({} \
leaves them)",
            count(r.flipped_faces, "face", "faces"),
            count(r.vertices, "vertex", "vertices"),
            count(r.rounds, "round", "rounds"),
            flag("allow_flips")
        ));
    }
    // The summary line names what auto chose, or the flag that chose for
    // it; -v says why.
    let what = match (&plan.forced, &report.auto) {
        (Some(f), _) => format!(
            "denoising ({} forced {})",
            flag(f.knob),
            preset_name(f.preset)
        ),
        (None, Some(c)) if c.sharp => "denoising (auto chose cad)".into(),
        (None, Some(_)) => "denoising (auto chose organic)".into(),
        (None, None) => "denoising".into(),
    };
    job.save(
        ui,
        &mut t,
        (&files.input, &files.output),
        out.positions,
        &options,
        &what,
    )?;
    if ui.verbose && !ui.quiet {
        // NaN: not known from a run in tiles (several rounds).
        if out.psi_before.is_finite() {
            print_integration_report(
                "the filtered normals",
                out.psi_before,
                out.psi_after,
                out.solve,
            );
        }
    }
    t.report();
    Ok(Chosen {
        auto: report.auto,
        scale: report.scale,
    })
}

/// Runs `plan` on the whole mesh, with a progress bar over its steps.
fn run_whole(ui: &Ui, plan: &Plan, job: &super::job::Job) -> Result<Report> {
    let faces = job.mesh().face_count();
    let bar = ui.progress(plan.steps_reported(faces) as u64, "denoising");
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
    let report = plan
        .run(job.mesh(), &job.topology, &mut progress)
        .map_err(|e| cli_error(job.error(e)))?;
    bar.finish_and_clear();
    Ok(report)
}

/// Runs `plan` in `tiles` tiles (`--tiles`, `--memory`; `cost` the job's
/// memory cost in tiles, `whole` in one piece), with a progress
/// bar over the tiles (of every pass, when the tiles exchange their
/// positions after each round); `-v` says how it tiles. A plan that does
/// not run in tiles is refused with the reason.
fn run_in_tiles(
    ui: &Ui,
    plan: &Plan,
    job: &super::job::Job,
    (tiles, cost, whole): (usize, crate::memory::Cost, crate::memory::Cost),
) -> Result<Report> {
    let refuse = |e: meshfilter::Error| crate::ui::usage(format!("{}", cli_error(e)));
    let mesh = job.mesh();
    let halo = plan.tile_halo(mesh, &job.topology).map_err(refuse)?;
    let calls = halo.tile_runs(tiles, mesh.vertex_count());
    let passes = match halo.passes {
        1 => String::new(),
        n => format!(
            ", in passes of one round (up to {n}), the tiles exchanging positions after each"
        ),
    };
    ui.detail(&format!(
        "tiles: {tiles} of about {} vertices each, halos {} rings deep{passes}; about {} of memory \
         (in one piece {})",
        mesh.vertex_count().div_ceil(tiles.max(1)),
        halo.depth,
        crate::memory::show_size(crate::memory::estimate(mesh, cost)),
        crate::memory::show_size(crate::memory::estimate(mesh, whole)),
    ));
    let bar = ui.progress(calls as u64, "denoising (tiles)");
    let report = plan
        .run_tiled(mesh, &job.topology, tiles, &mut |k| {
            bar.set_position(k as u64)
        })
        .map_err(|e| match e {
            e @ meshfilter::Error::InvalidParameter { .. } => refuse(e),
            e => cli_error(job.error(e)),
        })?;
    bar.finish_and_clear();
    Ok(report)
}

/// What `--plan` says of `--tiles` / `--memory`: the count and the halo's
/// depth, `count: null` when the run fits in one piece, or why the plan
/// does not run in tiles.
fn tiles_json(
    a: &DenoiseArgs,
    job: &super::job::Job,
    cost: crate::memory::Cost,
    plan: &Plan,
) -> Result<serde_json::Value> {
    let Some(count) = super::job::tile_count(&a.tiling, job.mesh(), cost)? else {
        return Ok(serde_json::json!({ "count": null, "reason": "the run fits in one piece" }));
    };
    Ok(match plan.tile_halo(job.mesh(), &job.topology) {
        Ok(h) => serde_json::json!({
            "count": count,
            "depth_rings": h.depth,
            "passes": h.passes,
        }),
        Err(refused) => serde_json::json!({ "count": count, "refused": refused.to_string() }),
    })
}
