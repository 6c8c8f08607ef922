//! `meshfilter._core`: the Python extension module, thin glue between numpy
//! arrays and the meshfilter library.
//!
//! Every function takes the mesh as three arrays, as the Python layer
//! (`meshfilter/__init__.py`) normalises them: vertices `(n, 3)` float64,
//! face offsets `(m + 1,)` and corner indices, both uint32. Positions are
//! read straight from the array's buffer when it is C-contiguous. Parameters
//! arrive already named and defaulted as on the command line; the same
//! library calls as the CLI's are made with them, so results are the same
//! bits. Work runs with the GIL released (`Python::detach`), on a worker of
//! rayon's pool (`InPool`). Library errors
//! become `ValueError` (parameters, arrays, meshes), `MeshFormatError` (a
//! `ValueError` for unreadable files) or `OSError`.

use meshfilter::constraints::{BoundaryMode, Constraints, FaceConstraints};
use meshfilter::creases::{creases_by_angle, creases_from_pairs};
use meshfilter::denoise::{
    denoise as run_denoise, denoise_auto, BoundaryPresmoothing, DenoiseOptions, ModeDefaults,
};
use meshfilter::filter::{Filter, ProductKind, Window, TAUBIN_LAMBDA, TAUBIN_MU};
use meshfilter::glam::DVec3;
use meshfilter::integrate::{integrate_normals, Integration, SolveMethod, SolveOptions};
use meshfilter::laplacian::sphere::{
    FaceNeighbours, NormalWeights, DEFAULT_GUIDED_SIGMA_S, DEFAULT_SIGMA_R, DEFAULT_SIGMA_S,
};
use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian, SphereLaplacian};
use meshfilter::smooth::{apply_filter, filtered, LoopOptions};
use meshfilter::{Mesh, Topology};
use numpy::{
    IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

/// Library work from Python: the GIL released, and the work run on a
/// worker of rayon's pool, where the library's parallel loops fork
/// locally. Called from the interpreter's thread instead, each of them
/// would be a job sent to the pool and a sleep until it ends (hundreds
/// per denoise of a small mesh).
trait InPool {
    fn detach_in_pool<T: Send>(self, work: impl FnOnce() -> T + Send) -> T;

    /// [`detach_in_pool`](InPool::detach_in_pool) for a long filter: the
    /// calling thread wakes every 50 ms to let Python handle its signals,
    /// and on Ctrl-C (or any signal handler that raises) cancels the work
    /// at its next step ([`meshfilter::cancel`]) and raises that
    /// exception (`KeyboardInterrupt`) once it has stopped. Library errors
    /// become `ValueError`.
    fn detach_interruptible<T: Send>(
        self,
        work: impl FnOnce() -> meshfilter::Result<T> + Send,
    ) -> PyResult<T>;
}

impl InPool for Python<'_> {
    fn detach_in_pool<T: Send>(self, work: impl FnOnce() -> T + Send) -> T {
        self.detach(|| rayon::scope(|_| work()))
    }

    fn detach_interruptible<T: Send>(
        self,
        work: impl FnOnce() -> meshfilter::Result<T> + Send,
    ) -> PyResult<T> {
        use std::sync::mpsc::{channel, RecvTimeoutError};
        let token = meshfilter::cancel::CancelToken::new();
        let (send, receive) = channel();
        std::thread::scope(|s| {
            let worker_token = token.clone();
            s.spawn(move || {
                let result = rayon::scope(|_| meshfilter::cancel::with_token(&worker_token, work));
                let _ = send.send(result);
            });
            let mut interrupted = None;
            // The receiver is moved into each wait and back (it is Send,
            // not Sync).
            let mut receive = receive;
            loop {
                let (waited, back) = self.detach(move || {
                    let waited = receive.recv_timeout(std::time::Duration::from_millis(50));
                    (waited, receive)
                });
                receive = back;
                match waited {
                    Ok(result) => {
                        return match interrupted {
                            Some(e) => Err(e),
                            None => result.map_err(value_error),
                        };
                    }
                    Err(RecvTimeoutError::Disconnected) => {
                        return Err(interrupted.unwrap_or_else(|| {
                            PyRuntimeError::new_err("the computation ended without a result")
                        }));
                    }
                    Err(RecvTimeoutError::Timeout) if interrupted.is_none() => {
                        if let Err(e) = self.check_signals() {
                            token.cancel();
                            interrupted = Some(e);
                        }
                    }
                    Err(RecvTimeoutError::Timeout) => {}
                }
            }
        })
    }
}

pyo3::create_exception!(
    _core,
    MeshFormatError,
    PyValueError,
    "A mesh file that cannot be read: the message names the file and the line or byte."
);

/// A library error as the Python exception a caller expects.
fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn io_error(e: meshfilter_io::Error) -> PyErr {
    match e.kind {
        meshfilter_io::ErrorKind::Io(_) => PyOSError::new_err(e.to_string()),
        meshfilter_io::ErrorKind::Format(_) => MeshFormatError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Positions from an `(n, 3)` float64 array, read in place when contiguous.
fn positions(v: &PyReadonlyArray2<f64>) -> PyResult<Vec<DVec3>> {
    let shape = v.shape();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "vertices must be an (n, 3) array, got shape {shape:?}"
        )));
    }
    Ok(match v.as_slice() {
        // In parallel: on a large mesh, fresh memory costs as much as the
        // copy itself (page faults), and both cores can take them.
        Ok(flat) => flat
            .par_chunks_exact(3)
            .with_min_len(1 << 14)
            .map(|c| DVec3::new(c[0], c[1], c[2]))
            .collect(),
        Err(_) => v
            .as_array()
            .rows()
            .into_iter()
            .map(|r| DVec3::new(r[0], r[1], r[2]))
            .collect(),
    })
}

fn u32s(a: &PyReadonlyArray1<u32>) -> Vec<u32> {
    match a.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => a.as_array().iter().copied().collect(),
    }
}

/// Face offsets: an array, or `k` for faces of `k` corners each (built here,
/// in parallel, instead of as a second array in Python).
fn face_offsets(offsets: &Bound<'_, PyAny>, corners: usize) -> PyResult<Vec<u32>> {
    if let Ok(k) = offsets.extract::<usize>() {
        if k == 0 || !corners.is_multiple_of(k) {
            return Err(PyValueError::new_err(format!(
                "{corners} corners do not make faces of {k}"
            )));
        }
        return Ok((0..corners / k + 1)
            .into_par_iter()
            .with_min_len(1 << 15)
            .map(|f| (f * k) as u32)
            .collect());
    }
    let a: PyReadonlyArray1<u32> = offsets.extract()?;
    Ok(u32s(&a))
}

