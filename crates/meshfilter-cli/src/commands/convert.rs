//! `meshfilter convert`: read one format, write another, order kept.

use crate::args::ConvertArgs;
use crate::ui::{save, Timings, Ui};
use anyhow::Result;

pub fn run(ui: &Ui, a: ConvertArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    let (file, options) =
        super::open_input_output(ui, &a.input, &a.input_format, &a.output, &a.out)?;
    t.mark("load");
    save(&a.output, &file.mesh, &options)?;
    t.mark("write");
    t.report();
    Ok(())
}
