//! The presets' strength chosen from the noise: how many normal steps and
//! vertex steps the organic preset's linear filter takes, by a parametric
//! bootstrap on the mesh itself, and how many rounds the cad preset's guided filtering
//! runs ([`cad_rounds`], a rule in the measured σ).
//!
//! A fixed count suits one noise level only: on the repository's meshes
//! the best count of normal steps grows from about 3 at σ = 0.05 mean
//! edges to 50 at σ = 1, and more on finely tessellated smooth shapes
//! (docs/quality.md). With the noise measured
//! ([`crate::measure::noise_level::estimate_noise`]), the preset stages its own
//! problem where the answer is known:
//!
//! 1. a first guess `k₀ = 40 σ^0.6` steps (the fit of those best counts)
//!    smooths the input into a proxy of the clean surface;
//! 2. synthetic noise of the measured kind and level (along the normals,
//!    on every vertex or on the measured fraction) is added to the proxy;
//! 3. the noisy proxy is denoised with each count of [`STEP_LADDER`]
//!    between `k₀/8` and `8 k₀`, and each result is scored against the
//!    proxy: its mean face-normal angle error and its RMS distance along
//!    the proxy's vertex normals, each relative to the best over the
//!    ladder, summed (the angle error and `compare`'s E_v count alike);
//! 4. a second round ([`BOOTSTRAP_ROUNDS`]) does the same from a proxy
//!    smoothed at the first round's count `k₁`, trying the counts within
//!    [`JOINT_SPAN`]× of `k₁` each with every count of vertex steps of
//!    [`VERTEX_LADDER`] (phase 2 continued from one count to the next,
//!    and ended once a count is worse than the one before in both errors):
//!    strong smoothing of the normals needs as long an integration to
//!    reach the positions, which 10 fixed vertex steps never gave;
//! 5. the proxy is smoother than the true surface, so the count that
//!    restores it best is larger than the one that restores the input
//!    best: the best normal count times [`PROXY_BIAS`] is taken, with the
//!    fewest vertex steps scoring within [`VERTEX_TIE`] of the best.
//!
//! The one-round choice of normal steps alone came within 1.075× of the
//! best fixed count's angle error on 84 cases (12 meshes, σ from 0.05 to
//! 1; 10 fixed steps are 1.28× off); the two rounds with the vertex steps
//! improve on it (`scripts/organic_strength_sweep.py`, docs/quality.md). A mesh of more than
//! [`STRENGTH_SAMPLE_ABOVE`] faces is judged on the sample `auto` judges
//! on, so the choice costs the same on any size.

use super::sample::{unrepaired, JudgingSample};
use super::schedule::{Phase2Plan, RunPlan};
use super::{
    denoise, denoise_ladder, DenoiseOptions, AUTO_SAMPLE_REGIONS, AUTO_SAMPLE_REGION_FACES,
};
use crate::error::Result;
use crate::filter::Filter;
use crate::measure::noise::{add_noise, NoiseDirection};
use crate::measure::noise_level::NoiseLevel;
use crate::mesh::geometry::{face_normals, face_normals_of, mean_edge_length, vertex_normals};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;

/// The counts of normal steps the choice is made among: about √2 apart.
pub const STEP_LADDER: [usize; 16] = [1, 2, 3, 4, 6, 8, 11, 16, 23, 32, 45, 64, 90, 128, 181, 256];

/// The bootstrap's best count is scaled by this: the proxy it restores is
/// smoother than the input's true surface, which favours more steps. On
/// the 84 cases of docs/quality.md, factors 0.5-1 were tried; 0.7 gave
/// the best angle error and E_v (geometric means 0.84× those of 10 fixed
/// steps).
pub const PROXY_BIAS: f64 = 0.7;

/// Meshes of more faces than this choose on `auto`'s sample
/// ([`AUTO_SAMPLE_REGIONS`] regions of [`AUTO_SAMPLE_REGION_FACES`]
/// faces): twice its size, so that a choice costs at most about twice the
/// sample's (65 ms on it, measured on the bunny).
pub const STRENGTH_SAMPLE_ABOVE: usize = 2 * AUTO_SAMPLE_REGIONS * AUTO_SAMPLE_REGION_FACES;

