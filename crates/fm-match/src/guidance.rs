//! What binds a refinement to the user's intent besides its start: landmark
//! pairs pinned in both pointwise maps, corresponding descriptors in the
//! pointwise energy (geodesic distances to the landmarks), and orientation
//! operators for the orientation penalty of the functional-map updates.
//!
//! A [`Guidance`] is built once per pair ([`Guidance::from_landmarks`],
//! [`Guidance::from_descriptors`]) and read by
//! [`crate::solver::solve_guided`] as the configuration's `[orientation]` and
//! `[landmarks]` tables say.
//!
//! Geodesic distances to labelled landmarks are the descriptor: a vertex's
//! vector of distances to the L landmarks separates left from right as soon
//! as the landmarks are labelled, works for any L >= 1, and does not depend
//! on the eigenbasis (so it binds on non-isometric pairs where spectral
//! descriptors drift). Distances are on the processed (unit-area) shapes,
//! so they are scale-invariant.

use crate::MatchError;
use fm_mesh::geodesic::HeatOptions;
use fm_spectral::orientation::{orientation_operators, outward_sign};
use fm_spectral::Shape;
use ndarray::{Array2, ArrayView2, Axis};

/// Validated landmark pairs `(S1 vertex, S2 vertex)`, processed ids: no
/// repeats, and one-to-one (no vertex in two pairs), so that both pointwise
/// maps can send each landmark exactly to its partner.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LandmarkPairs {
    pairs: Vec<(usize, usize)>,
}

impl LandmarkPairs {
    /// Check `pairs` against the vertex counts; repeated pairs are dropped
    /// (keeping the first, so the user's order is kept).
    ///
    /// Errors: a vertex out of range (naming the pair), fewer than
    /// `min_pairs` distinct pairs, a vertex paired with two different
    /// partners (naming both pairs).
    pub fn new(
        pairs: &[(usize, usize)],
        n1: usize,
        n2: usize,
        min_pairs: usize,
    ) -> Result<LandmarkPairs, MatchError> {
        let mut kept: Vec<(usize, usize)> = Vec::with_capacity(pairs.len());
        let mut partner_1 = std::collections::HashMap::new();
        let mut partner_2 = std::collections::HashMap::new();
        for (pair, &(v1, v2)) in pairs.iter().enumerate() {
            crate::init::check_landmark_pair(pair, (v1, v2), n1, n2)?;
            if kept.contains(&(v1, v2)) {
                continue;
            }
            for (map, vertex, other, shape) in [
                (&mut partner_1, v1, v2, "source"),
                (&mut partner_2, v2, v1, "target"),
            ] {
                if let Some(&(first, first_other)) = map.get(&vertex) {
                    return Err(MatchError::InvalidArgument(format!(
                        "landmark pairs {first} and {pair} (0-based) both use {shape} vertex \
                         {vertex} (with partners {first_other} and {other}); each landmark \
                         needs exactly one partner, so remove one of the two lines"
                    )));
                }
                map.insert(vertex, (pair, other));
            }
            kept.push((v1, v2));
        }
        let needed = min_pairs.max(1);
        if kept.len() < needed {
            return Err(MatchError::TooFewLandmarks {
                given: kept.len(),
                needed,
            });
        }
        Ok(LandmarkPairs { pairs: kept })
    }

    /// The pairs, in the user's order.
    pub fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// The S1 vertices.
    pub fn source(&self) -> Vec<usize> {
        self.pairs.iter().map(|p| p.0).collect()
    }

    /// The S2 vertices.
    pub fn target(&self) -> Vec<usize> {
        self.pairs.iter().map(|p| p.1).collect()
    }

    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// No pairs (never true for a validated set).
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Send each landmark to its partner in both maps: `p2p_12[l1] = l2`
    /// (n1 entries) and `p2p_21[l2] = l1` (n2 entries).
    pub fn pin(&self, p2p_12: &mut [usize], p2p_21: &mut [usize]) {
        for &(v1, v2) in &self.pairs {
            p2p_12[v1] = v2;
            p2p_21[v2] = v1;
        }
    }
}

