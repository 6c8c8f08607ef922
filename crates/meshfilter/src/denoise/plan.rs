//! A [`DenoiseRequest`] resolved into the one concrete [`Plan`] that runs:
//! the only place that knows the presets' values, the defaults, which
//! knobs combine, and what `auto` decides before the run.
//!
//! Resolving applies, in order: the preset in effect (the one asked for,
//! else `auto`), each weight mode's schedule ([`ModeDefaults`]), the knobs
//! given on top, the selections (fixed vertices and faces, creases), and,
//! on a mesh large enough to be judged on a sample, `auto`'s choice
//! ([`judge_on_sample`]). On a smaller mesh `auto` keeps both candidates
//! and chooses while it runs ([`denoise_auto`]); the [`Report`] says what
//! it chose.
//!
//! Under `auto`, a knob applies to whichever preset `auto` chooses:
//! `auto` judges organic and cad as the presets define them, with no knob
//! and no selection (so a knob set to the chosen preset's own value
//! changes nothing, and creases do not sway the choice), then runs the
//! chosen one with the knobs and selections given. A knob that makes sense for one of
//! them only (`normal_weights`, or one the other refuses, such as
//! `range_sigma` for organic's uniform weights) forces that one
//! ([`ForcedPreset`]), and the plan says so.

mod tiles;

use super::request::{
    BoundaryHandling, IntegrateMode, Neighbourhood, PresmoothKind, ScheduleKind, SolverChoice,
    VertexUpdate, WeightMode,
};
use super::schedule::{
    centroid_unit, request_error, AutoPlan, ConstraintPlan, Phase2Plan, RunPlan, ScheduleKnobs,
};
use super::strength;
use super::strength::RoundsChoice;
use super::{
    auto::denoise_auto_with, denoise, fixed_and_pinned, judge_on_sample, AutoChoice,
    BoundaryPresmoothing, DenoiseOptions, DenoiseRequest, Denoised, ModeDefaults, Preset,
    ScaleChoice, StrengthChoice,
};
use crate::error::{Error, Result};
use crate::filter::{Filter, TAUBIN_LAMBDA, TAUBIN_MU};
use crate::integrate::{Integration, SolveMethod, SolveOptions};
use crate::laplacian::constraints::FaceConstraints;
use crate::measure::noise_level::{estimate_noise, NoiseLevel};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use serde::Serialize;

/// A resolved request: every value concrete, serialisable, runnable.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    /// The preset in effect.
    pub preset: Preset,
    /// The preset a knob given under `auto` settled on, and that knob.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forced: Option<ForcedPreset>,
    /// The schedules that run: one, or `auto`'s two candidates (organic,
    /// cad) when it chooses while running, with the knobs given.
    pub runs: Vec<RunPlan>,
    /// What `auto` chose when resolving (`None` when it chooses while
    /// running, or for another preset).
    pub auto: Option<AutoPlan>,
    /// Constraints.
    pub constraints: ConstraintPlan,
    /// Things the user should know (a knob that has nothing to act on).
    pub notes: Vec<String>,
    /// The noise measured on the mesh (`None` on a mesh too small for a
    /// fit).
    pub noise: Option<NoiseLevel>,
    /// The organic schedule's normal steps chosen from the noise (when it
    /// may run and chooses them: [`RunPlan::choose_steps`]).
    pub strength: Option<StrengthChoice>,
    /// The cad schedule's rounds chosen from the noise (when it may run
    /// and chooses them: [`RunPlan::choose_rounds`]).
    pub cad_rounds: Option<RoundsChoice>,
    /// What runs: one schedule, or `auto`'s two candidates as the
    /// presets define them.
    #[serde(skip)]
    options: Vec<DenoiseOptions>,
    /// Per candidate of `auto`, the same with the knobs given, when they
    /// change it: what runs once `auto` has chosen.
    #[serde(skip)]
    tuned: Vec<Option<DenoiseOptions>>,
    #[serde(skip)]
    choice: Option<AutoChoice>,
}

/// What a [`Plan`] produced.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Report {
    /// The result.
    pub denoised: Denoised,
    /// What `auto` measured and chose (`None` for other presets).
    pub auto: Option<AutoChoice>,
    /// The spatial scale guided filtering chose, when it chose one.
    pub scale: Option<ScaleChoice>,
}

