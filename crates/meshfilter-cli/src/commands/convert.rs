//! `meshfilter convert`: read one format, write another, order kept.

use crate::args::ConvertArgs;
use crate::ui::{save, Timings, Ui};
use anyhow::Result;

pub fn run(ui: &Ui, a: ConvertArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    let (file, options) = super::job::open_files(ui, &a.input, &a.input_format, &a.output, &a.out)?;
    t.mark("load");
    super::job::warn_dropped(ui, &a.input, &a.output, &file.skipped);
    if let Some(meshfilter_io::Layout::Obj(_)) = file.layout {
        ui.warn(&format!(
            "{}: its texture coordinates, normals, groups and materials are not converted",
            a.input.display()
        ));
    }
    save(&a.output, &file.mesh, &options)?;
    t.mark("write");
    t.report();
    Ok(())
}
