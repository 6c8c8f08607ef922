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
(zero-area) faces; folded faces (normal more than 90 degrees from their neighbours'); the histogram of face degrees; the bounding box and the mean edge length.\n\n\
Components are the connected components of the vertex graph, counting only vertices used by \
a face; unreferenced vertices are reported separately as isolated vertices.",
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
the first phase of `meshfilter denoise`, and its options are the same.\n\n\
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
lambda = 0.5, uniform weights, boundary fixed. The defaults differ only in taking 10 normal \
steps: on the four benchmark pairs of the quality report (README) they come within 2-8 % of the \
best Taubin smoothing of a parameter grid on three and beat it on the fourth (Twelve0.5Impulsive), \
where 4 normal steps stay 28-42 % above it.\n\n\
Sharp features (CAD parts): --preset cad, or --normal-weights guided, is guided mesh normal \
filtering (Zhang et al. 2015): each face's range weights come from the guidance normal of the \
most consistent vertex-ring patch around it (largest normal difference x relative edge \
saliency), over the faces within --radius 2 mean centroid distances, --spatial-sigma 1, \
--range-sigma 0.35; its defaults are the reference code's: --rounds 20 of 1 normal step \
(lambda 1) and 10 steps of Sun et al.'s vertex update (--vertex-update sun, lambda 1). On the \
four benchmark pairs it beats the reference implementation's errors (README). On scans and \
smooth shapes it makes flat facets: there --preset organic is better.\n\n\
With no --preset and no option of the filters (normal and vertex filters, weights, \
neighbourhoods, rounds, integration) the mesh chooses (--preset auto): both organic and cad \
run, and cad is kept when it turns the input's normals by at most 6 % more than organic \
(curved surfaces made faceted turn them further), or by at most 8 % more while leaving at least \
3.2 times as many edges flat (within 1 degree; a part that came out piecewise flat); -v says \
which was kept and why. A mesh of \
more than 60,000 faces is judged on a sample of 16,000 faces from 8 places, and only the \
chosen preset runs on all of it. Any filter option means the organic defaults under it, as \
--preset organic. Constraints (--fix, --boundary, creases, --presmooth-boundary) apply to \
either.",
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
mean_dist (plain mean of d_i), hausdorff (symmetric, vertex to surface), volume_change \
(V_result / V_truth - 1, closed meshes only, else null) and tangential_rms (RMS of the part of \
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
        after_help = "Examples (the paper's Fig. 11: two levels, then smooth the normals and integrate):\n  meshfilter subdivide coarse.obj -o fine.obj --levels 2\n  meshfilter denoise fine.obj -o smooth.obj --normal-filter taubin --normal-steps 10\n  meshfilter subdivide part.obj -o fine.obj --crease-angle 40 --write-creases fine.creases"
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
auto_excess_turn, auto_flat_ratio and auto_judged_faces. The exit \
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
    /// Step size lambda (laplacian: 0 < lambda <= 1; taubin: lambda > 0).
    #[arg(short, long, default_value_t = meshfilter::filter::TAUBIN_LAMBDA, allow_hyphen_values = true)]
    pub lambda: f64,
    /// Taubin's mu (< -lambda) [default: -0.6732, or from --pass-band].
    #[arg(long, allow_hyphen_values = true)]
    pub mu: Option<f64>,
    /// Pass-band frequency k_PB: taubin (mu = 1/(k_PB - 1/lambda)) or sinc [sinc default: 0.1].
    #[arg(long = "pass-band", value_name = "K_PB")]
    pub pass_band: Option<f64>,
    /// Window of the sinc filter.
    #[arg(long, value_enum, default_value_t = WindowArg::Nuttall)]
    pub window: WindowArg,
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
    /// With --nonlinear, recompute the weights every N steps.
    #[arg(long = "refresh-every", value_name = "N", default_value_t = 1)]
    pub refresh_every: usize,
    /// What boundary vertices do.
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
    pub files: FileArgs,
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
    /// Filter of the face normals [default: laplacian].
    #[arg(long = "normal-filter", value_enum)]
    pub normal_filter: Option<NormalFilterArg>,
    /// Number of single normal steps [default: normals 4 (the paper's Fig. 1); denoise 10, or 4 with --preset fig1; at most 100000].
    #[arg(long = "normal-steps", allow_hyphen_values = true)]
    pub normal_steps: Option<usize>,
    /// Step size lambda of the normal filter [default: 0.5; 1 with --normal-weights guided].
    #[arg(long = "normal-lambda", allow_hyphen_values = true)]
    pub normal_lambda: Option<f64>,
    /// Taubin's mu for the normal filter [default: from a pass band of 0.1].
    #[arg(long = "normal-mu", allow_hyphen_values = true)]
    pub normal_mu: Option<f64>,
    /// Comma-separated step sizes for --normal-filter list.
    #[arg(
        long = "normal-lambdas",
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "L1,L2,..."
    )]
    pub normal_lambdas: Option<Vec<f64>>,
    /// Dual-graph weights [default: uniform; guided with denoise --preset cad].
    #[arg(long = "normal-weights", value_enum)]
    pub normal_weights: Option<NormalWeightsArg>,
    /// Spatial scale of bilateral and guided weights, in mean distances between adjacent face
    /// centroids [default: 1].
    #[arg(
        long = "spatial-sigma",
        value_name = "SIGMA",
        allow_hyphen_values = true
    )]
    pub spatial_sigma: Option<f64>,
    /// Range scale of bilateral and guided weights, on (guidance-)normal differences
    /// [default: 0.35].
    #[arg(long = "range-sigma", value_name = "SIGMA", allow_hyphen_values = true)]
    pub range_sigma: Option<f64>,
    /// Which faces are neighbours [default: edge; radius with --normal-weights guided].
    #[arg(long, value_enum)]
    pub neighbours: Option<NeighboursArg>,
    /// Radius of --neighbours radius, in mean distances between adjacent face centroids
    /// [default: 2].
    #[arg(long, allow_hyphen_values = true)]
    pub radius: Option<f64>,
    /// Hold the normals of the faces on the boundary (as --fix-faces boundary).
    #[arg(long = "fix-boundary-faces")]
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
    /// flattens the shape and moves them further). --radius, --spatial-sigma, --range-sigma or --neighbours
    /// set the scale instead.
    Cad,
    /// Scans and smooth shapes: the linear default (10 normal steps, 10 vertex steps).
    Organic,
    /// Run organic and cad and keep cad when it turns the input's normals by at most 6 % more
    /// (curved surfaces made faceted turn them further), or at most 8 % more with 3.2x the flat
    /// edges (cad judged at the reference's scale; a kept cad then chooses its scale); says which
    /// it kept. The default when no filter option is given.
    Auto,
}

