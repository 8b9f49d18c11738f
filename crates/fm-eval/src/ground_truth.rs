//! Ground-truth correspondences between a source mesh (SRC) and a target
//! mesh (TGT), in every form the datasets use, as one list of pairs
//! `(a, b)`: vertex `a` of SRC corresponds to vertex `b` of TGT.
//!
//! - identity: `(i, i)` for every vertex (same triangulation, e.g. FAUST);
//! - a map file: line `i` holds the TGT vertex of SRC vertex `i` (0- or
//!   1-based), one line per SRC vertex;
//! - `.vts` template files: line `k` of `A.vts` and line `k` of `B.vts` hold
//!   the vertices of A and B at template point `k` (1-based ids; ids may
//!   repeat); the pairs are all the lines, repeats included;
//! - `.vts` through a cross-template file (DeformingThings4D between
//!   categories): `X_Y.vts` has one line per template point of X, holding the
//!   1-based template point of Y it corresponds to;
//! - sparse pairs: a file of lines `a b`.
//!
//! Ids are always the user's ORIGINAL vertex ids (those of the files), 0-based
//! in memory. Every constructor validates ids and lengths; files are read by
//! `fm_mesh::io::ids` (one comment rule, errors naming the file and the
//! 1-based line of the first problem).

use crate::EvalError;
use fm_mesh::io::ids;
pub use fm_mesh::io::IdBase;
use std::path::Path;

/// Which form the ground truth came in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GroundTruthKind {
    /// Vertex i of SRC <-> vertex i of TGT.
    Identity,
    /// One TGT vertex for every SRC vertex.
    Map,
    /// Template correspondences (`.vts` lines).
    Vts,
    /// A sparse list of pairs.
    Pairs,
}

impl GroundTruthKind {
    /// The name used in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            GroundTruthKind::Identity => "identity",
            GroundTruthKind::Map => "map",
            GroundTruthKind::Vts => "vts",
            GroundTruthKind::Pairs => "pairs",
        }
    }
}

/// Ground-truth pairs between SRC (`n_src` vertices) and TGT (`n_tgt`
/// vertices), in original ids.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundTruth {
    kind: GroundTruthKind,
    /// `(a, b)`: SRC vertex a <-> TGT vertex b; `a < n_src`, `b < n_tgt`.
    pairs: Vec<(usize, usize)>,
    n_src: usize,
    n_tgt: usize,
}

impl GroundTruth {
    /// The identity `(i, i)` for `i < n_src`; SRC and TGT must have the same
    /// vertex count.
    pub fn identity(n_src: usize, n_tgt: usize) -> Result<GroundTruth, EvalError> {
        if n_src != n_tgt {
            return Err(EvalError::InvalidArgument(format!(
                "identity ground truth needs meshes with the same vertex count, but the source has {n_src} vertices and the target {n_tgt}; give --gt-map or --gt-vts instead"
            )));
        }
        Ok(GroundTruth {
            kind: GroundTruthKind::Identity,
            pairs: (0..n_src).map(|i| (i, i)).collect(),
            n_src,
            n_tgt,
        })
    }

    /// A dense map: `p2p_12` has `n_src` entries, the TGT vertex (< `n_tgt`)
    /// of each SRC vertex. Pairs `(i, p2p_12[i])`.
    pub fn from_map(
        p2p_12: &[usize],
        n_src: usize,
        n_tgt: usize,
    ) -> Result<GroundTruth, EvalError> {
        if p2p_12.len() != n_src {
            return Err(EvalError::InvalidMap {
                what: "ground-truth map".into(),
                message: format!(
                    "{} entries, but the source mesh has {n_src} vertices (one entry per source vertex)",
                    p2p_12.len()
                ),
            });
        }
        let pairs: Vec<(usize, usize)> = p2p_12.iter().copied().enumerate().collect();
        check_pairs_in_memory(&pairs, n_src, n_tgt, "ground-truth map")?;
        Ok(GroundTruth {
            kind: GroundTruthKind::Map,
            pairs,
            n_src,
            n_tgt,
        })
    }

