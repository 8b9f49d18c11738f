//! Properties of the intrinsic-Delaunay (tufted) Laplacian of Sharp & Crane
//! 2020, and its spectrum on a real mesh against scipy's on
//! robust_laplacian's matrices.

use fm_mesh::geometry::total_area;
use fm_mesh::laplacian::intrinsic::{
    intrinsic_delaunay, intrinsic_laplacian, tufted_laplacian, DEFAULT_MOLLIFY_FACTOR,
    DELAUNAY_TOLERANCE,
};
use fm_mesh::laplacian::{cotan_laplacian, laplacian};
use fm_mesh::primitives::{icosphere_flat_subdivided, triangular_lattice};
use fm_mesh::{Laplacian, LaplacianKind, MeshError, TriMesh};
use sprs::CsMat;

// ---------------------------------------------------------------- meshes

/// Flat grid of equilateral triangles (acute, Delaunay, even across the
/// boundary of the tufted cover).
fn equilateral_grid(nx: usize, ny: usize) -> TriMesh {
    let h = 3f64.sqrt() / 2.0;
    offset_rows_grid(nx, ny, h)
}

/// Rows `j` of `nx` points at x = i + (j odd ? 0.5 : 0), y = j * h, strips
/// between rows split into triangles of base 1 and height `h`. With `h =
/// 0.1` every triangle has a 157 degree angle.
fn offset_rows_grid(nx: usize, ny: usize, h: f64) -> TriMesh {
    triangular_lattice(nx, ny, 1.0, h).unwrap()
}

/// A skinny grid with a fan of three obtuse fins glued on one interior
/// edge (non-manifold) and a duplicated face, a disjoint icosphere (several
/// components) and a zero-area face made of three collinear vertices.
fn hard_mesh() -> (TriMesh, f64) {
    let grid = offset_rows_grid(6, 5, 0.2);
    let sphere = icosphere_flat_subdivided(1).unwrap();
    let (mut v, mut f) = grid.clone().into_parts();
    // Interior edge of the grid: between rows 1 and 2.
    let (a, b) = (f[12][0], f[12][1]);
    let (pa, pb) = (v[a], v[b]);
    for (k, z) in [0.05, -0.3, 1.5].iter().enumerate() {
        v.push([
            (pa[0] + pb[0]) / 2.0,
            (pa[1] + pb[1]) / 2.0 + 0.1 * k as f64,
            *z,
        ]);
        f.push([a, b, v.len() - 1]);
    }
    let offset = v.len();
    let (sv, sf) = sphere.clone().into_parts();
    v.extend(sv.iter().map(|p| [p[0] + 10.0, p[1], p[2]]));
    f.extend(sf.iter().map(|t| t.map(|i| i + offset)));
    // A duplicated face: its copies tie in angle around each of its edges.
    f.push(f[3]);
    let c = v.len();
    v.extend([[0.0, 5.0, 0.0], [1.0, 5.0, 0.0], [3.0, 5.0, 0.0]]);
    f.push([c, c + 1, c + 2]);
    let mesh = TriMesh::new(v, f).unwrap();
    let area = total_area(&mesh);
    (mesh, area)
}

fn scaled(mesh: &TriMesh, s: f64) -> TriMesh {
    let (v, f) = mesh.clone().into_parts();
    TriMesh::new(v.iter().map(|p| p.map(|x| s * x)).collect(), f).unwrap()
}

// ---------------------------------------------------------------- checks

/// (row, col, value) of every stored entry of a CSC matrix.
fn entries(w: &CsMat<f64>) -> Vec<(usize, usize, f64)> {
    assert!(w.is_csc());
    let mut out = Vec::new();
    for (j, col) in w.outer_iterator().enumerate() {
        for (i, &x) in col.iter() {
            out.push((i, j, x));
        }
    }
    out
}

fn mat_vec(w: &CsMat<f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; w.rows()];
    for (i, j, a) in entries(w) {
        y[i] += a * x[j];
    }
    y
}

