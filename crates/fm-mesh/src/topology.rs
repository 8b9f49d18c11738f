//! Combinatorial structure of a triangle mesh: edges, boundaries, manifoldness,
//! connected components, adjacency.
//!
//! Every function accepts any valid [`TriMesh`], including non-manifold,
//! multi-component meshes and meshes with unreferenced vertices, and returns
//! results in a deterministic order (by vertex id, then face id). Memory is
//! linear in the mesh size.

use crate::vec3::distance;
use crate::TriMesh;
use std::collections::HashMap;

/// An undirected edge and the faces around it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Edge {
    /// The two endpoints, sorted ascending.
    pub vertices: [usize; 2],
    /// Faces containing the edge, ascending: 1 on a boundary, 2 inside a
    /// manifold surface, more at a non-manifold edge.
    pub faces: Vec<usize>,
    /// For each entry of `faces` (same order), the face's third vertex, the
    /// one opposite the edge.
    pub opposite: Vec<usize>,
}

/// One face-side of an edge: the sorted endpoints `(a, b)`, the face, the
/// vertex of that face opposite the edge, and whether the face traverses the
/// edge as `a -> b` (true) or `b -> a`.
#[derive(Debug, Clone, Copy)]
struct Side {
    a: usize,
    b: usize,
    face: usize,
    opposite: usize,
    a_to_b: bool,
}

/// All face-sides of all edges, sorted by (a, b, face), so each undirected
/// edge is a contiguous run `sides[starts[e]..starts[e + 1]]`.
struct EdgeTable {
    sides: Vec<Side>,
    starts: Vec<usize>,
}

impl EdgeTable {
    fn new(mesh: &TriMesh) -> Self {
        let mut sides = Vec::with_capacity(3 * mesh.n_faces());
        for (face, f) in mesh.faces().iter().enumerate() {
            for k in 0..3 {
                let (from, to, opposite) = (f[k], f[(k + 1) % 3], f[(k + 2) % 3]);
                sides.push(Side {
                    a: from.min(to),
                    b: from.max(to),
                    face,
                    opposite,
                    a_to_b: from < to,
                });
            }
        }
        // (a, b, face) is unique because a face never repeats a vertex.
        sides.sort_unstable_by_key(|s| (s.a, s.b, s.face));
        let mut starts = Vec::with_capacity(sides.len() / 2 + 2);
        for (i, s) in sides.iter().enumerate() {
            if i == 0 || (sides[i - 1].a, sides[i - 1].b) != (s.a, s.b) {
                starts.push(i);
            }
        }
        starts.push(sides.len());
        EdgeTable { sides, starts }
    }

    fn n_edges(&self) -> usize {
        self.starts.len() - 1
    }

    fn edge(&self, e: usize) -> &[Side] {
        &self.sides[self.starts[e]..self.starts[e + 1]]
    }

    fn iter(&self) -> impl Iterator<Item = &[Side]> + '_ {
        (0..self.n_edges()).map(move |e| self.edge(e))
    }
}

/// The unique undirected edges, #E, sorted by `(vertices[0], vertices[1])`.
pub fn edges(mesh: &TriMesh) -> Vec<Edge> {
    EdgeTable::new(mesh)
        .iter()
        .map(|run| Edge {
            vertices: [run[0].a, run[0].b],
            faces: run.iter().map(|s| s.face).collect(),
            opposite: run.iter().map(|s| s.opposite).collect(),
        })
        .collect()
}

/// Number of unique undirected edges, #E (without building [`Edge`]s).
pub fn n_edges(mesh: &TriMesh) -> usize {
    EdgeTable::new(mesh).n_edges()
}

/// Euclidean length of each edge of `edges` (as returned by [`edges`] for
/// this mesh), same order.
pub fn edge_lengths(mesh: &TriMesh, edges: &[Edge]) -> Vec<f64> {
    let v = mesh.vertices();
    edges
        .iter()
        .map(|e| distance(v[e.vertices[0]], v[e.vertices[1]]))
        .collect()
}

