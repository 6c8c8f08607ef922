//! The CLI's one translation between flags and the library's request: the
//! `denoise` and `normals` flags become a [`DenoiseRequest`] /
//! [`NormalRequest`], the files they name become its selections, and a
//! library error about a knob is spelled with the flag's name.
//!
//! Nothing here knows a default or a preset: resolving the request is the
//! library's ([`DenoiseRequest::resolve`]).

use super::job::Job;
use super::shared::{cli_error, crease_pairs, fixed_faces, read_fixed_vertices};
use crate::args::{
    CreaseOptions, DenoiseArgs, DenoiseBoundaryArg, IntegrateArg, NeighboursArg, NormalFilterArg,
    NormalOptions, NormalWeightsArg, PresetArg, PresmoothFilterArg, SolverArg, VertexUpdateArg,
};
use crate::ui::usage;
use anyhow::Result;
use meshfilter::denoise::request::{
    BoundaryHandling, IntegrateMode, Neighbourhood, PresmoothKind, ScheduleKind, SolverChoice,
    VertexUpdate, WeightMode,
};
use meshfilter::denoise::{DenoiseRequest, NormalRequest, Preset};
use meshfilter::laplacian::constraints::FaceConstraints;
use meshfilter::laplacian::sphere::{SphereLaplacian, SphereSetup};

fn schedule(k: NormalFilterArg) -> ScheduleKind {
    match k {
        NormalFilterArg::Laplacian => ScheduleKind::Laplacian,
        NormalFilterArg::Taubin => ScheduleKind::Taubin,
        NormalFilterArg::List => ScheduleKind::List,
    }
}

/// The phase-1 knobs of `normals` and `denoise`.
pub(crate) fn normal_request(n: &NormalOptions, c: &CreaseOptions) -> NormalRequest {
    let mut r = NormalRequest::default();
    r.normal_filter = n.normal_filter.map(schedule);
    r.normal_steps = n.normal_steps;
    r.normal_lambda = n.normal_lambda;
    r.normal_mu = n.normal_mu;
    r.normal_lambdas = n.normal_lambdas.clone();
    r.normal_weights = n.normal_weights.map(|w| match w {
        NormalWeightsArg::Uniform => WeightMode::Uniform,
        NormalWeightsArg::Area => WeightMode::Area,
        NormalWeightsArg::Bilateral => WeightMode::Bilateral,
        NormalWeightsArg::Guided => WeightMode::Guided,
    });
    r.spatial_sigma = n.spatial_sigma;
    r.range_sigma = n.range_sigma;
    r.neighbours = n.neighbours.map(|k| match k {
        NeighboursArg::Edge => Neighbourhood::Edge,
        NeighboursArg::Vertex => Neighbourhood::Vertex,
        NeighboursArg::Radius => Neighbourhood::Radius,
    });
    r.radius = n.radius;
    r.fix_boundary_faces =
        (n.fix_boundary_faces || n.fix_faces.as_deref() == Some("boundary")).then_some(true);
    r.crease_angle = c.crease_angle;
    r
}

/// The knobs of `denoise` (its selections come from files: [`add_selections`]).
pub(crate) fn denoise_request(a: &DenoiseArgs) -> DenoiseRequest {
    let mut r = DenoiseRequest::default();
    r.preset = a.preset.map(|p| match p {
        PresetArg::Fig1 => Preset::Fig1,
        PresetArg::Organic => Preset::Organic,
        PresetArg::Cad => Preset::Cad,
        PresetArg::Auto => Preset::Auto,
    });
    r.normals = normal_request(&a.normals, &a.creases);
    r.vertex_filter = a.vertex_filter.map(schedule);
    r.vertex_steps = a.vertex_steps;
    r.vertex_lambda = a.vertex_lambda;
    r.vertex_mu = a.vertex_mu;
    r.vertex_lambdas = a.vertex_lambdas.clone();
    r.vertex_update = a.vertex_update.map(|u| match u {
        VertexUpdateArg::Anisotropic => VertexUpdate::Anisotropic,
        VertexUpdateArg::Sun => VertexUpdate::Sun,
    });
    r.rounds = a.rounds;
    r.integrate = a.integrate.map(|i| match i {
        IntegrateArg::Steps => IntegrateMode::Steps,
        IntegrateArg::Solve => IntegrateMode::Solve,
    });
    r.fidelity = a.fidelity;
    r.solver = a.solver.map(|s| match s {
        SolverArg::Auto => SolverChoice::Auto,
        SolverArg::Cholesky => SolverChoice::Cholesky,
        SolverArg::Cg => SolverChoice::Cg,
    });
    r.rigidity = a.rigidity;
    r.boundary = Some(match a.boundary {
        DenoiseBoundaryArg::Fixed => BoundaryHandling::Fixed,
        DenoiseBoundaryArg::Free => BoundaryHandling::Free,
    });
    r.presmooth_boundary = (a.presmooth_boundary > 0).then_some(a.presmooth_boundary);
    r.presmooth_filter = a.presmooth_filter.map(|f| match f {
        PresmoothFilterArg::Laplacian => PresmoothKind::Laplacian,
        PresmoothFilterArg::Taubin => PresmoothKind::Taubin,
    });
    r.presmooth_steps = a.presmooth_steps;
    r.allow_flips = a.allow_flips.then_some(true);
    r
}

