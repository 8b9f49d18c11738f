//! `fm eval`: the metrics of a pointwise map against ground truth, and
//! optionally pictures of its errors: the cumulative error curve
//! (`--plot`) and the per-vertex error map on the source (`--plot-mesh`).
//!
//! The ground-truth options ([`GroundTruthArgs`]) are shared with `fm match`
//! (flatten them into its arguments and call [`GroundTruthArgs::load`]).

use crate::cmd::render::{parse_size, parse_views, viz_error, ViewList};
use crate::error::CliError;
use crate::output::{self, emit, print_json};
use fm_eval::ground_truth::{read_map_file, IdBase};
use fm_eval::metrics::{cumulative_curve, default_thresholds};
use fm_eval::{report, EvalShape, GeodesicMethod, GroundTruth, MetricOptions};
use fm_viz::plot::{self, CurvePlotOptions, ErrorMapOptions};
use fm_viz::RgbImage;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Where the ground-truth correspondences come from (at most one).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct GroundTruthArgs {
    /// Ground truth is the identity: vertex i <-> vertex i (same
    /// triangulation, e.g. FAUST registrations).
    #[arg(long, conflicts_with_all = ["gt_map", "gt_vts", "gt_pairs"])]
    pub gt_identity: bool,
    /// Ground-truth map file: one target id per line, a line per source
    /// vertex (0-based unless --gt-one-based).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["gt_vts", "gt_pairs"])]
    pub gt_map: Option<PathBuf>,
    /// Template correspondences: line k of SRC.vts <-> line k of TGT.vts
    /// (1-based ids, e.g. FAUST_r/TOSCA `corres/NAME.vts`); every line counts.
    #[arg(long, num_args = 2, value_names = ["SRC_VTS", "TGT_VTS"], conflicts_with = "gt_pairs")]
    pub gt_vts: Option<Vec<PathBuf>>,
    /// Sparse ground truth: lines "source_id target_id" (0-based unless
    /// --gt-one-based).
    #[arg(long, value_name = "FILE")]
    pub gt_pairs: Option<PathBuf>,
    /// The ids of --gt-map / --gt-pairs start at 1 (named apart from
    /// `fm match --one-based`, which is about landmarks).
    #[arg(long)]
    pub gt_one_based: bool,
}

impl GroundTruthArgs {
    /// Whether any ground truth was given.
    pub fn is_given(&self) -> bool {
        self.gt_identity
            || self.gt_map.is_some()
            || self.gt_vts.is_some()
            || self.gt_pairs.is_some()
    }

    /// Read the ground truth for meshes of `n_src` and `n_tgt` vertices
    /// (the ORIGINAL counts, as in the files); `None` when none was given.
    pub fn load(&self, n_src: usize, n_tgt: usize) -> Result<Option<GroundTruth>, CliError> {
        let base = IdBase::from_one_based(self.gt_one_based);
        let gt = if self.gt_identity {
            GroundTruth::identity(n_src, n_tgt)
        } else if let Some(path) = &self.gt_map {
            GroundTruth::read_map(path, base, n_src, n_tgt)
        } else if let Some(paths) = &self.gt_vts {
            GroundTruth::read_vts(&paths[0], &paths[1], n_src, n_tgt)
        } else if let Some(path) = &self.gt_pairs {
            GroundTruth::read_pairs(path, base, n_src, n_tgt)
        } else {
            return Ok(None);
        };
        gt.map(Some).map_err(|e| CliError::Input(e.to_string()))
    }
}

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

Examples:
  fm eval fixtures/pair/creature_a.off fixtures/pair/creature_b.off \\
      --map out/src_to_tgt.txt --map-back out/tgt_to_src.txt \\
      --gt-map fixtures/pair/gt_a_to_b.txt --json
  fm eval a.off b.off --map out/src_to_tgt.txt --gt-identity \\
      --plot errors.png --plot-mesh errors_mesh.png")]
