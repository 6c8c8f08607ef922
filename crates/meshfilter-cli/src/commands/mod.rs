//! One module per subcommand; `run` dispatches.

mod batch;
mod compare;
mod convert;
mod demo;
mod denoise;
mod dual;
mod figures;
mod generate;
mod info;
mod integrate;
mod job;
mod noise;
mod normals;
mod render;
mod request;
mod shared;
mod smooth;
mod spectrum;
mod studio;
mod subdivide;

use crate::args::{Cli, Command};
use crate::ui::Ui;
use anyhow::Result;

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    run_with(cli, None)
}

/// Runs the parsed command line, reading the loaded mesh from and keeping
/// the result in `in_memory` when given (the studio).
pub fn run_with(cli: Cli, in_memory: Option<&'static crate::in_memory::InMemory>) -> Result<()> {
    let ui = Ui {
        quiet: cli.quiet,
        verbose: cli.verbose,
        max_memory: cli.max_memory,
        allow_collapse: cli.allow_collapse,
        in_memory,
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
        Command::Dual(a) => dual::run(&ui, a),
        Command::Subdivide(a) => subdivide::run(&ui, a),
        Command::Noise(a) => noise::run(&ui, a),
        Command::Render(a) => render::run(&ui, a),
        Command::Demo(a) => demo::run(&ui, a),
        Command::Spectrum(a) => spectrum::run(&ui, a),
        Command::Batch(a) => batch::run(&ui, a),
        Command::Studio(a) => studio::run(&ui, a),
    }
}