    /// Template correspondences, 0-based: `src_lines[k] <-> tgt_lines[k]`
    /// (same length; ids may repeat).
    pub fn from_vts_lines(
        src_lines: &[usize],
        tgt_lines: &[usize],
        n_src: usize,
        n_tgt: usize,
    ) -> Result<GroundTruth, EvalError> {
        if src_lines.len() != tgt_lines.len() {
            return Err(EvalError::InvalidMap {
                what: "template correspondences".into(),
                message: format!(
                    "the source has {} template points and the target {}; line k of each must be the same template point",
                    src_lines.len(),
                    tgt_lines.len()
                ),
            });
        }
        let pairs: Vec<(usize, usize)> = src_lines
            .iter()
            .copied()
            .zip(tgt_lines.iter().copied())
            .collect();
        check_pairs_in_memory(&pairs, n_src, n_tgt, "template correspondences")?;
        Ok(GroundTruth {
            kind: GroundTruthKind::Vts,
            pairs,
            n_src,
            n_tgt,
        })
    }

    /// Sparse pairs `(a, b)`, 0-based original ids.
    pub fn from_pairs(
        pairs: Vec<(usize, usize)>,
        n_src: usize,
        n_tgt: usize,
    ) -> Result<GroundTruth, EvalError> {
        check_pairs_in_memory(&pairs, n_src, n_tgt, "ground-truth pairs")?;
        Ok(GroundTruth {
            kind: GroundTruthKind::Pairs,
            pairs,
            n_src,
            n_tgt,
        })
    }

    /// Read a dense map file: one TGT id per line, a line per SRC vertex
    /// (`n_src` lines; `#` comments and blank lines skipped).
    pub fn read_map(
        path: &Path,
        base: IdBase,
        n_src: usize,
        n_tgt: usize,
    ) -> Result<GroundTruth, EvalError> {
        let p2p_12 = ids::read_map(path, base, n_src, n_tgt, ("source", "target"))?;
        Ok(GroundTruth {
            kind: GroundTruthKind::Map,
            pairs: p2p_12.iter().enumerate().collect(),
            n_src,
            n_tgt,
        })
    }

    /// Read two `.vts` files (1-based ids, one per line): line k of
    /// `src_vts` (a SRC vertex) <-> line k of `tgt_vts` (a TGT vertex). Both
    /// must have the same number of lines; every line is a pair.
    pub fn read_vts(
        src_vts: &Path,
        tgt_vts: &Path,
        n_src: usize,
        n_tgt: usize,
    ) -> Result<GroundTruth, EvalError> {
        let src = ids::read_vts(src_vts, n_src, "source")?;
        let tgt = ids::read_vts(tgt_vts, n_tgt, "target")?;
        if src.len() != tgt.len() {
            return Err(EvalError::WrongLength {
                path: tgt_vts.to_path_buf(),
                found: tgt.len(),
                expected: src.len(),
                why: format!(
                    "line k of {} and line k of this file must be the same template point, so both need the same number of lines",
                    src_vts.display()
                ),
            });
        }
        Ok(GroundTruth {
            kind: GroundTruthKind::Vts,
            pairs: src.into_iter().zip(tgt).collect(),
            n_src,
            n_tgt,
        })
    }

