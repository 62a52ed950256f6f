//! Run control passed to every long engine computation: a stop token and an optional progress
//! callback, bundled in [`Control`].
//!
//! The engine holds no global state here. A caller that wants to cancel one run among several
//! gives each its own [`StopToken`]; a caller that wants silence passes [`Control::none`]. The
//! `geardyn` command, the REPL and the script bindings build their `Control` in
//! `crate::script::run_control` (a token wrapping the process-wide Ctrl-C flag and terminal
//! progress bars).
//!
//! Long loops poll the token cheaply (one relaxed atomic load every few thousand steps) and
//! report progress at the same cadence, so a run stops with its partial result.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A cloneable stop request: every clone shares one flag, so any holder can stop a run.
#[derive(Clone, Debug, Default)]
pub struct StopToken(Arc<AtomicBool>);

impl StopToken {
    /// A fresh token, not stopped.
    pub fn new() -> Self {
        StopToken::default()
    }

    /// Ask every computation polling this token (or a clone) to stop at its next poll.
    pub fn stop(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// True once [`StopToken::stop`] was called since the last [`StopToken::reset`].
    #[inline]
    pub fn is_stopped(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// Clear the request, e.g. before the next run or REPL line.
    pub fn reset(&self) {
        self.0.store(false, Ordering::Relaxed);
    }
}

/// Receiver of progress reports from a long computation.
///
/// `update` is called with `done = 0` when the work starts, then with `done` increasing (units
/// of work, e.g. time steps, out of `total`), ending at `done == total` when the work
/// completes; `finish` is called once when the work ends, complete or not (stopped, diverged).
pub trait Progress: Send + Sync {
    /// `done` of `total` units of the work `what` (e.g. "1D run") are complete.
    fn update(&self, what: &str, done: u64, total: u64);

    /// The work `what` ended (complete, stopped or failed); the default does nothing.
    fn finish(&self, _what: &str) {}
}

impl<F: Fn(&str, u64, u64) + Send + Sync> Progress for F {
    fn update(&self, what: &str, done: u64, total: u64) {
        self(what, done, total)
    }
}

/// What a long computation polls: a stop token and an optional progress receiver.
#[derive(Clone, Default)]
pub struct Control {
    /// The stop request polled by the computation.
    pub stop: StopToken,
    /// Progress receiver; `None`: silent.
    pub progress: Option<Arc<dyn Progress>>,
}

impl std::fmt::Debug for Control {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Control")
            .field("stopped", &self.stop.is_stopped())
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl Control {
    /// A control that never stops (its token is held by nobody else) and reports nothing.
    pub fn none() -> Self {
        Control::default()
    }

    /// This control with the stop token `stop` (clone it to keep a handle that can stop the run).
    pub fn with_stop(mut self, stop: StopToken) -> Self {
        self.stop = stop;
        self
    }

    /// This control reporting progress to `progress`.
    pub fn with_progress(mut self, progress: Arc<dyn Progress>) -> Self {
        self.progress = Some(progress);
        self
    }

    /// This control reporting progress to the closure `f(what, done, total)`.
    pub fn with_progress_fn(self, f: impl Fn(&str, u64, u64) + Send + Sync + 'static) -> Self {
        self.with_progress(Arc::new(f))
    }

    /// True once a stop was requested.
    #[inline]
    pub fn is_stopped(&self) -> bool {
        self.stop.is_stopped()
    }

    /// Report `done` of `total` units of `what` (nothing without a progress receiver).
    #[inline]
    pub fn report(&self, what: &str, done: u64, total: u64) {
        if let Some(p) = &self.progress {
            p.update(what, done, total);
        }
    }

    /// Tell the progress receiver that `what` ended.
    pub fn finish(&self, what: &str) {
        if let Some(p) = &self.progress {
            p.finish(what);
        }
    }
}

#[cfg(test)]
impl Control {
    /// A control whose own token is stopped by its progress callback once `done` reaches
    /// `steps` (tests of partial results; the token is private to this control).
    pub(crate) fn stopping_at(steps: u64) -> Control {
        let token = StopToken::new();
        let stopper = token.clone();
        Control::none()
            .with_stop(token)
            .with_progress_fn(move |_, done, _| {
                if done >= steps {
                    stopper.stop();
                }
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_of_a_token_share_the_flag_and_tokens_are_independent() {
        let a = StopToken::new();
        let a2 = a.clone();
        let b = StopToken::new();
        a2.stop();
        assert!(a.is_stopped() && !b.is_stopped());
        a.reset();
        assert!(!a2.is_stopped());
        let c = Control::none().with_stop(b.clone());
        b.stop();
        assert!(c.is_stopped() && !Control::none().is_stopped());
        assert_eq!(
            format!("{c:?}"),
            "Control { stopped: true, progress: false }"
        );
    }
}
