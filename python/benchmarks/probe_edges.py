"""Measures rnnik at its edges, to rerun after each change there (issue 11, findings 5 to 7).

1. Ctrl-C: the delay from SIGINT to the end of a long `track` and of a long `solve_many`, each
   in a child interpreter (the parent sends SIGINT half a second into the native call).
2. Targets on the PA-10's workspace boundary: the arm stretched straight (joints 4 and 6 at 0,
   the other five uniform in their limits), whose flange lies exactly `reach` = 1.0 m from the
   shoulder point (on joint 1's axis at joint 2's height, which no joint moves); then the same
   targets moved 1 µm, 10 µm and 100 µm towards the shoulder. Each solved from the paper's start
   with the default integrator (rosenbrock) and with dopri5.
3. `alpha` in {1e-8, 1e-6, 1e-3, 1, 1e3}: statuses on reachable targets (FK of configurations
   uniform in the limits) from the paper's start.

Run: `python python/benchmarks/probe_edges.py [--quick]` (the full run takes about a minute).
Prints one table per probe; every figure is measured in the run that prints it.
"""

from __future__ import annotations

import argparse
import collections
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np

import rnnik

CIRCLE_Q0 = np.radians([10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0])
SEED = 11


def ctrl_c_delay(call: str, size: int) -> tuple[float, float, str]:
    """Seconds from SIGINT to the child's exit, the child's time from the call's start to its end
    or to the KeyboardInterrupt, and how it ended: `INTERRUPTED` (KeyboardInterrupt raised by the
    call, or just after it returned: the delay tells which) or `RETURNED` (the call finished
    before the signal arrived)."""
    code = textwrap.dedent(
        f"""
        import sys, time
        import numpy as np
        import rnnik
        q0 = np.radians([10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0])
        solver = rnnik.Solver(rnnik.Robot.pa10())
        angles = np.linspace(0.0, 2.0 * np.pi, {size})
        points = np.stack([0.5 + 0.1 * np.cos(angles), 0.1 * np.sin(angles), np.full({size}, 0.5)], axis=1)
        print("START", flush=True)
        started = time.perf_counter()
        try:
            {call}
            print("RETURNED", time.perf_counter() - started, flush=True)
        except KeyboardInterrupt:
            print("INTERRUPTED", time.perf_counter() - started, flush=True)
        """
    )
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert child.stdout is not None
    line = child.stdout.readline()
    assert line.strip() == "START", line
    time.sleep(0.5)
    sent = time.perf_counter()
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=600)
    delay = time.perf_counter() - sent
    words = out.split()
    if len(words) < 2:
        return delay, float("nan"), "KILLED"
    return delay, float(words[1]), words[0]


def probe_ctrl_c(quick: bool) -> None:
    print("== Ctrl-C: SIGINT sent 0.5 s into the native call")
    print(f"{'call':<40} {'delay after SIGINT (s)':>24} {'time in the call (s)':>22}  ended")
    n_track = 400_000 if quick else 2_000_000
    n_batch = 120_000 if quick else 600_000
    for label, call, size in [
        (f"track, {n_track} waypoints", "solver.track(points, q0)", n_track),
        (f"solve_many, {n_batch} targets", "solver.solve_many(points, q0)", n_batch),
    ]:
        delay, inside, ended = ctrl_c_delay(call, size)
        print(f"{label:<40} {delay:>24.2f} {inside:>22.2f}  {ended}")


def stretched_targets(robot: rnnik.Robot, count: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, float]:
    """Flange positions of the stretched arm, the shoulder point, and the reach (m)."""
    q = robot.lower + rng.random((count, 7)) * (robot.upper - robot.lower)
    q[:, 3] = 0.0
    q[:, 5] = 0.0
    shoulder = np.array([0.0, 0.0, 0.317])
    targets = robot.fk(q)
    reach = np.linalg.norm(targets - shoulder, axis=1)
    # The stretched arm's reach is the same for every such configuration, and no configuration reaches further.
    assert np.ptp(reach) < 1e-12, np.ptp(reach)
    others = robot.fk(robot.lower + rng.random((20_000, 7)) * (robot.upper - robot.lower))
    assert np.linalg.norm(others - shoulder, axis=1).max() <= reach[0] + 1e-12
    return targets, shoulder, float(reach[0])


def probe_boundary(quick: bool) -> None:
    count = 60 if quick else 300
    robot = rnnik.Robot.pa10()
    targets, shoulder, reach = stretched_targets(robot, count, np.random.default_rng(SEED))
    print(f"\n== Workspace boundary of the PA-10: {count} stretched-arm targets, reach {reach:.15f} m")
    print(f"{'integrator':<11} {'inside by':>10} {'converged':>10} {'statuses':<45} {'median error (m)':>17} {'median steps':>13}")
    direction = (shoulder - targets) / np.linalg.norm(shoulder - targets, axis=1)[:, None]
    for integrator in ("rosenbrock", "dopri5"):
        solver = rnnik.Solver(robot, integrator=integrator)
        for inset in (0.0, 1e-6, 1e-5, 1e-4):
            batch = solver.solve_many(targets + inset * direction, CIRCLE_Q0)
            statuses = collections.Counter(s.status for s in batch)
            converged = statuses.get("converged", 0)
            errors = np.array([s.position_error for s in batch])
            steps = np.array([s.steps for s in batch])
            label = "on it" if inset == 0 else f"{inset * 1e6:g} um"
            text = ", ".join(f"{k} {v}" for k, v in sorted(statuses.items()))
            print(f"{integrator:<11} {label:>10} {converged:>6}/{count:<3} {text:<45} {np.median(errors):>17.2e} {np.median(steps):>13.0f}")


def probe_alpha(quick: bool) -> None:
    count = 50 if quick else 200
    robot = rnnik.Robot.pa10()
    rng = np.random.default_rng(SEED + 1)
    targets = robot.fk(robot.lower + rng.random((count, 7)) * (robot.upper - robot.lower))
    print(f"\n== alpha: {count} reachable targets (FK of uniform configurations), rosenbrock, from the paper's start")
    print(f"{'alpha':>8} {'statuses':<60} {'median error (m)':>17}")
    for alpha in (1e-8, 1e-6, 1e-3, 1.0, 1e3):
        batch = rnnik.Solver(robot, alpha=alpha).solve_many(targets, CIRCLE_Q0)
        statuses = collections.Counter(s.status for s in batch)
        text = ", ".join(f"{k} {v}" for k, v in sorted(statuses.items()))
        errors = np.array([s.position_error for s in batch])
        print(f"{alpha:>8g} {text:<60} {np.median(errors):>17.2e}")
    # The explicit integrator on the same interior targets, for comparison with the boundary.
    batch = rnnik.Solver(robot, integrator="dopri5").solve_many(targets, CIRCLE_Q0)
    statuses = collections.Counter(s.status for s in batch)
    text = ", ".join(f"{k} {v}" for k, v in sorted(statuses.items()))
    print(f"{'dopri5, alpha 1':>8} {text:<52} {np.median([s.position_error for s in batch]):>17.2e}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="smaller workloads (a few seconds)")
    parser.add_argument("--skip-ctrl-c", action="store_true", help="leave out the Ctrl-C probe")
    args = parser.parse_args()
    print(f"rnnik {rnnik.__version__}, numpy {np.__version__}, seed {SEED}")
    if not args.skip_ctrl_c:
        probe_ctrl_c(args.quick)
    probe_boundary(args.quick)
    probe_alpha(args.quick)


if __name__ == "__main__":
    main()
