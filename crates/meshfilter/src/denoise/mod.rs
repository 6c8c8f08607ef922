//! The paper's algorithm (§7, §10, Fig. 1; docs/DESIGN.md §5): smoothing without
//! shrinkage or tangential drift, in two phases.
//!
//! 1. Face normals are filtered on the unit sphere ([`SphereLaplacian`]),
//!    with fixed faces and crease cuts.
//! 2. The linear anisotropic weights `W_ij` are built **once** from the
//!    filtered normals, and the vertex positions are filtered with them
//!    ([`AnisotropicLaplacian`](crate::laplacian::AnisotropicLaplacian)) — a few steps of preconditioned descent on
//!    ψ (the paper), or ψ minimised exactly: both in [`crate::integrate`].
//!
//! Vertices move only along the normals of their faces, so flat parts
//! cannot slide and nothing shrinks the way isotropic smoothing does.
//!
//! With boundary vertices held fixed, a noisy boundary stays noisy; the
//! paper's §11 (Fig. 10) pre-smooths the boundary curves first, with a few
//! Laplacian or Taubin steps along the boundary loops
//! ([`BoundaryPresmoothing`], [`presmooth_boundary`]).
//!
//! Two choices are made from the mesh itself: [`denoise_auto`] keeps the
//! organic or the cad preset's result, and the cad preset
//! ([`DenoiseOptions::cad`]) picks guided filtering's spatial scale
//! ([`scale`]).
//!
//! Holds `request` (the user's choices, [`KNOBS`]), `plan` and `schedule`
//! (resolving them: [`DenoiseRequest::resolve`] → [`Plan`] → [`Plan::run`]),
//! `presets`, `auto`, `scale` and `sample`, and here the two-phase loop
//! and boundary pre-smoothing. Uses [`crate::mesh`], [`crate::laplacian`],
//! [`crate::filter`], [`crate::integrate`] and [`crate::cancel`].

mod auto;
mod plan;
mod presets;
mod presmooth;
pub mod request;
mod sample;
pub mod scale;
mod schedule;
pub mod strength;
pub mod tiled;
pub use auto::{
    denoise_auto, judge_on_sample, AutoChoice, Restore, AUTO_BOOTSTRAP_SEED, AUTO_EXCESS_TURN,
    AUTO_FLAT_DEG, AUTO_FLAT_EXCESS, AUTO_FLAT_RATIO, AUTO_SAMPLE_ABOVE, AUTO_SAMPLE_MARGIN,
    AUTO_SAMPLE_REGIONS, AUTO_SAMPLE_REGION_FACES,
};
pub use plan::{ForcedPreset, DEFAULT_BOUNDARY};
pub use plan::{Plan, Report};
pub use presets::{
    defaults_text, knob_help, preset_name, preset_values, ModeDefaults, LISTED_PRESETS,
};
pub use presmooth::presmooth_boundary;
pub use request::{DenoiseRequest, NormalRequest, Preset, RequestError, KNOBS};
pub use scale::{
    ScaleChoice, WIDE_GUIDED_RADIUS, WIDE_GUIDED_SIGMA_R, WIDE_GUIDED_SIGMA_S,
    WIDE_SCALE_DISCREPANCY,
};
pub use schedule::{AutoPlan, ConstraintPlan, Phase2Plan, RunPlan, SchedulePlan, WeightsPlan};
pub use strength::{RoundsChoice, StrengthChoice};

use crate::error::{Error, Result};
use crate::filter::smooth::{apply_filter_in, LoopOptions};
use crate::filter::Filter;
use crate::integrate::{integrate_normals_with, Integration, Phase2, Phase2Buffers, SolveReport};
use crate::laplacian::constraints::FaceConstraints;
use crate::laplacian::sphere::{FaceNeighbours, NormalWeights, WholeMeshUnits};
use crate::laplacian::SphereLaplacian;
use crate::mesh::geometry::face_normals_into;
use crate::mesh::orientation::{restore_towards_normals, Restored};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;

