//! The mesh a filter command works on: as read, and as the filters see it.
//!
//! A large mesh stored in an order with no locality (a scan, a merged
//! export) is renumbered along a space-filling curve before its topology is
//! built ([`meshfilter::mesh::reorder`]): every pass over it then reads memory
//! near the previous one, which makes `denoise` about 3× faster on such
//! files (`smooth`, a few passes only, about 10 %). Everything the user sees stays in the input's
//! order: indices read from files (`--fix`, `--creases`, `--fix-faces`),
//! per-face normals read from files, and every output. The functions here
//! are the only crossings between the two numberings.
//!
//! This is also the one place that owns a command's files: output checks
//! before any work ([`open_files`], [`require_known_format`]), the write
//! options from the output flags, and writing the result ([`Job::save`]).

use crate::args::{FileArgs, InputFormat, OutputOptions};
use crate::memory::Cost;
use crate::ui::{Timings, Ui};
use anyhow::{Context, Result};
use meshfilter::mesh::renumbered::Renumbered;
use meshfilter::mesh::reorder::Reordering;
use meshfilter::{Mesh, Topology};
use meshfilter_io::{Encoding, Format, Layout, MeshFile, WriteOptions};
use std::path::Path;

/// A filter command's mesh and its topology (see the module docs).
pub(crate) struct Job {
    /// The mesh as read (its vertex and face order is the output's) and,
    /// when its order has no locality, renumbered for the filters.
    meshes: Renumbered,
    /// The input's own contents, when it holds more than the mesh.
    layout: Option<Layout>,
    /// What a PLY input holds that is not written back.
    skipped: Vec<String>,
    /// The topology of [`Job::mesh`].
    pub topology: Topology,
}

impl Job {
    /// Renumbers `input` when that pays (and `reorder` allows it), then
    /// builds the topology; marks `reorder` (when done) and `topology`.
    /// Opens a filter command's files ([`open`]), then renumbers and
    /// builds the topology as [`Job::new`] does; marks `load` too.
    pub fn open(
        ui: &Ui,
        t: &mut Timings,
        files: &FileArgs,
        reorder: bool,
        cost: Cost,
    ) -> Result<(Self, WriteOptions<'static>)> {
        let (file, options) = open(ui, files)?;
        t.mark("load");
        Ok((Self::new(ui, t, file, reorder, cost)?, options))
    }

    /// [`Job::open`] for a job that writes nothing (`denoise --plan`): the
    /// input alone is read and checked.
    pub fn open_input(
        ui: &Ui,
        t: &mut Timings,
        files: &FileArgs,
        reorder: bool,
        cost: Cost,
    ) -> Result<Self> {
        let format = crate::ui::parse_format(files.input_format.input_format.as_deref())?;
        let file = crate::ui::load(ui, &files.input, format)?;
        require_faces(&files.input, &file.mesh)?;
        t.mark("load");
        Self::new(ui, t, file, reorder, cost)
    }

    /// Refuses a mesh whose estimated memory for the job (`cost`) exceeds
    /// the limit ([`crate::memory::check`]) before any of the job's own
    /// allocations.
    pub fn new(
        ui: &Ui,
        t: &mut Timings,
        file: MeshFile,
        reorder: bool,
        cost: Cost,
    ) -> Result<Self> {
        crate::memory::check(ui.max_memory, &file.mesh, cost)?;
        let meshes = match reorder {
            true => Renumbered::for_locality(file.mesh),
            false => Renumbered::as_is(file.mesh),
        };
        if meshes.order().is_some() {
            t.mark("reorder");
            if ui.verbose {
                eprintln!(
                    "meshfilter: the vertex order has no locality: filtering in a spatial order \
                     (results are written in the input's order)"
                );
            }
        }
        let topology = Topology::new(meshes.mesh());
        t.mark("topology");
        Ok(Self {
            meshes,
            layout: file.layout,
            skipped: file.skipped,
            topology,
        })
    }

    /// Warns that what a PLY input holds beyond the mesh is not written.
    pub fn warn_dropped(&self, ui: &Ui, input: &Path, output: &Path) {
        warn_dropped(ui, input, output, &self.skipped);
    }

