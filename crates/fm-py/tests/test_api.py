"""The rest of the API: zero-copy meshes, defaults taken from the library,
stubs, eigenbasis/laplacian properties, evaluate and render equal to the
CLI, the GIL released and Ctrl-C."""

import ast
import inspect
import json
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import fmkit
from conftest import REPO

STUB = Path(__file__).resolve().parents[1] / "fmkit.pyi"


def grid(n=6):
    """An n x n grid of the unit square, 2(n-1)^2 triangles."""
    xs, ys = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    vertices = np.stack([xs.ravel(), ys.ravel(), np.zeros(n * n)], axis=1)
    faces = []
    for i in range(n - 1):
        for j in range(n - 1):
            a = i * n + j
            faces += [[a, a + 1, a + n + 1], [a, a + n + 1, a + n]]
    return vertices, np.array(faces, dtype=np.int64)


# --- zero copies ----------------------------------------------------------

def test_mesh_keeps_contiguous_arrays_without_copy():
    v, f = grid()
    mesh = fmkit.Mesh(v, f)
    assert mesh.vertices is v and mesh.faces is f
    for dtype in (np.int32, np.uint32, np.uint64):
        g = f.astype(dtype)
        assert fmkit.Mesh(v, g).faces is g


@pytest.mark.parametrize(
    "make",
    [
        lambda v, f: (v.astype(np.float32), f),          # dtype conversion
        lambda v, f: (np.asfortranarray(v), f),            # Fortran order
        lambda v, f: (np.hstack([v, v])[:, ::2], f),       # strided view
        lambda v, f: (v.tolist(), f),                      # a list
        lambda v, f: (v, f.astype(np.int16)),              # small integer faces
        lambda v, f: (v, np.asfortranarray(f)),
    ],
)
def test_mesh_copies_once_when_layout_differs(make):
    v, f = grid()
    v2, f2 = make(v, f)
    mesh = fmkit.Mesh(v2, f2)
    assert mesh.vertices.dtype == np.float64 and mesh.vertices.flags.c_contiguous
    assert mesh.faces.flags.c_contiguous
    np.testing.assert_array_equal(mesh.vertices, np.asarray(v2, dtype=np.float64))
    np.testing.assert_array_equal(mesh.faces, f)
    converted_v = not (isinstance(v2, np.ndarray) and v2.dtype == np.float64 and v2.flags.c_contiguous)
    assert (mesh.vertices is not v2) == converted_v


def test_loaded_mesh_round_trips(tmp_path, creature):
    mesh = fmkit.load_mesh(creature["src"])
    assert mesh.vertices.shape == (mesh.n_vertices, 3) and mesh.faces.dtype == np.int64
    assert mesh.path == creature["src"]
    assert "Mesh(n_vertices=" in repr(mesh)
    for ext in ("off", "obj", "ply"):
        mesh.save(tmp_path / f"m.{ext}")
        back = fmkit.load_mesh(tmp_path / f"m.{ext}")
        np.testing.assert_array_equal(back.faces, mesh.faces)
        np.testing.assert_allclose(back.vertices, mesh.vertices, rtol=1e-6, atol=1e-9)


# --- defaults from the library --------------------------------------------

def test_signature_defaults_are_the_library_defaults():
    params = inspect.signature(fmkit.match).parameters
    assert params["preset"].default == fmkit.DEFAULT_PRESET
    assert params["laplacian"].default == fmkit.DEFAULT_LAPLACIAN
    assert params["n_eigen"].default == fmkit.DEFAULT_N_EIGEN
    eig = inspect.signature(fmkit.eigenbasis).parameters
    assert eig["k"].default == fmkit.DEFAULT_N_EIGEN
    assert eig["laplacian"].default == fmkit.DEFAULT_LAPLACIAN
    assert inspect.signature(fmkit.laplacian).parameters["laplacian"].default == fmkit.DEFAULT_LAPLACIAN
    assert fmkit.DEFAULT_PRESET in fmkit.PRESETS
    assert fmkit.DEFAULT_LAPLACIAN in fmkit.LAPLACIANS


def test_stub_matches_the_module():
    """Every public name is in fmkit.pyi, with the signature's defaults."""
    tree = ast.parse(STUB.read_text())
    stub_functions = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    stub_classes = {n.name for n in tree.body if isinstance(n, ast.ClassDef)}
    public = {n for n in dir(fmkit) if not n.startswith("_")}
    for name in public:
        obj = getattr(fmkit, name)
        if inspect.isclass(obj):
            assert name in stub_classes, name
        elif callable(obj):
            assert name in stub_functions, name
            stub_args = stub_functions[name].args
            stub_defaults = {
                a.arg: ast.literal_eval(d)
                for a, d in zip(stub_args.args[::-1], stub_args.defaults[::-1])
            }
            stub_defaults.update(
                {a.arg: ast.literal_eval(d) for a, d in zip(stub_args.kwonlyargs, stub_args.kw_defaults)}
            )
            runtime = {
                p.name: p.default
                for p in inspect.signature(obj).parameters.values()
                if p.default is not inspect.Parameter.empty
            }
            assert stub_defaults == runtime, name
    assert fmkit.__version__.count(".") == 2


# --- one shape ------------------------------------------------------------

