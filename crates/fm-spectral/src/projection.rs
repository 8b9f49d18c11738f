//! Projection of points onto the triangles of a mesh, in 3-D
//! ([`project_to_mesh`]) or in a spectral embedding of any dimension
//! ([`precise_map_from_embeddings`], the "precise" vertex-to-point map of
//! Ezuz & Ben-Chen 2017 as pyFM's `project_pc_to_triangles`).
//!
//! Both exact searches rest on one bound (Ezuz & Ben-Chen, pyFM): every
//! point of triangle f is within `lmax_f` (its longest edge) of each of its
//! vertices, so `dist(q, f) >= dmin_f - lmax_f` with `dmin_f` the distance
//! from q to the nearest vertex of f. With `best` the distance to any
//! triangle already projected on (e.g. around the nearest vertex), only
//! triangles with `dmin_f - lmax_f <= best` can do better, and all of them
//! have a vertex v within `best + reach_v` of q (`reach_v` the longest edge
//! around v): a radius query finds them (a kd-tree in 3-D; in an embedding
//! the GEMM pass of [`crate::knn`], whose rigorous lower bounds of the vertex
//! distances also serve as `dmin_f`, so only the surviving triangles cost
//! O(d)). The tests keep a relative margin for rounding, so the returned
//! triangle attains the minimum distance up to the rounding of the
//! projection itself; ties go to the smallest face index.

use crate::knn::{
    check_embeddings, nearest_neighbors_with, squared_distance, within_reach, KnnOptions, RowMatrix,
};
use crate::maps::PrecisePointMap;
use crate::SpectralError;
use fm_mesh::TriMesh;
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::SquaredEuclidean;
use ndarray::ArrayView2;
use rayon::prelude::*;

/// Relative slack of the pruning tests (rounding of the distances).
const PRUNE_SLACK: f64 = 1e-9;

/// The closest point to `point` on the triangle `(a, b, c)`, all of the same
/// dimension d (any d >= 1): its barycentric weights `[w_a, w_b, w_c]`
/// (nonnegative, sum 1) and its squared distance to `point`.
///
/// A convex quadratic in the two free weights: the unconstrained minimizer
/// if it lies inside the triangle, else the best of the three edges.
/// Degenerate (zero-area) triangles reduce to their edges, which is exact.
pub fn project_point_to_triangle(
    point: &[f64],
    a: &[f64],
    b: &[f64],
    c: &[f64],
) -> ([f64; 3], f64) {
    let mut e0_e0 = 0.0;
    let mut e0_e1 = 0.0;
    let mut e1_e1 = 0.0;
    let mut e0_r = 0.0;
    let mut e1_r = 0.0;
    for k in 0..point.len() {
        let e0 = b[k] - a[k];
        let e1 = c[k] - a[k];
        let r = point[k] - a[k];
        e0_e0 += e0 * e0;
        e0_e1 += e0 * e1;
        e1_e1 += e1 * e1;
        e0_r += e0 * r;
        e1_r += e1 * r;
    }
    let det = e0_e0 * e1_e1 - e0_e1 * e0_e1;
    let mut best: Option<([f64; 3], f64)> = None;
    if det > 0.0 {
        let s = (e1_e1 * e0_r - e0_e1 * e1_r) / det;
        let t = (e0_e0 * e1_r - e0_e1 * e0_r) / det;
        if s >= 0.0 && t >= 0.0 && s + t <= 1.0 {
            let w = [1.0 - s - t, s, t];
            let dist = residual(point, a, b, c, w);
            // Well-conditioned: the interior solution is the answer.
            if det > 1e-10 * e0_e0 * e1_e1 {
                return (w, dist);
            }
            best = Some((w, dist));
        }
    }
    let edges = [(a, b, [0usize, 1usize]), (a, c, [0, 2]), (b, c, [1, 2])];
    for (p, q, slots) in edges {
        let t = segment_parameter(point, p, q);
        let mut w = [0.0; 3];
        w[slots[0]] = 1.0 - t;
        w[slots[1]] = t;
        let dist = residual(point, a, b, c, w);
        if best.is_none_or(|(_, d)| dist < d) {
            best = Some((w, dist));
        }
    }
    best.expect("three edges were evaluated")
}

