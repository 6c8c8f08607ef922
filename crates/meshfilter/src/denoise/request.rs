//! What a user asked `denoise` for: every choice as an `Option`, in the
//! library's names, before any default or preset is applied.
//!
//! A [`DenoiseRequest`] is what every front end builds (the CLI from its
//! flags, the Python package from its keyword arguments, the studio from
//! its controls); [`DenoiseRequest::resolve`] turns it into
//! the one concrete [`Plan`](super::Plan). [`KNOBS`] lists the choices
//! with their types and ranges, so that a front end can build its
//! controls from it and a test can check that none is missing anywhere.
//! Errors about a request name its knobs in braces (`{normal_mu}`);
//! [`RequestError::spelled`] writes them in a front end's own spelling.

pub use crate::error::RequestError;
use serde::{Deserialize, Serialize};

/// The starting points of `denoise`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Preset {
    /// The paper's Fig. 1: 4 normal steps, 10 vertex steps, λ = 0.5,
    /// boundary fixed.
    Fig1,
    /// Scans and smooth shapes: the linear filter (normal steps chosen
    /// from the noise, [`super::strength`]; 10 vertex steps).
    Organic,
    /// Sharp features: guided normal filtering with Zhang et al. 2015's
    /// schedule, at a spatial scale chosen from the mesh.
    Cad,
    /// Organic or cad, chosen from the mesh (the default).
    Auto,
}

/// A product-form schedule (paper §4): one λ, Taubin's λ|μ, or a list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ScheduleKind {
    /// Repeated steps of one λ.
    Laplacian,
    /// Alternating λ and μ.
    Taubin,
    /// The step sizes of `*_lambdas`.
    List,
}

/// The dual-graph weights of the normal filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WeightMode {
    /// `1/|i*|`, the paper's.
    Uniform,
    /// Proportional to the neighbour's area.
    Area,
    /// Bilateral (Zheng et al. 2011), recomputed every step.
    Bilateral,
    /// Guided (Zhang et al. 2015), recomputed every step.
    Guided,
}

/// Which faces are a face's neighbours.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Neighbourhood {
    /// Faces sharing an edge (the dual graph).
    Edge,
    /// Faces sharing a vertex.
    Vertex,
    /// Faces whose centroids lie within `radius`.
    Radius,
}

/// The vertex step of phase 2 with `integrate = steps`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VertexUpdate {
    /// The anisotropic Laplacian of the filtered normals (the paper's).
    Anisotropic,
    /// Sun et al. 2007's update.
    Sun,
}

/// How phase 2 integrates the filtered normals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegrateMode {
    /// Steps of the vertex filter (the paper's).
    Steps,
    /// ψ minimised exactly.
    Solve,
}

/// The linear solver of `integrate = solve`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolverChoice {
    /// Cholesky when the fidelity is small and the factor fits, else CG.
    Auto,
    /// Sparse Cholesky.
    Cholesky,
    /// Jacobi-preconditioned conjugate gradients.
    Cg,
}

/// What happens at the boundary of an open mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BoundaryHandling {
    /// Boundary faces keep their normals, boundary vertices do not move.
    Fixed,
    /// Boundary faces and vertices are filtered like the others.
    Free,
}

/// The filter of the boundary pre-smoothing (paper §11, Fig. 10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PresmoothKind {
    /// Laplacian steps, λ = 0.5 (Fig. 10 C).
    Laplacian,
    /// Taubin steps (Fig. 10 D).
    Taubin,
}

