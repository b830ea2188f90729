//! The worker threads of batch solves: how many, and the pool they run on, safe across `fork`.
//!
//! A batch never runs on rayon's global pool. That pool's threads belong to the process that
//! started them: a child made by `fork` (Python's `multiprocessing` default on Linux) inherits
//! the pool's bookkeeping but none of its threads, so the first parallel call there waits forever
//! for workers that do not exist. Instead a batch runs on a pool of rnnik's own, cached with the
//! id of the process that built it; a process that finds a pool built by another (its parent)
//! leaves that pool untouched (not even dropped: dropping signals the parent's threads through
//! locks that may have been copied mid-use) and builds its own.
//!
//! Caching matters for small batches. Measured from Python on a loaded 2-core machine (best of
//! 30 x 50 calls, 8 PA-10 targets): 24 µs a call on one thread, 34 µs on the cached pool of 2,
//! 66 µs when the pool is rebuilt on every call (thread counts alternating 2 and 3). A per-call
//! pool would double the cost of a small batch; the cache keeps one pool, for the last count.

use std::sync::{Arc, Mutex, TryLockError};

use rayon::prelude::*;

use crate::error::SettingsError;

/// The most worker threads a batch accepts. A fixed number rather than a multiple of the cores,
/// so that a call valid on one machine is valid on every other; high enough for any real machine
/// (the largest servers have a few hundred hardware threads), low enough that a mistyped count
/// (`10**6`) is refused at once instead of starting a million threads.
pub const MAX_THREADS: usize = 1024;

/// The pool of the last parallel batch: its process, its thread count, the pool.
struct CachedPool {
    process: u32,
    threads: usize,
    pool: Arc<rayon::ThreadPool>,
}

static POOL: Mutex<Option<CachedPool>> = Mutex::new(None);

/// The worker count asked for, checked: `None` means one per core.
///
/// # Errors
/// [`SettingsError::Invalid`] naming `threads` when it is 0 or above [`MAX_THREADS`].
pub fn thread_count(threads: Option<usize>) -> Result<usize, SettingsError> {
    match threads {
        None => Ok(std::thread::available_parallelism().map_or(1, usize::from)),
        Some(0) => Err(SettingsError::Invalid { field: "threads", value: 0.0, requirement: "must be >= 1" }),
        Some(count) if count > MAX_THREADS => Err(SettingsError::Invalid {
            field: "threads",
            // Only shown in the message; a count this large is exact enough as a float.
            value: count as f64,
            requirement: "must be <= 1024 (rnnik::tracking::MAX_THREADS)",
        }),
        Some(count) => Ok(count),
    }
}

/// Items a parallel batch runs between two looks at the errors so far. An error (a cancelled
/// batch) is seen at the end of the block it happened in; the remaining blocks do not run. A
/// block of PA-10 solves is about 1.5 ms of work on 2 threads: long enough that splitting it
/// costs nothing measurable, short enough that a cancelled batch stops at once.
const BLOCK: usize = 512;

/// `f(state, k)` for `k` in `0..count`, in order, on up to `threads` workers (see
/// [`thread_count`]), each worker with its own `state` from `init`; the first error stops the
/// batch.
///
/// No more workers are used than there are items, and one runs on the calling thread, so a
/// result never depends on the thread count as long as `f` depends on its `k` alone. When no
/// thread can be started the items run on the calling thread. After an error (a cancelled batch,
/// say) no new block of items starts, and the results already made are dropped, not gathered: a
/// batch of millions cancelled early returns as soon as its running block ends.
///
/// # Errors
/// Those of [`thread_count`], and the first error of `f` (in item order, within the block that
/// failed).
pub(crate) fn try_map_init<S, T, E>(
    count: usize,
    threads: Option<usize>,
    init: impl Fn() -> S + Sync + Send,
    f: impl Fn(&mut S, usize) -> Result<T, E> + Sync + Send,
) -> Result<Vec<T>, E>
where
    T: Send,
    E: Send + From<SettingsError>,
{
    let workers = thread_count(threads)?.min(count);
    let sequential = || {
        let mut state = init();
        (0..count).map(|k| f(&mut state, k)).collect()
    };
    if workers <= 1 {
        return sequential();
    }
    let Some(pool) = pool(workers) else {
        return sequential();
    };
    pool.install(|| {
        let mut out = Vec::with_capacity(count);
        let mut block = Vec::with_capacity(BLOCK.min(count));
        for start in (0..count).step_by(BLOCK) {
            let items = start..(start + BLOCK).min(count);
            items.into_par_iter().map_init(&init, |s, k| f(s, k)).collect_into_vec(&mut block);
            for result in block.drain(..) {
                out.push(result?);
            }
        }
        Ok(out)
    })
}

/// A pool of `threads` workers built by this process: the cached one when it fits, otherwise a
/// new one (cached in turn). `None` when no thread can be started.
fn pool(threads: usize) -> Option<Arc<rayon::ThreadPool>> {
    let process = std::process::id();
    let build = || rayon::ThreadPoolBuilder::new().num_threads(threads).build().ok().map(Arc::new);
    let mut slot = match POOL.try_lock() {
        Ok(slot) => slot,
        // Another thread is swapping the cache (or a fork copied the lock while it was held):
        // a pool for this call alone, rather than waiting.
        Err(TryLockError::WouldBlock) => return build(),
        Err(TryLockError::Poisoned(poisoned)) => poisoned.into_inner(),
    };
    if let Some(cached) = slot.as_ref()
        && cached.process == process
        && cached.threads == threads
    {
        return Some(Arc::clone(&cached.pool));
    }
    let pool = build()?;
    if let Some(stale) = slot.replace(CachedPool { process, threads, pool: Arc::clone(&pool) })
        && stale.process != process
    {
        // The parent's pool: its threads do not exist here, and dropping it would signal them.
        std::mem::forget(stale);
    }
    Some(pool)
}