/// Corner indices as u32, checked in the same pass: a negative index or one
/// beyond u32 is an error naming its position (`Mesh::new` then checks them
/// against the vertex count, naming the face). Chunks convert in parallel
/// into one zeroed buffer (rayon's collect of `Result`s gathers lists of
/// vectors, three times slower here).
fn corner_indices(a: &PyReadonlyArray1<i64>) -> PyResult<Vec<u32>> {
    const CHUNK: usize = 1 << 16;
    let owned;
    let s: &[i64] = match a.as_slice() {
        Ok(s) => s,
        Err(_) => {
            owned = a.as_array().iter().copied().collect::<Vec<i64>>();
            &owned
        }
    };
    let mut out = vec![0u32; s.len()];
    let bad = out
        .par_chunks_mut(CHUNK)
        .zip(s.par_chunks(CHUNK))
        .enumerate()
        .filter_map(|(c, (dst, src))| {
            for (k, (d, &i)) in dst.iter_mut().zip(src).enumerate() {
                match u32::try_from(i) {
                    Ok(v) => *d = v,
                    Err(_) => return Some(c * CHUNK + k),
                }
            }
            None
        })
        .min();
    match bad {
        None => Ok(out),
        Some(k) => Err(PyValueError::new_err(format!(
            "face indices: entry {k} is {}, indices must be between 0 and {}",
            s[k],
            u32::MAX - 1
        ))),
    }
}

/// The mesh of the three arrays (validated: indices, finite coordinates).
fn mesh(
    v: &PyReadonlyArray2<f64>,
    offsets: &Bound<'_, PyAny>,
    indices: &PyReadonlyArray1<i64>,
) -> PyResult<Mesh> {
    let indices = corner_indices(indices)?;
    let offsets = face_offsets(offsets, indices.len())?;
    Mesh::new(positions(v)?, offsets, indices).map_err(value_error)
}

/// An `(n, 3)` array that takes over `x`'s buffer (no copy).
fn array_n3<'py>(py: Python<'py>, x: Vec<DVec3>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = x.len();
    let flat = flatten(x);
    flat.into_pyarray(py).reshape([n, 3])
}

/// `x` as its `3 n` coordinates, in place.
fn flatten(x: Vec<DVec3>) -> Vec<f64> {
    // DVec3 is `#[repr(C)] { x, y, z: f64 }`: 24 bytes, 8-aligned, no padding.
    const _: () = assert!(std::mem::size_of::<DVec3>() == 3 * std::mem::size_of::<f64>());
    const _: () = assert!(std::mem::align_of::<DVec3>() == std::mem::align_of::<f64>());
    let mut x = std::mem::ManuallyDrop::new(x);
    let (ptr, len, cap) = (x.as_mut_ptr(), x.len(), x.capacity());
    // SAFETY: same allocation, element layout of three f64s, lengths and
    // capacity scaled by 3; the original Vec is never dropped.
    unsafe { Vec::from_raw_parts(ptr.cast::<f64>(), 3 * len, 3 * cap) }
}

/// Copies `x` into a caller's `(n, 3)` float64 `out` array.
fn write_out(out: &Bound<'_, PyArray2<f64>>, x: &[DVec3]) -> PyResult<()> {
    let mut rw = out.readwrite();
    let mut a = rw.as_array_mut();
    if a.shape() != [x.len(), 3] {
        return Err(PyValueError::new_err(format!(
            "out must have shape ({}, 3), got {:?}",
            x.len(),
            a.shape()
        )));
    }
    for (mut row, p) in a.rows_mut().into_iter().zip(x) {
        row[0] = p.x;
        row[1] = p.y;
        row[2] = p.z;
    }
    Ok(())
}

fn result<'py>(
    py: Python<'py>,
    x: Vec<DVec3>,
    out: Option<Bound<'py, PyArray2<f64>>>,
) -> PyResult<Bound<'py, PyAny>> {
    match out {
        Some(o) => {
            write_out(&o, &x)?;
            Ok(o.into_any())
        }
        None => Ok(array_n3(py, x)?.into_any()),
    }
}

fn mask(m: Option<PyReadonlyArray1<bool>>, len: usize, what: &str) -> PyResult<Vec<bool>> {
    match m {
        None => Ok(Vec::new()),
        Some(a) => {
            let v: Vec<bool> = a.as_array().iter().copied().collect();
            if v.len() != len {
                return Err(PyValueError::new_err(format!(
                    "{what} has {} entries, expected {len}",
                    v.len()
                )));
            }
            Ok(v)
        }
    }
}

/// The crease-edge mask from a dihedral angle and/or explicit vertex pairs
/// (their union), as `--crease-angle` and `--creases` give it.
fn creases(
    mesh: &Mesh,
    topology: &Topology,
    crease_angle: Option<f64>,
    pairs: Option<PyReadonlyArray2<u64>>,
) -> PyResult<Vec<bool>> {
    if crease_angle.is_none() && pairs.is_none() {
        return Ok(Vec::new());
    }
    let mut c = vec![false; topology.edges().len()];
    if let Some(angle) = crease_angle {
        let by = creases_by_angle(mesh, topology, angle).map_err(value_error)?;
        c.iter_mut().zip(by).for_each(|(c, b)| *c |= b);
    }
    if let Some(p) = pairs {
        let a = p.as_array();
        if a.ncols() != 2 {
            return Err(PyValueError::new_err(
                "creases must be a (k, 2) array of vertex pairs",
            ));
        }
        let pairs: Vec<(usize, usize)> = a
            .rows()
            .into_iter()
            .map(|r| (r[0] as usize, r[1] as usize))
            .collect();
        let given = creases_from_pairs(topology, &pairs).map_err(value_error)?;
        c.iter_mut().zip(given).for_each(|(c, b)| *c |= b);
    }
    Ok(c)
}

