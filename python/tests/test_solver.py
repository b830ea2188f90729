"""Solver: single solves, tracking, batches, threads, settings and the results' fields."""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import rnnik
from conftest import CIRCLE_Q0, random_configurations


def test_solver_defaults_and_properties(pa10: rnnik.Robot) -> None:
    solver = rnnik.Solver(pa10)
    assert solver.integrator == "rosenbrock"
    assert solver.safety_margin == 0.01
    assert solver.link_radius == 0.0
    assert (solver.gain, solver.alpha, solver.tol, solver.position_tol) == (1.0, 1.0, 1e-12, 1e-9)
    assert (solver.max_steps, solver.max_rhs_evals) == (20000, 200000)
    assert solver.obstacles == [] and solver.constraint_count == 0
    assert solver.robot == pa10
    sphere = rnnik.Sphere(center=(0.6, 0.0, 0.5), radius=0.1)
    other = rnnik.Solver(pa10, obstacles=(s for s in [sphere, sphere]), integrator="dopri5", gain=2.0, alpha=0.5)
    assert other.obstacles == [sphere, sphere]
    assert other.constraint_count == 6
    assert (other.integrator, other.gain, other.alpha) == ("dopri5", 2.0, 0.5)
    assert "dopri5" in repr(other) and "Sphere(center=(0.6, 0.0, 0.5), radius=0.1)" in repr(other)
    assert set(rnnik.INTEGRATORS) == {"dopri5", "rosenbrock"}


def test_sphere(pa10: rnnik.Robot) -> None:
    s = rnnik.Sphere(center=[0.3, 0, 0.8], radius=0.1)
    assert s.center.dtype == np.float64 and s.center.shape == (3,)
    np.testing.assert_array_equal(s.center, [0.3, 0.0, 0.8])
    assert s.radius == 0.1
    assert repr(s) == "Sphere(center=(0.3, 0.0, 0.8), radius=0.1)"
    assert s == rnnik.Sphere((0.3, 0.0, 0.8), 0.1)
    assert s != rnnik.Sphere((0.3, 0.0, 0.8), 0.2)
    assert hash(s) == hash(rnnik.Sphere(np.array([0.3, 0.0, 0.8]), 0.1))
    assert len({s, rnnik.Sphere((0.3, 0.0, 0.8), 0.1)}) == 1
    assert rnnik.Sphere((0, 0, 0), 0.0).radius == 0.0


def test_solve_reaches_a_target(circle_solver: rnnik.Solver, pa10: rnnik.Robot) -> None:
    target = np.array([0.6, 0.2, 0.5])
    sol = circle_solver.solve(target, CIRCLE_Q0)
    assert sol.converged and sol.status == "converged" and sol.stop_reason == "converged"
    assert sol.q.shape == (7,) and sol.q.dtype == np.float64
    assert sol.position_error <= 1e-9
    np.testing.assert_allclose(sol.position, target, atol=1e-9)
    np.testing.assert_allclose(pa10.fk(sol.q), sol.position, atol=1e-15)
    assert sol.position_error == pytest.approx(np.linalg.norm(sol.position - target), abs=1e-15)
    assert sol.residual <= 1e-12
    assert sol.min_clearance >= 0.01 - 1e-9
    assert sol.multipliers.shape == (3,) and sol.clearances.shape == (3,)
    assert np.all(sol.multipliers >= 0)
    assert sol.min_clearance == sol.clearances.min()
    np.testing.assert_array_equal(sol.clearances, circle_solver.clearances(sol.q))
    assert sol.steps >= 1 and sol.rhs_evals >= sol.steps and sol.rejected_steps >= 0
    assert sol.jacobian_evals >= 1  # rosenbrock
    assert 0 < sol.solve_time < 1.0
    assert np.all(sol.q >= pa10.lower) and np.all(sol.q <= pa10.upper)
    assert "converged" in repr(sol)
    assert set(rnnik.STATUSES) == {"converged", "target_not_reached", "step_cap", "stalled", "infeasible"}


def test_solve_without_obstacles_has_infinite_clearance(pa10: rnnik.Robot) -> None:
    sol = rnnik.Solver(pa10).solve([0.5, 0.1, 0.6], CIRCLE_Q0)
    assert sol.converged
    assert math.isinf(sol.min_clearance)
    assert sol.multipliers.shape == (0,) and sol.active_constraints == 0


def test_unreachable_target_is_a_status_not_an_error(pa10: rnnik.Robot) -> None:
    solver = rnnik.Solver(pa10)
    sol = solver.solve([3.0, 0.0, 0.5], CIRCLE_Q0)  # 3 m away: out of reach
    assert not sol.converged
    # The arm stretches towards it: an equilibrium at the singular stretched arm, and it says so.
    assert sol.status == "target_not_reached" and sol.stop_reason == "singular"
    # The flange stretches towards the target: about 3 m - reach.
    assert 1.5 < sol.position_error < 3.0


