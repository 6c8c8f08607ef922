//! `meshfilter._core`: the Python extension module, thin glue between numpy
//! arrays and the meshfilter library.
//!
//! Every function takes the mesh as three arrays, as the Python layer
//! (`meshfilter/__init__.py`) normalises them: vertices `(n, 3)` float64,
//! face offsets `(m + 1,)` and corner indices, both uint32. Positions are
//! read straight from the array's buffer when it is C-contiguous. `denoise`,
//! `plan` and `normals` take their keyword arguments as the library's
//! request (`request`); the others arrive named and defaulted as on the
//! command line. The same library calls as the CLI's are made, on the same
//! mesh (a scan-order one renumbered as the CLI does:
//! `meshfilter::mesh::renumbered`), so results
//! are the same bits. Work runs with the GIL released (`Python::detach`), on a worker of
//! rayon's pool (`InPool`). Library errors
//! become `ValueError` (parameters, arrays, meshes), `MeshFormatError` (a
//! `ValueError` for unreadable files) or `OSError`.

mod arrays;
mod filters;
mod mesh_io;
mod request;
mod tiles;

use filters::{integrate, smooth, spectrum, transfer};
use mesh_io::{compare, dual, info, noise, read, render, subdivide, write};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use request::{denoise, knobs, normals, plan};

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
    /// become `ValueError` ([`request::library_error`]).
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
                            None => result.map_err(request::library_error),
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

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MeshFormatError", m.py().get_type::<MeshFormatError>())?;
    // Which cargo profile built this module: the tests build a dev one
    // (sharing `cargo test`'s build), timings need a release one.
    m.add(
        "BUILD_PROFILE",
        if cfg!(debug_assertions) {
            "dev"
        } else {
            "release"
        },
    )?;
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
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(knobs, m)?)?;
    m.add_function(wrap_pyfunction!(tiles::denoise_pass_tile, m)?)?;
    m.add_function(wrap_pyfunction!(tiles::denoise_tiled_run, m)?)?;
    Ok(())
}