/// A product-form schedule (`laplacian`, `taubin` or `list`), as the CLI's
/// `--normal-*` and `--vertex-*` flags build it (μ from a pass band of 0.1
/// when not given).
fn product_filter(
    kind: &str,
    lambda: f64,
    mu: Option<f64>,
    steps: usize,
    lambdas: Option<Vec<f64>>,
    prefix: &str,
) -> PyResult<Filter> {
    if lambdas.is_some() && kind != "list" {
        return Err(PyValueError::new_err(format!(
            "{prefix}lambdas applies to {prefix}filter='list' only"
        )));
    }
    if mu.is_some() && kind != "taubin" {
        return Err(PyValueError::new_err(format!(
            "{prefix}mu applies to {prefix}filter='taubin' only"
        )));
    }
    let kind = match kind {
        "laplacian" => ProductKind::Laplacian,
        "taubin" => ProductKind::Taubin,
        "list" if lambdas.is_none() => {
            return Err(PyValueError::new_err(format!(
                "{prefix}filter='list' needs {prefix}lambdas"
            )))
        }
        "list" => ProductKind::List,
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown {prefix}filter {other:?} (expected 'laplacian', 'taubin' or 'list')"
            )))
        }
    };
    Filter::product(kind, lambda, mu, steps, lambdas).map_err(value_error)
}

/// The vertex filter of `smooth`, as `--filter` and its flags build it.
#[allow(clippy::too_many_arguments)]
fn smooth_filter(
    filter: &str,
    lambda: Option<f64>,
    mu: Option<f64>,
    pass_band: Option<f64>,
    window: &str,
    steps: Option<usize>,
    lambdas: Option<Vec<f64>>,
) -> PyResult<Filter> {
    let reject = |name: &str, present: bool| -> PyResult<()> {
        if present {
            Err(PyValueError::new_err(format!(
                "{name} does not apply to filter={filter:?}"
            )))
        } else {
            Ok(())
        }
    };
    let lambda = lambda.unwrap_or(TAUBIN_LAMBDA);
    match filter {
        "laplacian" => {
            reject("mu", mu.is_some())?;
            reject("pass_band", pass_band.is_some())?;
            reject("lambdas", lambdas.is_some())?;
            Filter::laplacian(lambda, steps.unwrap_or(10)).map_err(value_error)
        }
        "taubin" => {
            reject("lambdas", lambdas.is_some())?;
            let steps = steps.unwrap_or(10);
            match (mu, pass_band) {
                (Some(_), Some(_)) => Err(PyValueError::new_err(
                    "give either mu or pass_band, not both",
                )),
                (None, Some(kpb)) => {
                    Filter::taubin_pass_band(lambda, kpb, steps).map_err(value_error)
                }
                (mu, None) => {
                    Filter::taubin(lambda, mu.unwrap_or(TAUBIN_MU), steps).map_err(value_error)
                }
            }
        }
        "sinc" => {
            reject("mu", mu.is_some())?;
            reject("lambdas", lambdas.is_some())?;
            let window = match window {
                "hamming" => Window::Hamming,
                "hanning" => Window::Hanning,
                "blackman" => Window::Blackman,
                "nuttall" => Window::Nuttall,
                w => {
                    return Err(PyValueError::new_err(format!(
                        "unknown window {w:?} (expected hamming, hanning, blackman or nuttall)"
                    )))
                }
            };
            Filter::windowed_sinc(pass_band.unwrap_or(0.1), steps.unwrap_or(20), window)
                .map_err(value_error)
        }
        "list" => {
            reject("mu", mu.is_some())?;
            reject("pass_band", pass_band.is_some())?;
            reject("steps", steps.is_some())?;
            Filter::list(
                lambdas.ok_or_else(|| PyValueError::new_err("filter='list' needs lambdas"))?,
            )
            .map_err(value_error)
        }
        other => Err(PyValueError::new_err(format!(
            "unknown filter {other:?} (expected 'laplacian', 'taubin', 'sinc' or 'list')"
        ))),
    }
}

fn edge_cost(weights: &str) -> PyResult<EdgeCost> {
    match weights {
        "uniform" => Ok(EdgeCost::Uniform),
        "fujiwara" => Ok(EdgeCost::Fujiwara),
        "cotan" => Ok(EdgeCost::Cotangent),
        w => Err(PyValueError::new_err(format!(
            "unknown weights {w:?} (expected 'uniform', 'fujiwara' or 'cotan')"
        ))),
    }
}

/// Weights and neighbourhoods of normal filtering (the CLI's rules).
fn normal_weights(
    weights: &str,
    sigma_c: Option<f64>,
    sigma_s: Option<f64>,
    sigma_r: Option<f64>,
    neighbours: Option<&str>,
    radius: f64,
) -> PyResult<(NormalWeights, FaceNeighbours)> {
    let w = match weights {
        "uniform" => NormalWeights::Uniform,
        "area" => NormalWeights::Area,
        "bilateral" => NormalWeights::Bilateral {
            sigma_c,
            sigma_s: sigma_s.unwrap_or(DEFAULT_SIGMA_S),
        },
        "guided" => NormalWeights::Guided {
            sigma_s: sigma_s.unwrap_or(DEFAULT_GUIDED_SIGMA_S),
            sigma_r: sigma_r.unwrap_or(DEFAULT_SIGMA_R),
        },
        w => {
            return Err(PyValueError::new_err(format!(
                "unknown normal_weights {w:?} (expected 'uniform', 'area', 'bilateral' or 'guided')"
            )))
        }
    };
    if weights != "bilateral" && sigma_c.is_some() {
        return Err(PyValueError::new_err(
            "sigma_c applies to normal_weights='bilateral' only",
        ));
    }
    if !matches!(weights, "bilateral" | "guided") && sigma_s.is_some() {
        return Err(PyValueError::new_err(
            "sigma_s applies to normal_weights='bilateral' and 'guided' only",
        ));
    }
    if weights != "guided" && sigma_r.is_some() {
        return Err(PyValueError::new_err(
            "sigma_r applies to normal_weights='guided' only",
        ));
    }
    let default = if weights == "guided" {
        "radius"
    } else {
        "edge"
    };
    let n = match neighbours.unwrap_or(default) {
        "edge" => FaceNeighbours::Edge,
        "vertex" => FaceNeighbours::Vertex,
        "radius" => FaceNeighbours::Radius(radius),
        n => {
            return Err(PyValueError::new_err(format!(
                "unknown neighbours {n:?} (expected 'edge', 'vertex' or 'radius')"
            )))
        }
    };
    Ok((w, n))
}

