//! The studio's state: the loaded mesh, and the one way results are made.
//!
//! Every result, live or saved, comes from running the command itself on
//! a command line built from the request ([`super::params`]): live runs
//! read the loaded mesh from memory and keep the result there
//! ([`crate::in_memory`]); a save runs the same command line for real,
//! writing into the save folder, and that command line is what the page
//! prints. The picked sets reach the command as the index files `--fix`,
//! `--fix-faces` and `--creases` read; edited normals as the PLY that
//! `integrate --normals` reads.
//!
//! Runs take turns (one at a time, the library uses every core). A newer
//! run request supersedes the older ones: the one running is cancelled at
//! its next step ([`meshfilter::cancel`]) and the ones waiting are
//! answered "superseded" at once, so a slider drag never queues stale work
//! and never holds more than two of the server's threads. Every run also
//! has a time budget (`--time-limit`).
//!
//! Saves compute from the session's own copy of the loaded mesh, never
//! from a file of the same name found in the save folder; every file a
//! save writes is a new plain file of the save folder (a symbolic link
//! there is refused, never followed). Each upload lives in a folder of its
//! own under the studio's scratch folder, removed when the upload is
//! rejected or replaced, and with the scratch folder when the studio ends.

use super::files::{is_upload_dir, planned_inputs, safe_name, shell_line, write_inputs};
use super::http::Reply;
use super::params::RunRequest;
use crate::args::Cli;
use crate::in_memory::InMemory;
use crate::ui::{Ui, UsageError};
use anyhow::{Context, Result};
use clap::Parser;
use glam::DVec3;
use meshfilter::cancel::CancelToken;
use meshfilter::Mesh;
use meshfilter_io::{Format, WriteOptions};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, RwLock};
use std::time::{Duration, Instant};

/// The mesh the page works on.
pub struct Loaded {
    /// Its file, as the commands read it (absolute).
    pub path: PathBuf,
    /// Its file name, for the page and the saved copies.
    pub name: String,
    /// `--input-format`, when the file's extension does not tell.
    pub input_format: Option<String>,
    /// The file is the studio's own (the demo surface, an upload): a save
    /// copies it into the save folder so that the command line stands on
    /// its own.
    pub transient: bool,
    pub mesh: Mesh,
    /// Increases with every upload; the page sends the one it drew.
    pub generation: u64,
    /// The mesh as the page draws it ([`display_data`]).
    pub display: Arc<Vec<u8>>,
}

impl Loaded {
    /// The format results are written in: the input's.
    pub fn format(&self) -> Format {
        self.input_format
            .as_deref()
            .and_then(Format::from_name)
            .or_else(|| Format::from_path(&self.path))
            .unwrap_or(Format::Ply)
    }
}

/// A live run's result.
pub struct RunOutput {
    pub positions: Vec<DVec3>,
    pub change: meshfilter::measure::metrics::Change,
    pub seconds: f64,
    pub command: String,
}

/// The server's state (one per process).
pub struct Session {
    /// The studio's scratch folder (index files of live runs, uploads).
    pub work: PathBuf,
    /// Where saves go (canonical).
    pub save_dir: PathBuf,
    /// The largest body accepted.
    pub max_upload: u64,
    /// The in-memory ends of live runs (leaked once: it lives as long as
    /// the process, as the commands' `Ui` needs).
    pub memory: &'static InMemory,
    loaded: RwLock<Arc<Loaded>>,
    /// The last live result, for `compare`.
    last: Mutex<Option<(u64, Vec<DVec3>)>>,
    turn: Mutex<()>,
    latest: AtomicU64,
    /// The token of the run computing now, cancelled by a newer request.
    running: Mutex<Option<CancelToken>>,
    /// Held while a plan is resolved (one at a time).
    planning: Mutex<()>,
    /// A run's time budget.
    pub time_limit: Duration,
    /// What reading an upload may hold.
    read_limits: meshfilter_io::ReadLimits,
    uploads: AtomicU64,
}

