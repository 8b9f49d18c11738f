"""fmkit.match gives the maps of `fm match` on the same inputs, and its
result is what the issue promises (original ids, int64, both directions)."""

import json

import numpy as np
import pytest

import fmkit
from conftest import read_ids


def cli_match(fm, out, src, tgt, *args):
    fm("match", src, tgt, "-o", out, *args)
    return {
        "src_to_tgt": read_ids(out / "src_to_tgt.txt"),
        "tgt_to_src": read_ids(out / "tgt_to_src.txt"),
        "summary": json.loads((out / "summary.json").read_text()),
    }


def test_same_maps_as_fm_match_on_a_shared_pair(fm, faust_pair, tmp_path):
    """The issue's goal: the same map as `fm match` for the same inputs (the
    plain command with landmarks, default preset, Laplacian and K)."""
    cli = cli_match(
        fm, tmp_path / "cli", faust_pair["src"], faust_pair["tgt"],
        "--landmarks", faust_pair["landmarks_file"],
    )
    result = fmkit.match(
        fmkit.load_mesh(faust_pair["src"]),
        fmkit.load_mesh(faust_pair["tgt"]),
        landmarks=faust_pair["landmarks"],
    )
    np.testing.assert_array_equal(result.src_to_tgt, cli["src_to_tgt"])
    np.testing.assert_array_equal(result.tgt_to_src, cli["tgt_to_src"])
    assert result.summary["preset"] == cli["summary"]["preset"] == fmkit.DEFAULT_PRESET
    assert result.summary["laplacian"] == cli["summary"]["laplacian"] == fmkit.DEFAULT_LAPLACIAN
    assert result.summary["n_eigen"] == cli["summary"]["n_eigen"] == fmkit.DEFAULT_N_EIGEN
    # The same solver run: the same per-iteration energies.
    energies = lambda s: [it["energies"] for it in s["iterations"]]  # noqa: E731
    assert energies(result.summary) == energies(cli["summary"])


def test_written_files_equal_the_cli_files(fm, creature, tmp_path):
    """MatchResult.write writes what `fm match -o` writes (maps and
    functional maps byte for byte; the summary has the same keys)."""
    args = ("--preset", "zoomout", "-k", "100")
    cli_match(fm, tmp_path / "cli", creature["src"], creature["tgt"],
              "--landmarks", creature["landmarks_file"], *args)
    result = fmkit.match(creature["src"], creature["tgt"], preset="zoomout", n_eigen=100,
                         landmarks=creature["landmarks"])
    written = result.write(tmp_path / "py")
    assert written[-1] == tmp_path / "py" / "summary.json"
    for name in ["src_to_tgt.txt", "tgt_to_src.txt", "fmap_12.txt", "fmap_21.txt"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    cli_summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    py_summary = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert set(py_summary) == set(cli_summary)
    assert py_summary["source"] == str(creature["src"])
    # The functional maps in memory are the written ones.
    c12 = np.loadtxt(tmp_path / "cli" / "fmap_12.txt", comments="#")
    np.testing.assert_allclose(result.fmap_12, c12, rtol=1e-15, atol=0)


def test_result_arrays(creature):
    src, tgt = fmkit.load_mesh(creature["src"]), fmkit.load_mesh(creature["tgt"])
    result = fmkit.match(src, tgt, preset="zoomout", n_eigen=100, landmarks=creature["landmarks"])
    assert result.src_to_tgt.dtype == np.int64 and result.src_to_tgt.shape == (src.n_vertices,)
    assert result.tgt_to_src.dtype == np.int64 and result.tgt_to_src.shape == (tgt.n_vertices,)
    assert result.src_to_tgt.min() >= 0 and result.src_to_tgt.max() < tgt.n_vertices
    assert result.tgt_to_src.min() >= 0 and result.tgt_to_src.max() < src.n_vertices
    k = result.n_eigen
    assert result.fmap_12.shape == (k, k) and result.fmap_21.shape == (k, k)
    # The same objects on every access: no copy per attribute read.
    assert result.src_to_tgt is result.src_to_tgt
    assert result.fmap_12 is result.fmap_12
    assert result.summary["vertices"]["source"] == src.n_vertices
    assert "zoomout" in repr(result)


def test_paths_and_meshes_give_the_same_match(creature):
    kwargs = dict(preset="zoomout", n_eigen=100, landmarks=creature["landmarks"])
    by_path = fmkit.match(creature["src"], creature["tgt"], **kwargs)
    by_mesh = fmkit.match(fmkit.load_mesh(creature["src"]), fmkit.load_mesh(creature["tgt"]), **kwargs)
    np.testing.assert_array_equal(by_path.src_to_tgt, by_mesh.src_to_tgt)


def test_init_map_from_ground_truth_is_at_least_as_accurate_as_landmarks(creature):
    """A given map is used as the start: initializing from the ground truth
    and refining gives a map at least as accurate as the landmark start."""
    gt = creature["gt_map"]
    result = fmkit.match(creature["src"], creature["tgt"], preset="zoomout", n_eigen=100,
                         init_map=gt)
    assert result.summary["init_kind"] == "map"
    metrics = fmkit.evaluate(creature["src"], creature["tgt"], result.src_to_tgt, gt_map=gt)
    lmk = fmkit.match(creature["src"], creature["tgt"], preset="zoomout", n_eigen=100,
                      landmarks=creature["landmarks"])
    lmk_metrics = fmkit.evaluate(creature["src"], creature["tgt"], lmk.src_to_tgt, gt_map=gt)
    assert metrics["accuracy"] <= lmk_metrics["accuracy"] + 1e-12
    # A pair with one direction missing: the other is derived, and said so.
    half = fmkit.match(creature["src"], creature["tgt"], preset="zoomout", n_eigen=100,
                       init_map=(gt, None))
    assert "derived from src_to_tgt" in half.summary["init"]["derived"]


def test_config_dict_and_file_agree(creature, tmp_path):
    toml = tmp_path / "c.toml"
    toml.write_text("nit = 2\nstep = 5\n")
    kwargs = dict(preset="zoomout", n_eigen=100, landmarks=creature["landmarks"])
    from_file = fmkit.match(creature["src"], creature["tgt"], config=toml, **kwargs)
    from_dict = fmkit.match(creature["src"], creature["tgt"], config={"nit": 2, "step": 5}, **kwargs)
    assert from_file.summary["config"]["nit"] == 2
    assert from_dict.summary["config"] == from_file.summary["config"]
    np.testing.assert_array_equal(from_dict.src_to_tgt, from_file.src_to_tgt)


def test_landmark_free_without_landmarks(creature):
    result = fmkit.match(creature["src"], creature["tgt"], preset="zoomout", n_eigen=100)
    assert result.summary["init_kind"] == "landmark_free"
