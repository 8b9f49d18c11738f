//! Damaged copies of clean meshes, the way scans and exported models come:
//! collapsed faces, holes, open boundaries, noise, non-manifold fins and
//! bow-ties, slivers, unwelded seams, duplicated faces, floating debris,
//! huge or tiny coordinates.
//!
//! Every generator is deterministic given its seed and returns a [`Damaged`]:
//! the damaged mesh *and* its correspondence to the clean mesh's vertices, so
//! a ground truth known on the clean mesh carries over to the damaged one
//! ([`Damaged::domain_to_clean`], [`Damaged::image_to_clean`]). Sizes are
//! relative to the mesh (mean edge length, total area), so a kind does the
//! same damage to a mesh whatever its scale or resolution.
//!
//! ```
//! use fm_mesh::damage::{damage, Damage};
//! let clean = fm_mesh::primitives::icosphere(3).unwrap();
//! let d = damage(&clean, &Damage::CollapsedFaces { count: 10 }, 7).unwrap();
//! assert_eq!(d.clean_of.len(), d.mesh.n_vertices());
//! assert_eq!(d.damaged_of.len(), clean.n_vertices());
//! ```

use crate::geometry::{face_areas, face_normals};
use crate::rng::SplitMix64;
use crate::topology::mean_edge_length;
use crate::vec3::{cross, dot, norm, sub};
use crate::{MeshError, TriMesh};
use std::collections::{BinaryHeap, HashMap};

/// One kind of damage and its size. [`Damage::catalogue`] lists one of each
/// with the sizes the tests use.
#[derive(Debug, Clone, PartialEq)]
pub enum Damage {
    /// `count` faces, sharing no vertex with each other, shrunk to their
    /// centroid: zero-area faces, coincident vertices, and zero-area
    /// neighbours across their edges.
    CollapsedFaces { count: usize },
    /// `count` small holes: around each of `count` random vertices, the
    /// `faces_each` faces closest to it (grown through shared edges) are
    /// removed, with the vertices no face uses any more.
    Holes { count: usize, faces_each: usize },
    /// One open boundary: a patch of `area_fraction` of the total area,
    /// grown from a random vertex, is cut away.
    Boundary { area_fraction: f64 },
    /// Every vertex moved by Gaussian noise of standard deviation
    /// `sigma` times the mean edge length in each coordinate.
    Noise { sigma: f64 },
    /// `count` non-manifold edges: on an edge of a random face, a third face
    /// (a fin) standing out of the surface, with one new vertex.
    Fins { count: usize },
    /// `count` non-manifold vertices: a small triangle hanging from a random
    /// vertex by that vertex alone (two new vertices).
    BowTies { count: usize },
    /// `count` slivers: half of them needles (an edge split at 1/1000 of its
    /// length, giving two needle triangles), half caps (a vertex inserted at
    /// 1/1000 of the height inside a face from an edge's midpoint, giving a
    /// triangle with an angle near 180 degrees).
    Slivers { count: usize },
    /// `count` unwelded seams: around a random vertex, within `radius` mean
    /// edge lengths, the faces on one side of a random plane get their own
    /// copies of the vertices they share with the other side. The copies are
    /// moved by `jitter` mean edge lengths (0: exact copies, as exporters
    /// write them).
    UnweldedSeams {
        count: usize,
        radius: f64,
        jitter: f64,
    },
    /// `count` random faces written a second time (same vertices).
    DuplicateFaces { count: usize },
    /// `count` tiny closed components (octahedra of `size` mean edge lengths)
    /// floating 3 mean edge lengths off the surface.
    Debris { count: usize, size: f64 },
    /// Every coordinate multiplied by `factor`, then `offset` added: very
    /// large or very small coordinates.
    Scaled { factor: f64, offset: [f64; 3] },
}

