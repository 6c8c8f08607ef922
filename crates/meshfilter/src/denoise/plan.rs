//! A [`DenoiseRequest`] resolved into the one concrete [`Plan`] that runs:
//! the only place that knows the presets' values, the defaults, which
//! knobs combine, and what `auto` decides before the run.
//!
//! Resolving applies, in order: the preset in effect (the one asked for;
//! else `auto` when no filter knob is given, else the organic defaults
//! under the knobs given), each weight mode's schedule
//! ([`ModeDefaults`]), the knobs given on top, the selections
//! (fixed vertices and faces, creases), and, on a mesh large enough to be
//! judged on a sample, `auto`'s choice ([`judge_on_sample`]). On a smaller
//! mesh `auto` keeps both candidates and chooses while it runs
//! ([`denoise_auto`]); the [`Report`] says what it chose.

use super::request::{
    BoundaryHandling, IntegrateMode, PresmoothKind, ScheduleKind, SolverChoice, VertexUpdate,
    WeightMode,
};
use super::schedule::{
    centroid_unit, request_error, AutoPlan, ConstraintPlan, Phase2Plan, RunPlan, ScheduleKnobs,
};
use super::{
    denoise, denoise_auto, fixed_and_pinned, judge_on_sample, AutoChoice, BoundaryPresmoothing,
    DenoiseOptions, DenoiseRequest, Denoised, ModeDefaults, NormalRequest, Preset, ScaleChoice,
};
use crate::error::Result;
use crate::filter::{Filter, TAUBIN_LAMBDA, TAUBIN_MU};
use crate::integrate::{Integration, SolveMethod, SolveOptions};
use crate::laplacian::sphere::DEFAULT_GUIDED_RADIUS;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use serde::Serialize;

/// A resolved request: every value concrete, serialisable, runnable.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    /// The preset in effect.
    pub preset: Option<Preset>,
    /// The schedules that run: one, or `auto`'s two candidates (organic,
    /// cad) when it chooses while running.
    pub runs: Vec<RunPlan>,
    /// What `auto` chose when resolving (`None` when it chooses while
    /// running, or for another preset).
    pub auto: Option<AutoPlan>,
    /// Constraints.
    pub constraints: ConstraintPlan,
    /// Things the user should know (a knob that has nothing to act on).
    pub notes: Vec<String>,
    #[serde(skip)]
    options: Vec<DenoiseOptions>,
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

/// The knobs that make a request no longer the default (`auto`); an
/// explicit value equal to the default of the knobs that used to have one
/// on the CLI (`normal_filter` and `vertex_filter` laplacian,
/// `vertex_steps` 10, `radius` 2, `integrate` steps) does not count.
fn filter_knobs_untouched(r: &DenoiseRequest) -> bool {
    let n = &r.normals;
    matches!(n.normal_filter, None | Some(ScheduleKind::Laplacian))
        && n.normal_steps.is_none()
        && n.normal_lambda.is_none()
        && n.normal_mu.is_none()
        && n.normal_lambdas.is_none()
        && n.normal_weights.is_none()
        && n.spatial_sigma.is_none()
        && n.range_sigma.is_none()
        && n.neighbours.is_none()
        && radius_untouched(n)
        && matches!(r.vertex_filter, None | Some(ScheduleKind::Laplacian))
        && matches!(r.vertex_steps, None | Some(10))
        && r.vertex_lambda.is_none()
        && r.vertex_mu.is_none()
        && r.vertex_lambdas.is_none()
        && r.vertex_update.is_none()
        && r.rounds.is_none()
        && matches!(r.integrate, None | Some(IntegrateMode::Steps))
        && r.fidelity.is_none()
        && r.solver.is_none()
        && r.rigidity.is_none()
}

fn radius_untouched(n: &NormalRequest) -> bool {
    n.radius.is_none_or(|r| r == DEFAULT_GUIDED_RADIUS)
}

/// What one preset runs, before the mesh's selections are added.
struct Schedule {
    options: DenoiseOptions,
    plan: RunPlan,
}

impl DenoiseRequest {
    /// The preset in effect: the one asked for, else `auto` when no
    /// filter knob is given, else none (the organic defaults under the
    /// knobs given).
    pub fn preset_in_effect(&self) -> Option<Preset> {
        self.preset
            .or(filter_knobs_untouched(self).then_some(Preset::Auto))
    }

    /// The presets whose schedules run: `auto`'s two candidates, or the
    /// one in effect.
    fn recipes(&self) -> Vec<Option<Preset>> {
        match self.preset_in_effect() {
            Some(Preset::Auto) => vec![Some(Preset::Organic), Some(Preset::Cad)],
            p => vec![p],
        }
    }

    /// Whether any schedule that may run uses guided weights (the memory
    /// they take is larger).
    pub fn may_use_guided(&self) -> bool {
        self.recipes()
            .into_iter()
            .any(|p| self.weight_mode(p) == WeightMode::Guided)
    }

