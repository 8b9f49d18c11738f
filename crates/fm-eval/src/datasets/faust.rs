//! FAUST, original registrations (Bogo et al. 2014): 100 shapes
//! `tr_reg_XXX` (person `XXX / 10`, pose `XXX % 10`), all in one
//! triangulation, so the ground truth is the identity.
//!
//! Layout: the meshes `tr_reg_XXX.{off,ply,obj}` directly under the root,
//! or under `training/registrations/` as the archive ships them. Default
//! pairs: [`DEFAULT_PAIRS`] random cross-person pairs (all of them when
//! there are fewer), drawn with seed [`SEED`].

use super::{meshes_in, seeded_shuffle, Dataset, GtRule, PairSpec, ShapeEntry};
use crate::EvalError;
use std::collections::BTreeMap;
use std::path::Path;

/// Number of default pairs (the seed's FAUST table).
pub const DEFAULT_PAIRS: usize = 200;
/// Seed of the default pair sampling.
pub const SEED: u64 = 2022;

/// The person of `tr_reg_XXX`: `XXX / 10`; `None` for another name.
pub fn person(name: &str) -> Option<usize> {
    let id: usize = name.strip_prefix("tr_reg_")?.parse().ok()?;
    Some(id / 10)
}

/// Load FAUST from `root`.
pub fn load(root: &Path) -> Result<Dataset, EvalError> {
    let nested = root.join("training").join("registrations");
    let dir = if nested.is_dir() {
        nested
    } else {
        root.to_path_buf()
    };
    if !dir.is_dir() {
        return Err(EvalError::MissingFile {
            path: dir,
            what: "folder of tr_reg_XXX meshes".into(),
            expected_by: "the faust dataset layout".into(),
        });
    }
    let mut shapes = BTreeMap::new();
    for (stem, mesh) in meshes_in(&dir)? {
        if let Some(p) = person(&stem) {
            shapes.insert(
                stem.clone(),
                ShapeEntry {
                    name: stem,
                    mesh,
                    vts: None,
                    category: Some(format!("person_{p}")),
                },
            );
        }
    }
    if shapes.is_empty() {
        return Err(EvalError::MissingFile {
            path: dir.join("tr_reg_000.off"),
            what: "FAUST mesh (no tr_reg_XXX.off/.ply/.obj found)".into(),
            expected_by: "the faust dataset layout".into(),
        });
    }
    let names: Vec<&String> = shapes.keys().collect();
    let mut all = Vec::new();
    for a in &names {
        for b in &names {
            if person(a) != person(b) {
                all.push(((*a).clone(), (*b).clone()));
            }
        }
    }
    seeded_shuffle(SEED, &mut all);
    all.truncate(DEFAULT_PAIRS);
    let pairs = all
        .into_iter()
        .map(|(src, tgt)| PairSpec {
            src,
            tgt,
            group: None,
            gt: super::PairGroundTruth::Identity,
        })
        .collect();
    Ok(Dataset {
        name: "faust".into(),
        root: root.to_path_buf(),
        shapes,
        pairs,
        rule: GtRule::Identity,
    })
}
