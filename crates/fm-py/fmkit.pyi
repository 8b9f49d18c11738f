"""Type stubs of the fmkit extension module (crates/fm-py).

Non-rigid shape matching with functional maps (ZoomOut, Discrete
Optimization, smooth Dirichlet-energy refinement), from numpy. Every
function runs the same library calls as the ``fm`` command it names; see
docs/python.md.

Map directions: ``src_to_tgt`` has one entry per source vertex (a row of
``src.vertices``) holding its target vertex; ``tgt_to_src`` one per target
vertex. ``fmap_12`` (C_12) carries spectral coefficients of source functions
to the target, ``fmap_21`` the other way.
"""

import os
import pathlib
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
#: The preset of ``match`` when none is named (the library's default).
DEFAULT_PRESET: str
#: The Laplacian of ``match``, ``eigenbasis`` and ``laplacian`` by default.
DEFAULT_LAPLACIAN: str
#: The basis size K of ``match`` and ``eigenbasis`` by default.
DEFAULT_N_EIGEN: int
#: Every preset name ``match`` accepts.
PRESETS: List[str]
#: Every Laplacian name (``"intrinsic"``, ``"cotan"``).
LAPLACIANS: List[str]

PathLike = Union[str, "os.PathLike[str]"]
IntArray = npt.ArrayLike
"""Any integer array (list, numpy array of any integer dtype)."""

class Mesh:
    """A triangle mesh: (n, 3) float64 vertices and (m, 3) 0-based faces.

    ``Mesh(vertices, faces)`` keeps the arrays themselves (no copy) when
    vertices are C-contiguous float64 and faces C-contiguous int64, int32,
    uint32 or uint64; other dtypes or layouts are converted once. Raises
    ValueError for a wrong shape or dtype, a non-finite coordinate, a face
    id out of range or a face using a vertex twice (naming the vertex or
    face).
    """

    def __init__(self, vertices: npt.ArrayLike, faces: IntArray) -> None: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]:
        """(n, 3) float64 positions: the array given (or its float64 copy)."""
    @property
    def faces(self) -> npt.NDArray[np.integer[Any]]:
        """(m, 3) vertex ids: the array given (or its int64 copy)."""
    @property
    def n_vertices(self) -> int: ...
    @property
    def n_faces(self) -> int: ...
    @property
    def path(self) -> Optional[pathlib.Path]:
        """The file the mesh was read from (``load_mesh``), else None."""
    def save(self, path: PathLike) -> None:
        """Write .off, .obj or .ply (by the extension), atomically.

        Raises OSError when the file cannot be written, ValueError for an
        unsupported extension.
        """

MeshLike = Union[Mesh, PathLike]
"""A Mesh, or the path of a mesh file (.off, .obj, .ply)."""

def load_mesh(path: PathLike) -> Mesh:
    """Read a mesh file (.off, .obj, .ply).

    Raises OSError (FileNotFoundError, ...) if it cannot be read, ValueError
    if it is not a valid mesh (naming the line).
    """

class MatchResult:
    """The result of ``match``; maps are in the meshes' own vertex ids."""

    @property
    def src_to_tgt(self) -> npt.NDArray[np.int64]:
        """(n_src,) int64: for each source vertex its target vertex."""
    @property
    def tgt_to_src(self) -> npt.NDArray[np.int64]:
        """(n_tgt,) int64: for each target vertex its source vertex."""
    @property
    def fmap_12(self) -> npt.NDArray[np.float64]:
        """(K, K) C_12: source coefficients to target (from tgt_to_src)."""
    @property
    def fmap_21(self) -> npt.NDArray[np.float64]:
        """(K, K) C_21: target coefficients to source (from src_to_tgt)."""
    @property
    def summary(self) -> Dict[str, Any]:
        """The dict of ``fm match``'s summary.json."""
    @property
    def warnings(self) -> List[str]:
        """What preprocessing repaired and what was lowered (K, schedule)."""
    @property
    def preset(self) -> str: ...
    @property
    def n_eigen(self) -> int:
        """The basis size K used (lowered for small meshes)."""
    def write(self, dir: PathLike) -> List[pathlib.Path]:
        """Write the files of ``fm match -o DIR`` (atomically); their paths."""