/// The request with every knob and selection cleared but the preset: what
/// `auto` judges its candidates by (as its thresholds were measured),
/// before the knobs given, creases and fixed vertices included, apply to
/// the one it chose.
fn presets_own(r: &DenoiseRequest) -> DenoiseRequest {
    DenoiseRequest {
        preset: r.preset,
        max_factor_bytes: r.max_factor_bytes,
        ..DenoiseRequest::default()
    }
}

/// The request's selections and boundary handling on one mesh: what
/// every schedule of a plan is run with.
struct Selections {
    faces: FaceConstraints,
    fixed: Vec<bool>,
    pinned: Vec<bool>,
    presmooth: Option<(Filter, usize, PresmoothKind)>,
    plan: ConstraintPlan,
}

impl Selections {
    /// `schedule`'s options with these selections.
    fn apply(&self, schedule: &Schedule) -> DenoiseOptions {
        let mut o = schedule.options.clone();
        o.face_constraints = self.faces.clone();
        o.fixed_vertices = self.fixed.clone();
        o.boundary_presmoothing = self
            .presmooth
            .as_ref()
            .map(|(f, _, _)| BoundaryPresmoothing::new(f.clone()).with_pinned(self.pinned.clone()));
        o
    }
}

/// A knob given under `auto` that makes sense for one of its candidates
/// only, and so settles the choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ForcedPreset {
    /// The preset that runs.
    pub preset: Preset,
    /// The knob that forced it.
    pub knob: &'static str,
}

/// The knob a request error names.
fn request_knob(e: &Error) -> &'static str {
    match e {
        Error::Request(r) => r.knob,
        _ => "preset",
    }
}

/// Boundary handling when the request names none.
pub const DEFAULT_BOUNDARY: BoundaryHandling = BoundaryHandling::Fixed;

/// What one preset runs, before the mesh's selections are added.
struct Schedule {
    options: DenoiseOptions,
    plan: RunPlan,
}

impl DenoiseRequest {
    /// Every knob set to `preset`'s own value ([`RunPlan::as_request`],
    /// with the constraints' defaults: boundary fixed, no pre-smoothing,
    /// boundary faces free); setting any of them changes nothing. `auto`
    /// has the values of the preset it chooses: this gives organic's.
    ///
    /// # Errors
    /// None for the presets of this crate (a preset that does not resolve
    /// is a bug).
    pub fn own_values(preset: Preset) -> Result<DenoiseRequest> {
        let plan = Self::own_plan(preset)?;
        let mut own = plan.as_request();
        own.preset = Some(plan.preset);
        own.boundary = Some(DEFAULT_BOUNDARY);
        own.presmooth_boundary = Some(0);
        own.normals.fix_boundary_faces = Some(false);
        Ok(own)
    }

    /// `preset`'s own schedule, resolved without a mesh (`auto`: the
    /// organic one): what [`own_values`](Self::own_values) and the help's
    /// defaults read.
    pub(crate) fn own_plan(preset: Preset) -> Result<RunPlan> {
        let preset = match preset {
            Preset::Auto => Preset::Organic,
            p => p,
        };
        let request = DenoiseRequest {
            preset: Some(preset),
            ..DenoiseRequest::default()
        };
        Ok(request.schedule(preset, &|| 1.0)?.plan)
    }

    /// The preset in effect: the one asked for, else `auto`.
    pub fn preset_in_effect(&self) -> Preset {
        self.preset.unwrap_or(Preset::Auto)
    }

    /// The presets whose schedules run: `auto`'s two candidates, or one
    /// preset, with the knob that forced it when `auto` was asked for and
    /// a knob given makes sense for one candidate only (the weights, or a
    /// knob the other candidate refuses).
    ///
    /// # Errors
    /// The organic candidate's error when neither accepts the knobs.
    fn recipes(&self) -> Result<(Vec<Preset>, Option<ForcedPreset>)> {
        if self.preset_in_effect() != Preset::Auto {
            return Ok((vec![self.preset_in_effect()], None));
        }
        let forced = |preset, knob| Ok((vec![preset], Some(ForcedPreset { preset, knob })));
        match self.normals.normal_weights {
            Some(WeightMode::Guided) => return forced(Preset::Cad, "normal_weights"),
            Some(_) => return forced(Preset::Organic, "normal_weights"),
            None => {}
        }
        let organic = self.schedule(Preset::Organic, &|| 1.0);
        let cad = self.schedule(Preset::Cad, &|| 1.0);
        match (organic, cad) {
            (Ok(_), Ok(_)) => Ok((vec![Preset::Organic, Preset::Cad], None)),
            (Err(e), Ok(_)) => forced(Preset::Cad, request_knob(&e)),
            (Ok(_), Err(e)) => forced(Preset::Organic, request_knob(&e)),
            (Err(e), Err(_)) => Err(e),
        }
    }

