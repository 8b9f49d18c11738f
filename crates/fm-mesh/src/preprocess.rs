//! Recorded clean-up before matching: drop unreferenced vertices, keep the
//! largest component, center, scale to unit area, and remember how to map
//! every result back to the user's original vertex ids and coordinates.
//!
//! Matching is done on the processed mesh; [`Preprocessed`] carries the
//! processed-to-original vertex ids and the similarity transform, so a map
//! computed on processed meshes can be written out in the ids of the files
//! the user gave.

use crate::geometry::{area_weighted_centroid, face_areas, total_area};
use crate::topology::{connected_components, unreferenced_vertices};
use crate::vec3::distance_squared;
use crate::{MeshError, TriMesh};

/// Which clean-up steps [`preprocess`] applies, in this order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PreprocessOptions {
    /// Remove vertices no face uses (default true).
    pub drop_unreferenced: bool,
    /// Keep only the connected component of largest area (default false).
    /// This also drops every unreferenced vertex, as they belong to no
    /// component.
    pub largest_component: bool,
    /// Translate the area-weighted centroid to the origin (default true).
    pub center: bool,
    /// Scale uniformly so the total area is 1 (default true).
    pub unit_area: bool,
}

impl Default for PreprocessOptions {
    fn default() -> Self {
        PreprocessOptions {
            drop_unreferenced: true,
            largest_component: false,
            center: true,
            unit_area: true,
        }
    }
}

/// One step [`preprocess`] applied. Dropping steps are recorded only when
/// they removed something; `Centered` and `Scaled` whenever enabled.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// `count` vertices used by no face were removed.
    DroppedUnreferenced { count: usize },
    /// Of `components` connected components, only the one of largest area
    /// was kept; `dropped_vertices` (including any unreferenced vertices
    /// still present) and `dropped_faces` went with the others.
    KeptLargestComponent {
        dropped_vertices: usize,
        dropped_faces: usize,
        components: usize,
    },
    /// `translation` was added to every coordinate (minus the area-weighted
    /// centroid).
    Centered { translation: [f64; 3] },
    /// Every coordinate (after centering) was multiplied by `factor`
    /// (1 / sqrt(area)).
    Scaled { factor: f64 },
}

/// A preprocessed mesh and the record needed to map results back.
///
/// Coordinates: `processed = (original + translation) * scale` for every
/// kept vertex, i.e. `processed_xyz = (original_mesh.vertices()[original_ids[i]] +
/// translation) * scale` (up to rounding). Without centering `translation`
/// is 0; without scaling `scale` is 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Preprocessed {
    /// The processed mesh, `n_kept` vertices.
    pub mesh: TriMesh,
    /// `n_kept` entries, strictly increasing: the original vertex id of each
    /// processed vertex.
    pub original_ids: Vec<usize>,
    /// Number of vertices of the original mesh.
    pub n_original: usize,
    /// Added to original coordinates before scaling.
    pub translation: [f64; 3],
    /// Multiplies translated coordinates.
    pub scale: f64,
    /// The steps applied, in order.
    pub steps: Vec<Step>,
}

impl Preprocessed {
    /// Processed id of original vertex `original`, or `None` if it was dropped
    /// (or is out of range).
    pub fn processed_id(&self, original: usize) -> Option<usize> {
        // Vertex order is kept, so `original_ids` is sorted.
        self.original_ids.binary_search(&original).ok()
    }