def test_step_cap_is_reported(pa10: rnnik.Robot) -> None:
    sol = rnnik.Solver(pa10, max_steps=1).solve([0.5, 0.3, 0.4], CIRCLE_Q0)
    assert sol.status == "step_cap" and sol.stop_reason == "step_cap" and not sol.converged
    sol = rnnik.Solver(pa10, integrator="dopri5", max_rhs_evals=10).solve([0.5, 0.3, 0.4], CIRCLE_Q0)
    assert sol.status == "step_cap" and sol.stop_reason == "evaluation_cap"


@pytest.mark.parametrize("integrator", ["rosenbrock", "dopri5"])
def test_both_integrators_reach_the_same_point(pa10: rnnik.Robot, circle, integrator: str) -> None:
    solver = rnnik.Solver(pa10, obstacles=circle.obstacles, integrator=integrator)
    for target in circle.waypoints[::20]:
        sol = solver.solve(target, CIRCLE_Q0)
        assert sol.converged, (target, sol)
        assert sol.min_clearance >= 0.01 - 1e-9


def test_track_shapes_and_times(circle_solver: rnnik.Solver, circle) -> None:
    traj = circle_solver.track(circle.waypoints[:10], circle.q0, dt=0.1)
    n, m = 10, 3
    assert len(traj) == n
    assert traj.q.shape == (n, 7) and traj.q.dtype == np.float64
    assert traj.converged.shape == (n,) and traj.converged.dtype == np.bool_
    assert traj.status == ["converged"] * n and traj.stop_reason == ["converged"] * n
    for name in ("position_error", "min_clearance", "residual", "stationarity", "max_violation", "solve_time"):
        assert getattr(traj, name).shape == (n,), name
    for name in ("steps", "rejected_steps", "rhs_evals", "active_constraints"):
        assert getattr(traj, name).shape == (n,) and getattr(traj, name).dtype == np.int64, name
    assert traj.multipliers.shape == (n, m) and traj.clearances.shape == (n, m)
    assert traj.dt == 0.1
    np.testing.assert_allclose(traj.times, (np.arange(n) + 1) * 0.1, rtol=0, atol=1e-15)
    assert traj.converged_count == n and traj.all_converged
    np.testing.assert_array_equal(traj.min_clearance, traj.clearances.min(axis=1))
    assert "waypoints=10" in repr(traj)


def test_track_without_dt_has_no_times_and_no_speed_box(circle_solver: rnnik.Solver, circle) -> None:
    # A jump across the circle in one step needs more than the speed limits allow in 0.1 s.
    waypoints = circle.waypoints[[0, 50]]
    free = circle_solver.track(waypoints, circle.q0)
    assert free.dt is None and free.times is None
    assert free.all_converged
    speed = np.abs(np.diff(np.vstack([circle.q0, free.q]), axis=0)) / (circle.robot.velocity_limits * 0.1)
    assert speed.max() > 1.0
    boxed = circle_solver.track(waypoints, circle.q0, dt=0.1)
    speed = np.abs(np.diff(np.vstack([circle.q0, boxed.q]), axis=0)) / (circle.robot.velocity_limits * 0.1)
    assert speed.max() <= 1.0 + 1e-12
    assert not boxed.converged[1]  # the far waypoint cannot be reached within the speed box


def test_track_reaches_every_waypoint_within_limits(circle_solver: rnnik.Solver, circle) -> None:
    traj = circle_solver.track(circle.waypoints[:20], circle.q0)
    assert traj.all_converged
    robot = circle_solver.robot
    np.testing.assert_allclose(robot.fk(traj.q), circle.waypoints[:20], atol=1e-9)
    assert np.all(traj.q >= robot.lower) and np.all(traj.q <= robot.upper)
    # Warm starts: small steps between waypoints 0.0126 m apart.
    assert np.abs(np.diff(traj.q, axis=0)).max() < 0.1


def test_empty_inputs(circle_solver: rnnik.Solver, circle) -> None:
    traj = circle_solver.track(np.zeros((0, 3)), circle.q0, dt=0.1)
    assert len(traj) == 0 and traj.q.shape == (0, 7) and traj.times.shape == (0,)
    assert len(circle_solver.track([], circle.q0)) == 0
    assert circle_solver.solve_many(np.zeros((0, 3)), circle.q0) == []


def _same(a: rnnik.Solution, b: rnnik.Solution) -> None:
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.multipliers, b.multipliers)
    assert (a.status, a.steps, a.rhs_evals, a.position_error, a.residual) == (
        b.status,
        b.steps,
        b.rhs_evals,
        b.position_error,
        b.residual,
    )


def _targets(robot: rnnik.Robot, count: int, seed: int) -> np.ndarray:
    return robot.fk(random_configurations(robot, count, seed=seed, fraction=0.5))


