"""Every error path raises a Python exception of the documented class with
the library's message; nothing crashes the interpreter."""

import subprocess
import sys

import numpy as np
import pytest

import fmkit

TRI_V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
TRI_F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]])


def test_missing_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        fmkit.load_mesh(tmp_path / "nope.off")
    assert "nope.off" in str(e.value) and e.value.filename.endswith("nope.off")


def test_invalid_file_is_value_error_naming_the_line(tmp_path):
    bad = tmp_path / "bad.off"
    bad.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 x\n3 0 1 2\n")
    with pytest.raises(ValueError, match=r"bad.off:5"):
        fmkit.load_mesh(bad)
    with pytest.raises(ValueError, match="unsupported mesh format"):
        fmkit.load_mesh(tmp_path / "mesh.stl")


def test_save_to_a_missing_folder_is_os_error(tmp_path):
    mesh = fmkit.Mesh(TRI_V, TRI_F)
    with pytest.raises(OSError):
        mesh.save(tmp_path / "no" / "such" / "dir" / "m.off")


@pytest.mark.parametrize(
    "vertices, faces, message",
    [
        (TRI_V, [[0, 1, 4]], "face 0: vertex index 4 is out of range"),
        (TRI_V, [[0, 1, -1]], "face 0: vertex index -1 is out of range"),
        (TRI_V, [[0, 1, 1]], "face 0: uses vertex 1 twice"),
        (np.where(np.eye(4, 3) == 1, np.nan, TRI_V), TRI_F, "vertex 0: coordinate 0 is NaN"),
        (TRI_V[:, :2], TRI_F, r"vertices must be an \(n, 3\) array"),
        (TRI_V, TRI_F[:, :2], r"faces must be an \(m, 3\) array"),
        (TRI_V, TRI_F.astype(float), "faces must be .*integers.*float64"),
        (TRI_V.astype(complex), TRI_F, "vertices must be .*complex"),
        (TRI_V, np.zeros((0, 3), dtype=np.int64), "no faces"),
    ],
)
def test_bad_mesh_arrays_are_value_errors(vertices, faces, message):
    with pytest.raises(ValueError, match=message):
        fmkit.Mesh(vertices, faces)


def test_bad_match_inputs_are_value_errors(creature, tmp_path):
    src, tgt = creature["src"], creature["tgt"]
    lmk = creature["landmarks"]
    n_src = fmkit.load_mesh(src).n_vertices
    cases = [
        (dict(landmarks=np.array([[0, 1], [2, 3], [n_src, 5]])), "out of range"),
        (dict(landmarks=np.array([[0, 1], [-2, 3], [4, 5]])), "negative"),
        (dict(landmarks=lmk[:2]), "at least 3 are needed"),
        (dict(landmarks=lmk[:, :1]), r"\(L, 2\)"),
        (dict(landmarks=lmk.astype(float)), "integers"),
        (dict(preset="nope"), "unknown preset 'nope'"),
        (dict(laplacian="nope"), "unknown Laplacian 'nope'"),
        (dict(config={"no_such_key": 1}), "unknown configuration key 'no_such_key'"),
        (dict(config={"preset": "rhm"}), "conflicts"),
        (dict(n_eigen=0), "at least 1"),
        (dict(n_eigen=10), "exceeds the basis size K=10"),
        (dict(threads=0), "threads must be at least 1"),
        (dict(init_map=np.zeros(3, dtype=np.int64)), "3 entries"),
        (dict(init_map=np.full(n_src, 10**9)), "out of range"),
        (dict(init_map=(None, None)), "at least one of src_to_tgt and tgt_to_src"),
        (dict(init_map=np.zeros(n_src, dtype=np.int64), landmarks=lmk), "not both"),
    ]
    for kwargs, message in cases:
        with pytest.raises(ValueError, match=message):
            fmkit.match(src, tgt, **kwargs)


def test_bad_match_files_and_types(creature, tmp_path):
    with pytest.raises(FileNotFoundError):
        fmkit.match(tmp_path / "missing.off", creature["tgt"])
    with pytest.raises(FileNotFoundError):
        fmkit.match(creature["src"], creature["tgt"], config=tmp_path / "missing.toml")
    with pytest.raises(TypeError, match="src must be an fmkit.Mesh or the path"):
        fmkit.match(42, creature["tgt"])
    with pytest.raises(TypeError, match="config must be"):
        fmkit.match(creature["src"], creature["tgt"], config=3.5)


def test_bad_evaluate_and_render_inputs(creature, tmp_path):
    src, tgt, gt = creature["src"], creature["tgt"], creature["gt_map"]
    with pytest.raises(ValueError, match="no ground truth given"):
        fmkit.evaluate(src, tgt, gt)
    with pytest.raises(ValueError, match="give one ground truth"):
        fmkit.evaluate(src, tgt, gt, gt_map=gt, gt_identity=True)
    with pytest.raises(ValueError, match="entries"):
        fmkit.evaluate(src, tgt, gt[:-1], gt_map=gt)
    with pytest.raises(ValueError, match="same vertex count"):
        fmkit.evaluate(src, fmkit.Mesh(TRI_V, TRI_F), np.zeros_like(gt), gt_identity=True)
    with pytest.raises(ValueError, match="both gt_src and gt_tgt"):
        fmkit.evaluate(src, tgt, gt, gt_src=[0, 1])
    with pytest.raises(ValueError, match="unknown"):
        fmkit.evaluate(src, tgt, gt, gt_map=gt, geodesics="nope")
    with pytest.raises(ValueError):
        fmkit.render(src, tgt, gt, tmp_path / "x.png", views="sideways")
    with pytest.raises(ValueError, match="size"):
        fmkit.render(src, tgt, gt, tmp_path / "x.png", size=(0, 10))
    with pytest.raises(OSError):
        fmkit.render(src, tgt, gt, tmp_path / "no" / "dir" / "x.png")
    with pytest.raises(ValueError):
        fmkit.eigenbasis(fmkit.Mesh(TRI_V, TRI_F), k=10)


def test_laplacian_without_scipy_is_an_import_error_before_computing():
    """Run where scipy cannot be imported (a None entry in sys.modules)."""
    code = (
        "import sys; sys.modules['scipy'] = None; sys.modules['scipy.sparse'] = None\n"
        "import numpy as np, fmkit\n"
        "m = fmkit.Mesh(np.array([[0.,0,0],[1,0,0],[0,1,0],[0,0,1]]), "
        "np.array([[0,1,2],[0,2,3],[0,3,1],[1,3,2]]))\n"
        "try:\n"
        "    fmkit.laplacian(m)\n"
        "except ImportError as e:\n"
        "    print('ImportError:', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "ImportError: fmkit.laplacian returns a scipy.sparse matrix" in out.stdout
    assert "pip install scipy" in out.stdout
