//! One module per subcommand; `run` dispatches.

mod convert;
mod generate;
mod info;

use crate::args::{Cli, Command};
use crate::ui::Ui;
use anyhow::Result;

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    let ui = Ui {
        quiet: cli.quiet,
        verbose: cli.verbose,
    };
    match cli.command {
        Command::Info(a) => info::run(&ui, a),
        Command::Convert(a) => convert::run(&ui, a),
        Command::Generate(a) => generate::run(&ui, a),
    }
}

/// Builds write options from the shared output flags.
pub(crate) fn write_options(
    out: &crate::args::OutputOptions,
) -> Result<meshfilter_io::WriteOptions<'static>> {
    use meshfilter_io::Encoding;
    Ok(meshfilter_io::WriteOptions {
        format: crate::ui::parse_format(out.output_format.as_deref())?,
        encoding: if out.ascii {
            Encoding::Ascii
        } else if out.binary {
            Encoding::Binary
        } else {
            Encoding::Default
        },
        face_normals: None,
    })
}