impl Session {
    /// Loads `mesh` (or writes the demo surface into `work` and loads it).
    pub fn open(
        ui: &Ui,
        mesh: Option<&Path>,
        input_format: Option<String>,
        work: PathBuf,
        save_dir: PathBuf,
        max_upload: u64,
        time_limit: Duration,
    ) -> Result<Self> {
        let loaded = match mesh {
            Some(path) => {
                let path =
                    std::path::absolute(path).with_context(|| format!("{}", path.display()))?;
                let format = crate::ui::parse_format(input_format.as_deref())?;
                let file = crate::ui::load(ui, &path, format)?;
                super::super::job::require_faces(&path, &file.mesh)?;
                load(path, input_format, false, file, 0)
            }
            None => {
                let (_, _, noisy) = super::super::figures::noisy_patch()?;
                let path = work.join("demo-surface.ply");
                crate::ui::save(&path, &noisy, &WriteOptions::default())?;
                let file = meshfilter_io::read_mesh(&path, None)?;
                load(path, None, true, file, 0)
            }
        };
        let (loaded, file) = loaded;
        let memory: &'static InMemory = Box::leak(Box::default());
        memory.set_input(loaded.path.clone(), file);
        Ok(Self {
            work,
            save_dir,
            max_upload,
            memory,
            loaded: RwLock::new(Arc::new(loaded)),
            last: Mutex::new(None),
            turn: Mutex::new(()),
            latest: AtomicU64::new(0),
            running: Mutex::new(None),
            planning: Mutex::new(()),
            time_limit,
            read_limits: crate::memory::read_limits(ui.max_memory),
            uploads: AtomicU64::new(0),
        })
    }

    /// The mesh now loaded.
    pub fn loaded(&self) -> Arc<Loaded> {
        self.loaded
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// Replaces the loaded mesh by an uploaded file.
    pub fn upload(&self, name: &str, bytes: &[u8]) -> Result<Arc<Loaded>, Reply> {
        let name = safe_name(name).map_err(|e| Reply::error(400, e))?;
        if Format::from_path(Path::new(name)).is_none() {
            return Err(Reply::error(
                400,
                format!("{name}: not a mesh file name (.obj, .ply, .off, .stl, .gltf, .glb)"),
            ));
        }
        let n = self.uploads.fetch_add(1, Ordering::SeqCst) + 1;
        let dir = self.work.join(format!("upload-{n}"));
        let path = dir.join(name);
        let read = (|| {
            std::fs::create_dir(&dir)
                .and_then(|()| std::fs::write(&path, bytes))
                .map_err(|e| Reply::error(500, format!("could not keep the upload: {e}")))?;
            let file =
                meshfilter_io::read_mesh_with(&path, None, &self.read_limits).map_err(|e| {
                    let at = path.display().to_string();
                    Reply::error(422, e.to_string().replace(&at, name))
                })?;
            if file.mesh.face_count() == 0 {
                return Err(Reply::error(
                    422,
                    format!("{name}: no faces (a point cloud)"),
                ));
            }
            Ok(file)
        })();
        let file = match read {
            Ok(file) => file,
            Err(reply) => {
                // A rejected upload is not kept.
                let _ = std::fs::remove_dir_all(&dir);
                return Err(reply);
            }
        };
        let _turn = self.turn.lock().unwrap_or_else(|e| e.into_inner());
        let previous = self.loaded();
        let generation = previous.generation + 1;
        let (loaded, file) = load(path.clone(), None, true, file, generation);
        self.memory.set_input(path, file);
        let loaded = Arc::new(loaded);
        *self.loaded.write().unwrap_or_else(|e| e.into_inner()) = loaded.clone();
        *self.last.lock().unwrap_or_else(|e| e.into_inner()) = None;
        // The upload it replaces is no longer read by anything (runs and
        // saves take turns with this).
        if let Some(old) = previous
            .path
            .parent()
            .filter(|d| is_upload_dir(&self.work, d))
        {
            let _ = std::fs::remove_dir_all(old);
        }
        Ok(loaded)
    }

    /// Waits for the turn of run `ticket`: `Err` (409) as soon as a newer
    /// run request arrived, which also cancels the run computing now.
    fn run_turn(&self, ticket: u64) -> Result<std::sync::MutexGuard<'_, ()>, Reply> {
        if let Some(token) = &*self.running.lock().unwrap_or_else(|e| e.into_inner()) {
            token.cancel();
        }
        loop {
            if self.latest.load(Ordering::SeqCst) != ticket {
                return Err(Reply::error(409, "superseded by a newer request"));
            }
            match self.turn.try_lock() {
                Ok(turn) => return Ok(turn),
                Err(std::sync::TryLockError::Poisoned(e)) => return Ok(e.into_inner()),
                Err(std::sync::TryLockError::WouldBlock) => {
                    std::thread::sleep(Duration::from_millis(5))
                }
            }
        }
    }

