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

mod sample;
pub mod scale;
pub use scale::{
    ScaleChoice, WIDE_GUIDED_RADIUS, WIDE_GUIDED_SIGMA_R, WIDE_GUIDED_SIGMA_S,
    WIDE_SCALE_DISCREPANCY,
};

use crate::constraints::FaceConstraints;
use crate::constraints::{BoundaryMode, Constraints};
use crate::error::{Error, Result};
use crate::filter::Filter;
use crate::geometry::{face_normals, face_normals_into, face_normals_of};
use crate::integrate::{integrate_normals_with, Integration, Phase2Buffers, SolveReport};
use crate::laplacian::sphere::{FaceNeighbours, NormalWeights};
use crate::laplacian::{EdgeCost, IsotropicLaplacian, SphereLaplacian};
use crate::mesh::Mesh;
use crate::orientation::{restore_towards_normals, Restored};
use crate::smooth::{apply_filter_in, filtered, LoopOptions};
use crate::topology::Topology;
use glam::DVec3;
use sample::Sample;

/// Everything [`denoise`] needs. Default ([`DenoiseOptions::new`] with the
/// paper's Fig. 1 schedules): 4 normal steps λ = 0.5 with uniform weights
/// over edge neighbours, 10 vertex steps λ = 0.5, no constraints, steps
/// (not the exact solve), no boundary pre-smoothing. [`DenoiseOptions::fig1`]
/// adds Fig. 1's fixed boundary.
#[derive(Debug, Clone)]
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
    /// Rounds of both phases (≥ 1; 1 is the paper's): each round filters
    /// the normals of the previous round's result and integrates them,
    /// the scheme of guided normal filtering (20 rounds of one normal step
    /// and 10 vertex steps in Zhang et al. 2015).
    pub rounds: usize,
    /// Move the vertices of faces the filter turned over back towards the
    /// input until none is ([`crate::orientation`]; default true).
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
#[derive(Debug, Clone)]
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
            rounds: 1,
            keep_orientation: true,
            choose_scale: false,
        }
    }

    /// Guided normal filtering with the reference code's defaults
    /// (`--normal-weights guided` on the CLI): the weights of
    /// [`NormalWeights::Guided`] with the default σ_s and σ_r over radius
    /// neighbourhoods, and the schedule of [`ModeDefaults::for_mode`]
    /// (20 rounds of one λ = 1 normal step and 10 steps of Sun et al.'s
    /// update).
    pub fn guided() -> Self {
        use crate::laplacian::sphere::{
            DEFAULT_GUIDED_RADIUS, DEFAULT_GUIDED_SIGMA_S, DEFAULT_SIGMA_R,
        };
        let mode = ModeDefaults::for_mode(true);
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
            rounds: 1,
            // The paper's algorithm as printed.
            keep_orientation: false,
            choose_scale: false,
        }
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

/// The defaults of a normal-weight mode, for the options a user leaves
/// unset (the CLI and the bindings): the paper's schedule for the linear
/// modes, the reference code's for [`NormalWeights::Guided`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeDefaults {
    /// Normal steps per round (`None`: the caller's own default).
    pub normal_steps: Option<usize>,
    /// λ of the normal steps.
    pub normal_lambda: f64,
    /// Phase 2 with Sun et al.'s vertex update ([`Integration::SunSteps`])
    /// instead of the anisotropic Laplacian's steps.
    pub sun_update: bool,
    /// [`DenoiseOptions::rounds`].
    pub rounds: usize,
}

