//! Conformal distortion: how far a map is from preserving angles, per
//! source triangle.
//!
//! A vertex-to-vertex map sends SRC face `(a, b, c)` to the TGT triangle
//! `(T(a), T(b), T(c))`; the linear map `J` (3 x 2) taking the first to the
//! second has singular values `sigma_max >= sigma_min`, and `sigma_max /
//! sigma_min` is 1 exactly when `J` is a similarity. Faces whose image has
//! (almost) no area are "collapsed": `J` is singular there and the ratio is
//! undefined, so they are left out of the mean and counted apart.

use crate::EvalError;
use fm_mesh::vec3::{cross, dot, norm, sub};
use fm_spectral::Shape;

/// A SRC face is collapsed when `area(image) <= COLLAPSE_THRESHOLD *
/// area(face)`, i.e. `sigma_max * sigma_min <= 1e-10`.
///
/// The reference (`shared/reference/cases.json`, `conf_degenerate_count`)
/// leaves out exactly the faces whose image has zero area up to rounding:
/// on its 24 maps, the collapsed faces have image areas of 0 (to rounding)
/// and the smallest image kept is 9.7e-7 times its face's area. Any
/// threshold in between gives its counts; this one sits well inside.
pub const COLLAPSE_THRESHOLD: f64 = 1e-10;

/// Conformal distortion of a map, over SRC faces.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ConformalStats {
    /// Mean of `sigma_max / sigma_min` weighted by SRC face area, over the
    /// faces not collapsed (>= 1; NaN if every face collapses).
    pub mean: f64,
    /// Unweighted median of `sigma_max / sigma_min` over those faces (the
    /// mean of the two middle values for an even count).
    pub median: f64,
    /// Area-weighted mean of the MIPS energy `(K + 1/K) / 2` over the same
    /// faces, `K = sigma_max / sigma_min`.
    pub mips_mean: f64,
    /// SRC area of the collapsed faces / total SRC area, in `[0, 1]`.
    pub collapsed_area_fraction: f64,
    /// Number of collapsed faces.
    pub n_collapsed: usize,
    /// Number of SRC faces with positive area (the others are skipped).
    pub n_faces: usize,
}

/// Conformal distortion of `p2p_12` (n_src entries, a TGT vertex for each
/// SRC vertex) over the faces of the processed SRC mesh, images at the
/// processed TGT positions. Scale- and rigid-motion-invariant on both sides.
pub fn conformal_distortion(
    src: &Shape,
    tgt: &Shape,
    p2p_12: &[usize],
) -> Result<ConformalStats, EvalError> {
    super::check_p2p_12(src, tgt, p2p_12)?;
    let x_src = src.mesh().vertices();
    let x_tgt = tgt.mesh().vertices();
    let mut ratios = Vec::with_capacity(src.mesh().n_faces());
    let (mut sum_k, mut sum_mips, mut kept_area) = (0.0, 0.0, 0.0);
    let (mut collapsed_area, mut total_area) = (0.0, 0.0);
    let (mut n_collapsed, mut n_faces) = (0, 0);
    for &[a, b, c] in src.mesh().faces() {
        let face = [x_src[a], x_src[b], x_src[c]];
        let image = [x_tgt[p2p_12[a]], x_tgt[p2p_12[b]], x_tgt[p2p_12[c]]];
        let Some(d) = face_distortion(face, image) else {
            continue;
        };
        n_faces += 1;
        total_area += d.area;
        if d.det <= COLLAPSE_THRESHOLD {
            n_collapsed += 1;
            collapsed_area += d.area;
            continue;
        }
        let ratio = d.sigma_max_sq / d.det;
        ratios.push(ratio);
        sum_k += d.area * ratio;
        sum_mips += d.area * d.trace / (2.0 * d.det);
        kept_area += d.area;
    }
    Ok(ConformalStats {
        mean: sum_k / kept_area,
        median: median(&mut ratios),
        mips_mean: sum_mips / kept_area,
        collapsed_area_fraction: if total_area > 0.0 {
            collapsed_area / total_area
        } else {
            f64::NAN
        },
        n_collapsed,
        n_faces,
    })
}