    /// Read `.vts` files of two different templates joined by a
    /// cross-template file (DeformingThings4D-Matching's
    /// `cross_category_corres/X_Y.vts`).
    ///
    /// `cross` has one line per template point of the template it starts
    /// from, holding the 1-based template point of the other. With
    /// [`CrossDirection::SrcToTgt`] it starts from SRC's template (so it has
    /// as many lines as `src_vts`) and the pairs are
    /// `(src[k], tgt[cross[k]])`; with [`CrossDirection::TgtToSrc`] it starts
    /// from TGT's template and the pairs are `(src[cross[k]], tgt[k])`.
    pub fn read_vts_cross(
        src_vts: &Path,
        tgt_vts: &Path,
        cross: &Path,
        direction: CrossDirection,
        n_src: usize,
        n_tgt: usize,
    ) -> Result<GroundTruth, EvalError> {
        let src = ids::read_vts(src_vts, n_src, "source")?;
        let tgt = ids::read_vts(tgt_vts, n_tgt, "target")?;
        let (from_len, to_len, from_path, to_path) = match direction {
            CrossDirection::SrcToTgt => (src.len(), tgt.len(), src_vts, tgt_vts),
            CrossDirection::TgtToSrc => (tgt.len(), src.len(), tgt_vts, src_vts),
        };
        let links = ids::read_column(cross)?;
        if links.len() != from_len {
            return Err(EvalError::WrongLength {
                path: cross.to_path_buf(),
                found: links.len(),
                expected: from_len,
                why: format!(
                    "a cross-template file has one line per template point of {}",
                    from_path.display()
                ),
            });
        }
        let mut pairs = Vec::with_capacity(links.len());
        for (k, &(line, id)) in links.iter().enumerate() {
            let point = usize::try_from(id - 1)
                .ok()
                .filter(|&p| p < to_len)
                .ok_or_else(|| EvalError::Parse {
                    path: cross.to_path_buf(),
                    line,
                    message: format!(
                        "template point {id} is out of range: {} has {to_len} lines (ids are 1-based)",
                        to_path.display()
                    ),
                })?;
            pairs.push(match direction {
                CrossDirection::SrcToTgt => (src[k], tgt[point]),
                CrossDirection::TgtToSrc => (src[point], tgt[k]),
            });
        }
        Ok(GroundTruth {
            kind: GroundTruthKind::Vts,
            pairs,
            n_src,
            n_tgt,
        })
    }

    /// Read a pairs file: lines `a b` (SRC vertex, TGT vertex), any number.
    pub fn read_pairs(
        path: &Path,
        base: IdBase,
        n_src: usize,
        n_tgt: usize,
    ) -> Result<GroundTruth, EvalError> {
        Ok(GroundTruth {
            kind: GroundTruthKind::Pairs,
            pairs: ids::read_pairs(path, base, n_src, n_tgt)?,
            n_src,
            n_tgt,
        })
    }

    /// The pairs `(a, b)` (SRC vertex, TGT vertex), original 0-based ids, in
    /// file order (repeats kept).
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        self.pairs.clone()
    }

    /// The pairs without copying.
    pub fn as_pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// Number of pairs (the `n_gt_points` of a report).
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// True when there is no pair.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// The form it came in.
    pub fn kind(&self) -> GroundTruthKind {
        self.kind
    }

    /// Vertex count of SRC (original).
    pub fn n_src(&self) -> usize {
        self.n_src
    }

    /// Vertex count of TGT (original).
    pub fn n_tgt(&self) -> usize {
        self.n_tgt
    }

    /// The same correspondences from TGT to SRC (pairs `(b, a)`).
    pub fn reversed(&self) -> GroundTruth {
        GroundTruth {
            kind: self.kind,
            pairs: self.pairs.iter().map(|&(a, b)| (b, a)).collect(),
            n_src: self.n_tgt,
            n_tgt: self.n_src,
        }
    }

    /// A dense SRC -> TGT map from these pairs, `n_src` entries (the
    /// reference's "GT map" for a gt-blur initialization): each SRC vertex
    /// takes the TGT vertex of the first pair that has it; a SRC vertex in
    /// no pair takes the image of the covered SRC vertex nearest to it in
    /// `src_points` (Euclidean; `n_src` positions, any common frame; ties to
    /// the lowest id). Errors when there is no pair.
    pub fn dense_map_12(&self, src_points: &[[f64; 3]]) -> Result<Vec<usize>, EvalError> {
        if src_points.len() != self.n_src {
            return Err(EvalError::InvalidArgument(format!(
                "dense_map_12: {} source positions given for a source of {} vertices",
                src_points.len(),
                self.n_src
            )));
        }
        if self.pairs.is_empty() {
            return Err(EvalError::InvalidArgument(
                "the ground truth has no pair, so no dense map can be derived from it".into(),
            ));
        }
        let mut image = vec![usize::MAX; self.n_src];
        for &(a, b) in &self.pairs {
            if image[a] == usize::MAX {
                image[a] = b;
            }
        }
        let covered: Vec<usize> = (0..self.n_src)
            .filter(|&i| image[i] != usize::MAX)
            .collect();
        if covered.len() < self.n_src {
            let covered_points: Vec<[f64; 3]> = covered.iter().map(|&i| src_points[i]).collect();
            let queries: Vec<usize> = (0..self.n_src)
                .filter(|&i| image[i] == usize::MAX)
                .collect();
            let query_points: Vec<[f64; 3]> = queries.iter().map(|&i| src_points[i]).collect();
            let nearest = nearest_points(&covered_points, &query_points)?;
            for (&q, &c) in queries.iter().zip(&nearest) {
                image[q] = image[covered[c]];
            }
        }
        Ok(image)
    }
}

