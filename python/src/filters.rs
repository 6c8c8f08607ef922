//! `smooth`, `integrate`, `transfer` and `spectrum`: the vertex filters,
//! phase 2 alone and the Fourier view, as the CLI's commands of the same
//! names build them.

use crate::arrays::*;
use crate::InPool;
use meshfilter::filter::request::{FilterKind, FilterRequest};
use meshfilter::filter::smooth::{filtered, LoopOptions};
use meshfilter::filter::{Filter, Window};
use meshfilter::integrate::{integrate_normals, Integration, SolveMethod, SolveOptions};
use meshfilter::laplacian::constraints::{BoundaryMode, Constraints};
use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
use meshfilter::mesh::renumbered::Renumbered;
use meshfilter::{Mesh, Topology};
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The crease-edge mask from a dihedral angle and/or explicit vertex pairs
/// (their union), as `--crease-angle` and `--creases` give it.
fn creases(
    mesh: &Mesh,
    topology: &Topology,
    crease_angle: Option<f64>,
    pairs: Option<Vec<[usize; 2]>>,
) -> PyResult<Vec<bool>> {
    let pairs: Vec<(usize, usize)> = pairs
        .unwrap_or_default()
        .into_iter()
        .map(|[a, b]| (a, b))
        .collect();
    meshfilter::laplacian::creases::crease_mask(mesh, topology, crease_angle, &pairs)
        .map_err(value_error)
}

/// The vertex filter of `smooth` and `transfer`: the library's
/// [`FilterRequest`] from the options `filter`, `lam`, `mu`, `pass_band`,
/// `window`, `steps`, `lambdas`.
pub(crate) fn smooth_filter(o: &Bound<'_, PyDict>) -> PyResult<Filter> {
    let mut r = FilterRequest::default();
    r.filter = match opt::<String>(o, "filter")?.as_deref() {
        None => None,
        Some("laplacian") => Some(FilterKind::Laplacian),
        Some("taubin") => Some(FilterKind::Taubin),
        Some("sinc") => Some(FilterKind::Sinc),
        Some("list") => Some(FilterKind::List),
        Some(other) => {
            return Err(PyValueError::new_err(format!(
                "unknown filter {other:?} (expected 'laplacian', 'taubin', 'sinc' or 'list')"
            )))
        }
    };
    r.window = match opt::<String>(o, "window")?.as_deref() {
        None => None,
        Some("hamming") => Some(Window::Hamming),
        Some("hanning") => Some(Window::Hanning),
        Some("blackman") => Some(Window::Blackman),
        Some("nuttall") => Some(Window::Nuttall),
        Some(w) => {
            return Err(PyValueError::new_err(format!(
                "unknown window {w:?} (expected hamming, hanning, blackman or nuttall)"
            )))
        }
    };
    r.lambda = opt(o, "lam")?;
    r.mu = opt(o, "mu")?;
    r.pass_band = opt(o, "pass_band")?;
    r.steps = opt(o, "steps")?;
    r.lambdas = opt(o, "lambdas")?;
    r.resolve().map_err(crate::request::library_error)
}

pub(crate) fn edge_cost(weights: &str) -> PyResult<EdgeCost> {
    match weights {
        "uniform" => Ok(EdgeCost::Uniform),
        "fujiwara" => Ok(EdgeCost::Fujiwara),
        "cotan" => Ok(EdgeCost::Cotangent),
        w => Err(PyValueError::new_err(format!(
            "unknown weights {w:?} (expected 'uniform', 'fujiwara' or 'cotan')"
        ))),
    }
}

