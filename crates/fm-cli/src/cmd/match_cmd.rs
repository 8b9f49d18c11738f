//! `fm match SRC TGT`: dense correspondences between two meshes with one of
//! the solver presets, from landmarks, WKS descriptors or a given map.
//!
//! Every input is validated before anything is computed, and results are
//! written only at the end (each file atomically), so a failed run leaves
//! no output. Maps are written in the ids of the user's files whatever the
//! preprocessing dropped.

use crate::error::CliError;
use crate::output::{self, print_json};
use fm_match::config::SolverConfig;
use fm_match::init::{self, DeriveMissing, InitialMaps, LandmarkInitOptions, WksInitOptions};
use fm_match::{solve, IterationRecord, MatchError, MatchResult, Shape, ShapeOptions};
use fm_mesh::{LaplacianKind, TriMesh};
use ndarray::Array2;
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How the initial maps are obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum InitKind {
    /// A 5 x 5 functional map fitted from landmark-localized WKS (needs --landmarks).
    Landmarks,
    /// A 35 x 35 functional map fitted from whole-shape WKS (no input needed; weak on non-isometric pairs).
    Wks,
    /// A given pointwise map (needs --init-map and/or --init-map-back).
    Map,
}

impl InitKind {
    fn name(self) -> &'static str {
        match self {
            InitKind::Landmarks => "landmarks",
            InitKind::Wks => "wks",
            InitKind::Map => "map",
        }
    }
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
--init-map or --init-map-back is given, --init wks otherwise. A missing map direction is
derived from the given one by the nearest image in 3-D.

Examples:
  fm match ../shared/data/faust_r/tr_reg_041.off ../shared/data/faust_r/tr_reg_051.off \\
      --landmarks lmk.txt -o out/
  fm match fixtures/pair/creature_a.off fixtures/pair/creature_b.off \\
      --landmarks fixtures/pair/landmarks.txt --preset rhm -o out/ --json
  fm match a.off b.off --init map --init-map start_src_to_tgt.txt --preset zoomout -o out/
  fm match a.off b.off --landmarks lmk.txt --config my.toml -k 120 -o out/

A config file overrides keys of a preset, e.g.:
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
    /// Solver preset: zoomout, bijective_zoomout, dirichlet, rhm, arap, nicp, shells
    /// [default: dirichlet, or the config file's `preset`].
    #[arg(long)]
    pub preset: Option<String>,
    /// Initialization (see below for the default).
    #[arg(long, value_enum)]
    pub init: Option<InitKind>,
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
    /// Laplacian discretization: cotan or intrinsic.
    #[arg(long, default_value = "intrinsic")]
    pub laplacian: LaplacianKind,
    /// Size K of each shape's spectral basis (every k of the preset's schedule must fit).
    #[arg(short = 'k', long = "n-eigen", default_value_t = 200)]
    pub n_eigen: usize,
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
    /// Ground truth: with it the metrics of fm eval go into summary.json.
    #[command(flatten)]
    pub gt: crate::cmd::eval::GroundTruthArgs,
}

fn input(message: impl Into<String>) -> CliError {
    CliError::Input(message.into())
}

fn match_error(e: MatchError) -> CliError {
    match e {
        MatchError::Mesh(m) => CliError::Mesh(m),
        MatchError::Spectral(s) => CliError::Spectral(s),
        other => CliError::Input(other.to_string()),
    }
}