    /// Runs a command line with a fresh token (the time budget), kept
    /// where a newer request can cancel it.
    fn run_cancellable(
        &self,
        cli: crate::args::Cli,
        memory: Option<&'static InMemory>,
    ) -> Result<(), Reply> {
        let token = CancelToken::new().with_budget(self.time_limit);
        *self.running.lock().unwrap_or_else(|e| e.into_inner()) = Some(token.clone());
        let result =
            meshfilter::cancel::with_token(&token, || crate::commands::run_with(cli, memory));
        *self.running.lock().unwrap_or_else(|e| e.into_inner()) = None;
        match result {
            Err(_) if token.is_cancelled() => {
                Err(Reply::error(409, "superseded by a newer request"))
            }
            r => r.map_err(run_error),
        }
    }

    /// Runs `request` on the loaded mesh, in memory.
    pub fn run(&self, request: &RunRequest) -> Result<RunOutput, Reply> {
        let ticket = self.latest.fetch_add(1, Ordering::SeqCst) + 1;
        let _turn = self.run_turn(ticket)?;
        let loaded = self.loaded();
        check_generation(&loaded, request)?;
        let start = Instant::now();
        let files = write_inputs(&self.work, "live", &loaded.mesh, request, false)
            .map_err(|e| Reply::error(500, format!("{e:#}")))?;
        let output = self
            .work
            .join(format!("live-result.{}", loaded.format().extension()));
        let argv = command_words(&loaded, &loaded.path, &output, request, &files);
        let cli = parse(&argv)?;
        self.run_cancellable(cli, Some(self.memory))?;
        let (positions, change) = self
            .memory
            .take_output()
            .ok_or_else(|| Reply::error(500, "the command produced no result"))?;
        *self.last.lock().unwrap_or_else(|e| e.into_inner()) =
            Some((loaded.generation, positions.clone()));
        let preview = self
            .save_dir
            .join(format!("result.{}", loaded.format().extension()));
        let preview_files = write_inputs(&self.save_dir, "result", &loaded.mesh, request, true)
            .map_err(|e| Reply::error(500, format!("{e:#}")))?;
        let input = self
            .saved_input(&loaded)
            .map_err(|e| Reply::error(500, e))?;
        Ok(RunOutput {
            positions,
            change,
            seconds: start.elapsed().as_secs_f64(),
            command: shell_line(&command_words(
                &loaded,
                &input,
                &preview,
                request,
                &preview_files,
            )),
        })
    }

