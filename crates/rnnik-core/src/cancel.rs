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
#[derive(Debug, Clone, Default)]
pub struct CancelToken {
    cancelled: Arc<AtomicBool>,
    done: Arc<AtomicUsize>,
}

impl CancelToken {
    /// A fresh token: not cancelled, nothing done.
    pub fn new() -> Self {
        Self::default()
    }

    /// A token cancelled whenever `flag` is set, by [`CancelToken::cancel`] or by anything else
    /// that holds the flag (a signal handler, say), with its own progress counter.
    pub fn from_flag(flag: Arc<AtomicBool>) -> Self {
        Self { cancelled: flag, done: Arc::default() }
    }

    /// Asks every call that holds this token (or its flag) to stop.
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    /// Whether the token was cancelled.
    #[inline]
    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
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
