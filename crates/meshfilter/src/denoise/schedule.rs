//! The pieces of a plan: each phase's schedule, weights and constraints as
//! resolved (serialisable), and how the phase-1 knobs of a
//! [`NormalRequest`] become the sphere operator's weights and schedule
//! (shared by `denoise` and `normals`).

use super::request::{
    BoundaryHandling, Neighbourhood, PresmoothKind, ScheduleKind, SolverChoice, VertexUpdate,
    WeightMode,
};
use super::{ModeDefaults, NormalRequest, Preset, RequestError};
use crate::error::{Error, Result};
use crate::filter::{Filter, ProductKind};
use crate::laplacian::constraints::FaceConstraints;
use crate::laplacian::creases::crease_mask;
use crate::laplacian::sphere::{
    FaceNeighbours, NormalWeights, DEFAULT_GUIDED_RADIUS, DEFAULT_GUIDED_SIGMA_S, DEFAULT_SIGMA_R,
    DEFAULT_SIGMA_S,
};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use serde::Serialize;

/// A product-form schedule as resolved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SchedulePlan {
    /// Its kind.
    pub kind: ScheduleKind,
    /// Single steps.
    pub steps: usize,
    /// λ (laplacian and taubin).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda: Option<f64>,
    /// μ, when given (taubin; else from a pass band of 0.1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mu: Option<f64>,
    /// The step sizes (list).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambdas: Option<Vec<f64>>,
}

/// Phase 1's weights and neighbourhoods as resolved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WeightsPlan {
    /// The weight mode.
    pub mode: WeightMode,
    /// Spatial scale in mean distances between adjacent face centroids
    /// (bilateral and guided).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spatial_sigma: Option<f64>,
    /// Range scale (bilateral and guided).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_sigma: Option<f64>,
    /// The neighbourhoods.
    pub neighbours: Neighbourhood,
    /// Their radius (radius neighbourhoods).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
}

/// Phase 2 as resolved.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "integrate", rename_all = "lowercase")]
pub enum Phase2Plan {
    /// Steps of the vertex filter.
    Steps {
        /// The vertex step.
        vertex_update: VertexUpdate,
        /// The schedule.
        vertex_filter: SchedulePlan,
    },
    /// ψ minimised exactly.
    Solve {
        /// ε.
        fidelity: f64,
        /// η.
        rigidity: f64,
        /// The solver.
        solver: SolverChoice,
    },
}

/// One complete schedule of both phases: what one preset runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunPlan {
    /// The preset this schedule comes from.
    pub preset: Preset,
    /// Phase 1's schedule, per round.
    pub normal_filter: SchedulePlan,
    /// Phase 1's weights.
    pub normal_weights: WeightsPlan,
    /// Phase 2.
    pub phase2: Phase2Plan,
    /// Rounds of both phases.
    pub rounds: usize,
    /// Guided filtering also runs at the wide spatial scale and keeps the
    /// one the discrepancy check picks ([`super::ScaleChoice`]).
    pub choose_scale: bool,
    /// The normal steps are chosen from the noise measured on the mesh
    /// ([`super::StrengthChoice`]; the organic preset without
    /// `normal_steps`): `normal_filter.steps` is the choice once resolved.
    pub choose_steps: bool,
    /// The vertex steps are chosen with the normal steps (organic without
    /// any knob of its vertex filter): the vertex filter's `steps` is the
    /// choice once resolved.
    pub choose_vertex_steps: bool,
    /// The rounds are chosen from the noise measured on the mesh
    /// ([`super::strength::RoundsChoice`]; the cad preset without
    /// `rounds`): `rounds` is the choice once resolved.
    pub choose_rounds: bool,
    /// Taubin steps of the whole mesh before phase 1 (0: none).
    pub presmooth_steps: usize,
    /// Faces turned over are repaired.
    pub keep_orientation: bool,
}

/// The selections and boundary handling as resolved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConstraintPlan {
    /// Boundary handling.
    pub boundary: BoundaryHandling,
    /// Vertices held fixed by phase 2 (the boundary's included when
    /// fixed).
    pub fixed_vertices: usize,
    /// Faces whose normals are held.
    pub fixed_faces: usize,
    /// Crease edges cut out of the neighbourhoods.
    pub crease_edges: usize,
    /// The dihedral angle creases were found by.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crease_angle: Option<f64>,
    /// Steps of boundary pre-smoothing and its filter.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub presmooth: Option<(usize, PresmoothKind)>,
}

/// What `auto` chose when resolving (on a sample of a large mesh).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AutoPlan {
    /// The preset kept.
    pub chose: Preset,
    /// Faces judged.
    pub judged_faces: usize,
    /// Mean turn of the input's normals by the organic result, degrees.
    pub smooth_turn_deg: f64,
    /// The same for the cad result.
    pub sharp_turn_deg: f64,
    /// Fraction of edges the organic result left flat.
    pub smooth_flat: f64,
    /// The same for the cad result.
    pub sharp_flat: f64,
    /// Why, in a sentence.
    pub reason: String,
}