impl Damage {
    /// One of each kind (coordinates both huge and tiny), with sizes a
    /// 5000-vertex scan plausibly has; the names are [`Damage::name`]'s.
    pub fn catalogue() -> Vec<Damage> {
        vec![
            Damage::CollapsedFaces { count: 60 },
            Damage::Holes {
                count: 5,
                faces_each: 12,
            },
            Damage::Boundary {
                area_fraction: 0.02,
            },
            Damage::Noise { sigma: 0.1 },
            Damage::Fins { count: 10 },
            Damage::BowTies { count: 10 },
            Damage::Slivers { count: 60 },
            Damage::UnweldedSeams {
                count: 4,
                radius: 6.0,
                jitter: 0.0,
            },
            Damage::DuplicateFaces { count: 30 },
            Damage::Debris {
                count: 5,
                size: 0.5,
            },
            Damage::Scaled {
                factor: 1e6,
                offset: [3e6, -1e6, 5e5],
            },
            Damage::Scaled {
                factor: 1e-6,
                offset: [1e-6, 0.0, -2e-6],
            },
        ]
    }

    /// A short name: `collapsed_faces`, `holes`, `boundary`, `noise`,
    /// `fins`, `bow_ties`, `slivers`, `unwelded_seams`, `duplicate_faces`,
    /// `debris`, `huge_coordinates` (factor > 1), `tiny_coordinates`.
    pub fn name(&self) -> &'static str {
        match self {
            Damage::CollapsedFaces { .. } => "collapsed_faces",
            Damage::Holes { .. } => "holes",
            Damage::Boundary { .. } => "boundary",
            Damage::Noise { .. } => "noise",
            Damage::Fins { .. } => "fins",
            Damage::BowTies { .. } => "bow_ties",
            Damage::Slivers { .. } => "slivers",
            Damage::UnweldedSeams { .. } => "unwelded_seams",
            Damage::DuplicateFaces { .. } => "duplicate_faces",
            Damage::Debris { .. } => "debris",
            Damage::Scaled { factor, .. } if *factor > 1.0 => "huge_coordinates",
            Damage::Scaled { .. } => "tiny_coordinates",
        }
    }
}

/// A damaged mesh and its correspondence to the clean mesh it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Damaged {
    /// The damaged mesh.
    pub mesh: TriMesh,
    /// `mesh.n_vertices()` entries: the clean vertex each damaged vertex
    /// stands for (itself, the vertex it is a copy of, or for an added vertex
    /// the clean vertex it hangs from or floats next to).
    pub clean_of: Vec<usize>,
    /// One entry per clean vertex: the damaged vertex standing for it (itself
    /// or its first copy; for a vertex the damage removed, the damaged
    /// vertex of the nearest clean vertex that survived).
    pub damaged_of: Vec<usize>,
}

impl Damaged {
    /// A map whose domain is the damaged mesh (`map[d]` for each damaged
    /// vertex `d`) as a map on the clean mesh's vertices:
    /// `out[v] = map[damaged_of[v]]` (one entry per clean vertex; the values
    /// are left as they are).
    pub fn domain_to_clean(&self, map: &[usize]) -> Vec<usize> {
        self.damaged_of.iter().map(|&d| map[d]).collect()
    }

    /// A map whose values are damaged vertices, with clean vertex ids as
    /// values instead: `out[i] = clean_of[map[i]]` (same length).
    pub fn image_to_clean(&self, map: &[usize]) -> Vec<usize> {
        map.iter().map(|&d| self.clean_of[d]).collect()
    }
}

