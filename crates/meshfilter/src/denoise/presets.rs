//! The defaults of each normal-weight mode: the paper's schedule for the
//! linear weights, the reference code's for guided filtering.

use super::request::{DenoiseRequest, IntegrateMode, Preset, ScheduleKind, WeightMode};
use super::schedule::{Phase2Plan, RunPlan, SchedulePlan};

/// The defaults of a normal-weight mode, for the options a user leaves
/// unset (the CLI and the bindings): the paper's schedule for the linear
/// modes, the reference code's for [`NormalWeights::Guided`](crate::laplacian::sphere::NormalWeights::Guided).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeDefaults {
    /// Normal steps per round (`None`: the caller's own default).
    pub normal_steps: Option<usize>,
    /// λ of the normal steps.
    pub normal_lambda: f64,
    /// Phase 2 with Sun et al.'s vertex update ([`Integration::SunSteps`](crate::integrate::Integration::SunSteps))
    /// instead of the anisotropic Laplacian's steps.
    pub sun_update: bool,
    /// [`DenoiseOptions::rounds`](super::DenoiseOptions::rounds).
    pub rounds: usize,
}

impl ModeDefaults {
    /// The defaults of weight mode `mode`. Guided: 20 rounds of one
    /// normal step (λ = 1) and 10 steps of Sun et al.'s update (λ = 1), as
    /// in Zhang et al. 2015 (Sun et al.'s update is the anisotropic
    /// Laplacian's step with λ = ⅔ on triangles; docs/quality.md compares
    /// it with the others). The linear modes: the paper's λ = 0.5, one
    /// round.
    pub fn of(mode: WeightMode) -> Self {
        if mode == WeightMode::Guided {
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

/// The presets a knob's defaults are listed for (`auto` runs one of
/// organic and cad, with its values).
pub const LISTED_PRESETS: [Preset; 3] = [Preset::Fig1, Preset::Organic, Preset::Cad];

impl RunPlan {
    /// The request that sets every knob of this schedule to the value it
    /// runs with: phase 1's schedule and weights, phase 2, the rounds and
    /// flips. A value the schedule chooses from the mesh (the cad
    /// preset's scale, [`RunPlan::choose_scale`]; organic's normal steps,
    /// [`RunPlan::choose_steps`], and its vertex steps,
    /// [`RunPlan::choose_vertex_steps`]) or derives from another
    /// (Taubin's μ from its pass band) is left out.
    pub fn as_request(&self) -> DenoiseRequest {
        let mut r = DenoiseRequest::default();
        let list = |s: &SchedulePlan| s.kind == ScheduleKind::List;
        let f = &self.normal_filter;
        let n = &mut r.normals;
        n.normal_filter = Some(f.kind);
        n.normal_steps = (!list(f) && !self.choose_steps).then_some(f.steps);
        n.normal_lambda = f.lambda;
        n.normal_mu = f.mu;
        n.normal_lambdas.clone_from(&f.lambdas);
        let w = &self.normal_weights;
        n.normal_weights = Some(w.mode);
        n.neighbours = Some(w.neighbours);
        if !self.choose_scale {
            n.spatial_sigma = w.spatial_sigma;
            n.range_sigma = w.range_sigma;
            n.radius = w.radius;
        }
        match &self.phase2 {
            Phase2Plan::Steps {
                vertex_update,
                vertex_filter: v,
            } => {
                r.integrate = Some(IntegrateMode::Steps);
                r.vertex_update = Some(*vertex_update);
                r.vertex_filter = Some(v.kind);
                r.vertex_steps = (!list(v) && !self.choose_vertex_steps).then_some(v.steps);
                r.vertex_lambda = v.lambda;
                r.vertex_mu = v.mu;
                r.vertex_lambdas.clone_from(&v.lambdas);
            }
            Phase2Plan::Solve {
                fidelity,
                rigidity,
                solver,
            } => {
                r.integrate = Some(IntegrateMode::Solve);
                r.fidelity = Some(*fidelity);
                r.rigidity = Some(*rigidity);
                r.solver = Some(*solver);
            }
        }
        r.rounds = (!self.choose_rounds).then_some(self.rounds);
        r.presmooth_steps = Some(self.presmooth_steps);
        r.allow_flips = Some(!self.keep_orientation);
        r
    }

    /// The knobs this schedule chooses from the mesh rather than sets
    /// (those [`as_request`](Self::as_request) leaves out for it), each
    /// with how the help says so.
    pub(crate) fn chosen_knobs(&self) -> Vec<(&'static str, &'static str)> {
        let mut chosen = Vec::new();
        if self.choose_scale {
            chosen.extend(SCALE_KNOBS.map(|k| (k, "chosen from the mesh")));
        }
        if self.choose_steps {
            chosen.push(("normal_steps", "chosen from the noise"));
        }
        if self.choose_vertex_steps {
            chosen.push(("vertex_steps", "chosen from the noise"));
        }
        if self.choose_rounds {
            chosen.push(("rounds", "chosen from the noise"));
        }
        chosen
    }
}

/// The knobs a schedule chooses from the mesh when it chooses its scale.
const SCALE_KNOBS: [&str; 3] = ["spatial_sigma", "range_sigma", "radius"];

/// Each of [`LISTED_PRESETS`] with its own value of every knob it sets
/// ([`DenoiseRequest::own_values`] as JSON, knob name to value), resolved
/// once: every help line and front end reads them from here.
pub fn preset_values() -> &'static [(Preset, serde_json::Value)] {
    static VALUES: std::sync::OnceLock<Vec<(Preset, serde_json::Value)>> =
        std::sync::OnceLock::new();
    VALUES.get_or_init(|| {
        LISTED_PRESETS
            .iter()
            .map(|&p| {
                let request = DenoiseRequest::own_values(p).expect("the presets resolve");
                let value = serde_json::to_value(&request).expect("a request serialises");
                (p, value)
            })
            .collect()
    })
}

/// The knob's default in each of [`LISTED_PRESETS`], as the help shows
/// it: `"[default: laplacian]"` when they agree, else
/// `"[fig1: 4, organic: chosen from the noise, cad: 1]"`; a value the
/// preset chooses from the mesh reads "chosen from the mesh" (or "from
/// the noise"), one that does not apply "unused".
/// `None` for a knob
/// no preset sets (`crease_angle`, `normal_lambdas`, ...).
pub fn defaults_text(knob: &str) -> Option<String> {
    if knob == "preset" {
        return None;
    }
    let values: Vec<(Preset, String)> = preset_values()
        .iter()
        .map(|(p, value)| {
            let p = *p;
            let text = match value.get(knob) {
                Some(serde_json::Value::String(s)) => s.clone(),
                Some(serde_json::Value::Bool(b)) => if *b { "on" } else { "off" }.to_string(),
                Some(serde_json::Value::Null) | None => DenoiseRequest::own_plan(p)
                    .ok()
                    .and_then(|own| {
                        own.chosen_knobs()
                            .into_iter()
                            .find(|(k, _)| *k == knob)
                            .map(|(_, how)| how)
                    })
                    .unwrap_or("unused")
                    .to_string(),
                Some(serde_json::Value::Number(n)) => match n.as_u64() {
                    Some(u) => u.to_string(),
                    None => format!("{}", n.as_f64().unwrap_or(f64::NAN)),
                },
                Some(v) => v.to_string(),
            };
            (p, text)
        })
        .collect();
    if values.iter().all(|(_, t)| t == "unused") {
        return None;
    }
    if values.iter().all(|(_, t)| *t == values[0].1) {
        return Some(format!("[default: {}]", values[0].1));
    }
    // Presets of the same value together: "fig1, organic: 0.5; cad: 1".
    let mut groups: Vec<(Vec<&str>, &str)> = Vec::new();
    for (p, t) in &values {
        match groups.iter_mut().find(|(_, v)| v == t) {
            Some((names, _)) => names.push(preset_name(*p)),
            None => groups.push((vec![preset_name(*p)], t)),
        }
    }
    let listed: Vec<String> = groups
        .iter()
        .map(|(names, t)| format!("{}: {t}", names.join(", ")))
        .collect();
    Some(format!("[{}]", listed.join("; ")))
}

/// A preset's name as the request spells it.
pub fn preset_name(p: Preset) -> &'static str {
    match p {
        Preset::Fig1 => "fig1",
        Preset::Organic => "organic",
        Preset::Cad => "cad",
        Preset::Auto => "auto",
    }
}

/// A knob's help line with its defaults per preset ([`defaults_text`])
/// and its largest count, knobs named as `spell` spells them: the one text
/// the CLI, Python and the studio show.
///
/// # Panics
/// On a name that is not in [`KNOBS`](super::KNOBS).
pub fn knob_help(knob: &str, spell: impl Fn(&str) -> String) -> String {
    let k = super::request::knob_named(knob).expect("a knob of KNOBS");
    let mut text = crate::error::spell_template(k.help, spell);
    if let super::request::KnobKind::Count { max, .. } = k.kind {
        text.push_str(&format!(" (at most {max})"));
    }
    if let Some(d) = defaults_text(knob) {
        text.push(' ');
        text.push_str(&d);
    }
    text
}