pub struct EvalArgs {
    /// Source mesh (.off, .obj or .ply).
    pub src: PathBuf,
    /// Target mesh.
    pub tgt: PathBuf,
    /// Source-to-target map as `fm match` writes src_to_tgt.txt: one 0-based
    /// target id per line, a line per source vertex.
    #[arg(long, value_name = "FILE")]
    pub map: PathBuf,
    /// Target-to-source map (tgt_to_src.txt): enables bijectivity.
    #[arg(long, value_name = "FILE")]
    pub map_back: Option<PathBuf>,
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
    let src_mesh = fm_mesh::io::read_mesh(&args.src)?;
    let tgt_mesh = fm_mesh::io::read_mesh(&args.tgt)?;
    let (n_src, n_tgt) = (src_mesh.n_vertices(), tgt_mesh.n_vertices());
    let input = |e: fm_eval::EvalError| CliError::Input(e.to_string());
    let map_12 = read_map_file(&args.map, IdBase::Zero, n_src, n_tgt, "target").map_err(input)?;
    let map_21 = match &args.map_back {
        Some(path) => {
            Some(read_map_file(path, IdBase::Zero, n_tgt, n_src, "source").map_err(input)?)
        }
        None => None,
    };
    let gt = args.gt.load(n_src, n_tgt)?.expect("checked above");
    output::detail(&format!(
        "fm eval: read the meshes ({n_src} and {n_tgt} vertices), the maps and {} ground-truth \
         pairs in {:.3} s",
        gt.len(),
        start.elapsed().as_secs_f64()
    ));
    let t = Instant::now();
    let src = EvalShape::new(&src_mesh).map_err(|e| in_file(e, &args.src))?;
    let tgt = EvalShape::new(&tgt_mesh).map_err(|e| in_file(e, &args.tgt))?;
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
        keep_errors: !outputs.is_empty(),
        ..MetricOptions::default()
    };
    let t = Instant::now();
    let spinner = output::spinner("fm eval: metrics");
    let metrics = report::evaluate(&src, &tgt, &map_12, map_21.as_deref(), &gt, &opts);
    spinner.finish_and_clear();
    let mut metrics = metrics.map_err(input)?;
    output::detail(&format!(
        "fm eval: metrics ({} geodesics) in {:.3} s",
        metrics.geodesics,
        t.elapsed().as_secs_f64()
    ));
    if !outputs.is_empty() {
        let t = Instant::now();
        let spinner = output::spinner("fm eval: pictures");
        let errors = metrics.errors.take().unwrap_or_default();
        let pictures = draw_pictures(args, &src_mesh, &errors, &gt);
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
        return print_json(&value);
    }
    emit(&text_report(args, &metrics, &gt))
}

/// The pictures asked for, checked before anything is computed: each
/// destination's folder exists and the destination is not a folder, and
/// the two differ.
fn plot_outputs(args: &EvalArgs) -> Result<Vec<PathBuf>, CliError> {
    let outputs: Vec<PathBuf> = [&args.plot, &args.plot_mesh]
        .into_iter()
        .flatten()
        .cloned()
        .collect();
    if let [a, b] = &outputs[..] {
        if a == b {
            return Err(CliError::Input(format!(
                "--plot and --plot-mesh are both {}: give two different files",
                a.display()
            )));
        }
    }
    for path in &outputs {
        let parent = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if !parent.is_dir() {
            return Err(CliError::Input(format!(
                "{}: cannot write the picture: the folder {} does not exist",
                path.display(),
                parent.display()
            )));
        }
        if path.is_dir() {
            return Err(CliError::Input(format!(
                "{}: is a folder; give a .png file name",
                path.display()
            )));
        }
    }
    Ok(outputs)
}