/// The counts of vertex steps tried with each count of normal steps when
/// the vertex steps are chosen too: strong smoothing makes the normals
/// change over many rings, and the vertex steps carry that change across
/// the mesh as a diffusion does (docs/quality.md).
pub const VERTEX_LADDER: [usize; 6] = [5, 10, 20, 40, 80, 160];

/// The vertex steps taken are the fewest whose score is within this
/// fraction of the best one's (at the normal count chosen): beyond 40-80
/// steps the scores are nearly flat, and the longest count won by
/// rounding. On the 84 cases of docs/quality.md 1 % changed the angle error
/// and E_v by 0.1 % (geometric means), where 3 % lost 0.6 %; on the
/// 2M-face torus it takes 80 steps instead of 160 (1.12° against 1.09°,
/// 6.4 s against 8.2 s whole process).
pub const VERTEX_TIE: f64 = 0.01;

/// Rounds of the bootstrap: each round's proxy is smoothed at the
/// previous round's choice (the first at the first guess); the first
/// chooses the normal steps alone, the second the normal steps within
/// [`JOINT_SPAN`]× of that choice together with the vertex steps of
/// [`VERTEX_LADDER`]. On the 84 cases of docs/quality.md (against one
/// round of normal steps alone): angle error 0.958×, E_v 0.954× (geometric
/// means); the second round from a proxy at the choice is what lets a
/// smooth, finely tessellated shape reach long counts (a proxy at the
/// first guess is rougher than such a surface, and favours short ones).
pub const BOOTSTRAP_ROUNDS: usize = 2;

/// The second round tries normal steps within this factor of the first
/// round's choice: 2 cost a third of the full span of 8 and lost 2 % of
/// angle error on the 84 cases.
pub const JOINT_SPAN: usize = 2;

/// The seed of the synthetic noise.
const BOOTSTRAP_SEED: u64 = 11;

/// What the organic preset chose and from what.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct StrengthChoice {
    /// The normal steps chosen.
    pub normal_steps: usize,
    /// The vertex steps chosen with them, when chosen.
    pub vertex_steps: Option<usize>,
    /// The first guess from the noise level alone, which made the proxy.
    pub first_guess: usize,
    /// The noise level the choice used, in mean edge lengths.
    pub sigma_mean_edges: f64,
    /// Faces the results were scored on (the whole mesh, or the sample's).
    pub judged_faces: usize,
}

impl StrengthChoice {
    /// Sets the counts chosen in `options` and `run` (the schedule they
    /// were chosen for).
    ///
    /// # Errors
    /// None in practice (the counts are the ladders').
    pub(crate) fn apply(&self, options: &mut DenoiseOptions, run: &mut RunPlan) -> Result<()> {
        options.normal_filter = Filter::laplacian(normal_lambda(run), self.normal_steps)?;
        run.normal_filter.steps = self.normal_steps;
        if let Some(v) = self.vertex_steps {
            options.vertex_filter = Filter::laplacian(vertex_lambda(run), v)?;
            if let Phase2Plan::Steps { vertex_filter, .. } = &mut run.phase2 {
                vertex_filter.steps = v;
            }
        }
        Ok(())
    }

    /// The choice in a sentence for the user.
    pub fn explain(&self, face_count: usize) -> String {
        format!(
            "{} normal steps{}, chosen for noise of {:.3} mean edges (first guess {}, \
             tried on a noisy copy of that smoothing{})",
            self.normal_steps,
            self.vertex_steps
                .map_or(String::new(), |v| format!(" and {v} vertex steps")),
            self.sigma_mean_edges,
            self.first_guess,
            if self.judged_faces < face_count {
                format!(", judged on {} faces of a sample", self.judged_faces)
            } else {
                String::new()
            }
        )
    }
}

