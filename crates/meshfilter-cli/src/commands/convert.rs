//! `meshfilter convert`: read one format, write another, order kept.

use crate::args::ConvertArgs;
use crate::ui::{load, parse_format, protect_inputs, save, Timings, Ui};
use anyhow::Result;

pub fn run(ui: &Ui, a: ConvertArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    let options = super::write_options(&a.out)?;
    protect_inputs(&a.output, &[&a.input], a.out.force)?;
    let file = load(
        ui,
        &a.input,
        parse_format(a.input_format.input_format.as_deref())?,
    )?;
    t.mark("load");
    save(&a.output, &file.mesh, &options)?;
    t.mark("write");
    t.report();
    Ok(())
}
