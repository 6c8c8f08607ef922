//! numpy arrays in and out: vertices `(n, 3)` float64 read in place when
//! C-contiguous, face offsets and corner indices checked, results written
//! into a new array or the caller's `out=`; library errors as Python's.

use crate::MeshFormatError;
use meshfilter::glam::DVec3;
use meshfilter::Mesh;
use numpy::{
    IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;

/// A library error as the Python exception a caller expects.
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

pub(crate) fn io_error(e: meshfilter_io::Error) -> PyErr {
    match e.kind {
        meshfilter_io::ErrorKind::Io(_) => PyOSError::new_err(e.to_string()),
        meshfilter_io::ErrorKind::Format(_) => MeshFormatError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Positions from an `(n, 3)` float64 array, read in place when contiguous.
pub(crate) fn positions(v: &PyReadonlyArray2<f64>) -> PyResult<Vec<DVec3>> {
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

pub(crate) fn u32s(a: &PyReadonlyArray1<u32>) -> Vec<u32> {
    match a.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => a.as_array().iter().copied().collect(),
    }
}

/// Face offsets: an array, or `k` for faces of `k` corners each (built here,
/// in parallel, instead of as a second array in Python).
pub(crate) fn face_offsets(offsets: &Bound<'_, PyAny>, corners: usize) -> PyResult<Vec<u32>> {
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
pub(crate) fn corner_indices(a: &PyReadonlyArray1<i64>) -> PyResult<Vec<u32>> {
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
pub(crate) fn mesh(
    v: &PyReadonlyArray2<f64>,
    offsets: &Bound<'_, PyAny>,
    indices: &PyReadonlyArray1<i64>,
) -> PyResult<Mesh> {
    let indices = corner_indices(indices)?;
    let offsets = face_offsets(offsets, indices.len())?;
    Mesh::new(positions(v)?, offsets, indices).map_err(value_error)
}

/// An `(n, 3)` array that takes over `x`'s buffer (no copy).
pub(crate) fn array_n3<'py>(py: Python<'py>, x: Vec<DVec3>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = x.len();
    let flat = flatten(x);
    flat.into_pyarray(py).reshape([n, 3])
}

/// `x` as its `3 n` coordinates, in place.
pub(crate) fn flatten(x: Vec<DVec3>) -> Vec<f64> {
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
pub(crate) fn write_out(out: &Bound<'_, PyArray2<f64>>, x: &[DVec3]) -> PyResult<()> {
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

pub(crate) fn result<'py>(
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

pub(crate) fn mask(
    m: Option<PyReadonlyArray1<bool>>,
    len: usize,
    what: &str,
) -> PyResult<Vec<bool>> {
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

/// A keyword option of the dict the Python layer passes (its keyword
/// arguments as named there): `None` when absent or `None`.
pub(crate) fn opt<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    options: &Bound<'py, pyo3::types::PyDict>,
    key: &str,
) -> PyResult<Option<T>> {
    use pyo3::types::PyDictMethods;
    match options.get_item(key)? {
        Some(v) if !v.is_none() => v.extract::<T>().map(Some).map_err(|e| {
            let e: PyErr = e.into();
            PyValueError::new_err(format!("{key}: {e}"))
        }),
        _ => Ok(None),
    }
}

/// A keyword option the Python layer always passes (its default is the
/// public function's).
pub(crate) fn req<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    options: &Bound<'py, pyo3::types::PyDict>,
    key: &str,
) -> PyResult<T> {
    opt(options, key)?.ok_or_else(|| PyValueError::new_err(format!("{key} must be given")))
}