/// Apply `kind` to `clean` with the pseudo-random choices drawn from `seed`.
///
/// Errors: [`MeshError::InvalidArgument`] for a size out of range (a
/// negative or non-finite size, more faces than the mesh has, a scale that
/// overflows), or when the damage would remove every face.
pub fn damage(clean: &TriMesh, kind: &Damage, seed: u64) -> Result<Damaged, MeshError> {
    let mut rng = SplitMix64::new(seed ^ 0xD1B5_4A32_D192_ED03);
    let mut work = Work::new(clean);
    let h = mean_edge_length(clean);
    match *kind {
        Damage::CollapsedFaces { count } => collapse_faces(&mut work, count, &mut rng)?,
        Damage::Holes { count, faces_each } => {
            check_count("Holes::faces_each", faces_each, clean.n_faces())?;
            // A seed inside an earlier hole removes nothing: draw another.
            let mut made = 0;
            for _ in 0..100 * count.max(1) {
                if made == count {
                    break;
                }
                let seed_vertex = rng.below(clean.n_vertices());
                if work.remove_patch(seed_vertex, |removed, _| removed >= faces_each) > 0 {
                    made += 1;
                }
            }
        }
        Damage::Boundary { area_fraction } => {
            check_size("Boundary::area_fraction", area_fraction)?;
            let total: f64 = face_areas(clean).iter().sum();
            let seed_vertex = rng.below(clean.n_vertices());
            work.remove_patch(seed_vertex, |_, area| area >= area_fraction * total);
        }
        Damage::Noise { sigma } => {
            check_size("Noise::sigma", sigma)?;
            for p in &mut work.vertices {
                for x in p.iter_mut() {
                    *x += sigma * h * rng.gaussian();
                }
            }
        }
        Damage::Fins { count } => add_fins(&mut work, count, h, &mut rng)?,
        Damage::BowTies { count } => add_bow_ties(&mut work, count, h, &mut rng)?,
        Damage::Slivers { count } => add_slivers(&mut work, count, &mut rng)?,
        Damage::UnweldedSeams {
            count,
            radius,
            jitter,
        } => {
            check_size("UnweldedSeams::radius", radius)?;
            check_size("UnweldedSeams::jitter", jitter)?;
            for _ in 0..count {
                unweld_seam(&mut work, radius * h, jitter * h, &mut rng);
            }
        }
        Damage::DuplicateFaces { count } => {
            check_count("DuplicateFaces::count", count, clean.n_faces())?;
            for f in rng.distinct(clean.n_faces(), count) {
                let face = work.faces[f];
                work.faces.push(face);
            }
        }
        Damage::Debris { count, size } => {
            check_size("Debris::size", size)?;
            add_debris(&mut work, count, size * h, 3.0 * h, &mut rng);
        }
        Damage::Scaled { factor, offset } => {
            if !(factor.is_finite() && factor > 0.0 && offset.iter().all(|x| x.is_finite())) {
                return Err(MeshError::InvalidArgument(format!(
                    "Damage::Scaled needs a finite factor > 0 and a finite offset (got {factor}, {offset:?})"
                )));
            }
            for p in &mut work.vertices {
                *p = std::array::from_fn(|d| p[d] * factor + offset[d]);
            }
        }
    }
    work.finish(clean)
}

fn check_size(what: &str, value: f64) -> Result<(), MeshError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(MeshError::InvalidArgument(format!(
            "Damage: {what} is {value}; it must be a finite number >= 0"
        )))
    }
}

fn check_count(what: &str, count: usize, available: usize) -> Result<(), MeshError> {
    if count <= available {
        Ok(())
    } else {
        Err(MeshError::InvalidArgument(format!(
            "Damage: {what} is {count} but the mesh has only {available} faces"
        )))
    }
}

/// The mesh being damaged: vertices and faces (faces set to `None` are
/// removed at the end) and the clean vertex of every vertex.
struct Work {
    vertices: Vec<[f64; 3]>,
    faces: Vec<[usize; 3]>,
    removed: Vec<bool>,
    clean_of: Vec<usize>,
    normals: Vec<[f64; 3]>,
}

impl Work {
    fn new(clean: &TriMesh) -> Work {
        let mut normals = vec![[0.0; 3]; clean.n_vertices()];
        for (f, n) in clean.faces().iter().zip(face_normals(clean)) {
            for &v in f {
                for d in 0..3 {
                    normals[v][d] += n[d];
                }
            }
        }
        for n in &mut normals {
            let l = norm(*n);
            *n = if l > 0.0 {
                n.map(|x| x / l)
            } else {
                [0.0, 0.0, 1.0]
            };
        }
        Work {
            vertices: clean.vertices().to_vec(),
            faces: clean.faces().to_vec(),
            removed: vec![false; clean.n_faces()],
            clean_of: (0..clean.n_vertices()).collect(),
            normals,
        }
    }

    fn add_vertex(&mut self, p: [f64; 3], clean: usize) -> usize {
        self.vertices.push(p);
        self.clean_of.push(clean);
        self.vertices.len() - 1
    }

