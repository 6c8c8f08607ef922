//! Terminal plumbing shared by the subcommands: usage errors, progress bars,
//! timing reports, and loading/saving meshes with the input-protection rule.

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use meshfilter_io::{read_mesh_with, Format, MeshFile, WriteOptions};
use std::io::IsTerminal;
use std::path::Path;
use std::time::{Duration, Instant};

/// An error in how the tool was called (exit code 2).
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// Returns a usage error (exit code 2).
pub fn usage(msg: impl Into<String>) -> anyhow::Error {
    UsageError(msg.into()).into()
}

/// Output options shared by all subcommands.
#[derive(Debug, Clone, Copy)]
pub struct Ui {
    /// No progress bars, no warnings.
    pub quiet: bool,
    /// Print a timing breakdown.
    pub verbose: bool,
    /// `--max-memory`: the limit of [`crate::memory::check`].
    pub max_memory: Option<u64>,
    /// `--allow-collapse`: write a collapsed result.
    pub allow_collapse: bool,
    /// Set by the studio: the loaded mesh is read from memory and results
    /// are kept there instead of written ([`crate::in_memory`]).
    pub in_memory: Option<&'static crate::in_memory::InMemory>,
}

impl Ui {
    /// A progress bar over `len` steps, drawn only on a terminal.
    pub fn progress(&self, len: u64, what: &str) -> ProgressBar {
        if self.quiet || !std::io::stderr().is_terminal() {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} {elapsed_precise}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar.set_message(what.to_string());
        bar
    }

    /// Prints a note to stderr unless quiet.
    pub fn info(&self, msg: &str) {
        if !self.quiet {
            eprintln!("meshfilter: {msg}");
        }
    }

    /// Prints a detail to stderr with `-v` only: what a run measured and
    /// decided, for a user who asks.
    pub fn detail(&self, msg: &str) {
        if self.verbose && !self.quiet {
            eprintln!("meshfilter: {msg}");
        }
    }

    /// Prints a warning to stderr unless quiet.
    pub fn warn(&self, msg: &str) {
        if !self.quiet {
            eprintln!("meshfilter: warning: {msg}");
        }
    }
}

/// Collects named durations and prints them with `-v`.
pub struct Timings {
    entries: Vec<(&'static str, Duration)>,
    last: Instant,
    enabled: bool,
}

impl Timings {
    /// Starts the clock.
    pub fn new(ui: &Ui) -> Self {
        Self {
            entries: Vec::new(),
            last: Instant::now(),
            enabled: ui.verbose,
        }
    }

    /// Records the time since the previous mark under `name`.
    pub fn mark(&mut self, name: &'static str) {
        let now = Instant::now();
        self.entries.push((name, now - self.last));
        self.last = now;
    }