/// The configuration from --preset and --config.
fn resolve_config(args: &MatchArgs) -> Result<SolverConfig, CliError> {
    let config = match &args.config {
        None => SolverConfig::preset(args.preset.as_deref().unwrap_or("dirichlet")),
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| input(format!("{}: {e}", path.display())))?;
            let file_preset = SolverConfig::toml_preset(&text)
                .map_err(|e| input(format!("{}: {e}", path.display())))?;
            if let (Some(cli), Some(file)) = (&args.preset, &file_preset) {
                if cli != file {
                    return Err(input(format!(
                        "--preset {cli} conflicts with preset = \"{file}\" in {}; give one of them",
                        path.display()
                    )));
                }
            }
            let base = args
                .preset
                .clone()
                .or(file_preset)
                .unwrap_or_else(|| "dirichlet".into());
            SolverConfig::preset(&base)
                .and_then(|c| c.with_toml(&text))
                .map_err(|e| match e {
                    MatchError::Config(m) => MatchError::Config(format!("{}: {m}", path.display())),
                    MatchError::UnknownConfigKey { key, valid } => MatchError::Config(format!(
                        "{}: unknown configuration key '{key}' (valid keys here: {valid})",
                        path.display()
                    )),
                    other => other,
                })
        }
    };
    let config = config.map_err(match_error)?;
    config.validate().map_err(match_error)?;
    Ok(config)
}

/// The id columns of a text file: `(line number, fields)` of every
/// non-blank, non-comment line, ids made 0-based.
fn read_id_lines(
    path: &Path,
    one_based: bool,
    fields: usize,
    what: &str,
) -> Result<Vec<(usize, Vec<usize>)>, CliError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| input(format!("{}: {e}", path.display())))?;
    let mut rows = Vec::new();
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let parts: Vec<&str> = content.split_whitespace().collect();
        if parts.len() != fields {
            return Err(input(format!(
                "{}:{line}: expected {what}, found '{content}'",
                path.display()
            )));
        }
        let mut ids = Vec::with_capacity(fields);
        for p in parts {
            let id: usize = p.parse().map_err(|_| {
                input(format!(
                    "{}:{line}: '{p}' is not a vertex id (a nonnegative integer)",
                    path.display()
                ))
            })?;
            if one_based {
                if id == 0 {
                    return Err(input(format!(
                        "{}:{line}: vertex id 0 in a 1-based file (--one-based); ids start at 1",
                        path.display()
                    )));
                }
                ids.push(id - 1);
            } else {
                ids.push(id);
            }
        }
        rows.push((line, ids));
    }
    Ok(rows)
}

fn out_of_range(
    path: &Path,
    line: usize,
    role: &str,
    id: usize,
    n: usize,
    one_based: bool,
) -> CliError {
    let shown = if one_based { id + 1 } else { id };
    let base = if one_based { "1-based" } else { "0-based" };
    input(format!(
        "{}:{line}: {role} vertex {shown} is out of range (the {role} mesh has {n} vertices; ids are {base})",
        path.display()
    ))
}

/// Landmark pairs in original ids, checked against the vertex counts.
fn read_landmarks(
    path: &Path,
    one_based: bool,
    n_src: usize,
    n_tgt: usize,
) -> Result<Vec<(usize, usize)>, CliError> {
    let rows = read_id_lines(path, one_based, 2, "two vertex ids 'i j' (source, target)")?;
    let mut pairs = Vec::with_capacity(rows.len());
    for (line, ids) in rows {
        if ids[0] >= n_src {
            return Err(out_of_range(path, line, "source", ids[0], n_src, one_based));
        }
        if ids[1] >= n_tgt {
            return Err(out_of_range(path, line, "target", ids[1], n_tgt, one_based));
        }
        pairs.push((ids[0], ids[1]));
    }
    let mut distinct = pairs.clone();
    distinct.sort_unstable();
    distinct.dedup();
    let needed = LandmarkInitOptions::default().min_landmarks;
    if distinct.len() < needed {
        return Err(input(format!(
            "{}: {} distinct landmark pair(s), but at least {needed} are needed (5 recommended)",
            path.display(),
            distinct.len()
        )));
    }
    Ok(pairs)
}