/// Fixed faces: a mask, and/or every boundary face.
fn face_constraints(
    topology: &Topology,
    fixed_faces: Vec<bool>,
    boundary_faces: bool,
    creases: Vec<bool>,
) -> FaceConstraints {
    let ids: Vec<usize> = (0..fixed_faces.len()).filter(|&f| fixed_faces[f]).collect();
    let mut c = FaceConstraints::none().with_creases(creases);
    if !fixed_faces.is_empty() {
        c = c
            .with_fixed(topology.face_count(), &ids)
            .expect("indices from a mask of the right length");
    }
    if boundary_faces {
        c = c.with_boundary_fixed(topology);
    }
    c
}

fn integration(
    kind: &str,
    fidelity: Option<f64>,
    solver: &str,
    rigidity: Option<f64>,
) -> PyResult<Integration> {
    let method = match solver {
        "auto" => SolveMethod::Auto,
        "cholesky" => SolveMethod::Cholesky,
        "cg" => SolveMethod::ConjugateGradient,
        s => {
            return Err(PyValueError::new_err(format!(
                "unknown solver {s:?} (expected 'auto', 'cholesky' or 'cg')"
            )))
        }
    };
    match kind {
        "steps" if fidelity.is_some() || rigidity.is_some() || solver != "auto" => Err(
            PyValueError::new_err("fidelity, solver and rigidity apply to integrate='solve' only"),
        ),
        "steps" => Ok(Integration::Steps),
        "solve" => Ok(Integration::Solve(SolveOptions::with_choices(
            fidelity, rigidity, method,
        ))),
        k => Err(PyValueError::new_err(format!(
            "unknown integrate {k:?} (expected 'steps' or 'solve')"
        ))),
    }
}