/// The mean distance between the centroids of adjacent faces: the unit of
/// the spatial sigma and the radius.
pub(super) fn centroid_unit(mesh: &Mesh, topology: &Topology) -> f64 {
    let c = crate::mesh::geometry::face_centroids(mesh);
    crate::laplacian::sphere::mean_adjacent_centroid_distance(topology, &c)
}

pub(super) fn request_error(knob: &'static str, template: impl Into<String>) -> Error {
    Error::Request(RequestError::new(knob, template))
}

/// A positive finite number, or an error naming `knob`.
fn positive(knob: &'static str, v: Option<f64>) -> Result<()> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(request_error(
            knob,
            format!(
                "{{{knob}}} must be a positive number, got {}",
                crate::error::Num(x)
            ),
        )),
        _ => Ok(()),
    }
}

/// One phase's product-form schedule (paper §4) from its knobs.
pub(super) struct ScheduleKnobs<'a> {
    /// `normal` or `vertex`: the prefix of the knobs' names.
    pub(super) phase: &'static str,
    pub(super) kind: Option<ScheduleKind>,
    pub(super) lambda: f64,
    pub(super) mu: Option<f64>,
    pub(super) steps: usize,
    pub(super) lambdas: &'a Option<Vec<f64>>,
    /// Whether λ and the step count were given (not the defaults): a list
    /// takes neither.
    pub(super) given: (bool, bool),
}

impl ScheduleKnobs<'_> {
    fn names(&self) -> [&'static str; 5] {
        match self.phase {
            "normal" => [
                "normal_filter",
                "normal_mu",
                "normal_lambdas",
                "normal_lambda",
                "normal_steps",
            ],
            _ => [
                "vertex_filter",
                "vertex_mu",
                "vertex_lambdas",
                "vertex_lambda",
                "vertex_steps",
            ],
        }
    }

    pub(super) fn build(&self) -> Result<(Filter, SchedulePlan)> {
        let [filter, mu, lambdas, lambda, steps] = self.names();
        let kind = self.kind.unwrap_or(ScheduleKind::Laplacian);
        if self.lambdas.is_some() && kind != ScheduleKind::List {
            return Err(request_error(
                lambdas,
                format!("{{{lambdas}}} applies to {{{filter}}} list only"),
            ));
        }
        if self.mu.is_some() && kind != ScheduleKind::Taubin {
            return Err(request_error(
                mu,
                format!("{{{mu}}} applies to {{{filter}}} taubin only"),
            ));
        }
        let product = match kind {
            ScheduleKind::Laplacian => ProductKind::Laplacian,
            ScheduleKind::Taubin => ProductKind::Taubin,
            ScheduleKind::List if self.lambdas.is_none() => {
                return Err(request_error(
                    filter,
                    format!("{{{filter}}} list needs {{{lambdas}}} L1,L2,..."),
                ))
            }
            ScheduleKind::List => {
                for (knob, given) in [(lambda, self.given.0), (steps, self.given.1)] {
                    if given {
                        return Err(request_error(
                            knob,
                            format!(
                                "{{{knob}}} does not apply to {{{filter}}} list: it runs the \
                                 step sizes of {{{lambdas}}}"
                            ),
                        ));
                    }
                }
                ProductKind::List
            }
        };
        let f = Filter::product(
            product,
            self.lambda,
            self.mu,
            self.steps,
            self.lambdas.clone(),
        )?;
        let list = kind == ScheduleKind::List;
        let plan = SchedulePlan {
            kind,
            steps: f.step_count(),
            lambda: (!list).then_some(self.lambda),
            mu: self.mu,
            lambdas: self.lambdas.clone(),
        };
        Ok((f, plan))
    }
}

impl NormalRequest {
    /// The weight mode asked for, uniform when none.
    pub fn mode(&self) -> WeightMode {
        self.normal_weights.unwrap_or(WeightMode::Uniform)
    }

    /// Phase 1's face constraints on `mesh`: the crease edges (above
    /// `crease_angle` and the `crease_pairs`), the `fixed_faces` and, with
    /// `fix_boundary_faces`, every boundary face. The one construction for
    /// `denoise` and `normals` in every front end.
    ///
    /// # Errors
    /// As [`crease_mask`]; a face index out of range.
    pub fn face_constraints(
        &self,
        mesh: &Mesh,
        topology: &Topology,
        fixed_faces: &[usize],
        crease_pairs: &[(usize, usize)],
    ) -> Result<FaceConstraints> {
        let creases = crease_mask(mesh, topology, self.crease_angle, crease_pairs)?;
        let mut faces = FaceConstraints::none().with_creases(creases);
        if !fixed_faces.is_empty() {
            faces = faces.with_fixed(mesh.face_count(), fixed_faces)?;
        }
        if self.fix_boundary_faces == Some(true) {
            faces = faces.with_boundary_fixed(topology);
        }
        Ok(faces)
    }

