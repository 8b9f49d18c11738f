//! Signals a user can check without ground truth: does the map keep the
//! surface's orientation, does it cover the target, does it come back to
//! where it started, does it collapse?
//!
//! - **orientation score** in `[-1, 1]`: each source face `(a, b, c)` is
//!   sent to the triangle of its vertices' images on the target; the sign of
//!   that triangle's normal against the target's vertex normals there says
//!   whether the face kept its orientation. The area-weighted mean of the
//!   signs over non-collapsed faces is +1 for an orientation-preserving map,
//!   -1 for a mirror image, near 0 for noise. Each mesh's winding is
//!   normalized by its outward sign
//!   (`fm_spectral::orientation::outward_sign`), so meshes wound inward give
//!   the same score.
//! - **collapsed fraction**: source area whose faces lose a vertex (two
//!   corners sent to one target vertex).
//! - **coverage**: target area (lumped vertex areas) hit, each direction.
//! - **round trip**: area-weighted mean Euclidean distance between a source
//!   vertex and its image under `p2p_21 o p2p_12`, x100 on the unit-area
//!   shape (the Euclidean stand-in of the bijectivity metric: cheap, and a
//!   lower bound of the geodesic one).
//!
//! [`assess`] computes them and the [`Confidence::warnings`] a user should
//! read: a map that looks mirrored or collapsed.

use crate::MatchError;
use fm_mesh::geometry::{face_areas, face_normals};
use fm_mesh::vertex_map::check_map;
use fm_spectral::orientation::outward_sign;
use fm_spectral::Shape;

/// Below this orientation score a map is reported as mirrored.
pub const MIRRORED_BELOW: f64 = 0.0;
/// Below this coverage (either direction, fraction of area) a map is
/// reported as collapsed.
pub const COLLAPSED_COVERAGE_BELOW: f64 = 0.2;

/// The ground-truth-free signals of a pair of maps (see the module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Confidence {
    /// Orientation score of `p2p_12` in `[-1, 1]` (+1: orientation kept).
    pub orientation_score: f64,
    /// Orientation score of `p2p_21`.
    pub orientation_score_21: f64,
    /// Source area in faces that `p2p_12` collapses, in `[0, 1]`.
    pub collapsed_fraction: f64,
    /// Target area hit by `p2p_12`, in `[0, 1]`.
    pub coverage_12: f64,
    /// Source area hit by `p2p_21`, in `[0, 1]`.
    pub coverage_21: f64,
    /// Mean `|x - X_1[p2p_21[p2p_12[x]]]|` over source vertices
    /// (area-weighted), x100 on the unit-area shape.
    pub round_trip: f64,
    /// What looks wrong, in words (empty when nothing does).
    pub warnings: Vec<String>,
}

/// The orientation score of `p2p_ab` (n_a entries into b) and the fraction
/// of a's area it collapses.
pub fn orientation_score(
    shape_a: &Shape,
    shape_b: &Shape,
    p2p_ab: &[usize],
) -> Result<(f64, f64), MatchError> {
    check_map("map", p2p_ab, shape_a.n_vertices(), shape_b.n_vertices())?;
    let (mesh_a, mesh_b) = (shape_a.mesh(), shape_b.mesh());
    let sign = outward_sign(mesh_a) * outward_sign(mesh_b);
    let vertex_normals_b = vertex_normals(mesh_b);
    let x_b = mesh_b.vertices();
    let (mut signed, mut kept, mut collapsed) = (0.0, 0.0, 0.0);
    for (face, area) in mesh_a.faces().iter().zip(face_areas(mesh_a)) {
        let [i, j, k] = face.map(|v| p2p_ab[v]);
        if i == j || j == k || i == k {
            collapsed += area;
            continue;
        }
        let u = sub(x_b[j], x_b[i]);
        let w = sub(x_b[k], x_b[i]);
        let n = cross(u, w);
        let reference = [0, 1, 2]
            .map(|d| vertex_normals_b[i][d] + vertex_normals_b[j][d] + vertex_normals_b[k][d]);
        let s = dot(n, reference);
        if s == 0.0 {
            continue;
        }
        signed += area * s.signum();
        kept += area;
    }
    let total = kept + collapsed;
    let score = if kept > 0.0 {
        sign * signed / kept
    } else {
        0.0
    };
    let collapsed_fraction = if total > 0.0 { collapsed / total } else { 0.0 };
    Ok((score, collapsed_fraction))
}

