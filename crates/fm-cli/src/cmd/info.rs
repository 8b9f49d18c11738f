use crate::error::CliError;
use std::path::PathBuf;

/// Arguments of `fm info`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Example:\n  fm info ../shared/data/faust_r/tr_reg_000.off --json")]
pub struct InfoArgs {
    /// The mesh (.off, .obj or .ply).
    pub mesh: PathBuf,
    /// Print JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(_args: &InfoArgs) -> Result<(), CliError> {
    Err(CliError::Input("fm info: not implemented yet".into()))
}