/// Fixed and pinned vertices of `denoise` / `integrate`
/// ([`meshfilter::denoise::fixed_and_pinned`]) from `boundary` and a mask.
fn fixed_and_pinned(
    topology: &Topology,
    boundary: &str,
    fixed: Vec<bool>,
) -> PyResult<(Vec<bool>, Vec<bool>)> {
    let boundary_fixed = match boundary {
        "fixed" => true,
        "free" => false,
        b => {
            return Err(PyValueError::new_err(format!(
                "unknown boundary {b:?} (expected 'fixed' or 'free')"
            )))
        }
    };
    let ids: Vec<usize> = (0..fixed.len()).filter(|&v| fixed[v]).collect();
    meshfilter::denoise::fixed_and_pinned(topology, boundary_fixed, &ids).map_err(value_error)
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, *, filter, lam, mu, pass_band, window, steps, lambdas, weights, nonlinear, refresh_every, boundary, fixed, crease_angle, creases, out))]
#[allow(clippy::too_many_arguments)]
fn smooth<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    filter: &str,
    lam: Option<f64>,
    mu: Option<f64>,
    pass_band: Option<f64>,
    window: &str,
    steps: Option<usize>,
    lambdas: Option<Vec<f64>>,
    weights: &str,
    nonlinear: bool,
    refresh_every: usize,
    boundary: &str,
    fixed: Option<PyReadonlyArray1<bool>>,
    crease_angle: Option<f64>,
    creases: Option<PyReadonlyArray2<u64>>,
    out: Option<Bound<'py, PyArray2<f64>>>,
) -> PyResult<Bound<'py, PyAny>> {
    let f = smooth_filter(filter, lam, mu, pass_band, window, steps, lambdas)?;
    if nonlinear && filter == "sinc" {
        return Err(PyValueError::new_err(
            "filter='sinc' needs a linear operator: drop nonlinear",
        ));
    }
    if refresh_every == 0 {
        return Err(PyValueError::new_err("refresh_every must be at least 1"));
    }
    let cost = edge_cost(weights)?;
    let mode = match boundary {
        "free" => BoundaryMode::Free,
        "fixed" => BoundaryMode::Fixed,
        "project" => BoundaryMode::Project,
        "curve" => BoundaryMode::Curve,
        b => {
            return Err(PyValueError::new_err(format!(
                "unknown boundary {b:?} (expected 'free', 'fixed', 'project' or 'curve')"
            )))
        }
    };
    let m = mesh(&v, &offsets, &indices)?;
    let fixed = mask(fixed, m.vertex_count(), "fixed")?;
    let topology = py.detach_in_pool(|| Topology::new(&m));
    let creases = self::creases(&m, &topology, crease_angle, creases)?;
    let x = py.detach_interruptible(|| {
        let mut c = Constraints::none().with_boundary(mode);
        let ids: Vec<usize> = (0..fixed.len()).filter(|&i| fixed[i]).collect();
        if !ids.is_empty() {
            c = c.with_fixed(m.vertex_count(), &ids)?;
        }
        let c = c.with_creases(creases);
        let mut op = IsotropicLaplacian::new(&m, &topology, cost, &c)?.with_nonlinear(nonlinear);
        let options = LoopOptions::default().with_refresh_every(refresh_every);
        filtered(&mut op, m.positions(), &f, options, &mut |_| {})
    })?;
    result(py, x, out)
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, *, normal_filter, normal_steps, normal_lambda, normal_mu, normal_lambdas, normal_weights, sigma_c, sigma_s, sigma_r, neighbours, radius, fixed_faces, fix_boundary_faces, crease_angle, creases))]
#[allow(clippy::too_many_arguments)]
fn normals<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    normal_filter: &str,
    normal_steps: Option<usize>,
    normal_lambda: Option<f64>,
    normal_mu: Option<f64>,
    normal_lambdas: Option<Vec<f64>>,
    normal_weights: &str,
    sigma_c: Option<f64>,
    sigma_s: Option<f64>,
    sigma_r: Option<f64>,
    neighbours: Option<&str>,
    radius: f64,
    fixed_faces: Option<PyReadonlyArray1<bool>>,
    fix_boundary_faces: bool,
    crease_angle: Option<f64>,
    creases: Option<PyReadonlyArray2<u64>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mode = ModeDefaults::for_mode(normal_weights == "guided");
    let f = product_filter(
        normal_filter,
        normal_lambda.unwrap_or(mode.normal_lambda),
        normal_mu,
        normal_steps.unwrap_or(mode.normal_steps.unwrap_or(4)),
        normal_lambdas,
        "normal_",
    )?;
    let (w, nb) = self::normal_weights(
        normal_weights,
        sigma_c,
        sigma_s,
        sigma_r,
        neighbours,
        radius,
    )?;
    let m = mesh(&v, &offsets, &indices)?;
    let fixed_faces = mask(fixed_faces, m.face_count(), "fixed_faces")?;
    let topology = py.detach_in_pool(|| Topology::new(&m));
    let creases = self::creases(&m, &topology, crease_angle, creases)?;
    let c = face_constraints(&topology, fixed_faces, fix_boundary_faces, creases);
    let n = py.detach_interruptible(|| {
        let mut op = SphereLaplacian::new(&m, &topology, w, nb, &c)?;
        let mut n = meshfilter::geometry::face_normals(&m);
        apply_filter(&mut op, &mut n, &f, LoopOptions::default(), &mut |_| {})?;
        Ok::<_, meshfilter::Error>(n)
    })?;
    Ok(array_n3(py, n)?.into_any())
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, *, preset, normal_filter, normal_steps, normal_lambda, normal_mu, normal_lambdas, normal_weights, sigma_c, sigma_s, sigma_r, neighbours, radius, fixed_faces, fix_boundary_faces, vertex_filter, vertex_steps, vertex_lambda, vertex_mu, vertex_lambdas, vertex_update, rounds, fixed, boundary, presmooth_boundary, presmooth_filter, crease_angle, creases, integrate, fidelity, solver, rigidity, allow_flips, out))]
#[allow(clippy::too_many_arguments)]
fn denoise<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    preset: Option<&str>,
    normal_filter: &str,
    normal_steps: Option<usize>,
    normal_lambda: Option<f64>,
    normal_mu: Option<f64>,
    normal_lambdas: Option<Vec<f64>>,
    normal_weights: Option<&str>,
    sigma_c: Option<f64>,
    sigma_s: Option<f64>,
    sigma_r: Option<f64>,
    neighbours: Option<&str>,
    radius: f64,
    fixed_faces: Option<PyReadonlyArray1<bool>>,
    fix_boundary_faces: bool,
    vertex_filter: &str,
    vertex_steps: usize,
    vertex_lambda: Option<f64>,
    vertex_mu: Option<f64>,
    vertex_lambdas: Option<Vec<f64>>,
    vertex_update: Option<&str>,
    rounds: Option<usize>,
    fixed: Option<PyReadonlyArray1<bool>>,
    boundary: &str,
    presmooth_boundary: usize,
    presmooth_filter: Option<&str>,
    crease_angle: Option<f64>,
    creases: Option<PyReadonlyArray2<u64>>,
    integrate: &str,
    fidelity: Option<f64>,
    solver: &str,
    rigidity: Option<f64>,
    allow_flips: bool,
    out: Option<Bound<'py, PyArray2<f64>>>,
) -> PyResult<Bound<'py, PyAny>> {
    // The defaults are Fig. 1's except for 10 normal steps, as on the CLI;
    // 'cad' is guided filtering with the reference code's schedule; 'auto'
    // runs 'organic' and 'cad' and keeps one (denoise_auto), and is the
    // preset when none is given and every filter option keeps its default
    // (as on the CLI).
    let untouched = normal_filter == "laplacian"
        && normal_steps.is_none()
        && normal_lambda.is_none()
        && normal_mu.is_none()
        && normal_lambdas.is_none()
        && normal_weights.is_none()
        && sigma_c.is_none()
        && sigma_s.is_none()
        && sigma_r.is_none()
        && neighbours.is_none()
        && radius == meshfilter::laplacian::sphere::DEFAULT_GUIDED_RADIUS
        && vertex_filter == "laplacian"
        && vertex_steps == 10
        && vertex_lambda.is_none()
        && vertex_mu.is_none()
        && vertex_lambdas.is_none()
        && vertex_update.is_none()
        && rounds.is_none()
        && integrate == "steps"
        && fidelity.is_none()
        && solver == "auto"
        && rigidity.is_none();
    let preset = preset.or(untouched.then_some("auto"));
    let presets: &[&str] = match preset {
        None | Some("organic") => &["organic"],
        Some("fig1") => &["fig1"],
        Some("cad") => &["cad"],
        Some("auto") => &["organic", "cad"],
        Some(p) => {
            return Err(PyValueError::new_err(format!(
                "unknown preset {p:?} (expected 'fig1', 'cad', 'organic' or 'auto')"
            )))
        }
    };
    // The mode-dependent options of one preset.
    let schedule = |preset: &str| -> PyResult<(
        Filter,
        Filter,
        Integration,
        usize,
        NormalWeights,
        FaceNeighbours,
        bool,
    )> {
        let default_steps = if preset == "fig1" { 4 } else { 10 };
        // The cad preset chooses guided filtering's spatial scale unless
        // an option of it is given (as on the CLI).
        let choose_scale = preset == "cad"
            && sigma_s.is_none()
            && sigma_r.is_none()
            && neighbours.is_none()
            && radius == meshfilter::laplacian::sphere::DEFAULT_GUIDED_RADIUS;
        let normal_weights =
            normal_weights.unwrap_or(if preset == "cad" { "guided" } else { "uniform" });
        let mode = ModeDefaults::for_mode(normal_weights == "guided");
        let sun = match vertex_update {
            None => mode.sun_update,
            Some("sun") => true,
            Some("anisotropic") => false,
            Some(u) => {
                return Err(PyValueError::new_err(format!(
                    "unknown vertex_update {u:?} (expected 'anisotropic' or 'sun')"
                )))
            }
        };
        let integration = match self::integration(integrate, fidelity, solver, rigidity)? {
            Integration::Steps if sun => Integration::SunSteps,
            Integration::Solve(_) if vertex_update == Some("sun") => {
                return Err(PyValueError::new_err(
                    "vertex_update='sun' applies to integrate='steps' only",
                ))
            }
            other => other,
        };
        let rounds = rounds.unwrap_or(mode.rounds);
        if rounds == 0 {
            return Err(PyValueError::new_err("rounds must be at least 1"));
        }
        let nf = product_filter(
            normal_filter,
            normal_lambda.unwrap_or(mode.normal_lambda),
            normal_mu,
            normal_steps.unwrap_or(mode.normal_steps.unwrap_or(default_steps)),
            normal_lambdas.clone(),
            "normal_",
        )?;
        let vf = product_filter(
            vertex_filter,
            // λ = 1 is Sun et al.'s own update.
            vertex_lambda.unwrap_or(if sun { 1.0 } else { 0.5 }),
            vertex_mu,
            vertex_steps,
            vertex_lambdas.clone(),
            "vertex_",
        )?;
        let (w, nb) = self::normal_weights(
            normal_weights,
            sigma_c,
            sigma_s,
            sigma_r,
            neighbours,
            radius,
        )?;
        Ok((nf, vf, integration, rounds, w, nb, choose_scale))
    };
    let schedules = presets
        .iter()
        .map(|p| schedule(p))
        .collect::<PyResult<Vec<_>>>()?;
    if presmooth_filter.is_some() && presmooth_boundary == 0 {
        return Err(PyValueError::new_err(
            "presmooth_filter needs presmooth_boundary (a number of steps > 0)",
        ));
    }
    let pre = match (presmooth_boundary, presmooth_filter) {
        (0, _) => None,
        (s, Some("taubin")) => {
            Some(Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, s).map_err(value_error)?)
        }
        (s, None | Some("laplacian")) => Some(Filter::laplacian(0.5, s).map_err(value_error)?),
        (_, Some(p)) => {
            return Err(PyValueError::new_err(format!(
                "unknown presmooth_filter {p:?} (expected 'laplacian' or 'taubin')"
            )))
        }
    };
    let m = mesh(&v, &offsets, &indices)?;
    let fixed_faces = mask(fixed_faces, m.face_count(), "fixed_faces")?;
    let fixed = mask(fixed, m.vertex_count(), "fixed")?;
    let topology = py.detach_in_pool(|| Topology::new(&m));
    let creases = self::creases(&m, &topology, crease_angle, creases)?;
    let boundary_fixed = boundary == "fixed";
    let faces = face_constraints(
        &topology,
        fixed_faces,
        fix_boundary_faces || boundary_fixed,
        creases,
    );
    let (fixed, pinned) = fixed_and_pinned(&topology, boundary, fixed)?;
    let runs: Vec<DenoiseOptions> = schedules
        .into_iter()
        .map(|(nf, vf, integration, rounds, w, nb, choose_scale)| {
            let mut o = DenoiseOptions::new(nf, vf);
            o.choose_scale = choose_scale;
            o.normal_weights = w;
            o.neighbours = nb;
            o.face_constraints = faces.clone();
            o.fixed_vertices = fixed.clone();
            o.integration = integration;
            o.rounds = rounds;
            o.keep_orientation = !allow_flips;
            o.boundary_presmoothing = pre
                .clone()
                .map(|f| BoundaryPresmoothing::new(f).with_pinned(pinned.clone()));
            o
        })
        .collect();
    let x = py
        .detach_interruptible(|| match runs.as_slice() {
            [smooth, sharp] => {
                denoise_auto(&m, &topology, smooth, sharp, &mut |_, _| {}).map(|(d, _)| d)
            }
            [only, ..] => run_denoise(&m, &topology, only, &mut |_, _| {}),
            [] => unreachable!("one or two presets"),
        })?
        .positions;
    result(py, x, out)
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, normals, *, at, integrate, fidelity, solver, rigidity, steps, lam, fixed, boundary, out))]
#[allow(clippy::too_many_arguments)]
fn integrate<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    normals: PyReadonlyArray2<f64>,
    at: &str,
    integrate: &str,
    fidelity: Option<f64>,
    solver: &str,
    rigidity: Option<f64>,
    steps: Option<usize>,
    lam: Option<f64>,
    fixed: Option<PyReadonlyArray1<bool>>,
    boundary: &str,
    out: Option<Bound<'py, PyArray2<f64>>>,
) -> PyResult<Bound<'py, PyAny>> {
    let integration = self::integration(integrate, fidelity, solver, rigidity)?;
    if (steps.is_some() || lam.is_some()) && integrate != "steps" {
        return Err(PyValueError::new_err(
            "steps and lam apply to integrate='steps' only",
        ));
    }
    let f = Filter::laplacian(lam.unwrap_or(0.5), steps.unwrap_or(10)).map_err(value_error)?;
    let m = mesh(&v, &offsets, &indices)?;
    let (count, element) = match at {
        "faces" => (m.face_count(), "face"),
        "vertices" => (m.vertex_count(), "vertex"),
        a => {
            return Err(PyValueError::new_err(format!(
                "unknown at {a:?} (expected 'faces' or 'vertices')"
            )))
        }
    };
    let n = positions(&normals)
        .map_err(|_| PyValueError::new_err(format!("normals must be an ({count}, 3) array")))?;
    if let Some(k) = n.iter().position(|q| !q.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{element} {k}: the normal {} is not finite",
            n[k]
        )));
    }
    let fixed = mask(fixed, m.vertex_count(), "fixed")?;
    let topology = py.detach_in_pool(|| Topology::new(&m));
    let (fixed, _) = fixed_and_pinned(&topology, boundary, fixed)?;
    let x = py.detach_interruptible(|| {
        if at == "vertices" {
            meshfilter::dual::integrate_vertex_normals(
                &m,
                &topology,
                &n,
                &fixed,
                &f,
                integration,
                &mut |_| {},
            )
            .map(|o| o.resampled.positions)
        } else {
            integrate_normals(&m, &topology, &n, &fixed, &f, integration, &mut |_| {})
                .map(|o| o.positions)
        }
    })?;
    result(py, x, out)
}