    /// The plan `denoise` would run for `request` on the loaded mesh (the
    /// same JSON as `meshfilter denoise IN --plan`).
    pub fn plan(&self, request: &RunRequest) -> Result<serde_json::Value, Reply> {
        if request.command != "denoise" {
            return Err(Reply::error(400, "a plan is resolved for denoise only"));
        }
        // Not a turn of the live runs: a plan never cancels one. One plan
        // at a time, within the time limit.
        let _one = self.planning.lock().unwrap_or_else(|e| e.into_inner());
        let loaded = self.loaded();
        check_generation(&loaded, request)?;
        let files = write_inputs(&self.work, "plan", &loaded.mesh, request, false)
            .map_err(|e| Reply::error(500, format!("{e:#}")))?;
        let mut argv = command_words(&loaded, &loaded.path, Path::new("plan"), request, &files);
        argv.push("--plan".into());
        let cli = parse(&argv)?;
        let token = CancelToken::new().with_budget(self.time_limit);
        meshfilter::cancel::with_token(&token, || {
            crate::commands::run_with(cli, Some(self.memory))
        })
        .map_err(run_error)?;
        let json = self
            .memory
            .take_plan()
            .ok_or_else(|| Reply::error(500, "denoise resolved no plan"))?;
        serde_json::from_str(&json).map_err(|e| Reply::error(500, e.to_string()))
    }

    /// The `compare` metrics of the last live result against the loaded
    /// mesh.
    pub fn compare(&self) -> Result<serde_json::Value, Reply> {
        let loaded = self.loaded();
        let last = self.last.lock().unwrap_or_else(|e| e.into_inner()).clone();
        let positions = match last {
            Some((g, p)) if g == loaded.generation => p,
            _ => return Err(Reply::error(409, "no result yet: run a filter first")),
        };
        let result = loaded
            .mesh
            .with_positions(positions)
            .map_err(|e| Reply::error(422, e.to_string()))?;
        let c = meshfilter::measure::metrics::compare(&result, &loaded.mesh)
            .map_err(|e| Reply::error(422, e.to_string()))?;
        Ok(super::super::compare::comparison_json(&c))
    }

