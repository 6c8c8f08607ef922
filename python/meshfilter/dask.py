"""Batch runs of one filter over many mesh files on Dask, and one big mesh
denoised in tiles spread over a cluster.

``map_files`` submits one task per file; each task reads, filters and
writes its own file (so no mesh crosses the network: only paths and the
report row do), and a bad file only fails its own row. Works with any
``distributed.Client``: a laptop's ``LocalCluster`` or a cluster's
scheduler address. Needs the optional extra ``meshfilter[dask]``.

>>> from distributed import Client, LocalCluster          # doctest: +SKIP
>>> rows = map_files(glob.glob("scans/*.ply"), "clean/", operation="denoise",
...                  client=Client(LocalCluster(n_workers=2)))  # doctest: +SKIP

``denoise_tiled`` runs one mesh's denoise as one task per tile and pass:
every task reads the file (on storage every worker sees), resolves the
same plan and returns its tile's part; the client runs the plan, puts the
parts together and writes the result, the same positions as in one piece
(``meshfilter denoise --tiles``), for every preset.
"""

from __future__ import annotations

import os
import time
from typing import Any, Dict, Iterable, List, Optional, Tuple, Union

OPERATIONS = ("smooth", "denoise", "normals", "noise")


def process_file(input: str, output: str, operation: str = "denoise", **options: Any) -> Dict[str, Any]:
    """Reads ``input``, runs ``operation`` with ``options`` and writes
    ``output`` atomically (a temporary file renamed into place: a killed task
    leaves no half-written output). Returns the report row; never raises for
    a bad file (its row names the error)."""
    import meshfilter

    start = time.perf_counter()
    row: Dict[str, Any] = {"input": input, "output": output, "vertices": None, "seconds": None, "error": None}
    try:
        if operation not in OPERATIONS:
            raise ValueError(f"unknown operation {operation!r} (expected one of {', '.join(OPERATIONS)})")
        v, f = meshfilter.read(input)
        row["vertices"] = int(len(v))
        if operation == "normals":
            n = meshfilter.normals(v, f, **options)
            meshfilter.write(output, v, f, face_normals=n)
        else:
            x = getattr(meshfilter, operation)(v, f, **options)
            meshfilter.write(output, x, f, like=input)  # attributes kept, as the CLI keeps them
        if not os.path.isfile(output) or os.path.getsize(output) == 0:
            raise OSError(f"{output}: the output was not written")
    except Exception as e:  # noqa: BLE001 - the row carries every failure
        row["error"] = f"{type(e).__name__}: {e}"
    row["seconds"] = time.perf_counter() - start
    return row


def _client_or_own(client: Optional[Any]) -> Tuple[Any, Optional[Any]]:
    """The client to run on (``client``, the current one, or a new local
    cluster's) and, when this call made it, that one again (to close)."""
    from distributed import Client, get_client

    if client is not None:
        return client, None
    try:
        return get_client(), None
    except ValueError:
        own = Client(processes=True)
        return own, own


def _output_path(input: str, output_dir: str, operation: str, common: Optional[str] = None) -> str:
    name = os.path.relpath(os.path.abspath(input), common) if common is not None else os.path.basename(input)
    if operation == "normals":
        name = os.path.splitext(name)[0] + ".ply"
    return os.path.join(output_dir, name)


def _output_paths(files: List[str], out_dir: str, operation: str, keep_tree: bool, force: bool) -> List[str]:
    """Each input's output, decided before any work: two inputs that would
    write one file are refused (``ValueError`` naming both), and so is an
    existing output unless ``force`` (``FileExistsError``)."""
    common = None
    if keep_tree and files:
        common = os.path.commonpath([os.path.dirname(os.path.abspath(f)) for f in files])
    outputs = [_output_path(f, out_dir, operation, common) for f in files]
    seen: Dict[str, str] = {}
    for f, o in zip(files, outputs):
        key = os.path.normpath(o)
        if key in seen:
            raise ValueError(
                f"{seen[key]} and {f} would both be written to {o}: pass keep_tree=True to mirror "
                f"the input folders in {out_dir}, or rename one"
            )
        seen[key] = f
    if not force:
        for o in outputs:
            if os.path.lexists(o):
                raise FileExistsError(f"output {o} exists: pass force=True to replace existing outputs")
    return outputs


