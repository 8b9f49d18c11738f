//! `fm eval`: the metrics of a pointwise map against ground truth, and
//! optionally pictures of its errors: the cumulative error curve
//! (`--plot`) and the per-vertex error map on the source (`--plot-mesh`).
//!
//! The ground-truth options ([`GroundTruthArgs`], in [`ground_truth`]) are
//! shared with `fm match`; [`pictures`] draws and writes the pictures and
//! the text report.

mod ground_truth;
mod pictures;

pub use ground_truth::GroundTruthArgs;
use pictures::{draw_pictures, plot_outputs, text_report, write_pictures};

use crate::cmd::pair::PairArgs;
use crate::cmd::render::{parse_size, parse_views, ViewList};
use crate::error::CliError;
use crate::output::{self, emit, print_json};
use fm_eval::{report, GeodesicMethod, MetricOptions};
use fm_spectral::{Shape, ShapeOptions};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `fm eval`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Metrics (meshes centered and scaled to unit area; geodesic figures x100):
  accuracy          mean geodesic error on TGT over the ground-truth pairs (lower is better)
  bijectivity       mean distance from x to T21(T12(x)) on SRC (needs --map-back)
  coverage          % of TGT area reached by the map
  smoothness        Dirichlet energy tr((Pi X)^T W (Pi X)); smoothness_ratio = / identity's
  conformal         area-weighted mean sigma_max/sigma_min over faces not collapsed

Pictures (PNG, each written atomically; nothing is written if an input is invalid):
  --plot FILE       the cumulative error curve: the fraction of ground-truth pairs whose
                    error is <= x, for x from 0 to --plot-max (x100, units of sqrt(area)),
                    with axes, ticks and a legend giving the mean error
  --plot-mesh FILE  the SOURCE mesh (views left to right, --plot-views) coloured by the
                    error of each vertex x: d_TGT(T(x), gt(x)) (x100; the mean over its
                    pairs if it has several), viridis from dark purple (0) to yellow
                    (--color-max and above), grey where x has no ground truth; colour
                    bar on the right
  --view FILE       the pair as an interactive HTML page (as fm view), opening on the
                    per-vertex errors: source and target side by side, drag to turn them

Examples:
  fm eval fixtures/pair/creature_a.off fixtures/pair/creature_b.off \\
      --map out/src_to_tgt.txt --map-back out/tgt_to_src.txt \\
      --gt-map fixtures/pair/gt_a_to_b.txt --json
  fm eval fixtures/pair/creature_a.off fixtures/pair/creature_b.off \\
      --map out/src_to_tgt.txt --gt-map fixtures/pair/gt_a_to_b.txt \\
      --plot errors.png --plot-mesh errors_mesh.png --view errors.html
(out/ as written by the first example of fm match --help)")]
pub struct EvalArgs {
    #[command(flatten)]
    pub pair: PairArgs,
    #[command(flatten)]
    pub gt: GroundTruthArgs,
    /// Geodesic distances: heat (the reference's) or dijkstra (edge graph).
    #[arg(long, default_value = "heat", value_parser = ["heat", "dijkstra"])]
    pub geodesics: String,
    /// Also report accuracy with Dijkstra distances (accuracy_dijkstra).
    #[arg(long)]
    pub also_dijkstra: bool,
    /// Print JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write the cumulative geodesic error curve to this PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Write the per-vertex error map of the source to this PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot_mesh: Option<PathBuf>,
    /// Size of each picture, WIDTHxHEIGHT (at least 240x180).
    #[arg(long, value_name = "WxH", default_value = "1200x600", value_parser = parse_size)]
    pub plot_size: (u32, u32),
    /// Right end of the curve's x axis (geodesic error x100).
    #[arg(long, value_name = "X", default_value_t = 25.0, value_parser = parse_positive)]
    pub plot_max: f64,
    /// Error drawn yellow in --plot-mesh, and above (x100); 0 = the largest error.
    #[arg(long, value_name = "X", default_value_t = 10.0, value_parser = parse_nonnegative)]
    pub color_max: f64,
    /// Views of --plot-mesh, left to right (as fm render --views).
    #[arg(long, value_name = "LIST", default_value = "front,back", value_parser = parse_views)]
    pub plot_views: ViewList,
    /// Write the pair as an interactive HTML page coloured by the error of
    /// each source vertex (as `fm view`).
    #[arg(long, value_name = "OUT.html")]
    pub view: Option<PathBuf>,
}

fn parse_number(text: &str) -> Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("'{text}' is not a finite number"))
}

fn parse_positive(text: &str) -> Result<f64, String> {
    let x = parse_number(text)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("{x}: must be positive"))
    }
}