/// Mean length of the unique undirected edges (each edge counted once,
/// unlike [`crate::intrinsic_mesh::IntrinsicMesh::mean_edge_length`], which
/// counts interior edges twice).
pub fn mean_edge_length(mesh: &TriMesh) -> f64 {
    let table = EdgeTable::new(mesh);
    let v = mesh.vertices();
    let total: f64 = table
        .iter()
        .map(|run| distance(v[run[0].a], v[run[0].b]))
        .sum();
    total / table.n_edges() as f64
}

/// Edges with exactly one face, as sorted vertex pairs, ascending.
pub fn boundary_edges(mesh: &TriMesh) -> Vec<[usize; 2]> {
    EdgeTable::new(mesh)
        .iter()
        .filter(|run| run.len() == 1)
        .map(|run| [run[0].a, run[0].b])
        .collect()
}

/// Edges shared by more than two faces, as sorted vertex pairs, ascending.
pub fn non_manifold_edges(mesh: &TriMesh) -> Vec<[usize; 2]> {
    EdgeTable::new(mesh)
        .iter()
        .filter(|run| run.len() > 2)
        .map(|run| [run[0].a, run[0].b])
        .collect()
}

/// The boundary (edges with exactly one face) split into curves.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct BoundaryCurves {
    /// Closed loops: consecutive vertices (and the last and the first) are
    /// joined by a boundary edge; no vertex repeats within a loop. Each loop
    /// follows the orientation of its faces where they allow it.
    pub loops: Vec<Vec<usize>>,
    /// Open chains of boundary edges (first and last vertex differ and are
    /// not joined). They only occur where boundary edges meet a vertex an odd
    /// number of times, i.e. at non-manifold edges.
    pub open_chains: Vec<Vec<usize>>,
}

/// Ordered boundary curves; see [`BoundaryCurves`]. Every boundary edge lies
/// on exactly one loop or chain.
///
/// A vertex where several boundary loops touch (a "bowtie") appears in each
/// of them; the walk uses every boundary edge once, so it always terminates.
pub fn boundary_curves(mesh: &TriMesh) -> BoundaryCurves {
    let table = EdgeTable::new(mesh);
    // Boundary edges directed as their one face traverses them.
    let directed: Vec<[usize; 2]> = table
        .iter()
        .filter(|run| run.len() == 1)
        .map(|run| {
            let s = run[0];
            if s.a_to_b {
                [s.a, s.b]
            } else {
                [s.b, s.a]
            }
        })
        .collect();
    let n = mesh.n_vertices();
    // Incidence lists per vertex, outgoing edges before incoming ones, so a
    // single cursor scanning the list prefers to follow the face orientation.
    let mut offsets = vec![0usize; n + 1];
    for &[from, to] in &directed {
        offsets[from + 1] += 1;
        offsets[to + 1] += 1;
    }
    for i in 0..n {
        offsets[i + 1] += offsets[i];
    }
    let degree: Vec<usize> = (0..n).map(|i| offsets[i + 1] - offsets[i]).collect();
    let mut fill = offsets.clone();
    let mut incident = vec![0usize; 2 * directed.len()];
    for (e, &[from, _]) in directed.iter().enumerate() {
        incident[fill[from]] = e;
        fill[from] += 1;
    }
    for (e, &[_, to]) in directed.iter().enumerate() {
        incident[fill[to]] = e;
        fill[to] += 1;
    }

    let mut walker = Walker {
        directed: &directed,
        offsets: &offsets,
        incident: &incident,
        cursor: offsets[..n].to_vec(),
        used: vec![false; directed.len()],
        remaining: degree.clone(),
        position: vec![usize::MAX; n],
        curves: BoundaryCurves::default(),
    };
    // Walks from odd-degree vertices first: each ends at another odd vertex,
    // so chains come out whole and what remains decomposes into closed loops.
    for v in 0..n {
        while walker.remaining[v] % 2 == 1 {
            walker.walk(v);
        }
    }
    for &[from, _] in &directed {
        while walker.remaining[from] > 0 {
            walker.walk(from);
        }
    }
    walker.curves
}