fn max_abs(w: &CsMat<f64>) -> f64 {
    w.data().iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Deterministic pseudo-random numbers in [-1, 1).
fn random_vector(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = fm_test_support::Rng::new(seed);
    (0..n).map(|_| rng.symmetric()).collect()
}

/// Symmetric, rows summing to 0 (constants in the kernel), off-diagonals
/// <= 0 up to the Delaunay tolerance, positive semi-definite, finite; mass
/// non-negative and summing to `area` within `area_tol` (relative).
fn check_intrinsic_properties(lap: &Laplacian, n: usize, area: f64, area_tol: f64) {
    let w = &lap.stiffness;
    assert_eq!(lap.kind, LaplacianKind::Intrinsic);
    assert_eq!((w.rows(), w.cols()), (n, n));
    assert_eq!(lap.mass.len(), n);
    let scale = max_abs(w);
    assert!(scale.is_finite() && scale > 0.0);

    let dense_lookup: std::collections::HashMap<(usize, usize), f64> = entries(w)
        .into_iter()
        .map(|(i, j, x)| ((i, j), x))
        .collect();
    let mut row_abs = vec![0.0; n];
    for (&(i, j), &x) in &dense_lookup {
        assert!(x.is_finite());
        row_abs[i] += x.abs();
        let xt = dense_lookup.get(&(j, i)).copied().unwrap_or(0.0);
        assert!(
            (x - xt).abs() <= 1e-12 * scale,
            "W[{i},{j}] = {x} but W[{j},{i}] = {xt}"
        );
        if i != j {
            // Each W_ij is minus half the sum of the weights of the (few)
            // cover edges between i and j, each >= -DELAUNAY_TOLERANCE.
            assert!(
                x <= 4.0 * DELAUNAY_TOLERANCE,
                "positive off-diagonal W[{i},{j}] = {x}"
            );
        }
    }
    let row_sums = mat_vec(w, &vec![1.0; n]);
    for (i, s) in row_sums.iter().enumerate() {
        assert!(
            s.abs() <= 1e-10 * row_abs[i].max(f64::MIN_POSITIVE),
            "row {i} sums to {s}"
        );
    }
    for seed in 0..5 {
        let x = random_vector(n, seed);
        let wx = mat_vec(w, &x);
        let energy: f64 = x.iter().zip(&wx).map(|(a, b)| a * b).sum();
        let x2: f64 = x.iter().map(|a| a * a).sum();
        assert!(energy >= -1e-12 * scale * x2, "x^T W x = {energy}");
    }
    assert!(lap.mass.iter().all(|&m| m >= 0.0 && m.is_finite()));
    let mass: f64 = lap.mass.iter().sum();
    assert!(
        (mass - area).abs() <= area_tol * area,
        "mass sums to {mass}, area is {area}"
    );
}

/// `max |a - b| <= rel * max |a|` over all entries.
fn assert_same_stiffness(a: &CsMat<f64>, b: &CsMat<f64>, rel: f64) {
    let scale = max_abs(a);
    let lookup = |m: &CsMat<f64>| -> std::collections::HashMap<(usize, usize), f64> {
        entries(m)
            .into_iter()
            .map(|(i, j, x)| ((i, j), x))
            .collect()
    };
    let (la, lb) = (lookup(a), lookup(b));
    for key in la.keys().chain(lb.keys()) {
        let (x, y) = (
            la.get(key).copied().unwrap_or(0.0),
            lb.get(key).copied().unwrap_or(0.0),
        );
        assert!((x - y).abs() <= rel * scale, "entry {key:?}: {x} vs {y}");
    }
}

fn max_off_diagonal(w: &CsMat<f64>) -> f64 {
    entries(w)
        .into_iter()
        .filter(|&(i, j, _)| i != j)
        .map(|(_, _, x)| x)
        .fold(f64::NEG_INFINITY, f64::max)
}

// ---------------------------------------------------------------- tests

#[test]
fn delaunay_meshes_give_the_cotan_laplacian() {
    for mesh in [
        icosphere_flat_subdivided(3).unwrap(),
        equilateral_grid(9, 8),
    ] {
        let cotan = cotan_laplacian(&mesh);
        let intrinsic = intrinsic_laplacian(&mesh, DEFAULT_MOLLIFY_FACTOR).unwrap();
        check_intrinsic_properties(&intrinsic, mesh.n_vertices(), total_area(&mesh), 1e-12);
        assert_same_stiffness(&cotan.stiffness, &intrinsic.stiffness, 1e-8);
        for (a, b) in cotan.mass.iter().zip(&intrinsic.mass) {
            assert!((a - b).abs() <= 1e-8 * a, "{a} vs {b}");
        }
    }
}

#[test]
fn obtuse_grid_loses_its_positive_off_diagonals() {
    let mesh = offset_rows_grid(10, 12, 0.1);
    let cotan = cotan_laplacian(&mesh);
    assert!(
        max_off_diagonal(&cotan.stiffness) > 1.0,
        "the skinny grid should have strongly negative cotan weights"
    );
    let intrinsic = intrinsic_laplacian(&mesh, DEFAULT_MOLLIFY_FACTOR).unwrap();
    check_intrinsic_properties(&intrinsic, mesh.n_vertices(), total_area(&mesh), 1e-12);
    assert!(max_off_diagonal(&intrinsic.stiffness) <= 4.0 * DELAUNAY_TOLERANCE);
    // Same operator on linear functions in the interior of a flat mesh: both
    // discretizations are exact on them (W x = 0 away from the boundary).
    let x: Vec<f64> = mesh
        .vertices()
        .iter()
        .map(|p| 0.3 * p[0] - 2.0 * p[1])
        .collect();
    // Intrinsic edges reach two rows up or down (the shortest lattice vector is
    // (0, 0.2)), and near the boundary the cover's edges may run through the
    // mirrored back sheet, where the function is not linear: keep away.
    let boundary = |p: [f64; 3]| p[0] < 1.6 || p[0] > 7.9 || p[1] < 0.35 || p[1] > 0.75;
    let wx = mat_vec(&intrinsic.stiffness, &x);
    for (i, p) in mesh.vertices().iter().enumerate() {
        if !boundary(*p) {
            assert!(
                wx[i].abs() < 1e-9,
                "vertex {i} at {p:?}: (W x)_i = {}",
                wx[i]
            );
        }
    }
}

#[test]
fn flat_quad_with_the_wrong_diagonal_gets_the_delaunay_one() {
    // Kite a=(-1,0), b=(1,0), c=(0,0.6), d=(0,-0.6): the diagonal a-b faces
    // two 118 degree angles; the Delaunay diagonal c-d gives acute triangles.
    let v = vec![
        [-1.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 0.6, 0.0],
        [0.0, -0.6, 0.0],
    ];
    let wrong = TriMesh::new(v.clone(), vec![[0, 1, 2], [1, 0, 3]]).unwrap();
    let right = TriMesh::new(v, vec![[0, 3, 2], [1, 2, 3]]).unwrap();
    let intrinsic = intrinsic_laplacian(&wrong, DEFAULT_MOLLIFY_FACTOR).unwrap();
    check_intrinsic_properties(&intrinsic, 4, 1.2, 1e-12);
    assert_same_stiffness(
        &cotan_laplacian(&right).stiffness,
        &intrinsic.stiffness,
        1e-12,
    );
    assert!(max_off_diagonal(&cotan_laplacian(&wrong).stiffness) > 0.0);
}

#[test]
fn obtuse_triangle_alone_flips_across_its_boundary() {
    // The cover of one triangle is a two-sided "pillow"; its edge opposite an
    // obtuse corner c faces that angle twice, so it flips into a loop around
    // c. What remains: edges b-c and a-c, each seen from the isosceles
    // triangle (c, c, b) resp. (c, c, a) with base twice the height h of c,
    // so with weight (cot beta + cot beta) / 2 = h / |foot - b|, halved.
    let (h, foot) = (0.3, 0.6);
    let mesh = TriMesh::new(
        vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [foot, h, 0.0]],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let lap = intrinsic_laplacian(&mesh, DEFAULT_MOLLIFY_FACTOR).unwrap();
    check_intrinsic_properties(&lap, 3, h, 1e-12);
    let w = lap.stiffness.to_dense();
    assert!(w[[0, 1]].abs() < 1e-12, "{}", w[[0, 1]]);
    assert!((w[[0, 2]] + 0.5 * h / foot).abs() < 1e-12, "{}", w[[0, 2]]);
    assert!(
        (w[[1, 2]] + 0.5 * h / (2.0 - foot)).abs() < 1e-12,
        "{}",
        w[[1, 2]]
    );
}

#[test]
fn nonmanifold_book_of_three_pages() {
    let mesh = fm_test_support::three_pages();
    let lap = intrinsic_laplacian(&mesh, DEFAULT_MOLLIFY_FACTOR).unwrap();
    check_intrinsic_properties(&lap, 5, total_area(&mesh), 1e-12);
    // Every page is connected to the others only through the spine 0-1.
    let w = lap.stiffness.to_dense();
    for (p, q) in [(2, 3), (2, 4), (3, 4)] {
        assert_eq!(w[[p, q]], 0.0);
    }
    assert!(w[[0, 2]] < 0.0 && w[[1, 3]] < 0.0 && w[[0, 4]] < 0.0);
    // No angle here exceeds 90 degrees and no two around the spine sum past
    // 180, so nothing flips: the three cover edges over the spine then carry
    // (cot a + cot b) / 2 for the three page pairs, halved: the sum of the
    // pages' cot / 2, which is what the cotan Laplacian adds up too.
    assert_same_stiffness(&cotan_laplacian(&mesh).stiffness, &lap.stiffness, 1e-12);
}

#[test]
fn hard_mesh_with_fins_components_and_a_zero_area_face() {
    let (mesh, area) = hard_mesh();
    let lap = intrinsic_laplacian(&mesh, DEFAULT_MOLLIFY_FACTOR).unwrap();
    // The collinear face has no slack at all, so mollification lengthens
    // every edge by exactly delta = 1e-5 * mean edge length (over distinct
    // edges). That gives the collinear face an area of order sqrt(delta),
    // 4e-4 of the total here; flips keep the total.
    let mut distinct = std::collections::BTreeSet::new();
    for f in mesh.faces() {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            distinct.insert((a.min(b), a.max(b)));
        }
    }
    let v = mesh.vertices();
    let dist = |a: usize, b: usize| {
        ((v[a][0] - v[b][0]).powi(2) + (v[a][1] - v[b][1]).powi(2) + (v[a][2] - v[b][2]).powi(2))
            .sqrt()
    };
    let delta = DEFAULT_MOLLIFY_FACTOR * distinct.iter().map(|&(a, b)| dist(a, b)).sum::<f64>()
        / distinct.len() as f64;
    let mollified_area: f64 = mesh
        .faces()
        .iter()
        .map(|&[a, b, c]| {
            let (x, y, z) = (dist(a, b) + delta, dist(b, c) + delta, dist(c, a) + delta);
            let s = (x + y + z) / 2.0;
            (s * (s - x) * (s - y) * (s - z)).sqrt()
        })
        .sum();
    assert!(mollified_area > area * (1.0 + 1e-4));
    check_intrinsic_properties(&lap, mesh.n_vertices(), mollified_area, 1e-10);
    // The zero-area face gets mass, and its vertices are coupled only among
    // themselves (a separate component).
    let n = mesh.n_vertices();
    let (c0, c2) = (n - 3, n - 1);
    assert!(lap.mass[c0] > 0.0 && lap.mass[c2] > 0.0);
    let x: Vec<f64> = (0..n).map(|i| if i >= n - 3 { 1.0 } else { 0.0 }).collect();
    assert!(mat_vec(&lap.stiffness, &x).iter().all(|y| y.abs() < 1e-9));
    // So is the sphere: the indicator of each component is in the kernel.
    let x: Vec<f64> = (0..n)
        .map(|i| {
            if (n - 45..n - 3).contains(&i) {
                1.0
            } else {
                0.0
            }
        })
        .collect();
    assert!(mat_vec(&lap.stiffness, &x).iter().all(|y| y.abs() < 1e-9));
}