/// Geodesic distances (heat method on the processed mesh) from each of
/// `sources`: #V by L, column l the distances to `sources[l]`, in units of
/// the processed shape (total area 1). Vertices off the source's connected
/// component get the largest finite distance of that column.
pub fn geodesic_distances(shape: &Shape, sources: &[usize]) -> Result<Array2<f64>, MatchError> {
    let heat = shape.heat(&HeatOptions::default())?;
    let fields = heat.distances_from_each(sources)?;
    Ok(distance_columns(shape.n_vertices(), &fields))
}

/// Distance fields as columns: `rows` by `fields.len()`, column l
/// `fields[l]` (each `rows` long) clamped at 0, its non-finite entries
/// (vertices off the source's connected component) set to the column's
/// largest finite distance, so that they stay far without poisoning sums.
pub(crate) fn distance_columns(rows: usize, fields: &[Vec<f64>]) -> Array2<f64> {
    let mut out = Array2::<f64>::zeros((rows, fields.len()));
    for (l, field) in fields.iter().enumerate() {
        let finite_max = field
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .fold(0.0f64, f64::max);
        for (i, &d) in field.iter().enumerate() {
            out[[i, l]] = if d.is_finite() {
                d.max(0.0)
            } else {
                finite_max
            };
        }
    }
    out
}

/// Orientation operators of corresponding descriptors on both shapes, in
/// the first `k` basis functions, each pair scaled by one common factor so
/// that the mean squared singular value of the pair is 1: a penalty weight
/// of 1 is then as strong as the data term of the functional-map update,
/// whatever the descriptors' units.
#[derive(Debug, Clone)]
pub struct OrientationOps {
    /// k x k operators on S1, one per descriptor.
    pub ops_1: Vec<Array2<f64>>,
    /// k x k operators on S2, same order.
    pub ops_2: Vec<Array2<f64>>,
}

impl OrientationOps {
    /// Operators of the columns of `f_1` (n1 x p) and `f_2` (n2 x p), which
    /// must correspond column by column, in the first `k` functions of each
    /// basis (lowered to the basis sizes). Each mesh's operators carry its
    /// [`outward_sign`], so winding conventions do not matter.
    pub fn new(
        shape_1: &Shape,
        shape_2: &Shape,
        f_1: ArrayView2<'_, f64>,
        f_2: ArrayView2<'_, f64>,
        k: usize,
    ) -> Result<OrientationOps, MatchError> {
        if f_1.ncols() != f_2.ncols() {
            return Err(MatchError::InvalidArgument(format!(
                "orientation descriptors: {} on the source but {} on the target",
                f_1.ncols(),
                f_2.ncols()
            )));
        }
        let k = k.min(shape_1.n_vertices()).min(shape_2.n_vertices());
        let (basis_1, basis_2) = (shape_1.basis(k)?, shape_2.basis(k)?);
        let (ops_1, ops_2) = rayon::join(
            || {
                orientation_operators(
                    shape_1.mesh(),
                    basis_1.truncated(k)?,
                    f_1,
                    outward_sign(shape_1.mesh()),
                )
            },
            || {
                orientation_operators(
                    shape_2.mesh(),
                    basis_2.truncated(k)?,
                    f_2,
                    outward_sign(shape_2.mesh()),
                )
            },
        );
        let (mut ops_1, mut ops_2) = (ops_1?, ops_2?);
        for (o1, o2) in ops_1.iter_mut().zip(ops_2.iter_mut()) {
            let sq = |o: &Array2<f64>| o.iter().map(|v| v * v).sum::<f64>();
            let scale = ((sq(o1) + sq(o2)) / (2.0 * k.max(1) as f64)).sqrt();
            if scale > 0.0 && scale.is_finite() {
                *o1 /= scale;
                *o2 /= scale;
            }
        }
        Ok(OrientationOps { ops_1, ops_2 })
    }

    /// The operator size k.
    pub fn k(&self) -> usize {
        self.ops_1.first().map_or(0, |o| o.nrows())
    }

    /// Number of descriptor pairs.
    pub fn len(&self) -> usize {
        self.ops_1.len()
    }