pub(crate) fn integration(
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
pub(crate) fn fixed_and_pinned(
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
#[pyo3(signature = (v, offsets, indices, options, *, out))]
pub(crate) fn smooth<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    options: Bound<'py, PyDict>,
    out: Option<Bound<'py, PyArray2<f64>>>,
) -> PyResult<Bound<'py, PyAny>> {
    let o = &options;
    let f = smooth_filter(o)?;
    let nonlinear = req(o, "nonlinear")?;
    if nonlinear && opt::<String>(o, "filter")?.as_deref() == Some("sinc") {
        return Err(PyValueError::new_err(
            "filter='sinc' needs a linear operator: drop nonlinear",
        ));
    }
    let refresh_every: usize = match opt::<usize>(o, "refresh_every")? {
        Some(0) => return Err(PyValueError::new_err("refresh_every must be at least 1")),
        Some(_) if !nonlinear => return Err(PyValueError::new_err(
            "refresh_every applies to nonlinear=True only (linear weights are never recomputed)",
        )),
        r => r.unwrap_or(1),
    };
    let weights: String = req(o, "weights")?;
    let boundary: String = req(o, "boundary")?;
    let weights = weights.as_str();
    let boundary = boundary.as_str();
    let fixed: Option<PyReadonlyArray1<bool>> = opt(o, "fixed")?;
    let crease_angle: Option<f64> = opt(o, "crease_angle")?;
    let creases: Option<PyReadonlyArray2<u64>> = opt(o, "creases")?;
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
    let input = mesh(&v, &offsets, &indices)?;
    let fixed = mask(fixed, input.vertex_count(), "fixed")?;
    // Renumbered as the CLI does (a scan's order), for its speed and bits.
    let renumbered = py.detach_in_pool(|| Renumbered::for_locality(input));
    let m = renumbered.mesh();
    let fixed = renumbered.vertices_in(fixed);
    let creases = creases
        .map(|c| crate::request::pairs(Some(c)))
        .transpose()?
        .map(|p| renumbered.vertex_pairs(p));
    let topology = py.detach_in_pool(|| Topology::new(m));
    let creases = self::creases(m, &topology, crease_angle, creases)?;
    let x = py.detach_interruptible(|| {
        let mut c = Constraints::none().with_boundary(mode);
        let ids: Vec<usize> = (0..fixed.len()).filter(|&i| fixed[i]).collect();
        if !ids.is_empty() {
            c = c.with_fixed(m.vertex_count(), &ids)?;
        }
        let c = c.with_creases(creases);
        let mut op = IsotropicLaplacian::new(m, &topology, cost, &c)?.with_nonlinear(nonlinear);
        let options = LoopOptions::default().with_refresh_every(refresh_every);
        filtered(&mut op, m.positions(), &f, options, &mut |_| {})
    })?;
    result(py, renumbered.vertices_out(x), out)
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, normals, options, *, out))]
pub(crate) fn integrate<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    normals: PyReadonlyArray2<f64>,
    options: Bound<'py, PyDict>,
    out: Option<Bound<'py, PyArray2<f64>>>,
) -> PyResult<Bound<'py, PyAny>> {
    let o = &options;
    let at: String = req(o, "at")?;
    let integrate: String = req(o, "integrate")?;
    let solver: String = req(o, "solver")?;
    let boundary: String = req(o, "boundary")?;
    let (at, integrate, solver, boundary) = (&*at, &*integrate, &*solver, &*boundary);
    let fidelity: Option<f64> = opt(o, "fidelity")?;
    let rigidity: Option<f64> = opt(o, "rigidity")?;
    let steps: Option<usize> = opt(o, "steps")?;
    let lam: Option<f64> = opt(o, "lam")?;
    let fixed: Option<PyReadonlyArray1<bool>> = opt(o, "fixed")?;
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
    if at == "vertices" {
        let topology = py.detach_in_pool(|| Topology::new(&m));
        let (fixed, _) = fixed_and_pinned(&topology, boundary, fixed)?;
        let x = py.detach_interruptible(|| {
            meshfilter::design::dual::integrate_vertex_normals(
                &m,
                &topology,
                &n,
                &fixed,
                &f,
                integration,
                &mut |_| {},
            )
            .map(|o| o.resampled.positions)
        })?;
        return result(py, x, out);
    }
    // Face normals: renumbered as the CLI does (a scan's order).
    let renumbered = py.detach_in_pool(|| Renumbered::for_locality(m));
    let (m, n) = (renumbered.mesh(), renumbered.faces_in(n));
    let fixed = renumbered.vertices_in(fixed);
    let topology = py.detach_in_pool(|| Topology::new(m));
    let (fixed, _) = fixed_and_pinned(&topology, boundary, fixed)?;
    let x = py.detach_interruptible(|| {
        integrate_normals(m, &topology, &n, &fixed, &f, integration, &mut |_| {})
            .map(|o| o.positions)
    })?;
    result(py, renumbered.vertices_out(x), out)
}

#[pyfunction]
#[pyo3(signature = (k, options))]
pub(crate) fn transfer<'py>(
    py: Python<'py>,
    k: PyReadonlyArray1<f64>,
    options: Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyAny>> {
    let f = smooth_filter(&options)?;
    let out: Vec<f64> = k.as_array().iter().map(|&x| f.transfer(x)).collect();
    Ok(out.into_pyarray(py).into_any())
}

/// Eigenvalues, eigenvectors (dense only) and the vertex of each row.
pub(crate) type SpectrumResult<'py> = (Bound<'py, PyAny>, Option<Bound<'py, PyAny>>, Vec<usize>);

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, options))]
pub(crate) fn spectrum<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    options: Bound<'py, PyDict>,
) -> PyResult<SpectrumResult<'py>> {
    let o = &options;
    let weights: String = req(o, "weights")?;
    let weights = weights.as_str();
    let modes: Option<usize> = opt(o, "modes")?;
    let highest = req(o, "highest")?;
    let vectors = req(o, "vectors")?;
    let fixed: Option<PyReadonlyArray1<bool>> = opt(o, "fixed")?;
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