/// Which template a cross-template file starts from (see
/// [`GroundTruth::read_vts_cross`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrossDirection {
    /// One line per template point of the source's template.
    SrcToTgt,
    /// One line per template point of the target's template.
    TgtToSrc,
}

fn check_pairs_in_memory(
    pairs: &[(usize, usize)],
    n_src: usize,
    n_tgt: usize,
    what: &str,
) -> Result<(), EvalError> {
    for (k, &(a, b)) in pairs.iter().enumerate() {
        if a >= n_src {
            return Err(EvalError::InvalidMap {
                what: what.into(),
                message: format!("pair {k}: source vertex {a} is out of range ({n_src} vertices)"),
            });
        }
        if b >= n_tgt {
            return Err(EvalError::InvalidMap {
                what: what.into(),
                message: format!("pair {k}: target vertex {b} is out of range ({n_tgt} vertices)"),
            });
        }
    }
    Ok(())
}

/// For each query, the index of the nearest of `points` (Euclidean, ties to
/// the lowest index), through the exact 3-D nearest-neighbour search of
/// fm-spectral.
fn nearest_points(points: &[[f64; 3]], queries: &[[f64; 3]]) -> Result<Vec<usize>, EvalError> {
    Ok(fm_spectral::knn::nearest_neighbors_3d(points, queries)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    /// Reading the map file `path` fails with a message containing every
    /// one of `needles`.
    fn assert_map_error(
        path: &Path,
        base: IdBase,
        (n_src, n_tgt): (usize, usize),
        needles: &[&str],
    ) {
        let msg = GroundTruth::read_map(path, base, n_src, n_tgt)
            .unwrap_err()
            .to_string();
        for needle in needles {
            assert!(msg.contains(needle), "{needle}: {msg}");
        }
    }

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let path = dir.join(name);
        std::fs::File::create(&path)
            .unwrap()
            .write_all(text.as_bytes())
            .unwrap();
        path
    }

    #[test]
    fn map_file_errors_name_the_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "m.txt", "0\n1\n\n# comment\n7\n");
        assert_map_error(&path, IdBase::Zero, (3, 5), &["m.txt:5", "target vertex 7"]);
        let e = GroundTruth::read_map(&path, IdBase::Zero, 4, 8).unwrap_err();
        assert!(matches!(
            e,
            EvalError::Mesh(fm_mesh::MeshError::IdCount {
                found: 3,
                expected: 4,
                ..
            })
        ));
        let bad = write(dir.path(), "b.txt", "0\nx\n");
        assert_map_error(&bad, IdBase::Zero, (2, 2), &["b.txt:2", "'x'"]);
    }

    #[test]
    fn one_based_maps_shift_and_hint() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "m.txt", "1\n3\n2\n");
        let gt = GroundTruth::read_map(&path, IdBase::One, 3, 3).unwrap();
        assert_eq!(gt.pairs(), vec![(0, 0), (1, 2), (2, 1)]);
        assert_map_error(
            &path,
            IdBase::Zero,
            (3, 3),
            &["suggests the file is 1-based"],
        );
        let zero = write(dir.path(), "z.txt", "0\n1\n2\n");
        assert_map_error(&zero, IdBase::One, (3, 3), &["z.txt:1", "0-based"]);
    }

    #[test]
    fn vts_pairs_keep_every_line_and_check_lengths() {
        let dir = tempfile::tempdir().unwrap();
        let a = write(dir.path(), "a.vts", "1\n2\n2\n4\n");
        let b = write(dir.path(), "b.vts", "3\n1\n2\n3\n");
        let gt = GroundTruth::read_vts(&a, &b, 4, 3).unwrap();
        assert_eq!(gt.pairs(), vec![(0, 2), (1, 0), (1, 1), (3, 2)]);
        assert_eq!(gt.kind(), GroundTruthKind::Vts);
        let short = write(dir.path(), "s.vts", "1\n2\n");
        let e = GroundTruth::read_vts(&a, &short, 4, 3).unwrap_err();
        assert!(e.to_string().contains("s.vts"), "{e}");
        let e = GroundTruth::read_vts(&a, &b, 3, 3).unwrap_err();
        assert!(e.to_string().contains("a.vts:4"), "{e}");
    }

    #[test]
    fn cross_template_composes_through_the_other_template() {
        let dir = tempfile::tempdir().unwrap();
        // Template X has 3 points, template Y 2 points.
        let x = write(dir.path(), "x.vts", "5\n6\n7\n");
        let y = write(dir.path(), "y.vts", "1\n2\n");
        // X point k -> Y point: 2, 1, 2.
        let xy = write(dir.path(), "X_Y.vts", "2\n1\n2\n");
        let gt = GroundTruth::read_vts_cross(&x, &y, &xy, CrossDirection::SrcToTgt, 8, 2).unwrap();
        assert_eq!(gt.pairs(), vec![(4, 1), (5, 0), (6, 1)]);
        // Y as the source: the same file read from the target's side.
        let gt = GroundTruth::read_vts_cross(&y, &x, &xy, CrossDirection::TgtToSrc, 2, 8).unwrap();
        assert_eq!(gt.pairs(), vec![(1, 4), (0, 5), (1, 6)]);
        let bad = write(dir.path(), "bad.vts", "2\n3\n1\n");
        let e =
            GroundTruth::read_vts_cross(&x, &y, &bad, CrossDirection::SrcToTgt, 8, 2).unwrap_err();
        assert!(e.to_string().contains("bad.vts:2"), "{e}");
    }

    #[test]
    fn pairs_file_needs_two_fields() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(dir.path(), "p.txt", "0 1\n2 0\n");
        let gt = GroundTruth::read_pairs(&p, IdBase::Zero, 3, 2).unwrap();
        assert_eq!(gt.as_pairs(), &[(0, 1), (2, 0)]);
        assert_eq!(gt.reversed().as_pairs(), &[(1, 0), (0, 2)]);
        let q = write(dir.path(), "q.txt", "0 1\n2\n");
        let e = GroundTruth::read_pairs(&q, IdBase::Zero, 3, 2).unwrap_err();
        assert!(e.to_string().contains("q.txt:2"), "{e}");
    }

    #[test]
    fn identity_needs_equal_counts_and_memory_maps_are_checked() {
        assert_eq!(GroundTruth::identity(3, 3).unwrap().len(), 3);
        assert!(GroundTruth::identity(3, 4).is_err());
        assert!(GroundTruth::from_map(&[0, 5], 2, 5).is_err());
        assert!(GroundTruth::from_map(&[0, 4], 3, 5).is_err());
        assert!(GroundTruth::from_vts_lines(&[0, 1], &[0], 2, 2).is_err());
    }

    #[test]
    fn dense_map_takes_first_line_and_fills_by_nearest() {
        let points = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.1, 0.0, 0.0],
            [0.9, 0.0, 0.0],
        ];
        let gt = GroundTruth::from_vts_lines(&[0, 1, 0], &[5, 6, 7], 4, 8).unwrap();
        let dense = gt.dense_map_12(&points).unwrap();
        // 0 -> first line (5), 1 -> 6, 2 is nearest to 0, 3 nearest to 1.
        assert_eq!(dense, vec![5, 6, 5, 6]);
    }
}
