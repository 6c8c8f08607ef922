//! The flags of the other commands: `studio`, `batch`, `integrate`,
//! `compare`, `noise`, `dual`, `subdivide`, `render`, `demo`, `spectrum`,
//! `generate`, `info` and `convert`.

use super::filters::{
    CreaseOptions, DenoiseBoundaryArg, FilterOptions, IntegrateArg, OperatorOptions, SolverArg,
};
use super::{FileArgs, InputFormat, OutputOptions};
use clap::Args;
use std::path::PathBuf;

/// `meshfilter studio`.
#[derive(Debug, Args)]
pub struct StudioArgs {
    /// The mesh to load [default: the built-in demo surface].
    pub mesh: Option<PathBuf>,
    /// The port to listen on (127.0.0.1 only); fails if it is taken
    /// [default: a free port].
    #[arg(long)]
    pub port: Option<u16>,
    /// Print the URL without opening a browser.
    #[arg(long = "no-open")]
    pub no_open: bool,
    /// The folder saved files go to.
    #[arg(long = "save-dir", value_name = "DIR", default_value = ".")]
    pub save_dir: PathBuf,
    /// The largest mesh file the page may upload (e.g. 64M, 1G).
    #[arg(long = "max-upload", value_name = "SIZE", value_parser = crate::memory::parse_size, default_value = "256M")]
    pub max_upload: u64,
    /// Read MESH in this format (obj, ply, off, stl) whatever its extension.
    #[arg(long = "input-format", value_name = "FMT")]
    pub input_format: Option<String>,
    /// A run's time budget in seconds: a run still computing then stops
    /// with an error (a newer change on the page stops it at once).
    #[arg(long = "time-limit", value_name = "SECONDS", default_value_t = 300.0, value_parser = positive_seconds)]
    pub time_limit: f64,
}

/// A time limit: positive and at most a day.
fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s > 0.0 && s <= 86_400.0 => Ok(s),
        _ => Err(format!(
            "{text:?}: expected seconds, more than 0 and at most 86400"
        )),
    }
}

/// `meshfilter batch`.
#[derive(Debug, Args)]
pub struct BatchArgs {
    /// Input files, folders or file-name patterns (* and ?).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The folder the results are written to (created when missing).
    #[arg(short, long, value_name = "OUTDIR")]
    pub output: PathBuf,
    /// The command to run on every file.
    #[arg(long, value_enum, default_value_t = BatchOp::Denoise)]
    pub op: BatchOp,
    /// Files processed at the same time [default: the number of cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Replace existing outputs (without it, an existing output is an error
    /// before any work).
    #[arg(long)]
    pub force: bool,
    /// Mirror the input files' folders (relative to the folder holding them
    /// all) in OUTDIR, so that inputs of the same name in different folders
    /// keep one output each.
    #[arg(long = "keep-tree")]
    pub keep_tree: bool,
    /// The command's own flags, after `--` (as `meshfilter OP --help` lists them).
    #[arg(last = true, value_name = "FLAGS")]
    pub flags: Vec<String>,
}

/// The commands `batch` can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BatchOp {
    /// `meshfilter smooth`.
    Smooth,
    /// `meshfilter denoise`.
    Denoise,
    /// `meshfilter normals` (outputs are .ply).
    Normals,
    /// `meshfilter noise`.
    Noise,
    /// `meshfilter integrate` (the normals stored in each input PLY).
    Integrate,
}

