//! Orientation operators: antisymmetry, the sign under mirroring, and the
//! (anti)commutation of a map with them.

use fm_mesh::laplacian::cotan_laplacian;
use fm_mesh::primitives::icosphere;
use fm_mesh::{Laplacian, TriMesh};
use fm_spectral::eigen::{eigen_basis, EigenOptions};
use fm_spectral::maps::fmap_from_p2p;
use fm_spectral::orientation::{commutator_energy, orientation_operators, outward_sign};
use ndarray::{Array2, ArrayView2};

/// An icosphere stretched by a function that is even in x but not in y or
/// z: mirror symmetric about the plane x = 0 and about no other plane.
fn mirror_symmetric_blob() -> TriMesh {
    let sphere = icosphere(3).unwrap();
    let vertices = sphere
        .vertices()
        .iter()
        .map(|p| {
            let s = 1.0 + 0.25 * p[1] + 0.15 * p[2] * p[2] + 0.2 * p[0] * p[0] + 0.1 * p[1] * p[2];
            [0.8 * p[0] * s, 1.2 * p[1] * s, p[2] * s]
        })
        .collect();
    TriMesh::new(vertices, sphere.faces().to_vec()).unwrap()
}

/// For each vertex, the vertex at its mirror image `(-x, y, z)`.
fn mirror_permutation(mesh: &TriMesh) -> Vec<usize> {
    let v = mesh.vertices();
    v.iter()
        .map(|p| {
            let q = [-p[0], p[1], p[2]];
            let (best, d) = v
                .iter()
                .enumerate()
                .map(|(i, r)| (i, (0..3).map(|d| (r[d] - q[d]).powi(2)).sum::<f64>()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            assert!(d < 1e-20, "the blob is not mirror symmetric");
            best
        })
        .collect()
}

/// Smooth test functions: even in x (as the mirror needs for the
/// anticommutation test) and not.
fn functions(mesh: &TriMesh, even_in_x: bool) -> Array2<f64> {
    Array2::from_shape_fn((mesh.n_vertices(), 3), |(i, j)| {
        let p = mesh.vertices()[i];
        let x = if even_in_x { p[0] * p[0] } else { p[0] };
        match j {
            0 => x + 0.5 * p[1],
            1 => (p[2] + 0.3 * x).sin(),
            _ => p[1] * p[2] + x * p[1],
        }
    })
}

/// [`mirror_symmetric_blob`], its cotan Laplacian and first `k`
/// eigenfunctions.
fn blob_with_basis(k: usize) -> (TriMesh, Laplacian, fm_spectral::basis::Basis) {
    let mesh = mirror_symmetric_blob();
    let lap = cotan_laplacian(&mesh);
    let basis = eigen_basis(&lap, k, &EigenOptions::default()).unwrap();
    (mesh, lap, basis)
}

fn frobenius(a: ArrayView2<f64>) -> f64 {
    a.iter().map(|v| v * v).sum::<f64>().sqrt()
}

#[test]
fn operators_are_antisymmetric_on_a_closed_mesh() {
    let (mesh, _, basis) = blob_with_basis(30);
    let f = functions(&mesh, false);
    let ops = orientation_operators(&mesh, basis.vectors.view(), f.view(), 1.0).unwrap();
    assert_eq!(ops.len(), 3);
    for op in &ops {
        assert_eq!(op.dim(), (30, 30));
        let size = frobenius(op.view());
        assert!(size > 1e-3, "a nonconstant function has a nonzero operator");
        let sym = op + &op.t();
        assert!(
            frobenius(sym.view()) < 1e-10 * size,
            "O + O^T = {}",
            frobenius(sym.view())
        );
        // The constant function is in the kernel: column 0 vanishes.
        assert!(op.column(0).iter().all(|v| v.abs() < 1e-10 * size));
    }
}

#[test]
fn a_mirrored_mesh_gives_the_negated_operators_whatever_its_winding() {
    let (mesh, _, basis) = blob_with_basis(20);
    let f = functions(&mesh, false);
    let sign = outward_sign(&mesh);
    assert_eq!(sign, 1.0);
    let ops = orientation_operators(&mesh, basis.vectors.view(), f.view(), sign).unwrap();

    // Mirror x -> -x and renumber the vertices (new vertex i is old
    // vertex order[i]); the basis and functions follow the renumbering.
    let n = mesh.n_vertices();
    let order: Vec<usize> = (0..n).map(|i| (i * 7 + 3) % n).collect();
    let new_of_old = fm_test_support::inverse_permutation(&order);
    let vertices: Vec<[f64; 3]> = order
        .iter()
        .map(|&o| {
            let p = mesh.vertices()[o];
            [-p[0], p[1], p[2]]
        })
        .collect();
    let phi = basis.vectors.select(ndarray::Axis(0), &order);
    let g = f.select(ndarray::Axis(0), &order);
    for reverse_winding in [true, false] {
        let faces: Vec<[usize; 3]> = mesh
            .faces()
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|v| new_of_old[v]);
                if reverse_winding {
                    [a, c, b]
                } else {
                    [a, b, c]
                }
            })
            .collect();
        let mirrored = TriMesh::new(vertices.clone(), faces).unwrap();
        // Reversed winding keeps the normals outward; kept winding turns them in.
        let mirrored_sign = outward_sign(&mirrored);
        assert_eq!(mirrored_sign, if reverse_winding { 1.0 } else { -1.0 });
        let mirrored_ops =
            orientation_operators(&mirrored, phi.view(), g.view(), mirrored_sign).unwrap();
        for (o, m) in ops.iter().zip(&mirrored_ops) {
            let sum = o + m;
            assert!(
                frobenius(sum.view()) < 1e-10 * frobenius(o.view()),
                "reverse_winding {reverse_winding}: O + O_mirrored = {}",
                frobenius(sum.view())
            );
        }
    }
}

