"""Shared fixtures: the repository, the `fm` binary of the same checkout,
the shared data beside the repository, and small helpers."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]
SHARED = REPO.parent / "shared" / "data"
FIXTURES = REPO / "fixtures" / "pair"


def _fm_binary():
    """`FM_BIN`, else the newest `fm` of this checkout's target directory
    (`CARGO_TARGET_DIR` or target/), debug or release."""
    if os.environ.get("FM_BIN"):
        return Path(os.environ["FM_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    found = [p for p in (target / "debug" / "fm", target / "release" / "fm") if p.exists()]
    if not found:
        return None
    return max(found, key=lambda p: p.stat().st_mtime)


@pytest.fixture(scope="session")
def fm():
    """Run the `fm` binary; returns the completed process (check=True)."""
    binary = _fm_binary()
    if binary is None:
        pytest.fail("no fm binary: build it first (cargo build -p fm-cli) or set FM_BIN")

    def run(*args, **kwargs):
        return subprocess.run(
            [str(binary), *map(str, args)], check=True, capture_output=True, text=True, **kwargs
        )

    return run


def read_ids(path):
    """A map or id file of `fm` (one id per line, `#` comments)."""
    return np.loadtxt(path, dtype=np.int64, comments="#", ndmin=1)


@pytest.fixture(scope="session")
def creature():
    """The repository's small fixture pair: paths and landmark pairs."""
    return {
        "src": FIXTURES / "creature_a.off",
        "tgt": FIXTURES / "creature_b.off",
        "landmarks_file": FIXTURES / "landmarks.txt",
        "landmarks": np.loadtxt(FIXTURES / "landmarks.txt", dtype=np.int64, comments="#"),
        "gt_map": read_ids(FIXTURES / "gt_a_to_b.txt"),
    }


@pytest.fixture(scope="session")
def faust_pair(tmp_path_factory):
    """The first FAUST_r pair of ../shared (about 5000 vertices each), with
    five landmarks taken from its template correspondences."""
    a, b = (SHARED / "faust_r" / "pairs.txt").read_text().split("\n")[0].split()
    src, tgt = SHARED / "faust_r" / f"{a}.off", SHARED / "faust_r" / f"{b}.off"
    if not src.exists():
        pytest.fail(f"{src} is missing: the tests need ../shared/data beside the repository")
    vts_a = read_ids(SHARED / "faust_r" / "corres" / f"{a}.vts") - 1
    vts_b = read_ids(SHARED / "faust_r" / "corres" / f"{b}.vts") - 1
    rows = [0, 1000, 2000, 3000, 4000]
    landmarks = np.stack([vts_a[rows], vts_b[rows]], axis=1)
    lmk_file = tmp_path_factory.mktemp("faust") / "landmarks.txt"
    np.savetxt(lmk_file, landmarks, fmt="%d")
    return {
        "src": src,
        "tgt": tgt,
        "landmarks": landmarks,
        "landmarks_file": lmk_file,
        "gt_src": vts_a,
        "gt_tgt": vts_b,
    }
