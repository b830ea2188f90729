"""A trajectory too large for the memory left raises `MemoryError` naming its size, instead of
aborting the interpreter; with `pair_clearances=False` the same scene fits. Run in a fresh
interpreter under an address-space limit (`RLIMIT_AS`), so an abort fails the test."""

from __future__ import annotations

import sys

import pytest

from conftest import run_python


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS and /proc/self/statm are Linux's")
def test_many_spheres_times_many_waypoints_is_a_memory_error_not_an_abort() -> None:
    result = run_python(
        """
        import os, resource
        import numpy as np
        import rnnik

        robot = rnnik.Robot.pa10()
        q0 = np.radians([10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0])
        # 10,000 small spheres on a ring 1.2 m from the base, within the arm's reach (out of reach
        # they would leave the problem) but away from the path: 30,000 link-obstacle pairs.
        angles = np.linspace(0.0, 2.0 * np.pi, 10_000, endpoint=False)
        spheres = [rnnik.Sphere((1.2 * np.cos(a), 1.2 * np.sin(a), 0.05), 0.01) for a in angles]
        solver = rnnik.Solver(robot, obstacles=spheres)
        lean = rnnik.Solver(robot, obstacles=spheres, pair_clearances=False)
        assert solver.constraint_count == 30_000 and not lean.pair_clearances
        waypoints = np.tile([0.5, 0.0, 0.5], (20_000, 1))

        # Allow 1 GiB more than the address space in use now; each N x m matrix needs 4.8 GB.
        in_use = int(open("/proc/self/statm").read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        resource.setrlimit(resource.RLIMIT_AS, (in_use + 2**30, hard))
        try:
            solver.track(waypoints, q0)
        except MemoryError as e:
            message = str(e)
        else:
            raise AssertionError("tracking 20,000 waypoints x 30,000 pairs fitted in 1 GiB")
        assert message == "cannot allocate 4800000000 bytes for trajectory multipliers (20000 x 30000)", message
        # Under the same limit, without per-pair results: a path whose reports fit.
        path = lean.track(waypoints[:3] + [[0.0, 0.01, 0.0]], q0)
        assert path.clearances.shape == (3, 0) and path.multipliers.shape == (3, 0)
        assert np.all(path.min_clearance > 0.1), path.min_clearance
        # The same path with per-pair results agrees on everything but the per-pair arrays.
        full = solver.track(waypoints[:3] + [[0.0, 0.01, 0.0]], q0)
        assert full.clearances.shape == (3, 30_000)
        assert full.q.tobytes() == path.q.tobytes()
        assert np.array_equal(full.clearances.min(axis=1), path.min_clearance)
        print("OK")
        """,
        timeout=300,
    )
    assert result.returncode == 0, f"exit {result.returncode}: {result.stderr}"
    assert result.stdout.strip().endswith("OK"), result.stdout
