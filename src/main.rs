//! `spinejump`: generated quadruped dynamics, an own interior-point solver, and the
//! co-optimization of a standing long jump with an elastic, preloaded, lockable spine.

mod model_cli;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Command-line interface of `spinejump`.
#[derive(Debug, Parser)]
#[command(name = "spinejump", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Commands,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
enum Commands {
    /// List, show and evaluate the generated models.
    Model {
        #[command(subcommand)]
        cmd: model_cli::ModelCommand,
    },
    /// Optimize one standing long jump (not implemented yet).
    Jump,
    /// Reproduce the paper's table (not implemented yet).
    Paper,
    /// Time the sample setup (not implemented yet).
    Bench,
}

fn run(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    match cli.command {
        Commands::Model { cmd } => model_cli::run(cmd),
        Commands::Jump => Err("jump: not implemented yet".into()),
        Commands::Paper => Err("paper: not implemented yet".into()),
        Commands::Bench => Err("bench: not implemented yet".into()),
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            // Help and version go to stdout with success; usage errors exit with 2.
            let code = if err.use_stderr() { 2 } else { 0 };
            let _ = err.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err}");
            ExitCode::from(1)
        }
    }
}
