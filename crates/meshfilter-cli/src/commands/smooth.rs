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
    let (file, options) = super::job::open(ui, &a.files)?;
    t.mark("load");
    let cost = crate::memory::SMOOTH;
    let tiles = super::job::tile_count(&a.tiling, &file.mesh, cost)?;
    let job_cost = tiles.map_or(cost, |n| crate::memory::tiled(cost, n));
    let job = super::job::Job::new(ui, &mut t, file, true, job_cost)?;
    let constraints = build_constraints(ui, &job, &a.operator)?;
    let x = match tiles {
        Some(n) => smooth_in_tiles(ui, &job, &a, &filter, &constraints, n as usize)?,
        None => {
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
            x
        }
    };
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

/// `filter` on the job's mesh in `tiles` tiles ([`meshfilter::mesh::tiles`],
/// halos as many rings deep as the filter has steps): the same bits as in
/// one piece. The whole mesh's constraints (fixed vertices, crease edges)
/// and Fujiwara floor are handed to each tile.
fn smooth_in_tiles(
    ui: &Ui,
    job: &super::job::Job,
    a: &SmoothArgs,
    filter: &meshfilter::filter::Filter,
    constraints: &meshfilter::laplacian::constraints::Constraints,
    tiles: usize,
) -> Result<Vec<glam::DVec3>> {
    use meshfilter::laplacian::constraints::Constraints;
    use meshfilter::mesh::tiles::Tiling;
    let mesh = job.mesh();
    let depth = filter.step_count();
    let tiling = Tiling::new(mesh, &job.topology, tiles, depth);
    ui.detail(&format!(
        "tiles: {} of about {} vertices each, halos {depth} rings deep",
        tiling.count(),
        mesh.vertex_count().div_ceil(tiling.count())
    ));
    let floor = meshfilter::laplacian::isotropic::fujiwara_length_floor(mesh);
    let loop_options =
        LoopOptions::default().with_refresh_every(a.operator.refresh_every.unwrap_or(1));
    let bar = ui.progress(tiling.count() as u64, "smoothing (tiles)");
    let mut out = vec![glam::DVec3::ZERO; mesh.vertex_count()];
    for k in 0..tiling.count() {
        let tile = tiling.tile(mesh, k)?;
        let topology = meshfilter::Topology::new(&tile.mesh);
        let mut c = Constraints::none().with_boundary(constraints.boundary);
        c.fixed = tile.vertex_mask(&constraints.fixed);
        c.creases = tile.edge_mask(&constraints.creases, &job.topology, &topology);
        let mut op =
            IsotropicLaplacian::new(&tile.mesh, &topology, edge_cost(a.operator.weights), &c)?
                .with_nonlinear(a.operator.nonlinear)
                .with_length_floor(floor);
        let y = filtered(
            &mut op,
            tile.mesh.positions(),
            filter,
            loop_options,
            &mut |_| {},
        )
        .map_err(|e| job.error(e))?;
        tile.scatter_core(&y, &mut out);
        bar.set_position(k as u64 + 1);
    }
    bar.finish_and_clear();
    Ok(out)
}
