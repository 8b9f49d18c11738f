//! Nearest-point queries in 3-D for the mesh layer: a static k-d tree
//! (nearest kept vertex of a dropped one, nearest surviving vertex of a
//! damaged mesh) and a uniform grid for "every pair closer than a
//! tolerance" (welding coincident vertices).

use crate::vec3::distance_squared;
use std::collections::HashMap;

/// Static 3-d tree over a point set, laid out implicitly: the median of each
/// range sits at its middle index, and `axis[mid]` is the coordinate it
/// splits on.
pub(crate) struct KdTree<'a> {
    points: &'a [[f64; 3]],
    order: Vec<usize>,
    axis: Vec<u8>,
}

const KD_LEAF: usize = 8;

impl<'a> KdTree<'a> {
    pub(crate) fn new(points: &'a [[f64; 3]]) -> Self {
        let mut tree = KdTree {
            points,
            order: (0..points.len()).collect(),
            axis: vec![0; points.len()],
        };
        tree.build(0, points.len());
        tree
    }

    fn build(&mut self, lo: usize, hi: usize) {
        if hi - lo <= KD_LEAF {
            return;
        }
        // Split on the widest axis of this range, so flat or elongated
        // shapes still get balanced cells.
        let mut min = [f64::INFINITY; 3];
        let mut max = [f64::NEG_INFINITY; 3];
        for &i in &self.order[lo..hi] {
            for d in 0..3 {
                min[d] = min[d].min(self.points[i][d]);
                max[d] = max[d].max(self.points[i][d]);
            }
        }
        let axis = (0..3)
            .max_by(|&a, &b| (max[a] - min[a]).total_cmp(&(max[b] - min[b])))
            .unwrap_or(0);
        let mid = lo + (hi - lo) / 2;
        let points = self.points;
        self.order[lo..hi].select_nth_unstable_by(mid - lo, |&a, &b| {
            points[a][axis].total_cmp(&points[b][axis])
        });
        self.axis[mid] = axis as u8;
        self.build(lo, mid);
        self.build(mid + 1, hi);
    }

    /// Index of the point nearest to `q` (ties to the lowest index).
    pub(crate) fn nearest(&self, q: [f64; 3]) -> usize {
        let mut best = (f64::INFINITY, usize::MAX);
        self.search(0, self.points.len(), q, &mut best);
        best.1
    }

    fn consider(&self, i: usize, q: [f64; 3], best: &mut (f64, usize)) {
        let d2 = distance_squared(self.points[i], q);
        if d2 < best.0 || (d2 == best.0 && i < best.1) {
            *best = (d2, i);
        }
    }

    fn search(&self, lo: usize, hi: usize, q: [f64; 3], best: &mut (f64, usize)) {
        if hi - lo <= KD_LEAF {
            for &i in &self.order[lo..hi] {
                self.consider(i, q, best);
            }
            return;
        }
        let mid = lo + (hi - lo) / 2;
        let i = self.order[mid];
        let axis = self.axis[mid] as usize;
        let diff = q[axis] - self.points[i][axis];
        let (near, far) = if diff < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.search(near.0, near.1, q, best);
        self.consider(i, q, best);
        // `<=` so points tied with the best are still seen (lowest index wins).
        if diff * diff <= best.0 {
            self.search(far.0, far.1, q, best);
        }
    }
}

