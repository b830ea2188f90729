"""Ctrl-C during a long native call: `track`, `solve_many` and an endless DOPRI5 `solve` stop
soon after SIGINT with KeyboardInterrupt, and the process is usable afterwards.

Each case runs in a subprocess that starts the call, reports when it is under way, and gets
SIGINT from the test; the test measures the delay from the signal to the KeyboardInterrupt (the
bound is loose, as the machine is shared; the measured delays are printed). The bars of
``progress=True`` come from the factory the package registers with the binding.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from collections.abc import Iterator
from typing import Any

import pytest

import rnnik
from conftest import interrupt_python

CHILD = textwrap.dedent(
    """
    import sys, time, threading
    import numpy as np
    import rnnik

    case = sys.argv[1]
    sc = rnnik.scenarios.paper_circle()
    if case == "track":
        solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles)
        args = (np.tile(sc.waypoints, (40000, 1)), sc.q0)  # 4M waypoints: seconds of work
        call = lambda: solver.track(*args, dt=sc.dt)
    elif case == "solve_many":
        solver = rnnik.Solver(sc.robot, restarts=4)
        targets = np.tile(sc.waypoints, (40000, 1))
        call = lambda: solver.solve_many(targets, sc.q0)
    elif case == "dopri5":
        solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles, integrator="dopri5", tol=1e-300,
                              max_steps=2**62, max_rhs_evals=2**62)
        call = lambda: solver.solve(sc.waypoints[70], sc.q0)
    print("ready", flush=True)
    try:
        call()
        print("finished", flush=True)
    except KeyboardInterrupt:
        print(f"interrupted {time.monotonic():.6f}", flush=True)
        # Still usable, and no worker thread left behind.
        assert rnnik.Solver(sc.robot).solve(sc.waypoints[0], sc.q0).converged
        print(f"threads {threading.active_count()}", flush=True)
    """
)


@pytest.mark.parametrize("case", ["track", "solve_many", "dopri5"])
def test_ctrl_c_stops_a_long_call(case: str) -> None:
    # Well inside the call: past the allocation of a 4M-waypoint result (0.6 GB).
    out, err, sent, _, returncode = interrupt_python(CHILD, "ready", 1.5, case)
    lines = out.split()
    assert "interrupted" in lines, (out, err)
    delay = float(lines[lines.index("interrupted") + 1]) - sent
    print(f"{case}: KeyboardInterrupt {delay * 1e3:.1f} ms after SIGINT")
    assert delay < 2.0, f"{case}: {delay:.3f} s from SIGINT to KeyboardInterrupt"
    assert "threads 1" in out, out
    assert returncode == 0, err


def test_calls_after_an_interrupt_run_normally() -> None:
    # A stale flag must not cancel the next call: SIGINT while idle, then a full solve.
    code = textwrap.dedent(
        """
        import os, signal
        import rnnik
        sc = rnnik.scenarios.paper_circle()
        solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles)
        try:
            os.kill(os.getpid(), signal.SIGINT)
            import time; time.sleep(1)
        except KeyboardInterrupt:
            pass
        traj = solver.track(sc.waypoints, sc.q0, dt=sc.dt)
        print(traj.converged_count)
        """
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "100"


HANDLER_CHILD = textwrap.dedent(
    """
    import signal, sys, time
    import numpy as np
    import rnnik

    class Stop(Exception):
        pass

    def stop(signum, frame):
        raise Stop()

    case, handler = sys.argv[1], sys.argv[2]
    # Installed after `import rnnik`, this replaces its SIGINT handler at the C level.
    signal.signal(signal.SIGINT, signal.default_int_handler if handler == "default" else stop)
    sc = rnnik.scenarios.paper_circle()
    if case == "dopri5":
        solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles, integrator="dopri5", tol=1e-300,
                              max_steps=2**62, max_rhs_evals=2**62)
        call = lambda: solver.solve(sc.waypoints[70], sc.q0)
    elif case == "track":
        solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles)
        waypoints = np.tile(sc.waypoints, (40000, 1))
        call = lambda: solver.track(waypoints, sc.q0, dt=sc.dt)
    else:
        solver = rnnik.Solver(sc.robot, restarts=4)
        targets = np.tile(sc.waypoints, (40000, 1))
        call = lambda: solver.solve_many(targets, sc.q0)
    print("ready", flush=True)
    try:
        call()
        print("finished", flush=True)
    except (KeyboardInterrupt, Stop) as e:
        print(f"interrupted {time.monotonic():.6f} {type(e).__name__}", flush=True)
        assert rnnik.Solver(sc.robot).solve(sc.waypoints[0], sc.q0).converged
    """
)


@pytest.mark.parametrize("case", ["dopri5", "track", "solve_many"])
@pytest.mark.parametrize("handler", ["default", "custom"])
def test_ctrl_c_stops_a_long_call_whoever_installed_the_handler(case: str, handler: str) -> None:
    # With a handler installed after import, these calls used to run to their end (minutes).
    out, err, sent, _, returncode = interrupt_python(HANDLER_CHILD, "ready", 1.0, case, handler)
    lines = out.split()
    assert "interrupted" in lines, (out, err)
    at = lines.index("interrupted")
    delay = float(lines[at + 1]) - sent
    print(f"{case}, {handler} handler: {lines[at + 2]} {delay * 1e3:.1f} ms after SIGINT")
    assert lines[at + 2] == ("KeyboardInterrupt" if handler == "default" else "Stop")
    assert delay < 2.0, f"{case}: {delay:.3f} s from SIGINT to the handler's exception"
    assert returncode == 0, err


class _RecordingBar:
    """A progress bar that records what the binding asks of it."""

    made: list[tuple[int, str, bool]] = []
    last: _RecordingBar

    def __init__(self, total: int, label: str, enabled: bool) -> None:
        _RecordingBar.made.append((total, label, enabled))
        self.updates: list[int] = []
        self.closed = False
        _RecordingBar.last = self

    def update(self, done: int) -> None:
        self.updates.append(done)

    def close(self) -> None:
        self.closed = True


@pytest.fixture
def recording_factory() -> Iterator[type[_RecordingBar]]:
    _RecordingBar.made = []
    rnnik._rnnik._set_progress_factory(_RecordingBar)
    try:
        yield _RecordingBar
    finally:
        rnnik._rnnik._set_progress_factory(rnnik.progress.ProgressBar)


def test_progress_bars_come_from_the_registered_factory(circle: Any, recording_factory: Any) -> None:
    solver = rnnik.Solver(circle.robot)
    solver.solve_many(circle.waypoints[:20], circle.q0, progress=True)
    assert recording_factory.made == [(20, "solve_many", True)]
    assert recording_factory.last.updates[-1] == 20 and recording_factory.last.closed
    solver.track(circle.waypoints[:12], circle.q0, progress=True)
    assert recording_factory.made[-1] == (12, "track", True)
    assert recording_factory.last.updates[-1] == 12 and recording_factory.last.closed
    # No bar without progress=True.
    solver.solve_many(circle.waypoints[:5], circle.q0)
    assert len(recording_factory.made) == 2


def test_no_factory_draws_no_bar(circle: Any, recording_factory: Any) -> None:
    rnnik._rnnik._set_progress_factory(None)
    solver = rnnik.Solver(circle.robot)
    assert len(solver.solve_many(circle.waypoints[:5], circle.q0, progress=True)) == 5
    assert len(solver.track(circle.waypoints[:5], circle.q0, progress=True).q) == 5
    assert recording_factory.made == []
    with pytest.raises(TypeError, match="callable or None, got int"):
        rnnik._rnnik._set_progress_factory(3)

