//! `cargo xtask eval` and `cargo xtask merge`.
//!
//! Each pair x method result is cached as a small JSON file under
//! `OUT/cache/<settings>/<pair>/<method>.json` as soon as it is computed, so
//! an interrupted run resumes where it stopped and shards of a job array can
//! be merged. Shapes (Laplacian + eigenbasis) are computed once per mesh
//! and shared by every pair and method; pairs run in parallel (rayon).

use fm_eval::datasets::{self, Dataset, PairSpec};
use fm_eval::landmarks::farthest_point_landmarks;
use fm_eval::report::{evaluate_many_processed, MetricOptions};
use fm_eval::tables::{self, ResultRow};
use fm_eval::{GeodesicMethod, GroundTruth};
use fm_match::{InitMethod, MatchOptions, Matcher, NoProgress, Shape, ShapeOptions, SolverConfig};
use fm_mesh::{LaplacianKind, VertexMap};
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Number of farthest-point landmarks of the `landmarks` initialization.
const N_LANDMARKS: usize = 5;

/// The repository root: the parent of xtask/ (no `..` in printed paths).
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask/ is inside the repository")
        .to_path_buf()
}

/// The dataset `cargo xtask eval` runs without --root (its description;
/// made by fixtures/make_fixtures.py).
const BUNDLED: &str = "creatures";
const BUNDLED_DESCRIPTION: &str = "fixtures/creatures/dataset.toml";

/// Arguments of `cargo xtask eval`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Without --root, runs on the bundled dataset fixtures/creatures (the demo creature in 4 poses,
1564 vertices, 3 pairs). Every other dataset needs --root: the folder holding it.

Examples:
  cargo xtask eval
  cargo xtask eval --dataset faust_r --root ../shared/data/faust_r --methods init,zoomout,rhm
  cargo xtask eval --dataset tosca --root ../shared/data/tosca_noniso_r --shard 0/2 --out runs/tosca
  cargo xtask merge --out runs/tosca runs/tosca-0 runs/tosca-1")]
pub struct EvalArgs {
    /// faust, faust_r, tosca, dt4d, described (--root is then the TOML
    /// description), or creatures (the bundled dataset, the default).
    #[arg(long, default_value = BUNDLED)]
    pub dataset: String,
    /// The dataset's folder (or description file for `described`).
    #[arg(long)]
    pub root: Option<PathBuf>,
    /// Replace the default pairs by a file of lines "A B" (map A to B).
    #[arg(long)]
    pub pairs: Option<PathBuf>,
    /// Methods, comma-separated: init (the initial map itself) and solver
    /// presets (the list comes from the energy registry and the oriented
    /// presets).
    #[arg(
        help = format!(
            "Methods, comma-separated: init (the initial map itself) and solver presets ({})",
            fm_match::config::preset_help()
        ),
        long,
        value_delimiter = ',',
        default_value = "init,zoomout,bijective_zoomout,dirichlet,rhm,rhm_oriented,dirichlet_oriented"
    )]
    pub methods: Vec<String>,
    /// Initialization: landmarks (5 farthest-point GT landmarks), wks,
    /// landmark_free (no input: extremity hypotheses scored without ground
    /// truth), or gt-blur:K (the ground truth through a K x K functional
    /// map).
    #[arg(long, default_value = "landmarks")]
    pub init: String,
    /// Run only the pairs i with i mod N == I (0-based), e.g. 3/8.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Only the first N pairs (after sharding).
    #[arg(long)]
    pub limit: Option<usize>,
    /// Output folder (default target/eval/DATASET).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Laplacian of the shapes: intrinsic (as the reference runs) or cotan.
    #[arg(long, default_value = "intrinsic")]
    pub laplacian: LaplacianKind,
    /// Basis size K (lowered to the vertex count on small meshes).
    #[arg(long, default_value_t = 200)]
    pub n_eigen: usize,
    /// Geodesics of accuracy and bijectivity: heat or dijkstra.
    #[arg(long, default_value = "heat")]
    pub geodesics: String,
    /// Also compute accuracy with Dijkstra distances.
    #[arg(long)]
    pub also_dijkstra: bool,
}

/// Arguments of `cargo xtask merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Where to write the merged tables.
    #[arg(long)]
    pub out: PathBuf,
    /// The output folders of the runs to merge.
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
}