/// The selections of `denoise`, read from the files its flags name.
pub(crate) fn add_selections(r: &mut DenoiseRequest, job: &Job, a: &DenoiseArgs) -> Result<()> {
    if let Some(path) = &a.fix {
        r.fixed_vertices = job.vertex_ids(read_fixed_vertices(path, job.input())?);
    }
    r.fixed_faces = fixed_faces(job, a.normals.fix_faces.as_deref())?;
    r.crease_pairs = crease_pairs(job, a.creases.creases.as_deref())?;
    Ok(())
}

/// The sphere operator of the job's mesh from the phase-1 flags
/// (resolved by the library's [`NormalRequest`]) and a crease mask.
pub(crate) fn sphere_operator(
    job: &Job,
    request: &NormalRequest,
    fix_faces: Option<&str>,
    creases: Vec<bool>,
) -> Result<SphereLaplacian> {
    let s = sphere_setup(job, request, fix_faces, creases)?;
    SphereLaplacian::new(
        job.mesh(),
        &job.topology,
        s.weights,
        s.neighbours,
        &s.constraints,
    )
    .map_err(|e| usage(e.to_string()))
}

/// What [`sphere_operator`] builds its operator from: the weights, the
/// neighbourhoods and the whole mesh's face constraints (creases, the
/// fixed faces, the boundary's when asked), for a run in tiles.
pub(crate) fn sphere_setup(
    job: &Job,
    request: &NormalRequest,
    fix_faces: Option<&str>,
    creases: Vec<bool>,
) -> Result<SphereSetup> {
    let (weights, neighbours, _) = request
        .weights_on(job.mesh(), &job.topology)
        .map_err(cli_error)?;
    let mut c = FaceConstraints::none().with_creases(creases);
    if request.fix_boundary_faces == Some(true) {
        c = c.with_boundary_fixed(&job.topology);
    }
    let fixed = fixed_faces(job, fix_faces)?;
    if !fixed.is_empty() {
        c = c.with_fixed(job.mesh().face_count(), &fixed)?;
    }
    Ok(SphereSetup {
        weights,
        neighbours,
        constraints: c,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::commands::shared::flag;
    use clap::CommandFactory;

    #[test]
    fn every_knob_of_the_library_is_a_flag_of_denoise() {
        let cli = crate::args::Cli::command();
        let denoise = cli.find_subcommand("denoise").unwrap();
        let flags: Vec<String> = denoise
            .get_arguments()
            .filter_map(|a| a.get_long().map(|l| format!("--{l}")))
            .collect();
        for k in meshfilter::denoise::KNOBS {
            assert!(
                flags.contains(&flag(k.name)),
                "denoise has no flag {} for the knob {}",
                flag(k.name),
                k.name
            );
        }
        for selection in ["fixed_vertices", "fixed_faces", "crease_pairs"] {
            let f = flag(selection);
            assert!(flags.contains(&f), "{f}");
        }
    }

    #[test]
    fn every_flag_of_denoise_reaches_the_request() {
        use clap::Parser;
        // Each knob given a value other than its default changes the
        // request: no flag is parsed and then dropped.
        let base = crate::args::Cli::parse_from(["meshfilter", "denoise", "in.obj", "-o", "o.obj"]);
        let crate::args::Command::Denoise(base) = base.command else {
            unreachable!()
        };
        let base = denoise_request(&base);
        for (flag, value) in [
            ("--preset", "cad"),
            ("--normal-filter", "taubin"),
            ("--normal-steps", "3"),
            ("--normal-lambda", "0.4"),
            ("--normal-mu", "-0.5"),
            ("--normal-lambdas", "0.5,0.4"),
            ("--normal-weights", "bilateral"),
            ("--spatial-sigma", "2"),
            ("--range-sigma", "0.2"),
            ("--neighbours", "vertex"),
            ("--radius", "3"),
            ("--crease-angle", "40"),
            ("--vertex-filter", "taubin"),
            ("--vertex-steps", "3"),
            ("--vertex-lambda", "0.4"),
            ("--vertex-mu", "-0.5"),
            ("--vertex-lambdas", "0.5"),
            ("--vertex-update", "sun"),
            ("--rounds", "2"),
            ("--integrate", "solve"),
            ("--fidelity", "0.1"),
            ("--solver", "cg"),
            ("--rigidity", "0.1"),
            ("--boundary", "free"),
            ("--presmooth-boundary", "2"),
            ("--presmooth-filter", "taubin"),
            ("--presmooth-steps", "4"),
        ] {
            let cli = crate::args::Cli::parse_from([
                "meshfilter",
                "denoise",
                "in.obj",
                "-o",
                "o.obj",
                flag,
                value,
            ]);
            let crate::args::Command::Denoise(a) = cli.command else {
                unreachable!()
            };
            assert_ne!(denoise_request(&a), base, "{flag} {value}");
        }
        for switch in ["--allow-flips", "--fix-boundary-faces"] {
            let cli = crate::args::Cli::parse_from([
                "meshfilter",
                "denoise",
                "in.obj",
                "-o",
                "o.obj",
                switch,
            ]);
            let crate::args::Command::Denoise(a) = cli.command else {
                unreachable!()
            };
            assert_ne!(denoise_request(&a), base, "{switch}");
        }
    }
}
