"""Retiming joint paths (TOPP-RA) against the toppra package, and the export formats."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

import rnnik

toppra = pytest.importorskip("toppra")
import toppra.algorithm  # noqa: E402
import toppra.constraint  # noqa: E402

V7 = np.array([1.0, 1.0, 2.0, 2.0, 6.28, 6.28, 6.28])
A7 = np.array([2.0, 2.0, 4.0, 4.0, 10.0, 10.0, 10.0])


def _paths() -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(q, velocity limits, acceleration limits) per path."""
    rng = np.random.default_rng(7)
    line = np.linspace(np.zeros(7), np.array([0.5, -0.3, 0.8, 0.2, -0.6, 0.4, 1.0]), 12)
    t = np.linspace(0.0, 1.0, 30)[:, None]
    freq, phase, amp = rng.uniform(0.5, 2.0, 7), rng.uniform(0, np.pi, 7), rng.uniform(0.2, 0.8, 7)
    smooth = amp * np.sin(2 * np.pi * freq * t + phase)
    # Along x, then a right-angle turn onto y.
    corner = np.concatenate([np.linspace([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 8), np.linspace([1.0, 0.1, 0.0], [1.0, 1.0, 0.0], 8)])
    v3, a3 = np.array([1.0, 1.5, 2.0]), np.array([3.0, 2.0, 4.0])
    return {"line": (line, V7, A7), "smooth7": (smooth, V7, A7), "corner": (corner, v3, a3)}


def _grid(q: np.ndarray, points: int) -> tuple[np.ndarray, np.ndarray]:
    """rnnik's knots (cumulative joint-space chord length) and grid (every knot, the intervals
    cut into equal pieces, about `points` points in all)."""
    knots = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    pieces = max(points - 1, len(knots) - 1)
    grid = [0.0]
    for a, b in zip(knots[:-1], knots[1:]):
        cuts = max(int(np.round((b - a) / knots[-1] * pieces)), 1)
        grid.extend(a + (b - a) * np.arange(1, cuts) / cuts)
        grid.append(b)
    return knots, np.array(grid)


def _toppra_duration(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
    """toppra on the same spline (not-a-knot over the chord length), grid and limits."""
    knots, grid = _grid(q, max(1000, 4 * len(q)))
    path = toppra.SplineInterpolator(knots, q, bc_type="not-a-knot")
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.stack([-v, v], axis=1)),
        toppra.constraint.JointAccelerationConstraint(
            np.stack([-a, a], axis=1), discretization_scheme=toppra.constraint.DiscretizationType.Interpolation
        ),
    ]
    algorithm = toppra.algorithm.TOPPRA(constraints, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
    trajectory = algorithm.compute_trajectory(0, 0)
    assert trajectory is not None
    return float(trajectory.duration)


@pytest.mark.parametrize("name", ["line", "smooth7", "corner"])
def test_the_duration_matches_toppra_and_every_sample_keeps_the_limits(name: str) -> None:
    q, v, a = _paths()[name]
    timed = rnnik.retime(q, v, a)
    reference = _toppra_duration(q, v, a)
    print(f"{name}: rnnik {timed.duration:.6f} s, toppra {reference:.6f} s, ratio {timed.duration / reference:.6f}")
    assert timed.duration == pytest.approx(reference, rel=0.02)
    assert np.all(np.abs(timed.velocities) <= v * (1 + 1e-6))
    assert np.all(np.abs(timed.accelerations) <= a * (1 + 1e-6))
    # Time-optimal: some limit binds at some sample.
    assert max(np.max(np.abs(timed.velocities) / v), np.max(np.abs(timed.accelerations) / a)) > 0.98
    np.testing.assert_array_equal(timed.velocities[0], 0.0)
    np.testing.assert_array_equal(timed.velocities[-1], 0.0)
    assert timed.times[0] == 0.0 and np.all(np.diff(timed.times) > 0)
    np.testing.assert_array_equal(timed.positions, q)


def test_finite_differences_of_the_samples_agree_with_the_velocities() -> None:
    # A dense path (many waypoints, so the samples are close in time): central differences of
    # the positions over time match the reported velocities to the sampling's second order
    # (away from the two ends, where the motion starts and stops with a jump in acceleration).
    t = np.linspace(0.0, 1.0, 400)[:, None]
    q = 0.5 * np.sin(2 * np.pi * np.array([0.5, 0.8, 1.1]) * t + np.array([0.1, 0.7, 1.3]))
    timed = rnnik.retime(q, [1.0, 1.0, 1.0], [3.0, 3.0, 3.0])
    ts, p, vel = timed.times, timed.positions, timed.velocities
    fd = (p[2:] - p[:-2]) / (ts[2:] - ts[:-2])[:, None]
    assert np.max(np.abs(fd - vel[1:-1])[4:-4]) < 1e-2
    fd_a = (vel[2:] - vel[:-2]) / (ts[2:] - ts[:-2])[:, None]
    assert np.median(np.abs(fd_a - timed.accelerations[1:-1])) < 0.05 * 3.0


def test_halving_a_limit_slows_the_motion() -> None:
    q, v, a = _paths()["smooth7"]
    base = rnnik.retime(q, v, a).duration
    assert rnnik.retime(q, v, a / 2).duration > 1.05 * base
    assert rnnik.retime(q, v / 2, a).duration > 1.05 * base


def test_a_tracked_trajectory_retimes_with_the_robots_limits_and_names() -> None:
    sc = rnnik.scenarios.paper_circle()
    solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles, safety_margin=sc.safety_margin)
    track = solver.track(sc.waypoints, sc.q0, dt=sc.dt)
    timed = track.retime(acceleration_limits=np.full(7, 5.0), robot=sc.robot)
    assert timed.joint_names == sc.robot.joint_names
    assert len(timed) == len(track)
    assert np.all(np.abs(timed.velocities) <= sc.robot.velocity_limits * (1 + 1e-6))
    explicit = track.retime(velocity_limits=sc.robot.velocity_limits, acceleration_limits=np.full(7, 5.0))
    np.testing.assert_array_equal(explicit.times, timed.times)
    assert explicit.joint_names == [f"joint_{i}" for i in range(1, 8)]
    with pytest.raises(rnnik.InputError, match="velocity_limits"):
        track.retime(acceleration_limits=np.full(7, 5.0))
    with pytest.raises(rnnik.InputError, match="acceleration_limits"):
        track.retime(robot=sc.robot)
    # A robot with acceleration limits gives them.
    limited = sc.robot.with_limits(acceleration=np.full(7, 5.0))
    np.testing.assert_array_equal(track.retime(robot=limited).times, timed.times)


