//! One module per subcommand; `run` dispatches.

mod compare;
mod convert;
mod demo;
mod denoise;
mod generate;
mod info;
mod integrate;
mod job;
mod noise;
mod normals;
mod render;
mod shared;
mod smooth;
mod spectrum;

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
        Command::Smooth(a) => smooth::run(&ui, a),
        Command::Normals(a) => normals::run(&ui, a),
        Command::Denoise(a) => denoise::run(&ui, a),
        Command::Integrate(a) => integrate::run(&ui, a),
        Command::Compare(a) => compare::run(&ui, a),
        Command::Noise(a) => noise::run(&ui, a),
        Command::Render(a) => render::run(&ui, a),
        Command::Demo(a) => demo::run(&ui, a),
        Command::Spectrum(a) => spectrum::run(&ui, a),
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
        layout: None,
    })
}

/// A usage error, before any work, when the output's format is neither
/// given nor told by its extension.
pub(crate) fn require_known_format(
    output: &std::path::Path,
    options: &meshfilter_io::WriteOptions,
) -> Result<()> {
    if options.format.is_none() && meshfilter_io::Format::from_path(output).is_none() {
        return Err(crate::ui::usage(format!(
            "{}: cannot tell the output format from the extension: use .obj, .ply, .off or .stl, or give --output-format",
            output.display()
        )));
    }
    Ok(())
}

/// The start of every filter command: checks the output flags and that the
/// output does not overwrite the input (unless `--force`), then loads the
/// input. Returns the loaded file and the options to write the result with.
pub(crate) fn open_input_output(
    ui: &Ui,
    input: &std::path::Path,
    input_format: &crate::args::InputFormat,
    output: &std::path::Path,
    out: &crate::args::OutputOptions,
) -> Result<(
    meshfilter_io::MeshFile,
    meshfilter_io::WriteOptions<'static>,
)> {
    let options = write_options(out)?;
    crate::ui::protect_inputs(output, &[input], out.force)?;
    require_known_format(output, &options)?;
    let format = crate::ui::parse_format(input_format.input_format.as_deref())?;
    let file = crate::ui::load(ui, input, format)?;
    Ok((file, options))
}

/// [`open_input_output`] for commands that filter a mesh: also renumbers
/// it for locality when that pays and `reorder` allows it (see
/// [`job::Job`]), and builds its topology, marking `load`, `reorder` and
/// `topology` in the timings.
pub(crate) fn open_filter_job(
    ui: &Ui,
    t: &mut crate::ui::Timings,
    input: &std::path::Path,
    input_format: &crate::args::InputFormat,
    output: &std::path::Path,
    out: &crate::args::OutputOptions,
    reorder: bool,
) -> Result<(job::Job, meshfilter_io::WriteOptions<'static>)> {
    let (file, options) = open_input_output(ui, input, input_format, output, out)?;
    t.mark("load");
    Ok((job::Job::new(ui, t, file, reorder), options))
}
