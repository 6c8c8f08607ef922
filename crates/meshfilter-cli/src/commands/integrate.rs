//! `meshfilter integrate`: phase 2 of the paper's algorithm alone — vertex
//! positions whose faces follow a given face-normal field (shape design by
//! editing normals).

use super::job::Job;
use super::shared::{
    check_finite_normals, fixed_and_pinned, integration, parameter_errors_as_usage,
    print_integration_report, read_face_normals,
};
use crate::args::{DenoiseBoundaryArg, IntegrateArg, IntegrateArgs};
use crate::ui::{usage, Timings, Ui};
use anyhow::Result;
use meshfilter::design::dual::integrate_vertex_normals;
use meshfilter::filter::Filter;
use meshfilter::integrate::{integrate_normals, Integration};

/// The vertex filter of `--integrate steps` (`--steps`, `--lambda`).
pub(super) fn step_filter(a: &IntegrateArgs) -> Result<Filter> {
    Filter::laplacian(a.lambda.unwrap_or(0.5), a.steps.unwrap_or(10))
        .map_err(|e| usage(e.to_string()))
}

pub fn run(ui: &Ui, a: IntegrateArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    let integration = integration(ui, a.integrate, a.fidelity, a.solver, a.rigidity)?;
    if (a.steps.is_some() || a.lambda.is_some()) && a.integrate != IntegrateArg::Steps {
        return Err(usage(
            "--steps and --lambda apply to --integrate steps only",
        ));
    }
    let filter = step_filter(&a)?;
    let vertex_normals_file = a
        .vertex_normals
        .as_deref()
        .filter(|p| p.as_os_str() != "input");
    super::job::protect_other_inputs(
        &a.files,
        &[a.normals.as_deref(), a.fix.as_deref(), vertex_normals_file],
    )?;
    if a.vertex_normals.is_some() {
        return run_vertex_normals(ui, &a, t, integration, &filter);
    }
    let (mut file, options) = super::job::open(ui, &a.files)?;
    let normals = match &a.normals {
        Some(path) => read_face_normals(ui, path, &file.mesh, &a.files.input)?,
        None => {
            let n = file.face_normals.take().ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: no per-face normals in the input: give --normals FILE (a PLY with face properties nx ny nz, e.g. from `meshfilter normals`)",
                    a.files.input.display()
                )
            })?;
            check_finite_normals(&a.files.input, &n)?;
            n
        }
    };
    t.mark("load");
    let job = Job::new(ui, &mut t, file, true, crate::memory::DENOISE)?;
    let normals = job.face_values_in(normals);
    let (fixed, _) = fixed_and_pinned(
        &job,
        a.boundary == DenoiseBoundaryArg::Fixed,
        a.fix.as_deref(),
    )?;
    let bar = ui.progress(filter.step_count() as u64, "integrating");
    let out = integrate_normals(
        job.mesh(),
        &job.topology,
        &normals,
        &fixed,
        &filter,
        integration,
        &mut |k| bar.set_position(k as u64),
    )
    .map_err(|e| parameter_errors_as_usage(job.error(e)))?;
    bar.finish_and_clear();
    t.mark("integrate");
    job.save(
        ui,
        &mut t,
        (&a.files.input, &a.files.output),
        out.positions,
        &options,
        "integration",
    )?;
    if !ui.quiet {
        print_integration_report("the normals", out.psi_before, out.psi_after, out.solve);
    }
    t.report();
    Ok(())
}

/// `--vertex-normals`: through the dual mesh (the input is not renumbered:
/// the dual's faces follow the input's vertices).
fn run_vertex_normals(
    ui: &Ui,
    a: &IntegrateArgs,
    mut t: Timings,
    integration: Integration,
    filter: &Filter,
) -> Result<()> {
    let source = a.vertex_normals.as_deref().expect("checked by the caller");
    let (file, options) = super::job::open(ui, &a.files)?;
    let from = if source.as_os_str() == "input" {
        a.files.input.as_path()
    } else {
        source
    };
    let normals = meshfilter_io::read_vertex_normals(from)?.ok_or_else(|| {
        anyhow::anyhow!(
            "{}: no per-vertex normals (a PLY with vertex properties nx ny nz)",
            from.display()
        )
    })?;
    if normals.len() != file.mesh.vertex_count() {
        anyhow::bail!(
            "{}: {} vertex normals, but {} has {} vertices",
            from.display(),
            normals.len(),
            a.files.input.display(),
            file.mesh.vertex_count()
        );
    }
    if let Some(v) = normals.iter().position(|n| !n.is_finite()) {
        anyhow::bail!("{}: vertex {v}: the normal is not finite", from.display());
    }
    t.mark("load");
    let job = Job::new(ui, &mut t, file, false, crate::memory::DENOISE)?;
    let (fixed, _) = fixed_and_pinned(
        &job,
        a.boundary == DenoiseBoundaryArg::Fixed,
        a.fix.as_deref(),
    )?;
    let bar = ui.progress(filter.step_count() as u64, "integrating");
    let out = integrate_vertex_normals(
        job.input(),
        &job.topology,
        &normals,
        &fixed,
        filter,
        integration,
        &mut |k| bar.set_position(k as u64),
    )
    .map_err(|e| parameter_errors_as_usage(job.error(e)))?;
    bar.finish_and_clear();
    t.mark("integrate");
    if out.resampled.rank_deficient {
        ui.warn(&format!(
            "{}: the centroid system of dual mesh resampling is singular (smallest eigenvalue {:.1e}): \
             the patterns it cannot determine are taken from the input (regularisation weight {})",
            a.files.input.display(),
            out.resampled.smallest_eigenvalue,
            meshfilter::design::dual::REGULARISATION
        ));
    }
    job.save(
        ui,
        &mut t,
        (&a.files.input, &a.files.output),
        out.resampled.positions,
        &options,
        "integration",
    )?;
    if !ui.quiet {
        println!(
            "dual mesh: {} faces (interior vertices) on {} vertices",
            out.dual_faces,
            job.input().face_count()
        );
        print_integration_report(
            "the vertex normals (on the dual mesh)",
            out.dual.psi_before,
            out.dual.psi_after,
            out.dual.solve,
        );
    }
    t.report();
    Ok(())
}