/// The cad preset's rounds for noise `sigma` (mean edge lengths):
/// `20 (σ/0.35)^0.9`, at least 20 (the reference schedule's, which the
/// preset ran for every noise level before) and at most 40. Guided
/// filtering keeps improving with rounds under heavy noise: on the four
/// CAD models of the repository with noise σ = 0.5-1 added, 30-60 rounds
/// were best (Fandisk at σ 1: 9.10° at 20 rounds, 7.55° at 40), while
/// up to σ ≈ 0.35 rounds beyond 20 change little either way (SharpSphere0.3,
/// read as σ 0.32: 7.87° at 20 rounds, 7.94° at 21); the cap keeps the
/// cost at most twice the reference's (docs/quality.md).
pub fn cad_rounds(sigma: f64) -> usize {
    let rounds = 20.0 * (sigma.max(0.0) / 0.35).powf(0.9);
    (rounds.round() as usize).clamp(20, 40)
}

/// The cad preset's rounds as chosen from the noise.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct RoundsChoice {
    /// The rounds chosen ([`cad_rounds`]).
    pub rounds: usize,
    /// The noise level they were chosen for, in mean edge lengths.
    pub sigma_mean_edges: f64,
}

impl RoundsChoice {
    /// The choice for the measured `noise`.
    pub fn for_noise(noise: &NoiseLevel) -> Self {
        Self {
            rounds: cad_rounds(noise.sigma),
            sigma_mean_edges: noise.sigma,
        }
    }

    /// The choice in a sentence for the user.
    pub fn explain(&self) -> String {
        format!(
            "{} rounds, chosen for noise of {:.3} mean edges (20 up to 0.35, then growing to 40)",
            self.rounds, self.sigma_mean_edges
        )
    }
}

/// The ladder's count nearest to `k` (on a log scale).
fn nearest_on_ladder(k: f64) -> usize {
    let k = k.max(1.0);
    STEP_LADDER
        .iter()
        .copied()
        .min_by(|&a, &b| {
            let da = (a as f64 / k).ln().abs();
            let db = (b as f64 / k).ln().abs();
            da.total_cmp(&db)
        })
        .unwrap_or(10)
}

/// The first guess of the normal steps for noise `sigma` (mean edges).
pub fn first_guess(sigma: f64) -> usize {
    nearest_on_ladder(40.0 * sigma.max(0.0).powf(0.6))
}

/// `options` (the organic schedule, one round of a product-form normal
/// filter of one λ) with `steps` normal steps, and `vertex` = (λ_v,
/// count) vertex steps when given.
fn with_steps(
    options: &DenoiseOptions,
    lambda: f64,
    steps: usize,
    vertex: Option<(f64, usize)>,
) -> Result<DenoiseOptions> {
    let mut o = unrepaired(options);
    o.normal_filter = Filter::laplacian(lambda, steps)?;
    if let Some((lambda_v, count)) = vertex {
        o.vertex_filter = Filter::laplacian(lambda_v, count)?;
    }
    Ok(o)
}

/// The λ of `run`'s normal steps (0.5, the paper's, when not recorded).
fn normal_lambda(run: &RunPlan) -> f64 {
    run.normal_filter.lambda.unwrap_or(0.5)
}

/// The λ of `run`'s vertex steps (0.5, the paper's, when not recorded).
fn vertex_lambda(run: &RunPlan) -> f64 {
    match &run.phase2 {
        Phase2Plan::Steps { vertex_filter, .. } => vertex_filter.lambda.unwrap_or(0.5),
        Phase2Plan::Solve { .. } => 0.5,
    }
}