/// The parameter in [0, 1] of the point of segment pq closest to `point`.
fn segment_parameter(point: &[f64], p: &[f64], q: &[f64]) -> f64 {
    let mut len_sq = 0.0;
    let mut along = 0.0;
    for k in 0..point.len() {
        let e = q[k] - p[k];
        len_sq += e * e;
        along += e * (point[k] - p[k]);
    }
    if len_sq > 0.0 {
        (along / len_sq).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// `||point - (w0 a + w1 b + w2 c)||^2`, computed directly.
fn residual(point: &[f64], a: &[f64], b: &[f64], c: &[f64], w: [f64; 3]) -> f64 {
    let mut acc = 0.0;
    for k in 0..point.len() {
        let diff = point[k] - (w[0] * a[k] + w[1] * b[k] + w[2] * c[k]);
        acc += diff * diff;
    }
    acc
}

/// Vertex coordinates, row-major n x d.
struct Coords<'a> {
    data: &'a [f64],
    d: usize,
}

impl Coords<'_> {
    #[inline]
    fn row(&self, v: usize) -> &[f64] {
        &self.data[v * self.d..(v + 1) * self.d]
    }
}

/// The faces around each vertex (CSR), and the longest edge of each face.
struct FaceIndex {
    offsets: Vec<usize>,
    faces_of_vertex: Vec<usize>,
    lmax: Vec<f64>,
    lmax_global: f64,
    /// Per vertex the longest edge of the faces around it (0 if none).
    reach: Vec<f64>,
}

impl FaceIndex {
    fn new(n_vertices: usize, faces: &[[usize; 3]], coords: &Coords<'_>) -> Self {
        let mut counts = vec![0usize; n_vertices + 1];
        for f in faces {
            for &v in f {
                counts[v + 1] += 1;
            }
        }
        for i in 0..n_vertices {
            counts[i + 1] += counts[i];
        }
        let offsets = counts.clone();
        let mut fill = counts;
        let mut faces_of_vertex = vec![0usize; offsets[n_vertices]];
        for (fi, f) in faces.iter().enumerate() {
            for &v in f {
                faces_of_vertex[fill[v]] = fi;
                fill[v] += 1;
            }
        }
        let lmax: Vec<f64> = faces
            .iter()
            .map(|&[a, b, c]| {
                let (pa, pb, pc) = (coords.row(a), coords.row(b), coords.row(c));
                squared_distance(pa, pb)
                    .max(squared_distance(pb, pc))
                    .max(squared_distance(pc, pa))
                    .sqrt()
            })
            .collect();
        let lmax_global = lmax.iter().fold(0.0f64, |m, &l| m.max(l));
        let mut reach = vec![0.0f64; n_vertices];
        for (f, &l) in faces.iter().zip(&lmax) {
            for &v in f {
                reach[v] = reach[v].max(l);
            }
        }
        FaceIndex {
            offsets,
            faces_of_vertex,
            lmax,
            lmax_global,
            reach,
        }
    }

    fn faces_around(&self, v: usize) -> &[usize] {
        &self.faces_of_vertex[self.offsets[v]..self.offsets[v + 1]]
    }

    fn is_referenced(&self, v: usize) -> bool {
        self.offsets[v + 1] > self.offsets[v]
    }
}

/// The best projection so far: (squared distance, face, weights).
type Best = (f64, usize, [f64; 3]);

fn consider(best: &mut Option<Best>, dist: f64, face: usize, w: [f64; 3]) {
    let better = match best {
        None => true,
        Some((d, f, _)) => dist < *d || (dist == *d && face < *f),
    };
    if better {
        *best = Some((dist, face, w));
    }
}

fn project_on_face(
    point: &[f64],
    faces: &[[usize; 3]],
    face: usize,
    coords: &Coords<'_>,
) -> ([f64; 3], f64) {
    let [a, b, c] = faces[face];
    project_point_to_triangle(point, coords.row(a), coords.row(b), coords.row(c))
}

