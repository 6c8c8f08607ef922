//! `meshfilter dual`: the dual mesh on its own (the mesh that
//! `integrate --vertex-normals` integrates).

use super::job::Job;
use crate::args::DualArgs;
use crate::ui::{save, Timings, Ui};
use anyhow::Result;
use meshfilter::design::dual::dual_mesh;

pub fn run(ui: &Ui, a: DualArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    let (file, options) = super::job::open(ui, &a.files)?;
    t.mark("load");
    let job = Job::new(ui, &mut t, file, false, crate::memory::NOISE)?;
    let dual = dual_mesh(job.input(), &job.topology).map_err(|e| job.error(e))?;
    t.mark("dual");
    job.warn_dropped(ui, &a.files.input, &a.files.output);
    save(&a.files.output, &dual.mesh, &options)?;
    t.mark("write");
    if !ui.quiet {
        let without = job.input().vertex_count() - dual.mesh.face_count();
        println!(
            "dual mesh: {} vertices (one per face), {} faces (one per interior vertex; {without} boundary, non-manifold or isolated vertices have none)",
            dual.mesh.vertex_count(),
            dual.mesh.face_count()
        );
    }
    t.report();
    Ok(())
}
