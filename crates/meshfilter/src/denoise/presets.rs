//! The defaults of each normal-weight mode: the paper's schedule for the
//! linear weights, the reference code's for guided filtering.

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