    /// Whether any schedule that may run uses guided weights (the memory
    /// they take is larger).
    pub fn may_use_guided(&self) -> bool {
        self.recipes().is_ok_and(|(presets, _)| {
            presets
                .into_iter()
                .any(|p| self.weight_mode(p) == WeightMode::Guided)
        })
    }

    fn weight_mode(&self, preset: Preset) -> WeightMode {
        match (self.normals.normal_weights, preset) {
            (Some(w), _) => w,
            (None, Preset::Cad) => WeightMode::Guided,
            (None, _) => WeightMode::Uniform,
        }
    }

    /// The selections and boundary handling on `mesh`.
    fn selections(&self, mesh: &Mesh, topology: &Topology) -> Result<Selections> {
        let presmooth = self.presmoothing()?;
        let pairs: Vec<(usize, usize)> = self.crease_pairs.iter().map(|p| (p[0], p[1])).collect();
        let mut faces = self
            .normals
            .face_constraints(mesh, topology, &self.fixed_faces, &pairs)?;
        let boundary = self.boundary.unwrap_or(DEFAULT_BOUNDARY);
        let boundary_fixed = boundary == BoundaryHandling::Fixed;
        if boundary_fixed {
            faces = faces.with_boundary_fixed(topology);
        }
        let (fixed, pinned) = fixed_and_pinned(topology, boundary_fixed, &self.fixed_vertices)?;
        let plan = ConstraintPlan {
            boundary,
            fixed_vertices: fixed.iter().filter(|&&f| f).count(),
            fixed_faces: faces.fixed.iter().filter(|&&f| f).count(),
            crease_edges: faces.creases.iter().filter(|&&c| c).count(),
            crease_angle: self.normals.crease_angle,
            presmooth: presmooth.as_ref().map(|&(_, steps, kind)| (steps, kind)),
        };
        Ok(Selections {
            faces,
            fixed,
            pinned,
            presmooth,
            plan,
        })
    }

    /// Checks everything that needs no mesh (knobs that do not combine,
    /// invalid schedules), so that a front end can refuse a request before
    /// reading a file.
    ///
    /// # Errors
    /// As [`DenoiseRequest::resolve`], except for what the mesh decides.
    pub fn check(&self) -> Result<()> {
        for p in self.recipes()?.0 {
            self.schedule(p, &|| 1.0)?;
        }
        self.presmoothing().map(|_| ())
    }

