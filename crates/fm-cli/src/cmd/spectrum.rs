use crate::error::CliError;
use crate::output::{emit, print_json};
use fm_mesh::preprocess::{preprocess, PreprocessOptions};
use fm_spectral::eigen::{eigen_basis, EigenOptions};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `fm spectrum`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "The mesh is centered and scaled to unit area first (unreferenced vertices dropped).\n\nExample:\n  fm spectrum fixtures/pair/creature_a.off -k 50 --laplacian intrinsic --json"
)]
pub struct SpectrumArgs {
    /// The mesh (.off, .obj or .ply).
    pub mesh: PathBuf,
    /// Number of eigenpairs.
    #[arg(short = 'k', long, default_value_t = 200)]
    pub k: usize,
    /// Laplacian discretization: cotan or intrinsic.
    #[arg(long, default_value = "intrinsic")]
    pub laplacian: fm_mesh::LaplacianKind,
    /// Print JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Compute and print the `k` smallest eigenvalues of `W phi = lambda A phi`.
/// `seconds` covers the Laplacian and the eigensolver (not reading the file).
pub fn run(args: &SpectrumArgs) -> Result<(), CliError> {
    let mesh = fm_mesh::io::read_mesh(&args.mesh)?;
    let prep =
        preprocess(&mesh, &PreprocessOptions::default()).map_err(|e| e.in_file(&args.mesh))?;
    let start = Instant::now();
    let laplacian =
        fm_mesh::laplacian(&prep.mesh, args.laplacian).map_err(|e| e.in_file(&args.mesh))?;
    let laplacian_seconds = start.elapsed().as_secs_f64();
    let spinner = crate::output::spinner("fm spectrum: eigenpairs");
    let basis = eigen_basis(&laplacian, args.k, &EigenOptions::default());
    spinner.finish_and_clear();
    let basis = basis?;
    let seconds = start.elapsed().as_secs_f64();
    crate::output::detail(&format!(
        "fm spectrum: {} of {} vertices used (centered, unit area); {} Laplacian {laplacian_seconds:.3} s, \
         eigensolver {:.3} s",
        prep.mesh.n_vertices(),
        mesh.n_vertices(),
        args.laplacian.name(),
        seconds - laplacian_seconds
    ));
    if args.json {
        print_json(&serde_json::json!({
            "eigenvalues": basis.eigenvalues,
            "laplacian": args.laplacian.name(),
            "seconds": seconds,
            "n_vertices": prep.mesh.n_vertices(),
            "k": basis.eigenvalues.len(),
        }))
    } else {
        let mut text = String::new();
        let _ = writeln!(
            text,
            "{}: {} eigenvalues ({} Laplacian, {} vertices, {:.3} s)",
            args.mesh.display(),
            basis.eigenvalues.len(),
            args.laplacian.name(),
            prep.mesh.n_vertices(),
            seconds
        );
        for (i, l) in basis.eigenvalues.iter().enumerate() {
            let _ = writeln!(text, "{i:5} {l:.12e}");
        }
        emit(&text)
    }
}
