//! Remeshed datasets with template correspondences: FAUST_r and TOSCA
//! non-isometric (as in `shared/data/faust_r`, `shared/data/tosca_noniso_r`).
//!
//! Layout: `NAME.off` (or `.obj`/`.ply`) for each shape, `corres/NAME.vts`
//! (1-based ids, line k = template point k), and `pairs.txt` (lines `A B`:
//! map A to B), which gives the default pairs.

use super::{meshes_in, read_pairs_file, require, Dataset, GtRule, ShapeEntry};
use crate::EvalError;
use std::collections::BTreeMap;
use std::path::Path;

/// Load the dataset at `root`, named `name` (`faust_r`, `tosca`).
pub fn load(name: &str, root: &Path) -> Result<Dataset, EvalError> {
    if !root.is_dir() {
        return Err(EvalError::MissingFile {
            path: root.to_path_buf(),
            what: "dataset folder".into(),
            expected_by: format!("the {name} dataset layout"),
        });
    }
    let corres = root.join("corres");
    let mut shapes = BTreeMap::new();
    for (stem, mesh) in meshes_in(root)? {
        let vts = corres.join(format!("{stem}.vts"));
        shapes.insert(
            stem.clone(),
            ShapeEntry {
                name: stem,
                mesh,
                vts: vts.is_file().then_some(vts),
                category: None,
            },
        );
    }
    let pairs_path = root.join("pairs.txt");
    require(&pairs_path, "pairs file (lines \"A B\")", name)?;
    let mut dataset = Dataset {
        name: name.to_string(),
        root: root.to_path_buf(),
        shapes,
        pairs: Vec::new(),
        rule: GtRule::Vts,
    };
    for (line, (a, b)) in read_pairs_file(&pairs_path)? {
        let expected_by = format!("the {name} dataset layout");
        for shape in [&a, &b] {
            dataset.named_shape(shape, (pairs_path.as_path(), line), root, &expected_by)?;
        }
        for shape in [&a, &b] {
            let vts = corres.join(format!("{shape}.vts"));
            require(&vts, "correspondence file", name)?;
        }
        let spec = dataset.pair(&a, &b)?;
        dataset.pairs.push(spec);
    }
    Ok(dataset)
}
