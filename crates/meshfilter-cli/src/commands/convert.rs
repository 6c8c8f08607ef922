//! `meshfilter convert`: read one format, write another, order kept.

use crate::args::ConvertArgs;
use crate::ui::{save, Timings, Ui};
use anyhow::Result;

pub fn run(ui: &Ui, a: ConvertArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    // One of the two is given (the parser requires it).
    let output = a
        .output
        .or(a.output_flag)
        .ok_or_else(|| crate::ui::usage("the file to write: OUTPUT or -o OUTPUT"))?;
    let (file, options) = super::job::open_files(ui, &a.input, &a.input_format, &output, &a.out)?;
    t.mark("load");
    super::job::warn_dropped(ui, &a.input, &output, &file.skipped);
    if let Some(meshfilter_io::Layout::Obj(_)) = file.layout {
        ui.warn(&format!(
            "{}: its texture coordinates, normals, groups and materials are not converted",
            a.input.display()
        ));
    }
    save(&output, &file.mesh, &options)?;
    t.mark("write");
    t.report();
    Ok(())
}
