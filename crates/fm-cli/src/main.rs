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
    /// Dense correspondence between two meshes (ZoomOut, Discrete Optimization or the smooth method).
    Match(cmd::match_cmd::MatchArgs),
    /// Metrics of a pointwise map against ground truth (accuracy, bijectivity, coverage, smoothness, conformal).
    Eval(cmd::eval::EvalArgs),
    /// Picture of a correspondence: source coloured by position, colours carried to the target, side by side (PNG).
    Render(cmd::render::RenderArgs),
    /// Carry a per-vertex field (scalars, UVs, segmentation labels) from the source to the target along a map.
    Transfer(cmd::transfer::TransferArgs),
    /// Run the whole pipeline on the bundled pair and write maps, coloured meshes, pictures and metrics.
    Demo(cmd::demo::DemoArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Info(args) => cmd::info::run(args),
        Command::Spectrum(args) => cmd::spectrum::run(args),
        Command::Match(args) => cmd::match_cmd::run(args),
        Command::Eval(args) => cmd::eval::run(args),
        Command::Render(args) => cmd::render::run(args),
        Command::Transfer(args) => cmd::transfer::run(args),
        Command::Demo(args) => cmd::demo::run(args),
    };
    if let Err(err) = result {
        eprintln!("fm: error: {err}");
        std::process::exit(err.exit_code());
    }
}