/// Positions, face offsets and face indices of a mesh built in Rust.
type MeshArrays<'py> = (Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>);

#[pyfunction]
#[pyo3(signature = (v, offsets, indices))]
fn dual<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
) -> PyResult<(MeshArrays<'py>, Bound<'py, PyAny>)> {
    let m = mesh(&v, &offsets, &indices)?;
    let d = py
        .detach_in_pool(|| meshfilter::dual::dual_mesh(&m, &Topology::new(&m)))
        .map_err(value_error)?;
    let offsets = d.mesh.face_offsets().to_vec().into_pyarray(py).into_any();
    let indices = d.mesh.face_indices().to_vec().into_pyarray(py).into_any();
    let primal = d.primal_vertex.into_pyarray(py).into_any();
    Ok((
        (
            array_n3(py, d.mesh.positions().to_vec())?.into_any(),
            offsets,
            indices,
        ),
        primal,
    ))
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, *, levels))]
fn subdivide<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    levels: usize,
) -> PyResult<MeshArrays<'py>> {
    if levels > 8 {
        return Err(PyValueError::new_err(format!(
            "levels {levels} is more than 8 (each level multiplies the faces by 4)"
        )));
    }
    let m = mesh(&v, &offsets, &indices)?;
    let s = py
        .detach_in_pool(|| meshfilter::subdivide::subdivide(&m, levels))
        .map_err(value_error)?;
    let offsets = s.mesh.face_offsets().to_vec().into_pyarray(py).into_any();
    let indices = s.mesh.face_indices().to_vec().into_pyarray(py).into_any();
    Ok((
        array_n3(py, s.mesh.positions().to_vec())?.into_any(),
        offsets,
        indices,
    ))
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, *, sigma, direction, impulsive, seed))]
#[allow(clippy::too_many_arguments)]
fn noise<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    sigma: f64,
    direction: &str,
    impulsive: Option<f64>,
    seed: u64,
) -> PyResult<Bound<'py, PyAny>> {
    use meshfilter::noise::{add_noise, NoiseDirection};
    let d = match direction {
        "normal" => NoiseDirection::Normal,
        "random" => NoiseDirection::Random,
        d => {
            return Err(PyValueError::new_err(format!(
                "unknown direction {d:?} (expected 'normal' or 'random')"
            )))
        }
    };
    let m = mesh(&v, &offsets, &indices)?;
    let topology = py.detach_in_pool(|| Topology::new(&m));
    let x = py
        .detach_in_pool(|| add_noise(&m, &topology, sigma, d, impulsive, seed))
        .map_err(value_error)?;
    Ok(array_n3(py, x)?.into_any())
}