    /// Prints the breakdown to stderr when verbose.
    pub fn report(&self) {
        if !self.enabled {
            return;
        }
        let total: Duration = self.entries.iter().map(|e| e.1).sum();
        eprintln!("timing:");
        for (name, d) in &self.entries {
            eprintln!("  {name:<16} {:>10.3} ms", d.as_secs_f64() * 1e3);
        }
        eprintln!("  {:<16} {:>10.3} ms", "total", total.as_secs_f64() * 1e3);
    }
}

/// Parses a `--format` value.
pub fn parse_format(name: Option<&str>) -> Result<Option<Format>> {
    match name {
        None => Ok(None),
        Some(n) => Format::from_name(n).map(Some).ok_or_else(|| {
            usage(format!(
                "unknown format {n:?} (expected obj, ply, off or stl)"
            ))
        }),
    }
}

/// True for the path `-`, which names standard input.
fn is_stdio(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Reads a mesh, printing the reader's warnings. `-` reads standard input
/// (the format must then be named).
pub fn load(ui: &Ui, path: &Path, format: Option<Format>) -> Result<MeshFile> {
    let file = if is_stdio(path) {
        let format = format.ok_or_else(|| {
            usage(
                "reading a mesh from standard input (-) needs --input-format \
                 obj|ply|off|stl|gltf|glb",
            )
        })?;
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin().lock(), &mut bytes)
            .context("could not read standard input")?;
        meshfilter_io::parse_mesh(&bytes, format)
            .map_err(|e| anyhow::anyhow!("standard input: {e}"))?
    } else if let Some(file) = ui.in_memory.and_then(|m| m.input(path)) {
        file
    } else {
        read_mesh_with(path, format, &crate::memory::read_limits(ui.max_memory))
            .map_err(name_format_flag)?
    };
    for w in &file.warnings {
        ui.warn(&format!("{}: {w}", path.display()));
    }
    Ok(file)
}

/// The library's "name the format" becomes the flag that names it: a
/// usage error (exit 2), as for an output's unknown extension.
fn name_format_flag(e: meshfilter_io::Error) -> anyhow::Error {
    match e.kind {
        meshfilter_io::ErrorKind::UnknownFormat(_) => usage(format!(
            "{}: {} (or name the format with --input-format)",
            e.path.display(),
            meshfilter_io::unsupported_extension(&e.path)
        )),
        _ => e.into(),
    }
}

/// Checked before any work, so that a long job never ends on an output it
/// cannot write: refuses to write over an input unless `--force` was
/// given, to standard output, onto a directory, or into a directory that
/// does not exist.
pub fn protect_inputs(output: &Path, inputs: &[&Path], force: bool) -> Result<()> {
    if is_stdio(output) {
        return Err(usage(
            "meshes are not written to standard output (-): give a file name for -o",
        ));
    }
    if output.is_dir() {
        return Err(usage(format!(
            "output {} is a directory: give a file name",
            output.display()
        )));
    }
    let parent = output.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(dir) = parent.filter(|d| !d.is_dir()) {
        anyhow::bail!(
            "cannot write {}: the directory {} does not exist",
            output.display(),
            dir.display()
        );
    }
    for input in inputs {
        if same_file(output, input) && !force {
            return Err(usage(format!(
                "output {} is the input file{}; pass --force to overwrite it",
                output.display(),
                if is_stdio(input) {
                    " (standard input reads it)"
                } else {
                    ""
                }
            )));
        }
    }
    // A folder without write permission (or a full, read-only disk) is
    // found now, not after the work.
    meshfilter_io::check_writable(output).map_err(|e| anyhow::anyhow!("cannot write {e}"))?;
    Ok(())
}

/// True when writing `output` would replace the file `input` is: the same
/// device and inode (hard links and symbolic links included), where `-`
/// is whatever file standard input was redirected from.
fn same_file(output: &Path, input: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    let Ok(out) = std::fs::metadata(output) else {
        return false;
    };
    let input = if is_stdio(input) {
        stdin_metadata()
    } else {
        std::fs::metadata(input).ok()
    };
    input.is_some_and(|i| i.dev() == out.dev() && i.ino() == out.ino())
}

/// The metadata of the file behind standard input (a redirected file, a
/// pipe or a terminal).
fn stdin_metadata() -> Option<std::fs::Metadata> {
    use std::os::fd::AsFd;
    let fd = std::io::stdin().as_fd().try_clone_to_owned().ok()?;
    std::fs::File::from(fd).metadata().ok()
}

/// Writes a mesh atomically. Standard output (`-`) is refused: the reports
/// go there, and a pipe cannot be written atomically.
pub fn save(path: &Path, mesh: &meshfilter::Mesh, options: &WriteOptions) -> Result<()> {
    stage(path, mesh, options)?
        .commit()
        .with_context(|| "could not write the result".to_string())
}

/// [`save`] up to the rename (`meshfilter_io::stage_mesh`): the caller
/// commits the file or drops it.
pub fn stage(
    path: &Path,
    mesh: &meshfilter::Mesh,
    options: &WriteOptions,
) -> Result<meshfilter_io::Staged> {
    if is_stdio(path) {
        return Err(usage(
            "meshes are not written to standard output (-): give a file name for -o",
        ));
    }
    meshfilter_io::stage_mesh(path, mesh, options)
        .with_context(|| "could not write the result".to_string())
}

/// Encodes an image as PNG and writes it atomically.
pub fn save_png(path: &Path, image: &meshfilter_render::Image) -> Result<()> {
    let bytes = encode_png(image)?;
    meshfilter_io::write_atomic(path, &bytes)
        .with_context(|| "could not write the image".to_string())
}

/// Encodes an RGB image as PNG.
pub fn encode_png(image: &meshfilter_render::Image) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, image.width as u32, image.height as u32);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().context("PNG encoding")?;
        writer
            .write_image_data(&image.bytes())
            .context("PNG encoding")?;
    }
    Ok(bytes)
}

/// A usage error unless `path` ends in `.ext` (any case).
pub fn require_extension(path: &Path, ext: &str, what: &str) -> Result<()> {
    let found = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if found.as_deref() == Some(ext) {
        Ok(())
    } else {
        Err(usage(format!(
            "{}: {what}: give a .{ext} file",
            path.display()
        )))
    }
}

/// `n` and the noun in its right number: "1 face", "3 faces".
pub fn count(n: usize, singular: &str, plural: &str) -> String {
    if n == 1 {
        format!("1 {singular}")
    } else {
        format!("{n} {plural}")
    }
}