    fn centroid(&self, f: usize) -> [f64; 3] {
        let [a, b, c] = self.faces[f];
        std::array::from_fn(|d| {
            (self.vertices[a][d] + self.vertices[b][d] + self.vertices[c][d]) / 3.0
        })
    }

    /// Remove faces in order of their centroid's distance to `seed_vertex`,
    /// growing through shared edges, until `done(faces removed, area removed)`.
    /// Returns the number of faces removed.
    fn remove_patch(&mut self, seed_vertex: usize, done: impl Fn(usize, f64) -> bool) -> usize {
        let edge_faces = edge_faces(&self.faces);
        let q = self.vertices[seed_vertex];
        let mut heap = BinaryHeap::new();
        let mut queued = vec![false; self.faces.len()];
        for (f, face) in self.faces.iter().enumerate() {
            if face.contains(&seed_vertex) && !self.removed[f] {
                heap.push(Near(norm(sub(self.centroid(f), q)), f));
                queued[f] = true;
            }
        }
        let (mut count, mut area) = (0, 0.0);
        while let Some(Near(_, f)) = heap.pop() {
            if done(count, area) {
                break;
            }
            self.removed[f] = true;
            count += 1;
            let [a, b, c] = self.faces[f];
            area += 0.5
                * norm(cross(
                    sub(self.vertices[b], self.vertices[a]),
                    sub(self.vertices[c], self.vertices[a]),
                ));
            for (u, v) in [(a, b), (b, c), (c, a)] {
                for &g in edge_faces.get(&(u.min(v), u.max(v))).into_iter().flatten() {
                    if !queued[g] && !self.removed[g] {
                        queued[g] = true;
                        heap.push(Near(norm(sub(self.centroid(g), q)), g));
                    }
                }
            }
        }
        count
    }

    /// Drop removed faces and the vertices no face uses, keeping order.
    fn finish(self, clean: &TriMesh) -> Result<Damaged, MeshError> {
        let Work {
            vertices,
            faces,
            mut removed,
            clean_of,
            ..
        } = self;
        removed.resize(faces.len(), false);
        let kept_faces: Vec<[usize; 3]> = faces
            .iter()
            .zip(&removed)
            .filter(|(_, &r)| !r)
            .map(|(f, _)| *f)
            .collect();
        if kept_faces.is_empty() {
            return Err(MeshError::InvalidArgument(
                "Damage: the damage would remove every face; ask for less".into(),
            ));
        }
        let mut new_id = vec![usize::MAX; vertices.len()];
        for f in &kept_faces {
            for &v in f {
                new_id[v] = 0;
            }
        }
        let mut next = 0;
        let mut out_vertices = Vec::with_capacity(vertices.len());
        let mut out_clean_of = Vec::with_capacity(vertices.len());
        for (v, id) in new_id.iter_mut().enumerate() {
            if *id == 0 {
                *id = next;
                next += 1;
                out_vertices.push(vertices[v]);
                out_clean_of.push(clean_of[v]);
            }
        }
        let out_faces = kept_faces.iter().map(|f| f.map(|v| new_id[v])).collect();
        let mesh = TriMesh::new(out_vertices, out_faces)?;
        // Each clean vertex: its first surviving copy, else the nearest
        // surviving clean vertex (in clean coordinates).
        let n_clean = clean.n_vertices();
        let mut damaged_of = vec![usize::MAX; n_clean];
        for (d, &c) in out_clean_of.iter().enumerate() {
            if damaged_of[c] == usize::MAX {
                damaged_of[c] = d;
            }
        }
        let survivors: Vec<usize> = (0..n_clean)
            .filter(|&c| damaged_of[c] != usize::MAX)
            .collect();
        let points: Vec<[f64; 3]> = survivors.iter().map(|&c| clean.vertices()[c]).collect();
        let tree = crate::spatial::KdTree::new(&points);
        for c in 0..n_clean {
            if damaged_of[c] == usize::MAX {
                damaged_of[c] = damaged_of[survivors[tree.nearest(clean.vertices()[c])]];
            }
        }
        Ok(Damaged {
            mesh,
            clean_of: out_clean_of,
            damaged_of,
        })
    }
}

/// A face and its distance, ordered so the heap pops the nearest first.
struct Near(f64, usize);