    /// One preset's schedule of both phases.
    fn schedule(&self, preset: Preset, centroid_unit: &dyn Fn() -> f64) -> Result<Schedule> {
        let n = &self.normals;
        let mode = self.weight_mode(preset);
        let defaults = ModeDefaults::of(mode);
        let sun = match self.vertex_update {
            Some(u) => u == VertexUpdate::Sun,
            None => defaults.sun_update,
        };
        let integrate = self.integrate.unwrap_or(IntegrateMode::Steps);
        let solve_knobs =
            self.fidelity.is_some() || self.solver.is_some() || self.rigidity.is_some();
        if integrate == IntegrateMode::Steps && solve_knobs {
            return Err(request_error(
                "fidelity",
                "{fidelity}, {solver} and {rigidity} apply to {integrate} solve only",
            ));
        }
        if integrate == IntegrateMode::Solve && self.vertex_update == Some(VertexUpdate::Sun) {
            return Err(request_error(
                "vertex_update",
                "{vertex_update} sun applies to {integrate} steps only",
            ));
        }
        if integrate == IntegrateMode::Solve {
            let vertex_knobs = [
                ("vertex_filter", self.vertex_filter.is_some()),
                ("vertex_steps", self.vertex_steps.is_some()),
                ("vertex_lambda", self.vertex_lambda.is_some()),
                ("vertex_mu", self.vertex_mu.is_some()),
                ("vertex_lambdas", self.vertex_lambdas.is_some()),
            ];
            if let Some((knob, _)) = vertex_knobs.into_iter().find(|(_, given)| *given) {
                return Err(request_error(
                    knob,
                    format!(
                        "{{{knob}}} applies to {{integrate}} steps only (the solve takes no steps)"
                    ),
                ));
            }
        }
        let rounds = self.rounds.unwrap_or(defaults.rounds);
        if rounds == 0 {
            return Err(request_error("rounds", "{rounds} must be at least 1"));
        }
        // The defaults are Fig. 1's except for 10 normal steps (organic's
        // before its choice from the noise, and its judging count under
        // `auto`).
        let default_normal_steps = if preset == Preset::Fig1 { 4 } else { 10 };
        let (normal_filter, normal_plan) = n.normal_filter(mode, default_normal_steps)?;
        let (vertex_filter, vertex_plan) = ScheduleKnobs {
            phase: "vertex",
            kind: self.vertex_filter,
            // λ = 1 is Sun et al.'s own update.
            lambda: self.vertex_lambda.unwrap_or(if sun { 1.0 } else { 0.5 }),
            mu: self.vertex_mu,
            steps: self.vertex_steps.unwrap_or(10),
            lambdas: &self.vertex_lambdas,
            given: (self.vertex_lambda.is_some(), self.vertex_steps.is_some()),
        }
        .build()?;
        let (weights, neighbours, weights_plan) = n.weights(mode, centroid_unit)?;
        let (integration, phase2) = match integrate {
            IntegrateMode::Steps => (
                if sun {
                    Integration::SunSteps
                } else {
                    Integration::Steps
                },
                Phase2Plan::Steps {
                    vertex_update: if sun {
                        VertexUpdate::Sun
                    } else {
                        VertexUpdate::Anisotropic
                    },
                    vertex_filter: vertex_plan,
                },
            ),
            IntegrateMode::Solve => {
                let solver = self.solver.unwrap_or(SolverChoice::Auto);
                let method = match solver {
                    SolverChoice::Auto => SolveMethod::Auto,
                    SolverChoice::Cholesky => SolveMethod::Cholesky,
                    SolverChoice::Cg => SolveMethod::ConjugateGradient,
                };
                let mut s = SolveOptions::with_choices(self.fidelity, self.rigidity, method);
                if let Some(limit) = self.max_factor_bytes {
                    s = s.with_max_factor_bytes(limit);
                }
                let plan = Phase2Plan::Solve {
                    fidelity: s.fidelity,
                    rigidity: s.rigidity,
                    solver,
                };
                (Integration::Solve(s), plan)
            }
        };
        // The cad preset chooses guided filtering's spatial scale unless a
        // knob of the scale is given (both scales take radius neighbours).
        let choose_scale = preset == Preset::Cad
            && n.spatial_sigma.is_none()
            && n.range_sigma.is_none()
            && matches!(n.neighbours, None | Some(Neighbourhood::Radius))
            && n.radius.is_none();
        // The organic preset chooses its normal steps from the noise unless
        // a knob of the schedule's length or kind says otherwise.
        let choose_steps = preset == Preset::Organic
            && n.normal_steps.is_none()
            && matches!(n.normal_filter, None | Some(ScheduleKind::Laplacian))
            && n.normal_lambdas.is_none()
            && rounds == 1
            && matches!(mode, WeightMode::Uniform | WeightMode::Area);
        // With them its vertex steps, unless a knob of theirs is given.
        let choose_vertex_steps = choose_steps
            && integrate == IntegrateMode::Steps
            && self.vertex_steps.is_none()
            && matches!(self.vertex_filter, None | Some(ScheduleKind::Laplacian))
            && self.vertex_lambdas.is_none();
        // The cad preset chooses its rounds from the noise unless given.
        let choose_rounds = preset == Preset::Cad && self.rounds.is_none();
        let presmooth_steps = self.presmooth_steps.unwrap_or(0);
        let mut options = DenoiseOptions::new(normal_filter, vertex_filter);
        options.presmooth = super::presmooth::taubin_steps(presmooth_steps)?;
        options.normal_weights = weights;
        options.neighbours = neighbours;
        options.integration = integration;
        options.rounds = rounds;
        options.choose_scale = choose_scale;
        options.keep_orientation = !self.allow_flips.unwrap_or(false);
        let plan = RunPlan {
            preset,
            normal_filter: normal_plan,
            normal_weights: weights_plan,
            phase2,
            rounds,
            choose_scale,
            choose_steps,
            choose_vertex_steps,
            choose_rounds,
            presmooth_steps,
            keep_orientation: options.keep_orientation,
        };
        Ok(Schedule { options, plan })
    }

