//! The ground-truth options shared by `fm eval` and `fm match` (flatten
//! them into a command's arguments and call [`GroundTruthArgs::load`]).

use crate::cmd::match_cmd::id_error;
use crate::error::CliError;
use fm_eval::GroundTruth;
use fm_mesh::io::IdBase;
use std::path::PathBuf;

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
        gt.map(Some).map_err(|e| match e {
            fm_eval::EvalError::Mesh(m) => id_error(m, "--gt-one-based"),
            other => CliError::Input(other.to_string()),
        })
    }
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
