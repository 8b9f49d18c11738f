//! `fm view`: a correspondence as one interactive HTML page (both meshes
//! in WebGL, cameras in sync, colours carried along the map, picking,
//! landmarks, per-vertex errors with ground truth). The page is drawn by
//! `fm_viz::viewer`; `fm match --view`, `fm eval --view` and `fm demo`
//! write it through [`write_page`].

use crate::cmd::eval::{in_file, GroundTruthArgs};
use crate::cmd::render::viz_error;
use crate::error::CliError;
use crate::output::{emit, print_json};
use fm_eval::{report, GeodesicMethod, GroundTruth, MetricOptions};
use fm_mesh::io::{ids, IdBase};
use fm_mesh::TriMesh;
use fm_spectral::{Shape, ShapeOptions};
use fm_viz::{Coloring, ViewerPair};
use std::path::{Path, PathBuf};

/// Arguments of `fm view`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
The page needs nothing but a browser (no network): open it with any current
Chromium, Chrome, Firefox or Safari. Source on the left, target on the right.

  drag: rotate both shapes      shift- or right-drag: pan      wheel: zoom
  click a point: a magenta marker there and at its image on the other shape
  (blue markers: the vertices the other map sends back to it)
  colour: position (source by position, colours carried along the map;
          grey = target vertices no source vertex reaches), pattern (a
          checkerboard over the same colours: tears and flips show), error
          (with ground truth: viridis per source vertex up to --color-max)
  URL: pair.html#pick=src:123 (or tgt:ID), #view=30:10, #mode=pattern

Examples (after `fm demo`, which writes fm-demo/):
  fm view fm-demo/creature_a.off fm-demo/creature_b.off \\
      --map fm-demo/src_to_tgt.txt --map-back fm-demo/tgt_to_src.txt -o pair.html
  fm view fm-demo/creature_a.off fm-demo/creature_b.off \\
      --map fm-demo/src_to_tgt.txt --gt-map fm-demo/gt_a_to_b.txt -o errors.html")]
