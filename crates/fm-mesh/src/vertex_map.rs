//! [`VertexMap`]: a pointwise map between two vertex sets that knows both
//! sizes, validated once when it is built, and the one validator of vertex
//! maps given as slices ([`check_map`], [`check_ids`]) that every layer's
//! API boundary calls.
//!
//! Direction is in the name and in the sizes: a `p2p_12` (source to target)
//! has `n_from = n1` entries, each a vertex of S2 (`< n_to = n2`). Functions
//! that take both directions take them in the order `(p2p_12, p2p_21)`
//! (docs/conventions.md). Hot loops keep taking `&[usize]`
//! ([`VertexMap::as_slice`]); the type guards the boundaries, so nothing is
//! checked twice and no speed is lost.

/// A vertex map that does not fit the vertex sets it is said to join.
///
/// `what` names the map (e.g. "p2p_12 (source to target)", "--init-map").
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum VertexMapError {
    /// The map does not have one entry per vertex of its domain.
    #[error("{what} has {len} entries but must have one per vertex of its domain ({expected})")]
    Length {
        what: String,
        len: usize,
        expected: usize,
    },
    /// An entry is not a vertex of the set the map points into.
    #[error("{what}: entry {position} is vertex {id}, out of range (the shape it points into has {n_to} vertices; ids are 0-based)")]
    OutOfRange {
        what: String,
        /// 0-based position of the first bad entry.
        position: usize,
        id: usize,
        n_to: usize,
    },
    /// Two maps composed whose middle vertex sets differ.
    #[error("cannot compose a map into {n_to} vertices with a map from {n_from} vertices: the first map's target must be the second's domain")]
    Composition { n_to: usize, n_from: usize },
}

/// Check that every entry of `ids` is below `n_to` (a vertex of the set the
/// map points into); the error names `what`, the position and the id.
pub fn check_ids(what: &str, ids: &[usize], n_to: usize) -> Result<(), VertexMapError> {
    match ids.iter().position(|&v| v >= n_to) {
        Some(position) => Err(VertexMapError::OutOfRange {
            what: what.to_string(),
            position,
            id: ids[position],
            n_to,
        }),
        None => Ok(()),
    }
}

/// Check that `ids` has `n_from` entries (one per vertex of its domain),
/// each below `n_to`.
pub fn check_map(
    what: &str,
    ids: &[usize],
    n_from: usize,
    n_to: usize,
) -> Result<(), VertexMapError> {
    if ids.len() != n_from {
        return Err(VertexMapError::Length {
            what: what.to_string(),
            len: ids.len(),
            expected: n_from,
        });
    }
    check_ids(what, ids, n_to)
}

/// A validated pointwise map: for each of `n_from` vertices of one set, a
/// vertex of another set of `n_to` vertices.
///
/// Invariant (checked by every constructor): every entry is `< n_to`.
/// `n_from` is the number of entries.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct VertexMap {
    to: Vec<usize>,
    n_to: usize,
}

impl VertexMap {
    /// The map sending vertex `i` (of `to.len()` vertices) to `to[i]` (of
    /// `n_to` vertices). Error naming the first entry `>= n_to`.
    pub fn new(to: Vec<usize>, n_to: usize) -> Result<VertexMap, VertexMapError> {
        Self::named("vertex map", to, n_to)
    }

    /// [`VertexMap::new`] with `what` naming the map in the error.
    pub fn named(what: &str, to: Vec<usize>, n_to: usize) -> Result<VertexMap, VertexMapError> {
        check_ids(what, &to, n_to)?;
        Ok(VertexMap { to, n_to })
    }

    /// [`VertexMap::named`] that also checks the domain size: `to` must
    /// have `n_from` entries.
    pub fn with_sizes(
        what: &str,
        to: Vec<usize>,
        n_from: usize,
        n_to: usize,
    ) -> Result<VertexMap, VertexMapError> {
        check_map(what, &to, n_from, n_to)?;
        Ok(VertexMap { to, n_to })
    }

    /// The identity of a set of `n` vertices (`n_from = n_to = n`).
    pub fn identity(n: usize) -> VertexMap {
        VertexMap {
            to: (0..n).collect(),
            n_to: n,
        }
    }

    /// Number of vertices of the domain (= the number of entries).
    pub fn n_from(&self) -> usize {
        self.to.len()
    }

    /// Number of vertices of the set the map points into.
    pub fn n_to(&self) -> usize {
        self.n_to
    }

