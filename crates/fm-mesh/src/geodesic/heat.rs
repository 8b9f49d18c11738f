//! The heat method for geodesic distance (Crane, Weischedel & Wardetzky,
//! "Geodesics in heat", 2013), written against [`IntrinsicMesh`] so that it
//! runs on the mesh itself or on its intrinsic-Delaunay triangulation.
//!
//! For sources `S`: (1) flow heat for a short time `t`, one implicit Euler
//! step `(A + t W) u = delta_S`; (2) per face, the unit vector field
//! `G = grad u / |grad u|` (pointing *towards* the sources); (3) solve the
//! Poisson problem `W phi = div G`, whose solution grows away from the
//! sources; (4) subtract the value at the sources. `W` is the cotan
//! stiffness (positive semi-definite), `A` the lumped mass; both are
//! factored once by sparse Cholesky and reused by every solve.
//!
//! Gradients and divergences are intrinsic: each triangle is laid out in the
//! plane from its three edge lengths and the per-face field lives in that 2D
//! frame; the divergence at a vertex is the cotan formula
//! `1/2 sum_faces cot(theta_1) (e_1 . G) + cot(theta_2) (e_2 . G)`, with
//! `e_1, e_2` the face's edges leaving the vertex and `theta_1, theta_2` the
//! angles opposite them.

use super::{check_pairs, check_vertices, PairsBySource};
use crate::intrinsic_mesh::IntrinsicMesh;
use crate::laplacian::LaplacianKind;
use crate::linalg::{CholeskyPattern, SpdFactor};
use crate::{MeshError, TriMesh};
use rayon::prelude::*;
use std::collections::HashMap;

/// Right-hand sides solved together: each factor entry and each face's
/// operators are then loaded once per block instead of once per source
/// (about 4x faster than one at a time on 5K vertices). Capped so that a
/// block (two `#V x block` matrices per worker thread) stays within ~64 MB.
fn block_size(n_vertices: usize) -> usize {
    (4_000_000 / n_vertices.max(1)).clamp(1, 32)
}

/// Parameters of the heat method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeatOptions {
    /// Time step as a multiple of the squared mean edge length:
    /// `t = t_coef * h^2` (geometry-central / potpourri3d default 1.0).
    pub t_coef: f64,
    /// Work on the intrinsic-Delaunay triangulation (mollified by 1e-5 of the
    /// mean edge length) instead of the mesh itself, as potpourri3d's
    /// `MeshHeatMethodDistanceSolver(use_robust=True)` (the default). Robust
    /// to obtuse and sliver triangles and to non-manifold meshes.
    pub robust: bool,
}

impl Default for HeatOptions {
    fn default() -> Self {
        HeatOptions {
            t_coef: 1.0,
            robust: true,
        }
    }
}

/// Heat-method geodesic distances on one mesh, with both linear systems
/// factored once at construction.
///
/// Solves are independent of each other; batch calls
/// ([`Self::distances_from_each`], [`Self::distances_at`]) solve in blocks of
/// right-hand sides, in parallel over blocks.
///
/// The Poisson matrix `W` is singular (constants per connected component lie
/// in its kernel). Instead of shifting it (geometry-central uses
/// `W + 1e-6 I`, which perturbs the solution by about `1e-6 / lambda_1`), one
/// vertex per component is pinned to 0: its row and column are replaced by
/// the identity. The divergence sums to zero over each component, so the
/// pinned system has exactly the solutions of the singular one, up to the
/// per-component constant that step (4) removes anyway.
#[derive(Debug)]
pub struct HeatGeodesics {
    n_vertices: usize,
    time_step: f64,
    /// Per-face operators, vertex ids in the factorization order.
    faces: Vec<FaceOperators>,
    /// Connected component of each vertex, #V (through non-degenerate faces).
    component: Vec<usize>,
    n_components: usize,
    /// The pinned vertex of each component, in the factorization order.
    pinned: Vec<usize>,
    /// `A + t W`; it shares its pattern with the Poisson factor, and the
    /// unknowns of both are numbered in the pattern's fill-reducing order.
    heat_factor: SpdFactor,
    poisson_factor: SpdFactor,
}