impl PartialEq for Near {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}
impl Eq for Near {}
impl PartialOrd for Near {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Near {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// Faces of each undirected edge (sorted endpoints).
fn edge_faces(faces: &[[usize; 3]]) -> HashMap<(usize, usize), Vec<usize>> {
    let mut map: HashMap<(usize, usize), Vec<usize>> = HashMap::with_capacity(faces.len() * 3 / 2);
    for (f, &[a, b, c]) in faces.iter().enumerate() {
        for (u, v) in [(a, b), (b, c), (c, a)] {
            map.entry((u.min(v), u.max(v))).or_default().push(f);
        }
    }
    map
}

/// Random faces of the clean part, no two sharing a vertex.
fn separated_faces(
    work: &Work,
    count: usize,
    rng: &mut SplitMix64,
) -> Result<Vec<usize>, MeshError> {
    let mut used = vec![false; work.vertices.len()];
    let mut chosen = Vec::with_capacity(count);
    for f in rng.distinct(work.faces.len(), work.faces.len()) {
        if chosen.len() == count {
            break;
        }
        let face = work.faces[f];
        if face.iter().any(|&v| used[v]) {
            continue;
        }
        for v in face {
            used[v] = true;
        }
        chosen.push(f);
    }
    if chosen.len() < count {
        return Err(MeshError::InvalidArgument(format!(
            "Damage: asked for {count} faces sharing no vertex, but the mesh has room for only {}",
            chosen.len()
        )));
    }
    Ok(chosen)
}

fn collapse_faces(work: &mut Work, count: usize, rng: &mut SplitMix64) -> Result<(), MeshError> {
    for f in separated_faces(work, count, rng)? {
        let c = work.centroid(f);
        for v in work.faces[f] {
            work.vertices[v] = c;
        }
    }
    Ok(())
}

fn add_fins(work: &mut Work, count: usize, h: f64, rng: &mut SplitMix64) -> Result<(), MeshError> {
    for f in separated_faces(work, count, rng)? {
        let [a, b, _] = work.faces[f];
        let n = work.normals[a];
        let p =
            std::array::from_fn(|d| 0.5 * (work.vertices[a][d] + work.vertices[b][d]) + h * n[d]);
        let new = work.add_vertex(p, a);
        work.faces.push([a, b, new]);
    }
    Ok(())
}

fn add_bow_ties(
    work: &mut Work,
    count: usize,
    h: f64,
    rng: &mut SplitMix64,
) -> Result<(), MeshError> {
    for f in separated_faces(work, count, rng)? {
        let [v, w, _] = work.faces[f];
        let n = work.normals[v];
        let t = sub(work.vertices[w], work.vertices[v]);
        let t = t.map(|x| x / norm(t).max(f64::MIN_POSITIVE));
        let base = work.vertices[v];
        let p = std::array::from_fn(|d| base[d] + h * n[d]);
        let q = std::array::from_fn(|d| base[d] + h * (n[d] + 0.5 * t[d]));
        let (p, q) = (work.add_vertex(p, v), work.add_vertex(q, v));
        work.faces.push([v, p, q]);
    }
    Ok(())
}

/// Needles: split edge (a, b) at `a + (b - a) / 1000`, and both faces on it.
/// Caps: a vertex just inside a face near an edge's midpoint, the face split
/// in three.
fn add_slivers(work: &mut Work, count: usize, rng: &mut SplitMix64) -> Result<(), MeshError> {
    const T: f64 = 1e-3;
    // Faces far enough apart that no split face is touched twice.
    let chosen = separated_faces(work, 2 * count, rng)?;
    let edge_faces = edge_faces(&work.faces);
    let mut touched = vec![false; work.faces.len()];
    let mut made = 0;
    for (i, &f) in chosen.iter().enumerate() {
        if made == count {
            break;
        }
        if touched[f] {
            continue;
        }
        let [a, b, c] = work.faces[f];
        let (pa, pb, pc) = (work.vertices[a], work.vertices[b], work.vertices[c]);
        if i % 2 == 0 {
            let key = (a.min(b), a.max(b));
            let others: Vec<usize> = edge_faces[&key]
                .iter()
                .copied()
                .filter(|&g| g != f)
                .collect();
            if others.len() > 1 || others.iter().any(|&g| touched[g]) {
                continue;
            }
            let p = work.add_vertex(std::array::from_fn(|d| pa[d] + T * (pb[d] - pa[d])), a);
            work.faces[f] = [a, p, c];
            work.faces.push([p, b, c]);
            touched[f] = true;
            if let Some(&g) = others.first() {
                let face = work.faces[g];
                let d = *face
                    .iter()
                    .find(|&&x| x != a && x != b)
                    .expect("a triangle");
                let k = face
                    .iter()
                    .position(|&x| x == b)
                    .expect("the other face has the edge");
                // Keep the other face's orientation: b -> a (consistent) or a -> b.
                if face[(k + 1) % 3] == a {
                    work.faces[g] = [b, p, d];
                    work.faces.push([p, a, d]);
                } else {
                    work.faces[g] = [a, p, d];
                    work.faces.push([p, b, d]);
                }
                touched[g] = true;
            }
        } else {
            let m: [f64; 3] = std::array::from_fn(|d| 0.5 * (pa[d] + pb[d]));
            let p = work.add_vertex(std::array::from_fn(|d| m[d] + T * (pc[d] - m[d])), a);
            work.faces[f] = [a, b, p];
            work.faces.push([b, c, p]);
            work.faces.push([c, a, p]);
            touched[f] = true;
        }
        made += 1;
    }
    work.removed.resize(work.faces.len(), false);
    Ok(())
}

fn unweld_seam(work: &mut Work, radius: f64, jitter: f64, rng: &mut SplitMix64) {
    let n_clean = work.normals.len();
    let center = work.vertices[rng.below(n_clean)];
    let normal = rng.unit_vector();
    let n_faces = work.faces.len();
    let side = |work: &Work, f: usize| -> Option<bool> {
        let c = work.centroid(f);
        (norm(sub(c, center)) <= radius).then(|| {
            let r = sub(c, center);
            dot(r, normal) > 0.0
        })
    };
    // Vertices used by a face on the positive side and by any other face.
    let mut on_positive = vec![false; work.vertices.len()];
    let mut on_other = vec![false; work.vertices.len()];
    for f in 0..n_faces {
        if work.removed[f] {
            continue;
        }
        let positive = side(work, f) == Some(true);
        for v in work.faces[f] {
            if positive {
                on_positive[v] = true;
            } else {
                on_other[v] = true;
            }
        }
    }
    let mut copy_of = HashMap::new();
    for f in 0..n_faces {
        if work.removed[f] || side(work, f) != Some(true) {
            continue;
        }
        for k in 0..3 {
            let v = work.faces[f][k];
            if !(on_positive[v] && on_other[v]) {
                continue;
            }
            let copy = *copy_of.entry(v).or_insert_with(|| {
                let p = work.vertices[v];
                let q = std::array::from_fn(|d| p[d] + jitter * rng.gaussian());
                let clean = work.clean_of[v];
                work.add_vertex(q, clean)
            });
            work.faces[f][k] = copy;
        }
    }
}

/// Octahedra of half-diagonal `size`, centred `offset` above random vertices.
fn add_debris(work: &mut Work, count: usize, size: f64, offset: f64, rng: &mut SplitMix64) {
    // The unit octahedron: corners (+-1, 0, 0), (0, +-1, 0), (0, 0, +-1).
    let octahedron = crate::primitives::octasphere(0).expect("the octahedron is valid");
    let n_clean = work.normals.len();
    for _ in 0..count {
        let anchor = rng.below(n_clean);
        let (p, n) = (work.vertices[anchor], work.normals[anchor]);
        let center: [f64; 3] = std::array::from_fn(|d| p[d] + offset * n[d]);
        let first = work.vertices.len();
        for corner in octahedron.vertices() {
            work.add_vertex(
                std::array::from_fn(|d| center[d] + size * corner[d]),
                anchor,
            );
        }
        for f in octahedron.faces() {
            work.faces.push(f.map(|k| first + k));
        }
    }
    work.removed.resize(work.faces.len(), false);
}