    fn weight_mode(&self, preset: Option<Preset>) -> WeightMode {
        match (self.normals.normal_weights, preset) {
            (Some(w), _) => w,
            (None, Some(Preset::Cad)) => WeightMode::Guided,
            (None, _) => WeightMode::Uniform,
        }
    }

    /// Checks everything that needs no mesh (knobs that do not combine,
    /// invalid schedules), so that a front end can refuse a request before
    /// reading a file.
    ///
    /// # Errors
    /// As [`DenoiseRequest::resolve`], except for what the mesh decides.
    pub fn check(&self) -> Result<()> {
        for p in self.recipes() {
            self.schedule(p, &|| 1.0)?;
        }
        self.presmoothing().map(|_| ())
    }

    /// One preset's schedule of both phases.
    fn schedule(
        &self,
        preset: Option<Preset>,
        centroid_unit: &dyn Fn() -> f64,
    ) -> Result<Schedule> {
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
        // The defaults are Fig. 1's except for 10 normal steps.
        let default_normal_steps = if preset == Some(Preset::Fig1) { 4 } else { 10 };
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
        // knob of the scale is given.
        let choose_scale = preset == Some(Preset::Cad)
            && n.spatial_sigma.is_none()
            && n.range_sigma.is_none()
            && n.neighbours.is_none()
            && radius_untouched(n);
        let mut options = DenoiseOptions::new(normal_filter, vertex_filter);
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
        let preset = match self.preset_in_effect() {
            Some(Preset::Auto) => Some(Preset::Organic),
            p => p,
        };
        let s = self.schedule(preset, &|| 1.0)?;
        Ok((s.options.normal_filter, s.options.vertex_filter))
    }

    /// Resolves the request on `mesh` into the plan that runs. On a mesh
    /// of more than [`super::AUTO_SAMPLE_ABOVE`] faces, `auto` judges its
    /// candidates on a sample here (it runs both on the sample).
    ///
    /// # Errors
    /// [`Error::Request`](crate::Error::Request) for knobs that do not combine; invalid values;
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
        let schedules = self
            .recipes()
            .into_iter()
            .map(|p| self.schedule(p, &centroid_unit))
            .collect::<Result<Vec<_>>>()?;
        let presmooth = self.presmoothing()?;
        let mut notes = Vec::new();
        if presmooth.is_some() && topology.is_closed() {
            notes.push(
                "the mesh is closed, {presmooth_boundary} has no boundary to smooth".to_string(),
            );
        }
        let pairs: Vec<(usize, usize)> = self.crease_pairs.iter().map(|p| (p[0], p[1])).collect();
        let mut faces = self
            .normals
            .face_constraints(mesh, topology, &self.fixed_faces, &pairs)?;
        let boundary = self.boundary.unwrap_or(BoundaryHandling::Fixed);
        let boundary_fixed = boundary == BoundaryHandling::Fixed;
        if boundary_fixed {
            faces = faces.with_boundary_fixed(topology);
        }
        let (fixed, pinned) = fixed_and_pinned(topology, boundary_fixed, &self.fixed_vertices)?;
        let constraints = ConstraintPlan {
            boundary,
            fixed_vertices: fixed.iter().filter(|&&f| f).count(),
            fixed_faces: faces.fixed.iter().filter(|&&f| f).count(),
            crease_edges: faces.creases.iter().filter(|&&c| c).count(),
            crease_angle: self.normals.crease_angle,
            presmooth: presmooth.as_ref().map(|&(_, steps, kind)| (steps, kind)),
        };
        let (mut options, mut runs): (Vec<_>, Vec<_>) = schedules
            .into_iter()
            .map(|s| {
                let mut o = s.options;
                o.face_constraints = faces.clone();
                o.fixed_vertices = fixed.clone();
                o.boundary_presmoothing = presmooth.as_ref().map(|(f, _, _)| {
                    BoundaryPresmoothing::new(f.clone()).with_pinned(pinned.clone())
                });
                (o, s.plan)
            })
            .unzip();
        let mut choice = None;
        if let [smooth, sharp] = options.as_slice() {
            choice = judge_on_sample(mesh, topology, smooth, sharp)?;
            if let Some(c) = &choice {
                let dropped = usize::from(!c.sharp);
                options.remove(dropped);
                runs.remove(dropped);
            }
        }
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
            runs,
            auto,
            constraints,
            notes,
            options,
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
        self.options
            .iter()
            .map(|o| {
                o.runs_reported(face_count)
                    * o.rounds
                    * (o.normal_filter.step_count() + o.vertex_filter.step_count())
            })
            .sum()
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
        let (denoised, auto) = match self.options.as_slice() {
            [smooth, sharp] => {
                let (d, c) = denoise_auto(mesh, topology, smooth, sharp, progress)?;
                (d, Some(c))
            }
            [only] => (denoise(mesh, topology, only, progress)?, self.choice),
            _ => unreachable!("a plan runs one schedule or auto's two"),
        };
        Ok(Report {
            scale: denoised.scale,
            denoised,
            auto,
        })
    }
}