    /// Original coordinates of a processed position: undoes scale, then
    /// translation (`processed_xyz / scale - translation`).
    pub fn to_original_positions(&self, processed_xyz: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|d| processed_xyz[d] / self.scale - self.translation[d])
    }

    /// Processed coordinates of an original position (`(xyz + translation) * scale`).
    pub fn to_processed_positions(&self, original_xyz: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|d| (original_xyz[d] + self.translation[d]) * self.scale)
    }

    fn check_original(&self, original_mesh: &TriMesh) -> Result<(), MeshError> {
        if original_mesh.n_vertices() != self.n_original {
            return Err(MeshError::InvalidArgument(format!(
                "the original mesh given has {} vertices, but the preprocessed mesh came from one with {}; pass the mesh that was preprocessed",
                original_mesh.n_vertices(),
                self.n_original
            )));
        }
        Ok(())
    }

    /// For original vertex `original`: its processed id if kept, else the
    /// processed id of the kept vertex closest to it (Euclidean, in original
    /// coordinates; ties to the lowest id). `original_mesh` must be the mesh
    /// given to [`preprocess`]. For many queries use
    /// [`Preprocessed::original_to_processed_nearest`].
    pub fn nearest_kept(
        &self,
        original_mesh: &TriMesh,
        original: usize,
    ) -> Result<usize, MeshError> {
        self.check_original(original_mesh)?;
        if original >= self.n_original {
            return Err(MeshError::InvalidArgument(format!(
                "vertex {original} is out of range: the original mesh has {} vertices",
                self.n_original
            )));
        }
        if let Some(p) = self.processed_id(original) {
            return Ok(p);
        }
        let v = original_mesh.vertices();
        let q = v[original];
        let mut best = (f64::INFINITY, 0);
        for (p, &o) in self.original_ids.iter().enumerate() {
            let d2 = distance_squared(v[o], q);
            if d2 < best.0 {
                best = (d2, p);
            }
        }
        Ok(best.1)
    }

    /// `n_original` entries: for every original vertex, a processed vertex —
    /// itself if kept, else the nearest kept one as in
    /// [`Preprocessed::nearest_kept`]. Use it to express a map computed on
    /// processed meshes for every vertex of the user's mesh:
    /// `p2p_21_original[j] = original_ids[p2p_21[nearest_2[j]]]`.
    /// O(n log n) through a k-d tree over the kept vertices.
    pub fn original_to_processed_nearest(
        &self,
        original_mesh: &TriMesh,
    ) -> Result<Vec<usize>, MeshError> {
        self.check_original(original_mesh)?;
        let v = original_mesh.vertices();
        let mut nearest = vec![usize::MAX; self.n_original];
        for (p, &o) in self.original_ids.iter().enumerate() {
            nearest[o] = p;
        }
        if self.original_ids.len() == self.n_original {
            return Ok(nearest);
        }
        let kept: Vec<[f64; 3]> = self.original_ids.iter().map(|&o| v[o]).collect();
        let tree = KdTree::new(&kept);
        for (o, slot) in nearest.iter_mut().enumerate() {
            if *slot == usize::MAX {
                *slot = tree.nearest(v[o]);
            }
        }
        Ok(nearest)
    }
}

