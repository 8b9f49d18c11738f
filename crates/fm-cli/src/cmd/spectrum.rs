use crate::error::CliError;
use std::path::PathBuf;

/// Arguments of `fm spectrum`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Example:\n  fm spectrum ../shared/data/faust_r/tr_reg_000.off -k 50 --laplacian intrinsic --json"
)]
pub struct SpectrumArgs {
    /// The mesh (.off, .obj or .ply).
    pub mesh: PathBuf,
    /// Number of eigenpairs.
    #[arg(short = 'k', long, default_value_t = 200)]
    pub k: usize,
    /// Laplacian discretization: cotan or intrinsic.
    #[arg(long, default_value = "cotan")]
    pub laplacian: fm_mesh::LaplacianKind,
    /// Print JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(_args: &SpectrumArgs) -> Result<(), CliError> {
    Err(CliError::Input("fm spectrum: not implemented yet".into()))
}
