//! Regression: on the mirror-symmetric TOSCA `8_man_01`, the intrinsic
//! Laplacian's lumped masses differed from robust_laplacian's at 8 vertices
//! near the mirror plane (by up to 0.21, 26% of the mass; 5.9e-5 at unit
//! area). Isosceles trapezoids across the mirror plane are cocircular, so
//! either diagonal is Delaunay and the one kept depends on the order of the
//! flips; the tufted cover numbered its edges differently from
//! geometry-central, so the flips ran in another order and kept the other
//! diagonals. The cover now numbers its edges as geometry-central does.

use fm_mesh::laplacian::intrinsic::{intrinsic_laplacian, DEFAULT_MOLLIFY_FACTOR};

const MESH: &str = "data/tosca_noniso_r/8_man_01.off";

/// Vertices whose masses were wrong, as mirror pairs (left, right).
const MIRROR_PAIRS: [(usize, usize); 4] = [(2240, 2652), (2401, 2575), (2409, 2565), (2421, 2549)];

/// Lumped masses (diagonal of `M`) of those vertices from robust_laplacian
/// 1.1.0: `robust_laplacian.mesh_laplacian(V, F, mollify_factor)` on the raw
/// (unscaled) `8_man_01.off` read as float64, for mollify_factor 1e-5 and 0.
const REFERENCE_MASSES: [(f64, [(usize, f64); 8]); 2] = [
    (
        1e-5,
        [
            (2240, 1.524_503_252_462_155_8),
            (2401, 0.646_645_714_389_900_7),
            (2409, 0.934_920_272_730_462_9),
            (2421, 0.787_676_730_060_510_5),
            (2549, 0.787_661_582_945_413_4),
            (2565, 0.934_920_303_202_063),
            (2575, 0.646_645_655_753_116_7),
            (2652, 1.524_503_259_979_710_1),
        ],
    ),
    (
        0.0,
        [
            (2240, 1.524_471_670_133_678_7),
            (2401, 0.646_629_908_454_291_6),
            (2409, 0.934_899_290_409_430_2),
            (2421, 0.787_656_271_575_732_1),
            (2549, 0.787_641_186_120_240_8),
            (2565, 0.934_899_320_881_129_6),
            (2575, 0.646_629_849_818_766_1),
            (2652, 1.524_471_677_650_737_9),
        ],
    ),
];

#[test]
fn intrinsic_laplacian_tosca_man_symmetric_flips() {
    let mesh = fm_test_support::shared_mesh(MESH);
    assert_eq!(DEFAULT_MOLLIFY_FACTOR, 1e-5);
    for (mollify_factor, reference) in REFERENCE_MASSES {
        let lap = intrinsic_laplacian(&mesh, mollify_factor).unwrap();
        // The mesh is mirror-symmetric to about 1e-5 here, and so are the
        // Delaunay triangulation geometry-central finds and its masses; the
        // wrong diagonals broke the symmetry by up to 0.42.
        for (left, right) in MIRROR_PAIRS {
            let (a, b) = (lap.mass[left], lap.mass[right]);
            assert!(
                (a - b).abs() < 1e-4 * a.max(b),
                "mollify {mollify_factor}: masses of mirror vertices {left} and {right}: {a} vs {b}"
            );
        }
        for (vertex, expected) in reference {
            let got = lap.mass[vertex];
            assert!(
                (got - expected).abs() < 1e-12 * expected,
                "mollify {mollify_factor}: mass of vertex {vertex}: {got}, robust_laplacian {expected}"
            );
        }
    }
}