/// What a face contributes to gradients and divergences, in its own 2D
/// layout (corner 0 at the origin, corner 1 on the positive x axis).
#[derive(Debug, Clone)]
struct FaceOperators {
    vertices: [usize; 3],
    /// `grad u = sum_k u_k gradient[k]`: the edge opposite corner `k`,
    /// rotated by 90 degrees, over twice the area.
    gradient: [[f64; 2]; 3],
    /// `div(G)` at corner `k` gets `divergence[k] . G` (times the number
    /// of identical copies of the face, which are merged).
    divergence: [[f64; 2]; 3],
}

impl HeatGeodesics {
    /// Factor the heat-method systems of `mesh` (#V vertices).
    ///
    /// The time step is `opts.t_coef` times the squared mean edge length, the
    /// mean taken over the edges of the triangulation the method runs on (as
    /// geometry-central does): the mesh's own edges, or with `opts.robust`
    /// the intrinsic-Delaunay edges.
    ///
    /// Errors: [`MeshError::InvalidArgument`] for a `t_coef` that is not
    /// positive; with `robust`, those of
    /// [`crate::laplacian::intrinsic::intrinsic_delaunay`]; and
    /// [`MeshError::Factorization`] if a system is not numerically positive
    /// definite (near-degenerate triangles without `robust`).
    pub fn new(mesh: &TriMesh, opts: &HeatOptions) -> Result<Self, MeshError> {
        if !(opts.t_coef.is_finite() && opts.t_coef > 0.0) {
            return Err(MeshError::InvalidArgument(format!(
                "heat method: t_coef must be a positive number, got {}",
                opts.t_coef
            )));
        }
        let (triangulation, mean_edge) = if opts.robust {
            let triangulation = robust_triangulation(mesh)?;
            // Each edge of the (closed) tufted cover lies in exactly two
            // faces, so the mean over face corners is the mean over edges.
            let mean_edge = triangulation.mean_edge_length();
            (triangulation, mean_edge)
        } else {
            let triangulation = IntrinsicMesh::from_mesh(mesh);
            let mean_edge = mean_distinct_edge_length(&triangulation);
            (triangulation, mean_edge)
        };
        Self::from_intrinsic(&triangulation, opts.t_coef * mean_edge * mean_edge)
    }

