//! # fm-mesh
//!
//! The mesh layer of the shape-matching toolkit. It owns:
//! - [`TriMesh`], a validated triangle mesh (f64 coordinates, 0-based faces);
//! - [`vertex_map`]: [`VertexMap`], a validated pointwise map between two
//!   vertex sets that knows both sizes, and the one validator of maps given
//!   as slices;
//! - [`io`]: reading OFF / OBJ / PLY and writing them (atomically), with typed
//!   errors that name the file and the line or element, and
//!   [`io::ids`]: every text file of vertex ids (landmarks, maps, `.vts`)
//!   and the functional-map matrices;
//! - [`report`]: what is unusual about a valid mesh (components, boundaries,
//!   non-manifold edges, degenerate faces...), and [`preprocess`]: the recorded
//!   clean-up (welding coincident vertices, collapsed and duplicate faces,
//!   unreferenced vertices, largest component, centering, unit area);
//! - [`damage`]: damaged copies of clean meshes (collapsed faces, holes,
//!   noise, non-manifold fins, slivers, unwelded seams, debris, extreme
//!   coordinates) with their correspondence to the clean vertices, for tests;
//! - [`geometry`] and [`topology`]: areas, normals, edges, boundary loops;
//! - [`laplacian`](mod@laplacian): cotangent and intrinsic-Delaunay Laplacians;
//! - [`intrinsic_mesh`]: a triangulation known by its edge lengths, the one
//!   type the intrinsic Laplacian and the heat method compute on;
//! - [`geodesic`]: heat-method and Dijkstra geodesic distances;
//! - [`primitives`]: generated spheres, torus, grids and lattices with known
//!   geometry, for tests, examples and benches;
//! - [`subdivide`]: midpoint subdivision (1 -> 4 triangles, original vertex
//!   ids first), to build large meshes whose ground truth is the input's;
//! - [`linalg`]: zero-copy bridges from the interchange types (ndarray, sprs)
//!   to faer, which computes inside, and the one sparse SPD factorization
//!   ([`linalg::SpdFactor`]);
//! - [`vec3`]: 3-vector arithmetic on `[f64; 3]` (`sub`, `dot`, `cross`,
//!   `norm`, ...), defined once for the workspace;
//! - [`rng`]: the one seeded random generator (splitmix64) for generated
//!   data: damage, sampled pairs, test inputs.

pub mod damage;
mod error;
pub mod geodesic;
pub mod geometry;
pub mod intrinsic_mesh;
pub mod io;
pub mod laplacian;
pub mod linalg;
mod mesh;
pub mod preprocess;
pub mod primitives;
pub mod report;
pub mod rng;
mod spatial;
pub mod subdivide;
pub mod topology;
pub mod vec3;
pub mod vertex_map;

pub use error::MeshError;
pub use laplacian::{laplacian, Laplacian, LaplacianKind};
pub use mesh::TriMesh;
pub use vertex_map::{VertexMap, VertexMapError};