/// The K of `--init gt-blur:K`; `None` for `landmarks`, `wks` and
/// `landmark_free`. Errors
/// for any other value.
fn gt_blur_k(init: &str) -> Result<Option<usize>, String> {
    match init {
        "landmarks" | "wks" | "landmark_free" => Ok(None),
        _ => match init.strip_prefix("gt-blur:") {
            Some(k) => match k.parse() {
                Ok(k) if k > 0 => Ok(Some(k)),
                _ => Err(format!(
                    "--init {init}: K must be a positive integer, e.g. gt-blur:10"
                )),
            },
            None => Err(format!(
                "unknown --init '{init}' (expected landmarks, wks, landmark_free or gt-blur:K)"
            )),
        },
    }
}

/// The library's initialization for `--init` on one pair: `gt` in original
/// ids, `gt_pairs` the same pairs in processed ids.
fn init_method(
    init: &str,
    (s1, s2): (&Shape, &Shape),
    gt: &GroundTruth,
    gt_pairs: &[(usize, usize)],
) -> Result<InitMethod, String> {
    if let Some(k) = gt_blur_k(init)? {
        let dense = |gt: &GroundTruth, from: &Shape, n_to: usize| {
            let to = gt.dense_map_12(from.original().vertices());
            to.map_err(|e| e.to_string())
                .and_then(|to| VertexMap::new(to, n_to).map_err(|e| e.to_string()))
        };
        return Ok(InitMethod::GroundTruthBlur {
            src_to_tgt: Some(dense(gt, s1, s2.n_original())?),
            tgt_to_src: Some(dense(&gt.reversed(), s2, s1.n_original())?),
            k,
        });
    }
    match init {
        "wks" => return Ok(InitMethod::wks()),
        "landmark_free" => return Ok(InitMethod::landmark_free()),
        _ => {}
    }
    let picks =
        farthest_point_landmarks(s1.mesh(), gt_pairs, N_LANDMARKS).map_err(|e| e.to_string())?;
    Ok(InitMethod::landmarks(
        picks.iter().map(|&k| gt.as_pairs()[k]).collect(),
    ))
}

/// A mesh ready for matching and for evaluation.
struct Prepared {
    shape: Arc<Shape>,
    /// Seconds of its Laplacian and basis.
    seconds: f64,
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("--shard {s}: expected I/N, e.g. 0/4"))?;
    let parse = |x: &str| {
        x.trim()
            .parse::<usize>()
            .map_err(|_| format!("--shard {s}: expected I/N with integers"))
    };
    Ok((parse(i)?, parse(n)?))
}

fn load_dataset(args: &EvalArgs) -> Result<Dataset, String> {
    let (name, root) = match (&args.root, args.dataset == BUNDLED) {
        (None, true) => ("described", repo_root().join(BUNDLED_DESCRIPTION)),
        (Some(root), false) => (args.dataset.as_str(), root.clone()),
        (Some(root), true) => {
            return Err(format!(
                "--dataset {BUNDLED} is bundled ({BUNDLED_DESCRIPTION}) and takes no --root \
                 (got {}); for a dataset of your own use --dataset described --root FILE.toml",
                root.display()
            ))
        }
        (None, false) => {
            return Err(format!(
                "--dataset {} needs --root DIR, the folder that holds it (e.g. --root \
                 ../shared/data/faust_r for faust_r); nothing of it is bundled. Without \
                 --dataset, cargo xtask eval runs the bundled dataset {BUNDLED} \
                 ({BUNDLED_DESCRIPTION}: the demo creature in 4 poses)",
                args.dataset
            ))
        }
    };
    let mut dataset =
        datasets::load(name, &root, args.pairs.as_deref()).map_err(|e| e.to_string())?;
    if let Some(shard) = &args.shard {
        let (i, n) = parse_shard(shard)?;
        dataset = dataset.shard(i, n).map_err(|e| e.to_string())?;
    }
    if let Some(limit) = args.limit {
        dataset.pairs.truncate(limit);
    }
    Ok(dataset)
}

/// `OUT/cache/<settings>`: results computed with different settings never
/// mix.
fn cache_dir(out: &Path, args: &EvalArgs) -> PathBuf {
    let settings = format!(
        "{}_{}_k{}_{}",
        args.init.replace(':', "-"),
        args.laplacian.name(),
        args.n_eigen,
        args.geodesics
    );
    out.join("cache").join(settings)
}

