"""meshfilter: Laplacian and linear anisotropic mesh filtering on numpy arrays.

After G. Taubin, *Linear Anisotropic Mesh Filtering* (IBM Research Report
RC22213, 2001): Taubin lambda|mu smoothing without shrinkage, face normals
filtered on the unit sphere, and the paper's two-phase denoiser (filter the
normals, then integrate them with the anisotropic Laplacian) that removes
noise without shrinking the mesh or sliding vertices along it.

Meshes are arrays:

* ``vertices``: an ``(n, 3)`` float64 array. A C-contiguous float64 array is
  read in place (no conversion copy); any other dtype or layout is converted
  once.
* ``faces``: an ``(m, k)`` integer array for meshes whose faces all have k
  corners (triangles: k = 3), or a pair ``(offsets, indices)`` for polygon
  meshes of mixed sizes: face ``f`` is ``indices[offsets[f]:offsets[f + 1]]``
  and ``offsets`` has ``m + 1`` entries starting at 0.

Results are new arrays in the input's vertex order; the input is never
modified unless an ``out=`` array is given. The work runs in Rust with the
GIL released. Impossible parameters and bad arrays raise ``ValueError`` with
the command line's message; unreadable files raise :class:`MeshFormatError`
(a ``ValueError``) naming the file and line or byte; I/O failures raise
``OSError``.

>>> import numpy as np, meshfilter
>>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
>>> f = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
>>> meshfilter.smooth(v, f).shape
(4, 3)
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, TypedDict, Union, overload

import numpy as np

from . import _core as _core_module
from ._core import MeshFormatError


class _Guarded:
    """The extension module, its functions guarded: a Rust panic (pyo3's
    ``PanicException``, a ``BaseException`` that ``except Exception`` does
    not catch) becomes ``RuntimeError`` with its message, and an integer
    argument out of range a ``ValueError`` naming it, not ``OverflowError``."""

    def __init__(self, module: Any) -> None:
        self._module = module

    def __getattr__(self, name: str) -> Any:
        f = getattr(self._module, name)
        if not callable(f) or isinstance(f, type):
            return f

        def guarded(*args: Any, **kwargs: Any) -> Any:
            options = [a for a in args if isinstance(a, dict)]
            for key, value in [kv for d in options + [kwargs] for kv in d.items()]:
                if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
                    if value < 0 or value > np.iinfo(np.int64).max:
                        raise ValueError(f"{key} must be a non-negative integer, got {value}")
            try:
                return f(*args, **kwargs)
            except BaseException as e:  # noqa: BLE001 - only the panic is turned into another type
                if type(e).__name__ == "PanicException":
                    raise RuntimeError(f"meshfilter internal error in {name}: {e}") from None
                raise

        guarded.__name__ = name
        guarded.__doc__ = getattr(f, "__doc__", None)
        return guarded


_core = _Guarded(_core_module)

__all__ = [
    "MeshFormatError",
    "smooth",
    "normals",
    "denoise",
    "plan",
    "knobs",
    "DenoiseKnobs",
    "NORMAL_KNOBS",
    "integrate",
    "subdivide",
    "dual",
    "noise",
    "compare",
    "spectrum",
    "transfer",
    "info",
    "read",
    "write",
    "render",
    "from_trimesh",
    "to_trimesh",
    "from_open3d",
    "to_open3d",
    "from_pyvista",
    "to_pyvista",
    "Faces",
]

#: Faces: an ``(m, k)`` integer array, or ``(offsets, indices)``.
Faces = Union[np.ndarray, Tuple[np.ndarray, np.ndarray], Sequence[Sequence[int]]]
Path = Union[str, "os.PathLike[str]"]

_U32_MAX = np.iinfo(np.uint32).max


def _vertices(v: Any, name: str = "vertices") -> np.ndarray:
    """An ``(n, 3)`` C-contiguous float64 view of ``v`` (the same object when it
    already is one: no copy). Only real numbers are coordinates: floating
    arrays, and integer arrays converted exactly; complex, boolean, object
    and text arrays are refused (numpy would drop an imaginary part or read
    True as 1 without a word)."""
    kind = np.asarray(v).dtype.kind
    if kind not in "fiu":
        raise ValueError(
            f"{name} must be a real floating array (float32 or float64; integers are converted), "
            f"got dtype {np.asarray(v).dtype}"
        )
    a = np.ascontiguousarray(v, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name} must be an (n, 3) array, got shape {a.shape}")
    return a


def _indices(a: Any, what: str) -> np.ndarray:
    a = np.asarray(a)
    if a.size and not np.issubdtype(a.dtype, np.integer):
        if np.issubdtype(a.dtype, np.floating) and np.all(np.isfinite(a)) and np.all(a == np.round(a)):
            a = a.astype(np.int64)
        else:
            raise ValueError(f"{what} must be integers, got dtype {a.dtype}")
    if a.size:
        lo, hi = int(a.min()), int(a.max())
        if lo < 0:
            bad = int(np.argmax(a.ravel() < 0))
            raise ValueError(f"{what}: entry {bad} is {lo}, indices must be >= 0")
        if hi > _U32_MAX:
            raise ValueError(f"{what}: index {hi} is out of range (the maximum is {_U32_MAX})")
    return np.ascontiguousarray(a, dtype=np.uint32).ravel()


def _corners(a: Any, what: str) -> np.ndarray:
    """Corner indices as a flat int64 array (no copy when they already are
    C-contiguous int64); the range is checked in Rust, in the same pass as
    the conversion."""
    a = np.asarray(a)
    if a.size and not np.issubdtype(a.dtype, np.integer):
        if np.issubdtype(a.dtype, np.floating) and np.all(np.isfinite(a)) and np.all(a == np.round(a)):
            a = a.astype(np.int64)
        else:
            raise ValueError(f"{what} must be integers, got dtype {a.dtype}")
    if a.dtype == np.uint64 and a.size and int(a.max()) > _U32_MAX:
        raise ValueError(f"{what}: index {int(a.max())} is out of range (the maximum is {_U32_MAX})")
    return np.ascontiguousarray(a, dtype=np.int64).ravel()


def _faces(faces: Faces) -> Tuple[Union[int, np.ndarray], np.ndarray]:
    """The faces for the extension: ``(k, indices)`` for an ``(m, k)`` array
    (the offsets are built in Rust), or ``(offsets, indices)`` as uint32
    and int64."""
    if isinstance(faces, tuple) and len(faces) == 2 and np.ndim(faces[0]) == 1 and np.ndim(faces[1]) == 1:
        return _indices(faces[0], "face offsets"), _corners(faces[1], "face indices")
    f = np.asarray(faces)
    if f.ndim != 2:
        raise ValueError(
            f"faces must be an (m, k) integer array or a pair (offsets, indices), got shape {f.shape}"
        )
    m, k = f.shape
    if m * k > _U32_MAX:
        raise ValueError(f"faces: {m * k} corners is more than the supported {_U32_MAX}")
    if k == 0:
        return np.zeros(m + 1, np.uint32), np.zeros(0, np.int64)
    return k, _corners(f, "faces")


def _offsets(o: Union[int, np.ndarray], i: np.ndarray) -> np.ndarray:
    """Explicit face offsets from either form of :func:`_faces`."""
    if isinstance(o, int):
        return np.arange(0, len(i) + 1, o, dtype=np.int64)
    return o.astype(np.int64)


def _face_count(o: Union[int, np.ndarray], i: np.ndarray) -> int:
    return len(i) // o if isinstance(o, int) else len(o) - 1


def _mesh(vertices: Any, faces: Faces) -> Tuple[np.ndarray, Union[int, np.ndarray], np.ndarray]:
    v = _vertices(vertices)
    o, i = _faces(faces)
    return v, o, i


def _mask(sel: Any, count: int, what: str) -> Optional[np.ndarray]:
    """A boolean mask from a mask or an index array (``None`` stays ``None``)."""
    if sel is None:
        return None
    a = np.asarray(sel)
    if a.dtype == np.bool_:
        if a.shape != (count,):
            raise ValueError(f"{what} mask has shape {a.shape}, expected ({count},)")
        return np.ascontiguousarray(a)
    idx = _indices(a, what).astype(np.int64)
    if idx.size and idx.max() >= count:
        raise ValueError(f"{what} index {int(idx.max())} is out of range (there are {count})")
    m = np.zeros(count, dtype=np.bool_)
    m[idx] = True
    return m


def _creases(creases: Any) -> Optional[np.ndarray]:
    if creases is None:
        return None
    c = np.asarray(creases)
    if c.ndim != 2 or c.shape[1] != 2:
        raise ValueError(f"creases must be a (k, 2) array of vertex pairs, got shape {c.shape}")
    return np.ascontiguousarray(_indices(c, "creases").reshape(-1, 2), dtype=np.uint64)


def _fixed_faces(fix_faces: Any, face_count: int) -> Tuple[Optional[np.ndarray], bool]:
    if isinstance(fix_faces, str):
        if fix_faces != "boundary":
            raise ValueError(f"fix_faces must be 'boundary', a mask or face indices, got {fix_faces!r}")
        return None, True
    return _mask(fix_faces, face_count, "fix_faces"), False


def _out(out: Optional[np.ndarray], n: int) -> Optional[np.ndarray]:
    if out is None:
        return None
    if not isinstance(out, np.ndarray) or out.dtype != np.float64 or out.shape != (n, 3) or not out.flags.writeable:
        raise ValueError(f"out must be a writeable ({n}, 3) float64 array")
    return out


def _apart(a: np.ndarray, out: Optional[np.ndarray]) -> np.ndarray:
    """``a``, or a copy of it when ``out`` shares its memory (``out=vertices``
    writes the result over the input, which is read first)."""
    if out is not None and isinstance(out, np.ndarray) and np.may_share_memory(a, out):
        return a.copy()
    return a


def smooth(
    vertices: Any,
    faces: Faces,
    *,
    filter: str = "taubin",
    lambda_: Optional[float] = None,
    lam: Optional[float] = None,
    mu: Optional[float] = None,
    pass_band: Optional[float] = None,
    window: Optional[str] = None,
    steps: Optional[int] = None,
    lambdas: Optional[Sequence[float]] = None,
    weights: str = "uniform",
    nonlinear: bool = False,
    refresh_every: Optional[int] = None,
    boundary: str = "free",
    fix: Any = None,
    crease_angle: Optional[float] = None,
    creases: Any = None,
    out: Optional[np.ndarray] = None,
) -> np.ndarray:
    """Smooth vertex positions with a polynomial filter of the Laplacian
    (paper sections 3-6); ``meshfilter smooth`` on the command line.

    One step is ``x <- x + lambda * L(x)``, ``L(x)_i`` the weighted mean of the
    neighbours of vertex i minus ``x_i``.

    Parameters
    ----------
    filter : {'taubin', 'laplacian', 'sinc', 'list'}, default 'taubin'
        'taubin' alternates lambda > 0 and mu < -lambda, a low-pass filter
        that does not shrink (the paper's lambda = 0.6307, mu = -0.6732);
        'laplacian' repeats one lambda (it shrinks); 'sinc' is the
        windowed-sinc low-pass filter (Taubin, Zhang, Golub 1996; VTK's
        vtkWindowedSincPolyDataFilter); 'list' applies ``lambdas`` in order.
    lambda_, lam : float, default 0.6307
        Step size lambda (either name).
    mu : float, optional
        Taubin's mu [default: -0.6732, or from ``pass_band``].
    pass_band : float, optional
        Pass-band frequency k_PB in (0, 2): Taubin's mu from
        1/lambda + 1/mu = k_PB, or the sinc filter's cut-off [default 0.1].
    window : {'nuttall', 'hamming', 'hanning', 'blackman'}, optional
        Window of the sinc filter [default 'nuttall'].
    steps : int, optional
        Number of single Laplacian steps [default: 10; 20 for 'sinc']; 10
        Taubin steps are 5 lambda|mu pairs.
    lambdas : sequence of float, optional
        The step sizes of ``filter='list'``.
    weights : {'uniform', 'fujiwara', 'cotan'}, default 'uniform'
        Neighbour weights: 1/valence (the paper's), 1/edge length, or
        cotangent weights with negative ones clamped to 0.
    nonlinear : bool, default False
        Recompute the weights from the current positions every
        ``refresh_every`` steps.
    boundary : {'free', 'fixed', 'project', 'curve'}, default 'free'
        Boundary vertices: filtered like the others, not moved, moved along
        their normal only (paper section 6), or smoothed along the boundary.
    fix : bool mask (n,) or index array, optional
        Vertices that do not move.
    crease_angle : float, optional
        Edges whose dihedral angle exceeds this many degrees are creases,
        along which vertices are smoothed as curves.
    creases : (k, 2) int array, optional
        Crease edges as vertex pairs (added to ``crease_angle``'s).
    out : (n, 3) float64 array, optional
        Write the result here instead of a new array.

    Returns
    -------
    (n, 3) float64 array of new positions, in the input's vertex order.
    """
    if lambda_ is not None and lam is not None and lambda_ != lam:
        raise ValueError("give lambda_ or lam, not both")
    v, o, i = _mesh(vertices, faces)
    v = _apart(v, out)
    return _core.smooth(
        v, o, i,
        dict(filter=filter, lam=lambda_ if lambda_ is not None else lam, mu=mu, pass_band=pass_band,
             window=window, steps=steps, lambdas=None if lambdas is None else [float(x) for x in lambdas],
             weights=weights, nonlinear=nonlinear, refresh_every=refresh_every, boundary=boundary,
             fixed=_mask(fix, len(v), "fix"), crease_angle=crease_angle, creases=_creases(creases)),
        out=_out(out, len(v)),
    )


class DenoiseKnobs(TypedDict, total=False):
    """The keyword arguments of :func:`denoise` and :func:`plan`: the
    library's knobs (:func:`knobs` lists them with their defaults); every
    one is optional and means "the preset's value" when left out."""

    preset: str
    normal_filter: str
    normal_steps: int
    normal_lambda: float
    normal_mu: float
    normal_lambdas: Sequence[float]
    normal_weights: str
    spatial_sigma: float
    range_sigma: float
    neighbours: str
    radius: float
    fix_boundary_faces: bool
    crease_angle: float
    vertex_filter: str
    vertex_steps: int
    vertex_lambda: float
    vertex_mu: float
    vertex_lambdas: Sequence[float]
    vertex_update: str
    rounds: int
    integrate: str
    fidelity: float
    solver: str
    rigidity: float
    boundary: str
    presmooth_boundary: int
    presmooth_filter: str
    presmooth_steps: int
    allow_flips: bool


#: The knobs of phase 1, shared by :func:`normals` and :func:`denoise`.
NORMAL_KNOBS = (
    "normal_filter", "normal_steps", "normal_lambda", "normal_mu", "normal_lambdas", "normal_weights",
    "spatial_sigma", "range_sigma", "neighbours", "radius", "fix_boundary_faces", "crease_angle",
)


def knobs() -> List[Dict[str, Any]]:
    """The library's knobs of :func:`denoise`: each a dict with ``name``,
    ``kind`` ('choice', 'switch', 'count', 'real', 'reals'), ``help`` (what
    it does and its default in each preset), ``defaults`` (each preset's
    own value, ``{'fig1': 4, 'organic': 10, 'cad': 1}``; a preset that
    chooses the value from the mesh or does not use the knob is left out)
    and, for choices, ``values``; for counts ``min`` and ``max``. The same list the CLI's flags and the studio's
    controls are checked against."""
    out = []
    for k in _core.knobs():
        k = dict(k)
        k["defaults"] = json.loads(k["defaults"])
        out.append(k)
    return out


def _knob_doc() -> str:
    return "\n".join(f"    {k['name']}\n        {k['help']}" for k in _core_module.knobs())


def _selections(v: np.ndarray, o: Union[int, np.ndarray], i: np.ndarray, fix: Any, fix_faces: Any,
                creases: Any, knobs: Dict[str, Any]) -> Dict[str, Any]:
    """The selections as the extension takes them; ``fix_faces='boundary'``
    is the knob ``fix_boundary_faces``."""
    ff, fb = _fixed_faces(fix_faces, _face_count(o, i))
    if fb:
        knobs["fix_boundary_faces"] = True
    return {"fixed": _mask(fix, len(v), "fix"), "fixed_faces": ff, "creases": _creases(creases)}


def normals(
    vertices: Any,
    faces: Faces,
    *,
    fix_faces: Any = None,
    creases: Any = None,
    tiles: Optional[int] = None,
    **knobs: Any,
) -> np.ndarray:
    """Filter the face normals on the unit sphere (paper sections 8-9);
    ``meshfilter normals``.

    Each step rotates a face's normal towards the mean of its neighbours'
    (Rodrigues, eq. 17), so normals stay unit length. The defaults are the
    paper's Fig. 1: 4 steps of lambda 0.5 with uniform weights over the
    faces sharing an edge.

    Parameters
    ----------
    fix_faces : 'boundary', bool mask (m,) or index array, optional
        Faces whose normals do not change.
    creases : (k, 2) vertex pairs, optional
        Crease edges cut out of the neighbourhoods (with ``crease_angle``).
    tiles : int, optional
        Filter in this many tiles, one at a time (``meshfilter normals
        --tiles``): the same result, bit for bit, with the operator's
        working memory that of one tile.
    **knobs
        The phase-1 knobs of :func:`denoise` (``NORMAL_KNOBS``).

    Returns
    -------
    (m, 3) float64 array of unit face normals (0 for degenerate faces).
    """
    v, o, i = _mesh(vertices, faces)
    sel = _selections(v, o, i, None, fix_faces, creases, knobs)
    return _core.normals(v, o, i, knobs, fixed_faces=sel["fixed_faces"], creases=sel["creases"],
                         tiles=None if tiles is None else int(tiles))


@overload
def denoise(vertices: Any, faces: Faces, *, fix: Any = ..., fix_faces: Any = ..., creases: Any = ...,
            out: Optional[np.ndarray] = ..., report: Literal[False] = ..., **knobs: Any) -> np.ndarray: ...
@overload
def denoise(vertices: Any, faces: Faces, *, fix: Any = ..., fix_faces: Any = ..., creases: Any = ...,
            out: Optional[np.ndarray] = ..., report: Literal[True], **knobs: Any
            ) -> Tuple[np.ndarray, Dict[str, Any]]: ...
def denoise(
    vertices: Any,
    faces: Faces,
    *,
    fix: Any = None,
    fix_faces: Any = None,
    creases: Any = None,
    out: Optional[np.ndarray] = None,
    report: bool = False,
    **knobs: Any,
) -> Union[np.ndarray, Tuple[np.ndarray, Dict[str, Any]]]:
    """Denoise with the paper's two-phase algorithm (Fig. 1); ``meshfilter
    denoise``: filter the face normals on the sphere, then move the vertices
    so that the faces follow them (the linear anisotropic Laplacian, eq. 13).
    Vertices move only along their faces' normals: no shrinkage, no
    tangential drift.

    By default the mesh chooses between the organic and the cad preset
    (``preset='auto'``), as the CLI does, and the knobs given apply to the
    one it keeps; :func:`plan` shows what will run, and ``report=True``
    says what ran.

    Parameters
    ----------
    fix : bool mask (n,) or index array, optional
        Vertices that do not move.
    fix_faces : 'boundary', bool mask (m,) or index array, optional
        Faces whose normals do not change.
    creases : (k, 2) vertex pairs, optional
        Crease edges cut out of the neighbourhoods.
    out : (n, 3) float64 array, optional
    report : bool, default False
        Also return a dict of what ran: ``preset`` (asked for), ``ran``
        (the preset that ran: what ``auto`` kept), ``forced_by`` (the knob
        that made ``auto`` run one preset, or None), ``auto`` and ``scale``
        (the measurements each choice was made by, with ``reason``, the
        CLI's ``-v`` sentence), ``flipped_faces_repaired``.
    **knobs
        The library's knobs (:class:`DenoiseKnobs`, :func:`knobs`), named
        as the CLI's flags with ``_`` for ``-``:

{knobs}

    Returns
    -------
    (n, 3) float64 array of denoised positions; with ``report=True``, the
    positions and the report dict.
    """
    v, o, i = _mesh(vertices, faces)
    v = _apart(v, out)
    sel = _selections(v, o, i, fix, fix_faces, creases, knobs)
    x, said = _core.denoise(v, o, i, knobs, sel, out=_out(out, len(v)))
    return (x, dict(json.loads(said))) if report else x


def plan(
    vertices: Any,
    faces: Faces,
    *,
    fix: Any = None,
    fix_faces: Any = None,
    creases: Any = None,
    **knobs: Any,
) -> Dict[str, Any]:
    """The plan :func:`denoise` would run with the same arguments, as a dict:
    every step count, weight mode and scale, the constraints, and (on a mesh
    of more than 60,000 faces, judged on a sample) what ``auto`` chose and
    why. The same JSON as ``meshfilter denoise IN --plan``. Nothing is
    filtered beyond what resolving needs."""
    v, o, i = _mesh(vertices, faces)
    sel = _selections(v, o, i, fix, fix_faces, creases, knobs)
    return dict(json.loads(_core.plan(v, o, i, knobs, sel)))


if denoise.__doc__:
    denoise.__doc__ = denoise.__doc__.replace("{knobs}", _knob_doc())


def integrate(
    vertices: Any,
    faces: Faces,
    normals: Any,
    *,
    at: str = "faces",
    integrate: str = "solve",
    fidelity: Optional[float] = None,
    solver: str = "auto",
    rigidity: Optional[float] = None,
    steps: Optional[int] = None,
    lambda_: Optional[float] = None,
    lam: Optional[float] = None,
    fix: Any = None,
    boundary: str = "fixed",
    out: Optional[np.ndarray] = None,
) -> np.ndarray:
    """Move the vertices so that the faces follow the given normals (shape
    design by editing normals, paper section 12); ``meshfilter integrate``.

    Parameters
    ----------
    normals : (m, 3) or (n, 3) float array
        One normal per face (``at='faces'``) or per vertex (``at='vertices'``);
        non-unit ones are normalised, zero ones constrain nothing, non-finite
        ones are an error.
    at : {'faces', 'vertices'}, default 'faces'
        Vertex normals are integrated through the dual mesh and recovered by
        dual mesh resampling (paper section 12; see :func:`dual`).
    integrate : {'solve', 'steps'}, default 'solve'
        Minimise psi + epsilon * sum |x_i - x_i^0|^2 exactly, or take
        ``steps`` anisotropic Laplacian steps of size ``lambda_``.
    fidelity : float, optional
        Epsilon of 'solve' (dimensionless, >= 0) [default 0.3]; 0 goes to
        the exact minimiser however far it is (shape design).
    solver : {'auto', 'cholesky', 'cg'}, default 'auto'
        Linear solver of 'solve': a sparse Cholesky factorisation (a few
        iterations) or Jacobi-preconditioned conjugate gradients; 'auto'
        factorises below fidelity 0.01 when the factor fits.
    rigidity : float, optional
        Eta of 'solve': weight of keeping each face's edges, turned to follow
        its new normal [default 0.01 with fidelity 0, else 0].
    steps : int, optional
        Steps of 'steps' [default 10].
    lambda_, lam : float, optional
        Step size of 'steps' [default 0.5].
    fix : bool mask (n,) or index array, optional
    boundary : {'fixed', 'free'}, default 'fixed'
    out : (n, 3) float64 array, optional

    Returns
    -------
    (n, 3) float64 array of new positions.
    """
    v, o, i = _mesh(vertices, faces)
    v = _apart(v, out)
    n = _apart(_vertices(normals, "normals"), out)
    if at not in ("faces", "vertices"):
        raise ValueError(f"unknown at {at!r} (expected 'faces' or 'vertices')")
    count, what = (len(v), "vertices") if at == "vertices" else (_face_count(o, i), "faces")
    if len(n) != count:
        raise ValueError(f"normals has {len(n)} rows, the mesh has {count} {what}")
    return _core.integrate(
        v, o, i, n,
        dict(at=at, integrate=integrate, fidelity=fidelity, solver=solver, rigidity=rigidity,
             steps=None if steps is None else int(steps), lam=lambda_ if lambda_ is not None else lam,
             fixed=_mask(fix, len(v), "fix"), boundary=boundary),
        out=_out(out, len(v)),
    )


def subdivide(vertices: Any, faces: Faces, levels: int = 1) -> Tuple[np.ndarray, Faces]:
    """Refine the connectivity without moving anything; ``meshfilter
    subdivide`` (paper section 12, Fig. 11). A triangle mesh gets linear
    triangle quadrisection (a vertex at every edge midpoint, each triangle
    split into four); any other mesh the linear split into quads (edge
    midpoints and face centroids). Old vertices keep their positions and
    indices (the first n rows), so index sets of the input (fixed vertices)
    still name them.

    Returns
    -------
    ``(vertices, faces)`` of the refined mesh.
    """
    v, o, i = _mesh(vertices, faces)
    nv, no, ni = _core.subdivide(v, o, i, levels=int(levels))
    return nv, _faces_out(no, ni)


def dual(vertices: Any, faces: Faces) -> Tuple[np.ndarray, Faces, np.ndarray]:
    """The dual mesh; ``meshfilter dual``: a vertex at every face centroid (in
    face order), a face around every interior manifold vertex (the cycle of
    its faces' centroids, oriented like the vertex).

    Returns
    -------
    ``(vertices, faces, primal_vertex)``: ``primal_vertex[k]`` is the vertex
    dual face ``k`` stands for.
    """
    v, o, i = _mesh(vertices, faces)
    (dv, do, di), primal = _core.dual(v, o, i)
    return dv, _faces_out(do, di), primal.astype(np.int64)


def noise(
    vertices: Any,
    faces: Faces,
    *,
    sigma: float,
    direction: str = "normal",
    impulsive: Optional[float] = None,
    seed: int = 1,
) -> np.ndarray:
    """Add Gaussian noise to vertex positions, deterministic for a seed;
    ``meshfilter noise``.

    Parameters
    ----------
    sigma : float
        Standard deviation, in units of the mean edge length.
    direction : {'normal', 'random'}, default 'normal'
        Along the vertex normal, or independently on each coordinate.
    impulsive : float, optional
        Noise only this fraction of the vertices (in (0, 1]).
    seed : int, default 1
    """
    v, o, i = _mesh(vertices, faces)
    return _core.noise(v, o, i, dict(sigma=float(sigma), direction=direction, impulsive=impulsive, seed=int(seed)))


def compare(vertices: Any, faces: Faces, truth: Any) -> Dict[str, Optional[float]]:
    """Compare a result with a ground truth of the same vertices and faces;
    ``meshfilter compare --json`` (the same keys).

    Returns a dict: ``mean_angle_deg`` (mean face-normal angle error, degrees),
    ``ev`` (area-weighted RMS vertex-to-surface distance, Sun et al. 2007),
    ``ev_rel`` (ev / mean edge length of the truth), ``mean_dist``,
    ``hausdorff``, ``volume_change_percent`` (in percent; None for open meshes),
    ``tangential_rms`` (drift along the truth surface), ``flipped_faces``
    (normal more than 90° from the truth's) and ``degenerate_faces`` (zero
    area).
    """
    v, o, i = _mesh(vertices, faces)
    t = _vertices(truth, "truth")
    if len(t) != len(v):
        raise ValueError(f"truth has {len(t)} vertices, the mesh has {len(v)}: compare needs the same vertices")
    return dict(_core.compare(v, o, i, t))


def info(vertices: Any, faces: Faces) -> Dict[str, Any]:
    """Size, topology and geometry of a mesh (the keys of ``meshfilter info
    --json`` that do not concern the file)."""
    v, o, i = _mesh(vertices, faces)
    return dict(_core.info(v, o, i))


def spectrum(
    vertices: Any,
    faces: Faces,
    *,
    weights: str = "uniform",
    modes: Optional[int] = None,
    highest: bool = False,
    vectors: bool = False,
    fix: Any = None,
) -> Union[np.ndarray, Tuple[np.ndarray, np.ndarray]]:
    """Eigenvalues (frequencies, in [0, 2]) of the symmetrised Laplacian K of
    the vertex graph (paper sections 4-5); ``meshfilter spectrum``.

    All of them (dense) for small meshes, or ``modes`` of the lowest (or
    ``highest``) by Lanczos. With ``vectors=True`` (dense only), also the
    orthonormal eigenvectors as columns of an (n_free, n_eig) array, whose
    rows are the non-fixed vertices in order.
    """
    v, o, i = _mesh(vertices, faces)
    values, vecs, _rows = _core.spectrum(
        v, o, i, dict(weights=weights, modes=modes, highest=highest, vectors=vectors,
                      fixed=_mask(fix, len(v), "fix")),
    )
    if vectors:
        if vecs is None:
            raise ValueError("eigenvectors are computed for the dense case only: leave modes unset")
        return values, vecs
    return values


def transfer(
    k: Any,
    *,
    filter: str = "taubin",
    lambda_: Optional[float] = None,
    lam: Optional[float] = None,
    mu: Optional[float] = None,
    pass_band: Optional[float] = None,
    window: Optional[str] = None,
    steps: Optional[int] = None,
    lambdas: Optional[Sequence[float]] = None,
) -> np.ndarray:
    """The transfer function f(k) of a filter (the arguments of
    :func:`smooth`) at frequencies ``k`` in [0, 2]: how much of each
    frequency a smoothing run keeps (paper section 5)."""
    kk = np.ascontiguousarray(np.ravel(k), dtype=np.float64)
    return _core.transfer(
        kk, dict(filter=filter, lam=lambda_ if lambda_ is not None else lam, mu=mu, pass_band=pass_band,
                 window=window, steps=steps, lambdas=None if lambdas is None else [float(x) for x in lambdas]),
    ).reshape(np.shape(k))


def read(path: Path, format: Optional[str] = None) -> Tuple[np.ndarray, Faces]:
    """Read a mesh file (OBJ, PLY ascii/binary, OFF, STL) with meshfilter's
    readers: ``(vertices, faces)``, faces ``(m, k)`` when every face has k
    corners, else ``(offsets, indices)``. Vertex and face order are kept.
    Raises :class:`MeshFormatError` naming the file and line or byte."""
    v, o, i, _n = _core.read(os.fspath(path), format)
    return v, _faces_out(o, i)


def _faces_out(o: np.ndarray, i: np.ndarray) -> Faces:
    m = len(o) - 1
    if m > 0:
        sizes = np.diff(o)
        if np.all(sizes == sizes[0]):
            return i.astype(np.int64).reshape(m, int(sizes[0]))
    elif m == 0:
        return np.zeros((0, 3), dtype=np.int64)
    return o.astype(np.int64), i.astype(np.int64)


def write(
    path: Path,
    vertices: Any,
    faces: Faces,
    *,
    format: Optional[str] = None,
    binary: Optional[bool] = None,
    face_normals: Any = None,
    like: Optional[Path] = None,
) -> None:
    """Write a mesh atomically (temporary file + rename) as OBJ, PLY, OFF or
    STL (from the extension, or ``format``). ``binary`` chooses PLY/STL
    encoding [default binary]; ``face_normals`` (m, 3) are stored as PLY face
    properties nx ny nz. ``like`` names the file the mesh was read from: what
    it holds beyond positions and faces (OBJ texture coordinates, normals,
    groups and materials; binary PLY colours and other properties and
    elements) is kept around the new coordinates, as the CLI keeps it, when
    the output has the same format and the same vertices and faces."""
    v, o, i = _mesh(vertices, faces)
    n = None if face_normals is None else _vertices(face_normals, "face_normals")
    _core.write(os.fspath(path), v, o, i,
                dict(format=format, binary=binary, face_normals=n, like=None if like is None else os.fspath(like)))


def render(
    meshes: Sequence[Tuple[Any, Faces]],
    *,
    size: Tuple[int, int] = (512, 512),
    azimuth: float = 45.0,
    elevation: float = 35.264389682754654,
    edges: bool = False,
    titles: Optional[Sequence[str]] = None,
    truth: Any = None,
    error_max: float = 30.0,
) -> np.ndarray:
    """Render meshes side by side, flat shaded, into an RGB image
    ``(height, width * len(meshes), 3)`` uint8; ``meshfilter render``.

    ``size`` is one panel's (width, height). With ``truth`` (the clean
    vertices), faces are coloured by normal error from blue (0 degrees) to red
    (``error_max`` degrees).
    """
    arrays = [_mesh(v, f) for v, f in meshes]
    return _core.render(
        arrays, dict(width=int(size[0]), height=int(size[1]), azimuth=float(azimuth),
                     elevation=float(elevation), edges=edges, titles=list(titles or []),
                     truth=None if truth is None else _vertices(truth, "truth"), error_max=float(error_max)),
    )


# Interop: each imports its library only when called.


def from_trimesh(mesh: Any) -> Tuple[np.ndarray, np.ndarray]:
    """``(vertices, faces)`` of a ``trimesh.Trimesh`` (its arrays, in order)."""
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)


def to_trimesh(vertices: Any, faces: Faces) -> Any:
    """A ``trimesh.Trimesh`` with these arrays, not processed (no merging or
    reordering of vertices). Polygon faces are fanned into triangles."""
    import trimesh

    return trimesh.Trimesh(vertices=np.asarray(vertices, dtype=np.float64), faces=_triangles(faces), process=False)


def from_open3d(mesh: Any) -> Tuple[np.ndarray, np.ndarray]:
    """``(vertices, faces)`` of an ``open3d.geometry.TriangleMesh``."""
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.triangles, dtype=np.int64)


def to_open3d(vertices: Any, faces: Faces) -> Any:
    """An ``open3d.geometry.TriangleMesh`` with these arrays (polygons fanned)."""
    import open3d as o3d

    m = o3d.geometry.TriangleMesh()
    m.vertices = o3d.utility.Vector3dVector(np.asarray(vertices, dtype=np.float64))
    m.triangles = o3d.utility.Vector3iVector(_triangles(faces).astype(np.int32))
    return m


def from_pyvista(mesh: Any) -> Tuple[np.ndarray, Faces]:
    """``(vertices, faces)`` of a ``pyvista.PolyData`` (polygons kept as
    ``(offsets, indices)`` when their sizes differ)."""
    cells = np.asarray(mesh.faces, dtype=np.int64)
    offsets = [0]
    indices: List[int] = []
    k = 0
    while k < len(cells):
        n = int(cells[k])
        indices.extend(cells[k + 1:k + 1 + n].tolist())
        offsets.append(len(indices))
        k += n + 1
    o, i = np.array(offsets, np.int64), np.array(indices, np.int64)
    return np.asarray(mesh.points, dtype=np.float64), _faces_out(o, i)


def to_pyvista(vertices: Any, faces: Faces) -> Any:
    """A ``pyvista.PolyData`` with these vertices and faces (any sizes)."""
    import pyvista as pv

    k, i = _faces(faces)
    o = _offsets(k, i)
    cells: List[int] = []
    for f in range(len(o) - 1):
        cells.append(int(o[f + 1] - o[f]))
        cells.extend(i[o[f]:o[f + 1]].tolist())
    return pv.PolyData(np.asarray(vertices, dtype=np.float64), np.array(cells, dtype=np.int64))


def _triangles(faces: Faces) -> np.ndarray:
    k, i = _faces(faces)
    o = _offsets(k, i)
    if len(o) > 1 and np.all(np.diff(o) == 3):
        return i.astype(np.int64).reshape(-1, 3)
    tris = []
    for f in range(len(o) - 1):
        c = i[o[f]:o[f + 1]]
        for k in range(1, len(c) - 1):
            tris.append((c[0], c[k], c[k + 1]))
    return np.array(tris, dtype=np.int64).reshape(-1, 3)