/// Everything [`denoise`] needs: what a [`Plan`] runs. The tool's default
/// is not this type's: it is [`DenoiseRequest::default`], resolved
/// ([`DenoiseRequest::resolve`]). Default ([`DenoiseOptions::new`] with the
/// paper's Fig. 1 schedules): 4 normal steps λ = 0.5 with uniform weights
/// over edge neighbours, 10 vertex steps λ = 0.5, no constraints, steps
/// (not the exact solve), no boundary pre-smoothing. [`DenoiseOptions::fig1`]
/// adds Fig. 1's fixed boundary.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct DenoiseOptions {
    /// Phase 1 schedule (product form).
    pub normal_filter: Filter,
    /// Phase 1 dual-graph weights.
    pub normal_weights: NormalWeights,
    /// Phase 1 neighbourhoods.
    pub neighbours: FaceNeighbours,
    /// Fixed faces and crease cuts of phase 1.
    pub face_constraints: FaceConstraints,
    /// Phase 2 schedule (ignored by [`Integration::Solve`]).
    pub vertex_filter: Filter,
    /// Vertices that do not move (empty, or one flag per vertex).
    pub fixed_vertices: Vec<bool>,
    /// Steps or exact solve.
    pub integration: Integration,
    /// Smooth the boundary curves before phase 1 (paper Fig. 10); `None`
    /// in the paper's Fig. 1.
    pub boundary_presmoothing: Option<BoundaryPresmoothing>,
    /// Smooth the whole mesh with this filter (uniform weights, the fixed
    /// vertices held) before phase 1, after the boundary pre-smoothing:
    /// the normals phase 1 filters then come from less noisy faces
    /// (`presmooth_steps`; `None` in the paper's Fig. 1).
    pub presmooth: Option<Filter>,
    /// Rounds of both phases (≥ 1; 1 is the paper's): each round filters
    /// the normals of the previous round's result and integrates them,
    /// the scheme of guided normal filtering (20 rounds of one normal step
    /// and 10 vertex steps in Zhang et al. 2015).
    pub rounds: usize,
    /// Move the vertices of faces the filter turned over back towards the
    /// input until none is ([`crate::mesh::orientation`]; default true).
    pub keep_orientation: bool,
    /// With [`NormalWeights::Guided`]: also filter at the wide spatial
    /// scale ([`WIDE_GUIDED_RADIUS`], [`WIDE_GUIDED_SIGMA_S`],
    /// [`WIDE_GUIDED_SIGMA_R`]) instead of the weights and neighbourhoods
    /// given, and keep that result when it passes the discrepancy check of
    /// [`ScaleChoice`] (default false; [`DenoiseOptions::cad`] sets it).
    pub choose_scale: bool,
}

/// Pre-smoothing of boundary curves (paper §11, Fig. 10): boundary vertices
/// are smoothed as curves, along their boundary neighbours only (uniform
/// weights), while every other vertex stays put; vertices where boundary
/// loops meet (not exactly two boundary neighbours) do not move either.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct BoundaryPresmoothing {
    /// The schedule along the boundary (the paper shows 2 Laplacian steps
    /// and 2 Taubin steps).
    pub filter: Filter,
    /// Boundary vertices that must not move during the pre-smoothing
    /// either (one flag per vertex, or empty).
    pub pinned: Vec<bool>,
}

impl BoundaryPresmoothing {
    /// Pre-smoothing with `filter`, no vertex pinned.
    pub fn new(filter: Filter) -> Self {
        Self {
            filter,
            pinned: Vec::new(),
        }
    }

    /// Pins boundary vertices (one flag per vertex).
    pub fn with_pinned(mut self, pinned: Vec<bool>) -> Self {
        self.pinned = pinned;
        self
    }
}

impl Default for DenoiseOptions {
    fn default() -> Self {
        Self::new(
            Filter::laplacian(0.5, 4).expect("valid"),
            Filter::laplacian(0.5, 10).expect("valid"),
        )
    }
}

impl DenoiseOptions {
    /// The two schedules, everything else as in [`Default`]: uniform
    /// weights over edge neighbours, no constraints, steps, no
    /// pre-smoothing.
    pub fn new(normal_filter: Filter, vertex_filter: Filter) -> Self {
        Self {
            normal_filter,
            normal_weights: NormalWeights::Uniform,
            neighbours: FaceNeighbours::Edge,
            face_constraints: FaceConstraints::none(),
            vertex_filter,
            fixed_vertices: Vec::new(),
            integration: Integration::Steps,
            boundary_presmoothing: None,
            presmooth: None,
            rounds: 1,
            keep_orientation: true,
            choose_scale: false,
        }
    }