struct Walker<'a> {
    directed: &'a [[usize; 2]],
    offsets: &'a [usize],
    incident: &'a [usize],
    cursor: Vec<usize>,
    used: Vec<bool>,
    remaining: Vec<usize>,
    /// Index of each vertex in the current path, `usize::MAX` if absent.
    position: Vec<usize>,
    curves: BoundaryCurves,
}

impl Walker<'_> {
    fn next_unused(&mut self, v: usize) -> Option<usize> {
        while self.cursor[v] < self.offsets[v + 1] {
            let e = self.incident[self.cursor[v]];
            if !self.used[e] {
                return Some(e);
            }
            self.cursor[v] += 1;
        }
        None
    }

    /// Walk unused boundary edges from `start` until stuck, cutting out a
    /// closed loop whenever the path returns to one of its own vertices.
    fn walk(&mut self, start: usize) {
        let mut path = vec![start];
        self.position[start] = 0;
        let mut current = start;
        while let Some(e) = self.next_unused(current) {
            self.used[e] = true;
            let [from, to] = self.directed[e];
            let next = if from == current { to } else { from };
            self.remaining[current] -= 1;
            self.remaining[next] -= 1;
            let p = self.position[next];
            if p != usize::MAX {
                let closed = path.split_off(p + 1);
                let mut lp = Vec::with_capacity(closed.len() + 1);
                lp.push(next);
                lp.extend(closed);
                for &w in &lp[1..] {
                    self.position[w] = usize::MAX;
                }
                self.curves.loops.push(lp);
            } else {
                self.position[next] = path.len();
                path.push(next);
            }
            current = next;
        }
        for &w in &path {
            self.position[w] = usize::MAX;
        }
        if path.len() >= 2 {
            self.curves.open_chains.push(path);
        }
    }
}

/// Closed boundary loops, each an ordered list of vertex ids (see
/// [`boundary_curves`]; open chains, which exist only at non-manifold edges,
/// are not included).
pub fn boundary_loops(mesh: &TriMesh) -> Vec<Vec<usize>> {
    boundary_curves(mesh).loops
}

/// Minimal union-find with path halving and union by size.
pub(crate) struct UnionFind {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl UnionFind {
    pub(crate) fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
            size: vec![1; n],
        }
    }

    pub(crate) fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    pub(crate) fn union(&mut self, x: usize, y: usize) {
        let (mut rx, mut ry) = (self.find(x), self.find(y));
        if rx == ry {
            return;
        }
        if self.size[rx] < self.size[ry] {
            std::mem::swap(&mut rx, &mut ry);
        }
        self.parent[ry] = rx;
        self.size[rx] += self.size[ry];
    }
}

/// Vertices whose incident faces do not form a single fan (a disk, or a
/// half-disk on the boundary): vertices on a non-manifold edge, and
/// "bowtie" vertices where separate fans meet. Ascending; unreferenced
/// vertices are not listed.
pub fn non_manifold_vertices(mesh: &TriMesh) -> Vec<usize> {
    let table = EdgeTable::new(mesh);
    let faces = mesh.faces();
    let corner = |face: usize, v: usize| {
        let f = faces[face];
        3 * face + f.iter().position(|&w| w == v).expect("vertex of face")
    };
    // Corners (face, vertex) are joined when their faces share an edge at
    // that vertex; a vertex is a single fan iff its corners form one class.
    let mut uf = UnionFind::new(3 * faces.len());
    let mut bad = vec![false; mesh.n_vertices()];
    for run in table.iter() {
        let (a, b) = (run[0].a, run[0].b);
        if run.len() > 2 {
            bad[a] = true;
            bad[b] = true;
        }
        for w in run.windows(2) {
            uf.union(corner(w[0].face, a), corner(w[1].face, a));
            uf.union(corner(w[0].face, b), corner(w[1].face, b));
        }
    }
    let mut root_of = vec![usize::MAX; mesh.n_vertices()];
    for (face, f) in faces.iter().enumerate() {
        for (k, &v) in f.iter().enumerate() {
            let r = uf.find(3 * face + k);
            if root_of[v] == usize::MAX {
                root_of[v] = r;
            } else if root_of[v] != r {
                bad[v] = true;
            }
        }
    }
    (0..mesh.n_vertices()).filter(|&v| bad[v]).collect()
}

