//! Project automation.
//!
//! - `cargo xtask eval --dataset NAME [--root DIR] ...`: run methods on a
//!   dataset's pairs and write `results.csv`, `summary.md`, `summary.json`
//!   and cumulative-error plots (see `docs/evaluation.md`);
//! - `cargo xtask merge --out DIR DIR...`: merge the per-pair results of
//!   several (sharded) runs into one set of tables.

mod eval;
mod plots;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(name = "cargo xtask", about = "Project automation for fmkit")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Evaluate methods on a dataset's pairs (resumable; shardable).
    Eval(eval::EvalArgs),
    /// Merge the results of several runs (e.g. the shards of a job array).
    Merge(eval::MergeArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Eval(args) => eval::run(args),
        Command::Merge(args) => eval::merge(args),
    };
    if let Err(message) = result {
        eprintln!("xtask: error: {message}");
        std::process::exit(1);
    }
}
