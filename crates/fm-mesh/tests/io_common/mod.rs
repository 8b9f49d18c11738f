//! Shared helpers of the io_* tests: a generated mesh with awkward numbers,
//! bitwise mesh comparison, paths to the shared data, the truncated-file
//! check.
#![allow(dead_code, unused_imports)]

use fm_mesh::primitives;
use fm_mesh::TriMesh;
use std::path::PathBuf;

/// `err` is a truncated file, at `line` (None: a binary file, no line).
pub fn assert_truncated_at(err: &fm_mesh::MeshError, line: Option<usize>) {
    assert!(
        matches!(err, fm_mesh::MeshError::Truncated { line: l, .. } if *l == line),
        "{err:?}"
    );
}

/// A real mesh of the shared data set (never copied into the repository);
/// a missing file fails the test, naming it.
pub fn shared_data(relative: &str) -> PathBuf {
    fm_test_support::shared_path(&format!("data/{relative}"))
}

pub use fm_test_support::Rng;

/// A torus of `n x m` quads split into triangles, its coordinates jittered so
/// they need all 17 significant digits, plus a few values whose decimal form
/// is awkward (subnormal, huge, negative zero).
pub fn torus(n: usize, m: usize) -> TriMesh {
    let mut rng = Rng::new(7);
    let (mut vertices, faces) = primitives::torus(n, m, 1.0, 0.3).unwrap().into_parts();
    for (k, p) in vertices.iter_mut().enumerate() {
        // Jitter the tube radius (along the ring direction) and the height.
        let u = (k / m) as f64 / n as f64 * std::f64::consts::TAU;
        let radial = 1e-3 * rng.uniform();
        *p = [
            p[0] + radial * u.cos(),
            p[1] + radial * u.sin(),
            p[2] + 1e-3 * rng.uniform(),
        ];
    }
    vertices[0][2] = -0.0;
    vertices[1][0] = 4.9e-320; // subnormal
    vertices[2][1] = 1.2345678901234567e25;
    vertices[3][2] = -1e-7;
    TriMesh::new(vertices, faces).unwrap()
}

/// One colour per vertex, covering 0 and 255.
pub fn colors(n_vertices: usize) -> Vec<[u8; 3]> {
    (0..n_vertices)
        .map(|i| {
            [
                (i * 37 % 256) as u8,
                (255 - i % 256) as u8,
                (i * i % 256) as u8,
            ]
        })
        .collect()
}

/// Same faces and bit-identical coordinates (so -0.0 and 0.0 differ).
pub fn assert_same_mesh(a: &TriMesh, b: &TriMesh) {
    assert_eq!(a.n_vertices(), b.n_vertices(), "vertex count");
    assert_eq!(a.faces(), b.faces(), "faces");
    for (v, (p, q)) in a.vertices().iter().zip(b.vertices()).enumerate() {
        for axis in 0..3 {
            assert_eq!(
                p[axis].to_bits(),
                q[axis].to_bits(),
                "vertex {v} axis {axis}: {} vs {}",
                p[axis],
                q[axis]
            );
        }
    }
}
