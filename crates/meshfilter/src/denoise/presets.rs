//! The defaults of each normal-weight mode: the paper's schedule for the
//! linear weights, the reference code's for guided filtering.

use super::request::WeightMode;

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
