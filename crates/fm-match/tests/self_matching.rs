//! Matching a shape to itself (and to a copy with its vertices shuffled):
//! every preset must recover the identity (the permutation), from a coarse
//! 5-landmark initialization.

mod common;

use common::*;
use fm_match::init::DeriveMissing;
use fm_match::{init, solve, InitialMaps, Shape};

fn creature() -> fm_mesh::TriMesh {
    read(&repo("fixtures/pair/creature_a.off"))
}

/// A map that sends every vertex to a neighbour instead of itself: each
/// vertex i goes to the next vertex of a face holding it, chosen by a
/// pseudo-random rule, so no entry is right but all are close.
fn jittered_identity(mesh: &fm_mesh::TriMesh) -> Vec<usize> {
    let mut neighbours = vec![Vec::new(); mesh.n_vertices()];
    for f in mesh.faces() {
        for c in 0..3 {
            neighbours[f[c]].push(f[(c + 1) % 3]);
        }
    }
    neighbours
        .iter()
        .enumerate()
        .map(|(i, n)| n[(i * 7 + 3) % n.len()])
        .collect()
}

/// Run preset `name` from `init` and check that at least 99% of each map is
/// the ground truth (`gt_12`: n1 entries, `gt_21`: n2 entries).
fn check_preset(
    name: &str,
    s1: &Shape,
    s2: &Shape,
    init: &InitialMaps,
    gt_12: &[usize],
    gt_21: &[usize],
) {
    let config = short(name);
    let mut records = 0;
    let r = solve(s1, s2, init, &config, &mut |_| records += 1)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(records, (config.nit + 1) * config.n_inner, "{name}");
    let (a12, a21) = (agreement(&r.p2p_12, gt_12), agreement(&r.p2p_21, gt_21));
    assert!(
        a12 >= 0.99 && a21 >= 0.99,
        "{name}: only {:.1}% / {:.1}% of the vertices map to their ground truth",
        100.0 * a12,
        100.0 * a21
    );
}

/// The shape matched to itself from a map that is wrong everywhere (each
/// vertex sent to a neighbour).
fn self_match(name: &str) {
    let mesh = creature();
    let s = shape(mesh.clone(), 30);
    let identity: Vec<usize> = (0..s.n_vertices()).collect();
    let jitter = jittered_identity(&mesh);
    let init = InitialMaps {
        p2p_12: jitter.clone(),
        p2p_21: jitter,
    };
    assert_eq!(agreement(&init.p2p_12, &identity), 0.0);
    check_preset(name, &s, &s, &init, &identity, &identity);
}

/// The shape matched to a copy with shuffled vertex ids, from the jittered
/// ground truth in one direction (the other derived).
fn permutation_match(name: &str) {
    let mesh = creature();
    let perm = permutation(mesh.n_vertices(), 11);
    // Vertex q of S2 is vertex perm[q] of S1: p2p_21 = perm, p2p_12 = its inverse.
    let s1 = shape(mesh.clone(), 30);
    let s2 = shape(permuted(&mesh, &perm), 30);
    let mut inverse = vec![0; perm.len()];
    for (q, &i) in perm.iter().enumerate() {
        inverse[i] = q;
    }
    let jitter = jittered_identity(&mesh);
    let start_12: Vec<usize> = jitter.iter().map(|&i| inverse[i]).collect();
    let init =
        init::from_map(&s1, &s2, Some(&start_12), None, DeriveMissing::NearestImage).unwrap();
    assert_eq!(agreement(&init.p2p_12, &inverse), 0.0);
    check_preset(name, &s1, &s2, &init, &inverse, &perm);
}

macro_rules! preset_tests {
    ($($name:ident),*) => {
        mod identity {
            $( #[test] fn $name() { super::self_match(stringify!($name)); } )*
        }
        mod permutation {
            $( #[test] fn $name() { super::permutation_match(stringify!($name)); } )*
        }
        #[test]
        fn every_preset_is_tested() {
            let mut tested = vec![$(stringify!($name)),*];
            tested.sort_unstable();
            let mut all = fm_match::preset_names().to_vec();
            all.sort_unstable();
            assert_eq!(tested, all);
        }
    };
}

preset_tests!(
    zoomout,
    bijective_zoomout,
    dirichlet,
    rhm,
    arap,
    nicp,
    shells
);