#[test]
fn scale_invariance() {
    let (mesh, _) = hard_mesh();
    let base = intrinsic_laplacian(&mesh, DEFAULT_MOLLIFY_FACTOR).unwrap();
    let big = intrinsic_laplacian(&scaled(&mesh, 1e3), DEFAULT_MOLLIFY_FACTOR).unwrap();
    assert_same_stiffness(&base.stiffness, &big.stiffness, 1e-8);
    for (a, b) in base.mass.iter().zip(&big.mass) {
        assert!((b - 1e6 * a).abs() <= 1e-8 * 1e6 * a, "{a} vs {b}");
    }
}

#[test]
fn double_cover_has_twice_the_faces_and_area() {
    let (mesh, _) = hard_mesh();
    let cover = intrinsic_delaunay(&mesh, DEFAULT_MOLLIFY_FACTOR).unwrap();
    assert_eq!(cover.n_vertices, mesh.n_vertices());
    assert_eq!(cover.faces.len(), 2 * mesh.n_faces());
    let lap = intrinsic_laplacian(&mesh, DEFAULT_MOLLIFY_FACTOR).unwrap();
    let cover_area: f64 = (0..cover.faces.len()).map(|f| cover.face_area(f)).sum();
    let mass: f64 = lap.mass.iter().sum();
    assert!((cover_area - 2.0 * mass).abs() < 1e-12 * cover_area);
    for (f, l) in cover.lengths.iter().enumerate() {
        assert!(cover.face_area(f) > 0.0, "cover face {f} has lengths {l:?}");
    }
    // The cover's own cotan Laplacian, halved, is the returned one.
    assert_same_stiffness(&tufted_laplacian(&cover).stiffness, &lap.stiffness, 0.0);
    let full = cover.cotan_laplacian(LaplacianKind::Intrinsic);
    let mut halved = full.stiffness.clone();
    halved.map_inplace(|w| 0.5 * w);
    assert_same_stiffness(&halved, &lap.stiffness, 1e-14);
    for (a, b) in full.mass.iter().zip(&lap.mass) {
        assert!((0.5 * a - b).abs() <= 1e-14 * a, "{a} vs {b}");
    }
    // And `laplacian(.., Intrinsic)` is this one with the default factor.
    let via_kind = laplacian(&mesh, LaplacianKind::Intrinsic).unwrap();
    assert_same_stiffness(&via_kind.stiffness, &lap.stiffness, 0.0);
}