fn parse_nonnegative(text: &str) -> Result<f64, String> {
    let x = parse_number(text)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(format!("{x}: must be 0 (automatic) or positive"))
    }
}

/// Read the meshes, maps and ground truth, compute and print the metrics.
pub fn run(args: &EvalArgs) -> Result<(), CliError> {
    if !args.gt.is_given() {
        return Err(CliError::Input(
            "no ground truth given: pass one of --gt-identity, --gt-map FILE, --gt-vts SRC.vts TGT.vts or --gt-pairs FILE".into(),
        ));
    }
    let outputs = plot_outputs(args)?;
    let start = Instant::now();
    let (src_mesh, tgt_mesh, maps) = args.pair.read()?;
    let (n_src, n_tgt) = (src_mesh.n_vertices(), tgt_mesh.n_vertices());
    let input = |e: fm_eval::EvalError| CliError::Input(e.to_string());
    let gt = args.gt.load(n_src, n_tgt)?.expect("checked above");
    output::detail(&format!(
        "fm eval: read the meshes ({n_src} and {n_tgt} vertices), the maps and {} ground-truth \
         pairs in {:.3} s",
        gt.len(),
        start.elapsed().as_secs_f64()
    ));
    let t = Instant::now();
    let opts = ShapeOptions::default();
    let src = Shape::new(src_mesh, &opts).map_err(|e| in_file(e, &args.pair.src))?;
    let tgt = Shape::new(tgt_mesh, &opts).map_err(|e| in_file(e, &args.pair.tgt))?;
    output::detail(&format!(
        "fm eval: preprocessed (centered, unit area; {} and {} vertices used) in {:.3} s",
        src.n_vertices(),
        tgt.n_vertices(),
        t.elapsed().as_secs_f64()
    ));
    let geodesics: GeodesicMethod = args.geodesics.parse().map_err(CliError::Input)?;
    let opts = MetricOptions {
        geodesics,
        also_dijkstra: args.also_dijkstra,
        curve_steps: 0,
        keep_errors: !outputs.is_empty() || args.view.is_some(),
        ..MetricOptions::default()
    };
    let t = Instant::now();
    let spinner = output::spinner("fm eval: metrics");
    let metrics = report::evaluate(&src, &tgt, &maps.p2p_12, maps.p2p_21.as_deref(), &gt, &opts);
    spinner.finish_and_clear();
    let mut metrics = metrics.map_err(input)?;
    output::detail(&format!(
        "fm eval: metrics ({} geodesics) in {:.3} s",
        metrics.geodesics,
        t.elapsed().as_secs_f64()
    ));
    let errors = metrics.errors.take().unwrap_or_default();
    if let Some(html) = &args.view {
        let per_vertex = fm_viz::plot::vertex_errors(n_src, gt.as_pairs(), &errors)
            .map_err(crate::cmd::render::viz_error)?;
        let pair = fm_viz::ViewerPair {
            p2p_12: Some(&maps.p2p_12),
            p2p_21: maps.p2p_21.as_deref(),
            vertex_errors: Some(&per_vertex),
            error_max: args.color_max,
            coloring: fm_viz::Coloring::Error,
            ..fm_viz::ViewerPair::new(src.original(), tgt.original())
        };
        crate::cmd::view::write_page(html, &args.pair.src, &args.pair.tgt, pair)?;
    }
    if !outputs.is_empty() {
        let t = Instant::now();
        let spinner = output::spinner("fm eval: pictures");
        let pictures = draw_pictures(args, src.original(), &errors, &gt);
        spinner.finish_and_clear();
        write_pictures(&outputs, pictures?)?;
        output::detail(&format!(
            "fm eval: drew and wrote {} picture(s) in {:.3} s",
            outputs.len(),
            t.elapsed().as_secs_f64()
        ));
    }
    metrics.seconds = Some(start.elapsed().as_secs_f64());
    if args.json {
        let mut value = report::to_json(&metrics);
        value["ground_truth"] = gt.kind().name().into();
        if let Some(p) = &args.plot {
            value["plot"] = p.display().to_string().into();
        }
        if let Some(p) = &args.plot_mesh {
            value["plot_mesh"] = p.display().to_string().into();
        }
        if let Some(p) = &args.view {
            value["view"] = p.display().to_string().into();
        }
        return print_json(&value);
    }
    emit(&text_report(args, &metrics, &gt))
}

pub(crate) fn in_file(e: fm_spectral::SpectralError, path: &std::path::Path) -> CliError {
    match e {
        fm_spectral::SpectralError::Mesh(m) => CliError::Mesh(m.in_file(path)),
        other => CliError::Input(format!("{}: {other}", path.display())),
    }
}