    /// Runs `request` for real into the save folder: the result as
    /// `name`, the picked sets and edited normals beside it (`STEM-fix.txt`,
    /// `STEM-fix-faces.txt`, `STEM-creases.txt`, `STEM-normals.ply`), the
    /// command line as `STEM-command.txt`, and the loaded mesh when it is
    /// the studio's own. Returns the files written and the command line.
    pub fn save(
        &self,
        request: &RunRequest,
        name: &str,
        overwrite: bool,
        allow_collapse: bool,
    ) -> Result<serde_json::Value, Reply> {
        let name = safe_name(name).map_err(|e| Reply::error(400, e))?;
        let _turn = self.turn.lock().unwrap_or_else(|e| e.into_inner());
        let loaded = self.loaded();
        check_generation(&loaded, request)?;
        let ext = loaded.format().extension();
        let wanted = Path::new(name)
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if wanted.as_deref() != Some(ext) {
            return Err(Reply::error(
                400,
                format!(
                    "{name}: the result is saved in the loaded mesh's format: give a .{ext} name"
                ),
            ));
        }
        let stem = Path::new(name)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let output = self.save_dir.join(name);
        let input = self
            .saved_input(&loaded)
            .map_err(|e| Reply::error(500, e))?;
        let mut planned = vec![
            output.clone(),
            self.save_dir.join(format!("{stem}-command.txt")),
        ];
        let files = planned_inputs(&self.save_dir, &stem, request);
        planned.extend(files.iter().map(|(_, p)| p.clone()));
        if output == input || (!loaded.transient && output == loaded.path) {
            return Err(Reply::error(
                409,
                format!("{name} is the loaded mesh: choose another name"),
            ));
        }
        // Nothing is written through a symbolic link, even with
        // "overwrite": it could point anywhere.
        let with_input = planned.iter().chain(loaded.transient.then_some(&input));
        for p in with_input {
            if std::fs::symlink_metadata(p).is_ok_and(|m| !m.is_file()) {
                return Err(Reply::error(
                    409,
                    format!(
                        "{} is a symbolic link or not a plain file: refused (choose another name)",
                        p.display()
                    ),
                ));
            }
        }
        if !overwrite {
            if let Some(p) = planned
                .iter()
                .find(|p| std::fs::symlink_metadata(p).is_ok())
            {
                return Err(Reply::error(
                    409,
                    format!("{} exists (tick \"overwrite\" to replace it)", p.display()),
                ));
            }
        }
        let mut written = Vec::new();
        if loaded.transient && std::fs::symlink_metadata(&input).is_err() {
            let bytes = std::fs::read(&loaded.path)
                .map_err(|e| Reply::error(500, format!("{}: {e}", loaded.path.display())))?;
            meshfilter_io::write_atomic(&input, &bytes)
                .map_err(|e| Reply::error(500, e.to_string()))?;
            written.push(input.clone());
        }
        let files = write_inputs(&self.save_dir, &stem, &loaded.mesh, request, false)
            .map_err(|e| Reply::error(500, format!("{e:#}")))?;
        // The result is computed from the session's own copy of the mesh
        // (the same bytes as `input`, which the printed line names).
        // A collapsed result is saved only when asked (as the CLI's
        // --allow-collapse, which the printed line then carries).
        let with_allowance = |mut words: Vec<String>| {
            if allow_collapse {
                words.insert(1, "--allow-collapse".into());
            }
            words
        };
        let words = with_allowance(command_words(
            &loaded,
            &loaded.path,
            &output,
            request,
            &files,
        ));
        let cli = parse(&words)?;
        self.run_cancellable(cli, None)?;
        let line = shell_line(&with_allowance(command_words(
            &loaded, &input, &output, request, &files,
        )));
        let command_file = self.save_dir.join(format!("{stem}-command.txt"));
        meshfilter_io::write_atomic(&command_file, format!("{line}\n").as_bytes())
            .map_err(|e| Reply::error(500, e.to_string()))?;
        written.push(output);
        written.extend(files.iter().map(|(_, p)| p.clone()));
        written.push(command_file);
        Ok(serde_json::json!({
            "written": written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "command": line,
        }))
    }

    /// Where the loaded mesh is as the saved command line names it: its
    /// own file, or (demo, upload) a copy in the save folder: `NAME`, or
    /// `STEM-GENERATION[-k].EXT` when the save folder already holds another
    /// file of that name (an earlier upload of the same name).
    fn saved_input(&self, loaded: &Loaded) -> Result<PathBuf, String> {
        if !loaded.transient {
            return Ok(loaded.path.clone());
        }
        let err = |e: std::io::Error| format!("{}: {e}", loaded.path.display());
        let size = std::fs::metadata(&loaded.path).map_err(err)?.len();
        // Read only when a file of the same name and size is there (a
        // live run names the copy on every change).
        let mut own: Option<Vec<u8>> = None;
        let name = Path::new(&loaded.name);
        let stem = name.file_stem().unwrap_or_default().to_string_lossy();
        let ext = name
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        let candidates = std::iter::once(loaded.name.clone())
            .chain(std::iter::once(format!(
                "{stem}-{}{ext}",
                loaded.generation
            )))
            .chain((2..).map(|k| format!("{stem}-{}-{k}{ext}", loaded.generation)));
        for candidate in candidates.take(1000) {
            let path = self.save_dir.join(&candidate);
            match std::fs::symlink_metadata(&path) {
                Err(_) => return Ok(path),
                Ok(m) if m.is_file() && m.len() == size => {
                    if own.is_none() {
                        own = Some(std::fs::read(&loaded.path).map_err(err)?);
                    }
                    if std::fs::read(&path).is_ok_and(|b| Some(&b) == own.as_ref()) {
                        return Ok(path);
                    }
                }
                Ok(_) => {}
            }
        }
        Err(format!(
            "no free name for a copy of {} in the save folder",
            loaded.name
        ))
    }
}

