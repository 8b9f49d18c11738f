//! DeformingThings4D-Matching (Magnet et al. 2022): 56 animals and 8
//! humanoids, 30-50 poses each, every pose remeshed on its own (~8K
//! vertices).
//!
//! Layout:
//! - `<category>/<shape>.obj` (or `.off`): the poses of one character;
//! - `<category>/corres/<shape>.vts`: 1-based vertex of the shape at each
//!   point of the category's template (line k = template point k);
//! - `cross_category_corres/X_Y.vts`: for each template point of category X
//!   (one line each), the 1-based template point of category Y (the
//!   humanoids are wrapped to CRYPTO: `crypto_X.vts` and `X_crypto.vts`).
//!
//! Ground truth: within a category the `.vts` lines; between categories the
//! composition through whichever of `A_B.vts` / `B_A.vts` exists. Default
//! pairs: for each category X with a cross file to CRYPTO, up to
//! [`PAIRS_PER_CATEGORY`] random pairs (shape of X -> shape of CRYPTO, seed
//! [`SEED`]), reported under X (the seed's Tables 1-4 have one column per
//! humanoid).

use super::{
    meshes_in, require, seeded_shuffle, Dataset, GtRule, PairGroundTruth, PairSpec, ShapeEntry,
};
use crate::ground_truth::CrossDirection;
use crate::EvalError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The folder of cross-category files under the root.
pub const CROSS_DIR: &str = "cross_category_corres";
/// The category the other humanoids are wrapped to.
pub const REFERENCE_CATEGORY: &str = "crypto";
/// Default pairs per category.
pub const PAIRS_PER_CATEGORY: usize = 20;
/// Seed of the default pair sampling.
pub const SEED: u64 = 2022;

/// Load DeformingThings4D-Matching from `root`.
pub fn load(root: &Path) -> Result<Dataset, EvalError> {
    if !root.is_dir() {
        return Err(EvalError::MissingFile {
            path: root.to_path_buf(),
            what: "dataset folder".into(),
            expected_by: "the dt4d dataset layout".into(),
        });
    }
    let cross_dir = root.join(CROSS_DIR);
    let mut categories: Vec<String> = Vec::new();
    let entries = std::fs::read_dir(root).map_err(|e| EvalError::io(root, e))?;
    for entry in entries {
        let path = entry.map_err(|e| EvalError::io(root, e))?.path();
        let name = path
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        if path.is_dir() && name != CROSS_DIR && !name.starts_with('.') {
            categories.push(name);
        }
    }
    categories.sort();
    let mut shapes = BTreeMap::new();
    for category in &categories {
        let dir = root.join(category);
        for (stem, mesh) in meshes_in(&dir)? {
            let vts = dir.join("corres").join(format!("{stem}.vts"));
            require(&vts, "correspondence file", "dt4d")?;
            let name = format!("{category}/{stem}");
            shapes.insert(
                name.clone(),
                ShapeEntry {
                    name,
                    mesh,
                    vts: Some(vts),
                    category: Some(category.clone()),
                },
            );
        }
    }
    let mut dataset = Dataset {
        name: "dt4d".into(),
        root: root.to_path_buf(),
        shapes,
        pairs: Vec::new(),
        rule: GtRule::Dt4d {
            cross_dir: cross_dir.clone(),
        },
    };
    let Some(reference) = categories
        .iter()
        .find(|c| c.eq_ignore_ascii_case(REFERENCE_CATEGORY))
        .cloned()
    else {
        return Err(EvalError::MissingFile {
            path: root.join(REFERENCE_CATEGORY),
            what: "CRYPTO category folder (the default pairs map each humanoid to it)".into(),
            expected_by: "the dt4d dataset layout".into(),
        });
    };
    let of = |category: &str| -> Vec<String> {
        dataset
            .shapes
            .values()
            .filter(|s| s.category.as_deref() == Some(category))
            .map(|s| s.name.clone())
            .collect()
    };
    let targets = of(&reference);
    let mut pairs = Vec::new();
    for category in categories.iter().filter(|c| **c != reference) {
        if cross_file(&cross_dir, category, &reference).is_none() {
            continue;
        }
        let mut candidates: Vec<(String, String)> = of(category)
            .into_iter()
            .flat_map(|a| targets.iter().map(move |b| (a.clone(), b.clone())))
            .collect();
        seeded_shuffle(SEED, &mut candidates);
        candidates.truncate(PAIRS_PER_CATEGORY);
        for (a, b) in candidates {
            pairs.push(dataset.pair(&a, &b)?);
        }
    }
    dataset.pairs = pairs;
    Ok(dataset)
}

/// The cross file between categories `a` (source) and `b`: `a_b.vts`
/// (starting from a's template) or else `b_a.vts`.
fn cross_file(cross_dir: &Path, a: &str, b: &str) -> Option<(PathBuf, CrossDirection)> {
    let forward = cross_dir.join(format!("{a}_{b}.vts"));
    if forward.is_file() {
        return Some((forward, CrossDirection::SrcToTgt));
    }
    let backward = cross_dir.join(format!("{b}_{a}.vts"));
    backward
        .is_file()
        .then_some((backward, CrossDirection::TgtToSrc))
}

/// The ground truth between two DT4D shapes (see the module documentation).
pub(crate) fn pair_ground_truth(
    a: &ShapeEntry,
    b: &ShapeEntry,
    vts_a: PathBuf,
    vts_b: PathBuf,
    cross_dir: &Path,
) -> Result<PairGroundTruth, EvalError> {
    let (ca, cb) = (
        a.category.as_deref().unwrap_or_default(),
        b.category.as_deref().unwrap_or_default(),
    );
    if ca == cb {
        return Ok(PairGroundTruth::Vts {
            src: vts_a,
            tgt: vts_b,
        });
    }
    match cross_file(cross_dir, ca, cb) {
        Some((cross, direction)) => Ok(PairGroundTruth::VtsCross {
            src: vts_a,
            tgt: vts_b,
            cross,
            direction,
        }),
        None => Err(EvalError::MissingFile {
            path: cross_dir.join(format!("{ca}_{cb}.vts")),
            what: format!("cross-category correspondence (nor {cb}_{ca}.vts)"),
            expected_by: "the dt4d dataset layout".into(),
        }),
    }
}

impl PairSpec {
    /// Whether source and target are in different categories.
    pub fn is_cross_category(&self) -> bool {
        matches!(self.gt, PairGroundTruth::VtsCross { .. })
    }
}
