//! Datasets: which meshes, which pairs, and where each pair's ground truth
//! comes from.
//!
//! | name | layout under its root | ground truth | default pairs |
//! |---|---|---|---|
//! | `faust` | `tr_reg_XXX.{off,ply,obj}` (or under `training/registrations/`) | identity (same triangulation) | 200 random cross-person pairs, seed 2022 ([`faust`]) |
//! | `faust_r`, `tosca` | `NAME.off`, `corres/NAME.vts`, `pairs.txt` | `.vts` lines | `pairs.txt` ([`vts_folder`]) |
//! | `dt4d` | `<category>/<shape>.{obj,off}`, `<category>/corres/<shape>.vts`, `cross_category_corres/{crypto_X,X_crypto}.vts` | `.vts` within a category, composed through the cross file between categories | the seven humanoids vs CRYPTO, per category ([`dt4d`]) |
//! | described | a TOML file ([`description`]) | identity, `.vts`, map or pairs files | its pairs file |
//!
//! A pairs file has lines `A B` (shape names, map A to B); blank lines and
//! `#` comments are skipped. Every loader checks that the files it will
//! need exist and names the first missing one.

pub mod description;
pub mod dt4d;
pub mod faust;
pub mod vts_folder;

use crate::ground_truth::{CrossDirection, GroundTruth, IdBase};
use crate::EvalError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One mesh of a dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeEntry {
    /// Unique name (`tr_reg_041`, `crypto/Crypto_Idle0`).
    pub name: String,
    /// The mesh file.
    pub mesh: PathBuf,
    /// Its template correspondence file, when the dataset has one.
    pub vts: Option<PathBuf>,
    /// Category (DeformingThings4D) or person (FAUST), when meaningful.
    pub category: Option<String>,
}

/// Where the ground truth of one pair comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum PairGroundTruth {
    /// Vertex i <-> vertex i.
    Identity,
    /// Line k of `src` <-> line k of `tgt` (1-based `.vts` files).
    Vts { src: PathBuf, tgt: PathBuf },
    /// `.vts` files of different templates joined by a cross-template file
    /// (see [`GroundTruth::read_vts_cross`]).
    VtsCross {
        src: PathBuf,
        tgt: PathBuf,
        cross: PathBuf,
        direction: CrossDirection,
    },
    /// A dense map file (one TGT id per SRC vertex).
    Map { path: PathBuf, base: IdBase },
    /// A sparse pairs file (`a b` lines).
    Pairs { path: PathBuf, base: IdBase },
}

impl PairGroundTruth {
    /// Read it for meshes of `n_src` and `n_tgt` vertices (original ids).
    pub fn load(&self, n_src: usize, n_tgt: usize) -> Result<GroundTruth, EvalError> {
        match self {
            PairGroundTruth::Identity => GroundTruth::identity(n_src, n_tgt),
            PairGroundTruth::Vts { src, tgt } => GroundTruth::read_vts(src, tgt, n_src, n_tgt),
            PairGroundTruth::VtsCross {
                src,
                tgt,
                cross,
                direction,
            } => GroundTruth::read_vts_cross(src, tgt, cross, *direction, n_src, n_tgt),
            PairGroundTruth::Map { path, base } => GroundTruth::read_map(path, *base, n_src, n_tgt),
            PairGroundTruth::Pairs { path, base } => {
                GroundTruth::read_pairs(path, *base, n_src, n_tgt)
            }
        }
    }

    /// The files it reads.
    pub fn files(&self) -> Vec<&Path> {
        match self {
            PairGroundTruth::Identity => vec![],
            PairGroundTruth::Vts { src, tgt } => vec![src, tgt],
            PairGroundTruth::VtsCross {
                src, tgt, cross, ..
            } => vec![src, tgt, cross],
            PairGroundTruth::Map { path, .. } | PairGroundTruth::Pairs { path, .. } => vec![path],
        }
    }
}

/// One pair to evaluate: map `src` to `tgt`.
#[derive(Debug, Clone, PartialEq)]
pub struct PairSpec {
    /// Source shape name.
    pub src: String,
    /// Target shape name.
    pub tgt: String,
    /// The table column this pair is reported under (DeformingThings4D:
    /// the source's category), if any.
    pub group: Option<String>,
    /// Where its ground truth comes from.
    pub gt: PairGroundTruth,
}

impl PairSpec {
    /// `SRC__TGT` with `/` replaced, usable as a file name.
    pub fn id(&self) -> String {
        format!("{}__{}", self.src, self.tgt).replace(['/', '\\', ' '], "-")
    }
}