pub struct ViewArgs {
    /// Source mesh (.off, .obj or .ply).
    pub src: PathBuf,
    /// Target mesh.
    pub tgt: PathBuf,
    /// Source-to-target map as `fm match` writes src_to_tgt.txt: one 0-based
    /// target id per line, a line per source vertex.
    #[arg(long, value_name = "FILE", required_unless_present = "map_back")]
    pub map: Option<PathBuf>,
    /// Target-to-source map (tgt_to_src.txt): the target pulls the source's
    /// colours exactly, and clicks on the target find their image.
    #[arg(long, value_name = "FILE")]
    pub map_back: Option<PathBuf>,
    /// Landmark pairs, lines "source_id target_id" (as `fm match --landmarks`),
    /// drawn as numbered markers.
    #[arg(long, value_name = "FILE")]
    pub landmarks: Option<PathBuf>,
    /// Ids in the --landmarks file are 1-based.
    #[arg(long)]
    pub one_based: bool,
    #[command(flatten)]
    pub gt: GroundTruthArgs,
    /// Geodesic distances of the errors: heat or dijkstra.
    #[arg(long, default_value = "heat", value_parser = ["heat", "dijkstra"])]
    pub geodesics: String,
    /// Error drawn yellow, and above (x100); 0 = the largest error.
    #[arg(long, value_name = "X", default_value_t = 10.0)]
    pub color_max: f64,
    /// The HTML file to write.
    #[arg(short = 'o', long = "output", value_name = "OUT.html")]
    pub output: PathBuf,
    /// Print a JSON summary on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Write the viewer page of `pair` to `output` (atomically), captioned
/// with the file names of `src_path` and `tgt_path`.
pub(crate) fn write_page(
    output: &Path,
    src_path: &Path,
    tgt_path: &Path,
    pair: ViewerPair<'_>,
) -> Result<(), CliError> {
    let name = |p: &Path| {
        p.file_name().map_or_else(
            || p.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    };
    let (src_name, tgt_name) = (name(src_path), name(tgt_path));
    let title = format!("{src_name} \u{2192} {tgt_name}");
    let pair = ViewerPair {
        src_name: &src_name,
        tgt_name: &tgt_name,
        title: &title,
        ..pair
    };
    fm_viz::write_viewer(output, &pair).map_err(viz_error)
}

/// Per source vertex (original ids), the geodesic error of `p2p_12`
/// against `gt` (x100; NaN where `gt` has no pair), and the mean error.
fn vertex_errors(
    (src, src_path): (&TriMesh, &Path),
    (tgt, tgt_path): (&TriMesh, &Path),
    p2p_12: &[usize],
    gt: &GroundTruth,
    geodesics: GeodesicMethod,
) -> Result<(Vec<f64>, f64), CliError> {
    let input = |e: fm_eval::EvalError| CliError::Input(e.to_string());
    let shape_options = ShapeOptions::default();
    let s = Shape::new(src.clone(), &shape_options).map_err(|e| in_file(e, src_path))?;
    let t = Shape::new(tgt.clone(), &shape_options).map_err(|e| in_file(e, tgt_path))?;
    let opts = MetricOptions {
        geodesics,
        curve_steps: 0,
        keep_errors: true,
        ..MetricOptions::default()
    };
    let metrics = report::evaluate(&s, &t, p2p_12, None, gt, &opts).map_err(input)?;
    let errors = metrics.errors.unwrap_or_default();
    let per_vertex =
        fm_viz::plot::vertex_errors(src.n_vertices(), gt.as_pairs(), &errors).map_err(viz_error)?;
    Ok((per_vertex, metrics.accuracy))
}

/// Read the meshes, maps, landmarks and ground truth, and write the page.
/// Every input is read and checked before anything is written.
pub fn run(args: &ViewArgs) -> Result<(), CliError> {
    let start = std::time::Instant::now();
    let src = fm_mesh::io::read_mesh(&args.src)?;
    let tgt = fm_mesh::io::read_mesh(&args.tgt)?;
    let (n_src, n_tgt) = (src.n_vertices(), tgt.n_vertices());
    let read = |path: &Option<PathBuf>, n_from, n_to, roles| {
        path.as_ref()
            .map(|p| ids::read_map(p, IdBase::Zero, n_from, n_to, roles).map(|m| m.into_vec()))
            .transpose()
    };
    let p2p_12 = read(&args.map, n_src, n_tgt, ("source", "target"))?;
    let p2p_21 = read(&args.map_back, n_tgt, n_src, ("target", "source"))?;
    let landmarks = match &args.landmarks {
        Some(path) => {
            let base = IdBase::from_one_based(args.one_based);
            ids::read_pairs(path, base, n_src, n_tgt)?
        }
        None => Vec::new(),
    };
    if !(args.color_max >= 0.0 && args.color_max.is_finite()) {
        return Err(CliError::Input(format!(
            "--color-max {}: give 0 (the largest error) or a positive number",
            args.color_max
        )));
    }
    let errors = match args.gt.load(n_src, n_tgt)? {
        Some(gt) => {
            let map = p2p_12.as_deref().ok_or_else(|| {
                CliError::Input(
                    "ground truth scores the source-to-target map: give --map as well".into(),
                )
            })?;
            let geodesics: GeodesicMethod = args.geodesics.parse().map_err(CliError::Input)?;
            Some(vertex_errors(
                (&src, &args.src),
                (&tgt, &args.tgt),
                map,
                &gt,
                geodesics,
            )?)
        }
        None => None,
    };
    let pair = ViewerPair {
        p2p_12: p2p_12.as_deref(),
        p2p_21: p2p_21.as_deref(),
        vertex_errors: errors.as_ref().map(|(e, _)| e.as_slice()),
        error_max: args.color_max,
        landmarks: &landmarks,
        coloring: if errors.is_some() {
            Coloring::Error
        } else {
            Coloring::Position
        },
        ..ViewerPair::new(&src, &tgt)
    };
    write_page(&args.output, &args.src, &args.tgt, pair)?;
    let bytes = std::fs::metadata(&args.output).map_or(0, |m| m.len());
    crate::output::detail(&format!(
        "fm view: wrote {bytes} bytes in {:.3} s",
        start.elapsed().as_secs_f64()
    ));
    if args.json {
        let maps: Vec<&str> = [(&args.map, "src_to_tgt"), (&args.map_back, "tgt_to_src")]
            .iter()
            .filter_map(|(path, name)| path.as_ref().map(|_| *name))
            .collect();
        return print_json(&serde_json::json!({
            "output": args.output.display().to_string(),
            "bytes": bytes,
            "src_vertices": n_src,
            "tgt_vertices": n_tgt,
            "maps": maps,
            "landmarks": landmarks.len(),
            "accuracy": errors.as_ref().map(|(_, mean)| *mean),
        }));
    }
    let mut text = format!(
        "wrote {} ({bytes} bytes): open it in a browser (source left, target right)\n",
        args.output.display()
    );
    if let Some((_, mean)) = &errors {
        text.push_str(&format!(
            "  mean geodesic error {mean:.4} (x100): colour \"error\" shows it per vertex\n"
        ));
    }
    emit(&text)
}
