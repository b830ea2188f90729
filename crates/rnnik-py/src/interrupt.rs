//! Ctrl-C during a native call, and progress bars for long ones.
//!
//! Python handles SIGINT by setting a flag that only the interpreter's main loop reads, so a call
//! that has released the GIL would run to its end. At import, a SIGINT handler is added that sets
//! one process-wide flag and then calls Python's own handler (signal-hook chains it). Every call
//! runs with a [`CancelToken`] on that flag, which the core reads once per waypoint or target and
//! every few integrator steps; a cancelled call ends with `Error::Cancelled`, and here Python's
//! pending signal is raised (`KeyboardInterrupt`, or whatever handler the user installed). No
//! thread is started for this, so short calls cost nothing extra; with `progress=True` a worker
//! thread runs the call while this one draws the bar.
//!
//! A handler installed later with `signal.signal(SIGINT, ...)` replaces this one (Python installs
//! its handler with `sigaction`): native calls then run to their end again before the signal is
//! seen.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;

use rnnik_core::{CancelToken, Error};

use crate::errors::{BindingError, guarded};

static INTERRUPTED: OnceLock<Arc<AtomicBool>> = OnceLock::new();
/// Calls under way: the flag is cleared only when none is, so one Ctrl-C stops all of them.
static IN_FLIGHT: AtomicUsize = AtomicUsize::new(0);
/// How often the bar is redrawn.
const PROGRESS_PERIOD: Duration = Duration::from_millis(100);

fn flag() -> Arc<AtomicBool> {
    Arc::clone(INTERRUPTED.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        // Without the handler (registration refused) calls still work; they are not interruptible.
        #[cfg(unix)]
        let _ = signal_hook::flag::register(signal_hook::consts::SIGINT, Arc::clone(&flag));
        flag
    }))
}

/// Installs the SIGINT handler (at module import).
pub(crate) fn install() {
    let _ = flag();
}

struct InFlight;

impl Drop for InFlight {
    fn drop(&mut self) {
        IN_FLIGHT.fetch_sub(1, Ordering::SeqCst);
    }
}

/// A progress bar for a call over `total` items, drawn by `rnnik.progress.ProgressBar`.
pub(crate) struct Progress {
    pub(crate) total: usize,
    pub(crate) label: &'static str,
}

/// Runs `work` with the GIL released and a token that Ctrl-C cancels; a cancelled call raises
/// Python's pending signal (`KeyboardInterrupt`). With `progress`, a bar is drawn while it runs.
pub(crate) fn run<T: Send>(
    py: Python<'_>,
    progress: Option<Progress>,
    work: impl FnOnce(&CancelToken) -> Result<T, BindingError> + Send,
) -> PyResult<T> {
    let flag = flag();
    if IN_FLIGHT.fetch_add(1, Ordering::SeqCst) == 0 {
        flag.store(false, Ordering::SeqCst);
    }
    let _in_flight = InFlight;
    let token = CancelToken::from_flag(flag);
    let bar = match progress {
        Some(p) => progress_bar(py, &p)?,
        None => None,
    };
    let outcome = match &bar {
        None => py.detach(|| guarded(|| work(&token))),
        Some(bar) => run_with_bar(py, &token, bar, work),
    };
    if let Some(bar) = bar {
        bar.call_method1(py, "update", (token.done(),))?;
        bar.call_method0(py, "close")?;
    }
    match outcome {
        Err(BindingError::Core(Error::Cancelled)) => {
            // Python's handler ran too and left its signal pending: raise it as Python would.
            py.check_signals()?;
            Err(PyKeyboardInterrupt::new_err("interrupted"))
        }
        other => Ok(other?),
    }
}

/// `rnnik.progress.ProgressBar(total, label, enabled=True)`, or None when the module is missing.
fn progress_bar(py: Python<'_>, p: &Progress) -> PyResult<Option<Py<PyAny>>> {
    let Ok(module) = py.import("rnnik.progress") else {
        return Ok(None);
    };
    let bar = module.getattr("ProgressBar")?.call1((p.total, p.label, true))?;
    Ok(Some(bar.unbind()))
}

fn run_with_bar<T: Send>(
    py: Python<'_>,
    token: &CancelToken,
    bar: &Py<PyAny>,
    work: impl FnOnce(&CancelToken) -> Result<T, BindingError> + Send,
) -> Result<T, BindingError> {
    std::thread::scope(|scope| {
        let main = std::thread::current();
        let worker = scope.spawn(move || {
            let outcome = guarded(|| work(token));
            main.unpark();
            outcome
        });
        while !worker.is_finished() {
            py.detach(|| std::thread::park_timeout(PROGRESS_PERIOD));
            // A failing bar (a closed stream, say) must not stop the call.
            let _ = bar.call_method1(py, "update", (token.done(),));
        }
        worker.join().unwrap_or_else(|_| Err(BindingError::Panic("the worker thread panicked".into())))
    })
}