/// How a dataset derives a pair's ground truth from the two shape names
/// (used for its default pairs and for a user's pairs file).
#[derive(Debug, Clone, PartialEq)]
pub enum GtRule {
    /// Same triangulation: identity.
    Identity,
    /// Both shapes have a `.vts` on one template.
    Vts,
    /// DeformingThings4D: `.vts` within a category, through
    /// `cross_dir/{A}_{B}.vts` (either order) between categories.
    Dt4d { cross_dir: PathBuf },
    /// A file per pair: `folder/` + `pattern` with `{src}` and `{tgt}`
    /// replaced, read as a dense map or as sparse pairs.
    PerPairFile {
        folder: PathBuf,
        pattern: String,
        sparse: bool,
        base: IdBase,
    },
}

/// A loaded dataset: its shapes, its pairs, and how ground truth is found.
#[derive(Debug, Clone)]
pub struct Dataset {
    /// `faust`, `faust_r`, `tosca`, `dt4d` or a described dataset's name.
    pub name: String,
    /// The folder it was loaded from.
    pub root: PathBuf,
    /// Every shape, by name.
    pub shapes: BTreeMap<String, ShapeEntry>,
    /// The pairs to evaluate, in order.
    pub pairs: Vec<PairSpec>,
    /// How ground truth is derived for a pair of its shapes.
    pub rule: GtRule,
}

/// The dataset names [`load`] knows.
pub const DATASET_NAMES: [&str; 4] = ["faust", "faust_r", "tosca", "dt4d"];

/// Load dataset `name` from `root` (`faust`, `faust_r`, `tosca`, `dt4d`, or
/// `described` with `root` the TOML description file), then replace its
/// default pairs by those of `pairs_file` when given.
pub fn load(name: &str, root: &Path, pairs_file: Option<&Path>) -> Result<Dataset, EvalError> {
    let dataset = match name {
        "faust" => faust::load(root)?,
        "faust_r" => vts_folder::load("faust_r", root)?,
        "tosca" => vts_folder::load("tosca", root)?,
        "dt4d" => dt4d::load(root)?,
        "described" => description::load(root)?,
        other => {
            return Err(EvalError::Dataset(format!(
                "unknown dataset '{other}' (known: {}, or 'described' with --root a TOML description file)",
                DATASET_NAMES.join(", ")
            )))
        }
    };
    match pairs_file {
        Some(path) => dataset.with_pairs_file(path),
        None => Ok(dataset),
    }
}

impl Dataset {
    /// The shape called `name`; an error naming the dataset otherwise.
    pub fn shape(&self, name: &str) -> Result<&ShapeEntry, EvalError> {
        self.shapes.get(name).ok_or_else(|| {
            EvalError::Dataset(format!(
                "dataset '{}' at {} has no shape '{name}'",
                self.name,
                self.root.display()
            ))
        })
    }

    /// The pair `src -> tgt` with the ground truth this dataset's rule gives.
    pub fn pair(&self, src: &str, tgt: &str) -> Result<PairSpec, EvalError> {
        let (a, b) = (self.shape(src)?, self.shape(tgt)?);
        let vts = |s: &ShapeEntry| {
            s.vts
                .clone()
                .ok_or_else(|| EvalError::Dataset(format!("shape '{}' has no .vts file", s.name)))
        };
        let gt = match &self.rule {
            GtRule::Identity => PairGroundTruth::Identity,
            GtRule::Vts => PairGroundTruth::Vts {
                src: vts(a)?,
                tgt: vts(b)?,
            },
            GtRule::Dt4d { cross_dir } => {
                dt4d::pair_ground_truth(a, b, vts(a)?, vts(b)?, cross_dir)?
            }
            GtRule::PerPairFile {
                folder,
                pattern,
                sparse,
                base,
            } => {
                let path = folder.join(pattern.replace("{src}", src).replace("{tgt}", tgt));
                if *sparse {
                    PairGroundTruth::Pairs { path, base: *base }
                } else {
                    PairGroundTruth::Map { path, base: *base }
                }
            }
        };
        let group = match &self.rule {
            GtRule::Dt4d { .. } => a.category.clone(),
            _ => None,
        };
        let spec = PairSpec {
            src: src.to_string(),
            tgt: tgt.to_string(),
            group,
            gt,
        };
        check_files(&spec, &self.name)?;
        Ok(spec)
    }