    /// The boundary pre-smoothing filter, `None` when off.
    fn presmoothing(&self) -> Result<Option<(Filter, usize, PresmoothKind)>> {
        let steps = self.presmooth_boundary.unwrap_or(0);
        if self.presmooth_filter.is_some() && steps == 0 {
            return Err(request_error(
                "presmooth_filter",
                "{presmooth_filter} needs {presmooth_boundary} STEPS (a number of steps > 0)",
            ));
        }
        if steps == 0 {
            return Ok(None);
        }
        let kind = self.presmooth_filter.unwrap_or(PresmoothKind::Laplacian);
        let f = match kind {
            PresmoothKind::Taubin => Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, steps)?,
            PresmoothKind::Laplacian => Filter::laplacian(0.5, steps)?,
        };
        Ok(Some((f, steps, kind)))
    }

    /// The two schedules the request runs (with `auto`, the organic
    /// candidate's; the cad one's normal filter is of the same kind),
    /// without a mesh.
    ///
    /// # Errors
    /// As [`DenoiseRequest::check`].
    pub fn filters(&self) -> Result<(Filter, Filter)> {
        let preset = self.recipes()?.0[0];
        let s = self.schedule(preset, &|| 1.0)?;
        Ok((s.options.normal_filter, s.options.vertex_filter))
    }

    /// Resolves the request on `mesh` into the plan that runs. On a mesh
    /// of more than [`super::AUTO_SAMPLE_ABOVE`] faces, `auto` judges its
    /// candidates on a sample here (it runs both on the sample).
    ///
    /// # Errors
    /// [`Error::Request`] for knobs that do not combine; invalid values;
    /// selections out of range.
    ///
    /// # Examples
    /// ```
    /// use meshfilter::{shapes, Topology};
    /// use meshfilter::denoise::{DenoiseRequest, Preset};
    /// let mesh = shapes::icosphere(3);
    /// let topology = Topology::new(&mesh);
    /// let mut request = DenoiseRequest::default();
    /// request.preset = Some(Preset::Organic);
    /// request.normals.normal_steps = Some(7);
    /// let plan = request.resolve(&mesh, &topology)?;
    /// assert_eq!(plan.runs[0].normal_filter.steps, 7);
    /// let report = plan.run(&mesh, &topology, &mut |_, _| {})?;
    /// assert_eq!(report.denoised.positions.len(), mesh.vertex_count());
    /// # Ok::<(), meshfilter::Error>(())
    /// ```
    pub fn resolve(&self, mesh: &Mesh, topology: &Topology) -> Result<Plan> {
        let unit = std::cell::OnceCell::new();
        let centroid_unit = || *unit.get_or_init(|| centroid_unit(mesh, topology));
        let (presets, forced) = self.recipes()?;
        let schedules = presets
            .iter()
            .map(|&p| self.schedule(p, &centroid_unit))
            .collect::<Result<Vec<_>>>()?;
        // `auto` judges the presets' own recipes; the knobs given apply
        // to the one it chose.
        let own = presets_own(self);
        let judged = match presets.as_slice() {
            [_, _] => presets
                .iter()
                .map(|&p| own.schedule(p, &centroid_unit))
                .collect::<Result<Vec<_>>>()?,
            _ => Vec::new(),
        };
        let selections = self.selections(mesh, topology)?;
        let noise = estimate_noise(mesh, topology);
        let mut notes = Vec::new();
        if selections.presmooth.is_some() && topology.is_closed() {
            notes.push(
                "the mesh is closed, {presmooth_boundary} has no boundary to smooth".to_string(),
            );
        }
        let mut runs: Vec<RunPlan> = schedules.iter().map(|s| s.plan.clone()).collect();
        let mut options: Vec<DenoiseOptions> =
            schedules.iter().map(|s| selections.apply(s)).collect();
        // Per candidate, the same with the knobs given, when they change it.
        let mut tuned: Vec<Option<DenoiseOptions>> = vec![None; options.len()];
        let mut choice = None;
        let cad_rounds = match (runs.iter().position(|r| r.choose_rounds), &noise) {
            (Some(i), Some(noise)) => {
                let choice = RoundsChoice::for_noise(noise);
                options[i].rounds = choice.rounds;
                runs[i].rounds = choice.rounds;
                Some(choice)
            }
            _ => None,
        };
        // `auto` judges the presets' own recipes. A large mesh is judged
        // here, on a sample, by thresholds measured with organic's
        // standard 10 steps and cad's 20 rounds, so that organic's
        // strength is chosen only when organic runs; a mesh judged whole
        // is judged while it runs, each preset with what it chooses from
        // the noise.
        let mut own_options: Vec<DenoiseOptions> = Vec::new();
        if !judged.is_empty() {
            let own_selections = own.selections(mesh, topology)?;
            own_options = judged.iter().map(|j| own_selections.apply(j)).collect();
            choice = judge_on_sample(mesh, topology, &own_options[0], &own_options[1])?;
        }
        let keeps_organic = choice.as_ref().is_none_or(|c: &AutoChoice| !c.sharp);
        let strength = match (runs.iter().position(|r| r.choose_steps), &noise) {
            (Some(i), Some(noise)) if keeps_organic => {
                let choice =
                    strength::choose_strength(mesh, topology, &options[i], &runs[i], noise)?;
                choice.apply(&mut options[i], &mut runs[i])?;
                Some(choice)
            }
            _ => None,
        };
        if !judged.is_empty() {
            if choice.is_none() {
                for (o, j) in own_options.iter_mut().zip(&judged) {
                    if let (true, Some(s)) = (j.plan.choose_steps, &strength) {
                        s.apply(o, &mut j.plan.clone())?;
                    }
                    if let (true, Some(c)) = (j.plan.choose_rounds, &cad_rounds) {
                        o.rounds = c.rounds;
                    }
                }
            }
            tuned = options
                .iter()
                .zip(&own_options)
                .map(|(o, own)| (o != own).then(|| o.clone()))
                .collect();
            options = own_options;
            if let Some(c) = &choice {
                let kept = usize::from(c.sharp);
                let run = tuned
                    .swap_remove(kept)
                    .unwrap_or_else(|| options.swap_remove(kept));
                options = vec![run];
                tuned = vec![None];
                runs = vec![runs.swap_remove(kept)];
            }
        }
        let constraints = selections.plan;
        let auto = choice.as_ref().map(|c| AutoPlan {
            chose: if c.sharp {
                Preset::Cad
            } else {
                Preset::Organic
            },
            judged_faces: c.judged_faces,
            smooth_turn_deg: c.smooth_turn_deg,
            sharp_turn_deg: c.sharp_turn_deg,
            smooth_flat: c.smooth_flat,
            sharp_flat: c.sharp_flat,
            reason: c.explain(mesh.face_count()),
        });
        Ok(Plan {
            preset: self.preset_in_effect(),
            forced,
            runs,
            auto,
            constraints,
            notes,
            noise,
            strength,
            cad_rounds,
            options,
            tuned,
            choice,
        })
    }
}