/// For each point, the lowest index of its cluster, where points closer
/// than `tolerance` (Euclidean, `<=`) are joined and clusters are the
/// transitive closure of that relation. `tolerance == 0` joins exactly equal
/// points only. Expected linear time: a uniform grid of cell size
/// `tolerance` means each point is compared with the points of its own and
/// the 26 neighbouring cells only.
pub(crate) fn clusters_within(points: &[[f64; 3]], tolerance: f64) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..points.len()).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let union = |parent: &mut Vec<usize>, a: usize, b: usize| {
        let (ra, rb) = (find(parent, a), find(parent, b));
        // The lower index is the root, so roots are cluster minima.
        if ra != rb {
            parent[ra.max(rb)] = ra.min(rb);
        }
    };
    // Cells are counted from the lowest corner, so a mesh far from the
    // origin does not saturate the cell indices into one cell; a tolerance
    // below 1e-12 of the extent (finer than the coordinates' own rounding
    // allows to mean anything) is exact equality, which also keeps the
    // cell indices far from saturating.
    let mut low = [f64::INFINITY; 3];
    let mut high = [f64::NEG_INFINITY; 3];
    for p in points {
        for d in 0..3 {
            low[d] = low[d].min(p[d]);
            high[d] = high[d].max(p[d]);
        }
    }
    let extent = (0..3).map(|d| high[d] - low[d]).fold(0.0, f64::max);
    if tolerance.is_finite() && tolerance > 1e-12 * extent && tolerance > 0.0 {
        let cell = |p: [f64; 3]| -> [i64; 3] {
            std::array::from_fn(|d| ((p[d] - low[d]) / tolerance).floor() as i64)
        };
        let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::with_capacity(points.len());
        for (i, &p) in points.iter().enumerate() {
            let c = cell(p);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let key = [c[0] + dx, c[1] + dy, c[2] + dz];
                        let Some(others) = grid.get(&key) else {
                            continue;
                        };
                        for &j in others {
                            if distance_squared(points[j], p) <= tolerance * tolerance {
                                union(&mut parent, i, j);
                            }
                        }
                    }
                }
            }
            grid.entry(c).or_default().push(i);
        }
    } else {
        let mut first: HashMap<[u64; 3], usize> = HashMap::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            // +0.0 and -0.0 are the same point.
            let key = p.map(|x| (x + 0.0).to_bits());
            let j = *first.entry(key).or_insert(i);
            union(&mut parent, i, j);
        }
    }
    (0..points.len()).map(|i| find(&mut parent, i)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(points: &[[f64; 3]], q: [f64; 3]) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (i, &p) in points.iter().enumerate() {
            let d = distance_squared(p, q);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    #[test]
    fn kd_tree_agrees_with_brute_force() {
        let mut rng = crate::rng::SplitMix64::new(0x9e37_79b9_7f4a_7c15);
        // A flat, elongated cloud plus duplicated points stress splitting and ties.
        let mut points: Vec<[f64; 3]> = (0..3000)
            .map(|_| [rng.uniform() * 10.0, rng.uniform(), 0.0])
            .collect();
        points.extend_from_within(0..50);
        let tree = KdTree::new(&points);
        for _ in 0..500 {
            let q = [
                rng.uniform() * 14.0 - 2.0,
                rng.uniform() * 3.0 - 1.0,
                rng.uniform() - 0.5,
            ];
            assert_eq!(tree.nearest(q), brute(&points, q));
        }
        // A duplicated point resolves to the lower index.
        assert_eq!(tree.nearest(points[3010]), 10);
    }

    #[test]
    fn clusters_join_points_within_the_tolerance_transitively() {
        let points = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 0.0, 0.05],
            [0.0, 0.0, 0.1],
            [1.0, 0.0, 0.0],
            [-0.0, 0.0, 0.0],
            [5.0, 5.0, 5.0],
        ];
        assert_eq!(clusters_within(&points, 0.06), vec![0, 1, 0, 0, 1, 0, 6]);
        assert_eq!(clusters_within(&points, 0.0), vec![0, 1, 2, 3, 1, 0, 6]);
        // Points on both sides of a cell border are still found.
        let across = [[0.999_999, 0.0, 0.0], [1.000_001, 0.0, 0.0]];
        assert_eq!(clusters_within(&across, 1e-5), vec![0, 0]);
        assert_eq!(clusters_within(&across, 1e-7), vec![0, 1]);
    }
}