#[pyfunction]
fn compare<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    truth: PyReadonlyArray2<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = mesh(&v, &offsets, &indices)?;
    let t = m.with_positions(positions(&truth)?).map_err(value_error)?;
    let c = py
        .detach_in_pool(|| meshfilter::metrics::compare(&m, &t))
        .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("mean_angle_deg", c.mean_angle_deg)?;
    d.set_item("ev", c.ev)?;
    d.set_item("ev_rel", c.ev_rel)?;
    d.set_item("mean_dist", c.mean_dist)?;
    d.set_item("hausdorff", c.hausdorff)?;
    d.set_item("volume_change", c.volume_change)?;
    d.set_item("tangential_rms", c.tangential_rms)?;
    d.set_item("flipped_faces", c.flipped_faces)?;
    d.set_item("degenerate_faces", c.degenerate_faces)?;
    Ok(d)
}

#[pyfunction]
fn info<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = mesh(&v, &offsets, &indices)?;
    let t = py.detach_in_pool(|| Topology::new(&m));
    let (b, r, s) = t.edge_kind_counts();
    let d = PyDict::new(py);
    d.set_item("vertices", m.vertex_count())?;
    d.set_item("faces", m.face_count())?;
    d.set_item("edges", t.edges().len())?;
    d.set_item("boundary_edges", b)?;
    d.set_item("regular_edges", r)?;
    d.set_item("singular_edges", s)?;
    d.set_item("boundary_loops", t.boundary_loops().node_count())?;
    d.set_item("components", t.component_count())?;
    d.set_item("euler_characteristic", t.euler_characteristic())?;
    d.set_item(
        "isolated_vertices",
        m.vertex_count() - t.referenced_vertex_count(),
    )?;
    d.set_item("non_manifold_vertices", t.non_manifold_vertices().len())?;
    d.set_item(
        "inconsistent_edges",
        t.inconsistently_oriented_edges().len(),
    )?;
    let normals = meshfilter::geometry::face_normals(&m);
    let degenerate = normals.iter().filter(|n| **n == DVec3::ZERO).count();
    d.set_item("degenerate_faces", degenerate)?;
    d.set_item(
        "folded_faces",
        meshfilter::metrics::folded_faces(&t, &normals),
    )?;
    d.set_item("bounding_box_diagonal", m.bounding_box_diagonal())?;
    d.set_item(
        "mean_edge_length",
        meshfilter::geometry::mean_edge_length(&t, m.positions()),
    )?;
    d.set_item("closed", t.is_closed())?;
    Ok(d)
}

/// Eigenvalues, eigenvectors (dense only) and the vertex of each row.
type SpectrumResult<'py> = (Bound<'py, PyAny>, Option<Bound<'py, PyAny>>, Vec<usize>);

/// Positions, face offsets, corner indices and per-face normals of a file.
type ReadResult<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Option<Bound<'py, PyAny>>,
);

#[pyfunction]
#[pyo3(signature = (path, format=None))]
fn read<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    format: Option<&str>,
) -> PyResult<ReadResult<'py>> {
    let format = parse_format(format)?;
    let file = py
        .detach_in_pool(|| meshfilter_io::read_mesh(&path, format))
        .map_err(io_error)?;
    let m = file.mesh;
    let offsets = m.face_offsets().to_vec().into_pyarray(py).into_any();
    let indices = m.face_indices().to_vec().into_pyarray(py).into_any();
    let normals = match file.face_normals {
        Some(n) => Some(array_n3(py, n)?.into_any()),
        None => None,
    };
    Ok((
        array_n3(py, m.positions().to_vec())?.into_any(),
        offsets,
        indices,
        normals,
    ))
}

fn parse_format(format: Option<&str>) -> PyResult<Option<meshfilter_io::Format>> {
    match format {
        None => Ok(None),
        Some(f) => meshfilter_io::Format::from_name(f)
            .map(Some)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "unknown format {f:?} (expected obj, ply, off or stl)"
                ))
            }),
    }
}

#[pyfunction]
#[pyo3(signature = (path, v, offsets, indices, *, format=None, binary=None, face_normals=None, like=None))]
#[allow(clippy::too_many_arguments)]
fn write<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    format: Option<&str>,
    binary: Option<bool>,
    face_normals: Option<PyReadonlyArray2<f64>>,
    like: Option<std::path::PathBuf>,
) -> PyResult<()> {
    use meshfilter_io::{Encoding, Format, WriteOptions};
    let format = parse_format(format)?;
    if format.is_none() && Format::from_path(&path).is_none() {
        return Err(PyValueError::new_err(format!(
            "{}: cannot tell the output format from the extension: use .obj, .ply, .off or .stl, or give format",
            path.display()
        )));
    }
    let m = mesh(&v, &offsets, &indices)?;
    let normals = match face_normals {
        Some(n) => Some(positions(&n)?),
        None => None,
    };
    let encoding = match binary {
        None => Encoding::Default,
        Some(true) => Encoding::Binary,
        Some(false) => Encoding::Ascii,
    };
    py.detach_in_pool(|| {
        // `like`: the file the mesh came from; what it holds beyond the mesh
        // (OBJ texture coordinates, normals, groups; PLY colours and other
        // properties) is written back around the new coordinates, as the CLI
        // does, when the output is in its format and the mesh still fits it.
        let source = match &like {
            Some(p) => Some(meshfilter_io::read_mesh(p, None)?),
            None => None,
        };
        let target = format.or_else(|| Format::from_path(&path));
        let layout = source
            .as_ref()
            .and_then(|f| f.layout.as_ref())
            .filter(|l| l.usable_for(target, encoding) && l.fits(&m));
        let mut o = WriteOptions::default().with_encoding(encoding);
        o.format = format;
        if let Some(n) = &normals {
            o = o.with_face_normals(n);
        }
        if let Some(l) = layout {
            o = o.with_layout(l);
        }
        meshfilter_io::write_mesh(&path, &m, &o)
    })
    .map_err(io_error)
}

