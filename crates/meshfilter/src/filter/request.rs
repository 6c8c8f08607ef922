//! What a user asked `smooth` for, before defaults: the filter family and
//! its knobs, resolved once into a [`Filter`] (the CLI's `smooth` and
//! `spectrum`, the Python `smooth` and `transfer`, the studio's plot).
//! Errors name the knobs in braces, as [`crate::denoise::DenoiseRequest`]'s
//! do, for each front end to spell.

use super::{Filter, Window, TAUBIN_LAMBDA, TAUBIN_MU};
use crate::error::{Error, RequestError, Result};

/// A vertex filter family (paper §4–5; Taubin, Zhang & Golub 1996).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FilterKind {
    /// Repeated steps of one λ (it shrinks).
    Laplacian,
    /// Taubin's λ|μ (the default).
    #[default]
    Taubin,
    /// The windowed-sinc low-pass.
    Sinc,
    /// Given step sizes.
    List,
}

/// The knobs of a vertex filter, each `None` until chosen.
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct FilterRequest {
    /// The family [default: taubin].
    pub filter: Option<FilterKind>,
    /// λ [default: 0.6307, Taubin's].
    pub lambda: Option<f64>,
    /// Taubin's μ [default: −0.6732, or from `pass_band`].
    pub mu: Option<f64>,
    /// The pass-band frequency k_PB (taubin, sinc) [sinc default: 0.1].
    pub pass_band: Option<f64>,
    /// The sinc filter's window [default: Nuttall].
    pub window: Option<Window>,
    /// Single Laplacian steps [default: 10; sinc 20].
    pub steps: Option<usize>,
    /// The step sizes of `list`.
    pub lambdas: Option<Vec<f64>>,
}

fn refuse(knob: &'static str, present: bool, family: &str) -> Result<()> {
    if present {
        Err(Error::Request(RequestError::new(
            knob,
            format!("{{{knob}}} does not apply to {{filter}} {family}"),
        )))
    } else {
        Ok(())
    }
}

impl FilterRequest {
    /// `steps` single steps of `filter`, every other knob its default
    /// (Taubin's λ = 0.6307, μ = −0.6732).
    pub fn steps_of(filter: FilterKind, steps: usize) -> Self {
        Self {
            filter: Some(filter),
            steps: Some(steps),
            ..Self::default()
        }
    }

    /// The filter asked for.
    ///
    /// # Errors
    /// [`Error::Request`] for knobs of another family (or μ and a pass band
    /// together, or a list without its steps); an invalid schedule.
    ///
    /// # Examples
    /// ```
    /// use meshfilter::filter::request::FilterRequest;
    /// let f = FilterRequest::default().resolve()?;
    /// assert_eq!(f.step_count(), 10);
    /// # Ok::<(), meshfilter::Error>(())
    /// ```
    pub fn resolve(&self) -> Result<Filter> {
        let lambda = self.lambda.unwrap_or(TAUBIN_LAMBDA);
        match self.filter.unwrap_or_default() {
            FilterKind::Laplacian => {
                refuse("mu", self.mu.is_some(), "laplacian")?;
                refuse("pass_band", self.pass_band.is_some(), "laplacian")?;
                refuse("lambdas", self.lambdas.is_some(), "laplacian")?;
                refuse("window", self.window.is_some(), "laplacian")?;
                Filter::laplacian(lambda, self.steps.unwrap_or(10))
            }
            FilterKind::Taubin => {
                refuse("lambdas", self.lambdas.is_some(), "taubin")?;
                refuse("window", self.window.is_some(), "taubin")?;
                let steps = self.steps.unwrap_or(10);
                match (self.mu, self.pass_band) {
                    (Some(_), Some(_)) => Err(Error::Request(RequestError::new(
                        "mu",
                        "give either {mu} or {pass_band}, not both",
                    ))),
                    (None, Some(kpb)) => Filter::taubin_pass_band(lambda, kpb, steps),
                    (mu, None) => Filter::taubin(lambda, mu.unwrap_or(TAUBIN_MU), steps),
                }
            }
            FilterKind::Sinc => {
                refuse("mu", self.mu.is_some(), "sinc")?;
                refuse("lambdas", self.lambdas.is_some(), "sinc")?;
                refuse("lambda", self.lambda.is_some(), "sinc")?;
                Filter::windowed_sinc(
                    self.pass_band.unwrap_or(0.1),
                    self.steps.unwrap_or(20),
                    self.window.unwrap_or_default(),
                )
            }
            FilterKind::List => {
                refuse("mu", self.mu.is_some(), "list")?;
                refuse("pass_band", self.pass_band.is_some(), "list")?;
                refuse("steps", self.steps.is_some(), "list")?;
                refuse("lambda", self.lambda.is_some(), "list")?;
                refuse("window", self.window.is_some(), "list")?;
                let lambdas = self.lambdas.clone().ok_or_else(|| {
                    Error::Request(RequestError::new(
                        "filter",
                        "{filter} list needs {lambdas} L1,L2,...",
                    ))
                })?;
                Filter::list(lambdas)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_taubins_and_foreign_knobs_are_refused() {
        let f = FilterRequest::default().resolve().unwrap();
        assert_eq!(
            f.lambdas().unwrap()[..2],
            [TAUBIN_LAMBDA, TAUBIN_MU],
            "Taubin's λ|μ pair"
        );
        let r = FilterRequest {
            filter: Some(FilterKind::Sinc),
            lambda: Some(0.5),
            ..Default::default()
        };
        let Err(Error::Request(e)) = r.resolve() else {
            panic!("lambda refused for sinc")
        };
        assert_eq!(e.to_string(), "lambda does not apply to filter sinc");
    }
}
