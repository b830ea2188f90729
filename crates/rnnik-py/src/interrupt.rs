//! Ctrl-C during a native call, and progress bars for long ones.
//!
//! Python handles SIGINT by setting a flag that only the interpreter's main loop reads, so a call
//! that has released the GIL would run to its end. Two things stop it sooner:
//!
//! - At import, a SIGINT handler is added that sets one process-wide flag and then calls
//!   Python's own handler (signal-hook chains it). Every call runs with a [`CancelToken`] on that
//!   flag, which the core reads once per waypoint or target and every few integrator steps.
//! - A handler installed later with `signal.signal(SIGINT, ...)` replaces that one (Python
//!   installs its handler with `sigaction`), so the token also watches Python's own pending
//!   signals: on the thread that made the call, at most every [`SIGNAL_PERIOD`], the flag's
//!   reader takes the GIL and runs `PyErr_CheckSignals`, which calls whatever Python handler is
//!   installed. An exception it raises (`KeyboardInterrupt`, or the user's own) cancels the
//!   work and is raised when the call returns. Between those checks a read costs a clock read.
//!
//! No thread is started for calls whose work runs on the calling thread (`solve`, `track`), so
//! short calls cost nothing extra. A batch (`solve_many`) runs on worker threads, which cannot
//! run Python's handlers, so the calling thread waits in a loop that checks the signals (and
//! draws the bar with `progress=True`). A cancelled call ends with `Error::Cancelled`, and here
//! Python's pending signal is raised as Python would.
//!
//! The bar is drawn by whatever factory the Python package registered with
//! `_set_progress_factory` at import: the binding never imports the package above it, and
//! without a factory `progress=True` draws nothing.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;

use rnnik_core::{CancelToken, Error};

use crate::errors::{BindingError, guarded};

static INTERRUPTED: OnceLock<Arc<AtomicBool>> = OnceLock::new();
/// Calls under way: the flag is cleared only when none is, so one Ctrl-C stops all of them.
static IN_FLIGHT: AtomicUsize = AtomicUsize::new(0);
/// What `_set_progress_factory` registered: called as `factory(total, label, True)`, it returns
/// an object with `update(done)` and `close()`.
static PROGRESS_FACTORY: Mutex<Option<Py<PyAny>>> = Mutex::new(None);
/// How often the bar is redrawn.
const PROGRESS_PERIOD: Duration = Duration::from_millis(100);
/// How often a running call checks Python's pending signals: well under the delay a person
/// notices after Ctrl-C, and each check (taking the GIL) costs microseconds.
const SIGNAL_PERIOD: Duration = Duration::from_millis(25);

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

/// A progress bar for a call over `total` items, drawn by the registered factory.
pub(crate) struct Progress {
    pub(crate) total: usize,
    pub(crate) label: &'static str,
}

/// Where a call's work runs.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Work {
    /// On the calling thread (a solve, a track): it checks Python's signals itself.
    Inline,
    /// On worker threads (a batch): the calling thread waits and checks the signals.
    Workers,
}

/// The exception a Python signal handler raised during a call, kept to be raised after it.
type Raised = Arc<Mutex<Option<PyErr>>>;

/// A token on the process-wide flag that also checks Python's pending signals, on the calling
/// thread and at most every [`SIGNAL_PERIOD`]; an exception a handler raises goes to `raised`.
fn watched_token(flag: Arc<AtomicBool>, raised: &Raised) -> CancelToken {
    let caller = std::thread::current().id();
    let start = Instant::now();
    let next = AtomicU64::new(period_nanos());
    let raised = Arc::clone(raised);
    CancelToken::from_flag(flag).with_watch(move || {
        let now = u64::try_from(start.elapsed().as_nanos()).unwrap_or(u64::MAX);
        if now < next.load(Ordering::Relaxed) || std::thread::current().id() != caller {
            return false;
        }
        next.store(now.saturating_add(period_nanos()), Ordering::Relaxed);
        check_signals(&raised)
    })
}

fn period_nanos() -> u64 {
    u64::try_from(SIGNAL_PERIOD.as_nanos()).unwrap_or(u64::MAX)
}

/// Runs Python's handlers of pending signals (with the GIL taken for the purpose); true, with
/// the exception kept in `raised`, when one raised.
fn check_signals(raised: &Raised) -> bool {
    Python::attach(|py| match py.check_signals() {
        Ok(()) => false,
        Err(e) => {
            if let Ok(mut slot) = raised.lock() {
                slot.get_or_insert(e);
            }
            true
        }
    })
}

