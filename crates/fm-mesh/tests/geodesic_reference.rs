//! The geodesic accuracy of the reference's initial map on FAUST_r
//! 041 -> 051, recomputed with our distances (see
//! shared/reference/NOTES.md, "Accuracy"): the mean over the 5000 `.vts`
//! lines k of d_tgt(T[a_k], b_k), x100, on meshes centered and scaled to
//! unit area, heat sourced at b_k.

use fm_mesh::geodesic::{dijkstra_pairs, HeatGeodesics, HeatOptions};
use fm_mesh::TriMesh;
use std::path::{Path, PathBuf};

const CASE: &str = "faust_r_tr_reg_041_tr_reg_051";

fn shared(relative: &str) -> PathBuf {
    fm_test_support::shared_path(relative)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Centered (vertex mean) and scaled to unit total area.
fn normalized(mesh: TriMesh) -> TriMesh {
    let area = fm_mesh::geometry::total_area(&mesh);
    let n = mesh.n_vertices() as f64;
    let mut mean = [0.0; 3];
    for p in mesh.vertices() {
        for k in 0..3 {
            mean[k] += p[k] / n;
        }
    }
    let scale = area.sqrt();
    let (v, f) = mesh.into_parts();
    let v = v
        .iter()
        .map(|p| std::array::from_fn(|k| (p[k] - mean[k]) / scale))
        .collect();
    TriMesh::new(v, f).unwrap()
}

fn ids(path: &Path) -> Vec<usize> {
    read(path)
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect()
}

/// A number under `"ref"."init"` of this case in cases.json (a naive
/// lookup: the first occurrence of `"key": ` after the case's init block).
fn reference_number(key: &str) -> f64 {
    let json = read(&shared("reference/cases.json"));
    let case = json
        .find(&format!("\"name\": \"{CASE}\""))
        .expect("case in cases.json");
    let init = case + json[case..].find("\"init\": {").expect("init block");
    let needle = format!("\"{key}\": ");
    let at = init + json[init..].find(&needle).expect("key") + needle.len();
    let end = at + json[at..].find([',', '\n', '}']).unwrap();
    json[at..end].trim().parse().unwrap()
}

/// `(b_k, T[a_k])` for every vts line k, 0-based, on the target mesh.
fn gt_pairs(target_vertices: usize) -> Vec<(usize, usize)> {
    let src_vts = ids(&shared("data/faust_r/corres/tr_reg_041.vts"));
    let tgt_vts = ids(&shared("data/faust_r/corres/tr_reg_051.vts"));
    let t = ids(&shared(&format!(
        "reference/maps/{CASE}_init_src_to_tgt.txt"
    )));
    assert_eq!(src_vts.len(), 5000);
    assert_eq!(tgt_vts.len(), 5000);
    let pairs: Vec<(usize, usize)> = src_vts
        .iter()
        .zip(&tgt_vts)
        .map(|(&a, &b)| (b - 1, t[a - 1]))
        .collect();
    assert!(pairs
        .iter()
        .all(|&(b, ta)| b < target_vertices && ta < target_vertices));
    pairs
}

fn mean_x100(d: &[f64]) -> f64 {
    assert!(d.iter().all(|x| x.is_finite()));
    100.0 * d.iter().sum::<f64>() / d.len() as f64
}

#[test]
fn init_map_accuracy_matches_the_reference() {
    let target =
        normalized(fm_mesh::io::read_mesh(&shared("data/faust_r/tr_reg_051.off")).unwrap());
    let pairs = gt_pairs(target.n_vertices());

    let dijkstra_accuracy = mean_x100(&dijkstra_pairs(&target, &pairs).unwrap());
    let want = reference_number("accuracy_dijkstra");
    assert!(
        (dijkstra_accuracy - want).abs() < 1e-6 * want,
        "Dijkstra accuracy {dijkstra_accuracy} vs reference {want}"
    );

    // Measured: 11.93171 against 11.93326 (1.3e-4 relative; the reference
    // used potpourri3d's robust solver, as HeatOptions::default()).
    let heat = HeatGeodesics::new(&target, &HeatOptions::default()).unwrap();
    let heat_accuracy = mean_x100(&heat.distances_at(&pairs).unwrap());
    let want = reference_number("accuracy");
    assert!(
        (heat_accuracy - want).abs() < 0.002 * want,
        "heat accuracy {heat_accuracy} vs reference {want}"
    );
}
