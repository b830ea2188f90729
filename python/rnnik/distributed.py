"""Batches spread over a Ray cluster: ``solve_many`` in chunks, one Ray task per chunk.

The solver goes into Ray's object store once; every task fetches it, solves its chunk with the
local ``Solver.solve_many`` on as many threads as the CPUs Ray gave the task, and returns its
``Solution`` list. Results come back in input order and are bit-identical to the local call on
the same machine image: each solve depends only on its own target, its start and the solver (the
restart sequence, when the solver has restarts, is the same for every target), never on the
chunk it ran in or on the thread count. Nodes with another build of the math library may differ
in the last bits.

Every ``Solution`` crosses the object store pickled, and the calling process unpickles them all:
that, not the solving, bounds ``solve_many`` over Ray on a fast solver (see docs/scale.md). Work
that needs less than the full solutions back (a map, a dataset of joint values) should reduce
them in the tasks: ``map_chunks`` runs any function over chunks the same way (the reach job
does so).

Ray is an optional dependency (``pip install rnnik[ray]``); ``import rnnik`` never imports it.

Example:
    >>> import numpy as np, rnnik, rnnik.distributed
    >>> solver = rnnik.Solver(rnnik.Robot.pa10())
    >>> targets = np.tile([0.5, 0.1, 0.6], (10_000, 1))
    >>> sols = rnnik.distributed.solve_many(solver, targets, np.zeros(7))  # doctest: +SKIP
"""

from __future__ import annotations

import logging
import math
import socket
import threading
import time
from collections.abc import Sequence
from typing import Any, Callable, Optional, TypeVar

import numpy as np
import numpy.typing as npt

try:
    import ray
except ImportError as error:  # pragma: no cover - exercised in a subprocess by the tests
    raise ImportError(
        "rnnik.distributed needs Ray, an optional dependency: pip install rnnik[ray]"
    ) from error

from rnnik._address import ADDRESS_FORMS, Address, parse_address
from rnnik._rnnik import RnnikError, SettingsError, Solution, Solver
from rnnik.progress import ProgressBar

__all__ = ["DEFAULT_CHUNK_SIZE", "DEFAULT_CONNECT_TIMEOUT", "ClusterError", "connect", "map_chunks", "solve_many"]

DEFAULT_CONNECT_TIMEOUT = 30.0
"""How long ``connect`` waits for a cluster to answer by default, s. Ray itself retries a GCS
address that does not answer for minutes (20 attempts and more) and a ``ray://`` address for
about half a minute; a cluster that is up answers within a second or two."""

DEFAULT_CHUNK_SIZE = 2048
"""Targets per Ray task by default. A chunk then costs about a tenth of a second of solving and
pickling its solutions, well above Ray's overhead of a few milliseconds per task, while a batch
of some hundred thousand targets still gives every CPU of a small cluster tasks to balance."""

_WAIT_INTERVAL = 0.1
"""Longest single wait for a finished task, s: Ctrl-C and the progress bar are served between
waits, so this bounds how late either reacts."""

_TASKS_PER_CPU = 4
"""Tasks kept in flight per CPU of the cluster (at least ``_MIN_IN_FLIGHT``): enough that no CPU
waits for the next chunk, few enough that a long batch is not all in the object store at once."""

_MIN_IN_FLIGHT = 8

T = TypeVar("T")


class ClusterError(RnnikError, ConnectionError):
    """No Ray cluster could be joined at the address given: the host is unknown, nothing
    listens there, it did not answer within the timeout, or Ray refused the connection (the
    message says which, with Ray's own words)."""


# A join that timed out goes on in its thread (Ray's connect cannot be cancelled); a second
# join while it runs would race it for the process's one Ray connection.
_pending_join: Optional[tuple[str, threading.Thread]] = None


