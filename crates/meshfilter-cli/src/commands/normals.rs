//! `meshfilter normals`: face-normal filtering on the unit sphere.

use super::request::{normal_request, sphere_operator, sphere_setup};
use super::shared::build_creases;
use super::shared::cli_error;

use crate::args::NormalsArgs;
use crate::ui::{usage, Timings, Ui};
use anyhow::Result;
use meshfilter::filter::smooth::{apply_filter, LoopOptions};
use meshfilter::laplacian::sphere::filter_normals_tiled;
use meshfilter::measure::metrics::angular_change;
use meshfilter::mesh::geometry::face_normals;
use meshfilter_io::Format;

pub fn run(ui: &Ui, a: NormalsArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    let request = normal_request(&a.normals, &a.creases);
    // The paper's Fig. 1 takes 4 normal steps.
    let (filter, _) = request
        .normal_filter(request.mode(), 4)
        .map_err(cli_error)?;
    let format = match a.files.out.output_format.as_deref() {
        Some(f) => crate::ui::parse_format(Some(f))?,
        None => Format::from_path(&a.files.output),
    };
    if format != Some(Format::Ply) {
        return Err(usage(format!(
            "{}: face normals are written as PLY per-face properties nx ny nz: give a .ply output",
            a.files.output.display()
        )));
    }
    super::job::protect_other_inputs(
        &a.files,
        &[
            a.creases.creases.as_deref(),
            a.normals.fix_faces.as_deref().map(std::path::Path::new),
        ],
    )?;
    let cost = if request.mode() == meshfilter::denoise::request::WeightMode::Guided {
        crate::memory::GUIDED
    } else {
        crate::memory::NORMALS
    };
    let (file, mut options) = super::job::open(ui, &a.files)?;
    t.mark("load");
    let tiles = super::job::tile_count(&a.tiling, &file.mesh, cost)?;
    let job_cost = tiles.map_or(cost, |n| crate::memory::tiled(cost, n));
    let job = super::job::Job::new(ui, &mut t, file, true, job_cost)?;
    let creases = build_creases(ui, &job, &a.creases)?;
    let before = face_normals(job.mesh());
    let n = match tiles {
        Some(count) => {
            let setup = sphere_setup(&job, &request, a.normals.fix_faces.as_deref(), creases)?;
            t.mark("operator");
            let bar = ui.progress(count, "filtering normals (tiles)");
            let tiled = filter_normals_tiled(
                job.mesh(),
                &job.topology,
                &setup,
                &filter,
                count as usize,
                &mut |done, _| bar.set_position(done as u64),
            )
            .map_err(|e| job.error(e))?;
            bar.finish_and_clear();
            ui.detail(&format!(
                "tiles: {} of about {} vertices each, halos {} rings deep",
                tiled.tiles,
                job.mesh().vertex_count().div_ceil(tiled.tiles),
                tiled.depth
            ));
            tiled.normals
        }
        None => {
            let mut op = sphere_operator(&job, &request, a.normals.fix_faces.as_deref(), creases)?;
            t.mark("operator");
            let mut n = before.clone();
            let bar = ui.progress(filter.step_count() as u64, "filtering normals");
            apply_filter(&mut op, &mut n, &filter, LoopOptions::default(), &mut |k| {
                bar.set_position(k as u64)
            })
            .map_err(|e| job.error(e))?;
            bar.finish_and_clear();
            n
        }
    };
    t.mark("steps");
    let n = job.face_values_out(n);
    options.format = Some(Format::Ply);
    options.face_normals = Some(&n);
    job.warn_dropped(ui, &a.files.input, &a.files.output);
    crate::ui::save(&a.files.output, job.input(), &options)?;
    t.mark("write");
    let (mean, max) = angular_change(&before, &n);
    if !ui.quiet {
        println!(
            "filtered {} face normals ({} step{}): mean angular change {mean:.4}°, largest {max:.4}°",
            n.len(),
            filter.step_count(),
            if filter.step_count() == 1 { "" } else { "s" }
        );
    }
    t.report();
    Ok(())
}