/// Builds [`Loaded`] for `file`, keeping the file for the in-memory reads.
fn load(
    path: PathBuf,
    input_format: Option<String>,
    transient: bool,
    file: meshfilter_io::MeshFile,
    generation: u64,
) -> (Loaded, meshfilter_io::MeshFile) {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "mesh".into());
    let display = Arc::new(display_data(&file.mesh, &name, generation));
    let loaded = Loaded {
        path,
        name,
        input_format,
        transient,
        mesh: file.mesh.clone(),
        generation,
        display,
    };
    (loaded, file)
}

/// The mesh as the page draws it, framed ([`super::http::framed`]): a JSON
/// header (name, counts, generation), then float32 positions (3 per
/// vertex), the triangles (3 uint32 vertex indices each; polygons split
/// into fans) and, per triangle, the face it belongs to (uint32).
pub fn display_data(mesh: &Mesh, name: &str, generation: u64) -> Vec<u8> {
    let mut triangles = Vec::new();
    let mut owner = Vec::new();
    for (f, face) in mesh.faces().enumerate() {
        for k in 1..face.len().saturating_sub(1) {
            triangles.extend_from_slice(&[face[0], face[k], face[k + 1]]);
            owner.push(f as u32);
        }
    }
    let header = serde_json::json!({
        "name": name,
        // A closed mesh is drawn with back faces culled (half the
        // rasterisation where there is no GPU); an open one two-sided.
        "closed": meshfilter::Topology::new(mesh).is_closed(),
        "vertices": mesh.vertex_count(),
        "faces": mesh.face_count(),
        "triangles": owner.len(),
        "generation": generation,
    });
    let mut data = Vec::with_capacity(12 * mesh.vertex_count() + 16 * owner.len());
    for p in mesh.positions() {
        for c in p.to_array() {
            data.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
    for i in triangles.iter().chain(&owner) {
        data.extend_from_slice(&i.to_le_bytes());
    }
    super::http::framed(&header, &data)
}

fn check_generation(loaded: &Loaded, request: &RunRequest) -> Result<(), Reply> {
    match request.generation {
        Some(g) if g != loaded.generation => Err(Reply::error(
            409,
            "another mesh was loaded since: reload the page",
        )),
        _ => Ok(()),
    }
}

/// `meshfilter COMMAND INPUT -o OUTPUT FLAGS FILE-FLAGS`.
fn command_words(
    loaded: &Loaded,
    input: &Path,
    output: &Path,
    r: &RunRequest,
    files: &[(&'static str, PathBuf)],
) -> Vec<String> {
    let mut words = vec![
        "meshfilter".to_string(),
        r.command.to_string(),
        input.display().to_string(),
        "-o".into(),
        output.display().to_string(),
    ];
    if let Some(f) = &loaded.input_format {
        words.extend(["--input-format".into(), f.clone()]);
    }
    words.extend(r.flag_words());
    for (flag, path) in files {
        words.extend([flag.to_string(), path.display().to_string()]);
    }
    words
}

/// Parses a command line with the CLI's parser (quietly); a bad value is
/// the page's error (400) with clap's message.
pub(super) fn parse(words: &[String]) -> Result<Cli, Reply> {
    let mut argv = words.to_vec();
    argv.insert(1, "-q".into());
    Cli::try_parse_from(&argv).map_err(|e| {
        let text = e.render().to_string();
        let line = text
            .lines()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("invalid parameters");
        Reply::error(400, line.trim_start_matches("error: ").to_string())
    })
}

/// A command's failure: bad parameters are the page's (400), anything
/// else is the mesh's or the computation's (422).
fn run_error(e: anyhow::Error) -> Reply {
    let status = if e.downcast_ref::<UsageError>().is_some() {
        400
    } else {
        422
    };
    Reply::error(status, format!("{e:#}"))
}