fn row_path(cache: &Path, pair: &PairSpec, method: &str) -> PathBuf {
    cache.join(pair.id()).join(format!("{method}.json"))
}

fn confidence_path(cache: &Path, pair: &PairSpec, method: &str) -> PathBuf {
    cache
        .join(pair.id())
        .join(format!("{method}.confidence.json"))
}

fn read_row(path: &Path) -> Option<ResultRow> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

/// Write `text` atomically (its folder created if needed), so a killed run
/// never leaves a truncated result behind.
fn write_atomic(path: &Path, text: &str) -> Result<(), String> {
    let dir = path.parent().expect("output files are in a folder");
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    fm_mesh::io::ids::write_text(path, text).map_err(|e| e.to_string())
}

fn validate_methods(methods: &[String]) -> Result<(), String> {
    for m in methods {
        if m != "init" && !fm_match::preset_names().contains(&m.as_str()) {
            return Err(format!(
                "unknown method '{m}' (expected init or one of: {})",
                fm_match::preset_names().join(", ")
            ));
        }
    }
    if methods.is_empty() {
        return Err("--methods is empty".into());
    }
    Ok(())
}

/// Run `cargo xtask eval`.
pub fn run(args: &EvalArgs) -> Result<(), String> {
    validate_methods(&args.methods)?;
    gt_blur_k(&args.init)?;
    let geodesics: GeodesicMethod = args.geodesics.parse()?;
    let dataset = load_dataset(args)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| repo_root().join("target/eval").join(&dataset.name));
    let cache = cache_dir(&out, args);
    let start = Instant::now();
    eprintln!(
        "xtask eval: dataset {} ({} pairs), methods {}, init {}, out {}",
        dataset.name,
        dataset.pairs.len(),
        args.methods.join(","),
        args.init,
        out.display()
    );

    let pending: Vec<&PairSpec> = dataset
        .pairs
        .iter()
        .filter(|p| {
            args.methods
                .iter()
                .any(|m| read_row(&row_path(&cache, p, m)).is_none())
        })
        .collect();
    if pending.len() < dataset.pairs.len() {
        eprintln!(
            "xtask eval: {} of {} pairs already done (cached in {})",
            dataset.pairs.len() - pending.len(),
            dataset.pairs.len(),
            cache.display()
        );
    }
    let names: BTreeSet<&str> = pending
        .iter()
        .flat_map(|p| [p.src.as_str(), p.tgt.as_str()])
        .collect();
    let names: Vec<&str> = names.into_iter().collect();
    let prepared: Vec<Result<(String, Arc<Prepared>), String>> = names
        .par_iter()
        .map(|name| prepare(&dataset, name, args).map(|p| (name.to_string(), Arc::new(p))))
        .collect();
    let mut shapes = BTreeMap::new();
    for p in prepared {
        let (name, shape) = p?;
        shapes.insert(name, shape);
    }

    let metric_opts = MetricOptions {
        geodesics,
        also_dijkstra: args.also_dijkstra,
        ..MetricOptions::default()
    };
    let done = std::sync::atomic::AtomicUsize::new(0);
    let failures: Vec<String> = pending
        .par_iter()
        .filter_map(|pair| {
            let result = run_pair(&dataset, pair, &shapes, args, &metric_opts, &cache);
            let k = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
            match result {
                Ok(line) => {
                    eprintln!(
                        "[{k}/{}] {} -> {}: {line}",
                        pending.len(),
                        pair.src,
                        pair.tgt
                    );
                    None
                }
                Err(e) => {
                    let msg = format!("{} -> {}: {e}", pair.src, pair.tgt);
                    eprintln!("[{k}/{}] FAILED {msg}", pending.len());
                    Some(msg)
                }
            }
        })
        .collect();

    let rows = collect_rows(&dataset, &args.methods, &cache);
    write_outputs(&rows, &out, &format!("{} ({})", dataset.name, args.init))?;
    eprintln!(
        "xtask eval: {} rows, {:.1} s; wrote {}/results.csv, summary.md, summary.json, curves.svg, curves.png",
        rows.len(),
        start.elapsed().as_secs_f64(),
        out.display()
    );
    if failures.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} pair(s) failed (the others are in the tables):\n  {}",
            failures.len(),
            failures.join("\n  ")
        ))
    }
}

