//! Cumulative error curves: the fraction of ground-truth points whose error
//! is at most each threshold.

/// A cumulative error curve: `fraction[i]` of the points have an error
/// `<= thresholds[i]` (same units as the errors: x100 of sqrt(area)).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CumulativeCurve {
    /// Ascending thresholds.
    pub thresholds: Vec<f64>,
    /// In `[0, 1]`, non-decreasing.
    pub fraction: Vec<f64>,
}

/// `n_steps + 1` evenly spaced thresholds `0, max/n_steps, ..., max`.
pub fn default_thresholds(max: f64, n_steps: usize) -> Vec<f64> {
    let n = n_steps.max(1);
    (0..=n).map(|i| max * i as f64 / n as f64).collect()
}

/// The curve of `errors` at `thresholds` (sorted ascending here if not
/// already). A NaN error counts as above every threshold. O(n log n).
pub fn cumulative_curve(errors: &[f64], thresholds: &[f64]) -> CumulativeCurve {
    let mut sorted: Vec<f64> = errors.iter().copied().filter(|e| !e.is_nan()).collect();
    sorted.sort_by(f64::total_cmp);
    let mut thresholds = thresholds.to_vec();
    thresholds.sort_by(f64::total_cmp);
    let n = errors.len().max(1) as f64;
    let fraction = thresholds
        .iter()
        .map(|&t| sorted.partition_point(|&e| e <= t) as f64 / n)
        .collect();
    CumulativeCurve {
        thresholds,
        fraction,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_points_at_or_below_each_threshold() {
        let curve = cumulative_curve(&[0.0, 1.0, 1.0, 3.0], &[2.0, 0.0, 1.0, 5.0]);
        assert_eq!(curve.thresholds, vec![0.0, 1.0, 2.0, 5.0]);
        assert_eq!(curve.fraction, vec![0.25, 0.75, 0.75, 1.0]);
        let t = default_thresholds(10.0, 4);
        assert_eq!(t, vec![0.0, 2.5, 5.0, 7.5, 10.0]);
    }
}