/// Clean `mesh` as `opts` asks, in the order: drop unreferenced vertices,
/// keep the largest component (by area; ties by vertex count, then lowest
/// vertex id), center at the area-weighted centroid, scale to total area 1.
/// Kept vertices and faces keep their relative order, so a mesh with nothing
/// dropped keeps its vertex ids.
///
/// Errors: [`MeshError::DegenerateArea`] if unit-area scaling is asked for
/// and the total area is 0 or not finite.
pub fn preprocess(mesh: &TriMesh, opts: &PreprocessOptions) -> Result<Preprocessed, MeshError> {
    let n = mesh.n_vertices();
    let mut keep_vertex = vec![true; n];
    let mut keep_face = vec![true; mesh.n_faces()];
    let mut steps = Vec::new();

    if opts.drop_unreferenced {
        let unreferenced = unreferenced_vertices(mesh);
        for &v in &unreferenced {
            keep_vertex[v] = false;
        }
        if !unreferenced.is_empty() {
            steps.push(Step::DroppedUnreferenced {
                count: unreferenced.len(),
            });
        }
    }

    if opts.largest_component {
        // Components do not depend on unreferenced vertices, so the original
        // mesh gives the same ones as the mesh after the first step.
        let components = connected_components(mesh);
        let mut area = vec![0.0; components.count];
        let mut n_vertices = vec![0usize; components.count];
        for (&label, a) in components.face_label.iter().zip(face_areas(mesh)) {
            area[label] += a;
        }
        for &label in &components.vertex_label {
            if label != usize::MAX {
                n_vertices[label] += 1;
            }
        }
        let mut best = 0;
        for c in 1..components.count {
            if (area[c], n_vertices[c]) > (area[best], n_vertices[best]) {
                best = c;
            }
        }
        let mut dropped_vertices = 0;
        for (v, keep) in keep_vertex.iter_mut().enumerate() {
            if *keep && components.vertex_label[v] != best {
                *keep = false;
                dropped_vertices += 1;
            }
        }
        let mut dropped_faces = 0;
        for (f, keep) in keep_face.iter_mut().enumerate() {
            if components.face_label[f] != best {
                *keep = false;
                dropped_faces += 1;
            }
        }
        if dropped_vertices > 0 || dropped_faces > 0 {
            steps.push(Step::KeptLargestComponent {
                dropped_vertices,
                dropped_faces,
                components: components.count,
            });
        }
    }

    let original_ids: Vec<usize> = (0..n).filter(|&v| keep_vertex[v]).collect();
    let mut processed_of = vec![usize::MAX; n];
    for (p, &o) in original_ids.iter().enumerate() {
        processed_of[o] = p;
    }
    let vertices: Vec<[f64; 3]> = original_ids.iter().map(|&o| mesh.vertices()[o]).collect();
    let faces: Vec<[usize; 3]> = mesh
        .faces()
        .iter()
        .zip(&keep_face)
        .filter(|&(_, &keep)| keep)
        .map(|(f, _)| f.map(|v| processed_of[v]))
        .collect();
    let mut processed = TriMesh::new(vertices, faces)?;

    let mut translation = [0.0; 3];
    if opts.center {
        let centroid = area_weighted_centroid(&processed);
        translation = centroid.map(|c| -c);
        let moved = processed
            .vertices()
            .iter()
            .map(|p| std::array::from_fn(|d| p[d] + translation[d]))
            .collect();
        processed.set_vertices(moved)?;
        steps.push(Step::Centered { translation });
    }

    let mut scale = 1.0;
    if opts.unit_area {
        // Measured after centering: near the origin fewer digits are lost.
        let area = total_area(&processed);
        if area <= 0.0 || !area.is_finite() {
            return Err(MeshError::DegenerateArea { area });
        }
        scale = 1.0 / area.sqrt();
        let scaled = processed
            .vertices()
            .iter()
            .map(|p| p.map(|x| x * scale))
            .collect();
        processed.set_vertices(scaled)?;
        steps.push(Step::Scaled { factor: scale });
    }

    Ok(Preprocessed {
        mesh: processed,
        original_ids,
        n_original: n,
        translation,
        scale,
        steps,
    })
}

/// Static 3-d tree over a point set, laid out implicitly: the median of each
/// range sits at its middle index, and `axis[mid]` is the coordinate it
/// splits on.
struct KdTree<'a> {
    points: &'a [[f64; 3]],
    order: Vec<usize>,
    axis: Vec<u8>,
}

const KD_LEAF: usize = 8;

impl<'a> KdTree<'a> {
    fn new(points: &'a [[f64; 3]]) -> Self {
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
    fn nearest(&self, q: [f64; 3]) -> usize {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn xorshift(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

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
        let mut s = 0x9e3779b97f4a7c15u64;
        // A flat, elongated cloud plus duplicated points stress splitting and ties.
        let mut points: Vec<[f64; 3]> = (0..3000)
            .map(|_| [xorshift(&mut s) * 10.0, xorshift(&mut s), 0.0])
            .collect();
        points.extend_from_within(0..50);
        let tree = KdTree::new(&points);
        for _ in 0..500 {
            let q = [
                xorshift(&mut s) * 14.0 - 2.0,
                xorshift(&mut s) * 3.0 - 1.0,
                xorshift(&mut s) - 0.5,
            ];
            assert_eq!(tree.nearest(q), brute(&points, q));
        }
        // A duplicated point resolves to the lower index.
        assert_eq!(tree.nearest(points[3010]), 10);
    }
}