    /// Replace the pairs by those listed in `path` (lines `A B`).
    pub fn with_pairs_file(mut self, path: &Path) -> Result<Dataset, EvalError> {
        let names = read_pairs_file(path)?;
        let mut pairs = Vec::with_capacity(names.len());
        for (line, (a, b)) in names {
            let spec = self.pair(&a, &b).map_err(|e| EvalError::Parse {
                path: path.to_path_buf(),
                line,
                message: e.to_string(),
            })?;
            pairs.push(spec);
        }
        self.pairs = pairs;
        Ok(self)
    }

    /// Keep the pairs whose index is `i (mod n)` (a shard of a job array;
    /// `i` 0-based, `i < n`).
    pub fn shard(mut self, i: usize, n: usize) -> Result<Dataset, EvalError> {
        if n == 0 || i >= n {
            return Err(EvalError::InvalidArgument(format!(
                "shard {i}/{n}: expected 0 <= I < N (e.g. --shard 0/4)"
            )));
        }
        self.pairs = self
            .pairs
            .into_iter()
            .enumerate()
            .filter(|(k, _)| k % n == i)
            .map(|(_, p)| p)
            .collect();
        Ok(self)
    }
}

/// One line of a pairs file: its 1-based number and the two shape names.
pub type PairLine = (usize, (String, String));

/// `(1-based line, (A, B))` for each pair line of a pairs file.
pub fn read_pairs_file(path: &Path) -> Result<Vec<PairLine>, EvalError> {
    let text = read_text(path, "pairs file", "the dataset's pair list")?;
    let mut out = Vec::new();
    // The comment rule of every id file (`#` to the end of the line).
    for (line, content) in fm_mesh::io::ids::data_lines(&text) {
        let fields: Vec<&str> = content.split_whitespace().collect();
        if fields.len() != 2 {
            return Err(EvalError::Parse {
                path: path.to_path_buf(),
                line,
                message: format!("expected two shape names \"SOURCE TARGET\", found '{content}'"),
            });
        }
        out.push((line, (fields[0].to_string(), fields[1].to_string())));
    }
    Ok(out)
}

/// Every file `spec` needs must exist.
fn check_files(spec: &PairSpec, dataset: &str) -> Result<(), EvalError> {
    for path in spec.gt.files() {
        require(path, "ground-truth file", dataset)?;
    }
    Ok(())
}

/// The text of the file `path`, which must exist: [`EvalError::MissingFile`]
/// (`what` it is, the input that `expected_by` it) when it does not, an I/O
/// error naming it when it cannot be read.
pub(crate) fn read_text(path: &Path, what: &str, expected_by: &str) -> Result<String, EvalError> {
    std::fs::read_to_string(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            EvalError::MissingFile {
                path: path.to_path_buf(),
                what: what.into(),
                expected_by: expected_by.into(),
            }
        } else {
            EvalError::io(path, e)
        }
    })
}

/// `path` must be a file; else [`EvalError::MissingFile`].
pub(crate) fn require(path: &Path, what: &str, expected_by: &str) -> Result<(), EvalError> {
    if path.is_file() {
        Ok(())
    } else {
        Err(EvalError::MissingFile {
            path: path.to_path_buf(),
            what: what.into(),
            expected_by: format!("the {expected_by} dataset layout"),
        })
    }
}

/// Mesh files directly in `dir` (`.off`, `.obj`, `.ply`), by file stem,
/// sorted by name. A stem present in several formats keeps the first of
/// off, obj, ply.
pub(crate) fn meshes_in(dir: &Path) -> Result<BTreeMap<String, PathBuf>, EvalError> {
    let entries = std::fs::read_dir(dir).map_err(|e| EvalError::io(dir, e))?;
    let mut found: BTreeMap<String, PathBuf> = BTreeMap::new();
    let rank = |p: &Path| match p
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
    {
        Some(e) if e == "off" => Some(0),
        Some(e) if e == "obj" => Some(1),
        Some(e) if e == "ply" => Some(2),
        _ => None,
    };
    for entry in entries {
        let path = entry.map_err(|e| EvalError::io(dir, e))?.path();
        let Some(r) = rank(&path) else { continue };
        if !path.is_file() {
            continue;
        }
        let stem = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        match found.get(&stem) {
            Some(old) if rank(old) <= Some(r) => {}
            _ => {
                found.insert(stem, path);
            }
        }
    }
    Ok(found)
}

/// Fisher-Yates shuffle of `items` by the seeded generator of `seed`, for
/// default pair sampling: the same seed gives the same pairs on every
/// machine. Indices are drawn by `next_u64 % (i + 1)`, as the published
/// pair lists were.
pub(crate) fn seeded_shuffle<T>(seed: u64, items: &mut [T]) {
    let mut rng = fm_mesh::rng::SplitMix64::new(seed);
    for i in (1..items.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        items.swap(i, j);
    }
}