    /// `options` for writing a result to `output`: a result in the
    /// input's format is written in the input's layout when it has one
    /// (an OBJ's texture coordinates, normals, groups and materials, a
    /// binary PLY's vertex colours and other properties and elements kept;
    /// only the coordinates replaced). Warns about what cannot be kept:
    /// stale vertex normals, or all of it when the output is in another
    /// format (or ascii PLY).
    fn write_options<'a>(
        &'a self,
        ui: &Ui,
        input: &Path,
        output: &Path,
        options: &WriteOptions<'a>,
    ) -> WriteOptions<'a> {
        let format = options.format.or_else(|| Format::from_path(output));
        let usable = self
            .layout
            .as_ref()
            .filter(|l| l.usable_for(format, options.encoding));
        let Some(layout) = usable else {
            warn_dropped(ui, input, output, &self.skipped);
            if let Some(Layout::Obj(_)) = self.layout {
                ui.warn(&format!(
                    "{}: its texture coordinates, normals, groups and materials are not written to {}: use an .obj output to keep them",
                    input.display(),
                    output.display()
                ));
            }
            if let Some(Layout::Gltf(l)) = &self.layout {
                ui.warn(&format!(
                    "{}: its scene, nodes, materials and other attributes are not written to {}: use a .{} output to keep them",
                    input.display(),
                    output.display(),
                    if l.is_binary() { "glb" } else { "gltf" }
                ));
            }
            return options.clone();
        };
        if layout.has_vertex_normals() {
            ui.warn(&format!(
                "{}: its vertex normals are written unchanged and no longer match the moved vertices",
                input.display()
            ));
        }
        options.clone().with_layout(layout)
    }

    /// The mesh as read.
    pub fn input(&self) -> &Mesh {
        self.meshes.input()
    }

    /// The mesh the filters run on.
    pub fn mesh(&self) -> &Mesh {
        self.meshes.mesh()
    }

    fn order(&self) -> Option<&Reordering> {
        self.meshes.order()
    }

    /// Input vertex indices as indices of [`Job::mesh`].
    pub fn vertex_ids(&self, ids: Vec<usize>) -> Vec<usize> {
        self.meshes.vertex_ids(ids)
    }

    /// Input face indices as indices of [`Job::mesh`].
    pub fn face_ids(&self, ids: Vec<usize>) -> Vec<usize> {
        self.meshes.face_ids(ids)
    }

    /// Per-face values in the input's order, in the order of [`Job::mesh`].
    pub fn face_values_in<T: Copy + Send + Sync>(&self, values: Vec<T>) -> Vec<T> {
        self.meshes.faces_in(values)
    }

    /// Per-face values of [`Job::mesh`] in the input's order.
    pub fn face_values_out<T: Copy + Send + Sync>(&self, values: Vec<T>) -> Vec<T> {
        self.meshes.faces_out(values)
    }

    /// Writes the input mesh with the positions computed on [`Job::mesh`]
    /// (by `what`, for the message if they make an invalid mesh) to
    /// `output`, in the input's layout when it has one
    /// ([`Job::write_options`]), and prints the change report, computed
    /// while the file is written (and put in place only once the report
    /// shows no collapse). Marks `input order` (when renumbered) and
    /// `summary and write` in `t`.
    pub fn save(
        &self,
        ui: &Ui,
        t: &mut Timings,
        (input, output): (&Path, &Path),
        positions: Vec<glam::DVec3>,
        options: &WriteOptions,
        what: &str,
    ) -> Result<()> {
        // The renumbered positions are kept for the summary when the result
        // goes out in the input's order.
        let (renumbered, positions) = match self.order() {
            Some(o) => {
                let p = o.vertices_to_input(&positions);
                t.mark("input order");
                (Some(positions), p)
            }
            None => (None, positions),
        };
        if let Some(memory) = ui.in_memory {
            let after = renumbered.as_deref().unwrap_or(&positions);
            let change = meshfilter::measure::metrics::change(self.mesh(), &self.topology, after);
            if positions.iter().any(|p| !p.is_finite()) {
                anyhow::bail!("{what} produced an invalid mesh: non-finite coordinates");
            }
            memory.set_output(positions, change);
            return Ok(());
        }
        let result = self
            .input()
            .with_positions(positions)
            .with_context(|| format!("{what} produced an invalid mesh"))?;
        let after = renumbered.as_deref().unwrap_or(result.positions());
        let write_options = self.write_options(ui, input, output, options);
        // The file is encoded, written and synced under a temporary name
        // while the change is measured; a collapsed result then does not
        // replace the output unless asked for (it would replace a good file
        // with a flat one). Both halves run on rayon's pool (a thread of our
        // own waiting for the pool, from a worker of a one-thread pool, would
        // wait for itself): on two threads the sync waits on one while the
        // other measures; on one they run in turn.
        let (change, staged) = rayon::join(
            || meshfilter::measure::metrics::change(self.mesh(), &self.topology, after),
            || crate::ui::stage(output, &result, &write_options),
        );
        // Noise is meant to roughen, not judged.
        let collapse = match what {
            "noise" => Vec::new(),
            _ => change.collapse_signs(self.mesh().face_count()),
        };
        if !collapse.is_empty() && !ui.allow_collapse {
            anyhow::bail!(
                "{what} collapsed the mesh ({}); nothing written to {}: {} (--allow-collapse \
                 writes it anyway)",
                collapse.join(", "),
                output.display(),
                collapse_remedy(what)
            );
        }
        staged?
            .commit()
            .with_context(|| "could not write the result".to_string())?;
        t.mark("summary and write");
        report_change(ui, &change, self.mesh(), what);
        if !collapse.is_empty() {
            ui.warn(&format!(
                "{what} collapsed the mesh ({}), written as --allow-collapse asked",
                collapse.join(", ")
            ));
        }
        Ok(())
    }

    /// A library error fit to show: when the mesh was renumbered, a node
    /// index (of the renumbered mesh, a vertex or a face) is left out
    /// rather than shown in the wrong numbering.
    pub fn error(&self, e: meshfilter::Error) -> meshfilter::Error {
        match e {
            meshfilter::Error::NonFiniteNode { .. } if self.order().is_some() => {
                meshfilter::Error::Numerical(
                    "the signal became non-finite; the schedule is unstable for this operator"
                        .into(),
                )
            }
            e => e,
        }
    }
}