class _QuietThreadWarning(logging.Filter):
    """Drops Ray's note that a join outside the main thread sets no SIGTERM handler: the
    default handler (the process ends) is the one wanted."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "SIGTERM handler is not set" not in record.getMessage()


def _check_timeout(timeout: float) -> float:
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not (math.isfinite(timeout) and timeout > 0):
        raise SettingsError(f"timeout must be a finite number of seconds > 0, got {timeout!r}")
    return float(timeout)


def _probe(target: Address, timeout: float) -> None:
    """Opens and closes a TCP connection to the address, so that an unknown host or a closed
    port fails at once and with its reason, before Ray retries it for minutes."""
    assert target.host is not None and target.port is not None
    where = f"{target.host}:{target.port}"
    try:
        with socket.create_connection((target.host, target.port), timeout=timeout):
            pass
    except socket.gaierror as error:
        raise ClusterError(f"Ray address {target.text!r}: cannot resolve host {target.host!r} ({error})") from None
    except ConnectionRefusedError:
        raise ClusterError(f"Ray address {target.text!r}: nothing listens at {where} (connection refused)") from None
    except (socket.timeout, TimeoutError):
        raise ClusterError(f"Ray address {target.text!r}: {where} did not answer within {timeout:g} s") from None
    except OSError as error:
        raise ClusterError(f"Ray address {target.text!r}: cannot reach {where} ({error})") from None


def _join(target: Address, wait: float, timeout: float) -> None:
    """``ray.init(address=...)`` in a thread, waited for at most ``wait`` seconds (what is left
    of ``timeout``, which the message names)."""
    global _pending_join
    outcome: dict[str, BaseException] = {}

    def run() -> None:
        try:
            ray.init(address=target.text)
        except BaseException as error:  # handed to the caller's thread
            outcome["error"] = error

    quiet = _QuietThreadWarning()
    worker_log = logging.getLogger("ray._private.worker")
    worker_log.addFilter(quiet)
    # A daemon thread: a join that never returns does not keep the process alive at exit.
    thread = threading.Thread(target=run, name="rnnik-ray-connect", daemon=True)
    try:
        thread.start()
        thread.join(wait)
    finally:
        worker_log.removeFilter(quiet)
    if thread.is_alive():
        _pending_join = (target.text, thread)
        raise ClusterError(
            f"Ray address {target.text!r}: no Ray cluster answered within {timeout:g} s (timeout); "
            f"is it {ADDRESS_FORMS}, and is the cluster up?"
        )
    error = outcome.get("error")
    if error is None:
        return
    if isinstance(error, ImportError) and target.client:
        raise ClusterError(
            f"Ray address {target.text!r}: ray:// needs Ray's client (grpcio), which is missing: "
            f"pip install 'rnnik[ray]' (or 'ray[client]') ({error})"
        ) from error
    if isinstance(error, (KeyboardInterrupt, SystemExit)):
        raise error
    message = " ".join(str(error).split()) or type(error).__name__
    raise ClusterError(f"Ray address {target.text!r}: Ray could not connect: {message}") from error


def connect(address: Optional[str] = None, *, timeout: float = DEFAULT_CONNECT_TIMEOUT) -> None:
    """Makes sure this process is connected to Ray.

    Args:
        address: None uses the Ray already initialised in this process, else starts a local
            one (all CPUs of this machine); ``"auto"`` joins the cluster this machine belongs
            to; ``"ray://host:10001"`` (Ray's client) or ``"host:6379"`` (the cluster's GCS)
            joins that cluster. An address is only used when this process has not initialised
            Ray yet.
        timeout: the longest wait for the cluster at ``address`` to answer, s (default
            ``DEFAULT_CONNECT_TIMEOUT``, 30 s). The host and port are tried first with a plain
            TCP connection, so an unknown host or a closed port fails at once.

    Raises:
        SettingsError: ``address`` is not one of the forms above, or ``timeout`` is not > 0.
        ClusterError: no cluster could be joined: the host is unknown, nothing listens at the
            port, it did not answer within ``timeout`` (Ray's attempt then goes on in the
            background, and a later ``connect`` with an address raises at once), or Ray
            refused (its message is quoted).
    """
    timeout = _check_timeout(timeout)
    target = None if address is None else parse_address(address)
    if ray.is_initialized():
        return
    if target is None:
        ray.init()
        return
    if _pending_join is not None and _pending_join[1].is_alive():
        raise ClusterError(
            f"Ray address {target.text!r}: an earlier attempt to join {_pending_join[0]!r} timed out and is "
            f"still under way in this process; start a new process to join another cluster"
        )
    started = time.monotonic()
    if target.host is not None:
        _probe(target, timeout)
    _join(target, max(0.1, timeout - (time.monotonic() - started)), timeout)


def _check_resources(cpus_per_task: int) -> int:
    """The cluster's CPUs, after checking that some node can run a task of ``cpus_per_task``:
    Ray would otherwise keep such a task pending for ever."""
    listed: list[dict[str, Any]] = ray.nodes()  # type: ignore[no-untyped-call]
    nodes = [node for node in listed if node.get("Alive", True)]
    per_node = [float(node.get("Resources", {}).get("CPU", 0.0)) for node in nodes]
    total = float(ray.cluster_resources().get("CPU", 0.0))
    if not any(cpus >= cpus_per_task for cpus in per_node):
        counts = ", ".join(f"{cpus:g}" for cpus in per_node) or "none"
        raise SettingsError(
            f"cpus_per_task = {cpus_per_task}: no node of the Ray cluster has that many CPUs "
            f"(CPUs per node: {counts}; {total:g} in all); a task runs on one node, so ask for at most "
            f"{max(per_node, default=0.0):g}"
        )
    return max(1, int(total))


def _assigned_cpus(default: int) -> int:
    """The CPUs Ray reserved for the running task (its ``num_cpus``), at least 1."""
    try:
        context: Any = ray.get_runtime_context()
        assigned: dict[str, float] = context.get_assigned_resources()
    except Exception:  # outside a task (a local test of the chunk function): use the default
        return max(1, default)
    return max(1, int(assigned.get("CPU", default)))


def _solve_chunk(solver: Solver, targets: np.ndarray, q0s: np.ndarray, cpus: int) -> list[Solution]:
    """One task: the local batch call on the CPUs Ray gave this task."""
    return solver.solve_many(targets, q0s, threads=_assigned_cpus(cpus))


def map_chunks(
    function: Callable[..., T],
    shared: Any,
    chunks: Sequence[tuple[Any, ...]],
    *,
    sizes: Sequence[int],
    address: Optional[str] = None,
    cpus_per_task: int = 1,
    max_retries: int = 3,
    progress: bool = True,
    label: str = "",
    timeout: float = DEFAULT_CONNECT_TIMEOUT,
    collect: Optional[Callable[[int, T], None]] = None,
) -> list[T]:
    """Runs ``function(shared, *chunk, cpus_per_task)`` as one Ray task per chunk and returns the
    results in chunk order.

    ``shared`` (a solver, say) goes into the object store once and every task reads it from
    there. Tasks are submitted as earlier ones finish, four per CPU of the cluster in flight
    (at least eight), and a chunk is read (``chunks[k]``) only when its task is submitted, so
    ``chunks`` may be a sequence that builds each chunk on demand. Before any task, the cluster
    is checked to have a node with ``cpus_per_task`` CPUs (Ray would keep a larger task
    pending for ever). A task that fails through a lost worker or node is retried by Ray up to
    ``max_retries`` times; an exception raised by ``function`` is not retried (it would fail
    again) and propagates, with the outstanding tasks cancelled. Ctrl-C while waiting cancels
    every outstanding task (force: their workers are stopped) and raises ``KeyboardInterrupt``.

    Args:
        function: the work of one chunk (Ray ships a script's function by value, an installed
            module's by reference).
        shared: the first argument of every call.
        chunks: the remaining arguments of each call.
        sizes: units of work in each chunk (the progress bar counts them).
        address: see ``connect``.
        cpus_per_task: CPUs reserved for each task, >= 1 (handed to ``function`` as its last
            argument, to size its thread pool).
        max_retries: retries of a task lost to a worker or node failure, >= 0.
        progress: a progress bar with an ETA on a terminal's stderr.
        label: the progress bar's label.
        timeout: see ``connect``.
        collect: None keeps the results and returns them; else each result is handed to
            ``collect(chunk index, result)`` as it arrives (in any order), none is kept, and
            the call returns an empty list.

    Returns:
        One result per chunk, in chunk order (empty with ``collect``).

    Raises:
        SettingsError: ``cpus_per_task`` < 1 or more than any node of the cluster has,
            ``max_retries`` < 0, ``sizes`` does not match, or a bad address or timeout.
        ClusterError: no cluster could be joined at ``address`` (see ``connect``).
        KeyboardInterrupt: interrupted while waiting (the tasks are cancelled).
    """
    if isinstance(cpus_per_task, bool) or not isinstance(cpus_per_task, (int, np.integer)) or cpus_per_task < 1:
        raise SettingsError(f"cpus_per_task must be >= 1, got {cpus_per_task}")
    if max_retries < 0:
        raise SettingsError(f"max_retries must be >= 0, got {max_retries}")
    if len(sizes) != len(chunks):
        raise SettingsError(f"sizes has {len(sizes)} entries for {len(chunks)} chunks")
    if not chunks:
        return []
    connect(address, timeout=timeout)
    cluster_cpus = _check_resources(cpus_per_task)
    remote = ray.remote(function).options(num_cpus=cpus_per_task, max_retries=max_retries)
    shared_ref = ray.put(shared)
    window = max(_MIN_IN_FLIGHT, _TASKS_PER_CPU * cluster_cpus // cpus_per_task)
    index: dict[Any, int] = {}
    results: dict[int, T] = {}
    pending: list[Any] = []
    submitted = 0
    done = 0
    with ProgressBar(sum(sizes), label, progress) as bar:
        bar.update(0)
        try:
            while pending or submitted < len(chunks):
                # A window of tasks in flight: chunks leave this process as CPUs free up, and a
                # Ctrl-C has few tasks to cancel.
                while submitted < len(chunks) and len(pending) < window:
                    ref = remote.remote(shared_ref, *chunks[submitted], cpus_per_task)
                    index[ref] = submitted
                    pending.append(ref)
                    submitted += 1
                # A short wait in a loop: Python runs its Ctrl-C handler between the waits.
                ready, pending = ray.wait(pending, num_returns=len(pending), timeout=_WAIT_INTERVAL)
                for ref, result in zip(ready, ray.get(ready)):
                    k = index.pop(ref)
                    if collect is None:
                        results[k] = result
                    else:
                        collect(k, result)
                    done += sizes[k]
                bar.update(done)
        except BaseException:
            # Ctrl-C, or a chunk that raised: nothing of this call is wanted any more.
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
    if collect is not None:
        return []
    return [results[k] for k in range(len(chunks))]


def solve_many(
    solver: Solver,
    targets: npt.ArrayLike,
    q0s: npt.ArrayLike,
    address: Optional[str] = None,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    progress: bool = True,
    *,
    cpus_per_task: int = 1,
    max_retries: int = 3,
    timeout: float = DEFAULT_CONNECT_TIMEOUT,
) -> list[Solution]:
    """Solves every target independently on a Ray cluster: ``solver.solve_many`` in chunks.

    The input is checked exactly as ``solver.solve_many`` checks it, before any task starts, so
    bad input raises the same error, with the same message, as the local call. Targets are
    passed through unchanged and chunked along their first axis, so every target form that
    ``solver.solve_many`` accepts works here.

    Args:
        solver: the solver; pickled once into Ray's object store.
        targets: one target per row, as for ``solver.solve_many``: positions (N, 3), m, world
            frame, or poses (N, 4, 4).
        q0s: one start for all, shape (dof,), or one per target, shape (N, dof).
        address: None uses the Ray already initialised in this process, else starts a local
            one; ``"auto"`` or an address joins a cluster (see ``connect``).
        chunk_size: targets per Ray task, >= 1.
        progress: a progress bar with an ETA on stderr when it is a terminal.
        cpus_per_task: CPUs Ray reserves for each task, >= 1; the task solves its chunk on that
            many threads.
        max_retries: retries of a task lost to a worker or node failure, >= 0 (Ray's own).
        timeout: the longest wait for the cluster at ``address`` to answer, s (see
            ``connect``).

    Returns:
        One ``Solution`` per target, in input order, bit-identical to ``solver.solve_many``
        (``solve_time`` aside: it is measured).

    Raises:
        InputError: as ``solver.solve_many`` (a wrong shape, a non-finite value, a start
            outside the limits).
        SettingsError: ``chunk_size``, ``cpus_per_task`` or ``max_retries`` out of range
            (``cpus_per_task`` above the CPUs of every node of the cluster included), a bad
            address or timeout.
        ClusterError: no cluster could be joined at ``address`` (see ``connect``).
        KeyboardInterrupt: Ctrl-C; the outstanding tasks are cancelled first.
    """
    if chunk_size < 1:
        raise SettingsError(f"chunk_size must be >= 1, got {chunk_size}")
    solver.check_batch(targets, q0s)
    targets = np.asarray(targets, dtype=np.float64)
    starts = np.asarray(q0s, dtype=np.float64)
    per_target = starts.ndim == 2
    count = len(targets)
    chunks = []
    sizes = []
    for begin in range(0, count, chunk_size):
        end = min(begin + chunk_size, count)
        chunks.append((targets[begin:end], starts[begin:end] if per_target else starts))
        sizes.append(end - begin)
    parts = map_chunks(
        _solve_chunk,
        solver,
        chunks,
        sizes=sizes,
        address=address,
        cpus_per_task=cpus_per_task,
        max_retries=max_retries,
        progress=progress,
        label="solve_many",
        timeout=timeout,
    )
    return [solution for part in parts for solution in part]