def map_files(
    inputs: Iterable[Union[str, "os.PathLike[str]"]],
    output_dir: Union[str, "os.PathLike[str]"],
    operation: str = "denoise",
    client: Optional[Any] = None,
    force: bool = False,
    keep_tree: bool = False,
    **options: Any,
) -> Any:
    """Runs ``operation`` (``'denoise'``, ``'smooth'``, ``'normals'`` or
    ``'noise'``, with ``options`` as keyword arguments of that function) over
    every file of ``inputs`` as Dask tasks, writing each result to
    ``output_dir`` under the input's file name (``normals``: a ``.ply``).

    ``client`` is a ``distributed.Client`` [default: the current one, or a new
    local cluster]. Returns one row per input, in order, with ``input``,
    ``output``, ``vertices``, ``seconds`` and ``error`` (``None`` when the file
    was processed): a pandas ``DataFrame`` when pandas is installed, else a
    list of dicts. A file whose task was lost with its worker is retried by
    Dask; one that cannot be processed gets an error row, and the others go
    on.

    No output is lost: two inputs with the same output name are refused
    before any work (``ValueError``; ``keep_tree=True`` mirrors the input
    folders, relative to the folder holding them all, in ``output_dir``), an
    existing output is replaced only with ``force=True``
    (``FileExistsError`` otherwise), and a row's ``error`` is ``None`` only
    when its file was written.
    """
    files = [os.fspath(p) for p in inputs]
    out_dir = os.fspath(output_dir)
    outputs = _output_paths(files, out_dir, operation, keep_tree, force)
    os.makedirs(out_dir, exist_ok=True)
    for o in outputs:
        os.makedirs(os.path.dirname(o) or ".", exist_ok=True)
    client, own_client = _client_or_own(client)
    try:
        futures = [
            client.submit(
                process_file, f, o, operation,
                pure=False, retries=2, **options,
            )
            for f, o in zip(files, outputs)
        ]
        rows: List[Dict[str, Any]] = []
        for f, o, fut in zip(files, outputs, futures):
            try:
                rows.append(fut.result())
            except Exception as e:  # noqa: BLE001 - e.g. a worker killed too often
                rows.append({"input": f, "output": o, "vertices": None,
                             "seconds": None, "error": f"{type(e).__name__}: {e}"})
    finally:
        if own_client is not None:
            own_client.close()
    try:
        import pandas as pd
    except ImportError:
        return rows
    return pd.DataFrame(rows, columns=["input", "output", "vertices", "seconds", "error"])


def _pass_task(input: str, knobs: Dict[str, Any], tiles: int, run: int, pass_: Any,
               positions: Any, k: int) -> Any:
    """One tile of one pass of :func:`denoise_tiled` (runs on a worker)."""
    import numpy as np

    from meshfilter import _core

    if positions is not None:
        # An array that crossed the network may sit unaligned in its buffer.
        positions = np.require(positions, dtype=np.float64, requirements=["A", "C"])

    return _core.denoise_pass_tile(input, dict(knobs), int(tiles), int(run), tuple(pass_), positions, int(k))


def denoise_tiled(
    input: Union[str, "os.PathLike[str]"],
    output: Union[str, "os.PathLike[str]"],
    client: Optional[Any] = None,
    tiles: Optional[int] = None,
    force: bool = False,
    **knobs: Any,
) -> str:
    """Denoises the mesh file ``input`` in tiles, one Dask task per tile and
    pass, and writes ``output`` (atomically, in the input's layout as the
    CLI keeps it): the same positions, bit for bit, as ``meshfilter denoise
    INPUT -o OUTPUT`` in one piece and with ``--tiles N`` (and as
    :func:`meshfilter.denoise` on a mesh whose order the CLI keeps; one it
    renumbers for locality forms its sums in another order there), for
    every preset.

    The client reads ``input``, renumbers it for locality as the CLI does,
    resolves the plan of ``knobs`` (the keyword arguments of
    :func:`meshfilter.denoise`) and runs it: the choices (``auto``'s, the
    cad preset's spatial scale), the rounds, the assembly and the repair of
    faces the filter turned over happen there, and every pass over the
    tiles is one task per tile. Organic and fig1 take one pass (each tile
    runs the whole schedule); guided filtering (``preset='cad'``, or
    ``auto`` when it keeps cad) one pass per round, the tiles exchanging
    their positions after each (the client sends the whole mesh's positions
    to every worker once a round). Every task reads ``input`` itself (a
    worker keeps the last file it prepared for the next task), resolves the
    same plan (the resolution is deterministic) and computes its tile, so
    ``input`` must be on storage every worker sees. ``tiles`` [default:
    twice the workers] forces the count, as ``--tiles`` does. A task lost
    with its worker is retried by Dask; nothing is written until every
    pass is done. Returns ``output``.

    Raises ``ValueError`` for a plan that does not run in tiles (the exact
    solve), ``FileExistsError`` for an existing ``output`` without
    ``force=True``.
    """
    import meshfilter
    from meshfilter import _core

    src, dst = os.fspath(input), os.fspath(output)
    if os.path.abspath(src) == os.path.abspath(dst):
        raise ValueError(f"{dst}: the output would replace the input")
    if not force and os.path.lexists(dst):
        raise FileExistsError(f"output {dst} exists: pass force=True to replace it")
    import numpy as np

    client, own_client = _client_or_own(client)

    def run_pass(run: int, pass_: Any, positions: Any, count: int) -> List[Any]:
        shared = client.scatter(positions, broadcast=True) if positions is not None else None
        futures = [
            client.submit(_pass_task, src, knobs, count_tiles, run, pass_, shared, k,
                          pure=False, retries=2)
            for k in range(count)
        ]
        parts = client.gather(futures)
        # Arrays that crossed the network may sit unaligned in their buffers.
        return [
            (int(start), *(np.require(a, dtype=t, requirements=["A", "C"])
                           for a, t in zip(arrays, (np.float64, np.uint32, np.float64))))
            for start, *arrays in parts
        ]

    try:
        count_tiles = int(tiles) if tiles is not None else max(2, 2 * len(client.scheduler_info()["workers"]))
        if count_tiles < 1:
            raise ValueError(f"tiles must be at least 1, got {count_tiles}")
        x = _core.denoise_tiled_run(src, dict(knobs), count_tiles, run_pass)
    finally:
        if own_client is not None:
            own_client.close()
    _, faces = meshfilter.read(src)
    meshfilter.write(dst, x, faces, like=src)
    return dst