    /// Factor the heat-method systems of an intrinsic triangulation, with an
    /// explicit heat time step `time_step > 0` (squared length units).
    pub fn from_intrinsic(
        triangulation: &IntrinsicMesh,
        time_step: f64,
    ) -> Result<Self, MeshError> {
        let n = triangulation.n_vertices;
        if !(time_step.is_finite() && time_step > 0.0) {
            return Err(MeshError::InvalidArgument(format!(
                "heat method: the time step must be a positive number, got {time_step} \
                 (is the mesh degenerate, with zero mean edge length?)"
            )));
        }
        validate(triangulation)?;

        let mut faces = merged_face_operators(triangulation);
        let (component, n_components) = components(n, &faces);
        let mut pinned = vec![usize::MAX; n_components];
        for v in (0..n).rev() {
            pinned[component[v]] = v;
        }
        // Vertices on no non-degenerate face have no mass and no stiffness:
        // they are components of their own, kept invertible by a unit diagonal.
        let mut on_a_face = vec![false; n];
        for f in &faces {
            for &v in &f.vertices {
                on_a_face[v] = true;
            }
        }
        let mut is_pinned = vec![false; n];
        for &p in &pinned {
            is_pinned[p] = true;
        }

        let laplacian = triangulation.cotan_laplacian(LaplacianKind::Cotan);
        let stiffness = crate::linalg::csc(laplacian.stiffness);
        // The lower triangle of W (the factorization reads no other).
        let lower = stiffness
            .outer_iterator()
            .enumerate()
            .flat_map(|(col, column)| {
                column
                    .iter()
                    .filter(move |&(row, _)| row >= col)
                    .map(move |(row, &w)| (row, col, w))
                    .collect::<Vec<_>>()
            });
        let (pattern, stiffness) =
            CholeskyPattern::from_triplets("the heat-method pattern", n, lower)?;
        let mut heat_values = Vec::with_capacity(stiffness.len());
        let mut poisson_values = Vec::with_capacity(stiffness.len());
        for ((row, col), &w) in pattern.entries().zip(&stiffness) {
            let identity = if row == col { 1.0 } else { 0.0 };
            heat_values.push(if !on_a_face[row] || !on_a_face[col] {
                identity
            } else if row == col {
                laplacian.mass[row] + time_step * w
            } else {
                time_step * w
            });
            poisson_values.push(if is_pinned[row] || is_pinned[col] {
                identity
            } else {
                w
            });
        }

        let heat_factor = SpdFactor::new(pattern.clone(), heat_values, "A + t W (heat flow)")
            .map_err(near_degenerate_hint)?;
        let poisson_factor = SpdFactor::new(
            pattern,
            poisson_values,
            "W (Poisson, one vertex pinned per component)",
        )
        .map_err(near_degenerate_hint)?;
        let new_of_old = heat_factor.pattern().new_of_old();
        for face in &mut faces {
            face.vertices = face.vertices.map(|v| new_of_old[v]);
        }
        let pinned = pinned.iter().map(|&v| new_of_old[v]).collect();
        Ok(HeatGeodesics {
            n_vertices: n,
            time_step,
            faces,
            component,
            n_components,
            pinned,
            heat_factor,
            poisson_factor,
        })
    }

    /// Number of vertices #V the distances are over.
    pub fn n_vertices(&self) -> usize {
        self.n_vertices
    }

    /// The heat time step `t` in use (squared length units).
    pub fn time_step(&self) -> f64 {
        self.time_step
    }

    /// Distance from every vertex to the nearest of `sources`, #V (one heat
    /// flow from all sources at once, then one Poisson solve).
    ///
    /// Per connected component the field is shifted by the mean of its
    /// values at that component's sources (geometry-central's convention, so
    /// a single source is at exactly 0). Values near a source can be very
    /// slightly negative; they are not clamped. Components without a source
    /// (and vertices on no non-degenerate face) are at `f64::INFINITY`, so
    /// every vertex is when `sources` is empty.
    pub fn distances_from(&self, sources: &[usize]) -> Result<Vec<f64>, MeshError> {
        check_vertices(sources.iter().copied(), self.n_vertices, "source")?;
        let potential = self.solve_block(&[sources]);
        Ok(self.shift_to_sources(&potential, 1, 0, sources))
    }

    /// One distance field per source: entry `i` is the #V distances from
    /// `sources[i]` (0 there, `f64::INFINITY` off its component).
    ///
    /// Memory: the result is `#sources x #V`; for many sources and few
    /// targets use [`Self::distances_at`].
    pub fn distances_from_each(&self, sources: &[usize]) -> Result<Vec<Vec<f64>>, MeshError> {
        check_vertices(sources.iter().copied(), self.n_vertices, "source")?;
        let blocks: Vec<Vec<Vec<f64>>> = sources
            .par_chunks(block_size(self.n_vertices))
            .map(|chunk| {
                let columns: Vec<&[usize]> = chunk.iter().map(std::slice::from_ref).collect();
                let potential = self.solve_block(&columns);
                (0..chunk.len())
                    .map(|j| self.shift_to_sources(&potential, chunk.len(), j, &chunk[j..j + 1]))
                    .collect()
            })
            .collect();
        Ok(blocks.into_iter().flatten().collect())
    }