/// A map file in original ids: `n_domain` lines, ids below `n_image`.
fn read_map(
    path: &Path,
    one_based: bool,
    n_domain: usize,
    n_image: usize,
    domain: &str,
    image: &str,
) -> Result<Vec<usize>, CliError> {
    let rows = read_id_lines(path, one_based, 1, "one vertex id per line")?;
    if rows.len() != n_domain {
        return Err(input(format!(
            "{}: {} ids but the {domain} mesh has {n_domain} vertices (one line per {domain} vertex)",
            path.display(),
            rows.len()
        )));
    }
    rows.into_iter()
        .map(|(line, ids)| {
            if ids[0] >= n_image {
                Err(out_of_range(path, line, image, ids[0], n_image, one_based))
            } else {
                Ok(ids[0])
            }
        })
        .collect()
}

/// The validated initialization request (original ids).
enum InitInput {
    Landmarks(Vec<(usize, usize)>),
    Wks,
    Map {
        src_to_tgt: Option<Vec<usize>>,
        tgt_to_src: Option<Vec<usize>>,
    },
}

fn resolve_init(
    args: &MatchArgs,
    n_src: usize,
    n_tgt: usize,
) -> Result<(InitKind, InitInput), CliError> {
    let has_map = args.init_map.is_some() || args.init_map_back.is_some();
    let kind = args.init.unwrap_or(if args.landmarks.is_some() {
        InitKind::Landmarks
    } else if has_map {
        InitKind::Map
    } else {
        InitKind::Wks
    });
    if kind != InitKind::Landmarks && args.landmarks.is_some() {
        return Err(input(format!(
            "--landmarks is only used with --init landmarks (got --init {})",
            kind.name()
        )));
    }
    if kind != InitKind::Map && has_map {
        return Err(input(format!(
            "--init-map / --init-map-back are only used with --init map (got --init {})",
            kind.name()
        )));
    }
    let request = match kind {
        InitKind::Landmarks => {
            let path = args
                .landmarks
                .as_ref()
                .ok_or_else(|| input("--init landmarks needs --landmarks FILE"))?;
            InitInput::Landmarks(read_landmarks(path, args.one_based, n_src, n_tgt)?)
        }
        InitKind::Wks => InitInput::Wks,
        InitKind::Map => {
            if !has_map {
                return Err(input(
                    "--init map needs --init-map FILE and/or --init-map-back FILE",
                ));
            }
            let src_to_tgt = match &args.init_map {
                Some(p) => Some(read_map(
                    p,
                    args.one_based,
                    n_src,
                    n_tgt,
                    "source",
                    "target",
                )?),
                None => None,
            };
            let tgt_to_src = match &args.init_map_back {
                Some(p) => Some(read_map(
                    p,
                    args.one_based,
                    n_tgt,
                    n_src,
                    "target",
                    "source",
                )?),
                None => None,
            };
            InitInput::Map {
                src_to_tgt,
                tgt_to_src,
            }
        }
    };
    Ok((kind, request))
}

