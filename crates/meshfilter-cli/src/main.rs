//! The `meshfilter` command-line tool: parse → validate → call the library →
//! write. Exit codes: 0 success, 1 runtime error (bad file, bad mesh,
//! failed computation), 2 usage error (bad flags or parameters).

mod args;
mod commands;
mod huge_pages;
mod in_memory;
mod memory;
mod signals;
mod ui;

use clap::Parser;
use std::process::ExitCode;

#[global_allocator]
static ALLOCATOR: huge_pages::HugePageAllocator = huge_pages::HugePageAllocator;

fn main() -> ExitCode {
    if let Some(code) = help_of_unknown_command() {
        return code;
    }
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
    // A command runs on a worker of rayon's pool, not on the main thread:
    // every parallel loop of the library is then a local fork (a spin
    // latch), where from outside the pool each one is a job sent to the
    // pool and a sleep until it is done — a round trip through the kernel
    // that a denoise of a small mesh pays hundreds of times. Not the
    // studio: it waits for its server threads, whose jobs need the pool's
    // workers (on one thread, a worker waiting there would starve them).
    let result = if matches!(cli.command, args::Command::Studio(_)) {
        commands::run(cli)
    } else {
        signals::default_sigpipe();
        rayon::scope(|_| commands::run(cli))
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let usage = e.downcast_ref::<ui::UsageError>().is_some();
            eprintln!("meshfilter: error: {e:#}");
            ExitCode::from(if usage { 2 } else { 1 })
        }
    }
}

/// `meshfilter help smoth`: clap's `help` subcommand reports an unknown
/// name without the suggestion it gives for `meshfilter smoth`; this gives
/// it (exit 2).
fn help_of_unknown_command() -> Option<ExitCode> {
    use clap::CommandFactory;
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let name = match argv.as_slice() {
        [help, name, ..] if help == "help" => name,
        _ => return None,
    };
    let command = args::Cli::command();
    let names: Vec<String> = command
        .get_subcommands()
        .map(|c| c.get_name().to_string())
        .collect();
    if names.iter().any(|n| n == name) || name.starts_with('-') {
        return None;
    }
    let closest = names
        .iter()
        .map(|n| (edit_distance(n, name), n))
        .min()
        .filter(|(d, _)| *d <= 2 + name.len() / 4)
        .map(|(_, n)| n);
    match closest {
        Some(n) => eprintln!(
            "meshfilter: error: no command '{name}'; did you mean '{n}'? (meshfilter help {n})"
        ),
        None => eprintln!(
            "meshfilter: error: no command '{name}'; the commands are: {}",
            names.join(", ")
        ),
    }
    Some(ExitCode::from(2))
}

/// Levenshtein distance between two short words.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}