    /// No operator.
    pub fn is_empty(&self) -> bool {
        self.ops_1.is_empty()
    }
}

/// The `[orientation]` table of a solver configuration: the orientation
/// penalty `weight * sum_d ||C O_1d - s O_2d C||^2` of every functional-map
/// update, with the operators of the [`Guidance`] (none: no penalty).
/// Off (`weight = 0`) in the paper's presets.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OrientationConfig {
    /// Penalty weight, relative to the data term of the update (the
    /// operators are normalized, see [`OrientationOps`]); 0 is off.
    pub weight: f64,
    /// The weight at the last k of the schedule, reached geometrically
    /// from `weight` (linearly if either is 0); unset: `weight` throughout.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_weight: Option<f64>,
    /// Ask for orientation-reversing maps (`s = -1`) instead of preserving.
    pub reversing: bool,
    /// Size of the operators: the penalty acts on the leading `k x k`
    /// block of each functional map (orientation is a low-frequency
    /// property; the cost per update stays bounded).
    pub k: usize,
    /// At most this many descriptors get an operator.
    pub max_descriptors: usize,
    /// Conjugate-gradient iterations per update, at most (warm-started
    /// from the unpenalized map).
    pub cg_iterations: usize,
}

impl OrientationConfig {
    /// The penalty weight at each of the `n` values of k (`weight` to
    /// `final_weight`).
    pub fn weight_schedule(&self, n: usize) -> Vec<f64> {
        let (a, b) = (self.weight, self.final_weight.unwrap_or(self.weight));
        (0..n)
            .map(|t| {
                let s = if n > 1 {
                    t as f64 / (n - 1) as f64
                } else {
                    0.0
                };
                if a > 0.0 && b > 0.0 {
                    a * (b / a).powf(s)
                } else {
                    a + (b - a) * s
                }
            })
            .collect()
    }

    /// Whether any update carries the penalty.
    pub fn is_on(&self) -> bool {
        self.weight > 0.0 || self.final_weight.is_some_and(|w| w > 0.0)
    }
}

impl Default for OrientationConfig {
    fn default() -> Self {
        OrientationConfig {
            weight: 0.0,
            final_weight: None,
            reversing: false,
            k: 30,
            max_descriptors: 8,
            cg_iterations: 20,
        }
    }
}

/// The `[landmarks]` table of a solver configuration: how the landmark
/// pairs of the [`Guidance`] bind the refinement. Off in the paper's presets.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LandmarkConfig {
    /// Send each landmark to its partner in both maps after every
    /// pointwise update (and in the output).
    pub pin: bool,
    /// Weight of the descriptor block of the pointwise update (geodesic
    /// distances to the landmarks), its embedding normalized to unit
    /// area-weighted mean square like the primal block; 0 is off.
    pub weight: f64,
    /// Start from the nearest geodesic-distance vectors to the landmarks
    /// ([`descriptor_initial_maps`]) instead of the initialization's own
    /// maps (the paper's 5 x 5 fit): that fit sends a gorilla's arms to a
    /// man's legs, the distances to labelled landmarks cannot.
    pub geodesic_start: bool,
}

impl LandmarkConfig {
    /// Whether landmarks do anything beyond the initialization.
    pub fn is_used(&self) -> bool {
        self.pin || self.weight > 0.0 || self.geodesic_start
    }
}

impl Default for LandmarkConfig {
    fn default() -> Self {
        LandmarkConfig {
            pin: false,
            weight: 0.0,
            geodesic_start: false,
        }
    }
}

/// Everything a guided refinement reads besides the shapes, the start and
/// the configuration. Every part is optional; the default guides nothing
/// (and [`crate::solver::solve_guided`] is then [`crate::solver::solve`]).
#[derive(Debug, Clone, Default)]
pub struct Guidance {
    /// Landmark pairs, pinned in both maps after every pointwise update
    /// (when `[landmarks] pin` is set).
    pub landmarks: Option<LandmarkPairs>,
    /// Corresponding per-vertex descriptors `(D_1 n1 x p, D_2 n2 x p)`, a
    /// block of the pointwise energy (weight `[landmarks] weight`).
    pub descriptors: Option<(Array2<f64>, Array2<f64>)>,
    /// Orientation operators (the `[orientation]` penalty).
    pub orientation: Option<OrientationOps>,
}