/// Runs `work` with the GIL released and a token that Ctrl-C cancels, whoever installed the
/// SIGINT handler; a cancelled call raises the exception of Python's handler
/// (`KeyboardInterrupt` by default). With `progress`, a bar is drawn while it runs.
pub(crate) fn run<T: Send>(
    py: Python<'_>,
    progress: Option<Progress>,
    where_: Work,
    work: impl FnOnce(&CancelToken) -> Result<T, BindingError> + Send,
) -> PyResult<T> {
    let flag = flag();
    if IN_FLIGHT.fetch_add(1, Ordering::SeqCst) == 0 {
        flag.store(false, Ordering::SeqCst);
    }
    let _in_flight = InFlight;
    let raised: Raised = Arc::default();
    let token = watched_token(flag, &raised);
    let bar = match progress {
        Some(p) => progress_bar(py, &p)?,
        None => None,
    };
    let outcome = match (&bar, where_) {
        (None, Work::Inline) => py.detach(|| guarded(|| work(&token))),
        _ => run_waiting(py, &token, &raised, bar.as_ref(), work),
    };
    if let Some(bar) = bar {
        bar.call_method1(py, "update", (token.done(),))?;
        bar.call_method0(py, "close")?;
    }
    match outcome {
        Err(BindingError::Core(Error::Cancelled)) => {
            if let Some(e) = raised.lock().ok().and_then(|mut slot| slot.take()) {
                return Err(e);
            }
            // Python's handler ran too and left its signal pending: raise it as Python would.
            py.check_signals()?;
            Err(PyKeyboardInterrupt::new_err("interrupted"))
        }
        other => Ok(other?),
    }
}

/// Registers the factory of the progress bars that calls with ``progress=True`` draw: called as
/// ``factory(total, label, True)``, it returns an object with ``update(done)`` and ``close()``
/// (``rnnik.progress.ProgressBar``, which ``import rnnik`` registers). None removes it, and
/// then no bar is drawn.
#[pyfunction]
#[pyo3(signature = (factory))]
pub(crate) fn _set_progress_factory(factory: Option<Bound<'_, PyAny>>) -> PyResult<()> {
    if let Some(f) = factory.as_ref().filter(|f| !f.is_callable()) {
        let kind = f.get_type().name()?;
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "the progress factory must be callable or None, got {kind}"
        )));
    }
    let old = std::mem::replace(&mut *lock_factory(), factory.map(Bound::unbind));
    // Released after the lock: the old factory's `__del__` may register another one.
    drop(old);
    Ok(())
}

/// The registered factory. A poisoned lock still holds a whole value (one pointer), so it is
/// used as is.
fn lock_factory() -> std::sync::MutexGuard<'static, Option<Py<PyAny>>> {
    PROGRESS_FACTORY.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// The registered factory's bar for `p`, or None when no factory is registered.
fn progress_bar(py: Python<'_>, p: &Progress) -> PyResult<Option<Py<PyAny>>> {
    let factory = lock_factory().as_ref().map(|f| f.clone_ref(py));
    let Some(factory) = factory else {
        return Ok(None);
    };
    Ok(Some(factory.call1(py, (p.total, p.label, true))?))
}

/// Runs `work` on a worker thread while this one checks Python's signals every
/// [`SIGNAL_PERIOD`] (cancelling the token when a handler raises) and redraws `bar`.
fn run_waiting<T: Send>(
    py: Python<'_>,
    token: &CancelToken,
    raised: &Raised,
    bar: Option<&Py<PyAny>>,
    work: impl FnOnce(&CancelToken) -> Result<T, BindingError> + Send,
) -> Result<T, BindingError> {
    std::thread::scope(|scope| {
        let main = std::thread::current();
        let worker = scope.spawn(move || {
            let outcome = guarded(|| work(token));
            main.unpark();
            outcome
        });
        let mut drawn = Instant::now();
        while !worker.is_finished() {
            py.detach(|| std::thread::park_timeout(SIGNAL_PERIOD));
            if !token.is_cancelled() && check_signals(raised) {
                token.cancel();
            }
            if let Some(bar) = bar.filter(|_| drawn.elapsed() >= PROGRESS_PERIOD) {
                // A failing bar (a closed stream, say) must not stop the call.
                let _ = bar.call_method1(py, "update", (token.done(),));
                drawn = Instant::now();
            }
        }
        worker.join().unwrap_or_else(|_| Err(BindingError::Panic("the worker thread panicked".into())))
    })
}
