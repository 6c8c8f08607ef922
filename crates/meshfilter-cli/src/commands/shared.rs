//! Pieces shared by the filtering commands, from flags to library values:
//! index files, creases, vertex filters, weights and constraints, the
//! sphere filter and its constraints, phase-2 integration options and
//! report.

use super::job::Job;
use crate::args::{
    BoundaryArg, CreaseOptions, FilterArg, FilterOptions, NeighboursArg, NormalFilterArg,
    NormalOptions, NormalWeightsArg, OperatorOptions, WeightsArg, WindowArg,
};
use crate::ui::{usage, Ui};
use anyhow::{Context, Result};
use meshfilter::constraints::FaceConstraints;
use meshfilter::constraints::{BoundaryMode, Constraints};
use meshfilter::creases::{creases_by_angle, creases_from_pairs};
use meshfilter::denoise::ModeDefaults;
use meshfilter::filter::{Filter, ProductKind, Window, TAUBIN_MU};
use meshfilter::laplacian::sphere::{FaceNeighbours, NormalWeights, SphereLaplacian};
use meshfilter::laplacian::EdgeCost;
use meshfilter::Mesh;
use std::path::Path;

/// Reads a text file of `per_line` 0-based indices per line ('#' starts a
/// comment), each below `count`, naming the file and line of any error.
/// `what` names the elements ("vertex", "face").
pub(crate) fn read_index_file(
    path: &Path,
    per_line: usize,
    count: usize,
    what: &str,
) -> Result<Vec<Vec<usize>>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let mut out = Vec::new();
    let plural = if what == "vertex" {
        "vertices"
    } else {
        "faces"
    };
    for (n, line) in text.lines().enumerate() {
        let content = line.split('#').next().unwrap_or("");
        let toks: Vec<&str> = content.split_whitespace().collect();
        if toks.is_empty() {
            continue;
        }
        let at = || format!("{}: line {}", path.display(), n + 1);
        if toks.len() != per_line {
            anyhow::bail!(
                "{}: expected {per_line} {what} {}, found {:?}",
                at(),
                if per_line == 1 { "index" } else { "indices" },
                content.trim()
            );
        }
        let mut row = Vec::with_capacity(per_line);
        for t in toks {
            let v: usize = t
                .parse()
                .map_err(|_| anyhow::anyhow!("{}: expected a {what} index, found {t:?}", at()))?;
            if v >= count {
                anyhow::bail!(
                    "{}: {what} index {v} is out of range (the mesh has {count} {plural})",
                    at()
                );
            }
            row.push(v);
        }
        out.push(row);
    }
    Ok(out)
}

