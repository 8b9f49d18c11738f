//! The arguments `fm render`, `fm eval` and `fm transfer` start with: the
//! two meshes and the pointwise map(s) between them ([`PairArgs`], flattened
//! into each command's arguments), and their reading, checked against the
//! meshes ([`PairArgs::read`]).

use crate::error::CliError;
use fm_mesh::io::{ids, IdBase};
use fm_mesh::TriMesh;
use std::path::PathBuf;

/// A mesh pair and its map(s), as `fm match` writes them.
#[derive(Debug, clap::Args)]
pub struct PairArgs {
    /// Source mesh (.off, .obj or .ply).
    pub src: PathBuf,
    /// Target mesh.
    pub tgt: PathBuf,
    /// Source-to-target map as `fm match` writes src_to_tgt.txt: one 0-based
    /// target id per line, a line per source vertex.
    #[arg(long, value_name = "FILE")]
    pub map: PathBuf,
    /// Target-to-source map as `fm match` writes tgt_to_src.txt: one 0-based
    /// source id per line, a line per target vertex (what it changes: below).
    #[arg(long, value_name = "FILE")]
    pub map_back: Option<PathBuf>,
}

/// The maps of a pair, in the meshes' own vertex ids.
pub(crate) struct PairMaps {
    /// n_src entries: the target vertex of each source vertex.
    pub p2p_12: Vec<usize>,
    /// n_tgt entries: the source vertex of each target vertex, if given.
    pub p2p_21: Option<Vec<usize>>,
}

impl PairMaps {
    /// Target vertices that carry no colour of their own: with a map back,
    /// none; otherwise those no source vertex is sent to.
    pub fn unreached_targets(&self, n_tgt: usize) -> usize {
        if self.p2p_21.is_some() {
            return 0;
        }
        let mut hit = vec![false; n_tgt];
        for &j in &self.p2p_12 {
            hit[j] = true;
        }
        hit.iter().filter(|&&h| !h).count()
    }
}

impl PairArgs {
    /// Read the source and target meshes, then `--map` (src_to_tgt: a line
    /// per source vertex, 0-based target ids) and `--map-back` if given
    /// (tgt_to_src), checked against the meshes; errors name the file and
    /// line.
    pub(crate) fn read(&self) -> Result<(TriMesh, TriMesh, PairMaps), CliError> {
        let src = fm_mesh::io::read_mesh(&self.src)?;
        let tgt = fm_mesh::io::read_mesh(&self.tgt)?;
        let (n_src, n_tgt) = (src.n_vertices(), tgt.n_vertices());
        let roles = ("source", "target");
        let p2p_12 = ids::read_map(&self.map, IdBase::Zero, n_src, n_tgt, roles)?.into_vec();
        let p2p_21 = match &self.map_back {
            Some(path) => {
                let back = ids::read_map(path, IdBase::Zero, n_tgt, n_src, ("target", "source"))?;
                Some(back.into_vec())
            }
            None => None,
        };
        Ok((src, tgt, PairMaps { p2p_12, p2p_21 }))
    }
}
