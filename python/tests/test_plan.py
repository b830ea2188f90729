"""Solver.plan: the whole path, checked independently of rnnik's diagnostics."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rnnik


def _arc(n: int = 120) -> np.ndarray:
    """A horizontal arc around the PA-10's base from 10 to 340 degrees: the base joint turns
    +-177 degrees, so the arm facing the start runs out of range half-way."""
    phi = np.radians(np.linspace(10.0, 340.0, n))
    return np.stack([0.5 * np.cos(phi), 0.5 * np.sin(phi), np.full(n, 0.6)], axis=1)


def test_the_planner_plans_the_arc_greedy_tracking_cannot_follow() -> None:
    robot = rnnik.Robot.pa10()
    targets = _arc()
    solver = rnnik.Solver(robot, restarts=16)
    start = solver.solve(targets[0], [0.17, 0.5, 0.0, 1.0, 0.0, 0.5, 0.0])
    assert start.converged
    stepped = rnnik.Solver(robot.with_limits(velocity=np.full(7, 0.1)))
    greedy = stepped.track(targets, start.q, dt=1.0)
    assert not all(greedy.converged)

    plan = solver.plan(targets, max_joint_step=0.1)
    assert plan.valid, plan.report["reason"]
    q = plan.trajectory.q
    assert q.shape == (len(targets), 7)
    # Independent checks: forward kinematics, joint limits, steps.
    for k in range(len(targets)):
        assert np.linalg.norm(robot.fk(q[k]) - targets[k]) <= 1e-7
    assert np.all(q >= robot.lower) and np.all(q <= robot.upper)
    assert np.max(np.abs(np.diff(q, axis=0))) <= 0.1 * (1 + 1e-12)
    report = plan.report
    assert report["chosen"] is not None and report["branches"][report["chosen"]]["died_at"] is None
    assert report["cost"] == pytest.approx(float(np.sum(np.linalg.norm(np.diff(q, axis=0), axis=1))), rel=1e-9)
    assert "valid=True" in repr(plan)
    # The same seed, the same plan.
    np.testing.assert_array_equal(solver.plan(targets, max_joint_step=0.1).trajectory.q, q)


def test_a_start_no_path_leaves_from_is_reported_not_hidden() -> None:
    solver = rnnik.Solver(rnnik.Robot.pa10(), restarts=16)
    targets = _arc()
    facing = solver.solve(targets[0], [0.17, 0.5, 0.0, 1.0, 0.0, 0.5, 0.0])
    plan = solver.plan(targets, q0=facing.q, max_joint_step=0.1, max_recoveries=2)
    assert not plan.valid
    assert "every branch died by waypoint" in plan.report["reason"]
    assert plan.report["recoveries"] == 2


def test_bad_plans_raise_errors_naming_the_input() -> None:
    solver = rnnik.Solver(rnnik.Robot.pa10())
    targets = _arc(10)
    with pytest.raises(rnnik.InputError, match="at least 2 waypoints"):
        solver.plan(targets[:1], max_joint_step=0.1)
    for bad in (0.0, -0.1, math.nan, math.inf):
        with pytest.raises(rnnik.InputError, match="max_joint_step"):
            solver.plan(targets, max_joint_step=bad)
    with pytest.raises(rnnik.InputError, match="max_joint_step"):
        solver.plan(targets, max_joint_step=np.full(6, 0.1))
    with pytest.raises(rnnik.InputError, match="dt"):
        solver.plan(targets)
    nan = targets.copy()
    nan[2, 1] = math.nan
    with pytest.raises(rnnik.InputError, match="targets"):
        solver.plan(nan, max_joint_step=0.1)
    with pytest.raises(rnnik.SettingsError, match="branches"):
        solver.plan(targets, max_joint_step=0.1, branches=0)