def match(
    src: MeshLike,
    tgt: MeshLike,
    preset: str = "rhm_oriented",
    landmarks: Optional[IntArray] = None,
    init_map: Union[None, IntArray, Tuple[Optional[IntArray], Optional[IntArray]]] = None,
    n_eigen: int = 200,
    laplacian: str = "intrinsic",
    config: Union[None, PathLike, Mapping[str, Any]] = None,
    *,
    threads: Optional[int] = None,
) -> MatchResult:
    """Dense correspondences from ``src`` (S1) to ``tgt`` (S2), as ``fm match``.

    landmarks: (L, 2) integer array of (source vertex, target vertex) pairs,
    0-based (at least 3 distinct, 5 recommended). init_map: a (n_src,)
    src_to_tgt map, or a pair (src_to_tgt, tgt_to_src) either of which may
    be None (the missing direction is derived by the nearest image in 3-D).
    Without either, the initialization is landmark-free (extremity hypotheses
    scored without ground truth; near-isometric pairs, as ``fm match``).
    config: overrides of the preset, as a dict of the TOML keys
    (``{"nit": 8, "smooth": {"smooth_weight": 1e-2}}``) or a TOML file.
    threads: run in a pool of this many threads (default: RAYON_NUM_THREADS
    or one per core).

    The GIL is released while it computes; Ctrl-C stops it between
    iterations (KeyboardInterrupt). Raises ValueError for bad input (ids out
    of range, unknown preset or key), OSError for unreadable files,
    RuntimeError for numerical failures.
    """

def evaluate(
    src: MeshLike,
    tgt: MeshLike,
    src_to_tgt: IntArray,
    tgt_to_src: Optional[IntArray] = None,
    gt_src: Optional[IntArray] = None,
    gt_tgt: Optional[IntArray] = None,
    gt_map: Optional[IntArray] = None,
    *,
    gt_pairs: Optional[IntArray] = None,
    gt_identity: bool = False,
    geodesics: str = "heat",
    also_dijkstra: bool = False,
) -> Dict[str, Any]:
    """The metrics of ``src_to_tgt`` against ground truth: ``fm eval --json``.

    Exactly one ground truth: gt_map ((n_src,) dense source-to-target map),
    gt_src and gt_tgt (template correspondences: row k of each is the same
    template point, 0-based), gt_pairs ((P, 2) pairs), or gt_identity.
    tgt_to_src enables ``bijectivity``. Keys: accuracy, coverage,
    smoothness, smoothness_ratio, conformal (and its variants), n_gt_points,
    geodesics, seconds, ground_truth, bijectivity (with tgt_to_src),
    accuracy_dijkstra (with also_dijkstra). Geodesic figures are x100 in
    units of sqrt(area).
    """

def eigenbasis(
    mesh: MeshLike, k: int = 200, laplacian: str = "intrinsic"
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(eigenvalues (k,), eigenvectors (n, k), mass (n,)) of W phi = lambda A phi.

    Computed as the match does: on the mesh centered and scaled to unit
    area (the eigenvalues of ``fm spectrum``); eigenvectors are
    mass-orthonormal (phi.T @ (mass[:, None] * phi) = I). If preprocessing
    repaired the mesh (welded or dropped vertices), rows are the kept
    vertices and a UserWarning says so.
    """

def laplacian(mesh: MeshLike, laplacian: str = "intrinsic") -> Tuple[Any, npt.NDArray[np.float64]]:
    """(W, mass): the stiffness as a scipy.sparse CSC matrix (n, n) and the lumped mass (n,).

    On the mesh as ``eigenbasis`` sees it. Raises ImportError (before
    computing anything) when scipy is not installed.
    """

def render(
    src: MeshLike,
    tgt: MeshLike,
    src_to_tgt: IntArray,
    path: PathLike,
    tgt_to_src: Optional[IntArray] = None,
    *,
    views: str = "front",
    size: Tuple[int, int] = (1200, 600),
) -> None:
    """Write the PNG of ``fm render``: source left coloured by position, target right.

    The target takes the colours along tgt_to_src when given (no holes),
    else the mean colour of the source vertices src_to_tgt sends to it
    (grey where none). views: comma-separated front, back, left, right,
    top, bottom or AZ:EL, one image row each.
    """
