//! Stopping a long call from another thread: a shared flag that the solver reads once per
//! waypoint (or per target of a batch) and its integrators every [`CHECK_EVERY`] steps.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Integrator steps (accepted plus rejected) between two reads of the flag: rare enough to cost
/// nothing measurable, frequent enough that even DOPRI5's slowest steps stop within milliseconds.
pub const CHECK_EVERY: usize = 64;

/// A cancellation flag and a progress counter, shared between the thread that runs a solve,
/// track or batch and any thread that watches it (a binding polling for Ctrl-C, a progress bar).
///
/// Cloning shares the flag. A cancelled call returns [`crate::Error::Cancelled`] and its partial
/// results are dropped; caps on steps and evaluations still apply as before.
#[derive(Clone, Default)]
pub struct CancelToken {
    cancelled: Arc<AtomicBool>,
    done: Arc<AtomicUsize>,
    /// Asked at every read of a clear flag, on whichever thread reads it; `true` cancels.
    watch: Option<Arc<dyn Fn() -> bool + Send + Sync>>,
}

impl std::fmt::Debug for CancelToken {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CancelToken")
            .field("cancelled", &self.cancelled)
            .field("done", &self.done)
            .field("watch", &self.watch.is_some())
            .finish()
    }
}

impl CancelToken {
    /// A fresh token: not cancelled, nothing done.
    pub fn new() -> Self {
        Self::default()
    }

    /// A token cancelled whenever `flag` is set, by [`CancelToken::cancel`] or by anything else
    /// that holds the flag (a signal handler, say), with its own progress counter.
    pub fn from_flag(flag: Arc<AtomicBool>) -> Self {
        Self { cancelled: flag, done: Arc::default(), watch: None }
    }

    /// The token, also cancelled when `watch` returns true; `watch` is asked at every read of the
    /// flag while it is clear (once per waypoint or target, every [`CHECK_EVERY`] integrator
    /// steps), on the thread doing the work, so it must be cheap most of the time (a binding
    /// checks its interpreter's pending signals there, at most every few milliseconds).
    #[must_use]
    pub fn with_watch(mut self, watch: impl Fn() -> bool + Send + Sync + 'static) -> Self {
        self.watch = Some(Arc::new(watch));
        self
    }

    /// Asks every call that holds this token (or its flag) to stop.
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    /// Whether the token was cancelled.
    #[inline]
    pub fn is_cancelled(&self) -> bool {
        if self.cancelled.load(Ordering::Relaxed) {
            return true;
        }
        match &self.watch {
            Some(watch) if watch() => {
                self.cancel();
                true
            }
            _ => false,
        }
    }

    /// How many waypoints (of a track) or targets (of a batch) are finished so far.
    pub fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }

    /// Counts one more finished waypoint or target.
    #[inline]
    pub(crate) fn add_done(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_watch_that_says_stop_cancels_every_holder_of_the_flag() {
        let asked = Arc::new(AtomicUsize::new(0));
        let counter = Arc::clone(&asked);
        let flag = Arc::new(AtomicBool::new(false));
        let token =
            CancelToken::from_flag(Arc::clone(&flag)).with_watch(move || counter.fetch_add(1, Ordering::Relaxed) >= 2);
        let plain = CancelToken::from_flag(Arc::clone(&flag));
        assert!(!token.is_cancelled() && !token.is_cancelled() && !plain.is_cancelled());
        assert!(token.is_cancelled() && plain.is_cancelled());
        // Once the flag is set the watch is no longer asked.
        assert!(token.is_cancelled());
        assert_eq!(asked.load(Ordering::Relaxed), 3);
    }
}