/// The choices of phase 1, the normal filter on the sphere: shared by
/// `denoise` and `normals`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct NormalRequest {
    /// Schedule of the normal filter [default: laplacian].
    pub normal_filter: Option<ScheduleKind>,
    /// Normal steps per round.
    pub normal_steps: Option<usize>,
    /// λ of the normal steps.
    pub normal_lambda: Option<f64>,
    /// Taubin's μ of the normal filter.
    pub normal_mu: Option<f64>,
    /// The step sizes of `normal_filter = list`.
    pub normal_lambdas: Option<Vec<f64>>,
    /// Dual-graph weights.
    pub normal_weights: Option<WeightMode>,
    /// The spatial scale of the bilateral and guided weights, in mean
    /// distances between the centroids of adjacent faces [default: 1].
    pub spatial_sigma: Option<f64>,
    /// The range scale of the bilateral weights (on normal differences)
    /// and of the guided weights (on guidance-normal differences)
    /// [default: 0.35].
    pub range_sigma: Option<f64>,
    /// Which faces are neighbours.
    pub neighbours: Option<Neighbourhood>,
    /// The radius of `neighbours = radius`, in mean distances between
    /// adjacent face centroids [default: 2].
    pub radius: Option<f64>,
    /// Hold the normals of every face on the boundary.
    pub fix_boundary_faces: Option<bool>,
    /// Edges whose dihedral angle exceeds this many degrees are creases.
    pub crease_angle: Option<f64>,
}

/// Everything a user can choose for `denoise`, each `None` until chosen.
/// The selections (`fixed_vertices`, `fixed_faces`, `crease_pairs`) are
/// index lists of the mesh the request is resolved on.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct DenoiseRequest {
    /// The preset to start from.
    pub preset: Option<Preset>,
    /// Phase 1.
    #[serde(flatten)]
    pub normals: NormalRequest,
    /// Schedule of the vertex filter (phase 2).
    pub vertex_filter: Option<ScheduleKind>,
    /// Vertex steps per round [default: 10].
    pub vertex_steps: Option<usize>,
    /// λ of the vertex steps.
    pub vertex_lambda: Option<f64>,
    /// Taubin's μ of the vertex filter.
    pub vertex_mu: Option<f64>,
    /// The step sizes of `vertex_filter = list`.
    pub vertex_lambdas: Option<Vec<f64>>,
    /// The vertex step of `integrate = steps`.
    pub vertex_update: Option<VertexUpdate>,
    /// Rounds of both phases.
    pub rounds: Option<usize>,
    /// Steps or the exact solve.
    pub integrate: Option<IntegrateMode>,
    /// ε of the exact solve.
    pub fidelity: Option<f64>,
    /// The exact solve's linear solver.
    pub solver: Option<SolverChoice>,
    /// η of the exact solve.
    pub rigidity: Option<f64>,
    /// Boundary handling [default: fixed].
    pub boundary: Option<BoundaryHandling>,
    /// Steps of boundary pre-smoothing (0: off).
    pub presmooth_boundary: Option<usize>,
    /// The filter of the boundary pre-smoothing.
    pub presmooth_filter: Option<PresmoothKind>,
    /// Taubin steps of the whole mesh before phase 1 (0: off).
    pub presmooth_steps: Option<usize>,
    /// Leave faces the filter turned over as they are.
    pub allow_flips: Option<bool>,
    /// Vertices that do not move.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fixed_vertices: Vec<usize>,
    /// Faces whose normals do not change.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fixed_faces: Vec<usize>,
    /// Crease edges, as pairs of vertex indices.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub crease_pairs: Vec<[usize; 2]>,
    /// The most memory the exact solve's factor may take (a machine
    /// limit, not a choice: not part of the plan's JSON).
    #[serde(skip)]
    pub max_factor_bytes: Option<u64>,
}

/// What values a knob takes.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum KnobKind {
    /// One of these names.
    Choice(&'static [&'static str]),
    /// On or off.
    Switch,
    /// A whole number in `min..=max`.
    Count {
        /// Smallest value.
        min: u64,
        /// Largest value.
        max: u64,
    },
    /// A finite real number in `min..=max`.
    Real {
        /// Smallest value.
        min: f64,
        /// Largest value.
        max: f64,
    },
    /// A list of finite real numbers.
    Reals,
}