/// `meshfilter integrate`.
#[derive(Debug, Args)]
pub struct IntegrateArgs {
    /// Per-face normals: a PLY with face properties nx ny nz for the input's faces, as written by
    /// `meshfilter normals` [default: the normals stored in INPUT, if it is such a PLY].
    #[arg(long, value_name = "FILE")]
    pub normals: Option<PathBuf>,
    /// Per-vertex normals instead (paper section 12): a PLY with vertex properties nx ny nz for
    /// the input's vertices, or `input` for the input's own (a PLY's). Integrated through the
    /// dual mesh and recovered by dual mesh resampling.
    #[arg(
        long = "vertex-normals",
        value_name = "FILE|input",
        conflicts_with = "normals"
    )]
    pub vertex_normals: Option<PathBuf>,
    /// How to integrate.
    #[arg(long, value_enum, default_value_t = IntegrateArg::Solve)]
    pub integrate: IntegrateArg,
    /// Fidelity epsilon of --integrate solve (dimensionless, >= 0) [default: 0.3].
    #[arg(long, allow_hyphen_values = true)]
    pub fidelity: Option<f64>,
    /// Linear solver of --integrate solve.
    #[arg(long, value_enum)]
    pub solver: Option<SolverArg>,
    /// Rigidity eta of --integrate solve (>= 0): weight of keeping each face's own edges, turned
    /// to follow its new normal [default: 0.01 with --fidelity 0, else 0].
    #[arg(long, allow_hyphen_values = true)]
    pub rigidity: Option<f64>,
    /// Number of steps of --integrate steps [default: 10; at most 100000].
    #[arg(
        short = 'n',
        long,
        visible_alias = "iterations",
        allow_hyphen_values = true
    )]
    pub steps: Option<usize>,
    /// Step size of --integrate steps [default: 0.5].
    #[arg(short, long, allow_hyphen_values = true)]
    pub lambda: Option<f64>,
    /// Vertices that must not move: a text file of 0-based indices (one per line), or a
    /// mesh file (OBJ/PLY/OFF/STL) whose vertices are matched by position.
    #[arg(long, value_name = "FILE")]
    pub fix: Option<PathBuf>,
    /// Boundary handling on open meshes.
    #[arg(long, value_enum, default_value_t = DenoiseBoundaryArg::Fixed)]
    pub boundary: DenoiseBoundaryArg,
    #[command(flatten)]
    pub files: FileArgs,
}

/// `meshfilter compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The filtered mesh.
    pub result: PathBuf,
    /// The ground truth (same vertex and face counts).
    pub truth: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Noise directions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NoiseDirectionArg {
    /// Along the vertex normal.
    Normal,
    /// Independent noise on each coordinate.
    Random,
}

/// `meshfilter noise`.
#[derive(Debug, Args)]
pub struct NoiseArgs {
    /// Standard deviation, in units of the mean edge length.
    #[arg(long, allow_hyphen_values = true)]
    pub sigma: f64,
    /// Direction of the displacements.
    #[arg(long, value_enum, default_value_t = NoiseDirectionArg::Normal)]
    pub direction: NoiseDirectionArg,
    /// Move only this fraction of the vertices (impulsive noise), in (0, 1].
    #[arg(long, allow_hyphen_values = true)]
    pub impulsive: Option<f64>,
    /// Seed of the random numbers.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub files: FileArgs,
}

/// `meshfilter dual`.
#[derive(Debug, Args)]
pub struct DualArgs {
    #[command(flatten)]
    pub files: FileArgs,
}

/// `meshfilter subdivide`.
#[derive(Debug, Args)]
pub struct SubdivideArgs {
    /// Number of levels (each multiplies the face count by 4 for triangles).
    #[arg(long, default_value_t = 1)]
    pub levels: usize,
    #[command(flatten)]
    pub creases: CreaseOptions,
    /// Vertices to carry as fixed: a text file of 0-based indices, or a mesh file whose vertices
    /// are matched by position (as --fix of the filter commands).
    #[arg(long, value_name = "FILE")]
    pub fix: Option<PathBuf>,
    /// Write the carried crease edges here (pairs of vertex indices of the output, as --creases
    /// reads them).
    #[arg(long = "write-creases", value_name = "FILE")]
    pub write_creases: Option<PathBuf>,
    /// Write the carried fixed vertices here (indices of the output, as --fix reads them).
    #[arg(long = "write-fix", value_name = "FILE")]
    pub write_fix: Option<PathBuf>,
    #[command(flatten)]
    pub files: FileArgs,
}

/// Named views of `render`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ViewArg {
    /// Looking along -z.
    Front,
    /// Looking along -x.
    Side,
    /// Looking down -y.
    Top,
    /// From (1, 1, 1).
    Iso,
}

/// Face colourings of `render`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorByArg {
    /// Plain grey.
    None,
    /// Angle between the face normal and the truth's (needs --truth).
    Error,
}

/// Framing of `render` panels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FrameArg {
    /// Shared when all meshes have the same vertex count (before/after), else each.
    Auto,
    /// One camera framing for all panels.
    Shared,
    /// Each panel framed on its own mesh.
    Each,
}