def test_bad_input_is_an_input_error_naming_it() -> None:
    q, v, a = _paths()["line"]
    with pytest.raises(rnnik.InputError, match=r"velocity_limits\[2\]"):
        rnnik.retime(q, np.where(np.arange(7) == 2, 0.0, v), a)
    with pytest.raises(rnnik.InputError, match="2 distinct"):
        rnnik.retime(np.zeros((5, 7)), v, a)
    bad = q.copy()
    bad[3, 1] = np.nan
    with pytest.raises(rnnik.InputError, match="row 3"):
        rnnik.retime(bad, v, a)
    with pytest.raises(rnnik.InputError):
        rnnik.retime(q, v[:6], a)
    with pytest.raises(ValueError):
        rnnik.retime(q, np.full(7, np.inf), np.full(7, np.inf))


def test_the_joint_trajectory_has_the_ros_field_names_and_is_json() -> None:
    q, v, a = _paths()["corner"]
    timed = rnnik.retime(q, v, a, joint_names=["x", "y", "z"])
    message = timed.to_joint_trajectory()
    assert json.loads(json.dumps(message)) == message == json.loads(timed.to_json())
    assert set(message) == {"header", "joint_names", "points"}
    assert message["joint_names"] == ["x", "y", "z"]
    assert len(message["points"]) == len(q)
    point = message["points"][-1]
    assert set(point) == {"positions", "velocities", "accelerations", "effort", "time_from_start", "time_from_start_sec"}
    assert set(point["time_from_start"]) == {"sec", "nanosec"}
    stamp = point["time_from_start"]
    assert stamp["sec"] + stamp["nanosec"] * 1e-9 == pytest.approx(timed.times[-1], abs=1e-9)
    assert point["time_from_start_sec"] == timed.times[-1]
    np.testing.assert_array_equal(point["positions"], q[-1])


