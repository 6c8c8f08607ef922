//! `meshfilter smooth`: Laplacian-family filters of vertex positions.

use super::shared::{build_constraints, build_filter, edge_cost, warn_gain};
use crate::args::{FilterArg, SmoothArgs};
use crate::ui::{usage, Timings, Ui};
use anyhow::Result;
use meshfilter::filter::smooth::{filtered, LoopOptions};
use meshfilter::laplacian::IsotropicLaplacian;

pub fn run(ui: &Ui, a: SmoothArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    let filter = build_filter(&a.filter)?;
    if a.operator.nonlinear && a.filter.filter == FilterArg::Sinc {
        return Err(usage(
            "--filter sinc needs a linear operator: drop --nonlinear",
        ));
    }
    warn_gain(ui, &filter);
    super::job::protect_other_inputs(
        &a.files,
        &[
            a.operator.fix.as_deref(),
            a.operator.creases.creases.as_deref(),
        ],
    )?;
    let (job, options) = super::job::Job::open(ui, &mut t, &a.files, true, crate::memory::SMOOTH)?;
    let constraints = build_constraints(ui, &job, &a.operator)?;
    let mesh = job.mesh();
    let mut op = IsotropicLaplacian::new(
        mesh,
        &job.topology,
        edge_cost(a.operator.weights),
        &constraints,
    )?
    .with_nonlinear(a.operator.nonlinear);
    t.mark("operator");
    let bar = ui.progress(filter.step_count() as u64, "smoothing");
    let loop_options =
        LoopOptions::default().with_refresh_every(a.operator.refresh_every.unwrap_or(1));
    let x = filtered(&mut op, mesh.positions(), &filter, loop_options, &mut |k| {
        bar.set_position(k as u64)
    })
    .map_err(|e| job.error(e))?;
    bar.finish_and_clear();
    t.mark("steps");
    job.save(
        ui,
        &mut t,
        (&a.files.input, &a.files.output),
        x,
        &options,
        "smoothing",
    )?;
    t.report();
    Ok(())
}
