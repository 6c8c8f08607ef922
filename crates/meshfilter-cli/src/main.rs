//! The `meshfilter` command-line tool: parse → validate → call the library →
//! write. Exit codes: 0 success, 1 runtime error (bad file, bad mesh,
//! failed computation), 2 usage error (bad flags or parameters).

mod args;
mod commands;
mod memory;
mod signals;
mod ui;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    signals::install();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let usage = e.downcast_ref::<ui::UsageError>().is_some();
            eprintln!("meshfilter: error: {e:#}");
            ExitCode::from(if usage { 2 } else { 1 })
        }
    }
}
