//! Stopping a long run from outside: a cancellation token, and a time
//! budget.
//!
//! The filters run in loops of steps and rounds; a front end that must
//! stay responsive (the studio superseding a run by a newer one, Python's
//! Ctrl-C, a time budget) cannot wait for hours of them to end. A
//! [`CancelToken`] is installed for the work a closure does with
//! [`with_token`]; the loops call [`check`] between steps and rounds (the
//! one smoothing loop of [`crate::filter::smooth`] covers every filter, on the
//! positions and on the sphere, and the exact solve checks between
//! conjugate-gradient iterations), which then ends the run with
//! [`Error::Cancelled`]. The token lives in a thread-local of the thread
//! that runs the loops: their inner passes run in parallel on rayon's pool,
//! but each step is issued from that one thread, so no global state is
//! shared between independent calls.

use crate::{Error, Result};
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A shared flag that asks a run to stop, and an optional deadline.
#[derive(Debug, Clone, Default)]
pub struct CancelToken {
    flag: Arc<AtomicBool>,
    deadline: Option<(Instant, Duration)>,
}

impl CancelToken {
    /// A token that is not cancelled and has no deadline.
    pub fn new() -> Self {
        Self::default()
    }

    /// The same token, and a run using it also stops once `budget` has
    /// passed from now.
    pub fn with_budget(mut self, budget: Duration) -> Self {
        self.deadline = Some((Instant::now() + budget, budget));
        self
    }

    /// Asks every run using this token (or a clone of it) to stop at its
    /// next check.
    pub fn cancel(&self) {
        self.flag.store(true, Ordering::SeqCst);
    }

    /// True once [`cancel`](Self::cancel) was called.
    pub fn is_cancelled(&self) -> bool {
        self.flag.load(Ordering::SeqCst)
    }

    /// `Err` when the run must stop: cancelled, or past its deadline.
    fn check(&self) -> Result<()> {
        if self.is_cancelled() {
            return Err(Error::Cancelled("the run was cancelled".into()));
        }
        match self.deadline {
            Some((at, budget)) if Instant::now() >= at => Err(Error::Cancelled(format!(
                "the run took longer than its time budget of {:.0} s",
                budget.as_secs_f64()
            ))),
            _ => Ok(()),
        }
    }
}

thread_local! {
    static CURRENT: RefCell<Option<CancelToken>> = const { RefCell::new(None) };
}

/// Runs `work` with `token` installed: the library's loops that `work`
/// runs on this thread stop with [`Error::Cancelled`] once the token is
/// cancelled or past its deadline. The previous token (if any) is restored
/// afterwards, also when `work` panics.
pub fn with_token<T>(token: &CancelToken, work: impl FnOnce() -> T) -> T {
    struct Restore(Option<CancelToken>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let previous = self.0.take();
            CURRENT.with(|c| *c.borrow_mut() = previous);
        }
    }
    let previous = CURRENT.with(|c| c.borrow_mut().replace(token.clone()));
    let _restore = Restore(previous);
    work()
}

/// `Err(Error::Cancelled)` when the token installed on this thread asks to
/// stop; `Ok` when it does not, or when there is none.
///
/// # Errors
/// [`Error::Cancelled`] with the reason.
pub fn check() -> Result<()> {
    CURRENT.with(|c| match &*c.borrow() {
        Some(token) => token.check(),
        None => Ok(()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cancelled_token_stops_only_its_own_work() {
        let token = CancelToken::new();
        assert!(with_token(&token, check).is_ok());
        token.cancel();
        assert!(matches!(
            with_token(&token, check),
            Err(Error::Cancelled(_))
        ));
        // Outside with_token nothing is installed.
        assert!(check().is_ok());
        // Another thread's token is its own.
        let other = CancelToken::new();
        std::thread::spawn(move || assert!(with_token(&other, check).is_ok()))
            .join()
            .unwrap();
    }

    #[test]
    fn a_budget_expires() {
        let token = CancelToken::new().with_budget(Duration::ZERO);
        let e = with_token(&token, check).unwrap_err();
        assert!(e.to_string().contains("time budget"), "{e}");
    }

    #[test]
    fn the_previous_token_is_restored() {
        let outer = CancelToken::new();
        let inner = CancelToken::new();
        inner.cancel();
        with_token(&outer, || {
            assert!(with_token(&inner, check).is_err());
            assert!(check().is_ok());
        });
    }
}
