//! The flags of the filtering commands: `smooth`, `normals` and `denoise`
//! (the filters, the operators, the normal and vertex phases, the presets).

use super::{FileArgs, PlannedFileArgs};
use clap::Args;
use std::path::PathBuf;

/// A `denoise` flag's help: the library's line for its knob, with its
/// default in each preset ([`meshfilter::denoise::knob_help`]), the one
/// text the CLI, Python and the studio show.
fn knob_help(knob: &str) -> String {
    let text = meshfilter::denoise::knob_help(knob, super::flag);
    let mut chars = text.chars();
    chars
        .next()
        .map(|c| c.to_uppercase().chain(chars).collect())
        .unwrap_or_default()
}

/// Edge weights of the isotropic Laplacian.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum WeightsArg {
    /// 1 / valence.
    Uniform,
    /// 1 / edge length (Fujiwara).
    Fujiwara,
    /// Cotangent weights (Desbrun et al.), negative ones clamped to 0.
    Cotan,
}

/// Filter families.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FilterArg {
    /// Repeated steps of one lambda.
    Laplacian,
    /// Alternating lambda and mu.
    Taubin,
    /// Windowed-sinc low-pass (Chebyshev form).
    Sinc,
    /// The step sizes given with --lambdas.
    List,
}

/// Windows of the windowed-sinc filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum WindowArg {
    /// Hamming window.
    Hamming,
    /// Hanning window.
    Hanning,
    /// Blackman window.
    Blackman,
    /// Nuttall window (VTK's default).
    Nuttall,
}

/// Boundary handling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BoundaryArg {
    /// Boundary vertices use all their neighbours.
    Free,
    /// Boundary vertices do not move.
    Fixed,
    /// Boundary Laplacians are projected on the vertex normal (paper section 6).
    Project,
    /// Boundary vertices are smoothed along the boundary only; corners are fixed.
    Curve,
}

/// The filter options shared by `smooth` and `spectrum`.
#[derive(Debug, Args, Clone)]
pub struct FilterOptions {
    /// Filter family.
    #[arg(short, long, value_enum, default_value_t = FilterArg::Taubin)]
    pub filter: FilterArg,
    /// Step size lambda (laplacian: 0 < lambda <= 1; taubin: lambda > 0) [default: 0.6307].
    #[arg(short, long, allow_hyphen_values = true)]
    pub lambda: Option<f64>,
    /// Taubin's mu (< -lambda) [default: -0.6732, or from --pass-band].
    #[arg(long, allow_hyphen_values = true)]
    pub mu: Option<f64>,
    /// Pass-band frequency k_PB: taubin (mu = 1/(k_PB - 1/lambda)) or sinc [sinc default: 0.1].
    #[arg(long = "pass-band", value_name = "K_PB")]
    pub pass_band: Option<f64>,
    /// Window of the sinc filter [default: nuttall].
    #[arg(long, value_enum)]
    pub window: Option<WindowArg>,
    /// Number of single Laplacian steps [default: 10; sinc: 20; at most 100000]
    /// (--iterations, as MeshLab calls them).
    #[arg(
        short = 'n',
        long,
        visible_alias = "iterations",
        allow_hyphen_values = true
    )]
    pub steps: Option<usize>,
    /// Comma-separated step sizes for --filter list, e.g. 0.5,-0.53,0.5,-0.53.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "L1,L2,..."
    )]
    pub lambdas: Option<Vec<f64>>,
}

/// The operator options shared by `smooth` and `spectrum`.
#[derive(Debug, Args, Clone)]
pub struct OperatorOptions {
    /// Edge weights of the Laplacian.
    #[arg(short, long, value_enum, default_value_t = WeightsArg::Uniform)]
    pub weights: WeightsArg,
    /// Recompute the weights from the current positions during smoothing.
    #[arg(long)]
    pub nonlinear: bool,
    /// With --nonlinear, recompute the weights every N steps [default: 1].
    #[arg(long = "refresh-every", value_name = "N")]
    pub refresh_every: Option<usize>,
    /// What boundary vertices do (denoise and integrate fix them by default).
    #[arg(long, value_enum, default_value_t = BoundaryArg::Free)]
    pub boundary: BoundaryArg,
    /// Vertices that must not move: a text file of 0-based indices (one per line, '#'
    /// comments), or a mesh file (OBJ/PLY/OFF/STL, e.g. a selection saved from MeshLab)
    /// whose vertices are matched by position.
    #[arg(long, value_name = "FILE")]
    pub fix: Option<PathBuf>,
    #[command(flatten)]
    pub creases: CreaseOptions,
}

