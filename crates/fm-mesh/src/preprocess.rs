//! Recorded clean-up before matching: weld coincident vertices, drop
//! collapsed and duplicate faces, drop unreferenced vertices, keep the
//! largest component, center, scale to unit area, and remember how to map
//! every result back to the user's original vertex ids and coordinates.
//!
//! Matching is done on the processed mesh; [`Preprocessed`] carries the
//! original-to-processed vertex ids and the similarity transform, so a map
//! computed on processed meshes can be written out in the ids of the files
//! the user gave: a welded vertex takes the match of the vertex it was
//! welded to, a dropped vertex (another component, unreferenced) that of its
//! nearest kept vertex ([`Preprocessed::original_to_processed_nearest`]).
//! [`Preprocessed::warnings`] says in words what was done.

use crate::geometry::{area_weighted_centroid, bounding_box, face_areas, total_area};
use crate::spatial::{clusters_within, KdTree};
use crate::topology::connected_components;
use crate::vec3::distance_squared;
use crate::{MeshError, TriMesh};

/// Default [`PreprocessOptions::weld_tolerance`]: vertices closer than
/// `1e-6` times the bounding-box diagonal are one point. Exporters write
/// the copies of a seam vertex bit for bit the same, and collapsed faces put
/// their vertices on one point, so any tolerance would find those; `1e-6`
/// is far below the edge length of any mesh one would match (a
/// 10^8-vertex scan of a body still has edges ~1e-4 of its diagonal), and
/// far above the rounding of coordinates written with 7 significant digits
/// around the mesh's own scale.
pub const DEFAULT_WELD_TOLERANCE: f64 = 1e-6;

/// Which clean-up steps [`preprocess`] applies, in this order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreprocessOptions {
    /// Merge vertices closer than this fraction of the bounding-box
    /// diagonal into one (the lowest id of each cluster), so unwelded seams
    /// join and collapsed faces become single points; `None` keeps every
    /// vertex. Default `Some(`[`DEFAULT_WELD_TOLERANCE`]`)`.
    pub weld_tolerance: Option<f64>,
    /// Drop faces repeating the vertex set of an earlier face (default
    /// true). Faces that welding collapsed (a vertex used twice) are always
    /// dropped: they are no longer triangles.
    pub drop_duplicate_faces: bool,
    /// Remove vertices no face uses (default true).
    pub drop_unreferenced: bool,
    /// Keep only the connected component of largest area (default true:
    /// floating debris would otherwise make the spectrum start with one
    /// zero eigenvalue per piece). This also drops every unreferenced
    /// vertex, as they belong to no component.
    pub largest_component: bool,
    /// Translate the area-weighted centroid to the origin (default true).
    pub center: bool,
    /// Scale uniformly so the total area is 1 (default true).
    pub unit_area: bool,
}

impl Default for PreprocessOptions {
    fn default() -> Self {
        PreprocessOptions {
            weld_tolerance: Some(DEFAULT_WELD_TOLERANCE),
            drop_duplicate_faces: true,
            drop_unreferenced: true,
            largest_component: true,
            center: true,
            unit_area: true,
        }
    }
}