    /// Geodesic distance for each `(source, target)` pair, one entry per pair
    /// in the order given; heat is sourced at the pair's first vertex.
    ///
    /// Each distinct source is solved once (in blocks, in parallel), and only
    /// the targets' values are kept: memory `O(#V * block)` per thread, not
    /// `O(#V * #sources)`. `f64::INFINITY` when the two vertices are in
    /// different components.
    pub fn distances_at(&self, pairs: &[(usize, usize)]) -> Result<Vec<f64>, MeshError> {
        check_pairs(pairs, self.n_vertices)?;
        let grouped = PairsBySource::new(pairs);
        let group_ids: Vec<usize> = (0..grouped.sources.len()).collect();
        let new_of_old = self.new_of_old();
        let per_block: Vec<Vec<(usize, f64)>> = group_ids
            .par_chunks(block_size(self.n_vertices))
            .map(|block| {
                let columns: Vec<&[usize]> = block
                    .iter()
                    .map(|&g| std::slice::from_ref(&grouped.sources[g]))
                    .collect();
                let potential = self.solve_block(&columns);
                let k = block.len();
                let mut found = Vec::new();
                for (j, &g) in block.iter().enumerate() {
                    let source = grouped.sources[g];
                    let at_source = potential[new_of_old[source] * k + j];
                    for &(i, target) in grouped.targets_of(g) {
                        let d = if self.component[target] == self.component[source] {
                            potential[new_of_old[target] * k + j] - at_source
                        } else {
                            f64::INFINITY
                        };
                        found.push((i, d));
                    }
                }
                found
            })
            .collect();
        let mut out = vec![f64::INFINITY; pairs.len()];
        for (i, d) in per_block.into_iter().flatten() {
            out[i] = d;
        }
        Ok(out)
    }

    /// Position of each vertex among the unknowns (the factors' order).
    fn new_of_old(&self) -> &[usize] {
        self.heat_factor.pattern().new_of_old()
    }

    /// Unshifted potentials for heat started at each of `columns`: a
    /// row-major `#V x k` block (`k = columns.len()`), rows in the
    /// factorization order (`potential[new_of_old[v] * k + j]`).
    fn solve_block(&self, columns: &[&[usize]]) -> Vec<f64> {
        let k = columns.len();
        let new_of_old = self.new_of_old();
        let mut heat = vec![0.0; self.n_vertices * k];
        for (j, sources) in columns.iter().enumerate() {
            for &s in *sources {
                heat[new_of_old[s] * k + j] += 1.0;
            }
        }
        self.heat_factor.solve_rows_in_factor_order(&mut heat, k);
        let mut potential = vec![0.0; self.n_vertices * k];
        self.divergence_of_unit_gradient(&heat, &mut potential, k);
        for &p in &self.pinned {
            potential[p * k..(p + 1) * k].fill(0.0);
        }
        self.poisson_factor
            .solve_rows_in_factor_order(&mut potential, k);
        potential
    }

    /// Accumulate into `div` the cotan divergence of the per-face unit
    /// gradient of `u`; both row-major `#V x k` blocks. Faces where a column
    /// of `u` is constant (no heat reached them) contribute nothing to it.
    fn divergence_of_unit_gradient(&self, u: &[f64], div: &mut [f64], k: usize) {
        for face in &self.faces {
            let [a, b, c] = face.vertices.map(|v| v * k);
            let [ga, gb, gc] = face.gradient;
            let [da, db, dc] = face.divergence;
            for j in 0..k {
                let (ua, ub, uc) = (u[a + j], u[b + j], u[c + j]);
                let mut gx = ua * ga[0] + ub * gb[0] + uc * gc[0];
                let mut gy = ua * ga[1] + ub * gb[1] + uc * gc[1];
                let squared = gx * gx + gy * gy;
                if squared > 1e-280 {
                    let inverse = 1.0 / squared.sqrt();
                    gx *= inverse;
                    gy *= inverse;
                } else {
                    // Far from the sources u is tiny and squaring could
                    // underflow: rescale first (hypot is much slower).
                    let length = gx.hypot(gy);
                    if !(length > 0.0 && length.is_finite()) {
                        continue;
                    }
                    gx /= length;
                    gy /= length;
                }
                div[a + j] += da[0] * gx + da[1] * gy;
                div[b + j] += db[0] * gx + db[1] * gy;
                div[c + j] += dc[0] * gx + dc[1] * gy;
            }
        }
    }