/// The vertices named by a `--fix` file: a text file of 0-based indices
/// (as [`read_index_file`]), or a mesh file (OBJ, PLY, OFF, STL) — e.g. a
/// selection saved as its own layer in MeshLab — whose vertices are matched
/// to the mesh's by position, within 10⁻⁶ of the mesh's bounding-box
/// diagonal; every mesh vertex at a matched position is named.
pub(crate) fn read_fixed_vertices(path: &Path, mesh: &Mesh) -> Result<Vec<usize>> {
    if meshfilter_io::Format::from_path(path).is_none() {
        let rows = read_index_file(path, 1, mesh.vertex_count(), "vertex")?;
        return Ok(rows.into_iter().map(|v| v[0]).collect());
    }
    let selection = meshfilter_io::read_mesh(path, None)?.mesh;
    let tolerance = 1e-6 * mesh.bounding_box_diagonal();
    let grid = PositionGrid::new(mesh.positions(), tolerance);
    let mut out = Vec::new();
    for (k, p) in selection.positions().iter().enumerate() {
        let before = out.len();
        grid.matches(*p, &mut out);
        if out.len() == before {
            anyhow::bail!(
                "{}: vertex {k} ({}, {}, {}) of the selection is not a vertex of the mesh \
                 (none within {tolerance:.3e}, 1e-6 of its bounding-box diagonal)",
                path.display(),
                p.x,
                p.y,
                p.z
            );
        }
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// Mesh vertices hashed by position into cells as wide as the matching
/// tolerance, so a query looks at its cell and the 26 around it.
struct PositionGrid<'a> {
    positions: &'a [glam::DVec3],
    tolerance: f64,
    cells: std::collections::HashMap<[i64; 3], Vec<u32>>,
}

impl<'a> PositionGrid<'a> {
    fn new(positions: &'a [glam::DVec3], tolerance: f64) -> Self {
        let mut grid = Self {
            positions,
            tolerance,
            cells: std::collections::HashMap::new(),
        };
        for (v, p) in positions.iter().enumerate() {
            grid.cells.entry(grid.cell(*p)).or_default().push(v as u32);
        }
        grid
    }

    /// The cell of `p`; with a zero tolerance (a mesh of one point) the
    /// exact coordinates.
    fn cell(&self, p: glam::DVec3) -> [i64; 3] {
        if self.tolerance > 0.0 {
            (p / self.tolerance).floor().as_i64vec3().to_array()
        } else {
            p.to_array().map(|c| c.to_bits() as i64)
        }
    }

    /// Pushes every vertex within the tolerance of `p`.
    fn matches(&self, p: glam::DVec3, out: &mut Vec<usize>) {
        let c = self.cell(p);
        let reach: i64 = if self.tolerance > 0.0 { 1 } else { 0 };
        for dx in -reach..=reach {
            for dy in -reach..=reach {
                for dz in -reach..=reach {
                    let key = [c[0] + dx, c[1] + dy, c[2] + dz];
                    for &v in self.cells.get(&key).into_iter().flatten() {
                        if (self.positions[v as usize] - p).length() <= self.tolerance {
                            out.push(v as usize);
                        }
                    }
                }
            }
        }
    }
}

/// The crease-edge mask of the job's topology from `--crease-angle` and
/// `--creases` (their union; the file names input vertices).
pub(crate) fn build_creases(ui: &Ui, job: &Job, o: &CreaseOptions) -> Result<Vec<bool>> {
    let (mesh, topology) = (job.mesh(), &job.topology);
    if o.crease_angle.is_none() && o.creases.is_none() {
        return Ok(Vec::new());
    }
    let mut creases = vec![false; topology.edges().len()];
    if let Some(angle) = o.crease_angle {
        let by_angle = creases_by_angle(mesh, topology, angle).map_err(|e| usage(e.to_string()))?;
        creases.iter_mut().zip(by_angle).for_each(|(c, b)| *c |= b);
    }
    if let Some(path) = &o.creases {
        let pairs: Vec<(usize, usize)> = read_index_file(path, 2, mesh.vertex_count(), "vertex")?
            .into_iter()
            .map(|v| {
                let v = job.vertex_ids(v);
                (v[0], v[1])
            })
            .collect();
        let given =
            creases_from_pairs(topology, &pairs).with_context(|| format!("{}", path.display()))?;
        creases.iter_mut().zip(given).for_each(|(c, b)| *c |= b);
    }
    if !ui.quiet {
        let found = creases.iter().filter(|&&c| c).count();
        let how =
            match o.crease_angle {
                Some(angle) => format!(
                " (dihedral angle above {angle}° on normals pre-filtered by {} bilateral steps{})",
                meshfilter::creases::CREASE_PREFILTER_STEPS,
                if o.creases.is_some() { ", and the file's" } else { "" }
            ),
                None => " (from the file)".into(),
            };
        println!("creases: {found} of {} edges{how}", creases.len());
    }
    Ok(creases)
}

/// A product-form filter from `--{prefix}-filter/-lambda/-mu/-steps/-lambdas`.
pub(crate) fn product_filter(
    prefix: &str,
    kind: NormalFilterArg,
    lambda: f64,
    mu: Option<f64>,
    steps: usize,
    lambdas: &Option<Vec<f64>>,
) -> Result<Filter> {
    let wrap = |r: meshfilter::Result<Filter>| r.map_err(|e| usage(e.to_string()));
    if lambdas.is_some() && kind != NormalFilterArg::List {
        return Err(usage(format!(
            "--{prefix}-lambdas applies to --{prefix}-filter list only"
        )));
    }
    if mu.is_some() && kind != NormalFilterArg::Taubin {
        return Err(usage(format!(
            "--{prefix}-mu applies to --{prefix}-filter taubin only"
        )));
    }
    let kind = match kind {
        NormalFilterArg::Laplacian => ProductKind::Laplacian,
        NormalFilterArg::Taubin => ProductKind::Taubin,
        NormalFilterArg::List => {
            if lambdas.is_none() {
                return Err(usage(format!(
                    "--{prefix}-filter list needs --{prefix}-lambdas L1,L2,..."
                )));
            }
            ProductKind::List
        }
    };
    wrap(Filter::product(kind, lambda, mu, steps, lambdas.clone()))
}

/// The normal filter from `--normal-*` flags (product form only).
/// (`default_steps` when `--normal-steps` is not given).
pub(crate) fn normal_filter(o: &NormalOptions, default_steps: usize) -> Result<Filter> {
    let mode = ModeDefaults::for_mode(o.weights() == NormalWeightsArg::Guided);
    let steps = o
        .normal_steps
        .unwrap_or(mode.normal_steps.unwrap_or(default_steps));
    product_filter(
        "normal",
        o.normal_filter,
        o.normal_lambda.unwrap_or(mode.normal_lambda),
        o.normal_mu,
        steps,
        &o.normal_lambdas,
    )
}

/// The sphere operator of the job's mesh from the `--normal-*`,
/// `--neighbours`, `--fix-faces` flags and a crease mask.
pub(crate) fn sphere_operator(
    job: &Job,
    o: &NormalOptions,
    creases: Vec<bool>,
) -> Result<SphereLaplacian> {
    let (weights, neighbours) = normal_weights(o)?;
    let c = face_constraints(job, o, creases)?;
    SphereLaplacian::new(job.mesh(), &job.topology, weights, neighbours, &c)
        .map_err(|e| usage(e.to_string()))
}

/// Weights and neighbourhoods from `--normal-weights`, `--sigma-*`, `--neighbours`.
pub(crate) fn normal_weights(o: &NormalOptions) -> Result<(NormalWeights, FaceNeighbours)> {
    use meshfilter::laplacian::sphere::{DEFAULT_GUIDED_SIGMA_S, DEFAULT_SIGMA_R, DEFAULT_SIGMA_S};
    let weights = match o.weights() {
        NormalWeightsArg::Uniform => NormalWeights::Uniform,
        NormalWeightsArg::Area => NormalWeights::Area,
        NormalWeightsArg::Bilateral => NormalWeights::Bilateral {
            sigma_c: o.sigma_c,
            sigma_s: o.sigma_s.unwrap_or(DEFAULT_SIGMA_S),
        },
        NormalWeightsArg::Guided => NormalWeights::Guided {
            sigma_s: o.sigma_s.unwrap_or(DEFAULT_GUIDED_SIGMA_S),
            sigma_r: o.sigma_r.unwrap_or(DEFAULT_SIGMA_R),
        },
    };
    let only =
        |flag: &str, modes: &str| usage(format!("{flag} applies to --normal-weights {modes} only"));
    if o.weights() != NormalWeightsArg::Bilateral && o.sigma_c.is_some() {
        return Err(only("--sigma-c", "bilateral"));
    }
    if o.sigma_s.is_some()
        && !matches!(
            o.weights(),
            NormalWeightsArg::Bilateral | NormalWeightsArg::Guided
        )
    {
        return Err(only("--sigma-s", "bilateral and guided"));
    }
    if o.weights() != NormalWeightsArg::Guided && o.sigma_r.is_some() {
        return Err(only("--sigma-r", "guided"));
    }
    let default = if o.weights() == NormalWeightsArg::Guided {
        NeighboursArg::Radius
    } else {
        NeighboursArg::Edge
    };
    let neighbours = match o.neighbours.unwrap_or(default) {
        NeighboursArg::Edge => FaceNeighbours::Edge,
        NeighboursArg::Vertex => FaceNeighbours::Vertex,
        NeighboursArg::Radius => FaceNeighbours::Radius(o.radius),
    };
    Ok((weights, neighbours))
}

/// Fixed faces (`--fix-faces`, a file of input faces) and the crease cuts.
pub(crate) fn face_constraints(
    job: &Job,
    o: &NormalOptions,
    creases: Vec<bool>,
) -> Result<FaceConstraints> {
    let faces = job.mesh().face_count();
    let mut c = FaceConstraints::none().with_creases(creases);
    match o.fix_faces.as_deref() {
        None => {}
        Some("boundary") => c = c.with_boundary_fixed(&job.topology),
        Some(file) => {
            let ids: Vec<usize> = read_index_file(Path::new(file), 1, faces, "face")?
                .into_iter()
                .map(|v| v[0])
                .collect();
            c = c.with_fixed(faces, &job.face_ids(ids))?;
        }
    }
    Ok(c)
}

/// The phase-2 integration of `--integrate`, `--fidelity` and `--solver`.
/// The Cholesky factor may take half of the memory limit (`--max-memory`,
/// or the memory available): the other half is the mesh's and the
/// solver's vectors.
pub(crate) fn integration(
    ui: &crate::ui::Ui,
    arg: crate::args::IntegrateArg,
    fidelity: Option<f64>,
    solver: Option<crate::args::SolverArg>,
    rigidity: Option<f64>,
) -> Result<meshfilter::integrate::Integration> {
    use crate::args::SolverArg;
    use meshfilter::integrate::{Integration, SolveMethod, SolveOptions};
    match arg {
        crate::args::IntegrateArg::Steps
            if fidelity.is_some() || solver.is_some() || rigidity.is_some() =>
        {
            Err(usage(
                "--fidelity, --solver and --rigidity apply to --integrate solve only",
            ))
        }
        crate::args::IntegrateArg::Steps => Ok(Integration::Steps),
        crate::args::IntegrateArg::Solve => {
            let method = match solver.unwrap_or(SolverArg::Auto) {
                SolverArg::Auto => SolveMethod::Auto,
                SolverArg::Cholesky => SolveMethod::Cholesky,
                SolverArg::Cg => SolveMethod::ConjugateGradient,
            };
            let mut options = SolveOptions::with_choices(fidelity, rigidity, method);
            if let Some(limit) = ui.max_memory.or_else(crate::memory::available) {
                options = options.with_max_factor_bytes(limit / 2);
            }
            Ok(Integration::Solve(options))
        }
    }
}

/// A library error as a usage error (exit 2) when a parameter was at fault.
pub(crate) fn parameter_errors_as_usage(e: meshfilter::Error) -> anyhow::Error {
    match e {
        meshfilter::Error::InvalidParameter { .. } => usage(e.to_string()),
        e => anyhow::Error::new(e),
    }
}

/// Prints ψ before and after phase 2 and the solver's report.
pub(crate) fn print_integration_report(
    against: &str,
    psi_before: f64,
    psi_after: f64,
    solve: Option<meshfilter::integrate::SolveReport>,
) {
    println!("psi (eq. 22) against {against}: {psi_before:.6e} -> {psi_after:.6e}");
    if let Some(s) = solve {
        let method = match s.method {
            meshfilter::integrate::SolveMethod::Cholesky => format!(
                "sparse Cholesky ({} MB factor) and",
                s.factor_bytes.div_ceil(1 << 20)
            ),
            _ => "Jacobi-preconditioned".to_string(),
        };
        println!(
            "solve: {method} {} conjugate-gradient iterations, relative residual {:.2e}{}, integrability psi/|X|^2 = {:.3e}",
            s.iterations,
            s.relative_residual,
            if s.converged() { "" } else { " (not converged)" },
            s.integrability
        );
    }
}

/// Per-face normals stored in `path` (PLY face properties nx ny nz), for
/// the faces of `mesh` (read from `mesh_path`): their count must match and
/// every normal be finite.
pub(crate) fn read_face_normals(
    ui: &crate::ui::Ui,
    path: &Path,
    mesh: &Mesh,
    mesh_path: &Path,
) -> Result<Vec<glam::DVec3>> {
    let file = crate::ui::load(ui, path, None)?;
    let normals = file.face_normals.ok_or_else(|| {
        anyhow::anyhow!(
            "{}: no per-face normals (PLY face properties nx ny nz, as written by `meshfilter normals`)",
            path.display()
        )
    })?;
    if normals.len() != mesh.face_count() {
        anyhow::bail!(
            "{}: {} face normals, but {} has {} faces",
            path.display(),
            normals.len(),
            mesh_path.display(),
            mesh.face_count()
        );
    }
    check_finite_normals(path, &normals)?;
    Ok(normals)
}

/// Fails, naming `source` and the face, on a non-finite normal.
pub(crate) fn check_finite_normals(source: &Path, normals: &[glam::DVec3]) -> Result<()> {
    match normals.iter().position(|n| !n.is_finite()) {
        Some(f) => anyhow::bail!(
            "{}: face {f} has a non-finite normal ({}, {}, {})",
            source.display(),
            normals[f].x,
            normals[f].y,
            normals[f].z
        ),
        None => Ok(()),
    }
}

/// The vertices of the job's mesh phase 2 holds fixed: the boundary when
/// `boundary_fixed`, and those of the `--fix` file. Returns `(fixed,
/// pinned)`, `pinned` the `--fix` vertices alone.
pub(crate) fn fixed_and_pinned(
    job: &Job,
    boundary_fixed: bool,
    fix: Option<&Path>,
) -> Result<(Vec<bool>, Vec<bool>)> {
    let ids = match fix {
        Some(path) => job.vertex_ids(read_fixed_vertices(path, &job.input)?),
        None => Vec::new(),
    };
    Ok(meshfilter::denoise::fixed_and_pinned(
        &job.topology,
        boundary_fixed,
        &ids,
    )?)
}

/// The edge costs of `--weights`.
pub(crate) fn edge_cost(w: WeightsArg) -> EdgeCost {
    match w {
        WeightsArg::Uniform => EdgeCost::Uniform,
        WeightsArg::Fujiwara => EdgeCost::Fujiwara,
        WeightsArg::Cotan => EdgeCost::Cotangent,
    }
}

/// Turns the filter flags into a [`Filter`], rejecting flags that do not
/// apply to the chosen family (silently ignoring them would mislead).
pub(crate) fn build_filter(f: &FilterOptions) -> Result<Filter> {
    let reject = |flag: &str, present: bool| -> Result<()> {
        if present {
            Err(usage(
                format!("{flag} does not apply to --filter {:?}", f.filter).to_lowercase(),
            ))
        } else {
            Ok(())
        }
    };
    let wrap = |r: meshfilter::Result<Filter>| r.map_err(|e| usage(e.to_string()));
    let steps = f.steps;
    match f.filter {
        FilterArg::Laplacian => {
            reject("--mu", f.mu.is_some())?;
            reject("--pass-band", f.pass_band.is_some())?;
            reject("--lambdas", f.lambdas.is_some())?;
            wrap(Filter::laplacian(f.lambda, steps.unwrap_or(10)))
        }
        FilterArg::Taubin => {
            reject("--lambdas", f.lambdas.is_some())?;
            let steps = steps.unwrap_or(10);
            match (f.mu, f.pass_band) {
                (Some(_), Some(_)) => Err(usage("give either --mu or --pass-band, not both")),
                (None, Some(kpb)) => wrap(Filter::taubin_pass_band(f.lambda, kpb, steps)),
                (mu, None) => wrap(Filter::taubin(f.lambda, mu.unwrap_or(TAUBIN_MU), steps)),
            }
        }
        FilterArg::Sinc => {
            reject("--mu", f.mu.is_some())?;
            reject("--lambdas", f.lambdas.is_some())?;
            let window = match f.window {
                WindowArg::Hamming => Window::Hamming,
                WindowArg::Hanning => Window::Hanning,
                WindowArg::Blackman => Window::Blackman,
                WindowArg::Nuttall => Window::Nuttall,
            };
            wrap(Filter::windowed_sinc(
                f.pass_band.unwrap_or(0.1),
                steps.unwrap_or(20),
                window,
            ))
        }
        FilterArg::List => {
            reject("--mu", f.mu.is_some())?;
            reject("--pass-band", f.pass_band.is_some())?;
            reject("--steps", steps.is_some())?;
            let lambdas = f
                .lambdas
                .clone()
                .ok_or_else(|| usage("--filter list needs --lambdas L1,L2,..."))?;
            wrap(Filter::list(lambdas))
        }
    }
}

/// Warns about a filter that amplifies some frequencies by more than 10 %.
pub(crate) fn warn_gain(ui: &Ui, filter: &Filter) {
    let gain = filter.max_gain();
    if gain > 1.1 {
        let gain = if gain < 1e6 {
            format!("{gain:.3}")
        } else {
            format!("{gain:.3e}")
        };
        ui.warn(&format!(
            "this filter amplifies some frequencies by up to {gain}x (|f(k)| > 1 on [0, 2]): \
             the result may be rough or blow up"
        ));
    }
}

/// Builds constraints on the job's mesh from the operator flags.
pub(crate) fn build_constraints(ui: &Ui, job: &Job, o: &OperatorOptions) -> Result<Constraints> {
    if o.refresh_every == 0 {
        return Err(usage("--refresh-every must be at least 1"));
    }
    let boundary = match o.boundary {
        BoundaryArg::Free => BoundaryMode::Free,
        BoundaryArg::Fixed => BoundaryMode::Fixed,
        BoundaryArg::Project => BoundaryMode::Project,
        BoundaryArg::Curve => BoundaryMode::Curve,
    };
    let mut c = Constraints::none().with_boundary(boundary);
    if let Some(path) = &o.fix {
        let ids = job.vertex_ids(read_fixed_vertices(path, &job.input)?);
        c = c.with_fixed(job.mesh().vertex_count(), &ids)?;
    }
    let creases = build_creases(ui, job, &o.creases)?;
    Ok(c.with_creases(creases))
}
