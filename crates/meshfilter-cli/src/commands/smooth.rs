//! `meshfilter smooth`: Laplacian-family filters of vertex positions.

use super::job::Job;
use crate::args::{
    BoundaryArg, FilterArg, FilterOptions, OperatorOptions, SmoothArgs, WeightsArg, WindowArg,
};
use crate::ui::{usage, Timings, Ui};
use anyhow::Result;
use meshfilter::constraints::{BoundaryMode, Constraints};
use meshfilter::filter::{Filter, Window, TAUBIN_MU};
use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
use meshfilter::smooth::{filtered, LoopOptions};

pub fn run(ui: &Ui, a: SmoothArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    let filter = build_filter(&a.filter)?;
    if a.operator.nonlinear && a.filter.filter == FilterArg::Sinc {
        return Err(usage(
            "--filter sinc needs a linear operator: drop --nonlinear",
        ));
    }
    warn_gain(ui, &filter);
    let (job, options) = super::open_filter_job(
        ui,
        &mut t,
        &a.input,
        &a.input_format,
        &a.output,
        &a.out,
        true,
    )?;
    let constraints = build_constraints(&job, &a.operator)?;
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
    let loop_options = LoopOptions {
        refresh_every: a.operator.refresh_every,
    };
    let x = filtered(&mut op, mesh.positions(), &filter, loop_options, &mut |k| {
        bar.set_position(k as u64)
    })
    .map_err(|e| job.error(e))?;
    bar.finish_and_clear();
    t.mark("steps");
    job.save(ui, &a.input, &a.output, x, &options, "smoothing")?;
    t.mark("write");
    t.report();
    Ok(())
}

pub(crate) fn edge_cost(w: WeightsArg) -> EdgeCost {
    match w {
        WeightsArg::Uniform => EdgeCost::Uniform,
        WeightsArg::Fujiwara => EdgeCost::Fujiwara,
        WeightsArg::Cotan => EdgeCost::Cotangent,
    }
}

/// Turns the filter flags into a [`Filter`], rejecting flags that do not
/// apply to the chosen family (silently ignoring them would mislead).
pub(crate) fn build_filter(f: &FilterOptions) -> Result<Filter> {
    let reject = |flag: &str, present: bool| -> Result<()> {
        if present {
            Err(usage(
                format!("{flag} does not apply to --filter {:?}", f.filter).to_lowercase(),
            ))
        } else {
            Ok(())
        }
    };
    let wrap = |r: meshfilter::Result<Filter>| r.map_err(|e| usage(e.to_string()));
    let steps = f.steps;
    match f.filter {
        FilterArg::Laplacian => {
            reject("--mu", f.mu.is_some())?;
            reject("--pass-band", f.pass_band.is_some())?;
            reject("--lambdas", f.lambdas.is_some())?;
            wrap(Filter::laplacian(f.lambda, steps.unwrap_or(10)))
        }
        FilterArg::Taubin => {
            reject("--lambdas", f.lambdas.is_some())?;
            let steps = steps.unwrap_or(10);
            match (f.mu, f.pass_band) {
                (Some(_), Some(_)) => Err(usage("give either --mu or --pass-band, not both")),
                (None, Some(kpb)) => wrap(Filter::taubin_pass_band(f.lambda, kpb, steps)),
                (mu, None) => wrap(Filter::taubin(f.lambda, mu.unwrap_or(TAUBIN_MU), steps)),
            }
        }
        FilterArg::Sinc => {
            reject("--mu", f.mu.is_some())?;
            reject("--lambdas", f.lambdas.is_some())?;
            let window = match f.window {
                WindowArg::Hamming => Window::Hamming,
                WindowArg::Hanning => Window::Hanning,
                WindowArg::Blackman => Window::Blackman,
                WindowArg::Nuttall => Window::Nuttall,
            };
            wrap(Filter::windowed_sinc(
                f.pass_band.unwrap_or(0.1),
                steps.unwrap_or(20),
                window,
            ))
        }
        FilterArg::List => {
            reject("--mu", f.mu.is_some())?;
            reject("--pass-band", f.pass_band.is_some())?;
            reject("--steps", steps.is_some())?;
            let lambdas = f
                .lambdas
                .clone()
                .ok_or_else(|| usage("--filter list needs --lambdas L1,L2,..."))?;
            wrap(Filter::list(lambdas))
        }
    }
}

/// Warns about a filter that amplifies some frequencies by more than 10 %.
pub(crate) fn warn_gain(ui: &Ui, filter: &Filter) {
    let gain = filter.max_gain();
    if gain > 1.1 {
        ui.warn(&format!(
            "this filter amplifies some frequencies by up to {gain:.3}x (|f(k)| > 1 on [0, 2]): \
             the result may be rough or blow up"
        ));
    }
}

/// Builds constraints on the job's mesh from the operator flags.
pub(crate) fn build_constraints(job: &Job, o: &OperatorOptions) -> Result<Constraints> {
    if o.refresh_every == 0 {
        return Err(usage("--refresh-every must be at least 1"));
    }
    let boundary = match o.boundary {
        BoundaryArg::Free => BoundaryMode::Free,
        BoundaryArg::Fixed => BoundaryMode::Fixed,
        BoundaryArg::Project => BoundaryMode::Project,
        BoundaryArg::Curve => BoundaryMode::Curve,
    };
    let mut c = Constraints::none().with_boundary(boundary);
    if let Some(path) = &o.fix {
        let ids = job.vertex_ids(super::shared::read_fixed_vertices(path, &job.input)?);
        c = c.with_fixed(job.mesh().vertex_count(), &ids)?;
    }
    let creases = super::shared::build_creases(job, &o.creases)?;
    Ok(c.with_creases(creases))
}