/// Connected components of a mesh; see [`connected_components`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Components {
    /// Number of components (unreferenced vertices do not count).
    pub count: usize,
    /// #V: component of each vertex in `0..count`, `usize::MAX` for a vertex
    /// no face uses.
    pub vertex_label: Vec<usize>,
    /// #F: component of each face.
    pub face_label: Vec<usize>,
}

/// Components of the mesh as vertices connected through faces (two faces
/// sharing only a vertex are in one component). Labels are numbered in order
/// of each component's lowest vertex id.
pub fn connected_components(mesh: &TriMesh) -> Components {
    let n = mesh.n_vertices();
    let mut uf = UnionFind::new(n);
    let mut referenced = vec![false; n];
    for &[a, b, c] in mesh.faces() {
        uf.union(a, b);
        uf.union(a, c);
        referenced[a] = true;
        referenced[b] = true;
        referenced[c] = true;
    }
    let mut label_of_root = vec![usize::MAX; n];
    let mut vertex_label = vec![usize::MAX; n];
    let mut count = 0;
    for v in 0..n {
        if !referenced[v] {
            continue;
        }
        let r = uf.find(v);
        if label_of_root[r] == usize::MAX {
            label_of_root[r] = count;
            count += 1;
        }
        vertex_label[v] = label_of_root[r];
    }
    let face_label = mesh.faces().iter().map(|f| vertex_label[f[0]]).collect();
    Components {
        count,
        vertex_label,
        face_label,
    }
}

/// Vertices used by no face, ascending.
pub fn unreferenced_vertices(mesh: &TriMesh) -> Vec<usize> {
    let mut referenced = vec![false; mesh.n_vertices()];
    for f in mesh.faces() {
        for &v in f {
            referenced[v] = true;
        }
    }
    (0..mesh.n_vertices()).filter(|&v| !referenced[v]).collect()
}

/// #V neighbour lists: for each vertex, the vertices joined to it by an edge,
/// sorted ascending without repeats (empty for unreferenced vertices).
pub fn vertex_adjacency(mesh: &TriMesh) -> Vec<Vec<usize>> {
    let table = EdgeTable::new(mesh);
    let mut adjacency = vec![Vec::new(); mesh.n_vertices()];
    // Edges come sorted by (a, b), so vertex x first receives its smaller
    // neighbours (edges (a, x), ascending a), then its larger ones (edges
    // (x, b), ascending b): every list is sorted without a sort.
    for run in table.iter() {
        let (a, b) = (run[0].a, run[0].b);
        adjacency[a].push(b);
        adjacency[b].push(a);
    }
    debug_assert!(adjacency.iter().all(|l| l.windows(2).all(|w| w[0] < w[1])));
    adjacency
}

/// Faces with the same vertex set as an earlier face (whatever the
/// orientation), ascending. Keeping the first of each set and removing
/// these leaves no duplicates.
pub fn duplicate_faces(mesh: &TriMesh) -> Vec<usize> {
    let mut seen: HashMap<[usize; 3], usize> = HashMap::with_capacity(mesh.n_faces());
    let mut duplicates = Vec::new();
    for (face, f) in mesh.faces().iter().enumerate() {
        let mut key = *f;
        key.sort_unstable();
        if seen.insert(key, face).is_some() {
            duplicates.push(face);
        }
    }
    duplicates
}

/// Euler characteristic `V - E + F` of the surface the faces form: `V`
/// counts referenced vertices only (an unreferenced vertex is no part of the
/// surface). For an orientable manifold with `c` components, total genus `g`
/// and `b` boundary loops it equals `2c - 2g - b`.
pub fn euler_characteristic(mesh: &TriMesh) -> i64 {
    let v = mesh.n_vertices() - unreferenced_vertices(mesh).len();
    v as i64 - n_edges(mesh) as i64 + mesh.n_faces() as i64
}