    /// Guided normal filtering with the reference code's defaults
    /// (`--preset cad --spatial-sigma 1` on the CLI): the weights of
    /// [`NormalWeights::Guided`] with the default σ_s and σ_r over radius
    /// neighbourhoods, and the schedule of [`ModeDefaults::of`]
    /// (20 rounds of one λ = 1 normal step and 10 steps of Sun et al.'s
    /// update).
    pub fn guided() -> Self {
        use crate::laplacian::sphere::{
            DEFAULT_GUIDED_RADIUS, DEFAULT_GUIDED_SIGMA_S, DEFAULT_SIGMA_R,
        };
        let mode = ModeDefaults::of(request::WeightMode::Guided);
        let steps = mode.normal_steps.expect("guided sets its normal steps");
        let mut o = Self::new(
            Filter::laplacian(mode.normal_lambda, steps).expect("valid"),
            Filter::laplacian(1.0, 10).expect("valid"),
        );
        o.normal_weights = NormalWeights::Guided {
            sigma_s: DEFAULT_GUIDED_SIGMA_S,
            sigma_r: DEFAULT_SIGMA_R,
        };
        o.neighbours = FaceNeighbours::Radius(DEFAULT_GUIDED_RADIUS);
        o.integration = Integration::SunSteps;
        o.rounds = mode.rounds;
        o
    }

    /// Sets [`DenoiseOptions::keep_orientation`].
    pub fn with_keep_orientation(mut self, keep: bool) -> Self {
        self.keep_orientation = keep;
        self
    }

    /// The paper's Fig. 1: 4 normal steps with λ = 0.5 (uniform weights,
    /// edge neighbours), then 10 vertex steps with λ = 0.5; boundary faces
    /// and boundary vertices fixed; faces it turns over are left so, as in
    /// the paper.
    pub fn fig1(topology: &Topology) -> Self {
        Self {
            normal_filter: Filter::laplacian(0.5, 4).expect("valid"),
            normal_weights: NormalWeights::Uniform,
            neighbours: FaceNeighbours::Edge,
            face_constraints: FaceConstraints::none().with_boundary_fixed(topology),
            vertex_filter: Filter::laplacian(0.5, 10).expect("valid"),
            fixed_vertices: topology.boundary_vertices().to_vec(),
            integration: Integration::Steps,
            boundary_presmoothing: None,
            presmooth: None,
            rounds: 1,
            // The paper's algorithm as printed.
            keep_orientation: false,
            choose_scale: false,
        }
    }

    /// The organic preset on `mesh` (`--preset organic`), resolved by
    /// [`DenoiseRequest`], the one place that knows the presets' values.
    /// The tool's default (`auto`) is [`DenoiseRequest::default`]
    /// resolved, which may run this or the cad preset.
    ///
    /// # Errors
    /// As [`DenoiseRequest::resolve`].
    pub fn organic(mesh: &Mesh, topology: &Topology) -> Result<Self> {
        let request = DenoiseRequest {
            preset: Some(Preset::Organic),
            ..Default::default()
        };
        Ok(request.resolve(mesh, topology)?.options()[0].clone())
    }

    /// The cad preset (`--preset cad`): [`DenoiseOptions::guided`] with
    /// the choice of spatial scale ([`DenoiseOptions::choose_scale`]).
    pub fn cad() -> Self {
        Self {
            choose_scale: true,
            ..Self::guided()
        }
    }

    /// How many times [`denoise`] runs the whole schedule on a mesh of
    /// `face_count` faces and reports it through its `progress` callback
    /// (the total of a progress bar): 2 when it chooses the scale on the
    /// whole mesh (both scales run), else 1 (a mesh of more than
    /// [`AUTO_SAMPLE_ABOVE`] faces is judged on a sample, silently).
    pub fn runs_reported(&self, face_count: usize) -> usize {
        if scale::wide(self).is_some() && face_count <= AUTO_SAMPLE_ABOVE {
            2
        } else {
            1
        }
    }
}