#[test]
fn bad_arguments_and_unmollified_degenerate_faces_are_typed_errors() {
    let mesh = fm_test_support::three_pages();
    for bad in [-1e-5, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            intrinsic_laplacian(&mesh, bad),
            Err(MeshError::InvalidArgument(_))
        ));
    }
    let (mesh, _) = hard_mesh();
    let err = intrinsic_laplacian(&mesh, 0.0).unwrap_err();
    assert!(
        matches!(err, MeshError::DegenerateIntrinsicFace { face, .. } if face == mesh.n_faces() - 1),
        "{err}"
    );
    assert!(err.to_string().contains("mollify_factor"));
}

// ------------------------------------------- spectrum of a real mesh

/// Minimal OFF reader (vertices and triangles), independent of `fm_mesh::io`.
fn read_off(path: &str) -> TriMesh {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut tokens = text
        .lines()
        .map(|l| l.split('#').next().unwrap())
        .flat_map(str::split_whitespace);
    assert_eq!(tokens.next(), Some("OFF"));
    let mut count = || tokens.next().unwrap().parse::<usize>().unwrap();
    let (nv, nf, _) = (count(), count(), count());
    let mut numbers = text
        .lines()
        .map(|l| l.split('#').next().unwrap())
        .flat_map(str::split_whitespace)
        .skip(4);
    let mut vertices = Vec::with_capacity(nv);
    for _ in 0..nv {
        let mut p = [0.0; 3];
        for x in &mut p {
            *x = numbers.next().unwrap().parse().unwrap();
        }
        vertices.push(p);
    }
    let mut faces = Vec::with_capacity(nf);
    for _ in 0..nf {
        assert_eq!(numbers.next(), Some("3"));
        let mut f = [0; 3];
        for i in &mut f {
            *i = numbers.next().unwrap().parse().unwrap();
        }
        faces.push(f);
    }
    TriMesh::new(vertices, faces).unwrap()
}