impl ModeDefaults {
    /// The defaults for `guided` or another mode. Guided: 20 rounds of one
    /// normal step (λ = 1) and 10 steps of Sun et al.'s update (λ = 1), as
    /// in Zhang et al. 2015. Sun et al.'s update is the anisotropic
    /// Laplacian's step with λ = ⅔ on triangles; measured on the four
    /// benchmark pairs (mean angle error, Fandisk0.3 / Block0.4 /
    /// SharpSphere0.3 / Twelve0.5Impulsive): Sun 2.83 / 3.98 / 7.87 / 3.69°,
    /// anisotropic λ = 0.5 2.96 / 4.11 / 7.67 / 3.69°, λ = 1 2.79 / 3.87 /
    /// 8.47 / 3.66°, the exact solve (ε = 0.3) 2.75 / 3.82 / 9.16 / 3.71°:
    /// Sun's is the only one below the reference on all four.
    pub fn for_mode(guided: bool) -> Self {
        if guided {
            Self {
                normal_steps: Some(1),
                normal_lambda: 1.0,
                sun_update: true,
                rounds: 20,
            }
        } else {
            Self {
                normal_steps: None,
                normal_lambda: 0.5,
                sun_update: false,
                rounds: 1,
            }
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
    let presmoothed;
    let mesh = match &options.boundary_presmoothing {
        Some(p) => {
            presmoothed = mesh.with_positions(presmooth_boundary(mesh, topology, p)?)?;
            &presmoothed
        }
        None => mesh,
    };
    if options.rounds == 0 || options.rounds > MAX_ROUNDS {
        return Err(crate::error::invalid(
            "rounds",
            format!("must be from 1 to {MAX_ROUNDS}, got {}", options.rounds),
        ));
    }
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
    let mut sphere = SphereLaplacian::build(
        mesh,
        topology,
        options.normal_weights,
        options.neighbours,
        &options.face_constraints,
        false,
    )?;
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
            &options.fixed_vertices,
            &options.vertex_filter,
            options.integration,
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

/// The largest relative excess turn of [`denoise_auto`] that still picks
/// the sharp-feature (guided) result; see there for the measurements.
pub const AUTO_EXCESS_TURN: f64 = 0.06;

/// An edge whose two faces' normals are less than this many degrees apart
/// is flat, for [`denoise_auto`]'s second test.
pub const AUTO_FLAT_DEG: f64 = 1.0;

/// [`denoise_auto`] also keeps the sharp-feature result when its excess
/// turn is at most [`AUTO_FLAT_EXCESS`] and it has at least this many
/// times the smooth result's fraction of flat edges ([`AUTO_FLAT_DEG`]):
/// most of the part came out exactly flat, where the smooth result left
/// the noise's ripples. The excess turn grows with the resolution: a part
/// refined from a benchmark pair, with noise 0.3, gave Fandisk (twice)
/// 6.3 % and Twelve (once) 6.7 %, above [`AUTO_EXCESS_TURN`], with flat
/// ratios 4.3 and 4.5 (organic 6.17° and 6.86°, cad 1.73° and 1.94°).
/// The four pairs themselves: 4.6, 3.8, 2.2, 4.0. Organic models with
/// noise 0.2 (bunny, spot, cow, lilium, face, camel head, bumpy, teapot,
/// beetle, 3holes; bunny, spot and face refined): 1.2–2.4. Coarse models
/// (suzanne, 500 faces; a decimated knight; a quad horse; a 202-face
/// cylinder) have ratios of 4.5–52, but excess turns of 10–42 %, and
/// there the smooth result is better.
pub const AUTO_FLAT_RATIO: f64 = 3.2;

/// The largest excess turn at which [`AUTO_FLAT_RATIO`] still keeps the
/// sharp-feature result (organic models with noise measured ≥ 7.8 % where
/// their flat ratio is highest; the coarse ones ≥ 10 %).
pub const AUTO_FLAT_EXCESS: f64 = 0.08;

/// Meshes with more faces than this are judged by [`denoise_auto`] on a
/// sample of [`AUTO_SAMPLE_REGIONS`] regions of [`AUTO_SAMPLE_REGION_FACES`]
/// faces (16,000 faces), so that the choice costs the same on a mesh of any
/// size (on a 2M-face torus, 2 % of the organic denoise's time); smaller
/// meshes are judged on all their faces.
pub const AUTO_SAMPLE_ABOVE: usize = 60_000;

/// Faces of the sample within this many edges of where it was cut out
/// are left out of the judgement (a filter treats them as boundary faces).
/// Measured: the sample's excess turn ([`AutoChoice::excess`]) within
/// 0.9 points of the whole mesh's (6.3 / 7.8 / 8.4 / 8.8 % against 6.2 /
/// 7.9 / 7.9 / 7.9 %) on Fandisk refined twice (207k faces, noise 0.3),
/// the bunny refined once, spot refined twice and face refined once
/// (noise 0.2); the same choice on all four.
pub const AUTO_SAMPLE_MARGIN: usize = 4;

/// Regions of the sample of [`AUTO_SAMPLE_ABOVE`].
pub const AUTO_SAMPLE_REGIONS: usize = 8;

/// Faces per region of the sample of [`AUTO_SAMPLE_ABOVE`].
pub const AUTO_SAMPLE_REGION_FACES: usize = 2_000;

/// What [`denoise_auto`] measured and chose.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct AutoChoice {
    /// True when the sharp-feature result was kept.
    pub sharp: bool,
    /// Mean angle between the input's face normals and the smooth
    /// (organic) result's, in degrees.
    pub smooth_turn_deg: f64,
    /// The same for the sharp-feature result.
    pub sharp_turn_deg: f64,
    /// Fraction of the edges the smooth result left flat
    /// ([`AUTO_FLAT_DEG`]).
    pub smooth_flat: f64,
    /// The same for the sharp-feature result.
    pub sharp_flat: f64,
    /// Faces the turns were measured on: all of them, or the sample's
    /// ([`AUTO_SAMPLE_ABOVE`]); 0 when the sharp preset was not run.
    pub judged_faces: usize,
    /// Why the sharp-feature preset was not even run (its neighbourhoods
    /// would be quadratic on this mesh:
    /// [`check_vertex_ring_work`](crate::laplacian::sphere::check_vertex_ring_work)),
    /// when it was not.
    pub declined: Option<crate::laplacian::sphere::VertexRingWork>,
}

impl AutoChoice {
    /// (sharp turn − smooth turn) / smooth turn: how much further the
    /// sharp-feature result turns the input's normals.
    pub fn excess(&self) -> f64 {
        (self.sharp_turn_deg - self.smooth_turn_deg) / self.smooth_turn_deg.max(f64::MIN_POSITIVE)
    }

    /// sharp flat fraction / smooth flat fraction ([`AUTO_FLAT_RATIO`]):
    /// 1 when neither has a flat edge, +∞ when only the sharp one has.
    pub fn flat_ratio(&self) -> f64 {
        match (self.sharp_flat > 0.0, self.smooth_flat > 0.0) {
            (_, true) => self.sharp_flat / self.smooth_flat,
            (true, false) => f64::INFINITY,
            (false, false) => 1.0,
        }
    }
}

/// Runs `smooth` (the linear default, for organic shapes) and `sharp`
/// (guided filtering, for CAD parts) and keeps one, judged from the mesh
/// itself: both turn the noisy normals by about the noise, but on a curved
/// surface the sharp-feature filter makes flat facets, which turn the
/// normals further. The sharp result is kept when its mean turn of the
/// input's face normals exceeds the smooth one's by at most
/// [`AUTO_EXCESS_TURN`] (6 %). Measured excess: the four benchmark pairs
/// (CAD, the sharp result 27–65 % better) 2.4 %, 3.4 %, 0.7 %, 3.6 %;
/// fandisk with noise 0.2 −3.6 %; eight organic models with noise 0.2
/// (bunny, spot, cow, lilium, face, camelhead, bumpy, teapot) 8.4–28 %,
/// where the smooth result is better on six and the sharp one on lilium
/// (−30 %) and face (−8 %). The sharp result is also kept when its
/// excess is at most [`AUTO_FLAT_EXCESS`] and it left at least
/// [`AUTO_FLAT_RATIO`] times as many edges flat as the smooth one (a part
/// that came out piecewise flat: the excess turn grows with the
/// resolution, and 6 % missed refined benchmark parts).
///
/// A mesh of more than [`AUTO_SAMPLE_ABOVE`] faces is judged on a sample
/// (both presets run on the sample alone), and only the preset chosen
/// runs on the whole mesh: `progress` then reports that run alone.
///
/// The sharp result is judged at the standard spatial scale (the one the
/// thresholds above were measured with) even when `sharp` chooses its
/// scale ([`DenoiseOptions::choose_scale`]): a wider scale removes more of
/// the noise and so turns the input's normals further. When cad is kept,
/// its choice of scale follows (on a mesh judged whole, from the standard
/// result already computed and one wide run).
///
/// # Errors
/// As [`denoise`].
pub fn denoise_auto(
    mesh: &Mesh,
    topology: &Topology,
    smooth: &DenoiseOptions,
    sharp: &DenoiseOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(Denoised, AutoChoice)> {
    if let Some(choice) = judge_on_sample(mesh, topology, smooth, sharp)? {
        let chosen = if choice.sharp { sharp } else { smooth };
        return Ok((denoise(mesh, topology, chosen, progress)?, choice));
    }
    let smooth_result = denoise(mesh, topology, &unrepaired(smooth), progress)?;
    // Judged at the standard scale (the one the thresholds were measured
    // with); the cad preset's choice of scale follows when cad is kept.
    let sharp_standard = scale::at_standard_scale(sharp);
    let sharp_result = denoise(mesh, topology, &unrepaired(&sharp_standard), progress)?;
    let input = face_normals(mesh);
    let choice = AutoChoice::new(
        Judged::new(mesh, topology, &input, &smooth_result, None),
        Judged::new(mesh, topology, &input, &sharp_result, None),
        mesh.face_count(),
    );
    let (mut kept, options) = match (choice.sharp, scale::wide(sharp)) {
        (true, Some(wide)) => {
            let kept = scale::choose_against(
                mesh,
                topology,
                &unrepaired(sharp),
                &wide,
                sharp_result,
                progress,
            )?;
            (kept, sharp)
        }
        (true, None) => (sharp_result, sharp),
        (false, _) => (smooth_result, smooth),
    };
    if options.keep_orientation {
        kept.keep_orientation(mesh, topology);
    }
    Ok((kept, choice))
}

/// [`denoise_auto`]'s choice for a mesh of more than
/// [`AUTO_SAMPLE_ABOVE`] faces, judged on a sample without running either
/// preset on the whole mesh (`None` for a smaller mesh, which
/// [`denoise_auto`] judges on all its faces): for a caller that wants to
/// run the chosen preset itself (the CLI, to show that run's progress).
///
/// # Errors
/// As [`denoise`].
pub fn judge_on_sample(
    mesh: &Mesh,
    topology: &Topology,
    smooth: &DenoiseOptions,
    sharp: &DenoiseOptions,
) -> Result<Option<AutoChoice>> {
    if let Some(choice) = AutoChoice::declined(mesh, sharp) {
        return Ok(Some(choice));
    }
    if mesh.face_count() <= AUTO_SAMPLE_ABOVE {
        return Ok(None);
    }
    let s = JudgingSample::new(mesh, topology)?;
    let input = face_normals(&s.sample.mesh);
    let judge = |o: &DenoiseOptions| -> Result<Judged> {
        Ok(Judged::new(
            &s.sample.mesh,
            &s.own,
            &input,
            &s.denoise(o)?,
            s.interior.as_deref(),
        ))
    };
    // At the standard scale, as in `denoise_auto`.
    let sharp = scale::at_standard_scale(sharp);
    let judged = match &s.interior {
        Some(faces) => faces.iter().filter(|&&i| i).count(),
        None => s.sample.mesh.face_count(),
    };
    Ok(Some(AutoChoice::new(
        judge(smooth)?,
        judge(&sharp)?,
        judged,
    )))
}

/// The sample a large mesh's choices are judged on ([`judge_on_sample`]'s
/// presets, the cad preset's scale): [`AUTO_SAMPLE_REGIONS`] regions cut
/// out as a mesh of their own, and its faces away from the cuts.
struct JudgingSample<'a> {
    /// The full mesh's topology.
    full: &'a Topology,
    sample: Sample,
    /// The sample's own topology.
    own: Topology,
    /// The faces judged: those with no vertex within
    /// [`AUTO_SAMPLE_MARGIN`] edges of a cut; `None` when that leaves none
    /// (a sample of thin strips), which is then judged on all its faces
    /// rather than on none.
    interior: Option<Vec<bool>>,
}

impl<'a> JudgingSample<'a> {
    fn new(mesh: &Mesh, full: &'a Topology) -> Result<Self> {
        let sample = Sample::new(mesh, full, AUTO_SAMPLE_REGIONS, AUTO_SAMPLE_REGION_FACES)?;
        let own = Topology::new(&sample.mesh);
        let interior = sample.interior(full, &own, AUTO_SAMPLE_MARGIN);
        let interior = interior.contains(&true).then_some(interior);
        Ok(Self {
            full,
            sample,
            own,
            interior,
        })
    }

    /// `o` run on the sample (its masks restricted to it), without the
    /// orientation repair.
    fn denoise(&self, o: &DenoiseOptions) -> Result<Denoised> {
        let o = unrepaired(&self.sample.options(o, self.full, &self.own));
        denoise(&self.sample.mesh, &self.own, &o, &mut |_, _| {})
    }
}

/// `o` without the orientation repair: [`denoise_auto`] judges the
/// results as filtered and repairs the kept one afterwards (as its options
/// ask), so that the repair never moves the choice.
fn unrepaired(o: &DenoiseOptions) -> DenoiseOptions {
    o.clone().with_keep_orientation(false)
}

impl AutoChoice {
    /// The smooth preset, without a judgement, when the sharp one cannot
    /// run on `mesh` in reasonable time and memory (a vertex of very high
    /// valence: [`check_vertex_ring_work`](crate::laplacian::sphere::check_vertex_ring_work)).
    fn declined(mesh: &Mesh, sharp: &DenoiseOptions) -> Option<Self> {
        use crate::laplacian::sphere::{needs_vertex_ring, VertexRingWork};
        if !needs_vertex_ring(sharp.normal_weights, sharp.neighbours) {
            return None;
        }
        let work = VertexRingWork::of(mesh);
        if work.fits(mesh.face_count()) {
            return None;
        }
        Some(Self {
            sharp: false,
            smooth_turn_deg: 0.0,
            sharp_turn_deg: 0.0,
            smooth_flat: 0.0,
            sharp_flat: 0.0,
            judged_faces: 0,
            declined: Some(work),
        })
    }

    /// The choice from what the two results measured: sharp when its
    /// excess turn is at most [`AUTO_EXCESS_TURN`], or at most
    /// [`AUTO_FLAT_EXCESS`] with a flat ratio of at least
    /// [`AUTO_FLAT_RATIO`].
    fn new(smooth: Judged, sharp: Judged, judged_faces: usize) -> Self {
        let choice = Self {
            sharp: false,
            smooth_turn_deg: smooth.turn_deg,
            sharp_turn_deg: sharp.turn_deg,
            smooth_flat: smooth.flat,
            sharp_flat: sharp.flat,
            judged_faces,
            declined: None,
        };
        Self {
            sharp: choice.excess() <= AUTO_EXCESS_TURN
                || (choice.excess() <= AUTO_FLAT_EXCESS && choice.flat_ratio() >= AUTO_FLAT_RATIO),
            ..choice
        }
    }
}

/// What [`denoise_auto`] measures of one result, over the faces of `only`
/// (all when `None`; degenerate faces on either side left out).
struct Judged {
    /// Mean angle between the input's face normals and the result's, in
    /// degrees.
    turn_deg: f64,
    /// Fraction of the edges between two such faces whose normals are
    /// less than [`AUTO_FLAT_DEG`] apart in the result.
    flat: f64,
}

impl Judged {
    /// `input`: `mesh`'s own face normals (the same for both results).
    fn new(
        mesh: &Mesh,
        topology: &Topology,
        input: &[DVec3],
        d: &Denoised,
        only: Option<&[bool]>,
    ) -> Self {
        let out = face_normals_of(mesh, &d.positions);
        let counted = |f: usize| {
            only.is_none_or(|o| o[f]) && input[f] != DVec3::ZERO && out[f] != DVec3::ZERO
        };
        let (sum, count) = (0..input.len())
            .filter(|&f| counted(f))
            .fold((0.0, 0usize), |(s, c), f| {
                (s + input[f].dot(out[f]).clamp(-1.0, 1.0).acos(), c + 1)
            });
        let cos_flat = AUTO_FLAT_DEG.to_radians().cos();
        let (mut flat, mut edges) = (0usize, 0usize);
        for e in 0..topology.edges().len() {
            if let [a, b] = *topology.edge_faces().row(e) {
                let (a, b) = (a as usize, b as usize);
                if counted(a) && counted(b) {
                    edges += 1;
                    flat += usize::from(out[a].dot(out[b]) >= cos_flat);
                }
            }
        }
        Self {
            turn_deg: (sum / count.max(1) as f64).to_degrees(),
            flat: flat as f64 / edges.max(1) as f64,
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

/// The positions after smoothing the boundary curves of `mesh` with
/// `p.filter`, every interior and pinned vertex held fixed (see
/// [`BoundaryPresmoothing`]). A closed mesh comes back unchanged.
///
/// # Errors
/// A pin mask of the wrong length; a non-finite result.
///
/// # Examples
/// ```
/// use meshfilter::{geometry::boundary_length, shapes, Topology};
/// use meshfilter::denoise::{presmooth_boundary, BoundaryPresmoothing};
/// use meshfilter::filter::Filter;
/// let mesh = shapes::grid(8, 8);
/// let topology = Topology::new(&mesh);
/// let p = BoundaryPresmoothing::new(Filter::laplacian(0.5, 2)?);
/// let x = presmooth_boundary(&mesh, &topology, &p)?;
/// // A square's sides are already straight: only its corners round off.
/// assert!(boundary_length(&topology, &x) < boundary_length(&topology, mesh.positions()));
/// # Ok::<(), meshfilter::Error>(())
/// ```
pub fn presmooth_boundary(
    mesh: &Mesh,
    topology: &Topology,
    p: &BoundaryPresmoothing,
) -> Result<Vec<DVec3>> {
    let n = mesh.vertex_count();
    if !p.pinned.is_empty() && p.pinned.len() != n {
        return Err(Error::SizeMismatch {
            what: "pinned vertices",
            found: p.pinned.len(),
            expected: n,
        });
    }
    let boundary = topology.boundary_vertices();
    if !boundary.contains(&true) {
        return Ok(mesh.positions().to_vec());
    }
    let fixed = (0..n)
        .map(|v| !boundary[v] || p.pinned.get(v).copied().unwrap_or(false))
        .collect();
    let constraints = Constraints {
        fixed,
        ..Constraints::none()
    }
    .with_boundary(BoundaryMode::Curve);
    let mut op = IsotropicLaplacian::new(mesh, topology, EdgeCost::Uniform, &constraints)?;
    filtered(
        &mut op,
        mesh.positions(),
        &p.filter,
        LoopOptions::default(),
        &mut |_| {},
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn choice(excess: f64, smooth_flat: f64, sharp_flat: f64) -> AutoChoice {
        let smooth = Judged {
            turn_deg: 20.0,
            flat: smooth_flat,
        };
        let sharp = Judged {
            turn_deg: 20.0 * (1.0 + excess),
            flat: sharp_flat,
        };
        AutoChoice::new(smooth, sharp, 100)
    }

    #[test]
    fn auto_keeps_cad_on_a_small_excess_or_a_moderate_one_that_came_out_flat() {
        // Within 6 %: cad, however flat.
        assert!(choice(0.02, 0.2, 0.2).sharp);
        // 6–8 %: cad only when it left ≥ 3.2× the flat edges (a refined
        // part, 6.3 % and 4.3×) — not an organic model (7.8 %, 2.1×).
        assert!(choice(0.063, 0.2, 0.86).sharp);
        assert!(!choice(0.078, 0.2, 0.42).sharp);
        // Beyond 8 %: organic, however flat (a coarse cylinder, 10 %, 4.5×).
        assert!(!choice(0.10, 0.1, 0.45).sharp);
        // The ratio without flat edges on one side or both.
        assert_eq!(choice(0.07, 0.0, 0.0).flat_ratio(), 1.0);
        assert_eq!(choice(0.07, 0.0, 0.5).flat_ratio(), f64::INFINITY);
        assert!(choice(0.07, 0.0, 0.5).sharp);
        assert!((choice(0.07, 0.2, 0.5).flat_ratio() - 2.5).abs() < 1e-12);
    }
}