fn prepare(dataset: &Dataset, name: &str, args: &EvalArgs) -> Result<Prepared, String> {
    let entry = dataset.shape(name).map_err(|e| e.to_string())?;
    let in_file = |e: &dyn std::fmt::Display| format!("{}: {e}", entry.mesh.display());
    let mesh = fm_mesh::io::read_mesh(&entry.mesh).map_err(|e| e.to_string())?;
    let opts = ShapeOptions {
        laplacian: args.laplacian,
        ..ShapeOptions::default()
    };
    let shape = Shape::new(mesh, &opts).map_err(|e| in_file(&e))?;
    let t0 = Instant::now();
    // K lowered on small meshes, as every match does.
    shape
        .basis(args.n_eigen.min(shape.n_vertices()))
        .map_err(|e| in_file(&e))?;
    Ok(Prepared {
        shape: Arc::new(shape),
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Initialize, run every pending method, evaluate, cache. Returns a short
/// progress line.
fn run_pair(
    dataset: &Dataset,
    pair: &PairSpec,
    shapes: &BTreeMap<String, Arc<Prepared>>,
    args: &EvalArgs,
    metric_opts: &MetricOptions,
    cache: &Path,
) -> Result<String, String> {
    let (a, b) = (&shapes[&pair.src], &shapes[&pair.tgt]);
    let (s1, s2) = (&a.shape, &b.shape);
    let gt = pair
        .gt
        .load(s1.n_original(), s2.n_original())
        .map_err(|e| e.to_string())?;
    let gt_pairs = s1
        .pairs_to_processed(gt.as_pairs(), s2, "ground truth")
        .map_err(|e| e.to_string())?;

    let init = init_method(&args.init, (s1, s2), &gt, &gt_pairs)?;
    let options = MatchOptions {
        laplacian: args.laplacian,
        n_eigen: args.n_eigen,
        ..MatchOptions::default()
    };
    let start = Matcher::start(s1, s2, &init, &options, &mut NoProgress)
        .map_err(|e| format!("initialization: {e}"))?;
    // What the pipeline lowered or repaired, said as `fm match` says it.
    let say = |warning: &String| eprintln!("xtask eval: {} -> {}: {warning}", pair.src, pair.tgt);
    start.warnings.iter().for_each(say);

    let mut computed: Vec<(String, Vec<usize>, Vec<usize>, f64)> = Vec::new();
    for method in &args.methods {
        if read_row(&row_path(cache, pair, method)).is_some() {
            continue;
        }
        if method == "init" {
            computed.push((
                method.clone(),
                start.maps.p2p_12.clone(),
                start.maps.p2p_21.clone(),
                start.timings.init,
            ));
            continue;
        }
        let config = SolverConfig::preset(method).map_err(|e| e.to_string())?;
        let outcome = Matcher::refine(&start, &config, &mut NoProgress)
            .map_err(|e| format!("{method}: {e}"))?;
        outcome
            .warnings
            .iter()
            .filter(|w| !start.warnings.contains(w))
            .for_each(say);
        // The ground-truth-free signals beside the row (docs/results.md's
        // confidence table reads them).
        let signals =
            serde_json::to_string_pretty(&outcome.confidence).map_err(|e| e.to_string())?;
        write_atomic(&confidence_path(cache, pair, method), &signals)?;
        let result = outcome.result;
        computed.push((method.clone(), result.p2p_12, result.p2p_21, result.seconds));
    }
    let maps: Vec<(&[usize], Option<&[usize]>)> = computed
        .iter()
        .map(|(_, m12, m21, _)| (m12.as_slice(), Some(m21.as_slice())))
        .collect();
    let metrics = evaluate_many_processed(s1, s2, &maps, &gt_pairs, metric_opts)
        .map_err(|e| e.to_string())?;
    let mut line = Vec::new();
    for ((method, _, _, seconds), mut m) in computed.iter().zip(metrics) {
        m.seconds = Some(*seconds);
        let row = ResultRow::new(
            &dataset.name,
            &pair.src,
            &pair.tgt,
            pair.group.as_deref(),
            method,
            &args.init,
            &m,
            a.seconds + b.seconds,
        );
        let text = serde_json::to_string_pretty(&row).expect("rows serialize");
        write_atomic(&row_path(cache, pair, method), &text)?;
        line.push(format!("{method} acc {:.2} ({seconds:.1} s)", m.accuracy));
    }
    Ok(line.join(", "))
}

/// The cached rows of `dataset`'s pairs x `methods`, in that order.
fn collect_rows(dataset: &Dataset, methods: &[String], cache: &Path) -> Vec<ResultRow> {
    dataset
        .pairs
        .iter()
        .flat_map(|p| {
            methods
                .iter()
                .filter_map(move |m| read_row(&row_path(cache, p, m)))
        })
        .collect()
}

fn write_outputs(rows: &[ResultRow], out: &Path, title: &str) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    tables::write_csv(rows, &out.join("results.csv")).map_err(|e| e.to_string())?;
    let write = |name: &str, text: String| write_atomic(&out.join(name), &text);
    write("summary.md", tables::summary_markdown(rows, title))?;
    write(
        "summary.json",
        serde_json::to_string_pretty(&tables::summary_json(rows)).expect("serializable"),
    )?;
    let curves: Vec<(String, fm_eval::metrics::CumulativeCurve)> = tables::methods(rows)
        .into_iter()
        .filter_map(|m| tables::pooled_curve(rows, &m).map(|c| (m, c)))
        .collect();
    if !curves.is_empty() {
        crate::plots::write_curves(&curves, &out.join("curves"), title)?;
    }
    Ok(())
}

/// Every cached row under `dir/cache`.
fn rows_under(dir: &Path, rows: &mut Vec<ResultRow>) -> Result<(), String> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) => return Err(format!("{}: {e}", dir.display())),
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for path in paths {
        if path.is_dir() {
            rows_under(&path, rows)?;
        } else if path.extension().is_some_and(|e| e == "json") {
            match read_row(&path) {
                Some(row) => rows.push(row),
                None => eprintln!("xtask merge: skipping unreadable {}", path.display()),
            }
        }
    }
    Ok(())
}