    /// Distances (#V, original numbering) from column `j` of a row-major
    /// `#V x k` potential block: per component, minus the mean value at its
    /// sources; components without a source at infinity.
    fn shift_to_sources(
        &self,
        potential: &[f64],
        k: usize,
        j: usize,
        sources: &[usize],
    ) -> Vec<f64> {
        let new_of_old = self.new_of_old();
        let value = |v: usize| potential[new_of_old[v] * k + j];
        let mut sum = vec![0.0; self.n_components];
        let mut count = vec![0usize; self.n_components];
        for &s in sources {
            sum[self.component[s]] += value(s);
            count[self.component[s]] += 1;
        }
        (0..self.n_vertices)
            .map(|v| {
                let c = self.component[v];
                if count[c] == 0 {
                    f64::INFINITY
                } else {
                    value(v) - sum[c] / count[c] as f64
                }
            })
            .collect()
    }
}

/// The triangulation `HeatOptions::robust` runs on: the tufted, mollified
/// intrinsic-Delaunay double cover of `mesh` (as geometry-central's heat
/// solver with `useRobustLaplacian`). Its doubled areas and stiffness
/// cancel in the heat method: both steps scale by 2.
fn robust_triangulation(mesh: &TriMesh) -> Result<IntrinsicMesh, MeshError> {
    crate::laplacian::intrinsic::intrinsic_delaunay(
        mesh,
        crate::laplacian::intrinsic::DEFAULT_MOLLIFY_FACTOR,
    )
}

/// Mean length of the distinct edges (each vertex pair once), as
/// geometry-central's `meanEdgeLength` over `mesh.edges()`.
fn mean_distinct_edge_length(triangulation: &IntrinsicMesh) -> f64 {
    let mut edges: Vec<(usize, usize, f64)> = triangulation
        .faces
        .iter()
        .zip(&triangulation.lengths)
        .flat_map(|(f, l)| {
            (0..3).map(move |k| {
                let (a, b) = (f[(k + 1) % 3], f[(k + 2) % 3]);
                (a.min(b), a.max(b), l[k])
            })
        })
        .collect();
    edges.sort_unstable_by_key(|e| (e.0, e.1));
    edges.dedup_by_key(|e| (e.0, e.1));
    edges.iter().map(|e| e.2).sum::<f64>() / edges.len().max(1) as f64
}

/// Reject intrinsic meshes that would index out of bounds or carry
/// non-finite or negative lengths (the fields are public).
fn validate(triangulation: &IntrinsicMesh) -> Result<(), MeshError> {
    let n = triangulation.n_vertices;
    if triangulation.lengths.len() != triangulation.faces.len() {
        return Err(MeshError::InvalidArgument(format!(
            "intrinsic mesh: {} faces but {} edge-length triples",
            triangulation.faces.len(),
            triangulation.lengths.len()
        )));
    }
    for (face, (f, l)) in triangulation
        .faces
        .iter()
        .zip(&triangulation.lengths)
        .enumerate()
    {
        if let Some(&index) = f.iter().find(|&&v| v >= n) {
            return Err(MeshError::FaceIndexOutOfRange {
                face,
                index: index as i64,
                n_vertices: n,
            });
        }
        if l.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(MeshError::InvalidArgument(format!(
                "intrinsic mesh: face {face} has edge lengths {l:?}; each must be a finite number >= 0"
            )));
        }
    }
    Ok(())
}

