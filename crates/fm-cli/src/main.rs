//! The `fm` command-line tool: inspect meshes, compute spectra, match shapes,
//! evaluate maps.
//!
//! Exit codes: 0 success, 1 bad input or failure (message on stderr),
//! 2 usage error (clap).
//!
//! Streams: results on stdout (JSON with `--json`), messages and progress
//! on stderr, filtered by the global `-q` / `-v` flags (see [`output`]).

mod cmd;
mod error;
mod output;
mod progress;
mod signals;

use clap::{Parser, Subcommand};

/// Non-rigid shape matching with functional maps.
#[derive(Debug, Parser)]
#[command(
    name = "fm",
    version,
    about,
    long_about = None,
    after_help = "\
Results go to stdout (JSON with --json), messages and progress bars to stderr.
Exit codes: 0 success, 1 bad input or failure (one `fm: error: ...` line on
stderr, no output file written), 2 usage error.

Example:
  fm -v match fixtures/pair/creature_a.off fixtures/pair/creature_b.off \\
      --landmarks fixtures/pair/landmarks.txt -o out/"
)]
struct Cli {
    /// No progress bars and no messages on stderr (results on stdout and
    /// error messages stay). Any command, before or after its name.
    #[arg(short = 'q', long, global = true)]
    quiet: bool,
    /// More detail on stderr: timings per stage, preprocessing notes (-vv:
    /// also per-iteration energies). Any command, before or after its name.
    #[arg(short = 'v', long, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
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
    /// Interactive viewer of a correspondence: one self-contained HTML page (WebGL, picking, errors).
    View(cmd::view::ViewArgs),
    /// Carry a per-vertex field (scalars, UVs, segmentation labels) from the source to the target along a map.
    Transfer(cmd::transfer::TransferArgs),
    /// Run the whole pipeline on the bundled pair and write maps, coloured meshes, pictures and metrics.
    Demo(cmd::demo::DemoArgs),
}

fn main() {
    signals::install();
    let cli = Cli::parse();
    output::set_verbosity(output::Verbosity::from_flags(cli.quiet, cli.verbose));
    let result = match &cli.command {
        Command::Info(args) => cmd::info::run(args),
        Command::Spectrum(args) => cmd::spectrum::run(args),
        Command::Match(args) => cmd::match_cmd::run(args),
        Command::Eval(args) => cmd::eval::run(args),
        Command::Render(args) => cmd::render::run(args),
        Command::View(args) => cmd::view::run(args),
        Command::Transfer(args) => cmd::transfer::run(args),
        Command::Demo(args) => cmd::demo::run(args),
    };
    if let Err(err) = result {
        eprintln!("fm: error: {err}");
        std::process::exit(err.exit_code());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_consistent_and_the_global_flags_go_anywhere() {
        Cli::command().debug_assert();
        for args in [
            &["fm", "-q", "info", "m.off"][..],
            &["fm", "info", "m.off", "--quiet"],
            &["fm", "match", "a.off", "b.off", "--quiet"],
            &["fm", "match", "a.off", "b.off", "-q"],
        ] {
            let cli = Cli::try_parse_from(args).unwrap();
            assert!(cli.quiet, "{args:?}");
        }
        for args in [
            &["fm", "-vv", "eval", "a", "b", "--map", "m"][..],
            &["fm", "eval", "a", "b", "--map", "m", "-v", "-v"],
            &[
                "fm",
                "eval",
                "a",
                "b",
                "--verbose",
                "--map",
                "m",
                "--verbose",
            ],
        ] {
            let cli = Cli::try_parse_from(args).unwrap();
            assert_eq!((cli.quiet, cli.verbose), (false, 2), "{args:?}");
        }
    }

    /// The `fm ...` command lines of a help text or a Markdown page
    /// (a line starting with `fm ` or `  fm `, continuation lines `\\`
    /// joined, `# comments` cut), each split into its words; synopses with
    /// placeholders (`[--json]`, `SRC`, `(a | b)`) are left out.
    fn examples(text: &str) -> Vec<Vec<String>> {
        let mut commands = Vec::new();
        let mut current: Option<String> = None;
        for line in text.lines() {
            let line = line.split(" # ").next().unwrap_or_default();
            let trimmed = line.trim();
            let command = match current.take() {
                Some(start) => format!("{start} {trimmed}"),
                None if line.starts_with("fm ") || line.starts_with("  fm ") => trimmed.to_string(),
                None => continue,
            };
            if let Some(start) = command.strip_suffix('\\') {
                current = Some(start.trim_end().to_string());
                continue;
            }
            let words: Vec<String> = command.split_whitespace().map(String::from).collect();
            let placeholder = |w: &String| {
                w.contains(['[', '(', '<', '|'])
                    || (w.len() >= 3 && w.chars().all(|c| c.is_ascii_uppercase()))
            };
            if !words.iter().any(placeholder) {
                commands.push(words);
            }
        }
        commands
    }

    /// Every example a user copies from `fm --help`, `fm CMD --help`, the
    /// README or docs/cli.md parses as the command line it shows, every
    /// bundled file it names (`fixtures/...`, from the repository root)
    /// exists, and every `fm-demo/` file it reads is one `fm demo` writes.
    #[test]
    fn every_documented_example_parses_and_names_files_that_exist() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let mut top = Cli::command();
        let mut texts = vec![top.render_long_help().to_string()];
        for sub in top.get_subcommands_mut() {
            texts.push(sub.render_long_help().to_string());
        }
        let demo_help = texts
            .iter()
            .find(|t| t.contains("fm demo --out"))
            .unwrap()
            .clone();
        for page in ["README.md", "docs/cli.md"] {
            texts.push(std::fs::read_to_string(root.join(page)).unwrap());
        }
        let mut n = 0;
        for text in &texts {
            for args in examples(text) {
                let shown = args.join(" ");
                if let Err(e) = Cli::try_parse_from(&args) {
                    panic!("{shown}: {e}");
                }
                for arg in &args {
                    if arg.starts_with("fixtures/") {
                        assert!(root.join(arg).exists(), "{shown}: no {arg}");
                    }
                    if let Some(name) = arg.strip_prefix("fm-demo/") {
                        assert!(
                            demo_help.contains(name),
                            "{shown}: fm demo writes no {name}"
                        );
                    }
                }
                n += 1;
            }
        }
        assert!(n >= 25, "only {n} examples found");
    }
}