/// What [`denoise`] produced.
#[derive(Debug, Clone)]
pub struct Denoised {
    /// New vertex positions (same order).
    pub positions: Vec<DVec3>,
    /// The filtered face normals (phase 1).
    pub normals: Vec<DVec3>,
    /// ψ, against the filtered normals, of the positions phase 2 starts
    /// from (the input's, or the boundary-presmoothed ones; with several
    /// rounds, the last round's).
    pub psi_before: f64,
    /// ψ of the result against the filtered normals.
    pub psi_after: f64,
    /// The solver's report for [`Integration::Solve`].
    pub solve: Option<SolveReport>,
    /// What keeping the faces' orientation took
    /// ([`DenoiseOptions::keep_orientation`]).
    pub restored: Restored,
    /// The spatial scale chosen ([`DenoiseOptions::choose_scale`]; `None`
    /// when none was).
    pub scale: Option<ScaleChoice>,
}

impl Denoised {
    /// Repairs the faces turned over from `input` (the mesh denoised)
    /// against the filtered normals ([`restore_towards_normals`]) and
    /// records what it took in [`Denoised::restored`].
    fn keep_orientation(&mut self, input: &Mesh, topology: &Topology) {
        self.restored = restore_towards_normals(
            input,
            topology,
            input.positions(),
            &mut self.positions,
            &self.normals,
        );
    }
}

/// The most rounds of [`denoise`]: guided filtering converges in 20, and
/// each round costs a whole normal and vertex phase.
pub const MAX_ROUNDS: usize = 1_000;