#[test]
fn the_mirror_symmetry_anticommutes_and_the_identity_commutes() {
    let k = 20;
    let (mesh, lap, basis) = blob_with_basis(k);
    let phi = basis.vectors.view();
    // Functions even in x are preserved by the mirror map, as corresponding
    // descriptors are by a correspondence.
    let f = functions(&mesh, true);
    let ops = orientation_operators(&mesh, phi, f.view(), outward_sign(&mesh)).unwrap();
    let pairs: Vec<_> = ops.iter().map(|o| (o.clone(), o.clone())).collect();
    let mirror = mirror_permutation(&mesh);
    let c_mirror = fmap_from_p2p(&mirror, phi, phi, &lap.mass).unwrap();
    let identity: Vec<usize> = (0..mesh.n_vertices()).collect();
    let c_identity = fmap_from_p2p(&identity, phi, phi, &lap.mass).unwrap();

    let preserving = commutator_energy(c_identity.view(), &pairs).unwrap();
    assert!(preserving < 1e-16, "identity: {preserving}");
    let as_preserving = commutator_energy(c_mirror.view(), &pairs).unwrap();
    let reversed: Vec<_> = ops.iter().map(|o| (o.clone(), -o)).collect();
    let as_reversing = commutator_energy(c_mirror.view(), &reversed).unwrap();
    let scale: f64 = ops.iter().map(|o| frobenius(o.view()).powi(2)).sum();
    assert!(
        as_reversing < 1e-3 * as_preserving && as_preserving > 0.5 * scale,
        "mirror: as preserving {as_preserving}, as reversing {as_reversing} (scale {scale})"
    );
}

#[test]
fn bad_inputs_are_errors() {
    let mesh = mirror_symmetric_blob();
    let n = mesh.n_vertices();
    let phi = Array2::<f64>::ones((n, 4));
    let f = Array2::<f64>::ones((n - 1, 1));
    assert!(orientation_operators(&mesh, phi.view(), f.view(), 1.0).is_err());
    let f = Array2::<f64>::ones((n, 1));
    assert!(orientation_operators(&mesh, phi.view(), f.view(), 0.5).is_err());
    let mut bad = f.clone();
    bad[[3, 0]] = f64::NAN;
    assert!(orientation_operators(&mesh, phi.view(), bad.view(), 1.0).is_err());
    let c = Array2::<f64>::eye(5);
    let pairs = vec![(Array2::<f64>::eye(4), Array2::<f64>::eye(4))];
    assert!(commutator_energy(c.view(), &pairs).is_err());
}