/// `meshfilter render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The meshes, one panel each, left to right.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The PNG to write.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Comma-separated panel titles [default: the file names].
    #[arg(long, value_delimiter = ',')]
    pub titles: Option<Vec<String>>,
    /// Size of one panel, WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512")]
    pub size: String,
    /// Named camera direction.
    #[arg(long, value_enum, default_value_t = ViewArg::Iso)]
    pub view: ViewArg,
    /// Camera azimuth in degrees (overrides --view, with --elevation).
    #[arg(long, allow_hyphen_values = true)]
    pub azimuth: Option<f64>,
    /// Camera elevation in degrees (overrides --view, with --azimuth).
    #[arg(long, allow_hyphen_values = true)]
    pub elevation: Option<f64>,
    /// Draw every edge.
    #[arg(long)]
    pub edges: bool,
    /// Framing of the panels.
    #[arg(long, value_enum, default_value_t = FrameArg::Auto)]
    pub frame: FrameArg,
    /// Mark these vertices in red: 0-based indices, one per line, or a mesh file whose
    /// vertices are matched by position.
    #[arg(long, value_name = "FILE")]
    pub fix: Option<PathBuf>,
    /// Colour these faces blue: a file of 0-based face indices, or 'boundary'.
    #[arg(long = "fix-faces", value_name = "FILE|boundary")]
    pub fix_faces: Option<String>,
    /// Draw edges with a dihedral angle above DEG degrees in orange.
    #[arg(long = "crease-angle", value_name = "DEG", allow_hyphen_values = true)]
    pub crease_angle: Option<f64>,
    /// Face colouring.
    #[arg(long = "color-by", value_enum, default_value_t = ColorByArg::None)]
    pub color_by: ColorByArg,
    /// Ground truth for --color-by error (same faces as every input).
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Angle in degrees shown as the top of the colour scale.
    #[arg(long = "error-max", default_value_t = 30.0, allow_hyphen_values = true)]
    pub error_max: f64,
    /// Allow the output to replace an input file.
    #[arg(long)]
    pub force: bool,
}

/// `meshfilter demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Folder for the meshes, demo.png and metrics.json (created if needed).
    #[arg(short, long, default_value = "meshfilter-demo")]
    pub output: PathBuf,
    /// Size of one panel of demo.png, in pixels.
    #[arg(long, default_value_t = 360)]
    pub panel_size: usize,
    /// Reproduce one of the paper's figures instead (1, 2, 10 or 11): figureN.png and
    /// figureN.json in the folder.
    #[arg(long, value_name = "N")]
    pub figure: Option<u32>,
}

/// Operators of `spectrum`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SpectrumOperatorArg {
    /// The isotropic Laplacian of --weights.
    Isotropic,
    /// The anisotropic Laplacian from the mesh's face normals (3V x 3V).
    Anisotropic,
}

/// `meshfilter spectrum`.
#[derive(Debug, Args)]
pub struct SpectrumArgs {
    /// The mesh.
    pub input: PathBuf,
    /// Which operator.
    #[arg(long, value_enum, default_value_t = SpectrumOperatorArg::Isotropic)]
    pub operator: SpectrumOperatorArg,
    /// Number of eigenvalues by Lanczos [default: all (dense) up to 6000 free vertices, else 20;
    /// at most 10000].
    #[arg(long)]
    pub modes: Option<usize>,
    /// With Lanczos, the highest eigenvalues instead of the lowest.
    #[arg(long)]
    pub highest: bool,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Draw the spectrum, transfer function and band energies into this SVG or PNG file.
    #[arg(long, value_name = "FILE.svg|FILE.png")]
    pub plot: Option<PathBuf>,
    /// Integrability of a face-normal field: the mesh's own (no value) or from a PLY with per-face normals.
    #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = "")]
    pub normals: Option<String>,
    #[command(flatten)]
    pub filter: FilterOptions,
    #[command(flatten)]
    pub operator_options: OperatorOptions,
    /// Allow the plot to replace an input file.
    #[arg(long)]
    pub force: bool,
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
    /// The file to write (or -o FILE, as every other command takes it).
    #[arg(
        value_name = "OUTPUT",
        required_unless_present = "output_flag",
        conflicts_with = "output_flag"
    )]
    pub output: Option<PathBuf>,
    /// The file to write, as with the other commands.
    #[arg(
        short = 'o',
        long = "output",
        id = "output_flag",
        value_name = "OUTPUT"
    )]
    pub output_flag: Option<PathBuf>,
    #[command(flatten)]
    pub input_format: InputFormat,
    #[command(flatten)]
    pub out: OutputOptions,
}