/// Runs the two-phase algorithm, [`DenoiseOptions::rounds`] times.
/// `progress(phase, steps_done)` is called after each step (phase 0:
/// normals, 1: vertices; the steps of that phase in all rounds so far).
/// With [`DenoiseOptions::choose_scale`] it runs at both spatial scales
/// and keeps one ([`ScaleChoice`]; [`DenoiseOptions::runs_reported`]).
///
/// # Errors
/// Mask size mismatches, invalid schedules for the sphere (the windowed
/// sinc) and non-finite results.
///
/// # Examples
/// ```
/// use meshfilter::{shapes, Topology};
/// use meshfilter::denoise::{denoise, DenoiseOptions};
/// let mesh = shapes::icosphere(3);
/// let topology = Topology::new(&mesh);
/// let out = denoise(&mesh, &topology, &DenoiseOptions::fig1(&topology), &mut |_, _| {})?;
/// assert!(out.psi_after <= out.psi_before);
/// # Ok::<(), meshfilter::Error>(())
/// ```
pub fn denoise(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Denoised> {
    match scale::wide(options) {
        Some(wide) => scale::denoise_choosing_scale(mesh, topology, options, &wide, progress),
        None => denoise_at_scale(mesh, topology, options, progress),
    }
}

/// [`denoise`] with the weights and neighbourhoods of `options` as given
/// (no choice of scale).
fn denoise_at_scale(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Denoised> {
    let input = mesh;
    let presmoothed = options.presmoothed(mesh, topology)?;
    let mesh = presmoothed.as_ref();
    check_rounds(options)?;
    let (normal_steps, vertex_steps) = (
        options.normal_filter.step_count(),
        options.vertex_filter.step_count(),
    );
    // The mesh a round starts from (copied only from the second round on).
    let mut current = std::borrow::Cow::Borrowed(mesh);
    let mut round = 0;
    // Neighbourhoods and patches from the input, as in the reference code
    // of guided filtering; the geometric weights follow the moving mesh.
    // The loop below refreshes the weights before every normal step.
    let mut sphere = options.sphere(mesh, topology)?;
    // Buffers kept across the rounds (a round allocates only the new
    // positions).
    let (mut normals, mut next) = (Vec::new(), Vec::new());
    let mut buffers = Phase2Buffers::default();
    loop {
        crate::cancel::check()?;
        if round > 0 {
            sphere.update_geometry(&current, topology);
        }
        face_normals_into(&current, &mut normals);
        apply_filter_in(
            &mut sphere,
            &mut normals,
            &options.normal_filter,
            LoopOptions::default(),
            &mut |k| progress(0, round * normal_steps + k),
            &mut next,
        )?;
        // ψ is reported for the last round only.
        let phase2 = integrate_normals_with(
            &current,
            topology,
            &normals,
            &options.phase2(),
            round + 1 == options.rounds,
            &mut |k| progress(1, round * vertex_steps + k),
            &mut buffers,
        )?;
        round += 1;
        if round == options.rounds {
            // ψ of the last round, against its own filtered normals.
            let mut out = Denoised {
                positions: phase2.positions,
                restored: Restored::default(),
                normals,
                psi_before: phase2.psi_before,
                psi_after: phase2.psi_after,
                solve: phase2.solve,
                scale: None,
            };
            if options.keep_orientation {
                out.keep_orientation(input, topology);
            }
            return Ok(out);
        }
        current = std::borrow::Cow::Owned(current.with_positions(phase2.positions)?);
    }
}

/// [`crate::Error::InvalidParameter`] unless `options` asks for 1 to
/// [`MAX_ROUNDS`] rounds.
fn check_rounds(options: &DenoiseOptions) -> Result<()> {
    if options.rounds == 0 || options.rounds > MAX_ROUNDS {
        return Err(crate::error::invalid(
            "rounds",
            format!("must be from 1 to {MAX_ROUNDS}, got {}", options.rounds),
        ));
    }
    Ok(())
}

/// One round of `options` (no pre-smoothing, no repair) as
/// [`denoise_at_scale`] runs it, step for step, for a tile whose
/// neighbours exchange positions between rounds ([`tiled`]): the
/// neighbourhoods and patches from `start` (the mesh the run started
/// from), the round from `now` (the same faces, the positions at the
/// round's start), the weights' units those of the whole mesh. The
/// positions after the round and the filtered face normals.
///
/// # Errors
/// As [`denoise`].
fn one_round(
    start: &Mesh,
    now: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    units: WholeMeshUnits,
) -> Result<(Vec<DVec3>, Vec<DVec3>)> {
    let mut sphere = options.sphere_with(start, topology, units)?;
    sphere.update_geometry(now, topology);
    let (mut normals, mut next) = (Vec::new(), Vec::new());
    face_normals_into(now, &mut normals);
    apply_filter_in(
        &mut sphere,
        &mut normals,
        &options.normal_filter,
        LoopOptions::default(),
        &mut |_| {},
        &mut next,
    )?;
    let phase2 = integrate_normals_with(
        now,
        topology,
        &normals,
        &options.phase2(),
        false,
        &mut |_| {},
        &mut Phase2Buffers::default(),
    )?;
    Ok((phase2.positions, normals))
}

/// One round of `options` (unrepaired) at each count of normal steps of
/// `ladder` (increasing), with every normal step of λ = `lambda`: the
/// normal filter runs once to the largest count, and phase 2 runs from
/// its normals at each count (for [`strength`]'s choice: equal to
/// [`denoise`] at that count up to rounding, as steps are paired
/// differently). With `vertex_ladder` = `Some((λ_v, counts))` (increasing),
/// phase 2 takes vertex steps of λ_v and the positions are kept after
/// each count of it (phase 2 continued from one count to the next, the
/// same steps as a run of that count); with `None`, `options`' own
/// phase 2, one result per normal count.
///
/// Each result goes to `each(i, positions)`, `i` the index of its normal
/// count in `ladder`, in order; `each` returning false ends that normal
/// count's vertex counts (the next normal count follows).
///
/// # Errors
/// As [`denoise`].
pub(crate) fn denoise_ladder(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    lambda: f64,
    ladder: &[usize],
    vertex_ladder: Option<(f64, &[usize])>,
    each: &mut dyn FnMut(usize, &[DVec3]) -> bool,
) -> Result<()> {
    let presmoothed = options.presmoothed(mesh, topology)?;
    let mesh = presmoothed.as_ref();
    let mut sphere = options.sphere(mesh, topology)?;
    let (mut normals, mut next) = (Vec::new(), Vec::new());
    face_normals_into(mesh, &mut normals);
    let mut buffers = Phase2Buffers::default();
    let mut done = 0;
    for (i, &steps) in ladder.iter().enumerate() {
        if steps > done {
            apply_filter_in(
                &mut sphere,
                &mut normals,
                &Filter::laplacian(lambda, steps - done)?,
                LoopOptions::default(),
                &mut |_| {},
                &mut next,
            )?;
            done = steps;
        }
        let mut integrate = |start: &Mesh, phase2: &Phase2| {
            integrate_normals_with(
                start,
                topology,
                &normals,
                phase2,
                false,
                &mut |_| {},
                &mut buffers,
            )
            .map(|p| p.positions)
        };
        let Some((lambda_v, counts)) = vertex_ladder else {
            each(i, &integrate(mesh, &options.phase2())?);
            continue;
        };
        let (mut start, mut taken) = (std::borrow::Cow::Borrowed(mesh), 0);
        for &count in counts {
            let filter = Filter::laplacian(lambda_v, count.saturating_sub(taken))?;
            let phase2 = Phase2 {
                vertex_filter: &filter,
                ..options.phase2()
            };
            let positions = integrate(&start, &phase2)?;
            if !each(i, &positions) {
                break;
            }
            start = std::borrow::Cow::Owned(mesh.with_positions(positions)?);
            taken = taken.max(count);
        }
    }
    Ok(())
}

impl DenoiseOptions {
    /// `mesh` with its boundary curves and then the whole mesh
    /// pre-smoothed as these options ask (the mesh itself when they do
    /// not).
    fn presmoothed<'m>(
        &self,
        mesh: &'m Mesh,
        topology: &Topology,
    ) -> Result<std::borrow::Cow<'m, Mesh>> {
        let mut out = match &self.boundary_presmoothing {
            Some(p) => std::borrow::Cow::Owned(
                mesh.with_positions(presmooth_boundary(mesh, topology, p)?)?,
            ),
            None => std::borrow::Cow::Borrowed(mesh),
        };
        if let Some(filter) = &self.presmooth {
            let x = presmooth::whole(&out, topology, filter, &self.fixed_vertices)?;
            out = std::borrow::Cow::Owned(mesh.with_positions(x)?);
        }
        Ok(out)
    }

    /// Phase 1's operator on `mesh`: its neighbourhoods and patches from
    /// `mesh`, the weights refreshed before every step.
    fn sphere(&self, mesh: &Mesh, topology: &Topology) -> Result<SphereLaplacian> {
        self.sphere_with(mesh, topology, WholeMeshUnits::default())
    }

    /// [`DenoiseOptions::sphere`] with the units of its weights given (a
    /// tile's operator takes the whole mesh's).
    fn sphere_with(
        &self,
        mesh: &Mesh,
        topology: &Topology,
        units: WholeMeshUnits,
    ) -> Result<SphereLaplacian> {
        SphereLaplacian::build(
            mesh,
            topology,
            self.normal_weights,
            self.neighbours,
            &self.face_constraints,
            false,
            units,
        )
    }

    /// Phase 2 as these options run it.
    fn phase2(&self) -> Phase2<'_> {
        Phase2 {
            fixed: &self.fixed_vertices,
            vertex_filter: &self.vertex_filter,
            integration: self.integration,
        }
    }
}

/// The fixed and the pinned vertices of [`denoise`] and
/// [`crate::integrate::integrate_normals`]: every boundary vertex when the
/// boundary is held (`boundary_fixed`), and the `fixed` ones; those alone
/// are pinned, i.e. held by the boundary pre-smoothing too
/// ([`BoundaryPresmoothing::pinned`]). The one definition, for the CLI and
/// the bindings.
///
/// Shapes: `fixed` are vertex indices; both masks have one flag per vertex.
///
/// # Errors
/// [`Error::IndexOutOfRange`] for an index `>= topology.vertex_count()`.
pub fn fixed_and_pinned(
    topology: &Topology,
    boundary_fixed: bool,
    fixed: &[usize],
) -> Result<(Vec<bool>, Vec<bool>)> {
    let n = topology.vertex_count();
    let mut all = if boundary_fixed {
        topology.boundary_vertices().to_vec()
    } else {
        vec![false; n]
    };
    let mut pinned = vec![false; n];
    for &v in fixed {
        if v >= n {
            return Err(Error::IndexOutOfRange {
                what: "vertex",
                index: v,
                count: n,
            });
        }
        all[v] = true;
        pinned[v] = true;
    }
    Ok((all, pinned))
}