/// Every signal of the pair `(p2p_12, p2p_21)` (processed ids: n1 and n2
/// entries) and the warnings they raise.
pub fn assess(
    shape_1: &Shape,
    shape_2: &Shape,
    p2p_12: &[usize],
    p2p_21: &[usize],
) -> Result<Confidence, MatchError> {
    let (n1, n2) = (shape_1.n_vertices(), shape_2.n_vertices());
    check_map("p2p_12 (source to target)", p2p_12, n1, n2)?;
    check_map("p2p_21 (target to source)", p2p_21, n2, n1)?;
    let ((score_12, collapsed), (score_21, _)) = (
        orientation_score(shape_1, shape_2, p2p_12)?,
        orientation_score(shape_2, shape_1, p2p_21)?,
    );
    let coverage = |map: &[usize], target: &Shape| {
        let mut hit = vec![false; target.n_vertices()];
        map.iter().for_each(|&v| hit[v] = true);
        let mass = target.mass()?;
        let total: f64 = mass.iter().sum();
        let covered: f64 = hit
            .iter()
            .zip(mass)
            .filter(|(h, _)| **h)
            .map(|(_, a)| a)
            .sum();
        Ok::<f64, MatchError>(if total > 0.0 { covered / total } else { 0.0 })
    };
    let x_1 = shape_1.mesh().vertices();
    let mass_1 = shape_1.mass()?;
    let total_1: f64 = mass_1.iter().sum();
    let round_trip = 100.0
        * (0..n1)
            .map(|v| mass_1[v] * norm(sub(x_1[v], x_1[p2p_21[p2p_12[v]]])))
            .sum::<f64>()
        / total_1.max(f64::MIN_POSITIVE)
        / total_1.max(f64::MIN_POSITIVE).sqrt();
    let mut confidence = Confidence {
        orientation_score: score_12,
        orientation_score_21: score_21,
        collapsed_fraction: collapsed,
        coverage_12: coverage(p2p_12, shape_2)?,
        coverage_21: coverage(p2p_21, shape_1)?,
        round_trip,
        warnings: Vec::new(),
    };
    confidence.warnings = warnings(&confidence);
    Ok(confidence)
}

fn warnings(c: &Confidence) -> Vec<String> {
    let mut out = Vec::new();
    if c.orientation_score < MIRRORED_BELOW || c.orientation_score_21 < MIRRORED_BELOW {
        out.push(format!(
            "the map looks mirrored (orientation score {:.2} source -> target, {:.2} back; +1 \
             keeps the orientation, -1 is a mirror image): check it, e.g. with `fm render`; \
             with landmarks, check that left and right are not swapped",
            c.orientation_score, c.orientation_score_21
        ));
    }
    if c.coverage_12 < COLLAPSED_COVERAGE_BELOW || c.coverage_21 < COLLAPSED_COVERAGE_BELOW {
        out.push(format!(
            "the map looks collapsed: it hits {:.0}% of the target's area and the map back {:.0}% \
             of the source's; a good map covers most of both",
            100.0 * c.coverage_12,
            100.0 * c.coverage_21
        ));
    }
    out
}

/// Area-weighted vertex normals (sum of the adjacent faces' area times
/// unit normal; not normalized), #V by 3.
fn vertex_normals(mesh: &fm_mesh::TriMesh) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0; 3]; mesh.n_vertices()];
    for ((face, n), a) in mesh
        .faces()
        .iter()
        .zip(face_normals(mesh))
        .zip(face_areas(mesh))
    {
        for &v in face {
            for d in 0..3 {
                out[v][d] += a * n[d];
            }
        }
    }
    out
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