/// What to try instead of a collapsing run of `what`.
fn collapse_remedy(what: &str) -> &'static str {
    match what {
        "smoothing" => {
            "use fewer or smaller steps, or a filter that shrinks less (--filter taubin or sinc); \
             a mesh this coarse may have no shape the filter keeps"
        }
        w if w.starts_with("denoising") => {
            "check the input with `meshfilter info` (duplicated or non-manifold faces), or try \
             --preset organic"
        }
        _ => "check the normals and the input with `meshfilter info`",
    }
}

/// The one-line summary of what a filter did (standard output, unless
/// `-q`) and the warnings that must not go unnoticed: flipped faces, a
/// collapsed mesh, a result far outside the input's bounding box.
fn report_change(ui: &Ui, c: &meshfilter::measure::metrics::Change, mesh: &Mesh, what: &str) {
    if ui.quiet {
        return;
    }
    let vertices = mesh.vertex_count();
    let volume = c
        .volume_change
        .map_or(String::new(), |v| format!("; volume {:+.3} %", 100.0 * v));
    println!(
        "{what}: {} of {vertices} vertices moved, at most {:.3} mean edge lengths; {} flipped{volume}",
        c.moved,
        c.max_displacement,
        crate::ui::count(c.flipped_faces, "face", "faces")
    );
    if what == "noise" {
        // Noise is meant to roughen: the summary says what it did, no
        // warning suggests filter settings.
        return;
    }
    if c.flipped_faces > 0 {
        // denoise repairs faces turned against their filtered normals
        // unless told not to (--allow-flips); these are judged against the
        // (noisy) input instead.
        let remedy = match what {
            w if w.starts_with("denoising") => {
                "faces turned against their filtered normals are repaired unless --allow-flips is \
                 given, so on a noisy input these are mostly faces the noise had turned over"
            }
            "smoothing" => "fewer or smaller steps, or --boundary fixed, may avoid it",
            _ => "fewer or smaller steps, --boundary fixed, or --integrate solve may avoid it",
        };
        let message = format!(
            "{what} flipped {} (their normal turned by more than 90°), typically slivers on a thin \
             rim or a sharp fold: {remedy}",
            crate::ui::count(c.flipped_faces, "face", "faces")
        );
        // denoise has already repaired what it could (the count is in the
        // summary line): the details are for -v.
        if what.starts_with("denoising") {
            ui.detail(&message);
        } else {
            ui.warn(&message);
        }
    }
    if c.escape > 1.0 {
        ui.warn(&format!(
            "the result reaches {:.1} bounding-box diagonals outside the input's box: the filter is \
             unstable for this mesh (check |f(k)| with `meshfilter spectrum`)",
            c.escape
        ));
    }
}

