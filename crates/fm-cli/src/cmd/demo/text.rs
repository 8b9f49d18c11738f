//! What `fm demo` tells: the stage messages on stderr and the final text
//! report on stdout, and the segmentation it transfers.

use super::{DemoArgs, ERROR_COLOR_MAX};
use fm_eval::report;
use fm_match::{Progress, Stage};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

// The report reads every stage's result once; bundling them into a struct
// would only rename the arguments.
#[allow(clippy::too_many_arguments)]
pub(super) fn text_report(
    args: &DemoArgs,
    n_vertices: usize,
    init: &report::Metrics,
    last: &report::Metrics,
    label_agreement: f64,
    seconds: f64,
    files: &[(&str, PathBuf)],
    summary: &Path,
    (a, b, m12, m21): (&Path, &Path, &Path, &Path),
) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "fm demo: matched creature_a -> creature_b (a creature and the same surface re-posed, {} \
         vertices each) from 5 landmarks with the {} preset in {seconds:.1} s\n",
        n_vertices, args.preset
    );
    let _ = writeln!(
        t,
        "                   accuracy  bijectivity  coverage  smoothness_ratio  conformal"
    );
    for (name, m) in [("initial map", init), (args.preset.as_str(), last)] {
        let _ = writeln!(
            t,
            "  {name:<16} {:>8.2}  {:>11.2}  {:>7.1}%  {:>16.3}  {:>9.3}",
            m.accuracy,
            m.bijectivity.unwrap_or(f64::NAN),
            m.coverage,
            m.smoothness_ratio,
            m.conformal
        );
    }
    let _ = writeln!(
        t,
        "\nWhat the numbers mean (shapes scaled to unit area; distances x100):\n\
         \x20 accuracy          mean geodesic distance on the target between where the map sends\n\
         \x20                   each source vertex and where the ground truth says (0 = perfect;\n\
         \x20                   1.0 = 1% of the shape's size sqrt(area))\n\
         \x20 bijectivity       mean distance on the source from x to tgt_to_src(src_to_tgt(x))\n\
         \x20 coverage          % of the target's area that some source vertex is mapped to\n\
         \x20 smoothness_ratio  Dirichlet energy of the map / that of the identity (1 = as smooth)\n\
         \x20 conformal         mean ratio of the largest to smallest stretch of the faces (1 = no\n\
         \x20                   shearing)\n\n\
         The target is the source re-posed almost without stretching, so a good map has an\n\
         accuracy well below 1, bijectivity near 0, coverage near 100% and smoothness_ratio and\n\
         conformal near 1; the initial map, fitted from 5 landmarks only, is coarse.\n"
    );
    let _ = writeln!(
        t,
        "Segmentation transfer: labels_a.txt (each source vertex labelled by its nearest landmark)\n\
         pulled back along tgt_to_src gives labels_b.txt; {label_agreement:.1}% of the target's vertices\n\
         get the part the ground truth gives them.\n"
    );
    let _ = writeln!(t, "Files:");
    for (name, path) in files {
        let _ = writeln!(t, "  {name:<14} {}", path.display());
    }
    let _ = writeln!(t, "  {:<14} {}", "summary", summary.display());
    let _ = writeln!(
        t,
        "\npair.png: the source (left) coloured by position, the target (right) by the same colours\n\
         carried along the map; matching colours = matching points. errors.png: the source\n\
         coloured by its error (dark purple 0, yellow >= {ERROR_COLOR_MAX}).\n\nTry next:\n  \
         fm render {} {} --map {} --map-back {} -o pair_sides.png --views left,right --size 1200x1200\n  \
         fm eval {} {} --map {} --map-back {} --gt-map {}\n  \
         fm transfer {} {} --map {} --map-back {} --field {} --colors seg --color-by field",
        a.display(),
        b.display(),
        m12.display(),
        m21.display(),
        a.display(),
        b.display(),
        m12.display(),
        m21.display(),
        a.with_file_name("gt_a_to_b.txt").display(),
        a.display(),
        b.display(),
        m12.display(),
        m21.display(),
        a.with_file_name("labels_a.txt").display()
    );
    t
}

/// For each vertex of `mesh`, the index of the nearest landmark's source
/// vertex (Euclidean): a segmentation into as many parts as landmarks.
pub(super) fn nearest_landmark_labels(
    mesh: &fm_mesh::TriMesh,
    landmarks: &[(usize, usize)],
) -> Vec<i64> {
    let v = mesh.vertices();
    let seeds: Vec<[f64; 3]> = landmarks.iter().map(|&(a, _)| v[a]).collect();
    v.iter()
        .map(|p| {
            let d2 = |q: &[f64; 3]| (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>();
            (0..seeds.len())
                .min_by(|&i, &j| d2(&seeds[i]).total_cmp(&d2(&seeds[j])))
                .map_or(0, |i| i as i64)
        })
        .collect()
}

/// The demo's stage messages for the match's stages.
pub(super) struct DemoProgress<'a> {
    pub start: Instant,
    pub landmarks: usize,
    pub preset: &'a str,
}

impl Progress for DemoProgress<'_> {
    fn stage_started(&mut self, stage: Stage, _steps: Option<usize>) {
        match stage {
            Stage::Shapes => progress(&self.start, "computing the Laplacians and spectral bases"),
            Stage::Init => progress(
                &self.start,
                &format!(
                    "initial map from {} landmarks, then the {} preset",
                    self.landmarks, self.preset
                ),
            ),
            Stage::Read | Stage::Solve | Stage::Lift => {}
        }
    }
}

/// A stage message on stderr (stdout stays clean for --json).
pub(super) fn progress(start: &Instant, stage: &str) {
    crate::output::note(&format!(
        "fm demo: [{:5.1} s] {stage}...",
        start.elapsed().as_secs_f64()
    ));
}