/// Refine `best` (from the seed ring) over the faces incident to the
/// vertices `near`: (vertex, lower bound of its squared distance to
/// `point`), a superset of the vertices within `sqrt(best) + lmax_f` of the
/// point for some incident face f. Only faces the `dmin_f - lmax_f` bound
/// cannot exclude are projected on. `scratch` has one entry per vertex, all
/// infinite, and is left so.
fn refine_exact(
    point: &[f64],
    faces: &[[usize; 3]],
    index: &FaceIndex,
    coords: &Coords<'_>,
    near: &[(u32, f64)],
    scratch: &mut [f64],
    mut best: Option<Best>,
) -> Option<Best> {
    let Some((seed_dist, _, _)) = best else {
        return best;
    };
    let bound = seed_dist.sqrt() * (1.0 + PRUNE_SLACK) + f64::MIN_POSITIVE;
    for &(v, lower) in near {
        scratch[v as usize] = lower;
    }
    let mut candidates: Vec<usize> = near
        .iter()
        .flat_map(|&(v, _)| index.faces_around(v as usize).iter().copied())
        .collect();
    candidates.sort_unstable();
    candidates.dedup();
    for face in candidates {
        // Vertices outside `near` are too far to let their faces pass.
        let dmin_lower = faces[face]
            .iter()
            .map(|&v| scratch[v])
            .fold(f64::INFINITY, f64::min)
            .sqrt();
        if dmin_lower * (1.0 - PRUNE_SLACK) - index.lmax[face] > bound {
            continue;
        }
        let (w, dist) = project_on_face(point, faces, face, coords);
        consider(&mut best, dist, face, w);
    }
    for &(v, _) in near {
        scratch[v as usize] = f64::INFINITY;
    }
    best
}

fn seed_ring(
    point: &[f64],
    faces: &[[usize; 3]],
    index: &FaceIndex,
    coords: &Coords<'_>,
    seed: usize,
) -> Option<Best> {
    let mut best = None;
    for &face in index.faces_around(seed) {
        let (w, dist) = project_on_face(point, faces, face, coords);
        consider(&mut best, dist, face, w);
    }
    best
}

/// The squared radius that holds every vertex of a face that may beat
/// `best_sq`: `(sqrt(best) + lmax_global)^2`, widened for rounding.
fn search_radius_sq(best_sq: f64, lmax_global: f64) -> f64 {
    let r = best_sq.sqrt() + lmax_global;
    r * r * (1.0 + 4.0 * PRUNE_SLACK) + f64::MIN_POSITIVE
}

fn to_precise(faces: &[[usize; 3]], bests: Vec<Best>) -> PrecisePointMap {
    let (faces_vertices, weights) = bests
        .into_iter()
        .map(|(_, face, w)| (faces[face], w))
        .unzip();
    PrecisePointMap {
        faces_vertices,
        weights,
    }
}

