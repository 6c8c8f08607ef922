//! Command-line flags (clap derive). Help text is written once, here.

mod files;
mod filters;
mod tools;

pub use files::*;
pub use filters::*;
pub use tools::*;

use clap::{Parser, Subcommand};

/// The CLI's spelling of a library knob: `--normal-mu` for `normal_mu`;
/// the selections by the flags that give them. The one spelling of help
/// lines and errors.
pub(crate) fn flag(knob: &str) -> String {
    match knob {
        "fixed_vertices" => "--fix".into(),
        "fixed_faces" => "--fix-faces".into(),
        "crease_pairs" => "--creases".into(),
        k => format!("--{}", k.replace('_', "-")),
    }
}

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
Meshes are read and written as OBJ, PLY (ascii or binary), OFF, STL or glTF (.gltf, .glb), \
each optionally gzip-compressed (.obj.gz), chosen by file extension (or by --input-format / --output-format); an input named - is read from standard \
input. Vertex and face order are always kept, so results can be compared with a ground \
truth by index. Outputs are written atomically, and an input file is never overwritten \
unless --force is given.\n\n\
Exit status: 0 on success, 1 on a runtime error (unreadable or malformed file, invalid \
mesh), 2 on a usage error (unknown flag, impossible parameter).",
    after_help = "Run `meshfilter <COMMAND> --help` for the options of one command."
)]
pub struct Cli {
    /// Print nothing but errors (no progress bars, no warnings).
    #[arg(short, long, global = true, display_order = 1000)]
    pub quiet: bool,
    /// Print a timing breakdown (load, topology, operator, steps, write) to stderr.
    #[arg(short, long, global = true, display_order = 1001)]
    pub verbose: bool,
    /// Write a result that collapsed (most faces without area, volume down by more than 50 %,
    /// flattened to a plane, or a non-finite summary); without it smooth, denoise and
    /// integrate refuse to write such a result and exit with status 1.
    #[arg(long, global = true, display_order = 1003)]
    pub allow_collapse: bool,
    /// Refuse a filter job whose estimated memory exceeds SIZE (512M, 16G;
    /// binary units) [default: the memory available when the job starts].
    #[arg(long, global = true, value_name = "SIZE", value_parser = crate::memory::parse_size, display_order = 1002)]
    pub max_memory: Option<u64>,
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
(zero-area) faces; folded faces (normal more than 90 degrees from their neighbours'); the histogram of face degrees; the bounding box and the mean edge length; and the noise, \
estimated from the mesh alone.\n\n\
Components are the connected components of the vertex graph, counting only vertices used by \
a face; unreferenced vertices are reported separately as isolated vertices.\n\n\
The noise estimate fits a quadric to each of up to 4096 sampled vertices and its two rings of \
neighbours and takes the robust spread (median absolute deviation) of the vertices about their \
fits: the deviation along the normal, in mean edge lengths, and the spread of the face normals \
about the fitted surfaces', in degrees. When a fraction of the vertices is thrown far off and \
the rest is not (impulsive noise), it names that fraction and their deviation. It cannot go \
below the mesh's own roughness: on a coarse mesh with little noise it reads the triangulation's \
own deviation from a smooth surface, and the sharp parts of a clean, coarse mesh or the creases \
of a CAD part under very little noise can read as impulsive noise.",
        after_help = "Examples:\n  meshfilter info bunny.obj\n  meshfilter info scan.ply --json | jq .boundary_loops"
    )]
    Info(InfoArgs),
    /// Convert a mesh between OBJ, PLY, OFF, STL and glTF.
    #[command(
        long_about = "Convert a mesh between OBJ, PLY, OFF, STL and glTF (.gltf, .glb), keeping vertex \
and face order. Coordinates are written so that they read back bit-identical, except binary STL \
and glTF, which store 32-bit floats. STL corners, and glTF vertices split at texture seams, are \
merged into shared vertices by exact position.",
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
    /// Smooth vertex positions with a Laplacian filter (Laplacian, Taubin, windowed sinc, any schedule).
    #[command(
        long_about = "Smooth vertex positions with a polynomial filter of the Laplacian operator \
(Taubin, paper sections 3-6). One step is x <- x + lambda * Laplacian(x), where the Laplacian of \
vertex i is the weighted mean of its neighbours minus x_i.\n\n\
Filters: 'laplacian' repeats one lambda (it shrinks the mesh); 'taubin' alternates lambda > 0 and \
mu < -lambda, a low-pass filter that does not shrink (the default, with the paper's \
lambda = 0.6307, mu = -0.6732, 10 steps); 'sinc' is the windowed-sinc low-pass filter of Taubin, \
Zhang and Golub (VTK's vtkWindowedSincPolyDataFilter; default 20 steps, pass band 0.1, Nuttall \
window); 'list' applies the step sizes given with --lambdas in order. --steps always counts \
single Laplacian steps: 10 Taubin steps are 5 lambda|mu pairs.\n\n\
Weights: 'uniform' (1/valence, the paper's default), 'fujiwara' (1/edge length) or 'cotan' \
(cotangent weights, negative ones clamped to 0). They are computed once from the input unless \
--nonlinear recomputes them from the current positions.\n\n\
Constraints: --fix names vertices that do not move; --boundary chooses what boundary vertices do; \
--crease-angle or --creases tag crease edges, along which vertices are smoothed as curves \
(vertices on one or three or more creases do not move).",
        after_help = "Examples (Taubin with the paper's defaults; Laplacian; cotangent weights; creases):\n  meshfilter smooth noisy.obj -o smooth.obj\n  meshfilter smooth scan.ply -o out.ply -f laplacian -l 0.5 -n 20\n  meshfilter smooth face.obj -o out.obj --boundary curve -w cotan\n  meshfilter smooth part.obj -o out.obj --crease-angle 40 -f sinc"
    )]
    Smooth(SmoothArgs),
    /// Filter the face normals on the unit sphere and write them (PLY, per-face nx ny nz).
    #[command(
        long_about = "Filter the face normals of a mesh on the unit sphere (Taubin, paper sections \
8-9): each step rotates a face's normal towards the weighted mean m of its neighbours' normals, \
n <- R(lambda n x m) n, with Rodrigues' rotation (eq. 17). Normals stay unit vectors. This is \
the first phase of `meshfilter denoise`, and its options are the same; their defaults are \
those of `denoise --preset fig1` (4 steps of lambda 0.5, uniform weights, edge neighbours).\n\n\
The result is the input mesh, unchanged, written as PLY with the filtered normals as per-face \
properties nx ny nz (readable by meshfilter, MeshLab, Open3D and trimesh). The mean and largest \
angular change of the normals are printed.\n\n\
Filters: 'laplacian' (the paper's Fig. 1 uses 4 steps with lambda = 0.5), 'taubin' (lambda and \
mu < -lambda alternating), 'list' (--normal-lambdas). A rotation is clamped to 90 degrees when \
|lambda| * |t| > 1 (t the tangent part of the mean), so any schedule is safe.\n\n\
Weights: 'uniform' (the paper's), 'area' (neighbour's area), 'bilateral' (Zheng et al. 2011: \
area x exp(-|c_i - c_j|^2 / 2 s^2) x exp(-|n_i - n_j|^2 / 2 r^2), s = --spatial-sigma and \
r = --range-sigma, recomputed from the current normals every step) or 'guided' (Zhang et al. \
2015: the same on the guidance normals g of the most consistent patches, the face itself \
included). Neighbours: faces sharing an edge \
(the paper's dual graph), a vertex, or within --radius mean centroid distances (guided's default). Crease edges are cut out of the neighbourhoods; fixed faces keep their normals \
exactly. Degenerate faces (normal 0) take no part in their neighbours' means and get their \
neighbours' mean direction.",
        after_help = "Examples (4 steps of lambda 0.5; creases; bilateral weights):\n  meshfilter normals noisy.obj -o normals.ply\n  meshfilter normals part.obj -o n.ply --crease-angle 40 --normal-steps 20\n  meshfilter normals scan.ply -o n.ply --normal-weights bilateral"
    )]
    Normals(NormalsArgs),
    /// Denoise with the paper's two-phase algorithm: filter face normals, then integrate them.
    #[command(
        long_about = "Denoise a mesh with the algorithm of Taubin's 'Linear Anisotropic Mesh \
Filtering' (sections 7 and 10, Fig. 1): (1) filter the face normals on the unit sphere (as \
`meshfilter normals`); (2) build the linear anisotropic Laplacian W_ij = C_ij / c_i, \
C_ij = sum over the faces f on edge ij of n_f n_f^T, once from the filtered normals, and \
filter the vertex positions with it. Phase 2 is descent on psi(X) = sum over faces and their \
edges (n_f . (x_i - x_j))^2: vertices move only along their faces' normals, so the mesh \
neither shrinks nor drifts tangentially.\n\n\
--integrate solve minimises psi + epsilon * sum |x_i - x_i^0|^2 exactly (--solver: sparse \
Cholesky or conjugate gradients) instead of taking --vertex-steps steps; the iterations and the integrability \
residual psi/|X - mean|^2 are printed. The fidelity epsilon (--fidelity, default 0.3) keeps \
the surface near the input as the paper's few steps do: filtered normals are never exactly \
integrable, and with a tiny epsilon the minimiser wanders (Fandisk0.3 with 1e-4: faces fold, \
the volume grows 29 %).\n\n\
On an open mesh boundary faces and boundary vertices are fixed (--boundary free releases \
them). A noisy boundary then stays noisy: --presmooth-boundary STEPS first smooths the boundary \
curves alone, along their boundary neighbours (paper section 11, Fig. 10: 2 Laplacian or 2 \
Taubin steps, --presmooth-filter), vertices where loops meet and --fix vertices held still. \
--preset fig1 is the paper's Fig. 1: 4 normal steps and 10 vertex steps, all with \
lambda = 0.5, uniform weights, boundary fixed. --preset organic differs in choosing its numbers \
of normal and vertex steps from the noise it measures (the noise line of -v and of `meshfilter \
info`): it smooths the input with a first guess (40 sigma^0.6 steps for noise sigma in mean edge \
lengths), adds noise of the measured kind and level to that smoothing, denoises the copy with 1 \
to 256 normal steps and takes the count that restored it best; a second round does the same \
from a copy smoothed at that count, trying counts within 2x of it each with 5 to 160 vertex \
steps (strong smoothing of the normals needs a long integration), keeping the fewest vertex \
steps within 1 % of the best score; 0.7 times the normal count is taken (the copy's clean surface is smoother than the input's, which favours more steps). -v \
says what it chose; --normal-steps and --vertex-steps set the counts. On 84 cases (12 meshes, \
noise 0.05 to 1 mean edges) the two rounds cut the angle error by 4 % and E_v by 5 % against \
the normal steps alone (geometric means).\n\n\
Sharp features (CAD parts): --preset cad (--normal-weights guided) is guided mesh normal \
filtering (Zhang et al. 2015): each face's range weights come from the guidance normal of the \
most consistent vertex-ring patch around it (largest normal difference x relative edge \
saliency), over the faces within a radius of mean centroid distances; its schedule is the \
reference code's: --rounds 20 of 1 normal step (lambda 1) and 10 steps of Sun et al.'s vertex \
update (--vertex-update sun, lambda 1), with more rounds under heavy noise: 20 up to a measured \
noise of 0.35 mean edges, then 20 (sigma/0.35)^0.9 up to 40 (--rounds sets them). Its scale is \
chosen from the mesh: the reference's \
(--radius 2, --spatial-sigma 1, --range-sigma 0.35) or a wide one; any of these flags sets it \
instead (--preset cad --spatial-sigma 1 is the reference code's filter). On the \
four benchmark pairs it beats the reference implementation's errors (README). On scans and \
smooth shapes it makes flat facets: there --preset organic is better.\n\n\
By default the mesh chooses (--preset auto): both organic and cad \
run, then noise of the measured level is added to each result and both presets denoise both \
noisy copies; the preset that restores the two copies better (the smaller sum of mean normal \
errors) is kept: each restores its own result well, and the right one also restores the \
other's. -v says which was kept and why. A mesh of \
more than 60,000 faces is judged on a sample of 16,000 faces from 8 places, and only the \
chosen preset runs on all of it; there cad is kept when it turns the input's normals by at most \
6 % more than organic (curved surfaces made faceted turn them further), or by at most 8 % more \
while leaving at least 3.2 times as many edges flat (a part that came out piecewise flat). The options given apply to the preset auto keeps: it judges \
organic and cad as the presets define them, then runs the kept one with the options (so an \
option set to the kept preset's own value, listed with each option, changes nothing). An \
option for one of them only (--normal-weights; --spatial-sigma, --range-sigma or --radius, \
which organic's uniform weights do not use) runs that one, and the summary line says so. \
Constraints (--fix, --boundary, creases, --presmooth-boundary) apply to either.",
        after_help = "Examples (the mesh chooses; sharp features; bilateral normal weights; creases and the exact solve; Fig. 10):\n  meshfilter denoise noisy.obj -o clean.obj\n  meshfilter denoise part.obj -o clean.obj --preset cad\n  meshfilter denoise scan.ply -o out.ply --normal-weights bilateral\n  meshfilter denoise part.obj -o out.obj --crease-angle 50 --integrate solve\n  meshfilter denoise scan.obj -o out.obj --presmooth-boundary 2"
    )]
    Denoise(DenoiseArgs),
    /// Move the vertices so that the faces follow given normals (shape design by editing normals)
    #[command(
        long_about = "Integrate a face-normal field into vertex positions (paper section 10, phase 2 \
of `denoise` alone): the linear anisotropic Laplacian is built once from the given normals and the \
positions are moved with it, so that every face turns towards its normal while vertices move only \
along the normals of their faces. This is shape design by editing normals: write the normals with \
`meshfilter normals` (or any PLY with per-face nx ny nz for the same faces), change some, and \
integrate. Normals that are not unit length are normalised; zero normals constrain nothing.\n\n\
The default minimises psi(X) + epsilon * sum |x_i - x_i^0|^2 exactly (--integrate solve; \
--fidelity epsilon, default 0.3, keeps the surface near the start: a hand-edited field is \
rarely exactly integrable); a small one (0.01) lets the shape follow the normals closely, and \
--fidelity 0 goes all the way to the minimiser of psi however far it is from the start (shape \
design: hold a few vertices with --fix). psi only sees the edges' components along the normals, \
so on its own it leaves the size of the faces free (a strip of faces with one normal can be any \
width); --rigidity eta adds eta * sum over faces of |edge - R_f edge^0|^2, R_f the smallest \
rotation taking the face's starting normal to its target, so that faces keep their own edges, \
turned: with --fidelity 0 it defaults to 0.01, and a flat grid given the normals of a half \
cylinder lands on the cylinder (within 2e-4 of its diagonal).\n\n\
--solver auto (the default) factorises the system (sparse Cholesky, a few iterations) when \
--fidelity is below 0.01 and the factor fits in half the memory (the factor takes about 5 KB per \
vertex at 45k vertices, 9 KB at 1M), and runs Jacobi-preconditioned conjugate gradients \
otherwise: at fidelity 0.3 they converge in about 75 iterations on any mesh, at fidelity 0 they \
need tens of thousands on a large one. --integrate steps takes --steps steps of size \
--lambda instead, as the paper's phase 2 does. The residual psi before and after and, for solve, the \
integrability psi/|X - mean|^2 are printed (about 0 when the normals are integrable).\n\n\
On an open mesh boundary vertices are fixed (--boundary free releases them).\n\n\
--vertex-normals FILE integrates normals given at the vertices (section 12, \"vertex normal \
fields\"): the dual mesh (a vertex at every face centroid, a face around every interior vertex; \
see `meshfilter dual`) gets them as its face normals and is integrated as above; the vertices \
are then recovered by dual mesh resampling (Taubin 2001): the positions that make every dual \
vertex the centroid of its face, in least squares, by a sparse Cholesky factorisation. Boundary \
and --fix vertices keep their positions (they have no dual face), and so do the dual vertices of \
faces touching them. Where the centroid system is singular (a regular quad torus, a \
triangulation with every valence even) this is reported and the undetermined patterns are taken \
from the input (regularisation weight 1e-3).",
        after_help = "Examples (the mesh's own normals, to edit; the shape that follows the edited ones,\nexactly or with vertices held and a fidelity term; 10 anisotropic steps):\n  meshfilter normals part.obj -o edited.ply --normal-steps 0\n  meshfilter integrate part.obj --normals edited.ply -o shaped.obj\n  meshfilter integrate part.obj --normals edited.ply -o s.obj --fix fix.txt\n  meshfilter integrate noisy.obj --normals n.ply -o out.obj --integrate steps"
    )]
    Integrate(IntegrateArgs),
    /// Compare a result with a ground truth (same vertices and faces): normal error, distances, drift.
    #[command(
        long_about = "Compare a filtered mesh with its ground truth; both must have the same \
vertex and face counts (they are matched by index). Reported: mean_angle_deg (mean angle \
between matching face normals, degrees, unweighted), ev (E_v of Sun et al. 2007: \
sqrt(sum A_i d_i^2 / sum A_i), d_i the exact distance from result vertex i to the truth surface, \
A_i the area of the result's faces around i), ev_rel (ev / the truth's mean edge length), \
mean_dist (plain mean of d_i), hausdorff (symmetric, vertex to surface), volume_change_percent \
(100 (V_result / V_truth - 1), in percent as every volume change meshfilter prints; closed meshes \
only, else null) and tangential_rms (RMS of the part of \
x_i - t_i tangent to the truth surface at the closest point).",
        after_help = "Examples:\n  meshfilter compare clean.obj Original.obj\n  meshfilter compare clean.obj Original.obj --json | jq .mean_angle_deg"
    )]
    Compare(CompareArgs),
    /// Write the dual mesh: a vertex at every face centroid, a face around every interior vertex.
    #[command(
        long_about = "Write the dual mesh (paper section 12; Taubin, Dual Mesh Resampling, 2001): one \
vertex per face, at its centroid, in face order; one face per interior manifold vertex, the cycle \
of its faces' centroids in the mesh's orientation (so it faces the way the vertex does), in vertex \
order. Boundary and non-manifold vertices have no dual face; their count is reported. The dual of \
a closed triangle mesh is a mesh of polygons (mostly hexagons), of a cube an octahedron. \
`integrate --vertex-normals` works on this mesh.",
        after_help = "Examples:\n  meshfilter dual bunny.obj -o bunny-dual.ply\n  meshfilter dual cube.off -o octahedron.off"
    )]
    Dual(DualArgs),
    /// Refine the connectivity: linear triangle quadrisection, or the linear split into quads.
    #[command(
        long_about = "Refine the connectivity without moving anything (paper section 12, Fig. 11: \
designing piecewise smooth shapes by alternating refinement and smoothing). A triangle mesh gets \
linear triangle quadrisection: a vertex at the midpoint of every edge, each triangle split into \
four. A mesh with any other face gets the linear split into quads: a vertex at every edge \
midpoint and every face centroid, a k-gon split into k quads (a mixed mesh becomes all quads). \
Each level turns V vertices, E edges and F triangles into V + E vertices and 4F triangles.\n\n\
Old vertices keep their positions and their indices (0..V), so a --fix file of the input still \
names them; edge midpoints follow in edge order. Creases (--crease-angle, --creases) and fixed \
vertices (--fix) are carried to the new mesh and written with --write-creases and --write-fix, \
in the formats --creases and --fix read: both halves of a crease edge stay creases, a fixed \
vertex stays fixed. Boundaries carry over by themselves. Vertex attributes of the input are not \
written (the new vertices have none).",
        after_help = "Examples (the paper's Fig. 11: two levels, then smooth the normals and integrate):\n  meshfilter subdivide coarse.obj -o fine.obj --levels 2\n  meshfilter denoise fine.obj -o smooth.obj --preset organic --normal-filter taubin --normal-steps 10\n  meshfilter subdivide part.obj -o fine.obj --crease-angle 40 --write-creases fine.creases"
    )]
    Subdivide(SubdivideArgs),
    /// Add Gaussian noise to vertex positions (deterministic with --seed).
    #[command(
        long_about = "Add Gaussian noise of standard deviation SIGMA x the mean edge length to the \
vertex positions, along the vertex normals (--direction normal, the default) or in random \
directions (each coordinate, --direction random). --impulsive FRACTION moves only that fraction \
of the vertices. The same --seed gives the same result.",
        after_help = "Examples:\n  meshfilter noise bunny.obj -o noisy.obj --sigma 0.3\n  meshfilter noise part.obj -o noisy.obj --sigma 0.5 --impulsive 0.1 --seed 7"
    )]
    Noise(NoiseArgs),
    /// Render meshes side by side into a PNG (flat shading, shared framing).
    #[command(
        long_about = "Render one or more meshes side by side into a PNG image, flat-shaded like \
the paper's figures: orthographic camera, light at the camera, no GPU. All panels share one \
camera and one framing, so before/after pictures line up. Rendering is deterministic.\n\n\
Decorations: --edges draws every edge; --fix marks vertices (red), --fix-faces colours faces \
(blue), --crease-angle draws crease edges (orange), as in the paper's Fig. 1 and Fig. 9. \
--color-by error --truth T colours each face by the angle between its normal and the truth's \
normal (faces matched by index), with a colour bar from 0 to --error-max degrees. Meshes with \
the same vertex count share one framing (--frame auto); different meshes are framed each on \
its own.",
        after_help = "Examples:\n  meshfilter render noisy.obj clean.obj -o compare.png --titles noisy,clean\n  meshfilter render out.obj -o err.png --color-by error --truth Original.obj\n  meshfilter render part.obj -o p.png --view side --edges --crease-angle 40"
    )]
    Render(RenderArgs),
    /// Run the main job on a built-in noisy mesh: Laplacian, Taubin and the paper's algorithm, with a picture and metrics.
    #[command(
        long_about = "The main job on an embedded, deterministic example, no input file needed: \
a bumpy open surface with irregular edge lengths and a boundary (in the spirit of the paper's \
Fig. 1) gets Gaussian noise along its normals; it is then smoothed with 10 Laplacian steps, 10 \
Taubin steps and the paper's algorithm (10 normal + 10 vertex steps), all with the boundary \
fixed. Writes the meshes (OBJ), demo.png (noisy, Laplacian, Taubin, paper side by side, faces \
coloured by normal error) and metrics.json to DIR, and prints the metrics against the clean \
surface: mean normal angle error, E_v, volume change (of the volume under the terrain, down to \
its lowest boundary point) and tangential drift.\n\n\
--figure N reproduces a figure of the paper instead, on built-in meshes: 1 (smoothing without \
tangential drift: noisy patch, its normals after 4 sphere steps, the result after 10 anisotropic \
vertex steps), 2 (Laplacian vs Taubin smoothing of a noisy torus: shrinkage), 10 (pre-smoothing \
of noisy boundary curves: fixed boundary, 2 Laplacian or 2 Taubin steps along it first) or 11 \
(design by subdivision: a coarse cube, two quadrisections, then 10 Taubin or 10 Laplacian steps \
on the face normals and 10 anisotropic vertex steps). Each writes figureN.png and figureN.json \
(parameters and per-panel metrics).",
        after_help = "Examples:\n  meshfilter demo -o demo\n  meshfilter demo --figure 11 -o figures"
    )]
    Demo(DemoArgs),
    /// The Fourier view: eigenvalues of K, a filter's transfer function, integrability of normals.
    #[command(
        long_about = "The Fourier view of Laplacian smoothing (paper sections 4, 5, 10). K = I - W \
is the operator a smoothing step applies (x <- x - lambda K x); for symmetric edge costs it is \
similar to the symmetric D^1/2 K D^-1/2, whose eigenvalues k_i in [0, 2] are the mesh's natural \
frequencies. A filter scales the eigenvector of k_i by f(k_i).\n\n\
Meshes with at most 6000 free vertices get all eigenvalues (dense solver); larger ones, or \
--modes M, get the M lowest (or --highest) by Lanczos (the lowest by shift-invert on a sparse \
Cholesky factor of K + 0.001 I: 20 modes of a 47k-vertex mesh in about 1.5 s). Fixed vertices (--boundary fixed, --fix) \
are removed (Dirichlet conditions). --operator anisotropic uses the 3V x 3V anisotropic \
Laplacian built from the mesh's face normals.\n\n\
--plot FILE.svg or FILE.png draws (a) the eigenvalue distribution on [0, 2], (b) the transfer function f(k) \
of the filter given with the smoothing flags (default: Taubin, the paper's) with the \
eigenvalues marked, and (c) the energy of the position signal per frequency band before and \
after the filter (dense case). --json prints one object with `eigenvalues` (ascending) and \
`transfer` (f at those eigenvalues).\n\n\
--normals [FILE] reports instead how integrable a face-normal field is (section 10): the \
mesh's own normals, or per-face normals nx ny nz from a PLY (as written by `meshfilter \
normals`). Small meshes: the smallest singular values of the system n_f . (x_i - x_j) = 0 over \
face edges (three are translations; an integrable field has a fourth zero). Large meshes: the \
residual psi(X)/|X - mean|^2 of the least-squares solution.",
        after_help = "Examples:\n  meshfilter spectrum knight.off --plot spectrum.svg\n  meshfilter spectrum knight.off --json -f laplacian -n 10 | jq .transfer\n  meshfilter spectrum bunny.obj --modes 20 --weights cotan\n  meshfilter spectrum knight.off --normals filtered.ply"
    )]
    Spectrum(SpectrumArgs),
    /// Run one filter over many mesh files on all cores, with a JSON-lines report.
    #[command(
        long_about = "Run one filter (smooth, denoise, normals, noise or integrate) over many mesh \
files, several at a time on all cores. Each file is read, filtered with the flags given after \
--op's flags and written to OUTDIR under its own name (normals: as .ply), atomically; with \
--keep-tree under its folders too. Two inputs that would write the same output, and an output \
that exists without --force, are refused before any work. A file \
that cannot be processed does not stop the others.\n\n\
Inputs are files, folders (every .obj, .ply, .off and .stl file in them, not recursive) or \
patterns with * and ? in the file name. One JSON object per input is printed to standard \
output, in input order: input, output, vertices, seconds, error (null on success); for a \
denoise where the mesh chose (--preset auto, the default) also preset (the one kept), \
auto_excess_turn, auto_flat_ratio, auto_judged_faces and, where the mesh was judged whole, \
auto_restore_ratio (cad's restore error over organic's, below 1 when cad was kept). The exit \
status is 1 when any file failed. The Python package offers the same on a Dask cluster \
(meshfilter.dask.map_files).",
        after_help = "Examples (a folder; a pattern, with flags for the filter; the failures only):\n  meshfilter batch scans/ -o clean/ --op denoise\n  meshfilter batch 'scans/*.ply' -o out/ --op smooth -- -n 20 -w fujiwara\n  meshfilter batch a.obj b.obj -o out/ --op denoise | jq -c 'select(.error)\'"
    )]
    Batch(BatchArgs),
    /// Open the interactive design tool (the paper's Fig. 8) in the browser.
    #[command(
        long_about = "Open the interactive design tool in the browser: a local web application that \
shows the mesh, runs smooth, denoise and integrate on it as you move their parameters, draws \
the filter's transfer function f(k), lets you pick vertices to fix, faces whose normals to fix \
and edges to mark as creases, rotate the normals of picked faces and integrate them (the shape \
design of the paper's section 12), compare with the loaded original, and save the result, the \
picked sets and the command line that reproduces the result.\n\n\
With no MESH the built-in demo surface (the noisy patch of `meshfilter demo`) is loaded. The \
server listens on 127.0.0.1 only, on a free port unless --port is given, and prints its URL; \
it answers only requests whose Host and Origin are its own, takes parameters only as typed \
values within their ranges (never a file name), reads only MESH and the files uploaded through \
the page (at most --max-upload bytes each) and writes only inside --save-dir, under the plain \
file names given in the page's save dialog and never through a symbolic link. A newer change \
on the page cancels the run still computing; every run stops after --time-limit seconds. It \
runs until Ctrl-C. The page works offline: three.js is served by the tool itself.",
        after_help = "Examples:\n  meshfilter studio\n  meshfilter studio scan.ply --save-dir results/\n  meshfilter studio part.obj --port 8080 --no-open"
    )]
    Studio(StudioArgs),
}