/// `meshfilter denoise`.
#[derive(Debug, Args)]
pub struct DenoiseArgs {
    /// Start from a preset (explicit flags still apply on top of it) [default: auto, or organic
    /// when a filter option is given].
    #[arg(long, value_enum)]
    pub preset: Option<PresetArg>,
    #[command(flatten)]
    pub normals: NormalOptions,
    /// Filter of the vertex positions (phase 2) [default: laplacian].
    #[arg(long = "vertex-filter", value_enum)]
    pub vertex_filter: Option<NormalFilterArg>,
    /// Number of single vertex steps [default: 10; at most 100000].
    #[arg(long = "vertex-steps", allow_hyphen_values = true)]
    pub vertex_steps: Option<usize>,
    /// Step size lambda of the vertex filter [default: 0.5; 1 with --vertex-update sun].
    #[arg(long = "vertex-lambda", allow_hyphen_values = true)]
    pub vertex_lambda: Option<f64>,
    /// Taubin's mu for the vertex filter [default: from a pass band of 0.1].
    #[arg(long = "vertex-mu", allow_hyphen_values = true)]
    pub vertex_mu: Option<f64>,
    /// Comma-separated step sizes for --vertex-filter list.
    #[arg(
        long = "vertex-lambdas",
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "L1,L2,..."
    )]
    pub vertex_lambdas: Option<Vec<f64>>,
    /// Vertices that must not move: a text file of 0-based indices (one per line), or a
    /// mesh file (OBJ/PLY/OFF/STL) whose vertices are matched by position.
    #[arg(long, value_name = "FILE")]
    pub fix: Option<PathBuf>,
    /// Boundary handling on open meshes.
    #[arg(long, value_enum, default_value_t = DenoiseBoundaryArg::Fixed)]
    pub boundary: DenoiseBoundaryArg,
    /// Smooth the boundary curves first with this many steps along the boundary (paper Fig. 10;
    /// 0: off; at most 100000).
    #[arg(long = "presmooth-boundary", value_name = "STEPS", default_value_t = 0)]
    pub presmooth_boundary: usize,
    /// Filter of --presmooth-boundary [default: laplacian].
    #[arg(long = "presmooth-filter", value_enum, value_name = "FILTER")]
    pub presmooth_filter: Option<PresmoothFilterArg>,
    #[command(flatten)]
    pub creases: CreaseOptions,
    /// Phase-2 integration [default: steps].
    #[arg(long, value_enum)]
    pub integrate: Option<IntegrateArg>,
    /// The vertex step of --integrate steps [default: anisotropic; sun with --normal-weights
    /// guided].
    #[arg(long = "vertex-update", value_enum)]
    pub vertex_update: Option<VertexUpdateArg>,
    /// Rounds of both phases, each filtering the normals of the previous round's result
    /// [default: 1; 20 with --normal-weights guided, as in Zhang et al. 2015; at most 1000].
    #[arg(long)]
    pub rounds: Option<usize>,
    /// Leave faces the filter turned over as they are. By default the vertices of a face whose
    /// normal ends more than 90° from its filtered normal (where the input's was not) and from the
    /// input's normals around it are moved along their normal to the level of their neighbours,
    /// then back towards the input, until no face is turned over; every other vertex keeps the
    /// filter's result.
    #[arg(long)]
    pub allow_flips: bool,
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
    /// Print the resolved plan as JSON (every step count, weight mode and scale, and what
    /// preset auto chose on a large mesh) and write nothing; -o is then not needed.
    #[arg(long)]
    pub plan: bool,
    #[command(flatten)]
    pub files: PlannedFileArgs,
}

