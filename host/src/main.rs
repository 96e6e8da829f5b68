//! The `formwork` command line: argument parsing, logging, error printing and exit
//! codes. Every subcommand lives in its own file under `cli/` and calls library code.

#![forbid(unsafe_code)]

mod cli;

use clap::{CommandFactory, FromArgMatches, Subcommand};
use std::process::ExitCode;

/// Fabric-formwork casting: from a target mesh to cutting patterns, predicted shape
/// and rig plan.
///
/// Logs go to stderr; set RUST_LOG (e.g. RUST_LOG=debug) for more.
#[derive(Debug, clap::Parser)]
#[command(name = "formwork", version, propagate_version = true)]
struct Cli {
    /// Print one JSON object on stdout instead of the human-readable summary.
    #[arg(long, global = true)]
    json: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Inspect(cli::inspect::Args),
    Orient(cli::orient::Args),
    Panels(cli::panels::Args),
    Rig(cli::rig::Args),
    Export(cli::export::Args),
    Simulate(cli::simulate::Args),
    Statics(cli::statics::Args),
    Plan(Box<cli::plan::Args>),
}

fn main() -> ExitCode {
    cli::init_logging();
    let matches = Cli::command()
        .after_help(cli::exit::Exit::help())
        .get_matches();
    let args = match Cli::from_arg_matches(&matches) {
        Ok(a) => a,
        Err(e) => e.exit(),
    };
    let ctx = cli::Ctx { json: args.json };
    let result = match &args.command {
        Command::Inspect(a) => cli::inspect::run(a, &ctx),
        Command::Orient(a) => cli::orient::run(a, &ctx),
        Command::Panels(a) => cli::panels::run(a, &ctx),
        Command::Rig(a) => cli::rig::run(a, &ctx),
        Command::Export(a) => cli::export::run(a, &ctx),
        Command::Simulate(a) => cli::simulate::run(a, &ctx),
        Command::Statics(a) => cli::statics::run(a, &ctx),
        Command::Plan(a) => cli::plan::run(a, &ctx),
    };
    cli::exit::finish(result)
}