def test_eigenbasis_is_mass_orthonormal_and_equals_fm_spectrum(fm, creature):
    values, vectors, mass = fmkit.eigenbasis(creature["src"], k=30)
    n = fmkit.load_mesh(creature["src"]).n_vertices
    assert values.shape == (30,) and vectors.shape == (n, 30) and mass.shape == (n,)
    gram = vectors.T @ (mass[:, None] * vectors)
    np.testing.assert_allclose(gram, np.eye(30), atol=1e-8)
    assert abs(values[0]) < 1e-8 and np.all(np.diff(values) >= -1e-10)
    assert abs(mass.sum() - 1.0) < 1e-10  # unit area
    cli = json.loads(fm("spectrum", creature["src"], "-k", 30, "--json").stdout)
    np.testing.assert_allclose(values, cli["eigenvalues"], rtol=1e-9, atol=1e-12)


def test_laplacian_rows_sum_to_zero_and_match_the_basis(creature):
    pytest.importorskip("scipy")
    w, mass = fmkit.laplacian(creature["src"])
    n = mass.shape[0]
    assert w.shape == (n, n) and w.format == "csc"
    np.testing.assert_allclose(np.asarray(w.sum(axis=1)).ravel(), 0, atol=1e-10)
    assert abs(w - w.T).max() < 1e-12
    values, vectors, mass_b = fmkit.eigenbasis(creature["src"], k=8)
    np.testing.assert_array_equal(mass, mass_b)
    residual = w @ vectors - (mass[:, None] * vectors) * values
    assert np.abs(residual).max() < 1e-6


def test_repaired_mesh_warns_about_rows(creature):
    v, f = grid()
    v = np.vstack([v, [[5.0, 5.0, 5.0]]])  # an unreferenced vertex: dropped
    with pytest.warns(UserWarning, match="kept 36 of the mesh's 37 vertices"):
        _, vectors, _ = fmkit.eigenbasis(fmkit.Mesh(v, f), k=5)
    assert vectors.shape == (36, 5)


# --- evaluate and render --------------------------------------------------

def test_ground_truth_scores_zero(creature):
    gt = creature["gt_map"]
    metrics = fmkit.evaluate(creature["src"], creature["tgt"], gt, gt_map=gt)
    assert metrics["accuracy"] == 0.0
    assert metrics["ground_truth"] == "map"


def test_evaluate_equals_fm_eval_json(fm, creature, tmp_path):
    result = fmkit.match(creature["src"], creature["tgt"], preset="zoomout", n_eigen=100,
                         landmarks=creature["landmarks"])
    result.write(tmp_path)
    cli = json.loads(fm("eval", creature["src"], creature["tgt"],
                        "--map", tmp_path / "src_to_tgt.txt",
                        "--map-back", tmp_path / "tgt_to_src.txt",
                        "--gt-map", REPO / "fixtures/pair/gt_a_to_b.txt", "--json").stdout)
    ours = fmkit.evaluate(creature["src"], creature["tgt"], result.src_to_tgt,
                          result.tgt_to_src, gt_map=creature["gt_map"])
    assert set(ours) == set(cli)
    for key in set(cli) - {"seconds"}:
        assert ours[key] == cli[key], key


def test_render_writes_the_png_of_fm_render(fm, creature, tmp_path):
    result = fmkit.match(creature["src"], creature["tgt"], preset="zoomout", n_eigen=100,
                         landmarks=creature["landmarks"])
    result.write(tmp_path)
    fm("render", creature["src"], creature["tgt"], "--map", tmp_path / "src_to_tgt.txt",
       "-o", tmp_path / "cli.png", "--views", "front,back", "--size", "400x400")
    fmkit.render(creature["src"], creature["tgt"], result.src_to_tgt, tmp_path / "py.png",
                 views="front,back", size=(400, 400))
    assert (tmp_path / "py.png").read_bytes() == (tmp_path / "cli.png").read_bytes()


# --- the GIL and Ctrl-C ---------------------------------------------------

def test_the_gil_is_released_during_a_match(creature):
    """Python code keeps running in another thread while a match computes."""
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    ticker = threading.Thread(target=tick)
    ticker.start()
    start = time.perf_counter()
    try:
        fmkit.match(creature["src"], creature["tgt"], preset="zoomout", n_eigen=100,
                    landmarks=creature["landmarks"], config={"n_inner": 3})
    finally:
        done.set()
        ticker.join()
    elapsed = time.perf_counter() - start
    during = [t for t in ticks if start < t < start + elapsed]
    # Held GIL: a handful of ticks at most (the interpreter's switch
    # interval); released: about one tick per 5 ms of the match.
    assert len(during) > 0.3 * elapsed / 0.005, (len(during), elapsed)


LONG_MATCH = """
import sys, time, numpy as np, fmkit
lmk = np.loadtxt(sys.argv[3], dtype=np.int64, comments="#")
print("started", flush=True)
t = time.perf_counter()
try:
    fmkit.match(sys.argv[1], sys.argv[2], preset="zoomout", n_eigen=100, landmarks=lmk,
                config={"n_inner": 100000})
except KeyboardInterrupt:
    print("interrupted after %.2f s" % (time.perf_counter() - t), flush=True)
    sys.exit(3)
print("finished", flush=True)
"""


def test_ctrl_c_interrupts_a_long_match(creature):
    """SIGINT to a process running a match that would take many minutes
    raises KeyboardInterrupt within a second or two."""
    proc = subprocess.Popen(
        [sys.executable, "-c", LONG_MATCH, str(creature["src"]), str(creature["tgt"]),
         str(creature["landmarks_file"])],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        assert proc.stdout.readline().strip() == "started"
        time.sleep(1.5)  # inside the solver's iterations by now
        sent = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
        latency = time.perf_counter() - sent
    finally:
        proc.kill()
    assert proc.returncode == 3, (out, err)
    assert "interrupted after" in out
    assert latency < 10, latency