/// `meshfilter smooth`.
#[derive(Debug, Args)]
pub struct SmoothArgs {
    #[command(flatten)]
    pub filter: FilterOptions,
    #[command(flatten)]
    pub operator: OperatorOptions,
    #[command(flatten)]
    pub tiling: TileOptions,
    #[command(flatten)]
    pub files: FileArgs,
}

/// Running a filter in tiles (`smooth`, `normals`, `denoise`).
#[derive(Debug, Args)]
pub struct TileOptions {
    /// Run the filter in N tiles, one at a time: the same result, bit for bit, with the filter's
    /// working memory that of one tile (each tile carries a halo as deep as the filter reads).
    /// Every smooth filter, every normals schedule and weight mode (each tile once), and every
    /// denoise preset: organic, fig1 and bilateral run each tile
    /// once; guided filtering (cad, auto when it keeps cad) runs the tiles once per round, the
    /// tiles exchanging their positions after each (slower than in one piece). Not the exact
    /// solve
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100_000), help_heading = "Tiles")]
    pub tiles: Option<u32>,
    /// Run in tiles when the in-memory run's estimate exceeds SIZE (512M, 8G; binary units): as
    /// many tiles as that takes, judged from the estimate
    #[arg(long, value_name = "SIZE", value_parser = crate::memory::parse_size, help_heading = "Tiles")]
    pub memory: Option<u64>,
}

/// Filters of face normals on the sphere (product form only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NormalFilterArg {
    /// Repeated steps of one lambda.
    Laplacian,
    /// Alternating lambda and mu.
    Taubin,
    /// The step sizes given with --normal-lambdas or --vertex-lambdas (the
    /// flag of the same phase).
    List,
}

/// Dual-graph weights.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NormalWeightsArg {
    /// 1 / number of neighbours (the paper's).
    Uniform,
    /// Proportional to the neighbour's area.
    Area,
    /// Bilateral (Zheng et al. 2011), recomputed every step.
    Bilateral,
    /// Guided (Zhang et al. 2015): bilateral on the guidance normals of the most consistent
    /// patches, recomputed every step.
    Guided,
}

/// Face neighbourhoods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NeighboursArg {
    /// Faces sharing an edge (the dual graph).
    Edge,
    /// Faces sharing a vertex.
    Vertex,
    /// Faces whose centroids lie within --radius (guided filtering's geometric neighbourhood).
    Radius,
}

/// The normal-filtering options shared by `normals` and `denoise`.
#[derive(Debug, Args, Clone)]
pub struct NormalOptions {
    #[arg(long = "normal-filter", value_enum)]
    #[arg(help = knob_help("normal_filter"))]
    pub normal_filter: Option<NormalFilterArg>,
    #[arg(long = "normal-steps", allow_hyphen_values = true)]
    #[arg(help = knob_help("normal_steps"))]
    pub normal_steps: Option<usize>,
    #[arg(long = "normal-lambda", allow_hyphen_values = true)]
    #[arg(help = knob_help("normal_lambda"))]
    pub normal_lambda: Option<f64>,
    #[arg(long = "normal-mu", allow_hyphen_values = true)]
    #[arg(help = knob_help("normal_mu"))]
    pub normal_mu: Option<f64>,
    #[arg(
        long = "normal-lambdas",
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "L1,L2,..."
    )]
    #[arg(help = knob_help("normal_lambdas"))]
    pub normal_lambdas: Option<Vec<f64>>,
    #[arg(long = "normal-weights", value_enum)]
    #[arg(help = knob_help("normal_weights"))]
    pub normal_weights: Option<NormalWeightsArg>,
    #[arg(
        long = "spatial-sigma",
        value_name = "SIGMA",
        allow_hyphen_values = true
    )]
    #[arg(help = knob_help("spatial_sigma"))]
    pub spatial_sigma: Option<f64>,
    #[arg(long = "range-sigma", value_name = "SIGMA", allow_hyphen_values = true)]
    #[arg(help = knob_help("range_sigma"))]
    pub range_sigma: Option<f64>,
    #[arg(long, value_enum)]
    #[arg(help = knob_help("neighbours"))]
    pub neighbours: Option<NeighboursArg>,
    #[arg(long, allow_hyphen_values = true)]
    #[arg(help = knob_help("radius"))]
    pub radius: Option<f64>,
    #[arg(long = "fix-boundary-faces")]
    #[arg(help = knob_help("fix_boundary_faces"))]
    pub fix_boundary_faces: bool,
    /// Faces whose normals do not change: a file of 0-based face indices (one per line), or 'boundary'.
    #[arg(long = "fix-faces", value_name = "FILE|boundary")]
    pub fix_faces: Option<String>,
}