/// One choice of a [`DenoiseRequest`], by its library name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knob {
    /// The library's name (the request's field, the Python keyword; the
    /// CLI flag with `-` for `_`).
    pub name: &'static str,
    /// Its values.
    pub kind: KnobKind,
    /// What it does and its default, in one line.
    pub help: &'static str,
}

const fn knob(name: &'static str, kind: KnobKind, help: &'static str) -> Knob {
    Knob { name, kind, help }
}

const SCHEDULES: &[&str] = &["laplacian", "taubin", "list"];
const STEPS: KnobKind = KnobKind::Count {
    min: 0,
    max: crate::filter::MAX_STEPS as u64,
};
const ANY: KnobKind = KnobKind::Real {
    min: f64::MIN,
    max: f64::MAX,
};
const POSITIVE: KnobKind = KnobKind::Real {
    min: f64::MIN_POSITIVE,
    max: f64::MAX,
};
const NON_NEGATIVE: KnobKind = KnobKind::Real {
    min: 0.0,
    max: f64::MAX,
};

/// Every knob of [`DenoiseRequest`] (not its selections), in the order a
/// user meets them.
pub const KNOBS: &[Knob] = &[
    knob(
        "preset",
        KnobKind::Choice(&["fig1", "organic", "cad", "auto"]),
        "the preset to start from; auto runs organic or cad, chosen from the mesh, and the knobs given apply to the one it chose (a knob for one of them only runs that one) [default: auto]",
    ),
    knob(
        "normal_filter",
        KnobKind::Choice(SCHEDULES),
        "schedule of the normal filter",
    ),
    knob(
        "normal_steps",
        STEPS,
        "normal steps per round",
    ),
    knob(
        "normal_lambda",
        ANY,
        "lambda of the normal steps (1 with guided weights, else 0.5)",
    ),
    knob(
        "normal_mu",
        ANY,
        "Taubin's mu of the normal filter [default: from a pass band of 0.1]",
    ),
    knob(
        "normal_lambdas",
        KnobKind::Reals,
        "step sizes of {normal_filter} list",
    ),
    knob(
        "normal_weights",
        KnobKind::Choice(&["uniform", "area", "bilateral", "guided"]),
        "dual-graph weights",
    ),
    knob(
        "spatial_sigma",
        POSITIVE,
        "spatial scale of bilateral and guided weights, in mean distances between adjacent face centroids (1 unless the preset chooses it)",
    ),
    knob(
        "range_sigma",
        POSITIVE,
        "range scale of bilateral and guided weights, on normal differences (0.35 unless the preset chooses it)",
    ),
    knob(
        "neighbours",
        KnobKind::Choice(&["edge", "vertex", "radius"]),
        "which faces are neighbours (radius with guided weights, else edge)",
    ),
    knob(
        "radius",
        POSITIVE,
        "radius of {neighbours} radius, in mean distances between adjacent face centroids (2 unless the preset chooses it)",
    ),
    knob(
        "fix_boundary_faces",
        KnobKind::Switch,
        "hold the normals of the faces on the boundary",
    ),
    knob(
        "crease_angle",
        NON_NEGATIVE,
        "edges with a dihedral angle above this many degrees are creases",
    ),
    knob(
        "vertex_filter",
        KnobKind::Choice(SCHEDULES),
        "schedule of the vertex filter",
    ),
    knob("vertex_steps", STEPS, "vertex steps per round"),
    knob(
        "vertex_lambda",
        ANY,
        "lambda of the vertex steps (1 with the sun update, else 0.5)",
    ),
    knob(
        "vertex_mu",
        ANY,
        "Taubin's mu of the vertex filter [default: from a pass band of 0.1]",
    ),
    knob(
        "vertex_lambdas",
        KnobKind::Reals,
        "step sizes of {vertex_filter} list",
    ),
    knob(
        "vertex_update",
        KnobKind::Choice(&["anisotropic", "sun"]),
        "the vertex step (sun with guided weights, else anisotropic)",
    ),
    knob(
        "rounds",
        KnobKind::Count {
            min: 1,
            max: super::MAX_ROUNDS as u64,
        },
        "rounds of both phases (20 with guided weights, else 1)",
    ),
    knob(
        "integrate",
        KnobKind::Choice(&["steps", "solve"]),
        "phase 2: steps, or psi minimised exactly",
    ),
    knob(
        "fidelity",
        NON_NEGATIVE,
        "epsilon of the exact solve [default: 0.3]",
    ),
    knob(
        "solver",
        KnobKind::Choice(&["auto", "cholesky", "cg"]),
        "linear solver of the exact solve [default: auto]",
    ),
    knob(
        "rigidity",
        NON_NEGATIVE,
        "eta of the exact solve [default: 0.01 with {fidelity} 0, else 0]",
    ),
    knob(
        "boundary",
        KnobKind::Choice(&["fixed", "free"]),
        "boundary handling on open meshes (smooth's default is free: it moves the boundary)",
    ),
    knob(
        "presmooth_boundary",
        STEPS,
        "steps of boundary pre-smoothing, paper Fig. 10 (0: off)",
    ),
    knob(
        "presmooth_filter",
        KnobKind::Choice(&["laplacian", "taubin"]),
        "filter of the boundary pre-smoothing [default: laplacian]",
    ),
    knob(
        "presmooth_steps",
        STEPS,
        "Taubin steps of the whole mesh before phase 1, for heavy noise (0: off)",
    ),
    knob(
        "allow_flips",
        KnobKind::Switch,
        "leave faces the filter turned over as they are",
    ),
];