#[pyfunction]
#[pyo3(signature = (meshes, *, width, height, azimuth, elevation, edges, titles, truth, error_max))]
#[allow(clippy::too_many_arguments)]
fn render<'py>(
    py: Python<'py>,
    meshes: Vec<(
        PyReadonlyArray2<f64>,
        Bound<'py, PyAny>,
        PyReadonlyArray1<i64>,
    )>,
    width: usize,
    height: usize,
    azimuth: f64,
    elevation: f64,
    edges: bool,
    titles: Vec<String>,
    truth: Option<PyReadonlyArray2<f64>>,
    error_max: f64,
) -> PyResult<Bound<'py, PyAny>> {
    use meshfilter_render::{error_colors, render as draw, Panel, RenderOptions, View};
    if !(32..=8192).contains(&width) || !(32..=8192).contains(&height) {
        return Err(PyValueError::new_err(
            "size must be between 32 and 8192 pixels each way",
        ));
    }
    if meshes.is_empty() {
        return Err(PyValueError::new_err("render needs at least one mesh"));
    }
    if !(error_max > 0.0 && error_max.is_finite()) {
        return Err(PyValueError::new_err(
            "error_max must be positive and finite",
        ));
    }
    let ms: Vec<Mesh> = meshes
        .iter()
        .map(|(v, o, i)| mesh(v, o, i))
        .collect::<PyResult<_>>()?;
    let truths: Option<Vec<Mesh>> = match truth {
        None => None,
        Some(t) => {
            let t = positions(&t)?;
            Some(
                ms.iter()
                    .map(|m| m.with_positions(t.clone()))
                    .collect::<Result<_, _>>()
                    .map_err(|_| {
                        PyValueError::new_err("truth must have the vertices of every mesh rendered")
                    })?,
            )
        }
    };
    let same = ms.iter().all(|m| m.vertex_count() == ms[0].vertex_count());
    let image = py.detach_in_pool(|| {
        let panels: Vec<Panel> = ms
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let mut p = Panel::new(m, titles.get(k).cloned().unwrap_or_default());
                if let Some(t) = &truths {
                    p.face_colors = Some(error_colors(m, &t[k], error_max));
                }
                p
            })
            .collect();
        let mut o = RenderOptions::default();
        o.panel_width = width;
        o.panel_height = height;
        o.view = View { azimuth, elevation };
        o.edges = edges;
        o.shared_framing = same;
        draw(&panels, &o)
    });
    let (w, h) = (image.width, image.height);
    let flat: Vec<u8> = image.pixels.into_iter().flatten().collect();
    Ok(flat.into_pyarray(py).reshape([h, w, 3])?.into_any())
}

#[pyfunction]
#[pyo3(signature = (k, *, filter, lam, mu, pass_band, window, steps, lambdas))]
#[allow(clippy::too_many_arguments)]
fn transfer<'py>(
    py: Python<'py>,
    k: PyReadonlyArray1<f64>,
    filter: &str,
    lam: Option<f64>,
    mu: Option<f64>,
    pass_band: Option<f64>,
    window: &str,
    steps: Option<usize>,
    lambdas: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyAny>> {
    let f = smooth_filter(filter, lam, mu, pass_band, window, steps, lambdas)?;
    let out: Vec<f64> = k.as_array().iter().map(|&x| f.transfer(x)).collect();
    Ok(out.into_pyarray(py).into_any())
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, *, weights, modes, highest, vectors, fixed))]
#[allow(clippy::too_many_arguments)]
fn spectrum<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    weights: &str,
    modes: Option<usize>,
    highest: bool,
    vectors: bool,
    fixed: Option<PyReadonlyArray1<bool>>,
) -> PyResult<SpectrumResult<'py>> {
    use meshfilter::spectral::{dense_eigen, lanczos, End, SymmetricMatrix, DENSE_LIMIT};
    let cost = edge_cost(weights)?;
    let m = mesh(&v, &offsets, &indices)?;
    let fixed = mask(fixed, m.vertex_count(), "fixed")?;
    let topology = py.detach_in_pool(|| Topology::new(&m));
    let k = SymmetricMatrix::isotropic(&m, &topology, cost, &fixed).map_err(value_error)?;
    let rows = k.rows.clone();
    let (values, vecs) = py
        .detach_in_pool(|| {
            if modes.is_none() && k.size() <= DENSE_LIMIT {
                dense_eigen(&k, vectors)
            } else {
                let end = if highest { End::Highest } else { End::Lowest };
                let r = lanczos(&k, modes.unwrap_or(20), end, 1e-10, 900)?;
                Ok((r.values, None))
            }
        })
        .map_err(value_error)?;
    let values = values.into_pyarray(py).into_any();
    let vecs = match vecs {
        Some(u) => {
            let (r, c) = (u.nrows(), u.ncols());
            let mut flat = Vec::with_capacity(r * c);
            for i in 0..r {
                for j in 0..c {
                    flat.push(u[(i, j)]);
                }
            }
            Some(flat.into_pyarray(py).reshape([r, c])?.into_any())
        }
        None => None,
    };
    Ok((values, vecs, rows))
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MeshFormatError", m.py().get_type::<MeshFormatError>())?;
    m.add_function(wrap_pyfunction!(smooth, m)?)?;
    m.add_function(wrap_pyfunction!(normals, m)?)?;
    m.add_function(wrap_pyfunction!(denoise, m)?)?;
    m.add_function(wrap_pyfunction!(integrate, m)?)?;
    m.add_function(wrap_pyfunction!(noise, m)?)?;
    m.add_function(wrap_pyfunction!(subdivide, m)?)?;
    m.add_function(wrap_pyfunction!(dual, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(info, m)?)?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(write, m)?)?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(transfer, m)?)?;
    m.add_function(wrap_pyfunction!(spectrum, m)?)?;
    Ok(())
}