/// What one face contributes.
struct FaceDistortion {
    /// Area of the SRC face.
    area: f64,
    /// `|det J| = sigma_max * sigma_min = area(image) / area(face)`.
    det: f64,
    /// `tr(J^T J) = sigma_max^2 + sigma_min^2`.
    trace: f64,
    sigma_max_sq: f64,
}

/// `None` for a SRC face of zero area (no linear map is defined from it).
///
/// Both triangles are laid out in their own planes with the first edge on
/// the x axis, which makes `J` the 2 x 2 upper-triangular `[[a, b], [0, d]]`;
/// then `sigma_max -+ sigma_min = sqrt((a -+ d)^2 + b^2)` without the
/// cancellation of the eigenvalues of `J^T J` near a similarity.
fn face_distortion(face: [[f64; 3]; 3], image: [[f64; 3]; 3]) -> Option<FaceDistortion> {
    let (l1, u, v) = planar_layout(sub(face[1], face[0]), sub(face[2], face[0]))?;
    let f1 = sub(image[1], image[0]);
    let f2 = sub(image[2], image[0]);
    let area = 0.5 * l1 * v;
    // |det J| from the areas stays exact for flat images.
    let det = norm(cross(f1, f2)) / (l1 * v);
    let Some((m1, mu, mv)) = planar_layout(f1, f2).filter(|_| det > COLLAPSE_THRESHOLD) else {
        return Some(FaceDistortion {
            area,
            det,
            trace: f64::NAN,
            sigma_max_sq: f64::NAN,
        });
    };
    // J [l1 u; 0 v] = [m1 mu; 0 mv].
    let (a, d) = (m1 / l1, mv / v);
    let b = (mu - a * u) / v;
    let sum = ((a + d).powi(2) + b * b).sqrt();
    let difference = ((a - d).powi(2) + b * b).sqrt();
    let sigma_max = 0.5 * (sum + difference);
    Some(FaceDistortion {
        area,
        det,
        trace: a * a + b * b + d * d,
        sigma_max_sq: sigma_max * sigma_max,
    })
}

/// A triangle with edges `e1`, `e2` from its first corner, in its own
/// plane: `e1 -> (l1, 0)`, `e2 -> (u, v)` with `v >= 0`. `None` when it has
/// no area.
fn planar_layout(e1: [f64; 3], e2: [f64; 3]) -> Option<(f64, f64, f64)> {
    let l1 = norm(e1);
    let double_area = norm(cross(e1, e2));
    if !(l1 > 0.0 && double_area > 0.0 && double_area.is_finite()) {
        return None;
    }
    let u = dot(e2, e1) / l1;
    Some((l1, u, double_area / l1))
}

fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRI: [[f64; 3]; 3] = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.5, 1.5, 0.0]];

    #[test]
    fn similarity_has_ratio_one_and_stretch_has_its_ratio() {
        // Rotate about z by 0.7 rad and scale by 3: a similarity.
        let (c, s) = (0.7f64.cos(), 0.7f64.sin());
        let sim = TRI.map(|p| {
            [
                3.0 * (c * p[0] - s * p[1]),
                3.0 * (s * p[0] + c * p[1]),
                0.0,
            ]
        });
        let d = face_distortion(TRI, sim).unwrap();
        assert!((d.sigma_max_sq / d.det - 1.0).abs() < 1e-12);
        // Stretch x by 4: singular values 4 and 1.
        let stretched = TRI.map(|p| [4.0 * p[0], p[1], p[2]]);
        let d = face_distortion(TRI, stretched).unwrap();
        assert!((d.sigma_max_sq / d.det - 4.0).abs() < 1e-12);
        assert!((d.det - 4.0).abs() < 1e-12);
    }

    #[test]
    fn flat_images_are_detected_and_zero_faces_skipped() {
        let flat = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
        assert!(face_distortion(TRI, flat).unwrap().det <= COLLAPSE_THRESHOLD);
        let point = [[1.0, 2.0, 3.0]; 3];
        assert_eq!(face_distortion(TRI, point).unwrap().det, 0.0);
        assert!(face_distortion(flat, TRI).is_none());
    }

    #[test]
    fn median_of_even_count_averages_the_middle() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0, 10.0]), 2.5);
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert!(median(&mut []).is_nan());
    }
}