    /// [`NormalRequest::weights`] on `mesh` in its own mode.
    ///
    /// # Errors
    /// As [`NormalRequest::weights`].
    pub fn weights_on(
        &self,
        mesh: &Mesh,
        topology: &Topology,
    ) -> Result<(NormalWeights, FaceNeighbours, WeightsPlan)> {
        self.weights(self.mode(), &|| centroid_unit(mesh, topology))
    }

    /// The weights and neighbourhoods of phase 1 under `weights` (the
    /// preset's mode when the request names none). `centroid_unit`: the
    /// mean distance between adjacent face centroids of the mesh (the
    /// bilateral weights take their spatial scale in mesh units).
    ///
    /// # Errors
    /// A sigma given for a mode without it; a scale that is not positive.
    pub fn weights(
        &self,
        mode: WeightMode,
        centroid_unit: &dyn Fn() -> f64,
    ) -> Result<(NormalWeights, FaceNeighbours, WeightsPlan)> {
        positive("spatial_sigma", self.spatial_sigma)?;
        positive("range_sigma", self.range_sigma)?;
        positive("radius", self.radius)?;
        let scaled = matches!(mode, WeightMode::Bilateral | WeightMode::Guided);
        for (knob, given) in [
            ("spatial_sigma", self.spatial_sigma.is_some()),
            ("range_sigma", self.range_sigma.is_some()),
        ] {
            if given && !scaled {
                return Err(request_error(
                    knob,
                    format!("{{{knob}}} applies to {{normal_weights}} bilateral and guided only"),
                ));
            }
        }
        let (weights, spatial, range) = match mode {
            WeightMode::Uniform => (NormalWeights::Uniform, None, None),
            WeightMode::Area => (NormalWeights::Area, None, None),
            WeightMode::Bilateral => {
                let range = self.range_sigma.unwrap_or(DEFAULT_SIGMA_S);
                let w = NormalWeights::Bilateral {
                    sigma_c: self.spatial_sigma.map(|s| s * centroid_unit()),
                    sigma_s: range,
                };
                (w, Some(self.spatial_sigma.unwrap_or(1.0)), Some(range))
            }
            WeightMode::Guided => {
                let (s, r) = (
                    self.spatial_sigma.unwrap_or(DEFAULT_GUIDED_SIGMA_S),
                    self.range_sigma.unwrap_or(DEFAULT_SIGMA_R),
                );
                let w = NormalWeights::Guided {
                    sigma_s: s,
                    sigma_r: r,
                };
                (w, Some(s), Some(r))
            }
        };
        let neighbours = self.neighbours.unwrap_or(if mode == WeightMode::Guided {
            Neighbourhood::Radius
        } else {
            Neighbourhood::Edge
        });
        if self.radius.is_some() && neighbours != Neighbourhood::Radius {
            return Err(request_error(
                "radius",
                "{radius} applies to {neighbours} radius only (the default with guided weights)",
            ));
        }
        let radius = self.radius.unwrap_or(DEFAULT_GUIDED_RADIUS);
        let face_neighbours = match neighbours {
            Neighbourhood::Edge => FaceNeighbours::Edge,
            Neighbourhood::Vertex => FaceNeighbours::Vertex,
            Neighbourhood::Radius => FaceNeighbours::Radius(radius),
        };
        let plan = WeightsPlan {
            mode,
            spatial_sigma: spatial,
            range_sigma: range,
            neighbours,
            radius: (neighbours == Neighbourhood::Radius).then_some(radius),
        };
        Ok((weights, face_neighbours, plan))
    }

    /// Phase 1's schedule under `mode` with `default_steps` normal steps
    /// when neither the request nor the mode sets them.
    ///
    /// # Errors
    /// Knobs of another schedule kind; an invalid schedule.
    pub fn normal_filter(
        &self,
        mode: WeightMode,
        default_steps: usize,
    ) -> Result<(Filter, SchedulePlan)> {
        let defaults = ModeDefaults::of(mode);
        ScheduleKnobs {
            phase: "normal",
            kind: self.normal_filter,
            lambda: self.normal_lambda.unwrap_or(defaults.normal_lambda),
            mu: self.normal_mu,
            steps: self
                .normal_steps
                .unwrap_or(defaults.normal_steps.unwrap_or(default_steps)),
            lambdas: &self.normal_lambdas,
            given: (self.normal_lambda.is_some(), self.normal_steps.is_some()),
        }
        .build()
    }
}