impl Plan {
    /// The options of each schedule that runs (one, or `auto`'s two).
    pub fn options(&self) -> &[DenoiseOptions] {
        &self.options
    }

    /// What `auto` chose when resolving (on a sample).
    pub fn auto_choice(&self) -> Option<&AutoChoice> {
        self.choice.as_ref()
    }

    /// The steps [`Plan::run`] reports through its `progress` on a mesh
    /// of `face_count` faces (the total of a progress bar).
    pub fn steps_reported(&self, face_count: usize) -> usize {
        let steps = |o: &DenoiseOptions| {
            o.runs_reported(face_count)
                * o.rounds
                * (o.normal_filter.step_count() + o.vertex_filter.step_count())
        };
        // A candidate run again with the knobs given: the longer of the two.
        let tuned = self.tuned.iter().flatten().map(steps).max().unwrap_or(0);
        self.options.iter().map(steps).sum::<usize>() + tuned
    }

    /// Runs the plan on the mesh it was resolved on. `progress(phase,
    /// steps)` as in [`denoise`].
    ///
    /// # Errors
    /// As [`denoise`].
    pub fn run(
        &self,
        mesh: &Mesh,
        topology: &Topology,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<Report> {
        self.run_with(mesh, topology, &mut |o| {
            denoise(mesh, topology, o, progress)
        })
    }

    /// The plan with every run of a schedule on the whole mesh made by
    /// `run` (as [`denoise`] makes it: in one piece or in tiles).
    fn run_with(
        &self,
        mesh: &Mesh,
        topology: &Topology,
        run: &mut dyn FnMut(&DenoiseOptions) -> Result<Denoised>,
    ) -> Result<Report> {
        let (denoised, auto) = match self.options.as_slice() {
            [smooth, sharp] => {
                let (d, c) =
                    denoise_auto_with(mesh, topology, smooth, sharp, self.noise.as_ref(), run)?;
                match &self.tuned[usize::from(c.sharp)] {
                    Some(tuned) => (run(tuned)?, Some(c)),
                    None => (d, Some(c)),
                }
            }
            [only] => (run(only)?, self.choice),
            _ => unreachable!("a plan runs one schedule or auto's two"),
        };
        Ok(Report {
            scale: denoised.scale,
            denoised,
            auto,
        })
    }
}