/// The numbers of the `"eigenvalues"` array inside the `"<key>": {` object.
fn reference_eigenvalues(json: &str, key: &str) -> Vec<f64> {
    let start = json
        .find(&format!("\"{key}\": {{"))
        .expect("key in reference JSON");
    let rest = &json[start..];
    let open = rest.find('[').unwrap();
    let close = rest.find(']').unwrap();
    rest[open + 1..close]
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect()
}

/// The `k` smallest eigenvalues of `W x = lambda A x` by subspace iteration
/// with the shifted inverse `(W + sigma A)^-1 A` on a block of `block`
/// vectors, A-orthonormalized and Rayleigh-Ritz projected each step. The
/// error of eigenvalue i shrinks like ((lambda_i + sigma) / (lambda_block +
/// sigma))^(2 iterations).
fn smallest_eigenvalues(lap: &Laplacian, k: usize, block: usize, iterations: usize) -> Vec<f64> {
    use faer::linalg::solvers::Solve;
    let n = lap.mass.len();
    let mass = &lap.mass;
    let sigma = 1e-2;
    let mut shifted = sprs::TriMat::new((n, n));
    for (i, j, x) in entries(&lap.stiffness) {
        shifted.add_triplet(i, j, x);
    }
    for (i, m) in mass.iter().enumerate() {
        shifted.add_triplet(i, i, sigma * m);
    }
    let shifted: CsMat<f64> = shifted.to_csc();
    let llt = fm_mesh::linalg::faer_sparse_view(&shifted)
        .sp_cholesky(faer::Side::Lower)
        .expect("W + sigma A is positive definite");
    let a_dot = |x: &[f64], y: &[f64]| -> f64 {
        x.iter().zip(y).zip(mass).map(|((a, b), m)| a * b * m).sum()
    };

    let mut x: Vec<Vec<f64>> = (0..block)
        .map(|j| random_vector(n, 1000 + j as u64))
        .collect();
    let mut ritz = Vec::new();
    for _ in 0..iterations {
        // y = (W + sigma A)^-1 A x
        let mut y = faer::Mat::<f64>::from_fn(n, block, |i, j| mass[i] * x[j][i]);
        llt.solve_in_place(y.as_mut());
        let mut y: Vec<Vec<f64>> = (0..block).map(|j| y.col_as_slice(j).to_vec()).collect();
        // A-orthonormalize (Gram-Schmidt, twice for stability).
        for _ in 0..2 {
            for j in 0..block {
                let (done, rest) = y.split_at_mut(j);
                let yj = &mut rest[0];
                for yp in done.iter() {
                    let d = a_dot(yj, yp);
                    yj.iter_mut().zip(yp).for_each(|(a, b)| *a -= d * b);
                }
                let norm = a_dot(yj, yj).sqrt();
                yj.iter_mut().for_each(|a| *a /= norm);
            }
        }
        // Rayleigh-Ritz on H = Y^T W Y.
        let wy: Vec<Vec<f64>> = y.iter().map(|yj| mat_vec(&lap.stiffness, yj)).collect();
        let h = faer::Mat::<f64>::from_fn(block, block, |a, b| {
            let dot = |p: &[f64], q: &[f64]| p.iter().zip(q).map(|(s, t)| s * t).sum::<f64>();
            0.5 * (dot(&y[a], &wy[b]) + dot(&y[b], &wy[a]))
        });
        let eig = h.self_adjoint_eigen(faer::Side::Lower).unwrap();
        let u = eig.U();
        ritz = (0..block).map(|j| eig.S()[j]).collect();
        x = (0..block)
            .map(|c| {
                let mut col = vec![0.0; n];
                for (p, yp) in y.iter().enumerate() {
                    let coefficient = u[(p, c)];
                    col.iter_mut()
                        .zip(yp)
                        .for_each(|(a, b)| *a += coefficient * b);
                }
                col
            })
            .collect();
    }
    ritz.truncate(k);
    ritz
}

