//! Pieces shared by the filtering commands: index files, creases, the
//! sphere filter and its constraints, the angular change report.

use crate::args::{CreaseOptions, NeighboursArg, NormalFilterArg, NormalOptions, NormalWeightsArg};
use crate::ui::usage;
use anyhow::{Context, Result};
use meshfilter::constraints::{creases_by_angle, creases_from_pairs};
use meshfilter::filter::{taubin_mu, Filter};
use meshfilter::laplacian::sphere::{
    FaceConstraints, FaceNeighbours, NormalWeights, SphereLaplacian,
};
use meshfilter::{Mesh, Topology};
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

/// The crease-edge mask from `--crease-angle` and `--creases` (their union).
pub(crate) fn build_creases(
    mesh: &Mesh,
    topology: &Topology,
    o: &CreaseOptions,
) -> Result<Vec<bool>> {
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
            .map(|v| (v[0], v[1]))
            .collect();
        let given =
            creases_from_pairs(topology, &pairs).with_context(|| format!("{}", path.display()))?;
        creases.iter_mut().zip(given).for_each(|(c, b)| *c |= b);
    }
    Ok(creases)
}

/// The normal filter from `--normal-*` flags (product form only).
pub(crate) fn normal_filter(o: &NormalOptions) -> Result<Filter> {
    let wrap = |r: meshfilter::Result<Filter>| r.map_err(|e| usage(e.to_string()));
    let only_list = |present: bool, flag: &str| {
        if present && o.normal_filter != NormalFilterArg::List {
            Err(usage(format!(
                "{flag} applies to --normal-filter list only"
            )))
        } else {
            Ok(())
        }
    };
    only_list(o.normal_lambdas.is_some(), "--normal-lambdas")?;
    if o.normal_mu.is_some() && o.normal_filter != NormalFilterArg::Taubin {
        return Err(usage("--normal-mu applies to --normal-filter taubin only"));
    }
    match o.normal_filter {
        NormalFilterArg::Laplacian => wrap(Filter::laplacian(o.normal_lambda, o.normal_steps)),
        NormalFilterArg::Taubin => {
            let mu = match o.normal_mu {
                Some(mu) => mu,
                None => taubin_mu(o.normal_lambda, 0.1).map_err(|e| usage(e.to_string()))?,
            };
            wrap(Filter::taubin(o.normal_lambda, mu, o.normal_steps))
        }
        NormalFilterArg::List => {
            let l = o
                .normal_lambdas
                .clone()
                .ok_or_else(|| usage("--normal-filter list needs --normal-lambdas L1,L2,..."))?;
            wrap(Filter::list(l))
        }
    }
}

/// The sphere operator from the `--normal-*`, `--neighbours`, `--fix-faces`
/// flags and a crease mask.
pub(crate) fn sphere_operator(
    mesh: &Mesh,
    topology: &Topology,
    o: &NormalOptions,
    creases: Vec<bool>,
) -> Result<SphereLaplacian> {
    let weights = match o.normal_weights {
        NormalWeightsArg::Uniform => NormalWeights::Uniform,
        NormalWeightsArg::Area => NormalWeights::Area,
        NormalWeightsArg::Bilateral => NormalWeights::Bilateral {
            sigma_c: o.sigma_c,
            sigma_s: o.sigma_s,
        },
    };
    if o.normal_weights != NormalWeightsArg::Bilateral && o.sigma_c.is_some() {
        return Err(usage(
            "--sigma-c applies to --normal-weights bilateral only",
        ));
    }
    let neighbours = match o.neighbours {
        NeighboursArg::Edge => FaceNeighbours::Edge,
        NeighboursArg::Vertex => FaceNeighbours::Vertex,
    };
    let mut c = FaceConstraints::none().with_creases(creases);
    match o.fix_faces.as_deref() {
        None => {}
        Some("boundary") => c = c.with_boundary_fixed(topology),
        Some(file) => {
            let ids: Vec<usize> = read_index_file(Path::new(file), 1, mesh.face_count(), "face")?
                .into_iter()
                .map(|v| v[0])
                .collect();
            c = c.with_fixed(mesh.face_count(), &ids)?;
        }
    }
    SphereLaplacian::new(mesh, topology, weights, neighbours, &c).map_err(|e| usage(e.to_string()))
}

/// Mean and largest angle in degrees between matching non-zero normals.
pub(crate) fn angular_change(a: &[glam::DVec3], b: &[glam::DVec3]) -> (f64, f64) {
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0usize);
    for (p, q) in a.iter().zip(b) {
        if p.length_squared() > 0.0 && q.length_squared() > 0.0 {
            let angle = p.dot(*q).clamp(-1.0, 1.0).acos().to_degrees();
            sum += angle;
            max = max.max(angle);
            n += 1;
        }
    }
    (if n > 0 { sum / n as f64 } else { 0.0 }, max)
}