/// Chooses the organic preset's normal steps on `mesh` for the measured
/// `noise` (module header), and its vertex steps with them when `run`
/// chooses them ([`RunPlan::choose_vertex_steps`]). `options`: the
/// organic schedule `run` with the selections applied.
///
/// # Errors
/// As [`denoise`].
pub(crate) fn choose_strength(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    run: &RunPlan,
    noise: &NoiseLevel,
) -> Result<StrengthChoice> {
    let lambda = normal_lambda(run);
    let lambda_v = run.choose_vertex_steps.then(|| vertex_lambda(run));
    let sample;
    let (work, own, options, only) = if mesh.face_count() > STRENGTH_SAMPLE_ABOVE {
        sample = JudgingSample::new(mesh, topology)?;
        let o = sample.sample.options(options, topology, &sample.own);
        (
            &sample.sample.mesh,
            &sample.own,
            o,
            sample.interior.as_deref(),
        )
    } else {
        (mesh, topology, options.clone(), None)
    };
    // The counts are judged on the linear filter alone, without the
    // pre-smoothing the preset then runs them after (as measured:
    // docs/quality.md, "Taubin steps before organic").
    let options = DenoiseOptions {
        presmooth: None,
        ..options
    };
    let guess = first_guess(noise.sigma);
    let joint = lambda_v.map(|l| (l, VERTEX_LADDER.as_slice()));
    // Each round's proxy is smoothed at the previous round's choice.
    let mut chosen = (guess, None);
    for round in 0..BOOTSTRAP_ROUNDS {
        // The first round judges the normal steps alone over a wide span
        // (the preset's 10 vertex steps); the second, from a proxy
        // smoothed at that choice, both counts near it.
        let (vertex_ladder, span) = if round == 0 {
            (None, 8)
        } else {
            (joint, JOINT_SPAN)
        };
        let (steps, vertex_steps) = chosen;
        let o = with_steps(&options, lambda, steps, lambda_v.zip(vertex_steps))?;
        let proxy = work.with_positions(denoise(work, own, &o, &mut |_, _| {})?.positions)?;
        // The measured deviation in the proxy's own edge lengths.
        let proxy_edge = mean_edge_length(own, proxy.positions());
        let sigma = if proxy_edge > 0.0 {
            noise.sigma * noise.edge_length / proxy_edge
        } else {
            noise.sigma
        };
        let noisy = work.with_positions(add_noise(
            &proxy,
            own,
            sigma,
            NoiseDirection::Normal,
            noise.impulsive_fraction,
            BOOTSTRAP_SEED,
        )?)?;
        let scorer = Scorer::new(&proxy, own, only);
        let candidates: Vec<usize> = STEP_LADDER
            .iter()
            .copied()
            .filter(|&k| span * k >= steps && k <= span * steps)
            .collect();
        let mut tried: Vec<(usize, Option<usize>)> = Vec::new();
        let mut errors: Vec<(f64, f64)> = Vec::new();
        // A normal count's vertex counts stop once a count is worse than
        // the one before it in both errors (the scores rise from there on
        // every case measured), which spares most of the long counts on
        // coarse models.
        denoise_ladder(
            &noisy,
            own,
            &options,
            lambda,
            &candidates,
            vertex_ladder,
            &mut |i, positions| {
                // The results of one normal count come in a run, so the
                // vertex count's index is the length of that run.
                let at = tried
                    .iter()
                    .rev()
                    .take_while(|t| t.0 == candidates[i])
                    .count();
                let got = scorer.errors(positions);
                let worse = at > 0 && errors.last().is_some_and(|e| got.0 > e.0 && got.1 > e.1);
                tried.push((candidates[i], vertex_ladder.map(|(_, v)| v[at])));
                errors.push(got);
                !worse
            },
        )?;
        let best = |pick: fn(&(f64, f64)) -> f64| {
            errors
                .iter()
                .map(pick)
                .fold(f64::INFINITY, f64::min)
                .max(f64::MIN_POSITIVE)
        };
        let (best_angle, best_distance) = (best(|e| e.0), best(|e| e.1));
        let scores: Vec<f64> = errors
            .iter()
            .map(|e| e.0 / best_angle + e.1 / best_distance)
            .collect();
        chosen = tried
            .iter()
            .zip(&scores)
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map_or(chosen, |(&t, _)| t);
        // At the normal count chosen, the fewest vertex steps that score
        // within VERTEX_TIE of the best.
        let best = scores.iter().copied().fold(f64::INFINITY, f64::min);
        if let Some((&t, _)) = tried
            .iter()
            .zip(&scores)
            .filter(|(t, s)| t.0 == chosen.0 && **s <= best * (1.0 + VERTEX_TIE))
            .min_by_key(|(t, _)| t.1)
        {
            chosen = t;
        }
    }
    Ok(StrengthChoice {
        normal_steps: nearest_on_ladder(PROXY_BIAS * chosen.0 as f64),
        vertex_steps: chosen.1,
        first_guess: guess,
        sigma_mean_edges: noise.sigma,
        judged_faces: only.map_or(work.face_count(), |o| o.iter().filter(|&&f| f).count()),
    })
}

