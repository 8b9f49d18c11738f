//! A dataset described by a TOML file, so users can add their own:
//!
//! ```toml
//! name = "my_scans"          # used in tables
//! meshes = "meshes"          # folder of NAME.off/.obj/.ply, relative to this file
//! pairs = "pairs.txt"        # lines "A B": map A to B
//! [ground_truth]
//! kind = "vts"               # "identity", "vts", "map" or "pairs"
//! folder = "corres"          # vts: FOLDER/NAME.vts; map/pairs: FOLDER/PATTERN
//! pattern = "{src}_{tgt}.txt"  # map/pairs only (default shown)
//! one_based = false          # map/pairs only
//! ```
//!
//! Paths are relative to the description file. Unknown keys are errors.

use super::{meshes_in, read_pairs_file, read_text, require, Dataset, GtRule, ShapeEntry};
use crate::ground_truth::IdBase;
use crate::EvalError;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Description {
    name: String,
    meshes: String,
    pairs: String,
    ground_truth: GtDescription,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GtDescription {
    kind: String,
    folder: Option<String>,
    pattern: Option<String>,
    #[serde(default)]
    one_based: bool,
}

/// Load the dataset described by the TOML file at `path`.
pub fn load(path: &Path) -> Result<Dataset, EvalError> {
    let text = read_text(path, "dataset description (TOML)", "--dataset described")?;
    let desc: Description = toml::from_str(&text).map_err(|e| EvalError::Description {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let base_dir = path.parent().unwrap_or(Path::new("."));
    // `components` drops inner `.`s: `meshes = "."` names the folder itself,
    // and messages print `dir/a.off`, not `dir/./a.off`.
    let mesh_dir: PathBuf = base_dir.join(&desc.meshes).components().collect();
    if !mesh_dir.is_dir() {
        return Err(EvalError::MissingFile {
            path: mesh_dir,
            what: "mesh folder".into(),
            expected_by: format!("the description {}", path.display()),
        });
    }
    let folder = || {
        desc.ground_truth
            .folder
            .as_ref()
            .map(|f| base_dir.join(f))
            .ok_or_else(|| EvalError::Description {
                path: path.to_path_buf(),
                message: format!(
                    "ground_truth.folder is required for kind = \"{}\"",
                    desc.ground_truth.kind
                ),
            })
    };
    let base = IdBase::from_one_based(desc.ground_truth.one_based);
    let pattern = desc
        .ground_truth
        .pattern
        .clone()
        .unwrap_or_else(|| "{src}_{tgt}.txt".into());
    let vts_dir = if desc.ground_truth.kind == "vts" {
        Some(folder()?)
    } else {
        None
    };
    let rule = match desc.ground_truth.kind.as_str() {
        "identity" => GtRule::Identity,
        "vts" => GtRule::Vts,
        "map" | "pairs" => GtRule::PerPairFile {
            folder: folder()?,
            pattern,
            sparse: desc.ground_truth.kind == "pairs",
            base,
        },
        other => {
            return Err(EvalError::Description {
                path: path.to_path_buf(),
                message: format!(
                    "unknown ground_truth.kind '{other}' (expected identity, vts, map or pairs)"
                ),
            })
        }
    };
    let mut shapes = BTreeMap::new();
    for (stem, mesh) in meshes_in(&mesh_dir)? {
        let vts = vts_dir.as_ref().map(|d| d.join(format!("{stem}.vts")));
        shapes.insert(
            stem.clone(),
            ShapeEntry {
                name: stem,
                mesh,
                vts,
                category: None,
            },
        );
    }
    let pairs_path = base_dir.join(&desc.pairs);
    let mut dataset = Dataset {
        name: desc.name.clone(),
        root: base_dir.to_path_buf(),
        shapes,
        pairs: Vec::new(),
        rule,
    };
    for (line, (a, b)) in read_pairs_file(&pairs_path)? {
        for shape in [&a, &b] {
            if !dataset.shapes.contains_key(shape.as_str()) {
                return Err(EvalError::MissingFile {
                    path: mesh_dir.join(format!("{shape}.off")),
                    what: format!("mesh named at {}:{line}", pairs_path.display()),
                    expected_by: format!("the description {}", path.display()),
                });
            }
            if let Some(vts) = dataset.shapes[shape.as_str()].vts.as_ref() {
                require(vts, "correspondence file", &desc.name)?;
            }
        }
        let spec = dataset.pair(&a, &b)?;
        dataset.pairs.push(spec);
    }
    Ok(dataset)
}
