//! `fm match SRC TGT`: dense correspondences between two meshes with one of
//! the solver presets, from landmarks, WKS descriptors or a given map.
//!
//! The arguments are here; [`inputs`] turns them into the library's
//! `MatchRequest` (every input file checked against the meshes before
//! anything is computed) and [`run`] runs `fm_match::Matcher` and writes
//! the results at the end (each file atomically), so a failed run leaves
//! no output. Maps are written in the ids of the user's files whatever the
//! preprocessing dropped.

mod inputs;
mod run;

pub(crate) use inputs::id_error;
pub use run::run;

use fm_mesh::LaplacianKind;
use std::path::PathBuf;

/// The values of `--init`, each one `fm_match::InitMethod`.
fn init_values() -> clap::builder::PossibleValuesParser {
    use clap::builder::PossibleValue;
    clap::builder::PossibleValuesParser::new([
        PossibleValue::new("landmarks")
            .help("A 5 x 5 functional map fitted from landmark-localized WKS (needs --landmarks)"),
        PossibleValue::new("wks").help(
            "A 35 x 35 functional map fitted from whole-shape WKS (no input needed; weak on \
             non-isometric pairs)",
        ),
        PossibleValue::new("landmark_free").help(
            "No input needed (the default without --landmarks or a map): matchings of the \
             shapes' geodesic extremities refined cheaply, the best by a ground-truth-free \
             orientation-aware score guides the refinement (near-isometric pairs)",
        ),
        PossibleValue::new("map")
            .help("A given pointwise map (needs --init-map and/or --init-map-back)"),
    ])
}

/// Arguments of `fm match`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Output files (in DIR, each written atomically; nothing is written if an input is invalid):
  src_to_tgt.txt   one line per source vertex (file order): its 0-based target vertex
  tgt_to_src.txt   one line per target vertex: its 0-based source vertex
  fmap_12.txt      C_12 (source -> target spectral coefficients, from tgt_to_src), one row per line
  fmap_21.txt      C_21 (target -> source), one row per line
  summary.json     preset, every parameter, vertex counts, seconds per stage, per-iteration energies

Initialization: --init landmarks is the default when --landmarks is given, --init map when
--init-map or --init-map-back is given, --init landmark_free otherwise. A missing map direction is
derived from the given one by the nearest image in 3-D.

Examples: (run from the repository root; fixtures/pair holds the pair of fm demo)
  fm match fixtures/pair/creature_a.off fixtures/pair/creature_b.off \\
      --landmarks fixtures/pair/landmarks.txt -o out/
  fm match fixtures/pair/creature_a.off fixtures/pair/creature_b.off \\
      --landmarks fixtures/pair/landmarks.txt --preset rhm -o out_rhm/ --json
  fm match fixtures/pair/creature_a.off fixtures/pair/creature_b.off \\
      --init map --init-map out/src_to_tgt.txt --preset zoomout -o out_zoomout/
  fm match fixtures/pair/creature_a.off fixtures/pair/creature_b.off \\
      --landmarks fixtures/pair/landmarks.txt --config my.toml -k 120 -o out_config/

A config file (my.toml above) overrides keys of a preset, e.g.:
  preset = \"dirichlet\"
  nit = 8
  [smooth]
  smooth_weight = 1e-2
")]
pub struct MatchArgs {
    /// Source mesh S1 (.off, .obj or .ply).
    pub src: PathBuf,
    /// Target mesh S2 (.off, .obj or .ply).
    pub tgt: PathBuf,
    /// Solver preset (the list comes from the energy registry and the
    /// oriented presets).
    #[arg(long, help = format!(
        "Solver preset: {} [default: {}, or the config file's `preset`]",
        fm_match::config::preset_help(),
        fm_match::pipeline::DEFAULT_PRESET
    ))]
    pub preset: Option<String>,
    /// Initialization (see below for the default).
    #[arg(long, value_parser = init_values())]
    pub init: Option<String>,
    /// Landmark file: lines `i j` (source vertex i <-> target vertex j, 0-based); `#` comments and
    /// blank lines are allowed. At least 3 pairs (5 recommended).
    #[arg(long, value_name = "FILE")]
    pub landmarks: Option<PathBuf>,
    /// Ids in the --landmarks and --init-map files are 1-based.
    #[arg(long)]
    pub one_based: bool,
    /// Initial source-to-target map: one line per source vertex holding its target vertex.
    #[arg(long, value_name = "FILE")]
    pub init_map: Option<PathBuf>,
    /// Initial target-to-source map: one line per target vertex (derived when absent).
    #[arg(long, value_name = "FILE")]
    pub init_map_back: Option<PathBuf>,
    /// TOML file overriding preset parameters (unknown keys are errors).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Laplacian discretization: intrinsic or cotan.
    #[arg(long, default_value = "intrinsic")]
    pub laplacian: LaplacianKind,
    /// Size K of each shape's spectral basis (every k of the preset's schedule must fit; lowered,
    /// with the schedule and a warning, for meshes with fewer vertices).
    #[arg(short = 'k', long = "n-eigen", default_value_t = 200)]
    pub n_eigen: usize,
    /// Large-mesh path (solve on reduced problems of --samples samples, dense maps at the
    /// end): auto (when a mesh has --reduce-threshold vertices or more), always or never.
    #[arg(long, default_value = "auto", value_parser = ["auto", "always", "never"])]
    pub reduce: String,
    /// Vertex count from which --reduce auto takes the large-mesh path.
    #[arg(long, value_name = "N", default_value_t = fm_match::DEFAULT_LARGE_THRESHOLD)]
    pub reduce_threshold: usize,
    /// Samples of each reduced problem on the large-mesh path.
    #[arg(long, value_name = "M", default_value_t = 3000)]
    pub samples: usize,
    /// Output directory (created if needed). Without it nothing is written.
    #[arg(short = 'o', long = "out", value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also write DIR/src_colored.ply and DIR/tgt_colored.ply: the source
    /// coloured by its coordinates and the colours pulled back onto the target.
    #[arg(long, requires = "out")]
    pub colors: bool,
    /// Also draw source and target side by side, coloured by the map, as a PNG.
    #[arg(long, value_name = "OUT.png")]
    pub render: Option<PathBuf>,
    /// Views of --render (front, back, left, right, top, bottom, or AZ:EL), comma-separated.
    #[arg(long, default_value = "front", requires = "render")]
    pub views: String,
    /// Also write the pair as an interactive HTML page (as `fm view`).
    #[arg(long, value_name = "OUT.html")]
    pub view: Option<PathBuf>,
    /// Ground truth: with it the metrics of fm eval go into summary.json.
    #[command(flatten)]
    pub gt: crate::cmd::eval::GroundTruthArgs,
}