/// The curve and/or the error map, in the order of [`plot_outputs`], from
/// the accuracy's per-pair `errors` (in the order of `gt`'s pairs, as
/// [`report::evaluate`] keeps them with `keep_errors`).
fn draw_pictures(
    args: &EvalArgs,
    src_mesh: &fm_mesh::TriMesh,
    errors: &[f64],
    gt: &GroundTruth,
) -> Result<Vec<RgbImage>, CliError> {
    let (width, height) = args.plot_size;
    let name = |p: &Path| {
        p.file_name().map_or_else(
            || p.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    };
    let mut pictures = Vec::new();
    if args.plot.is_some() {
        let curve = cumulative_curve(errors, &default_thresholds(args.plot_max, 500));
        let label = format!(
            "{} (mean {:.2})",
            name(&args.map),
            fm_eval::metrics::mean(errors)
        );
        let options = CurvePlotOptions {
            width,
            height,
            title: format!(
                "Cumulative geodesic error: {} -> {}",
                name(&args.src),
                name(&args.tgt)
            ),
            x_max: Some(args.plot_max),
            ..CurvePlotOptions::default()
        };
        let series = plot::Series::new(&label, &curve.thresholds, &curve.fraction);
        pictures.push(plot::plot_cumulative_curves(&[series], &options).map_err(viz_error)?);
    }
    if args.plot_mesh.is_some() {
        let per_vertex =
            plot::vertex_errors(src_mesh.n_vertices(), gt.as_pairs(), errors).map_err(viz_error)?;
        let options = ErrorMapOptions {
            width,
            height,
            views: args.plot_views.0.clone(),
            color_max: args.color_max,
            title: format!(
                "{}: error of each vertex (mean {:.2})",
                name(&args.src),
                fm_eval::metrics::mean(errors)
            ),
            ..ErrorMapOptions::default()
        };
        pictures.push(plot::render_error_map(src_mesh, &per_vertex, &options).map_err(viz_error)?);
    }
    Ok(pictures)
}

/// Write each picture atomically; if one fails, remove those this call
/// created, so a failed run leaves no new file.
fn write_pictures(outputs: &[PathBuf], pictures: Vec<RgbImage>) -> Result<(), CliError> {
    let mut created = Vec::new();
    for (path, picture) in outputs.iter().zip(&pictures) {
        let existed = path.exists();
        if let Err(e) = fm_viz::write_png(path, picture) {
            for p in &created {
                let _ = std::fs::remove_file(p);
            }
            return Err(viz_error(e));
        }
        if !existed {
            created.push(path.clone());
        }
    }
    Ok(())
}

fn in_file(e: fm_eval::EvalError, path: &std::path::Path) -> CliError {
    match e {
        fm_eval::EvalError::Mesh(m) => CliError::Mesh(m.in_file(path)),
        other => CliError::Input(other.to_string()),
    }
}

fn text_report(args: &EvalArgs, m: &fm_eval::Metrics, gt: &GroundTruth) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{} -> {}: {} ground-truth pairs ({}), {} geodesics",
        args.src.display(),
        args.tgt.display(),
        m.n_gt_points,
        gt.kind().name(),
        m.geodesics
    );
    let _ = writeln!(
        t,
        "  accuracy           {:10.4}   (x100, lower is better)",
        m.accuracy
    );
    if let Some(a) = m.accuracy_dijkstra {
        let _ = writeln!(t, "  accuracy_dijkstra  {a:10.4}");
    }
    match m.bijectivity {
        Some(b) => {
            let _ = writeln!(t, "  bijectivity        {b:10.4}   (x100, lower is better)");
        }
        None => {
            let _ = writeln!(t, "  bijectivity               -   (give --map-back)");
        }
    }
    let _ = writeln!(
        t,
        "  coverage           {:10.4}   (% of target area)",
        m.coverage
    );
    let _ = writeln!(
        t,
        "  smoothness         {:10.4}   (Dirichlet energy)",
        m.smoothness
    );
    let _ = writeln!(
        t,
        "  smoothness_ratio   {:10.4}   (1 = as smooth as the source)",
        m.smoothness_ratio
    );
    let _ = writeln!(
        t,
        "  conformal          {:10.4}   (median {:.4}; {:.1}% of the source area collapsed)",
        m.conformal,
        m.conformal_median,
        100.0 * m.conformal_collapsed_fraction
    );
    if let Some(s) = m.seconds {
        let _ = writeln!(t, "  seconds            {s:10.3}");
    }
    if let Some(p) = &args.plot {
        let _ = writeln!(t, "  plot               {}", p.display());
    }
    if let Some(p) = &args.plot_mesh {
        let _ = writeln!(t, "  plot_mesh          {}", p.display());
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{CommandFactory, Parser};

    /// `fm match` flattens the ground-truth options beside its own
    /// `--one-based` (landmarks): the names must not clash.
    #[derive(Debug, Parser)]
    struct MatchLike {
        #[arg(long)]
        one_based: bool,
        #[command(flatten)]
        gt: GroundTruthArgs,
    }

    #[test]
    fn ground_truth_options_flatten_into_a_command_with_one_based() {
        MatchLike::command().debug_assert();
        let parsed =
            MatchLike::try_parse_from(["m", "--one-based", "--gt-map", "x.txt", "--gt-one-based"])
                .unwrap();
        assert!(parsed.one_based && parsed.gt.gt_one_based && parsed.gt.is_given());
        let none = MatchLike::try_parse_from(["m"]).unwrap();
        assert!(!none.gt.is_given());
        assert!(none.gt.load(3, 3).unwrap().is_none());
        assert!(MatchLike::try_parse_from(["m", "--gt-identity", "--gt-map", "x"]).is_err());
    }
}