/// The operators of every non-degenerate face, identical copies merged
/// (the tufted cover holds each face of a manifold mesh twice, once per
/// orientation): a copy adds exactly the same divergence as the original,
/// since `divergence[k] . G` does not depend on the layout's orientation.
fn merged_face_operators(triangulation: &IntrinsicMesh) -> Vec<FaceOperators> {
    let mut faces: Vec<FaceOperators> = Vec::with_capacity(triangulation.faces.len());
    let mut copies: Vec<f64> = Vec::with_capacity(triangulation.faces.len());
    let mut seen: HashMap<[(usize, u64); 3], usize> = HashMap::new();
    for f in 0..triangulation.faces.len() {
        let Some(operators) = face_operators(triangulation, f) else {
            continue;
        };
        let face = triangulation.faces[f];
        let mut key: [(usize, u64); 3] =
            std::array::from_fn(|k| (face[k], triangulation.lengths[f][k].to_bits()));
        key.sort_unstable();
        // A face using a vertex twice has no orientation-free key.
        if key[0].0 == key[1].0 || key[1].0 == key[2].0 {
            faces.push(operators);
            copies.push(1.0);
            continue;
        }
        match seen.get(&key) {
            Some(&i) => copies[i] += 1.0,
            None => {
                seen.insert(key, faces.len());
                faces.push(operators);
                copies.push(1.0);
            }
        }
    }
    for (face, &m) in faces.iter_mut().zip(&copies) {
        for d in face.divergence.iter_mut() {
            d[0] *= m;
            d[1] *= m;
        }
    }
    faces
}

/// The 2D layout operators of face `f`, or `None` for a zero-area face
/// (which carries no gradient, as its cotangents are taken as 0).
fn face_operators(triangulation: &IntrinsicMesh, f: usize) -> Option<FaceOperators> {
    let area = triangulation.face_area(f);
    let l = triangulation.lengths[f];
    if !(area > 0.0 && l[2] > 0.0) {
        return None;
    }
    // Corner 0 at the origin, corner 1 at distance l[2] along x, corner 2
    // above the x axis (counter-clockwise order) at distance l[1] from 0.
    let x2 = (l[2] * l[2] + l[1] * l[1] - l[0] * l[0]) / (2.0 * l[2]);
    let y2 = 2.0 * area / l[2];
    let p = [[0.0, 0.0], [l[2], 0.0], [x2, y2]];
    let cot: [f64; 3] = std::array::from_fn(|k| triangulation.corner_cotan(f, k));
    let edge = |from: usize, to: usize| [p[to][0] - p[from][0], p[to][1] - p[from][1]];
    let gradient = std::array::from_fn(|k| {
        let e = edge((k + 1) % 3, (k + 2) % 3);
        [-e[1] / (2.0 * area), e[0] / (2.0 * area)]
    });
    let divergence = std::array::from_fn(|k| {
        let (next, prev) = ((k + 1) % 3, (k + 2) % 3);
        let (e_next, e_prev) = (edge(k, next), edge(k, prev));
        // The edge to `next` is opposite the angle at `prev`, and vice versa.
        [
            0.5 * (cot[prev] * e_next[0] + cot[next] * e_prev[0]),
            0.5 * (cot[prev] * e_next[1] + cot[next] * e_prev[1]),
        ]
    });
    Some(FaceOperators {
        vertices: triangulation.faces[f],
        gradient,
        divergence,
    })
}

/// Connected components through the given faces (union-find): the label of
/// each of the `n` vertices, numbered `0..count` by first vertex, and count.
fn components(n: usize, faces: &[FaceOperators]) -> (Vec<usize>, usize) {
    fn root(parent: &mut [usize], mut v: usize) -> usize {
        while parent[v] != v {
            parent[v] = parent[parent[v]];
            v = parent[v];
        }
        v
    }
    let mut parent: Vec<usize> = (0..n).collect();
    for face in faces {
        let [a, b, c] = face.vertices;
        for (x, y) in [(a, b), (a, c)] {
            let (rx, ry) = (root(&mut parent, x), root(&mut parent, y));
            if rx != ry {
                parent[rx.max(ry)] = rx.min(ry);
            }
        }
    }
    let mut label = vec![usize::MAX; n];
    let mut count = 0;
    for v in 0..n {
        let r = root(&mut parent, v);
        if label[r] == usize::MAX {
            label[r] = count;
            count += 1;
        }
        label[v] = label[r];
    }
    (label, count)
}