/// The files of `denoise`: as [`FileArgs`], the output optional with `--plan`.
#[derive(Debug, Args)]
#[command(next_help_heading = "Files")]
pub struct PlannedFileArgs {
    /// The mesh to read (OBJ, PLY, OFF, STL, glTF by extension; - reads standard input, with
    /// --input-format).
    pub input: PathBuf,
    /// Where to write the result (format from the extension). Written atomically; never the
    /// input unless --force is given.
    #[arg(short, long, required_unless_present = "plan")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub input_format: InputFormat,
    #[command(flatten)]
    pub out: OutputOptions,
}

impl PlannedFileArgs {
    /// As [`FileArgs`]; with `--plan` and no `-o`, the output is empty (nothing is written).
    pub fn files(&self) -> FileArgs {
        FileArgs {
            input: self.input.clone(),
            output: self.output.clone().unwrap_or_default(),
            input_format: self.input_format.clone(),
            out: self.out.clone(),
        }
    }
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

/// The files of a command that reads one mesh and writes one: the input,
/// the output and how to read and write them.
#[derive(Debug, Args)]
#[command(next_help_heading = "Files")]
pub struct FileArgs {
    /// The mesh to read (OBJ, PLY, OFF, STL, glTF by extension; - reads standard input, with
    /// --input-format).
    pub input: PathBuf,
    /// Where to write the result (format from the extension). Written atomically; never the
    /// input unless --force is given.
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub input_format: InputFormat,
    #[command(flatten)]
    pub out: OutputOptions,
}

/// Input file options shared by commands that read a mesh.
#[derive(Debug, Clone, Args)]
pub struct InputFormat {
    /// Read the input as this format instead of guessing from its extension
    /// (obj, ply, off, stl).
    #[arg(long = "input-format", value_name = "FMT")]
    pub input_format: Option<String>,
}

/// Output options shared by commands that write a mesh.
#[derive(Debug, Clone, Args)]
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