#[test]
fn faust_spectrum_matches_robust_laplacian_with_scipy() {
    let path = fm_test_support::shared_path("data/faust_r/tr_reg_000.off");
    let mesh = read_off(&path.to_string_lossy());
    // Center and scale to unit area (centering does not change the spectrum).
    let scale = 1.0 / total_area(&mesh).sqrt();
    let n = mesh.n_vertices() as f64;
    let mean = mesh.vertices().iter().fold([0.0; 3], |m, p| {
        [m[0] + p[0] / n, m[1] + p[1] / n, m[2] + p[2] / n]
    });
    let (v, f) = mesh.into_parts();
    let v = v
        .iter()
        .map(|p| [0, 1, 2].map(|k| scale * (p[k] - mean[k])))
        .collect();
    let mesh = TriMesh::new(v, f).unwrap();

    let lap = intrinsic_laplacian(&mesh, DEFAULT_MOLLIFY_FACTOR).unwrap();
    check_intrinsic_properties(&lap, mesh.n_vertices(), 1.0, 1e-4);
    let ours = smallest_eigenvalues(&lap, 11, 20, 12);

    let json = fm_test_support::read_text(&fm_test_support::shared_path(
        "reference/spectrum_faust_r_tr_reg_000.json",
    ));
    let reference = reference_eigenvalues(&json, "intrinsic");
    let cotan_reference = reference_eigenvalues(&json, "cotan");
    assert!(ours[0].abs() < 1e-8, "first eigenvalue {}", ours[0]);
    let mut worst_intrinsic = 0.0_f64;
    let mut worst_cotan = 0.0_f64;
    for i in 1..11 {
        worst_intrinsic = worst_intrinsic.max((ours[i] - reference[i]).abs() / reference[i]);
        worst_cotan = worst_cotan.max((ours[i] - cotan_reference[i]).abs() / cotan_reference[i]);
    }
    // Measured: 4e-14 against robust_laplacian + scipy; the cotan spectrum is
    // 2e-6 away, so this tolerance tells the two Laplacians apart.
    assert!(
        worst_intrinsic < 1e-9 && worst_cotan > 1e3 * worst_intrinsic,
        "relative errors {worst_intrinsic:e} (intrinsic), {worst_cotan:e} (cotan); eigenvalues {ours:?} vs {reference:?}"
    );
}
