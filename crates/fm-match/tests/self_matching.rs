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
    let r = solve(
        s1,
        s2,
        init,
        &config,
        &mut |_: &fm_match::IterationRecord| records += 1,
    )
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

/// The creature (S1) and a copy with its vertex ids shuffled by the
/// permutation of `seed` (S2), with the jittered ground truth as the start
/// in one direction (the other derived). Vertex q of S2 is vertex perm[q]
/// of S1: the ground truth is p2p_21 = perm, p2p_12 = its inverse.
/// Returns the shapes, the start, `perm` and its inverse.
fn permuted_pair(seed: u64) -> (Shape, Shape, InitialMaps, Vec<usize>, Vec<usize>) {
    let mesh = creature();
    let (s1, s2, perm, inverse) = renumbered_pair(&mesh, seed, 30);
    let jitter = jittered_identity(&mesh);
    let start_12: Vec<usize> = jitter.iter().map(|&i| inverse[i]).collect();
    let init =
        init::from_map(&s1, &s2, Some(&start_12), None, DeriveMissing::NearestImage).unwrap();
    assert_eq!(agreement(&init.p2p_12, &inverse), 0.0);
    (s1, s2, init, perm, inverse)
}

/// The shape matched to a copy with shuffled vertex ids (see [`permuted_pair`]).
fn permutation_match(name: &str) {
    let (s1, s2, init, perm, inverse) = permuted_pair(11);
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
    shells,
    rhm_oriented,
    dirichlet_oriented
);

/// `directions = target_to_source` refines p2p_21 alone: on ZoomOut, whose
/// two directions do not interact, p2p_21 is bit for bit that of the
/// two-way run, C_21 is C_12^T, and the p2p_12 computed at the end from it
/// recovers the permutation too. Presets that couple the directions refuse
/// the mode with a configuration error.
#[test]
fn one_way_zoomout_refines_p2p_21_exactly_as_the_two_way_run() {
    let (s1, s2, init, perm, inverse) = permuted_pair(5);
    for couple in [0.0, 1.0] {
        let mut two_way = short("zoomout");
        two_way.spectral.couple = couple;
        let mut one_way = two_way.clone();
        one_way.directions = fm_match::Directions::TargetToSource;
        let both = solve(&s1, &s2, &init, &two_way, &mut fm_match::NoProgress).unwrap();
        let mut records = Vec::new();
        let single = solve(
            &s1,
            &s2,
            &init,
            &one_way,
            &mut |r: &fm_match::IterationRecord| records.push(r.clone()),
        )
        .unwrap();
        assert_eq!(single.p2p_21, both.p2p_21, "couple {couple}");
        assert_eq!(single.c_12, both.c_12, "couple {couple}");
        assert_eq!(single.c_21, single.c_12.t(), "couple {couple}");
        assert!(agreement(&single.p2p_21, &perm) >= 0.99);
        assert!(agreement(&single.p2p_12, &inverse) >= 0.99);
        // Only the last record has energies of the 12 direction.
        let has_12 =
            |r: &fm_match::IterationRecord| r.energies.iter().any(|(n, _)| n.ends_with("_12"));
        assert!(records[..records.len() - 1].iter().all(|r| !has_12(r)));
        assert!(has_12(records.last().unwrap()));
    }
    for name in ["bijective_zoomout", "dirichlet", "rhm"] {
        let mut config = short(name);
        config.directions = fm_match::Directions::TargetToSource;
        match solve(&s1, &s2, &init, &config, &mut fm_match::NoProgress) {
            Err(fm_match::MatchError::Config(message)) => {
                assert!(message.contains("directions"), "{name}: {message}")
            }
            other => panic!(
                "{name}: expected a configuration error, got {:?}",
                other.map(|_| ())
            ),
        }
    }
    // The TOML spelling.
    let config = short("zoomout")
        .with_toml("directions = \"target_to_source\"")
        .unwrap();
    assert_eq!(config.directions, fm_match::Directions::TargetToSource);
}