/// Scores results against the proxy over the faces of `only` (all when
/// `None`) and their vertices.
struct Scorer<'a> {
    proxy: &'a Mesh,
    normals: Vec<DVec3>,
    vertex_normals: Vec<DVec3>,
    faces: Vec<usize>,
    vertices: Vec<usize>,
}

impl<'a> Scorer<'a> {
    fn new(proxy: &'a Mesh, topology: &Topology, only: Option<&[bool]>) -> Self {
        let normals = face_normals(proxy);
        let faces: Vec<usize> = (0..proxy.face_count())
            .filter(|&f| only.is_none_or(|o| o[f]) && normals[f] != DVec3::ZERO)
            .collect();
        let mut counted = vec![false; proxy.vertex_count()];
        for &f in &faces {
            for &v in proxy.face(f) {
                counted[v as usize] = true;
            }
        }
        let vertices = (0..counted.len()).filter(|&v| counted[v]).collect();
        Self {
            proxy,
            vertex_normals: vertex_normals(topology, &normals),
            normals,
            faces,
            vertices,
        }
    }

    /// The mean face-normal angle (radians) and the RMS distance along
    /// the proxy's vertex normals of `positions`; each sum taken over
    /// sorted terms, so that it does not depend on the numbering.
    fn errors(&self, positions: &[DVec3]) -> (f64, f64) {
        let out = face_normals_of(self.proxy, positions);
        let mut angles: Vec<f64> = self
            .faces
            .iter()
            .map(|&f| self.normals[f].dot(out[f]).clamp(-1.0, 1.0).acos())
            .collect();
        let mut squares: Vec<f64> = self
            .vertices
            .iter()
            .map(|&v| {
                let d = (positions[v] - self.proxy.positions()[v]).dot(self.vertex_normals[v]);
                d * d
            })
            .collect();
        let mean = |x: &mut Vec<f64>| {
            x.sort_unstable_by(f64::total_cmp);
            x.iter().sum::<f64>() / x.len().max(1) as f64
        };
        (mean(&mut angles), mean(&mut squares).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::denoise::{DenoiseRequest, Preset};
    use crate::shapes;

    #[test]
    fn the_first_guess_is_40_sigma_to_the_0_6_on_the_ladder() {
        // 40 · 0.05^0.6 = 6.63 → 6 (ln 6.63/6 = 0.10 < ln 8/6.63 = 0.19);
        // 40 · 0.1^0.6 = 10.05 → 11; 40 · 1 = 40 → 45 (0.12 < ln 40/32).
        assert_eq!(first_guess(0.05), 6);
        assert_eq!(first_guess(0.1), 11);
        assert_eq!(first_guess(1.0), 45);
        // Past the ladder's ends: its ends; no noise: one step.
        assert_eq!(first_guess(100.0), 256);
        assert_eq!(first_guess(0.0), 1);
        assert_eq!(nearest_on_ladder(0.7 * 16.0), 11);
    }

    #[test]
    fn cad_rounds_grow_from_20_with_heavy_noise_up_to_40() {
        assert_eq!(cad_rounds(0.05), 20);
        assert_eq!(cad_rounds(0.35), 20);
        // 20 · (0.5/0.35)^0.9 = 27.6; 20 · (0.7/0.35)^0.9 = 37.3;
        // 20 · (1/0.35)^0.9 = 51.3 → 40.
        assert_eq!(cad_rounds(0.5), 28);
        assert_eq!(cad_rounds(0.7), 37);
        assert_eq!(cad_rounds(1.0), 40);
        assert_eq!(cad_rounds(f64::NAN), 20);
    }

    fn noisy_sphere(sigma: f64) -> (Mesh, Topology) {
        let mesh = shapes::icosphere(4);
        let topology = Topology::new(&mesh);
        let p = add_noise(&mesh, &topology, sigma, NoiseDirection::Normal, None, 3).unwrap();
        (mesh.with_positions(p).unwrap(), topology)
    }

    fn organic_plan(
        mesh: &Mesh,
        topology: &Topology,
        steps: Option<usize>,
    ) -> crate::denoise::Plan {
        let mut request = DenoiseRequest {
            preset: Some(Preset::Organic),
            ..DenoiseRequest::default()
        };
        request.normals.normal_steps = steps;
        request.resolve(mesh, topology).unwrap()
    }

    #[test]
    fn more_noise_chooses_more_steps_and_the_plan_runs_the_choice() {
        let mut chosen = Vec::new();
        for sigma in [0.05, 0.3, 1.0] {
            let (mesh, topology) = noisy_sphere(sigma);
            let plan = organic_plan(&mesh, &topology, None);
            let s = plan.strength.expect("organic chooses its steps");
            assert!(STEP_LADDER.contains(&s.normal_steps), "{s:?}");
            assert_eq!(plan.runs[0].normal_filter.steps, s.normal_steps);
            assert!(plan.runs[0].choose_steps);
            assert_eq!(plan.options()[0].normal_filter.step_count(), s.normal_steps);
            // The vertex steps are chosen with them, and run.
            let v = s.vertex_steps.expect("organic chooses its vertex steps");
            assert!(VERTEX_LADDER.contains(&v), "{s:?}");
            assert!(plan.runs[0].choose_vertex_steps);
            assert_eq!(plan.options()[0].vertex_filter.step_count(), v);
            let Phase2Plan::Steps { vertex_filter, .. } = &plan.runs[0].phase2 else {
                panic!("organic takes steps");
            };
            assert_eq!(vertex_filter.steps, v);
            assert_eq!(s.judged_faces, mesh.face_count());
            chosen.push(s.normal_steps);
        }
        // (On a sphere more steps cost no detail: the second round of the
        // bootstrap, from a smoother proxy, takes long counts at every
        // level, [45, 45, 64].)
        assert!(
            chosen[0] <= chosen[1] && chosen[1] <= chosen[2] && chosen[0] < chosen[2],
            "{chosen:?}"
        );
    }

    #[test]
    fn explicit_vertex_steps_are_kept_and_the_normal_steps_still_chosen() {
        let (mesh, topology) = noisy_sphere(0.3);
        let mut request = DenoiseRequest {
            preset: Some(Preset::Organic),
            vertex_steps: Some(7),
            ..DenoiseRequest::default()
        };
        let plan = request.resolve(&mesh, &topology).unwrap();
        let s = plan.strength.expect("the normal steps are chosen");
        assert_eq!(s.vertex_steps, None);
        assert!(plan.runs[0].choose_steps && !plan.runs[0].choose_vertex_steps);
        assert_eq!(plan.options()[0].vertex_filter.step_count(), 7);
        // The exact solve takes no steps: none are chosen.
        request.vertex_steps = None;
        request.integrate = Some(crate::denoise::request::IntegrateMode::Solve);
        let plan = request.resolve(&mesh, &topology).unwrap();
        assert!(plan.runs[0].choose_steps && !plan.runs[0].choose_vertex_steps);
        assert_eq!(plan.strength.unwrap().vertex_steps, None);
    }

    #[test]
    fn an_explicit_count_is_kept_and_nothing_is_chosen() {
        let (mesh, topology) = noisy_sphere(0.3);
        let plan = organic_plan(&mesh, &topology, Some(10));
        assert!(plan.strength.is_none());
        assert!(!plan.runs[0].choose_steps);
        assert!(!plan.runs[0].choose_vertex_steps);
        assert_eq!(plan.options()[0].vertex_filter.step_count(), 10);
        assert_eq!(plan.options()[0].normal_filter.step_count(), 10);
        // The paper's Fig. 1 keeps its 4 steps.
        let fig1 = DenoiseRequest {
            preset: Some(Preset::Fig1),
            ..DenoiseRequest::default()
        };
        let plan = fig1.resolve(&mesh, &topology).unwrap();
        assert!(plan.strength.is_none());
        assert_eq!(plan.options()[0].normal_filter.step_count(), 4);
    }

    #[test]
    fn cad_runs_the_rounds_chosen_from_the_noise_unless_given() {
        let (mesh, topology) = noisy_sphere(1.0);
        let cad = |rounds: Option<usize>| {
            let request = DenoiseRequest {
                preset: Some(Preset::Cad),
                rounds,
                ..DenoiseRequest::default()
            };
            request.resolve(&mesh, &topology).unwrap()
        };
        let plan = cad(None);
        let chosen = plan.cad_rounds.expect("cad chooses its rounds");
        assert_eq!(chosen.rounds, cad_rounds(plan.noise.unwrap().sigma));
        assert!(chosen.rounds > 20, "{chosen:?}");
        assert_eq!(plan.runs[0].rounds, chosen.rounds);
        assert_eq!(plan.options()[0].rounds, chosen.rounds);
        let given = cad(Some(20));
        assert!(given.cad_rounds.is_none());
        assert_eq!(given.options()[0].rounds, 20);
    }

    /// The largest distance between matching points of `a` and `b`.
    fn largest_gap(a: &[DVec3], b: &[DVec3]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(p, q)| (*p - *q).length())
            .fold(0.0, f64::max)
    }

    /// [`denoise_ladder`] at 3 and 8 normal steps on the noisy sphere.
    fn run_ladder(vertex: Option<(f64, &[usize])>, each: &mut dyn FnMut(usize, &[DVec3]) -> bool) {
        let (mesh, topology) = noisy_sphere(0.3);
        let options = DenoiseOptions::organic(&mesh, &topology).unwrap();
        denoise_ladder(&mesh, &topology, &options, 0.5, &[3, 8], vertex, each).unwrap();
    }

    #[test]
    fn a_false_from_the_callback_ends_that_normal_count_s_vertex_counts() {
        let mut seen = Vec::new();
        run_ladder(Some((0.5, &[5, 10, 20])), &mut |i, _| {
            seen.push(i);
            // Normal count 3 stops after its second vertex count.
            !(i == 0 && seen.len() == 2)
        });
        assert_eq!(seen, [0, 0, 1, 1, 1]);
    }

    #[test]
    fn the_ladder_runs_match_separate_runs_with_and_without_vertex_counts() {
        let (mesh, topology) = noisy_sphere(0.3);
        let options = DenoiseOptions::organic(&mesh, &topology).unwrap();
        let counts = [5, 20];
        for vertex in [None, Some((0.5, counts.as_slice()))] {
            let mut ladder: Vec<Vec<Vec<DVec3>>> = vec![Vec::new(); 2];
            run_ladder(vertex, &mut |i, p| {
                ladder[i].push(p.to_vec());
                true
            });
            for (steps, at) in [3, 8].into_iter().zip(&ladder) {
                // Without vertex counts, the options' own 10 steps.
                let runs: Vec<Option<usize>> =
                    vertex.map_or(vec![None], |_| counts.iter().map(|&v| Some(v)).collect());
                assert_eq!(at.len(), runs.len());
                for (v, got) in runs.into_iter().zip(at) {
                    let o = with_steps(&options, 0.5, steps, v.map(|v| (0.5, v))).unwrap();
                    let want = denoise(&mesh, &topology, &o, &mut |_, _| {})
                        .unwrap()
                        .positions;
                    let worst = largest_gap(got, &want);
                    assert!(worst < 1e-12, "{steps} x {v:?} steps: {worst}");
                }
            }
            if vertex.is_some() {
                // More vertex steps move the result: the counts are used.
                let moved = largest_gap(&ladder[1][0], &ladder[1][1]);
                assert!(moved > 1e-6, "{moved}");
            }
        }
    }
}