/// A factorization failure of a heat-method system, with the usual cause.
fn near_degenerate_hint(e: MeshError) -> MeshError {
    match e {
        MeshError::Factorization { matrix, reason } => MeshError::Factorization {
            matrix,
            reason: format!("{reason}: near-degenerate triangles? use the robust option"),
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vec3::{cross, dot, norm, sub};

    #[test]
    fn face_layout_reproduces_the_edge_lengths_and_a_linear_gradient() {
        // A scalene triangle in 3D; u = linear function x . (1, 2, 3).
        let v = [[0.1, 0.0, 0.2], [1.3, 0.2, -0.1], [0.4, 0.9, 0.5]];
        let mesh = TriMesh::new(v.to_vec(), vec![[0, 1, 2]]).unwrap();
        let tri = IntrinsicMesh::from_mesh(&mesh);
        let ops = face_operators(&tri, 0).unwrap();
        let dir = [1.0, 2.0, 3.0];
        let u: Vec<f64> = v.iter().map(|&p| dot(p, dir)).collect();
        let gx: f64 = (0..3).map(|k| u[k] * ops.gradient[k][0]).sum();
        let gy: f64 = (0..3).map(|k| u[k] * ops.gradient[k][1]).sum();
        // |grad u| = length of dir projected on the face's plane.
        let n = cross(sub(v[1], v[0]), sub(v[2], v[0]));
        let nn = norm(n);
        let dn = dot(dir, n) / nn;
        let expected = (norm(dir).powi(2) - dn * dn).sqrt();
        assert!((gx.hypot(gy) - expected).abs() < 1e-12);
        // Along edge 0 -> 1 (the x axis of the layout) the gradient's x part
        // is the directional derivative.
        let e01 = sub(v[1], v[0]);
        let along = (u[1] - u[0]) / norm(e01);
        assert!((gx - along).abs() < 1e-12);
    }

    #[test]
    fn divergence_of_a_constant_field_sums_to_zero_per_face() {
        let v = vec![[0.0, 0.0, 0.0], [2.0, 0.1, 0.0], [0.7, 1.1, 0.3]];
        let mesh = TriMesh::new(v, vec![[0, 1, 2]]).unwrap();
        let ops = face_operators(&IntrinsicMesh::from_mesh(&mesh), 0).unwrap();
        for g in [[1.0, 0.0], [0.0, 1.0], [0.6, -0.8]] {
            let total: f64 = ops
                .divergence
                .iter()
                .map(|d| d[0] * g[0] + d[1] * g[1])
                .sum();
            assert!(total.abs() < 1e-12, "{total}");
        }
    }

    #[test]
    fn rejects_bad_options_and_bad_intrinsic_meshes() {
        let mesh = crate::primitives::right_triangle();
        let opts = HeatOptions {
            t_coef: -1.0,
            robust: false,
        };
        assert!(matches!(
            HeatGeodesics::new(&mesh, &opts),
            Err(MeshError::InvalidArgument(_))
        ));
        let mut tri = IntrinsicMesh::from_mesh(&mesh);
        tri.faces[0][2] = 9;
        assert!(matches!(
            HeatGeodesics::from_intrinsic(&tri, 1.0),
            Err(MeshError::FaceIndexOutOfRange {
                face: 0,
                index: 9,
                ..
            })
        ));
        let mut tri = IntrinsicMesh::from_mesh(&mesh);
        tri.lengths[0][1] = f64::NAN;
        assert!(HeatGeodesics::from_intrinsic(&tri, 1.0).is_err());
    }
}