/// The initial maps (processed ids) and a JSON description of how.
fn initialize(
    shape_1: &Shape,
    shape_2: &Shape,
    request: &InitInput,
) -> Result<(InitialMaps, Value), CliError> {
    match request {
        InitInput::Landmarks(pairs) => {
            let processed: Vec<(usize, usize)> = pairs
                .iter()
                .map(|&(a, b)| {
                    (
                        shape_1
                            .processed_vertex(a)
                            .expect("checked against the vertex count"),
                        shape_2
                            .processed_vertex(b)
                            .expect("checked against the vertex count"),
                    )
                })
                .collect();
            let opts = LandmarkInitOptions::default();
            let maps =
                init::from_landmarks(shape_1, shape_2, &processed, &opts).map_err(match_error)?;
            Ok((
                maps,
                json!({"method": "landmarks", "landmarks": pairs.len(), "options": opts}),
            ))
        }
        InitInput::Wks => {
            let opts = WksInitOptions::default();
            let maps = init::from_wks(shape_1, shape_2, &opts).map_err(match_error)?;
            Ok((maps, json!({"method": "wks", "options": opts})))
        }
        InitInput::Map {
            src_to_tgt,
            tgt_to_src,
        } => {
            let p2p_12 = match src_to_tgt {
                Some(m) => Some(
                    shape_1
                        .map_from_original(m, shape_2, "--init-map")
                        .map_err(match_error)?,
                ),
                None => None,
            };
            let p2p_21 = match tgt_to_src {
                Some(m) => Some(
                    shape_2
                        .map_from_original(m, shape_1, "--init-map-back")
                        .map_err(match_error)?,
                ),
                None => None,
            };
            let derive = DeriveMissing::NearestImage;
            let maps = init::from_map(
                shape_1,
                shape_2,
                p2p_12.as_deref(),
                p2p_21.as_deref(),
                derive,
            )
            .map_err(match_error)?;
            let derived = match (src_to_tgt.is_some(), tgt_to_src.is_some()) {
                (true, false) => {
                    json!("tgt_to_src derived from src_to_tgt by the nearest image in 3-D")
                }
                (false, true) => {
                    json!("src_to_tgt derived from tgt_to_src by the nearest image in 3-D")
                }
                _ => Value::Null,
            };
            Ok((maps, json!({"method": "map", "derived": derived})))
        }
    }
}

fn read_mesh(path: &Path) -> Result<TriMesh, CliError> {
    Ok(fm_mesh::io::read_mesh(path)?)
}

fn map_lines(map: &[usize]) -> String {
    let mut text = String::with_capacity(map.len() * 6);
    for id in map {
        text.push_str(&id.to_string());
        text.push('\n');
    }
    text
}

fn matrix_text(header: &str, c: &Array2<f64>) -> String {
    let mut text = String::new();
    for line in header.lines() {
        text.push_str("# ");
        text.push_str(line);
        text.push('\n');
    }
    for row in c.rows() {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
        text.push_str(&cells.join(" "));
        text.push('\n');
    }
    text
}

fn precise_lines(
    precise: &fm_spectral::maps::PrecisePointMap,
    rows_of: &[usize],
    ids_of: &[usize],
) -> String {
    let mut text = String::from("# per line: 3 vertex ids of the other shape (0-based, file order), then 3 barycentric weights\n");
    for &row in rows_of {
        let f = precise.faces_vertices[row];
        let w = precise.weights[row];
        text.push_str(&format!(
            "{} {} {} {:.17e} {:.17e} {:.17e}\n",
            ids_of[f[0]], ids_of[f[1]], ids_of[f[2]], w[0], w[1], w[2]
        ));
    }
    text
}

fn write_file(dir: &Path, name: &str, text: &str) -> Result<PathBuf, CliError> {
    let path = dir.join(name);
    fm_mesh::io::write_atomic(&path, |out: &mut dyn Write| out.write_all(text.as_bytes()))?;
    Ok(path)
}

fn iteration_json(r: &IterationRecord) -> Value {
    let energies: serde_json::Map<String, Value> = r
        .energies
        .iter()
        .map(|(name, v)| (name.clone(), json!(v)))
        .collect();
    json!({
        "k": r.k,
        "outer": r.outer,
        "inner": r.inner,
        "gamma": r.gamma,
        "energies": energies,
        "seconds": r.seconds,
    })
}

/// The `-v` notes on a shape: what preprocessing dropped, stage timings.
fn shape_details(role: &str, path: &Path, shape: &Shape) {
    let dropped = shape.n_original() - shape.n_vertices();
    output::detail(&format!(
        "fm match: {role} {}: {} vertices, {} used ({dropped} dropped by preprocessing), centered and \
         scaled to unit area; preprocess {:.3} s, Laplacian {:.3} s, basis ({} eigenpairs) {:.3} s",
        path.display(),
        shape.n_original(),
        shape.n_vertices(),
        shape.timings.preprocess,
        shape.timings.laplacian,
        shape.basis.eigenvalues.len(),
        shape.timings.basis,
    ));
}

