//! A denoise in tiles spread over a cluster, for
//! `meshfilter.dask.denoise_tiled`: the client runs the plan
//! ([`Plan::run_tiled_with`]: the choice of scale, the rounds, the
//! assembly and the repair of turned faces) and hands every pass over the
//! tiles to a Python callable, which makes one task per tile; each task
//! ([`denoise_pass_tile`]) reads the file, renumbers it for locality as the
//! CLI does, resolves the plan of the knobs (the same plan in every
//! process: the resolution is deterministic) and computes its tile of the
//! pass ([`meshfilter::denoise::tiled::tile_of_pass`]). Only paths, knobs,
//! the schedule's index in [`Plan::tiled_runs`], the pass and the tiles'
//! parts cross the network, and the whole mesh's positions for a pass of
//! one round (schedules whose tiles exchange positions after each).
//!
//! A worker keeps the last file it prepared (the mesh, its topology and
//! the plan), keyed by path, size, modification time and knobs: the tasks
//! of one run reuse it instead of reading and resolving again.

use crate::arrays::{array_n3, io_error, positions};
use crate::request::request_of;
use crate::InPool;
use meshfilter::denoise::tiled::{tile_of_pass, LocalTile, Pass, TilePart};
use meshfilter::denoise::{DenoiseOptions, Plan};
use meshfilter::glam::DVec3;
use meshfilter::mesh::reorder::Reordering;
use meshfilter::{Mesh, Topology};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Arc, Mutex};

/// The file's mesh, its renumbering (when its order has no locality), the
/// mesh the tiles run on, its topology, the plan of `knobs` and the
/// schedules its runs in tiles may hand out.
struct Prepared {
    order: Option<Reordering>,
    mesh: Mesh,
    topology: Topology,
    plan: Plan,
    runs: Vec<DenoiseOptions>,
}

/// The last file a process prepared, by [`prepared_key`].
static PREPARED: Mutex<Option<(String, Arc<Prepared>)>> = Mutex::new(None);

/// What names a preparation: the path, the file's size and modification
/// time (a file rewritten in place is prepared again) and the knobs.
fn prepared_key(path: &str, knobs: &Bound<'_, PyDict>) -> PyResult<String> {
    let meta = std::fs::metadata(path)
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{path}: {e}")))?;
    let modified = meta
        .modified()
        .ok()
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .map_or(0, |d| d.as_nanos());
    Ok(format!(
        "{path}\u{0}{}\u{0}{modified}\u{0}{}",
        meta.len(),
        knobs.repr()?
    ))
}

fn prepare(py: Python<'_>, path: &str, knobs: &Bound<'_, PyDict>) -> PyResult<Arc<Prepared>> {
    let key = prepared_key(path, knobs)?;
    if let Some((k, p)) = PREPARED.lock().expect("not poisoned").as_ref() {
        if *k == key {
            return Ok(Arc::clone(p));
        }
    }
    let request = request_of(knobs, None)?;
    let input = py
        .detach_in_pool(|| meshfilter_io::read_mesh(path.as_ref(), None))
        .map_err(io_error)?
        .mesh;
    let (mesh, order) = match py.detach_in_pool(|| Reordering::for_locality(&input)) {
        Some((m, o)) => (m, Some(o)),
        None => (input, None),
    };
    let topology = py.detach_in_pool(|| Topology::new(&mesh));
    let plan = py.detach_interruptible(|| request.resolve(&mesh, &topology))?;
    let runs = plan.tiled_runs();
    let p = Arc::new(Prepared {
        order,
        mesh,
        topology,
        plan,
        runs,
    });
    *PREPARED.lock().expect("not poisoned") = Some((key, Arc::clone(&p)));
    Ok(p)
}

/// A pass as it crosses the network: `(depth, round, radius unit, spatial
/// unit)`, `round` `None` for the whole schedule in one pass.
type PassTuple = (usize, Option<usize>, Option<f64>, Option<f64>);

fn pass_of((depth, round, radius_unit, spatial_unit): PassTuple) -> Pass {
    let mut pass = Pass::default();
    pass.depth = depth;
    pass.round = round;
    pass.radius_unit = radius_unit;
    pass.spatial_unit = spatial_unit;
    pass
}

fn tuple_of(pass: &Pass) -> PassTuple {
    (pass.depth, pass.round, pass.radius_unit, pass.spatial_unit)
}