    /// The entries, `n_from` of them, each `< n_to`.
    pub fn as_slice(&self) -> &[usize] {
        &self.to
    }

    /// The entries, without copying.
    pub fn into_vec(self) -> Vec<usize> {
        self.to
    }

    /// The image of vertex `i`, or `None` when `i >= n_from`.
    pub fn get(&self, i: usize) -> Option<usize> {
        self.to.get(i).copied()
    }

    /// The entries in order.
    pub fn iter(&self) -> std::iter::Copied<std::slice::Iter<'_, usize>> {
        self.to.iter().copied()
    }

    /// This map followed by `next`: for `self` = `p2p_12` (S1 -> S2) and
    /// `next` = `p2p_23` (S2 -> S3), `p2p_13[i] = p2p_23[p2p_12[i]]`.
    /// Error when `next`'s domain is not this map's target set.
    pub fn compose(&self, next: &VertexMap) -> Result<VertexMap, VertexMapError> {
        if next.n_from() != self.n_to {
            return Err(VertexMapError::Composition {
                n_to: self.n_to,
                n_from: next.n_from(),
            });
        }
        Ok(VertexMap {
            to: self.to.iter().map(|&j| next.to[j]).collect(),
            n_to: next.n_to,
        })
    }

    /// Whether every vertex of the target set is the image of some vertex.
    pub fn is_onto(&self) -> bool {
        let mut hit = vec![false; self.n_to];
        for &j in &self.to {
            hit[j] = true;
        }
        hit.into_iter().all(|h| h)
    }
}

impl AsRef<[usize]> for VertexMap {
    fn as_ref(&self) -> &[usize] {
        &self.to
    }
}

impl std::ops::Index<usize> for VertexMap {
    type Output = usize;
    fn index(&self, i: usize) -> &usize {
        &self.to[i]
    }
}

impl From<VertexMap> for Vec<usize> {
    fn from(map: VertexMap) -> Vec<usize> {
        map.to
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn construction_checks_ids_and_sizes() {
        let m = VertexMap::new(vec![2, 0, 1, 1], 3).unwrap();
        assert_eq!((m.n_from(), m.n_to()), (4, 3));
        assert_eq!(m.get(0), Some(2));
        assert_eq!(m.get(4), None);
        assert_eq!(m[3], 1);
        assert!(!VertexMap::new(vec![0, 0], 2).unwrap().is_onto());
        assert!(m.is_onto());
        let e = VertexMap::named("p2p_12", vec![0, 5, 9], 5).unwrap_err();
        assert_eq!(
            e,
            VertexMapError::OutOfRange {
                what: "p2p_12".into(),
                position: 1,
                id: 5,
                n_to: 5
            }
        );
        assert!(e.to_string().contains("p2p_12: entry 1 is vertex 5"), "{e}");
        let e = VertexMap::with_sizes("p2p_21", vec![0, 1], 3, 2).unwrap_err();
        assert!(matches!(
            e,
            VertexMapError::Length {
                len: 2,
                expected: 3,
                ..
            }
        ));
        // An empty domain is a valid map (into any set, even an empty one).
        assert_eq!(VertexMap::new(Vec::new(), 0).unwrap().n_from(), 0);
    }

    #[test]
    fn composition_follows_the_maps_and_identity_is_neutral() {
        let m_12 = VertexMap::new(vec![2, 0, 1, 1], 3).unwrap();
        let m_23 = VertexMap::new(vec![4, 3, 0], 5).unwrap();
        let m_13 = m_12.compose(&m_23).unwrap();
        assert_eq!(m_13.as_slice(), &[0, 4, 3, 3]);
        assert_eq!((m_13.n_from(), m_13.n_to()), (4, 5));
        assert_eq!(VertexMap::identity(4).compose(&m_12).unwrap(), m_12);
        assert_eq!(m_12.compose(&VertexMap::identity(3)).unwrap(), m_12);
        // A permutation composed with its inverse is the identity.
        let p = VertexMap::new(vec![3, 0, 2, 1], 4).unwrap();
        let mut inverse = vec![0; 4];
        for (i, j) in p.iter().enumerate() {
            inverse[j] = i;
        }
        let inverse = VertexMap::new(inverse, 4).unwrap();
        assert_eq!(p.compose(&inverse).unwrap(), VertexMap::identity(4));
        assert!(matches!(
            m_12.compose(&m_12),
            Err(VertexMapError::Composition { n_to: 3, n_from: 4 })
        ));
    }
}