impl Guidance {
    /// Check the sizes against S1 (n1 vertices) and S2 (n2).
    pub fn check(&self, n1: usize, n2: usize) -> Result<(), MatchError> {
        if let Some(l) = &self.landmarks {
            if let Some(&(v1, v2)) = l.pairs().iter().find(|&&(a, b)| a >= n1 || b >= n2) {
                return Err(MatchError::InvalidArgument(format!(
                    "guidance: landmark pair ({v1}, {v2}) is out of range for shapes of {n1} and \
                     {n2} vertices"
                )));
            }
        }
        if let Some((d_1, d_2)) = &self.descriptors {
            if d_1.nrows() != n1 || d_2.nrows() != n2 || d_1.ncols() != d_2.ncols() {
                return Err(MatchError::InvalidArgument(format!(
                    "guidance: descriptors are {:?} and {:?} but must be n1 x p and n2 x p \
                     (n1 = {n1}, n2 = {n2})",
                    d_1.dim(),
                    d_2.dim()
                )));
            }
            if d_1.iter().chain(d_2.iter()).any(|v| !v.is_finite()) {
                return Err(MatchError::InvalidArgument(
                    "guidance: descriptors must be finite".into(),
                ));
            }
        }
        if let Some(o) = &self.orientation {
            if o.ops_1.len() != o.ops_2.len() {
                return Err(MatchError::InvalidArgument(
                    "guidance: orientation operators must come in pairs".into(),
                ));
            }
        }
        Ok(())
    }

    /// Guidance from landmark pairs: the pairs, the geodesic distances to
    /// them as descriptors, and the orientation operators of at most
    /// `max_orientation` of those distance fields (the landmarks spread
    /// farthest apart first, see [`spread_subset`]) in `k_orientation`
    /// basis functions (none when 0).
    pub fn from_landmarks(
        shape_1: &Shape,
        shape_2: &Shape,
        landmarks: LandmarkPairs,
        k_orientation: usize,
        max_orientation: usize,
    ) -> Result<Guidance, MatchError> {
        let (d_1, d_2) = rayon::join(
            || geodesic_distances(shape_1, &landmarks.source()),
            || geodesic_distances(shape_2, &landmarks.target()),
        );
        Guidance::from_landmark_distances(
            shape_1,
            shape_2,
            landmarks,
            (d_1?, d_2?),
            k_orientation,
            max_orientation,
        )
    }

    /// [`Guidance::from_landmarks`] with the distances to the landmarks
    /// given (n1 x L and n2 x L, column l the distances to pair l's vertex,
    /// e.g. computed on finer meshes than the shapes').
    pub fn from_landmark_distances(
        shape_1: &Shape,
        shape_2: &Shape,
        landmarks: LandmarkPairs,
        (d_1, d_2): (Array2<f64>, Array2<f64>),
        k_orientation: usize,
        max_orientation: usize,
    ) -> Result<Guidance, MatchError> {
        let orientation = if k_orientation > 0 && max_orientation > 0 {
            let keep = spread_subset(d_1.view(), max_orientation);
            Some(operators_of_columns(
                shape_1,
                shape_2,
                (&d_1, &d_2),
                &keep,
                k_orientation,
            )?)
        } else {
            None
        };
        Ok(Guidance {
            landmarks: Some(landmarks),
            descriptors: Some((d_1, d_2)),
            orientation,
        })
    }
}

/// The orientation operators of the columns `keep` of the corresponding
/// descriptors `f_1` (n1 x p) and `f_2` (n2 x p), in `k` basis functions.
fn operators_of_columns(
    shape_1: &Shape,
    shape_2: &Shape,
    (f_1, f_2): (&Array2<f64>, &Array2<f64>),
    keep: &[usize],
    k: usize,
) -> Result<OrientationOps, MatchError> {
    OrientationOps::new(
        shape_1,
        shape_2,
        f_1.select(Axis(1), keep).view(),
        f_2.select(Axis(1), keep).view(),
        k,
    )
}