/// The knob called `name`.
pub fn knob_named(name: &str) -> Option<&'static Knob> {
    KNOBS.iter().find(|k| k.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_knob_is_a_field_of_the_request_and_every_field_a_knob() {
        // Every field set, so that each appears in the JSON.
        let json = r#"{"preset":"cad","normal_filter":"taubin","normal_steps":1,
            "normal_lambda":0.5,"normal_mu":-0.5,"normal_lambdas":[0.5],
            "normal_weights":"guided","spatial_sigma":1,"range_sigma":0.3,
            "neighbours":"radius","radius":2,"fix_boundary_faces":true,"crease_angle":40,
            "vertex_filter":"list","vertex_steps":3,"vertex_lambda":0.5,"vertex_mu":-0.5,
            "vertex_lambdas":[0.5],"vertex_update":"sun","rounds":2,"integrate":"solve",
            "fidelity":0.3,"solver":"cg","rigidity":0.01,"boundary":"free",
            "presmooth_boundary":2,"presmooth_filter":"taubin","allow_flips":true}"#;
        let request: DenoiseRequest = serde_json::from_str(json).unwrap();
        let value = serde_json::to_value(&request).unwrap();
        let fields: Vec<&str> = value
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        let mut knobs: Vec<&str> = KNOBS.iter().map(|k| k.name).collect();
        let mut fields_sorted = fields.clone();
        fields_sorted.sort_unstable();
        knobs.sort_unstable();
        assert_eq!(fields_sorted, knobs);
        // Each choice's values are the serde names of its enum.
        for k in KNOBS {
            if let KnobKind::Choice(values) = k.kind {
                for v in values {
                    let one = format!(r#"{{"{}":"{v}"}}"#, k.name);
                    assert!(
                        serde_json::from_str::<DenoiseRequest>(&one).is_ok(),
                        "{one}"
                    );
                }
            }
        }
    }

    #[test]
    fn errors_spell_knobs_as_the_front_end_does() {
        let e = RequestError::new(
            "normal_mu",
            "{normal_mu} applies to {normal_filter} taubin only",
        );
        assert_eq!(
            e.spelled(|k| format!("--{}", k.replace('_', "-"))),
            "--normal-mu applies to --normal-filter taubin only"
        );
        assert_eq!(
            e.to_string(),
            "normal_mu applies to normal_filter taubin only"
        );
    }
}