/// Crease options shared by the filtering commands.
#[derive(Debug, Args, Clone)]
pub struct CreaseOptions {
    /// Tag edges whose dihedral angle exceeds DEG degrees as creases. The
    /// angles are measured on face normals pre-filtered by 20 bilateral
    /// sphere steps, so that noise is not taken for creases; the number of
    /// crease edges found is reported.
    #[arg(long = "crease-angle", value_name = "DEG", allow_hyphen_values = true)]
    pub crease_angle: Option<f64>,
    /// File of crease edges, one pair of 0-based vertex indices per line.
    #[arg(long, value_name = "FILE")]
    pub creases: Option<PathBuf>,
}

/// `meshfilter normals`.
#[derive(Debug, Args)]
pub struct NormalsArgs {
    #[command(flatten)]
    pub normals: NormalOptions,
    #[command(flatten)]
    pub creases: CreaseOptions,
    #[command(flatten)]
    pub tiling: TileOptions,
    #[command(flatten)]
    pub files: FileArgs,
}

/// Boundary handling of `denoise` and `integrate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DenoiseBoundaryArg {
    /// Boundary faces keep their normals and boundary vertices do not move.
    Fixed,
    /// Boundary faces and vertices are filtered like the others.
    Free,
}

/// Filters of the boundary pre-smoothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PresmoothFilterArg {
    /// Laplacian steps, lambda 0.5 (Fig. 10 C).
    Laplacian,
    /// Taubin steps, lambda 0.6307, mu -0.6732 (Fig. 10 D: shrinks the loops less).
    Taubin,
}

/// Phase-2 integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum IntegrateArg {
    /// A number of steps of the anisotropic Laplacian (the paper's phase 2).
    Steps,
    /// Minimise psi exactly (sparse Cholesky or conjugate gradients: --solver).
    Solve,
}

/// The vertex step of `--integrate steps`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum VertexUpdateArg {
    /// The anisotropic Laplacian built from the filtered normals (the paper's).
    Anisotropic,
    /// Sun et al. 2007: each vertex moves towards its faces' planes through their centroids.
    Sun,
}

/// The linear solver of `--integrate solve`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverArg {
    /// Cholesky for --fidelity below 0.01 when the factor fits in half the memory, else cg.
    Auto,
    /// A sparse Cholesky factorisation: a few iterations, memory for the factor.
    Cholesky,
    /// Jacobi-preconditioned conjugate gradients: no extra memory, many iterations at low fidelity.
    Cg,
}

/// Presets of `denoise`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PresetArg {
    /// The paper's Fig. 1: 4 normal steps, 10 vertex steps, lambda 0.5, boundary fixed.
    Fig1,
    /// Sharp features (CAD parts): guided normal filtering with Zhang et al. 2015's schedule (20
    /// rounds of 1 normal step and 10 steps of Sun et al.'s vertex update), run at the reference's
    /// spatial scale and at a wide one (radius 3, spatial sigma 2, range sigma 0.2); the wide one is kept when
    /// it moves the vertices at most 4 % further (it then removes only noise; on curved surfaces it
    /// flattens the shape and moves them further). --radius, --spatial-sigma, --range-sigma or
    /// --neighbours other than radius set the scale instead.
    Cad,
    /// Scans and smooth shapes: the linear default (normal steps chosen from the noise, 10 vertex steps).
    Organic,
    /// Run organic and cad and keep the one that better restores both results with noise of the
    /// measured level added (a mesh above 60,000 faces: thresholds on how far each turns the
    /// normals, on a sample; cad judged at the reference's scale, a kept cad then chooses its
    /// scale); says which it kept; the options given then apply to the one kept. The default.
    Auto,
}