impl Guidance {
    /// Guidance from corresponding descriptors without landmarks (e.g.
    /// WKS): the descriptors `f_1` (n1 x p), `f_2` (n2 x p), and the
    /// orientation operators of at most `max_orientation` of their columns,
    /// evenly spaced (first and last included), in `k_orientation` basis
    /// functions (none when 0). The descriptor block is read only when the
    /// configuration's `[landmarks] weight` is set.
    pub fn from_descriptors(
        shape_1: &Shape,
        shape_2: &Shape,
        f_1: Array2<f64>,
        f_2: Array2<f64>,
        k_orientation: usize,
        max_orientation: usize,
    ) -> Result<Guidance, MatchError> {
        let p = f_1.ncols();
        let orientation = if k_orientation > 0 && max_orientation > 0 && p > 0 {
            let m = max_orientation.min(p);
            let keep: Vec<usize> = if m == 1 {
                vec![0]
            } else {
                let mut keep: Vec<usize> = (0..m).map(|i| i * (p - 1) / (m - 1)).collect();
                keep.dedup();
                keep
            };
            Some(operators_of_columns(
                shape_1,
                shape_2,
                (&f_1, &f_2),
                &keep,
                k_orientation,
            )?)
        } else {
            None
        };
        Ok(Guidance {
            landmarks: None,
            descriptors: Some((f_1, f_2)),
            orientation,
        })
    }
}

/// Whole-shape WKS descriptors of a shape for landmark-free guidance: pyFM's
/// automatic energies on the first `k` eigenpairs (lowered to the basis
/// size), `n` energies, every column divided by its area-weighted L2 norm
/// (so the descriptors of two shapes are comparable). #V by n.
pub fn wks_descriptors(shape: &Shape, k: usize, n: usize) -> Result<Array2<f64>, MatchError> {
    let k = k.min(shape.n_vertices());
    let basis = shape.basis(k)?;
    let mut d = fm_spectral::descriptors::wks_auto(
        basis.eigenvalues_truncated(k)?,
        basis.truncated(k)?,
        n,
    )?;
    let mass = shape.mass()?;
    for mut col in d.columns_mut() {
        let norm = col
            .iter()
            .zip(mass)
            .map(|(v, a)| a * v * v)
            .sum::<f64>()
            .sqrt();
        if norm > 0.0 && norm.is_finite() {
            col /= norm;
        }
    }
    Ok(d)
}

/// The initial maps of a guidance: for each vertex, the vertex of the
/// other shape with the nearest descriptor vector (exact nearest neighbours
/// of the guidance's descriptors, e.g. geodesic distances to the landmarks),
/// then the landmarks pinned. Errors: a guidance without descriptors.
pub fn descriptor_initial_maps(
    guidance: &Guidance,
    n1: usize,
    n2: usize,
) -> Result<crate::InitialMaps, MatchError> {
    guidance.check(n1, n2)?;
    let (d_1, d_2) = guidance.descriptors.as_ref().ok_or_else(|| {
        MatchError::InvalidArgument(
            "descriptor_initial_maps: the guidance has no descriptors".into(),
        )
    })?;
    let (p2p_21, p2p_12) = rayon::join(
        || fm_spectral::knn::nearest_neighbors(d_1.view(), d_2.view()),
        || fm_spectral::knn::nearest_neighbors(d_2.view(), d_1.view()),
    );
    let mut maps = crate::InitialMaps {
        p2p_12: p2p_12?,
        p2p_21: p2p_21?,
    };
    if let Some(l) = &guidance.landmarks {
        l.pin(&mut maps.p2p_12, &mut maps.p2p_21);
    }
    Ok(maps)
}

