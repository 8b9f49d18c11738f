//! Real meshes (slower): the FAUST ground truth's functional map, and the
//! smooth Dirichlet method against ZoomOut on the FAUST_r pair
//! tr_reg_041 -> tr_reg_051 from the authors' initial maps
//! (`shared/reference/maps`).

mod common;

use common::*;
use fm_energies::fmap_update::fmap_single;
use fm_match::{solve, InitialMaps, SolverConfig};
use ndarray::Array2;

fn frobenius(a: &Array2<f64>) -> f64 {
    a.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// `|C^T C - I|_F / sqrt(k)` and the fraction of `|C|^2` within `band` of
/// the diagonal, leaving out `C[0, 0]` (constants map to constants under any
/// map, so it says nothing).
fn orthogonality_and_band(c: &Array2<f64>, band: usize) -> (f64, f64) {
    let k = c.ncols();
    let defect = frobenius(&(c.t().dot(c) - Array2::<f64>::eye(k))) / (k as f64).sqrt();
    let total: f64 = c.iter().map(|v| v * v).sum::<f64>() - c[[0, 0]].powi(2);
    let near: f64 = c
        .indexed_iter()
        .filter(|((i, j), _)| i.abs_diff(*j) <= band && (*i, *j) != (0, 0))
        .map(|(_, v)| v * v)
        .sum();
    (defect, near / total)
}

#[test]
fn the_faust_ground_truth_gives_a_near_diagonal_orthogonal_fmap() {
    let k = 20;
    let s1 = shape(read(&shared("data/faust_reg/tr_reg_000.off")), k);
    let s2 = shape(read(&shared("data/faust_reg/tr_reg_024.off")), k);
    let n = s1.n_vertices();
    assert_eq!(n, s2.n_vertices());
    let identity: Vec<usize> = (0..n).collect();
    let (basis_1, basis_2) = (s1.basis(k).unwrap(), s2.basis(k).unwrap());
    let (phi_1, phi_2) = (basis_1.truncated(k).unwrap(), basis_2.truncated(k).unwrap());
    let (mass_1, mass_2) = (s1.mass().unwrap(), s2.mass().unwrap());
    // C_12 (k2 x k1) comes from p2p_21 (the ground truth is the identity both ways).
    let c_12 = fmap_single(&identity, phi_1, phi_2, mass_2).unwrap();
    let c_21 = fmap_single(&identity, phi_2, phi_1, mass_1).unwrap();
    let (defect, band) = orthogonality_and_band(&c_12, 2);
    // A wrong map (a fixed shuffle) for scale: its C is far from orthogonal.
    let shuffled = permutation(n, 5);
    let c_wrong = fmap_single(&shuffled, phi_1, phi_2, mass_2).unwrap();
    let (defect_wrong, band_wrong) = orthogonality_and_band(&c_wrong, 2);
    assert!(defect < 0.2, "|C^T C - I| / sqrt(k) = {defect:.3}");
    assert!(
        defect < 0.25 * defect_wrong,
        "{defect:.3} vs a shuffled map's {defect_wrong:.3}"
    );
    assert!(
        band > 0.8 && band_wrong < 0.5,
        "mass near the diagonal: {band:.3} (shuffled {band_wrong:.3})"
    );
    // The first 10 x 10 block is nearly diagonal itself.
    let (_, diag_10) = orthogonality_and_band(&c_12.slice(ndarray::s![..10, ..10]).to_owned(), 0);
    assert!(
        diag_10 > 0.85,
        "diagonal mass of the first 10: {diag_10:.3}"
    );
    // Near-isometry: the map back is nearly the transpose.
    let gap = frobenius(&(&c_21 - &c_12.t())) / frobenius(&c_12);
    assert!(gap < 0.2, "|C_21 - C_12^T| / |C_12| = {gap:.3}");
}

#[test]
fn dirichlet_is_smoother_than_zoomout_on_faust_r() {
    let case = "reference/maps/faust_r_tr_reg_041_tr_reg_051";
    let s1 = shape(read(&shared("data/faust_r/tr_reg_041.off")), 100);
    let s2 = shape(read(&shared("data/faust_r/tr_reg_051.off")), 100);
    let (n1, n2) = (s1.n_vertices(), s2.n_vertices());
    assert_ne!(n1, n2, "the pair is asymmetric");
    let init = InitialMaps {
        p2p_12: read_map(&shared(&format!("{case}_init_src_to_tgt.txt"))),
        p2p_21: read_map(&shared(&format!("{case}_init_tgt_to_src.txt"))),
    };
    let run = |name: &str| {
        let r = solve(
            &s1,
            &s2,
            &init,
            &SolverConfig::preset(name).unwrap(),
            &mut fm_match::NoProgress,
        )
        .unwrap();
        assert_eq!(
            r.p2p_12.len(),
            n1,
            "{name}: p2p_12 has one entry per source vertex"
        );
        assert_eq!(
            r.p2p_21.len(),
            n2,
            "{name}: p2p_21 has one entry per target vertex"
        );
        assert!(r.p2p_12.iter().all(|&j| j < n2) && r.p2p_21.iter().all(|&i| i < n1));
        r
    };
    let zoomout = run("zoomout");
    let dirichlet = run("dirichlet");
    let energy = |p: &[usize]| dirichlet_energy(&s1, &s2, p);
    let (e_zo, e_d) = (energy(&zoomout.p2p_12), energy(&dirichlet.p2p_12));
    let (c_zo, c_d) = (
        coverage(&s2, &zoomout.p2p_12),
        coverage(&s2, &dirichlet.p2p_12),
    );
    assert!(
        e_d < e_zo,
        "Dirichlet energy: dirichlet {e_d:.3} vs zoomout {e_zo:.3}"
    );
    assert!(
        c_d >= c_zo - 10.0,
        "coverage: dirichlet {c_d:.1}% vs zoomout {c_zo:.1}%"
    );

    // Against the authors' own dirichlet output from the same init: as smooth
    // and as accurate (Euclidean error to the ground truth on the target).
    let reference = read_map(&shared(&format!("{case}_dirichlet_src_to_tgt.txt")));
    let gt = read_map(&shared(&format!("{case}_gt_src_to_tgt.txt")));
    let x2 = s2.points();
    let error = |p: &[usize]| {
        p.iter()
            .zip(&gt)
            .map(|(&a, &b)| (&x2.row(a) - &x2.row(b)).mapv(|t| t * t).sum().sqrt())
            .sum::<f64>()
            / gt.len() as f64
    };
    let e_ref = energy(&reference);
    assert!(
        e_d <= 1.05 * e_ref,
        "dirichlet energy {e_d:.3} vs the reference's {e_ref:.3}"
    );
    let (err_d, err_ref, err_init) = (
        error(&dirichlet.p2p_12),
        error(&reference),
        error(&init.p2p_12),
    );
    assert!(
        err_d <= 1.1 * err_ref,
        "error {err_d:.4} vs the reference's {err_ref:.4}"
    );
    assert!(
        err_d < 0.5 * err_init,
        "error {err_d:.4} vs the init's {err_init:.4}"
    );
}
