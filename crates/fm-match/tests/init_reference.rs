//! The 5-landmark initialization against the reference's initial maps
//! (pyFM's FunctionalMapping fit + get_p2p, both directions) on the four
//! shared pairs, from the reference's own landmark files.

mod common;

use common::{read, read_landmarks, read_map, shared};
use fm_match::init::{self, FitSolver, LandmarkInitOptions};
use fm_match::{Shape, ShapeOptions};
use fm_mesh::LaplacianKind;

/// The reference processes with the intrinsic-Delaunay Laplacian; the 5 x 5
/// fit needs only the first 5 eigenpairs.
fn shape(path: &str) -> Shape {
    let shape = Shape::new(
        read(&shared(path)),
        &ShapeOptions {
            laplacian: LaplacianKind::Intrinsic,
            ..Default::default()
        },
    )
    .unwrap();
    shape.basis(5).unwrap();
    shape
}

fn fraction_equal(a: &[usize], b: &[usize]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).filter(|(x, y)| x == y).count() as f64 / a.len() as f64
}

/// (fraction of p2p_12 equal to the reference's src_to_tgt, same for p2p_21).
fn agreement(case: &str, src: &str, tgt: &str, opts: &LandmarkInitOptions) -> (f64, f64) {
    let s1 = shape(src);
    let s2 = shape(tgt);
    let maps = format!("reference/maps/{case}");
    let landmarks: Vec<(usize, usize)> = read_landmarks(&shared(&format!("{maps}_landmarks.txt")))
        .into_iter()
        .map(|(a, b)| {
            (
                s1.processed_vertex(a).unwrap(),
                s2.processed_vertex(b).unwrap(),
            )
        })
        .collect();
    let ours = init::from_landmarks(&s1, &s2, &landmarks, opts).unwrap();
    let src_to_tgt = s1.map_to_original(&ours.p2p_12, &s2).unwrap();
    let tgt_to_src = s2.map_to_original(&ours.p2p_21, &s1).unwrap();
    let ref_12 = read_map(&shared(&format!("{maps}_init_src_to_tgt.txt")));
    let ref_21 = read_map(&shared(&format!("{maps}_init_tgt_to_src.txt")));
    let got = (
        fraction_equal(src_to_tgt.as_slice(), &ref_12),
        fraction_equal(tgt_to_src.as_slice(), &ref_21),
    );
    eprintln!("{case}: src_to_tgt {:.4}, tgt_to_src {:.4}", got.0, got.1);
    got
}

/// Both directions agree with the reference on at least `at_least` of the vertices
/// (measured: 1.0000 both ways on the FAUST_r pairs and lion -> cat).
fn check(case: &str, src: &str, tgt: &str, at_least: f64) {
    let (a12, a21) = agreement(case, src, tgt, &LandmarkInitOptions::default());
    assert!(
        a12 >= at_least && a21 >= at_least,
        "{case}: agreement with the reference init {a12:.4} (src_to_tgt), {a21:.4} (tgt_to_src), \
         expected >= {at_least}"
    );
}

#[test]
fn faust_r_041_051_reproduces_the_reference_init() {
    check(
        "faust_r_tr_reg_041_tr_reg_051",
        "data/faust_r/tr_reg_041.off",
        "data/faust_r/tr_reg_051.off",
        0.995,
    );
}

#[test]
fn faust_r_012_002_reproduces_the_reference_init() {
    check(
        "faust_r_tr_reg_012_tr_reg_002",
        "data/faust_r/tr_reg_012.off",
        "data/faust_r/tr_reg_002.off",
        0.995,
    );
}

// Measured 0.9982 / 0.9994: our intrinsic Laplacian of man_01 differs from
// robust_laplacian's at 8 vertices (lumped masses, different Delaunay flips),
// which moves the 5 x 5 basis by ~1e-5 on that mesh.
#[test]
fn tosca_gorilla_man_reproduces_the_reference_init() {
    check(
        "tosca_8_gorilla_01_8_man_01",
        "data/tosca_noniso_r/8_gorilla_01.off",
        "data/tosca_noniso_r/8_man_01.off",
        0.99,
    );
}

#[test]
fn lion_cat_reproduces_the_reference_init() {
    check(
        "lion_cat_lion-00_cat-00",
        "data/lion_cat/lion-00.off",
        "data/lion_cat/cat-00.off",
        0.995,
    );
}

#[test]
fn the_exact_minimizer_nearly_reproduces_the_reference_init() {
    // The reference's L-BFGS-B stops ~1e-5 short of the minimizer of the same
    // energy (first column fixed), which moves a few vertices only.
    let mut opts = LandmarkInitOptions::default();
    opts.fit.solver = FitSolver::Exact;
    let (a12, a21) = agreement(
        "faust_r_tr_reg_041_tr_reg_051",
        "data/faust_r/tr_reg_041.off",
        "data/faust_r/tr_reg_051.off",
        &opts,
    );
    assert!(a12 >= 0.99 && a21 >= 0.99, "{a12:.4} {a21:.4}");
}

#[test]
fn the_init_does_not_depend_on_the_eigenvector_signs() {
    // Flipping basis functions changes C to S2 C S1 and the fixed C[0, 0]
    // through sign(phi1_0(0) phi2_0(0)); the pointwise maps must not change.
    let s1 = shape("data/faust_r/tr_reg_041.off");
    let s2 = shape("data/faust_r/tr_reg_051.off");
    let landmarks = read_landmarks(&shared(
        "reference/maps/faust_r_tr_reg_041_tr_reg_051_landmarks.txt",
    ));
    let opts = LandmarkInitOptions::default();
    let base = init::from_landmarks(&s1, &s2, &landmarks, &opts).unwrap();
    let flip = |s: &Shape, path: &str, columns: [usize; 2]| {
        let mut basis = (*s.basis(5).unwrap()).clone();
        for j in columns {
            basis.vectors.column_mut(j).mapv_inplace(|v| -v);
        }
        let flipped = shape(path);
        flipped.set_basis(basis).unwrap();
        flipped
    };
    let f1 = flip(&s1, "data/faust_r/tr_reg_041.off", [1, 3]);
    let f2 = flip(&s2, "data/faust_r/tr_reg_051.off", [0, 2]);
    let flipped = init::from_landmarks(&f1, &f2, &landmarks, &opts).unwrap();
    let (a12, a21) = (
        fraction_equal(&base.p2p_12, &flipped.p2p_12),
        fraction_equal(&base.p2p_21, &flipped.p2p_21),
    );
    assert!(a12 >= 0.999 && a21 >= 0.999, "{a12} {a21}");
}