/// The descriptor block of the update of `p2p_ab`: emb_1 = `d_b` (n_b x p,
/// the image side), emb_2 = `d_a` (n_a x p), weight `weight / sum_j
/// A_a[j] ||d_a[j]||^2` (the embedding normalized like the primal block).
pub(crate) fn descriptor_block(
    d_b: ArrayView2<'_, f64>,
    d_a: ArrayView2<'_, f64>,
    mass_a: &[f64],
    weight: f64,
) -> Result<fm_energies::spectral::EmbeddingBlock, MatchError> {
    let sq = fm_energies::spectral::mass_weighted_sq_norm(d_a, mass_a);
    if !(sq.is_finite() && sq > 0.0) {
        return Err(MatchError::InvalidArgument(
            "guidance: the descriptors vanish on the domain (cannot normalize their block)".into(),
        ));
    }
    Ok(fm_energies::spectral::EmbeddingBlock {
        name: "descriptors",
        emb_1: d_b.to_owned(),
        emb_2: d_a.to_owned(),
        weight: weight / sq,
    })
}

/// At most `m` of the L columns of `distances` (#V by L, column l the
/// distances to landmark l): the landmarks farthest from each other,
/// greedily (the first landmark, then each time the one whose smallest
/// distance to those chosen is largest; ties to the lowest index).
/// Returned ascending. All columns when `m >= L`.
pub fn spread_subset(distances: ArrayView2<'_, f64>, m: usize) -> Vec<usize> {
    let l = distances.ncols();
    if m >= l {
        return (0..l).collect();
    }
    // Distance between landmarks a and b: column a at the vertex where
    // column b is smallest (b's own vertex).
    let at: Vec<usize> = (0..l)
        .map(|b| {
            distances
                .column(b)
                .iter()
                .enumerate()
                .min_by(|x, y| x.1.total_cmp(y.1))
                .map_or(0, |(i, _)| i)
        })
        .collect();
    let mut chosen = vec![0usize];
    let mut nearest: Vec<f64> = (0..l).map(|b| distances[[at[b], 0]]).collect();
    while chosen.len() < m {
        let next = (0..l)
            .filter(|b| !chosen.contains(b))
            .max_by(|&a, &b| nearest[a].total_cmp(&nearest[b]).then(b.cmp(&a)))
            .expect("m < l leaves a candidate");
        chosen.push(next);
        for b in 0..l {
            nearest[b] = nearest[b].min(distances[[at[b], next]]);
        }
    }
    chosen.sort_unstable();
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn landmark_pairs_are_validated_and_pinned() {
        let l = LandmarkPairs::new(&[(0, 3), (2, 1), (0, 3)], 4, 4, 2).unwrap();
        assert_eq!(l.pairs(), &[(0, 3), (2, 1)]);
        let (mut m12, mut m21) = (vec![0; 4], vec![0; 4]);
        l.pin(&mut m12, &mut m21);
        assert_eq!((m12[0], m12[2], m21[3], m21[1]), (3, 1, 0, 2));
        let e = LandmarkPairs::new(&[(0, 3), (0, 2)], 4, 4, 1).unwrap_err();
        assert!(e.to_string().contains("source vertex 0"), "{e}");
        let e = LandmarkPairs::new(&[(0, 3), (1, 3)], 4, 4, 1).unwrap_err();
        assert!(e.to_string().contains("target vertex 3"), "{e}");
        assert!(matches!(
            LandmarkPairs::new(&[(0, 9)], 4, 4, 1),
            Err(MatchError::LandmarkOutOfRange { pair: 0, .. })
        ));
        assert!(matches!(
            LandmarkPairs::new(&[(0, 1), (0, 1)], 4, 4, 2),
            Err(MatchError::TooFewLandmarks { given: 1, .. })
        ));
    }

    #[test]
    fn the_spread_subset_picks_far_apart_landmarks() {
        // Landmarks at positions 0, 1, 10, 11, 20 on a line of 21 vertices.
        let pos = [0.0, 1.0, 10.0, 11.0, 20.0];
        let d = Array2::from_shape_fn((21, 5), |(i, l)| (i as f64 - pos[l]).abs());
        assert_eq!(spread_subset(d.view(), 3), vec![0, 2, 4]);
        assert_eq!(spread_subset(d.view(), 9), vec![0, 1, 2, 3, 4]);
    }
}
