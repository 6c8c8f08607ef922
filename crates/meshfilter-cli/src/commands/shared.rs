//! Pieces shared by the filtering commands, from flags to library values:
//! index files, creases, vertex filters, weights and constraints, the
//! sphere filter and its constraints, phase-2 integration options and
//! report.

use super::job::Job;
use crate::args::{
    BoundaryArg, CreaseOptions, FilterArg, FilterOptions, OperatorOptions, WeightsArg, WindowArg,
};
use crate::ui::{usage, Ui};
use anyhow::{Context, Result};
use meshfilter::filter::{Filter, Window};
use meshfilter::laplacian::constraints::{BoundaryMode, Constraints};
use meshfilter::laplacian::creases::crease_mask;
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

/// The crease-edge mask of the job's topology from `--crease-angle` and
/// `--creases` (their union; the file names input vertices).
pub(crate) fn build_creases(ui: &Ui, job: &Job, o: &CreaseOptions) -> Result<Vec<bool>> {
    let (mesh, topology) = (job.mesh(), &job.topology);
    if o.crease_angle.is_none() && o.creases.is_none() {
        return Ok(Vec::new());
    }
    let pairs: Vec<(usize, usize)> = crease_pairs(job, o.creases.as_deref())?
        .into_iter()
        .map(|[a, b]| (a, b))
        .collect();
    let creases =
        crease_mask(mesh, topology, o.crease_angle, &pairs).map_err(|e| match &o.creases {
            Some(path) if o.crease_angle.is_none() => {
                anyhow::Error::new(e).context(path.display().to_string())
            }
            _ => usage(e.to_string()),
        })?;
    if !ui.quiet {
        let found = creases.iter().filter(|&&c| c).count();
        let how =
            match o.crease_angle {
                Some(angle) => format!(
                " (dihedral angle above {angle}° on normals pre-filtered by {} bilateral steps{})",
                meshfilter::laplacian::creases::CREASE_PREFILTER_STEPS,
                if o.creases.is_some() { ", and the file's" } else { "" }
            ),
                None => " (from the file)".into(),
            };
        println!("creases: {found} of {} edges{how}", creases.len());
    }
    Ok(creases)
}

/// The crease pairs of `--creases FILE`, in the job's numbering.
pub(crate) fn crease_pairs(job: &Job, creases: Option<&Path>) -> Result<Vec<[usize; 2]>> {
    let Some(path) = creases else {
        return Ok(Vec::new());
    };
    Ok(
        read_index_file(path, 2, job.mesh().vertex_count(), "vertex")?
            .into_iter()
            .map(|v| {
                let v = job.vertex_ids(v);
                [v[0], v[1]]
            })
            .collect(),
    )
}

/// The fixed faces of `--fix-faces FILE` (not `boundary`, a knob), in the
/// job's numbering.
pub(crate) fn fixed_faces(job: &Job, fix_faces: Option<&str>) -> Result<Vec<usize>> {
    match fix_faces {
        None | Some("boundary") => Ok(Vec::new()),
        Some(file) => {
            let faces = job.mesh().face_count();
            let ids: Vec<usize> = read_index_file(Path::new(file), 1, faces, "face")?
                .into_iter()
                .map(|v| v[0])
                .collect();
            Ok(job.face_ids(ids))
        }
    }
}

pub(crate) use crate::args::flag;

/// A library error as the CLI reports it: knobs spelled as flags, and a
/// usage error (exit 2) when a parameter was at fault.
pub(crate) fn cli_error(e: meshfilter::Error) -> anyhow::Error {
    match e {
        meshfilter::Error::Request(r) => usage(r.spelled(flag)),
        e => parameter_errors_as_usage(e),
    }
}

/// A message of the library's with its `{knob}`s spelled as flags.
pub(crate) fn spelled(template: &str) -> String {
    meshfilter::error::RequestError::new("", template).spelled(flag)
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
        Some(path) => job.vertex_ids(read_fixed_vertices(path, job.input())?),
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
    use meshfilter::filter::request::{FilterKind, FilterRequest};
    let mut r = FilterRequest::default();
    r.filter = Some(match f.filter {
        FilterArg::Laplacian => FilterKind::Laplacian,
        FilterArg::Taubin => FilterKind::Taubin,
        FilterArg::Sinc => FilterKind::Sinc,
        FilterArg::List => FilterKind::List,
    });
    r.lambda = f.lambda;
    r.mu = f.mu;
    r.pass_band = f.pass_band;
    r.window = f.window.map(|w| match w {
        WindowArg::Hamming => Window::Hamming,
        WindowArg::Hanning => Window::Hanning,
        WindowArg::Blackman => Window::Blackman,
        WindowArg::Nuttall => Window::Nuttall,
    });
    r.steps = f.steps;
    r.lambdas = f.lambdas.clone();
    r.resolve().map_err(cli_error)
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
    match o.refresh_every {
        Some(0) => return Err(usage("--refresh-every must be at least 1")),
        Some(_) if !o.nonlinear => {
            return Err(usage(
                "--refresh-every applies to --nonlinear only (linear weights are never recomputed)",
            ))
        }
        _ => {}
    }
    let boundary = match o.boundary {
        BoundaryArg::Free => BoundaryMode::Free,
        BoundaryArg::Fixed => BoundaryMode::Fixed,
        BoundaryArg::Project => BoundaryMode::Project,
        BoundaryArg::Curve => BoundaryMode::Curve,
    };
    let mut c = Constraints::none().with_boundary(boundary);
    if let Some(path) = &o.fix {
        let ids = job.vertex_ids(read_fixed_vertices(path, job.input())?);
        c = c.with_fixed(job.mesh().vertex_count(), &ids)?;
    }
    let creases = build_creases(ui, job, &o.creases)?;
    Ok(c.with_creases(creases))
}

/// Taubin's λ and μ, as the default filter of `smooth` takes them (for the
/// report).
pub(crate) fn taubin_pair() -> (f64, f64) {
    let f = meshfilter::filter::request::FilterRequest::default()
        .resolve()
        .expect("the default filter is valid");
    let l = f.lambdas().expect("a product-form filter");
    (l[0], l[1])
}