/// For each row of `points` (m x 3) the closest point on the triangles of
/// `mesh_1`: an m-row [`PrecisePointMap`] (the triangle's vertices of S1 and
/// barycentric weights). Exact (see the module doc): nearest referenced
/// vertex by a kd-tree, its faces give an upper bound, a radius query
/// gathers every face that may do better. Ties go to the smallest face id.
///
/// Errors: `points` not m x 3, non-finite coordinates.
pub fn project_to_mesh(
    mesh_1: &TriMesh,
    points: ArrayView2<'_, f64>,
) -> Result<PrecisePointMap, SpectralError> {
    if points.ncols() != 3 {
        return Err(SpectralError::ShapeMismatch(format!(
            "project_to_mesh: points must be m x 3, got {} columns",
            points.ncols()
        )));
    }
    if let Some(((row, col), v)) = points.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(SpectralError::Numerical(format!(
            "project_to_mesh: points[{row}, {col}] is {v}"
        )));
    }
    let vertices = mesh_1.vertices();
    let faces = mesh_1.faces();
    let coords = Coords {
        data: vertices.as_flattened(),
        d: 3,
    };
    let index = FaceIndex::new(vertices.len(), faces, &coords);
    // Only vertices on a triangle bound the distance to the surface.
    let referenced: Vec<usize> = (0..vertices.len())
        .filter(|&v| index.is_referenced(v))
        .collect();
    let ref_points: Vec<[f64; 3]> = referenced.iter().map(|&v| vertices[v]).collect();
    let tree: ImmutableKdTree<f64, u32, 3, 32> = ImmutableKdTree::new_from_slice(&ref_points);
    let queries: Vec<[f64; 3]> = points
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect();
    let bests: Vec<Best> = queries
        .par_iter()
        .map_init(
            || vec![f64::INFINITY; vertices.len()],
            |scratch, q| {
                let seed = referenced[tree.nearest_one::<SquaredEuclidean>(q).item as usize];
                let best = seed_ring(q, faces, &index, &coords, seed);
                let radius =
                    search_radius_sq(best.map_or(f64::INFINITY, |b| b.0), index.lmax_global);
                let near: Vec<(u32, f64)> = tree
                    .within_unsorted::<SquaredEuclidean>(q, radius)
                    .into_iter()
                    .map(|nb| (referenced[nb.item as usize] as u32, nb.distance))
                    .collect();
                refine_exact(q, faces, &index, &coords, &near, scratch, best)
                    .expect("a referenced seed vertex has at least one face")
            },
        )
        .collect();
    Ok(to_precise(faces, bests))
}

/// Which triangles [`precise_map_from_embeddings`] searches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaceSearch {
    /// Every triangle that may hold the closest point (pyFM's
    /// `project_pc_to_triangles`): exact, costlier (a radius query and a
    /// bound test per face near each query).
    Exact,
    /// Only the triangles around the seed vertex of each row (its nearest
    /// vertex unless a p2p is given): fast, not exact.
    OneRing,
}

/// Options of [`precise_map_from_embeddings`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PreciseOptions {
    /// Which triangles to search.
    pub search: FaceSearch,
    /// Options of the nearest-vertex search that seeds the projection.
    pub knn: KnnOptions,
}

impl Default for PreciseOptions {
    fn default() -> Self {
        PreciseOptions {
            search: FaceSearch::Exact,
            knn: KnnOptions::default(),
        }
    }
}

/// Queries processed per round of the exact search (bounds the memory of
/// the radius candidates).
const EXACT_CHUNK_ROWS: usize = 1024;