impl PreprocessOptions {
    /// Only center and scale: every vertex and face is kept as given.
    pub fn keep_everything() -> Self {
        PreprocessOptions {
            weld_tolerance: None,
            drop_duplicate_faces: false,
            drop_unreferenced: false,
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
    /// `merged` vertices lay within `tolerance` (absolute, in the input's
    /// units) of a lower-numbered one and were merged into it, leaving
    /// `clusters` points where there were several.
    Welded {
        merged: usize,
        clusters: usize,
        tolerance: f64,
    },
    /// `collapsed` faces used one point twice after welding (zero area) and
    /// `duplicates` repeated the vertices of an earlier face; both removed.
    DroppedDegenerateFaces { collapsed: usize, duplicates: usize },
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
    /// processed vertex (for a welded cluster, its lowest id).
    pub original_ids: Vec<usize>,
    /// Number of vertices of the original mesh.
    pub n_original: usize,
    /// Added to original coordinates before scaling.
    pub translation: [f64; 3],
    /// Multiplies translated coordinates.
    pub scale: f64,
    /// The steps applied, in order.
    pub steps: Vec<Step>,
    /// `n_original` entries: the processed id of each original vertex (a
    /// welded vertex has its cluster's), `usize::MAX` if it was dropped.
    processed_of: Vec<usize>,
}

impl Preprocessed {
    /// Processed id of original vertex `original` (a welded vertex has the
    /// id of the vertex it was welded to), or `None` if it was dropped (or
    /// is out of range).
    pub fn processed_id(&self, original: usize) -> Option<usize> {
        self.processed_of
            .get(original)
            .copied()
            .filter(|&p| p != usize::MAX)
    }

    /// Number of original vertices that were welded to another one.
    pub fn n_welded(&self) -> usize {
        self.steps
            .iter()
            .map(|s| match s {
                Step::Welded { merged, .. } => *merged,
                _ => 0,
            })
            .sum()
    }

    /// Original vertices with no processed vertex of their own or of their
    /// weld cluster (other components, unreferenced): they take the match of
    /// their nearest kept vertex.
    pub fn n_dropped(&self) -> usize {
        self.processed_of
            .iter()
            .filter(|&&p| p == usize::MAX)
            .count()
    }

    /// One sentence per step that changed the mesh's vertices or faces,
    /// saying what it did and what it means for the maps written in the
    /// user's ids; empty when nothing was welded or dropped.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for step in &self.steps {
            match *step {
                Step::Welded {
                    merged,
                    clusters,
                    tolerance,
                } => out.push(format!(
                    "welded {merged} coincident vertices (unwelded seams or collapsed faces, within \
                     {tolerance:.3e}) into {clusters} points; each takes the match of the vertex it \
                     was welded to"
                )),
                Step::DroppedDegenerateFaces {
                    collapsed,
                    duplicates,
                } => out.push(format!(
                    "dropped {collapsed} faces collapsed to a line or point by welding and \
                     {duplicates} duplicate faces"
                )),
                Step::DroppedUnreferenced { count } => out.push(format!(
                    "dropped {count} vertices used by no face; each takes the match of its nearest \
                     kept vertex"
                )),
                Step::KeptLargestComponent {
                    dropped_vertices,
                    dropped_faces,
                    components,
                } => out.push(format!(
                    "matched the largest of {components} connected components (by area); the \
                     other {} ({dropped_vertices} vertices, {dropped_faces} faces) take the match \
                     of their nearest matched vertex",
                    components - 1
                )),
                Step::Centered { .. } | Step::Scaled { .. } => {}
            }
        }
        out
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
        let mut nearest = self.processed_of.clone();
        if !nearest.contains(&usize::MAX) {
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

/// The label of the component of largest area (ties: more vertices, then
/// the lowest label) and the vertex count of every component.
pub(crate) fn largest_component(
    mesh: &TriMesh,
    components: &crate::topology::Components,
) -> (usize, Vec<usize>) {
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
    (best, n_vertices)
}

/// Keep only the weld clusters (`clusters[v]`: the lowest id of the vertices
/// coincident with v) where the surface is torn or collapsed: a cluster with
/// a member on a boundary edge (copies along an unwelded seam) or with two
/// members on one face (a face collapsed to a line or point). The others are
/// undone (each vertex its own cluster): coincident vertices inside an
/// intact surface are a self-contact (a hand touching a thigh, a fold of a
/// scan), and welding them would glue two distinct points of the surface.
fn torn_or_collapsed(mesh: &TriMesh, mut clusters: Vec<usize>) -> Vec<usize> {
    let n = mesh.n_vertices();
    if clusters.iter().enumerate().all(|(v, &c)| c == v) {
        return clusters;
    }
    let mut weld = vec![false; n];
    let mut edge_faces: std::collections::HashMap<(usize, usize), u32> =
        std::collections::HashMap::with_capacity(mesh.n_faces() * 3 / 2);
    for &[a, b, c] in mesh.faces() {
        let [ca, cb, cc] = [clusters[a], clusters[b], clusters[c]];
        if ca == cb || cb == cc || ca == cc {
            for cluster in [ca, cb, cc] {
                weld[cluster] = true;
            }
        }
        for (u, v) in [(a, b), (b, c), (c, a)] {
            *edge_faces.entry((u.min(v), u.max(v))).or_insert(0) += 1;
        }
    }
    for (&(u, v), &count) in &edge_faces {
        if count == 1 {
            weld[clusters[u]] = true;
            weld[clusters[v]] = true;
        }
    }
    for (v, c) in clusters.iter_mut().enumerate() {
        if !weld[*c] {
            *c = v;
        }
    }
    clusters
}

/// Clean `mesh` as `opts` asks, in the order: weld coincident vertices,
/// drop collapsed and duplicate faces, drop unreferenced vertices, keep the
/// largest component (by area; ties by vertex count, then lowest vertex
/// id), center at the area-weighted centroid, scale to total area 1. Kept
/// vertices and faces keep their relative order, so a mesh with nothing
/// dropped keeps its vertex ids. Linear time and memory (welding hashes a
/// grid of the tolerance's size).
///
/// Errors: [`MeshError::DegenerateArea`] if unit-area scaling is asked for
/// and the total area is 0 or not finite (also when welding leaves no face);
/// [`MeshError::InvalidArgument`] for a negative or non-finite weld
/// tolerance.
pub fn preprocess(mesh: &TriMesh, opts: &PreprocessOptions) -> Result<Preprocessed, MeshError> {
    let n = mesh.n_vertices();
    let mut steps = Vec::new();

    // 1. Weld: every vertex stands for the lowest id of its cluster.
    let cluster_of: Vec<usize> = match opts.weld_tolerance {
        Some(rel) => {
            if !(rel.is_finite() && rel >= 0.0) {
                return Err(MeshError::InvalidArgument(format!(
                    "PreprocessOptions::weld_tolerance is {rel}; use a finite fraction of the \
                     bounding-box diagonal >= 0 (default {DEFAULT_WELD_TOLERANCE}), or None to keep \
                     coincident vertices apart"
                )));
            }
            let tolerance = rel * bounding_box(mesh).diagonal();
            let clusters = torn_or_collapsed(mesh, clusters_within(mesh.vertices(), tolerance));
            let merged = clusters
                .iter()
                .enumerate()
                .filter(|&(v, &c)| c != v)
                .count();
            if merged > 0 {
                let mut is_target = vec![false; n];
                for (v, &c) in clusters.iter().enumerate() {
                    if c != v {
                        is_target[c] = true;
                    }
                }
                steps.push(Step::Welded {
                    merged,
                    clusters: is_target.iter().filter(|&&t| t).count(),
                    tolerance,
                });
            }
            clusters
        }
        None => (0..n).collect(),
    };

    // 2. Faces on the welded vertices, without collapsed or repeated ones.
    let mut collapsed = 0;
    let mut duplicates = 0;
    let mut seen = std::collections::HashSet::with_capacity(mesh.n_faces());
    let mut faces = Vec::with_capacity(mesh.n_faces());
    for f in mesh.faces() {
        let [a, b, c] = f.map(|v| cluster_of[v]);
        if a == b || b == c || a == c {
            collapsed += 1;
            continue;
        }
        if opts.drop_duplicate_faces {
            let mut key = [a, b, c];
            key.sort_unstable();
            if !seen.insert(key) {
                duplicates += 1;
                continue;
            }
        }
        faces.push([a, b, c]);
    }
    if collapsed > 0 || duplicates > 0 {
        steps.push(Step::DroppedDegenerateFaces {
            collapsed,
            duplicates,
        });
    }
    if faces.is_empty() {
        return Err(MeshError::DegenerateArea { area: 0.0 });
    }
    let welded = TriMesh::new(mesh.vertices().to_vec(), faces)?;

    // 3. Unreferenced vertices (welded-away vertices are not counted: they
    //    live on in their cluster).
    let mut referenced = vec![false; n];
    for f in welded.faces() {
        for &v in f {
            referenced[v] = true;
        }
    }
    let mut keep_vertex: Vec<bool> = (0..n).map(|v| cluster_of[v] == v).collect();
    let mut keep_face = vec![true; welded.n_faces()];
    if opts.drop_unreferenced {
        let mut count = 0;
        for v in 0..n {
            if keep_vertex[v] && !referenced[v] {
                keep_vertex[v] = false;
                count += 1;
            }
        }
        if count > 0 {
            steps.push(Step::DroppedUnreferenced { count });
        }
    }

    // 4. The largest component.
    if opts.largest_component {
        let components = connected_components(&welded);
        let (best, _) = largest_component(&welded, &components);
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
    for o in 0..n {
        processed_of[o] = processed_of[cluster_of[o]];
    }
    let vertices: Vec<[f64; 3]> = original_ids.iter().map(|&o| mesh.vertices()[o]).collect();
    let faces: Vec<[usize; 3]> = welded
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
        processed_of,
    })
}