def test_solve_many_equals_one_by_one(circle_solver: rnnik.Solver, pa10: rnnik.Robot) -> None:
    targets = _targets(pa10, 24, seed=20)
    seeds = random_configurations(pa10, 24, seed=21, fraction=0.5)
    for q0s in (CIRCLE_Q0, seeds):
        for threads in (None, 1, 2, 3):
            batch = circle_solver.solve_many(targets, q0s, threads=threads)
            assert len(batch) == 24
            for k, sol in enumerate(batch):
                q0 = q0s if q0s.ndim == 1 else q0s[k]
                _same(sol, circle_solver.solve(targets[k], q0))
    assert sum(s.converged for s in circle_solver.solve_many(targets, seeds)) >= 20


def test_solve_from_many_threads_equals_sequential(circle_solver: rnnik.Solver, pa10: rnnik.Robot) -> None:
    targets = _targets(pa10, 40, seed=22)
    sequential = [circle_solver.solve(t, CIRCLE_Q0) for t in targets]

    def work(offset: int) -> list[rnnik.Solution]:
        # Each thread walks the targets from its own offset, so they contend for the cache.
        order = [(offset + k) % len(targets) for k in range(len(targets))]
        results = [None] * len(targets)
        for k in order:
            results[k] = circle_solver.solve(targets[k], CIRCLE_Q0)
        return results

    with ThreadPoolExecutor(max_workers=4) as pool:
        outcomes = list(pool.map(work, range(0, 40, 10)))
    for results in outcomes:
        for a, b in zip(results, sequential):
            _same(a, b)

    def track(_: int) -> rnnik.Trajectory:
        return circle_solver.track(targets[:10], CIRCLE_Q0, dt=0.1)

    reference = track(0)
    with ThreadPoolExecutor(max_workers=3) as pool:
        for traj in pool.map(track, range(6)):
            np.testing.assert_array_equal(traj.q, reference.q)
            np.testing.assert_array_equal(traj.rhs_evals, reference.rhs_evals)


def test_solve_releases_the_gil(pa10: rnnik.Robot, circle) -> None:
    """Another Python thread runs while a solve is in Rust.

    With a huge switch interval the interpreter never takes the GIL from the main thread, so the
    counting thread (which gives the GIL up in each `sleep(0)`) can only count while the main
    thread has released it: during the solves.
    """
    import sys
    import threading
    import time

    solver = rnnik.Solver(pa10, obstacles=circle.obstacles, integrator="dopri5")
    targets = np.repeat(circle.waypoints[60:80], 3, axis=0)
    ticks = 0
    running, done = threading.Event(), threading.Event()

    def count() -> None:
        nonlocal ticks
        running.set()
        while not done.is_set():
            ticks += 1
            time.sleep(0)

    interval = sys.getswitchinterval()
    sys.setswitchinterval(100.0)
    counter = threading.Thread(target=count)
    try:
        counter.start()
        running.wait()
        for call in (
            lambda: solver.solve_many(targets, CIRCLE_Q0, threads=1),
            lambda: solver.track(targets, CIRCLE_Q0),
            lambda: [solver.solve(t, CIRCLE_Q0) for t in targets[:10]],
        ):
            before = ticks
            call()
            assert ticks - before > 20
    finally:
        done.set()
        counter.join()
        sys.setswitchinterval(interval)


def test_clearances_shapes(circle_solver: rnnik.Solver, pa10: rnnik.Robot) -> None:
    q = random_configurations(pa10, 5, seed=23)
    assert circle_solver.clearances(q).shape == (5, 3)
    assert circle_solver.clearances(q[0]).shape == (3,)
    np.testing.assert_array_equal(circle_solver.clearances(q)[2], circle_solver.clearances(q[2]))
    # At zero the arm lies on the z axis. The upper arm (z from 0.317 to 0.767 m) comes closest
    # to the sphere's centre (0.6, 0, 0.5) at (0, 0, 0.5): 0.6 m, so 0.5 m from its surface; the
    # forearm (z from 0.767 to 1.247 m) at its start.
    at_zero = circle_solver.clearances(np.zeros(7))
    assert at_zero[0] == pytest.approx(0.5, abs=1e-12)
    assert at_zero[1] == pytest.approx(np.hypot(0.6, 0.767 - 0.5) - 0.1, abs=1e-12)
    assert rnnik.Solver(pa10).clearances(q).shape == (5, 0)


def test_warm_solve_overhead_is_a_few_microseconds(circle_solver: rnnik.Solver, circle) -> None:
    """Python-side cost of a warm solve (conversion, checks, GIL release, result object) over the
    core's own time. Typically ~1-2 µs; the bound is loose for loaded machines."""
    import time

    target, q0 = np.array(circle.waypoints[0]), np.array(circle.q0)
    for _ in range(50):
        circle_solver.solve(target, q0)
    overheads = []
    for _ in range(300):
        start = time.perf_counter()
        sol = circle_solver.solve(target, q0)
        overheads.append(time.perf_counter() - start - sol.solve_time)
    assert float(np.median(overheads)) < 20e-6
