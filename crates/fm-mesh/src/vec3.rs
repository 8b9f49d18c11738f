//! Arithmetic on 3-vectors `[f64; 3]` (positions, edges, normals), defined
//! once for the workspace.
//!
//! Plain functions on arrays rather than a vector type: mesh positions are
//! `[f64; 3]` everywhere ([`crate::TriMesh::vertices`]), so no conversion is
//! needed. Each function evaluates its formula in the order written in its
//! documentation (e.g. `dot = a0 b0 + a1 b1 + a2 b2`, left to right), so
//! replacing an inline formula by a call keeps the same bits.

/// `a + b`.
#[inline]
pub fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a - b`.
#[inline]
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `s a`.
#[inline]
pub fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [s * a[0], s * a[1], s * a[2]]
}

/// `a . b = a0 b0 + a1 b1 + a2 b2`.
#[inline]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a x b = (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0)`.
#[inline]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `|a|^2 = a . a`.
#[inline]
pub fn norm_squared(a: [f64; 3]) -> f64 {
    dot(a, a)
}

/// `|a| = sqrt(a . a)`.
#[inline]
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// `|a - b|^2`.
#[inline]
pub fn distance_squared(a: [f64; 3], b: [f64; 3]) -> f64 {
    norm_squared(sub(a, b))
}

/// `|a - b|`.
#[inline]
pub fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    norm(sub(a, b))
}

/// `a / |a|` (each entry divided by the length), or `None` when the length
/// is zero or not finite.
#[inline]
pub fn normalized(a: [f64; 3]) -> Option<[f64; 3]> {
    let l = norm(a);
    (l > 0.0 && l.is_finite()).then(|| a.map(|x| x / l))
}

#[cfg(test)]
mod tests {
    use super::*;

    // Dyadic entries: sums and differences are exact.
    const A: [f64; 3] = [0.25, -1.5, 2.5];
    const B: [f64; 3] = [1.125, 0.375, -0.75];

    #[test]
    fn cross_is_orthogonal_antisymmetric_and_follows_the_right_hand_rule() {
        let c = cross(A, B);
        assert!(dot(c, A).abs() < 1e-14 && dot(c, B).abs() < 1e-14);
        assert_eq!(cross(B, A), scale(c, -1.0));
        assert_eq!(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        // Lagrange's identity: |a x b|^2 + (a . b)^2 = |a|^2 |b|^2.
        let lhs = norm_squared(c) + dot(A, B).powi(2);
        assert!((lhs - norm_squared(A) * norm_squared(B)).abs() < 1e-12);
    }

    #[test]
    fn sums_differences_and_lengths_agree() {
        assert_eq!(sub(add(A, B), B), A);
        assert_eq!(add(A, scale(A, 1.0)), scale(A, 2.0));
        assert_eq!(norm([3.0, 4.0, 12.0]), 13.0);
        assert_eq!(distance(A, B), norm(sub(B, A)));
        assert_eq!(distance_squared(A, A), 0.0);
        assert!((norm(A).powi(2) - norm_squared(A)).abs() < 1e-14);
    }

    #[test]
    fn normalized_vectors_have_unit_length_and_zero_has_none() {
        let u = normalized(A).unwrap();
        assert!((norm(u) - 1.0).abs() < 1e-15);
        assert!(dot(u, A) > 0.0 && norm(cross(u, A)) < 1e-14);
        assert_eq!(normalized([0.0; 3]), None);
        assert_eq!(normalized([f64::NAN, 0.0, 0.0]), None);
        assert_eq!(normalized([f64::INFINITY, 0.0, 0.0]), None);
    }
}
