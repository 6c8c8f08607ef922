//! Command-line flags (clap derive). Help text is written once, here.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// Mesh filtering after G. Taubin's "Linear Anisotropic Mesh Filtering":
/// Laplacian and Taubin smoothing, face-normal filtering and integration.
#[derive(Debug, Parser)]
#[command(
    name = "meshfilter",
    version,
    about,
    long_about = "meshfilter smooths and denoises polygon meshes with the Laplacian-smoothing \
family of G. Taubin: isotropic and anisotropic Laplacian operators, FIR filters such as \
Taubin lambda|mu smoothing, face-normal filtering on the unit sphere and integration of the \
filtered normals back into vertex positions.\n\n\
Meshes are read and written as OBJ, PLY (ascii or binary), OFF or STL, chosen by file \
extension. Vertex and face order are always kept, so results can be compared with a ground \
truth by index. Outputs are written atomically, and an input file is never overwritten \
unless --force is given.\n\n\
Exit status: 0 on success, 1 on a runtime error (unreadable or malformed file, invalid \
mesh), 2 on a usage error (unknown flag, impossible parameter).",
    after_help = "Run `meshfilter <COMMAND> --help` for the options of one command."
)]
pub struct Cli {
    /// Print nothing but errors (no progress bars, no warnings).
    #[arg(short, long, global = true)]
    pub quiet: bool,
    /// Print a timing breakdown (load, topology, operator, steps, write) to stderr.
    #[arg(short, long, global = true)]
    pub verbose: bool,
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Report a mesh's size, topology and geometry.
    #[command(
        long_about = "Report a mesh's size, topology and geometry: vertex, face and edge counts; \
boundary, regular (two faces) and singular (three or more faces) edges; boundary loops; \
connected components; non-manifold vertices; inconsistently oriented edges; degenerate \
(zero-area) faces; the histogram of face degrees; the bounding box and the mean edge length.\n\n\
Components are the connected components of the vertex graph, counting only vertices used by \
a face; unreferenced vertices are reported separately as isolated vertices.",
        after_help = "Examples:\n  meshfilter info bunny.obj\n  meshfilter info scan.ply --json | jq .boundary_loops"
    )]
    Info(InfoArgs),
    /// Convert a mesh between OBJ, PLY, OFF and STL.
    #[command(
        long_about = "Convert a mesh between OBJ, PLY, OFF and STL, keeping vertex and face order. \
Coordinates are written so that they read back bit-identical, except binary STL, which stores \
32-bit floats. STL input is merged into shared vertices by exact position.",
        after_help = "Examples:\n  meshfilter convert bunny.obj bunny.ply            # binary PLY\n  meshfilter convert bunny.obj bunny.ply --ascii\n  meshfilter convert part.stl part.off"
    )]
    Convert(ConvertArgs),
    /// Write a built-in shape (torus, grid, icosphere, cube).
    #[command(
        long_about = "Write a built-in, deterministically generated shape: a torus of \
RESOLUTION x RESOLUTION/2 vertices, a flat RESOLUTION x RESOLUTION grid with one boundary loop, \
an icosphere subdivided RESOLUTION times (at most 9), or the cube as six quads.",
        after_help = "Examples:\n  meshfilter generate torus -o torus.obj\n  meshfilter generate icosphere --resolution 5 -o sphere.ply"
    )]
    Generate(GenerateArgs),
}

/// Built-in shapes.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Shape {
    /// Closed torus (genus 1).
    Torus,
    /// Flat square grid with a boundary.
    Grid,
    /// Subdivided icosahedron on the unit sphere.
    Icosphere,
    /// Cube made of six quads.
    Cube,
}

/// `meshfilter generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Which shape.
    #[arg(value_enum)]
    pub shape: Shape,
    /// Output file.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Resolution: vertices along the long side (torus, grid) or subdivision level (icosphere).
    #[arg(long, default_value_t = 64)]
    pub resolution: usize,
    #[command(flatten)]
    pub out: OutputOptions,
}

/// Input file options shared by commands that read a mesh.
#[derive(Debug, Args)]
pub struct InputFormat {
    /// Read the input as this format instead of guessing from its extension
    /// (obj, ply, off, stl).
    #[arg(long = "input-format", value_name = "FMT")]
    pub input_format: Option<String>,
}

/// Output options shared by commands that write a mesh.
#[derive(Debug, Args)]
pub struct OutputOptions {
    /// Write the output as this format instead of taking it from its extension.
    #[arg(long = "output-format", value_name = "FMT")]
    pub output_format: Option<String>,
    /// Write text (PLY, STL).
    #[arg(long, conflicts_with = "binary")]
    pub ascii: bool,
    /// Write binary (PLY, STL; the default for those formats).
    #[arg(long)]
    pub binary: bool,
    /// Allow the output to replace an input file.
    #[arg(long)]
    pub force: bool,
}

/// `meshfilter info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// The mesh file.
    pub mesh: PathBuf,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub input: InputFormat,
}

/// `meshfilter convert`.
#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// The mesh to read.
    pub input: PathBuf,
    /// The file to write.
    pub output: PathBuf,
    #[command(flatten)]
    pub input_format: InputFormat,
    #[command(flatten)]
    pub out: OutputOptions,
}
