//! The `fm` command-line tool: inspect meshes, compute spectra, match shapes,
//! evaluate maps.
//!
//! Exit codes: 0 success, 1 bad input or failure (message on stderr),
//! 2 usage error (clap).

mod cmd;
mod error;
mod output;

use clap::{Parser, Subcommand};

/// Non-rigid shape matching with functional maps.
#[derive(Debug, Parser)]
#[command(name = "fm", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Describe a mesh: counts, components, boundaries, defects, area.
    Info(cmd::info::InfoArgs),
    /// Laplace-Beltrami eigenvalues of a mesh (after centering and unit-area scaling).
    Spectrum(cmd::spectrum::SpectrumArgs),
    /// Metrics of a pointwise map against ground truth (accuracy, bijectivity, coverage, smoothness, conformal).
    Eval(cmd::eval::EvalArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Info(args) => cmd::info::run(args),
        Command::Spectrum(args) => cmd::spectrum::run(args),
        Command::Eval(args) => cmd::eval::run(args),
    };
    if let Err(err) = result {
        eprintln!("fm: error: {err}");
        std::process::exit(err.exit_code());
    }
}