/// Run `cargo xtask merge`.
pub fn merge(args: &MergeArgs) -> Result<(), String> {
    let mut rows = Vec::new();
    for run in &args.runs {
        let cache = run.join("cache");
        if !cache.is_dir() {
            return Err(format!(
                "{}: no cache folder (is it the --out of a `cargo xtask eval` run?)",
                cache.display()
            ));
        }
        rows_under(&cache, &mut rows)?;
    }
    // The same pair x method x init from two runs: keep the first.
    let mut seen = BTreeSet::new();
    rows.retain(|r| {
        seen.insert((
            r.dataset.clone(),
            r.src.clone(),
            r.tgt.clone(),
            r.method.clone(),
            r.init.clone(),
        ))
    });
    let method_order = tables::methods(&rows);
    let rank = |m: &str| {
        method_order
            .iter()
            .position(|x| x == m)
            .unwrap_or(usize::MAX)
    };
    rows.sort_by(|a, b| (&a.src, &a.tgt, rank(&a.method)).cmp(&(&b.src, &b.tgt, rank(&b.method))));
    let merged = args.out.join("cache").join("merged");
    for r in &rows {
        let path = merged
            .join(format!("{}__{}", r.src, r.tgt).replace(['/', '\\', ' '], "-"))
            .join(format!("{}__{}.json", r.method, r.init.replace(':', "-")));
        write_atomic(
            &path,
            &serde_json::to_string_pretty(r).expect("rows serialize"),
        )?;
    }
    let title = rows
        .first()
        .map(|r| format!("{} (merged)", r.dataset))
        .unwrap_or_else(|| "merged".into());
    write_outputs(&rows, &args.out, &title)?;
    eprintln!(
        "xtask merge: {} rows from {} runs into {}",
        rows.len(),
        args.runs.len(),
        args.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn init_and_shard_arguments_parse() {
        assert_eq!(gt_blur_k("gt-blur:10").unwrap(), Some(10));
        assert_eq!(gt_blur_k("landmarks").unwrap(), None);
        assert_eq!(gt_blur_k("wks").unwrap(), None);
        assert_eq!(gt_blur_k("landmark_free").unwrap(), None);
        assert!(gt_blur_k("gt-blur:x").is_err());
        assert!(gt_blur_k("gt-blur:0").is_err());
        assert!(gt_blur_k("random").is_err());
        assert_eq!(parse_shard("3/8").unwrap(), (3, 8));
        assert!(parse_shard("3").is_err());
        assert!(validate_methods(&["init".into(), "rhm".into()]).is_ok());
        assert!(validate_methods(&["rhmm".into()]).is_err());
    }
}