/// A tile's part as `run_pass` returns it.
type PartIn<'py> = (
    usize,
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray1<'py, u32>,
    PyReadonlyArray2<'py, f64>,
);

type Part<'py> = (
    usize,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<u32>>,
    Bound<'py, PyArray2<f64>>,
);

/// Tile `k` of `tiles` of one pass of the schedule `run` (its index in the
/// plan's list) of the denoise of `path` with `knobs`, from the whole
/// mesh's `positions` at the pass's start (`None` for a one-pass run):
/// `(start, core positions, owned faces, their normals)`.
#[pyfunction]
#[pyo3(signature = (path, knobs, tiles, run, pass_, positions, k))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn denoise_pass_tile<'py>(
    py: Python<'py>,
    path: &str,
    knobs: Bound<'py, PyDict>,
    tiles: usize,
    run: usize,
    pass_: PassTuple,
    positions: Option<PyReadonlyArray2<'py, f64>>,
    k: usize,
) -> PyResult<Part<'py>> {
    let p = prepare(py, path, &knobs)?;
    let Some(options) = p.runs.get(run) else {
        return Err(PyValueError::new_err(format!(
            "schedule {run} of a plan of {} in tiles",
            p.runs.len()
        )));
    };
    let count = tiles.clamp(1, p.mesh.vertex_count().max(1));
    if k >= count {
        return Err(PyValueError::new_err(format!(
            "tile {k} of a run of {count} tiles"
        )));
    }
    let x = match &positions {
        Some(x) => crate::arrays::positions(x)?,
        None => Vec::new(),
    };
    let pass = pass_of(pass_);
    let part = py.detach_interruptible(|| {
        tile_of_pass(&p.mesh, &p.topology, options, tiles, &pass, &x, k)
    })?;
    Ok((
        part.start,
        array_n3(py, part.positions)?,
        part.faces.into_pyarray(py),
        array_n3(py, part.normals)?,
    ))
}

/// The positions (in the file's order) of the denoise of `path` with
/// `knobs` in `tiles` tiles, every pass over the tiles made by
/// `run_pass(run, pass, positions, tiles)`: the schedule's index, the pass
/// tuple, the whole mesh's positions at its start (`None` for a one-pass
/// run) and the number of tiles; it returns every tile's part, as
/// [`denoise_pass_tile`] gives them, in any order.
#[pyfunction]
pub(crate) fn denoise_tiled_run<'py>(
    py: Python<'py>,
    path: &str,
    knobs: Bound<'py, PyDict>,
    tiles: usize,
    run_pass: Py<PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = prepare(py, path, &knobs)?;
    let count = tiles.clamp(1, p.mesh.vertex_count().max(1));
    // The first error of a pass, raised once the run has stopped.
    let failed: Mutex<Option<PyErr>> = Mutex::new(None);
    let result = py.detach_interruptible(|| {
        let mut runner = |o: &DenoiseOptions, pass: &Pass, x: &[DVec3], _: &LocalTile| {
            let parts = Python::attach(|py| -> PyResult<Vec<TilePart>> {
                let run =
                    p.runs.iter().position(|r| r == o).ok_or_else(|| {
                        PyValueError::new_err("a schedule the plan does not list")
                    })?;
                let x = match pass.round {
                    Some(_) => Some(array_n3(py, x.to_vec())?),
                    None => None,
                };
                let out = run_pass.call1(py, (run, tuple_of(pass), x, count))?;
                let parts: Vec<PartIn<'_>> = out.extract(py)?;
                parts
                    .iter()
                    .map(|(start, x, faces, normals)| {
                        Ok(TilePart {
                            start: *start,
                            positions: positions(x)?,
                            faces: faces.as_slice()?.to_vec(),
                            normals: positions(normals)?,
                        })
                    })
                    .collect()
            });
            parts.map_err(|e| {
                failed.lock().expect("not poisoned").get_or_insert(e);
                meshfilter::Error::Cancelled("a pass over the tiles failed".to_string())
            })
        };
        p.plan
            .run_tiled_with(&p.mesh, &p.topology, tiles, &mut runner)
    });
    if let Some(e) = failed.lock().expect("not poisoned").take() {
        return Err(e);
    }
    let report = result?;
    let x = match &p.order {
        Some(o) => o.vertices_to_input(&report.denoised.positions),
        None => report.denoised.positions,
    };
    array_n3(py, x)
}