/// Warns that the PLY properties and elements in `skipped` (see
/// [`MeshFile::skipped`]) are not written to `output`.
pub(crate) fn warn_dropped(ui: &Ui, input: &Path, output: &Path, skipped: &[String]) {
    if !skipped.is_empty() {
        ui.warn(&format!(
            "{}: not written to {}: {} (meshfilter keeps positions, faces and, from `normals`, face normals)",
            input.display(),
            output.display(),
            skipped.join(", ")
        ));
    }
}

/// Builds write options from the shared output flags.
pub(crate) fn write_options(out: &OutputOptions) -> Result<WriteOptions<'static>> {
    let mut options = WriteOptions::default().with_encoding(if out.ascii {
        Encoding::Ascii
    } else if out.binary {
        Encoding::Binary
    } else {
        Encoding::Default
    });
    options.format = crate::ui::parse_format(out.output_format.as_deref())?;
    Ok(options)
}

/// A usage error, before any work, when the output's format is neither
/// given nor told by its extension.
pub(crate) fn require_known_format(output: &Path, options: &WriteOptions) -> Result<()> {
    if options.format.is_none() && Format::from_path(output).is_none() {
        return Err(crate::ui::usage(format!(
            "{}: {} (or name the format with --output-format)",
            output.display(),
            meshfilter_io::unsupported_extension(output)
        )));
    }
    Ok(())
}

/// The start of every filter command: checks the output flags and that the
/// output does not overwrite the input (unless `--force`), then loads the
/// input. Returns the loaded file and the options to write the result with.
pub(crate) fn open_files(
    ui: &Ui,
    input: &Path,
    input_format: &InputFormat,
    output: &Path,
    out: &OutputOptions,
) -> Result<(MeshFile, WriteOptions<'static>)> {
    let options = write_options(out)?;
    crate::ui::protect_inputs(output, &[input], out.force)?;
    require_known_format(output, &options)?;
    let format = crate::ui::parse_format(input_format.input_format.as_deref())?;
    let file = crate::ui::load(ui, input, format)?;
    require_faces(input, &file.mesh)?;
    Ok((file, options))
}

/// Refuses a mesh without faces (a point cloud): every filter works on a
/// surface's faces or edges, so running would change nothing and say
/// nothing.
pub(crate) fn require_faces(input: &Path, mesh: &Mesh) -> Result<()> {
    if mesh.face_count() == 0 {
        anyhow::bail!(
            "{}: no faces: meshfilter filters surfaces, and this file holds {} points and no face \
             (a point cloud; reconstruct a surface first)",
            input.display(),
            mesh.vertex_count()
        );
    }
    Ok(())
}

/// Refuses an output that would replace one of a command's other input
/// files (`--fix`, `--creases`, `--fix-faces`; `None` and the word
/// `boundary` are skipped), as for the mesh itself ([`open_files`]).
pub(crate) fn protect_other_inputs(files: &FileArgs, others: &[Option<&Path>]) -> Result<()> {
    let others: Vec<&Path> = others
        .iter()
        .flatten()
        .copied()
        .filter(|p| p.as_os_str() != "boundary")
        .collect();
    crate::ui::protect_inputs(&files.output, &others, files.out.force)
}

/// [`open_files`] for the files of a [`FileArgs`].
pub(crate) fn open(ui: &Ui, files: &FileArgs) -> Result<(MeshFile, WriteOptions<'static>)> {
    open_files(
        ui,
        &files.input,
        &files.input_format,
        &files.output,
        &files.out,
    )
}

/// The tiles `--tiles` or `--memory` ask for on `mesh` for a job of
/// `cost` (`None`: in one piece).
pub(crate) fn tile_count(
    t: &crate::args::TileOptions,
    mesh: &Mesh,
    cost: Cost,
) -> Result<Option<u64>> {
    Ok(match (t.tiles, t.memory) {
        (Some(n), _) => Some(u64::from(n)),
        (None, Some(budget)) => crate::memory::tiles_within(budget, mesh, cost)?,
        (None, None) => None,
    })
}