/// Run `fm match`.
pub fn run(args: &MatchArgs) -> Result<(), CliError> {
    let start = Instant::now();
    // 1. Everything that can be checked without the meshes.
    let config = resolve_config(args)?;
    let k_top = config.max_k();
    if k_top > args.n_eigen {
        return Err(input(format!(
            "k={k_top} exceeds the basis size K={} (preset {} goes up to k={k_top}); compute a larger \
             basis (-k {k_top} or more) or lower nit/step",
            args.n_eigen, config.preset
        )));
    }
    if let Some(sm) = &config.smooth {
        if sm.kind == fm_energies::smooth::SmoothKind::Shells && sm.shells_k > args.n_eigen {
            return Err(input(format!(
                "smooth.shells_k={} exceeds the basis size K={}; lower shells_k or raise -k",
                sm.shells_k, args.n_eigen
            )));
        }
    }
    if let Some(dir) = &args.out {
        if dir.exists() && !dir.is_dir() {
            return Err(input(format!(
                "{}: exists and is not a directory",
                dir.display()
            )));
        }
    }
    // 2. The meshes and every input file, checked against them.
    let t = Instant::now();
    let (src, tgt) = (read_mesh(&args.src)?, read_mesh(&args.tgt)?);
    let load_seconds = t.elapsed().as_secs_f64();
    let (n_src, n_tgt) = (src.n_vertices(), tgt.n_vertices());
    let (init_kind, init_request) = resolve_init(args, n_src, n_tgt)?;
    let ground_truth = args.gt.load(n_src, n_tgt)?;
    let views = match &args.render {
        Some(_) => fm_viz::View::parse_list(&args.views).map_err(crate::cmd::render::viz_error)?,
        None => Vec::new(),
    };

    // 3. Compute.
    output::detail(&format!(
        "fm match: read {} and {} ({n_src} and {n_tgt} vertices) in {load_seconds:.3} s",
        args.src.display(),
        args.tgt.display()
    ));
    let bar = output::progress_bar(((config.nit + 1) * config.n_inner) as u64);
    bar.set_message("Laplacian and eigenbasis");
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    let shape_options = ShapeOptions {
        laplacian: args.laplacian,
        n_eigen: args.n_eigen,
        ..Default::default()
    };
    let t = Instant::now();
    let (shape_1, shape_2) = std::thread::scope(|scope| {
        let handle = scope.spawn(|| Shape::new(src, &shape_options));
        let s2 = Shape::new(tgt, &shape_options);
        (handle.join().expect("the shape thread does not panic"), s2)
    });
    let shapes_seconds = t.elapsed().as_secs_f64();
    let name_shape_error = |e: MatchError, path: &Path| match e {
        MatchError::Mesh(m) => CliError::Mesh(m.in_file(path)),
        other => input(format!("{}: {}", path.display(), match_error(other))),
    };
    let shape_1 = shape_1.map_err(|e| name_shape_error(e, &args.src))?;
    let shape_2 = shape_2.map_err(|e| name_shape_error(e, &args.tgt))?;
    shape_details("source", &args.src, &shape_1);
    shape_details("target", &args.tgt, &shape_2);
    // What preprocessing repaired (welds, dropped faces, debris): said on
    // stderr and kept in summary.json.
    let warnings: Vec<String> = [
        ("source", &args.src, &shape_1),
        ("target", &args.tgt, &shape_2),
    ]
    .iter()
    .flat_map(|(role, path, shape)| {
        shape
            .prep
            .warnings()
            .into_iter()
            .map(move |w| format!("{role} {}: {w}", path.display()))
    })
    .collect();
    for w in &warnings {
        bar.suspend(|| output::note(&format!("fm match: {w}")));
    }

    bar.set_message("initial maps");
    let t = Instant::now();
    let (init_maps, init_info) = initialize(&shape_1, &shape_2, &init_request)?;
    let init_seconds = t.elapsed().as_secs_f64();
    output::detail(&format!(
        "fm match: initial maps ({}) in {init_seconds:.3} s",
        init_kind.name()
    ));

    bar.set_message(format!("{} k={}", config.preset, config.k_init));
    let result: MatchResult = solve(&shape_1, &shape_2, &init_maps, &config, &mut |r| {
        bar.set_message(format!("{} k={}", config.preset, r.k));
        bar.inc(1);
        if output::verbosity() >= output::Verbosity::Debug {
            let energies: Vec<String> = r
                .energies
                .iter()
                .map(|(n, e)| format!("{n}={e:.6e}"))
                .collect();
            bar.suspend(|| {
                output::debug(&format!(
                    "fm match: k={} outer {} inner {}: {} ({:.3} s)",
                    r.k,
                    r.outer,
                    r.inner,
                    energies.join(" "),
                    r.seconds
                ))
            });
        }
    })
    .map_err(match_error)?;
    bar.finish_and_clear();
    output::detail(&format!(
        "fm match: {} solve: {} iterations, k {} -> {}, in {:.3} s",
        config.preset,
        result.iterations.len(),
        config.k_init,
        config.max_k(),
        result.seconds
    ));

    // 4. Results in original ids.
    let src_to_tgt = shape_1
        .map_to_original(&result.p2p_12, &shape_2)
        .map_err(match_error)?;
    let tgt_to_src = shape_2
        .map_to_original(&result.p2p_21, &shape_1)
        .map_err(match_error)?;
    let k = result.c_12.nrows();
    let t = Instant::now();
    let mut outputs = Vec::new();
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).map_err(|source| CliError::Io {
            path: dir.clone(),
            source,
        })?;
        outputs.push(write_file(dir, "src_to_tgt.txt", &map_lines(&src_to_tgt))?);
        outputs.push(write_file(dir, "tgt_to_src.txt", &map_lines(&tgt_to_src))?);
        let header_12 = format!(
            "C_12, {k} x {k} (rows: target basis functions, columns: source basis functions).\n\
             It maps spectral coefficients of source functions to the target: f_tgt = Phi_tgt C_12 a_src.\n\
             Computed from the target-to-source map (C_12 = Phi_tgt^T A_tgt Pi_21 Phi_src)."
        );
        let header_21 = format!(
            "C_21, {k} x {k} (rows: source basis functions, columns: target basis functions).\n\
             It maps spectral coefficients of target functions to the source.\n\
             Computed from the source-to-target map (C_21 = Phi_src^T A_src Pi_12 Phi_tgt)."
        );
        outputs.push(write_file(
            dir,
            "fmap_12.txt",
            &matrix_text(&header_12, &result.c_12),
        )?);
        outputs.push(write_file(
            dir,
            "fmap_21.txt",
            &matrix_text(&header_21, &result.c_21),
        )?);
        if let (Some(p12), Some(p21)) = (&result.precise_12, &result.precise_21) {
            outputs.push(write_file(
                dir,
                "src_to_tgt_precise.txt",
                &precise_lines(p12, shape_1.processed_of_original(), shape_2.original_ids()),
            )?);
            outputs.push(write_file(
                dir,
                "tgt_to_src_precise.txt",
                &precise_lines(p21, shape_2.processed_of_original(), shape_1.original_ids()),
            )?);
        }
    }
    if args.colors || args.render.is_some() {
        let (src_colors, tgt_colors) = fm_viz::colors::pair_colors(
            &shape_1.original,
            &shape_2.original,
            &src_to_tgt,
            Some(&tgt_to_src),
        )
        .map_err(crate::cmd::render::viz_error)?;
        if let (true, Some(dir)) = (args.colors, &args.out) {
            let (a, b) = fm_viz::write_colored_pair(
                dir,
                &shape_1.original,
                &src_colors,
                &shape_2.original,
                &tgt_colors,
            )
            .map_err(crate::cmd::render::viz_error)?;
            outputs.extend([a, b]);
        }
        if let Some(png) = &args.render {
            let image = fm_viz::render_pair(
                &shape_1.original,
                &src_colors,
                &shape_2.original,
                &tgt_colors,
                &views,
                1200,
                600 * views.len() as u32,
            )
            .map_err(crate::cmd::render::viz_error)?;
            fm_viz::write_png(png, &image).map_err(crate::cmd::render::viz_error)?;
            outputs.push(png.clone());
        }
    }
    let write_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let metrics = match &ground_truth {
        Some(gt) => fm_eval::metrics_json(
            &shape_1,
            &shape_2,
            &result.p2p_12,
            &result.p2p_21,
            gt,
            &fm_eval::MetricOptions::default(),
        )
        .map_err(|e| CliError::Input(e.to_string()))?,
        None => Value::Null,
    };
    let eval_seconds = t.elapsed().as_secs_f64();
    output::detail(&format!(
        "fm match: wrote {} files in {write_seconds:.3} s",
        outputs.len()
    ));
    if ground_truth.is_some() {
        output::detail(&format!(
            "fm match: metrics against the ground truth in {eval_seconds:.3} s"
        ));
    }
    let summary = json!({
        "command": "match",
        "source": args.src.display().to_string(),
        "target": args.tgt.display().to_string(),
        "preset": config.preset,
        "config": serde_json::to_value(&config).expect("the configuration serializes"),
        "laplacian": args.laplacian.name(),
        "n_eigen": args.n_eigen,
        "k_schedule": config.k_schedule(),
        "gamma_schedule": config.gamma_schedule(),
        "init": init_info,
        "init_kind": init_kind.name(),
        "vertices": {
            "source": n_src,
            "target": n_tgt,
            "source_processed": shape_1.n_vertices(),
            "target_processed": shape_2.n_vertices(),
        },
        "fmaps": {
            "fmap_12.txt": format!("C_12 ({k} x {k}): source -> target coefficients, from tgt_to_src"),
            "fmap_21.txt": format!("C_21 ({k} x {k}): target -> source coefficients, from src_to_tgt"),
        },
        "maps": {
            "src_to_tgt.txt": format!("{n_src} lines: for each source vertex its target vertex (0-based)"),
            "tgt_to_src.txt": format!("{n_tgt} lines: for each target vertex its source vertex (0-based)"),
        },
        "seconds": {
            "load": load_seconds,
            "preprocess": {"source": shape_1.timings.preprocess, "target": shape_2.timings.preprocess},
            "laplacian": {"source": shape_1.timings.laplacian, "target": shape_2.timings.laplacian},
            "basis": {"source": shape_1.timings.basis, "target": shape_2.timings.basis},
            "shapes_wall": shapes_seconds,
            "init": init_seconds,
            "solve": result.seconds,
            "write": write_seconds,
            "eval": eval_seconds,
            "total": start.elapsed().as_secs_f64(),
        },
        "metrics": metrics,
        "warnings": warnings,
        "iterations": result.iterations.iter().map(iteration_json).collect::<Vec<_>>(),
        "outputs": outputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    });
    if let Some(dir) = &args.out {
        let mut text = serde_json::to_string_pretty(&summary).expect("JSON values serialize");
        text.push('\n');
        write_file(dir, "summary.json", &text)?;
    }
    if args.json {
        print_json(&summary)?;
    } else {
        output::note(&format!(
            "fm match: {} {} -> {} ({} -> {} vertices) in {:.2} s{}",
            config.preset,
            args.src.display(),
            args.tgt.display(),
            n_src,
            n_tgt,
            start.elapsed().as_secs_f64(),
            match &args.out {
                Some(dir) => format!("; results in {}", dir.display()),
                None => String::from(" (no -o DIR: nothing written)"),
            }
        ));
    }
    Ok(())
}
