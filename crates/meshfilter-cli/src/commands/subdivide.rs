//! `meshfilter subdivide`: linear subdivision (paper §12, Fig. 11), with
//! creases and fixed vertices carried to the refined mesh and written in the
//! formats `--creases` and `--fix` read.

use super::job::Job;
use super::shared::{build_creases, read_fixed_vertices};
use crate::args::SubdivideArgs;
use crate::ui::{save, usage, Timings, Ui};
use anyhow::{Context, Result};
use meshfilter::design::subdivide::subdivide;
use meshfilter::Topology;
use std::fmt::Write as _;

/// The most levels: 4⁸ = 65,536 times the faces.
const MAX_LEVELS: usize = 8;

pub fn run(ui: &Ui, a: SubdivideArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    if a.levels > MAX_LEVELS {
        return Err(usage(format!(
            "--levels {} is more than {MAX_LEVELS} (each level multiplies the faces by 4)",
            a.levels
        )));
    }
    if a.write_creases.is_some() && a.creases.crease_angle.is_none() && a.creases.creases.is_none()
    {
        return Err(usage("--write-creases needs --crease-angle or --creases"));
    }
    if a.write_fix.is_some() && a.fix.is_none() {
        return Err(usage("--write-fix needs --fix"));
    }
    super::job::protect_other_inputs(&a.files, &[a.creases.creases.as_deref(), a.fix.as_deref()])?;
    for out in [&a.write_creases, &a.write_fix].into_iter().flatten() {
        meshfilter_io::check_writable(out)?;
    }
    let (file, options) = super::job::open(ui, &a.files)?;
    t.mark("load");
    // The result has about 4^levels times the input's elements.
    let growth = 4u64.saturating_pow(a.levels as u32);
    let elements = (file.mesh.vertex_count() + file.mesh.face_indices().len()) as u64;
    if let Some(limit) = ui.max_memory.or_else(crate::memory::available) {
        let estimate = elements
            .saturating_mul(growth)
            .saturating_mul(crate::memory::SUBDIVIDE.0);
        if estimate > limit {
            anyhow::bail!(
                "{} levels of {} need about {} of memory, more than {}: use fewer levels or raise --max-memory",
                a.levels,
                a.files.input.display(),
                crate::memory::show_size(estimate),
                crate::memory::show_size(limit)
            );
        }
    }
    let job = Job::new(ui, &mut t, file, false, crate::memory::NOISE)?;
    let creases = build_creases(ui, &job, &a.creases)?;
    let fixed = match &a.fix {
        Some(path) => {
            let mut mask = vec![false; job.input().vertex_count()];
            for v in read_fixed_vertices(path, job.input())? {
                mask[v] = true;
            }
            mask
        }
        None => Vec::new(),
    };
    let result = subdivide(job.input(), a.levels).map_err(|e| job.error(e))?;
    t.mark("subdivide");
    let (v, f) = (result.mesh.vertex_count(), result.mesh.face_count());
    job.warn_dropped(ui, &a.files.input, &a.files.output);
    save(&a.files.output, &result.mesh, &options)?;
    if !ui.quiet {
        println!(
            "subdivide: {} levels, {} -> {v} vertices, {} -> {f} faces{}",
            a.levels,
            job.input().vertex_count(),
            job.input().face_count(),
            if result.mesh.is_triangle_mesh() {
                " (triangles)"
            } else {
                " (quads)"
            }
        );
    }
    if let Some(path) = &a.write_creases {
        let topology = Topology::new(&result.mesh);
        let carried = result.carry_creases(&job.topology, &creases, &topology);
        let mut text = String::from("# crease edges: pairs of 0-based vertex indices\n");
        let mut count = 0;
        for (e, _) in carried.iter().enumerate().filter(|(_, &c)| c) {
            let [a, b] = topology.edges()[e];
            let _ = writeln!(text, "{a} {b}");
            count += 1;
        }
        meshfilter_io::write_atomic(path, text.as_bytes())
            .with_context(|| format!("{}", path.display()))?;
        if !ui.quiet {
            println!("{}: {count} crease edges", path.display());
        }
    }
    if let Some(path) = &a.write_fix {
        let carried = result.carry_fixed(&fixed);
        let mut text = String::from("# fixed vertices: 0-based indices\n");
        for (v, _) in carried.iter().enumerate().filter(|(_, &c)| c) {
            let _ = writeln!(text, "{v}");
        }
        meshfilter_io::write_atomic(path, text.as_bytes())
            .with_context(|| format!("{}", path.display()))?;
    }
    t.mark("write");
    t.report();
    Ok(())
}