def test_csv_round_trip(tmp_path: Path) -> None:
    q, v, a = _paths()["corner"]
    timed = rnnik.retime(q, v, a, joint_names=["x", "y", "z"])
    path = tmp_path / "motion.csv"
    timed.to_csv(path)
    with path.open() as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["time", "x", "y", "z", "v_x", "v_y", "v_z", "a_x", "a_y", "a_z"]
    assert len(rows) == len(q) + 1
    back = rnnik.TimedTrajectory.from_csv(path)
    np.testing.assert_array_equal(back.times, timed.times)
    np.testing.assert_array_equal(back.positions, timed.positions)
    np.testing.assert_array_equal(back.velocities, timed.velocities)
    np.testing.assert_array_equal(back.accelerations, timed.accelerations)
    assert back.joint_names == timed.joint_names


def test_a_track_with_acceleration_limits_keeps_every_second_difference() -> None:
    sc = rnnik.scenarios.paper_circle()
    free = rnnik.Solver(sc.robot, obstacles=sc.obstacles, safety_margin=sc.safety_margin)
    rows = lambda t: np.vstack([sc.q0, t.q])  # noqa: E731
    seen = np.max(np.abs(np.diff(rows(free.track(sc.waypoints, sc.q0, dt=sc.dt)), n=2, axis=0)), axis=0) / sc.dt**2
    limits = 0.5 * seen
    solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles, safety_margin=sc.safety_margin, acceleration_limits=limits)
    np.testing.assert_array_equal(solver.acceleration_limits, limits)
    held = np.max(np.abs(np.diff(rows(solver.track(sc.waypoints, sc.q0, dt=sc.dt)), n=2, axis=0)), axis=0) / sc.dt**2
    assert np.all(seen > limits * (1 + 1e-9))
    assert np.all(held <= limits * (1 + 1e-9))
    assert rnnik.Solver(sc.robot).acceleration_limits is None
    with pytest.raises(rnnik.SettingsError, match=r"acceleration_limits\[3\]"):
        rnnik.Solver(sc.robot, acceleration_limits=[1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0])
    with pytest.raises(rnnik.SettingsError, match="acceleration_limits"):
        rnnik.Solver(sc.robot, acceleration_limits=[1.0] * 6)


def test_limits_that_cannot_be_met_are_an_infeasible_status() -> None:
    robot = rnnik.Robot.pa10()
    dt, upper, speed = 0.1, robot.upper[0], robot.velocity_limits[0]
    q0 = np.array([upper - speed * dt, 0.4, 0.0, 1.2, 0.0, 0.6, 0.0])
    qs = [q0.copy() for _ in range(3)]
    for k, q in enumerate(qs, start=1):
        q[0] = min(q0[0] + 0.9 * speed * dt * k, upper)
    waypoints = robot.fk(np.array(qs))
    solver = rnnik.Solver(robot, acceleration_limits=np.ones(7))
    track = solver.track(waypoints, q0, dt=dt)
    assert track.status[0] == "converged"
    assert track.status[1] == "infeasible"
    assert track.stop_reason[1] == "limits_infeasible"
    assert "limits_infeasible" not in rnnik.Solver(robot).track(waypoints, q0, dt=dt).stop_reason
