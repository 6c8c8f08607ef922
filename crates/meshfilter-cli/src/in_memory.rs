//! In-memory input and output for the commands the studio runs.
//!
//! The studio computes every result by running the command itself, its
//! flags parsed exactly as `meshfilter smooth IN -o OUT FLAGS` parses them
//! (as `batch` does), so that what the page shows is what the printed
//! command line produces. Only the two ends differ: the loaded mesh is not
//! read again from its file on every slider move, and the result is handed
//! back instead of being written. [`crate::ui::load`] and
//! `Job::save` are the only readers of this.

use glam::DVec3;
use meshfilter::measure::metrics::Change;
use meshfilter_io::MeshFile;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, RwLock};

/// The loaded mesh stands in for its file; a command's result is kept.
#[derive(Default)]
pub struct InMemory {
    input: RwLock<Option<(PathBuf, MeshFile)>>,
    output: Mutex<Option<(Vec<DVec3>, Change)>>,
    plan: Mutex<Option<String>>,
}

impl std::fmt::Debug for InMemory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InMemory").finish_non_exhaustive()
    }
}

impl InMemory {
    /// From now on, reading `path` yields `file`.
    pub fn set_input(&self, path: PathBuf, file: MeshFile) {
        *self.input.write().unwrap_or_else(|e| e.into_inner()) = Some((path, file));
    }

    /// The file read in place of `path`, when `path` is the loaded mesh.
    pub fn input(&self, path: &Path) -> Option<MeshFile> {
        let guard = self.input.read().unwrap_or_else(|e| e.into_inner());
        guard
            .as_ref()
            .filter(|(p, _)| p == path)
            .map(|(_, f)| f.clone())
    }

    /// Keeps a command's result (positions in the input's order) and its
    /// change summary.
    pub fn set_output(&self, positions: Vec<DVec3>, change: Change) {
        *self.output.lock().unwrap_or_else(|e| e.into_inner()) = Some((positions, change));
    }

    /// Takes the last result.
    pub fn take_output(&self) -> Option<(Vec<DVec3>, Change)> {
        self.output.lock().unwrap_or_else(|e| e.into_inner()).take()
    }

    /// Keeps the plan `denoise --plan` resolved (JSON) instead of printing it.
    pub fn set_plan(&self, json: String) {
        *self.plan.lock().unwrap_or_else(|e| e.into_inner()) = Some(json);
    }

    /// Takes the last plan.
    pub fn take_plan(&self) -> Option<String> {
        self.plan.lock().unwrap_or_else(|e| e.into_inner()).take()
    }
}