/// `meshfilter denoise`.
#[derive(Debug, Args)]
pub struct DenoiseArgs {
    #[arg(long, value_enum)]
    #[arg(help = knob_help("preset"))]
    pub preset: Option<PresetArg>,
    #[command(flatten)]
    pub normals: NormalOptions,
    #[arg(long = "vertex-filter", value_enum)]
    #[arg(help = knob_help("vertex_filter"))]
    pub vertex_filter: Option<NormalFilterArg>,
    #[arg(long = "vertex-steps", allow_hyphen_values = true)]
    #[arg(help = knob_help("vertex_steps"))]
    pub vertex_steps: Option<usize>,
    #[arg(long = "vertex-lambda", allow_hyphen_values = true)]
    #[arg(help = knob_help("vertex_lambda"))]
    pub vertex_lambda: Option<f64>,
    #[arg(long = "vertex-mu", allow_hyphen_values = true)]
    #[arg(help = knob_help("vertex_mu"))]
    pub vertex_mu: Option<f64>,
    #[arg(
        long = "vertex-lambdas",
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "L1,L2,..."
    )]
    #[arg(help = knob_help("vertex_lambdas"))]
    pub vertex_lambdas: Option<Vec<f64>>,
    #[arg(long, value_name = "FILE")]
    pub fix: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = DenoiseBoundaryArg::Fixed)]
    #[arg(help = knob_help("boundary"))]
    pub boundary: DenoiseBoundaryArg,
    #[arg(long = "presmooth-boundary", value_name = "STEPS", default_value_t = 0)]
    #[arg(help = knob_help("presmooth_boundary"))]
    pub presmooth_boundary: usize,
    #[arg(long = "presmooth-filter", value_enum, value_name = "FILTER")]
    #[arg(help = knob_help("presmooth_filter"))]
    pub presmooth_filter: Option<PresmoothFilterArg>,
    #[arg(long = "presmooth-steps", value_name = "STEPS")]
    #[arg(help = knob_help("presmooth_steps"))]
    pub presmooth_steps: Option<usize>,
    #[command(flatten)]
    pub creases: CreaseOptions,
    #[arg(long, value_enum)]
    #[arg(help = knob_help("integrate"))]
    pub integrate: Option<IntegrateArg>,
    #[arg(long = "vertex-update", value_enum)]
    #[arg(help = knob_help("vertex_update"))]
    pub vertex_update: Option<VertexUpdateArg>,
    #[arg(long)]
    #[arg(help = knob_help("rounds"))]
    pub rounds: Option<usize>,
    #[arg(long)]
    pub allow_flips: bool,
    #[arg(long, allow_hyphen_values = true)]
    #[arg(help = knob_help("fidelity"))]
    pub fidelity: Option<f64>,
    /// Linear solver of --integrate solve.
    #[arg(long, value_enum)]
    #[arg(help = knob_help("solver"))]
    pub solver: Option<SolverArg>,
    /// Rigidity eta of --integrate solve (>= 0): weight of keeping each face's own edges, turned
    /// to follow its new normal [default: 0.01 with --fidelity 0, else 0].
    #[arg(long, allow_hyphen_values = true)]
    #[arg(help = knob_help("rigidity"))]
    pub rigidity: Option<f64>,
    /// Print the resolved plan as JSON (every step count, weight mode and scale, and what
    /// preset auto chose on a large mesh) and write nothing; -o is then not needed.
    #[arg(long)]
    pub plan: bool,
    #[command(flatten)]
    pub tiling: TileOptions,
    #[command(flatten)]
    pub files: PlannedFileArgs,
}