/// The precise map from embeddings: for each row j of `emb_2` (n2 x d) the
/// point of the triangles `faces_1` of S1, embedded by `emb_1` (n1 x d),
/// nearest to `emb_2[j]`, i.e. barycentric weights `w` on a face minimizing
/// `||emb_2[j] - sum_k w_k emb_1[v_k]||`. Returns n2 rows (vertex of S2 ->
/// point on S1).
///
/// `p2p_21` (optional, n2 entries) seeds the search with a vertex of S1 per
/// row (e.g. the nearest-neighbour map just computed); without it, or where
/// it names a vertex on no face, the nearest vertex on a face is used.
///
/// Errors: shape mismatches, empty `faces_1`, face or map ids `>= n1`,
/// non-finite values.
pub fn precise_map_from_embeddings(
    emb_1: ArrayView2<'_, f64>,
    faces_1: &[[usize; 3]],
    emb_2: ArrayView2<'_, f64>,
    p2p_21: Option<&[usize]>,
    options: &PreciseOptions,
) -> Result<PrecisePointMap, SpectralError> {
    check_embeddings(&emb_1, &emb_2, "precise_map_from_embeddings")?;
    let n1 = emb_1.nrows();
    let n2 = emb_2.nrows();
    if faces_1.is_empty() {
        return Err(SpectralError::InvalidSize(
            "precise_map_from_embeddings: faces_1 is empty".into(),
        ));
    }
    for (fi, f) in faces_1.iter().enumerate() {
        if let Some(&index) = f.iter().find(|&&v| v >= n1) {
            return Err(SpectralError::IndexOutOfRange {
                what: format!("precise_map_from_embeddings: faces_1 (face {fi})"),
                index,
                n_vertices: n1,
            });
        }
    }
    if let Some(p2p) = p2p_21 {
        fm_mesh::vertex_map::check_map("precise_map_from_embeddings: p2p_21", p2p, n2, n1)?;
    }
    let rows_1 = RowMatrix::from_view(&emb_1);
    let rows_2 = RowMatrix::from_view(&emb_2);
    let coords = Coords {
        data: &rows_1.data,
        d: rows_1.ncols,
    };
    let index = FaceIndex::new(n1, faces_1, &coords);
    let seeds = seed_vertices(&emb_1, &emb_2, &index, p2p_21, &options.knn)?;

    let mut bests: Vec<Best> = Vec::with_capacity(n2);
    for chunk_start in (0..n2).step_by(EXACT_CHUNK_ROWS) {
        let chunk = chunk_start..(chunk_start + EXACT_CHUNK_ROWS).min(n2);
        let ring: Vec<Option<Best>> = chunk
            .clone()
            .into_par_iter()
            .map(|j| seed_ring(rows_2.row(j), faces_1, &index, &coords, seeds[j]))
            .collect();
        if options.search == FaceSearch::OneRing {
            bests.extend(ring.into_iter().map(|b| b.expect("seeds lie on faces")));
            continue;
        }
        let chunk_rows = RowMatrix {
            data: rows_2.data[chunk.start * rows_2.ncols..chunk.end * rows_2.ncols].to_vec(),
            nrows: chunk.len(),
            ncols: rows_2.ncols,
        };
        // Distances (not squared) with a relative margin for rounding.
        let reach_of_query: Vec<f64> = ring
            .iter()
            .map(|b| b.map_or(f64::INFINITY, |b| b.0.sqrt() * (1.0 + 2.0 * PRUNE_SLACK)))
            .collect();
        let reach_of_row: Vec<f64> = index
            .reach
            .iter()
            .map(|r| r * (1.0 + 2.0 * PRUNE_SLACK))
            .collect();
        let near = within_reach(&rows_1, &chunk_rows, &reach_of_query, &reach_of_row);
        let refined: Vec<Best> = ring
            .into_par_iter()
            .zip(near.par_iter())
            .enumerate()
            .map_init(
                || vec![f64::INFINITY; n1],
                |scratch, (local, (best, near))| {
                    refine_exact(
                        chunk_rows.row(local),
                        faces_1,
                        &index,
                        &coords,
                        near,
                        scratch,
                        best,
                    )
                    .expect("seeds lie on faces")
                },
            )
            .collect();
        bests.extend(refined);
    }
    Ok(to_precise(faces_1, bests))
}

/// A vertex on at least one face for every row of `emb_2`: the given p2p
/// where it is on a face, else the nearest such vertex.
fn seed_vertices(
    emb_1: &ArrayView2<'_, f64>,
    emb_2: &ArrayView2<'_, f64>,
    index: &FaceIndex,
    p2p_21: Option<&[usize]>,
    knn: &KnnOptions,
) -> Result<Vec<usize>, SpectralError> {
    if let Some(p2p) = p2p_21 {
        if p2p.iter().all(|&v| index.is_referenced(v)) {
            return Ok(p2p.to_vec());
        }
    }
    let referenced: Vec<usize> = (0..emb_1.nrows())
        .filter(|&v| index.is_referenced(v))
        .collect();
    let nearest = if referenced.len() == emb_1.nrows() {
        nearest_neighbors_with(emb_1.view(), emb_2.view(), knn)?
    } else {
        let sub = emb_1.select(ndarray::Axis(0), &referenced);
        nearest_neighbors_with(sub.view(), emb_2.view(), knn)?
            .into_iter()
            .map(|i| referenced[i])
            .collect()
    };
    Ok(match p2p_21 {
        Some(p2p) => p2p
            .iter()
            .zip(nearest)
            .map(|(&given, near)| {
                if index.is_referenced(given) {
                    given
                } else {
                    near
                }
            })
            .collect(),
        None => nearest,
    })
}
