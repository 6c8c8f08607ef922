//! A denoise in tiles, one tile per call, for `meshfilter.dask.denoise_tiled`:
//! each call reads the file, renumbers it for locality as the CLI does,
//! resolves the plan of the knobs (the same plan in every process: the
//! resolution is deterministic) and runs one tile
//! ([`meshfilter::denoise::tiled::TiledRun`]); the stitch puts the parts
//! together, repairs turned faces on the whole mesh and returns the
//! positions in the file's order. Only paths, knobs and the tiles' parts
//! cross the network.

use crate::arrays::{array_n3, io_error, positions};
use crate::request::{library_error, request_of};
use crate::InPool;
use meshfilter::denoise::tiled::{TilePart, TiledRun};
use meshfilter::denoise::Plan;
use meshfilter::mesh::reorder::Reordering;
use meshfilter::{Mesh, Topology};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The file's mesh, its renumbering (when its order has no locality), the
/// mesh the tiles run on, its topology and the plan of `knobs`.
struct Prepared {
    order: Option<Reordering>,
    mesh: Mesh,
    topology: Topology,
    plan: Plan,
}

fn prepare(py: Python<'_>, path: &str, knobs: &Bound<'_, PyDict>) -> PyResult<Prepared> {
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
    Ok(Prepared {
        order,
        mesh,
        topology,
        plan,
    })
}

impl Prepared {
    fn run(&self, tiles: usize) -> PyResult<TiledRun<'_>> {
        let (only, _) = self.plan.tiled_schedule().map_err(library_error)?;
        TiledRun::new(&self.mesh, &self.topology, only, tiles).map_err(library_error)
    }
}

type Part<'py> = (
    usize,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<u32>>,
    Bound<'py, PyArray2<f64>>,
);

/// Tile `k` of `tiles` of the denoise of the file `path` with `knobs`:
/// `(start, core positions, owned faces, their normals)`.
#[pyfunction]
pub(crate) fn denoise_tile<'py>(
    py: Python<'py>,
    path: &str,
    knobs: Bound<'py, PyDict>,
    tiles: usize,
    k: usize,
) -> PyResult<Part<'py>> {
    let p = prepare(py, path, &knobs)?;
    let run = p.run(tiles)?;
    if k >= run.count() {
        return Err(PyValueError::new_err(format!(
            "tile {k} of a run of {} tiles",
            run.count()
        )));
    }
    let part = py.detach_interruptible(|| run.tile(k))?;
    Ok((
        part.start,
        array_n3(py, part.positions)?,
        part.faces.into_pyarray(py),
        array_n3(py, part.normals)?,
    ))
}

/// The positions (in the file's order) of the denoise of `path` with
/// `knobs` in `tiles` tiles, from every tile's part.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub(crate) fn denoise_stitch<'py>(
    py: Python<'py>,
    path: &str,
    knobs: Bound<'py, PyDict>,
    tiles: usize,
    parts: Vec<(
        usize,
        PyReadonlyArray2<'py, f64>,
        PyReadonlyArray1<'py, u32>,
        PyReadonlyArray2<'py, f64>,
    )>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = prepare(py, path, &knobs)?;
    let run = p.run(tiles)?;
    let parts = parts
        .iter()
        .map(|(start, x, faces, normals)| {
            Ok(TilePart {
                start: *start,
                positions: positions(x)?,
                faces: faces.as_slice()?.to_vec(),
                normals: positions(normals)?,
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let denoised = py.detach_interruptible(|| run.assemble(&parts))?;
    let x = match &p.order {
        Some(o) => o.vertices_to_input(&denoised.positions),
        None => denoised.positions,
    };
    array_n3(py, x)
}
