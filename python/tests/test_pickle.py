"""Pickle round trips give objects that compute bit-identical results."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import rnnik
from conftest import CIRCLE_Q0, random_configurations


def roundtrip(obj):
    return pickle.loads(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


@pytest.mark.parametrize(
    "robot",
    [
        rnnik.Robot.pa10(),
        rnnik.Robot.pa10().with_link_radius(0.03),
        rnnik.Robot.from_urdf_string(rnnik.PA10_URDF, tip_link="flange"),
        rnnik.Robot.from_urdf_string(rnnik.PA10_URDF, tip_link="link5"),
    ],
    ids=["pa10", "capsules", "urdf", "urdf-link5"],
)
def test_robot_roundtrip(robot: rnnik.Robot) -> None:
    again = roundtrip(robot)
    assert again == robot
    assert (again.name, again.joint_names, again.link_names) == (robot.name, robot.joint_names, robot.link_names)
    np.testing.assert_array_equal(again.link_radii, robot.link_radii)
    for attr in ("lower", "upper", "velocity_limits"):
        np.testing.assert_array_equal(getattr(again, attr), getattr(robot, attr))
    q = random_configurations(robot, 10, seed=30)
    for method in ("fk", "fk_pose", "jacobian", "link_segments"):
        np.testing.assert_array_equal(getattr(again, method)(q), getattr(robot, method)(q))
    assert copy.deepcopy(robot) == robot


def test_sphere_roundtrip() -> None:
    s = rnnik.Sphere((0.1 + 0.2, -1e-17, 5.0), 0.1)
    again = roundtrip(s)
    assert again == s and repr(again) == repr(s)
    np.testing.assert_array_equal(again.center, s.center)


def test_solver_roundtrip_gives_identical_solves(circle) -> None:
    solver = rnnik.Solver(
        circle.robot,
        obstacles=circle.obstacles,
        safety_margin=0.02,
        link_radius=0.005,
        integrator="dopri5",
        gain=1.5,
        alpha=0.7,
        tol=1e-11,
        position_tol=1e-8,
        max_steps=5000,
        max_rhs_evals=90000,
    )
    again = roundtrip(solver)
    for name in ("safety_margin", "link_radius", "integrator", "gain", "alpha", "tol", "position_tol",
                 "max_steps", "max_rhs_evals", "obstacles", "robot", "constraint_count"):
        assert getattr(again, name) == getattr(solver, name), name
    a = solver.track(circle.waypoints[60:75], circle.q0, dt=0.1)
    b = again.track(circle.waypoints[60:75], circle.q0, dt=0.1)
    for name in ("q", "multipliers", "clearances", "rhs_evals", "steps", "position_error", "residual"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    default = rnnik.Solver(circle.robot)
    assert repr(roundtrip(default)) == repr(default)


def test_solution_and_trajectory_roundtrip(circle_solver: rnnik.Solver, circle) -> None:
    sol = circle_solver.solve(circle.waypoints[70], CIRCLE_Q0)
    again = roundtrip(sol)
    for name in ("q", "multipliers", "clearances", "position"):
        np.testing.assert_array_equal(getattr(again, name), getattr(sol, name))
    for name in ("converged", "status", "stop_reason", "position_error", "min_clearance", "residual",
                 "stationarity", "max_violation", "complementarity", "active_constraints", "steps",
                 "rejected_steps", "rhs_evals", "jacobian_evals", "solve_time"):
        assert getattr(again, name) == getattr(sol, name), name
    assert repr(again) == repr(sol)

    traj = circle_solver.track(circle.waypoints[:30], circle.q0, dt=circle.dt)
    copy_ = roundtrip(traj)
    assert len(copy_) == len(traj) and copy_.dt == traj.dt
    for name in ("q", "converged", "position_error", "min_clearance", "residual", "stationarity",
                 "max_violation", "active_constraints", "steps", "rejected_steps", "rhs_evals", "solve_time",
                 "multipliers", "clearances", "times"):
        np.testing.assert_array_equal(getattr(copy_, name), getattr(traj, name))
    assert copy_.status == traj.status and copy_.stop_reason == traj.stop_reason
    untimed = roundtrip(circle_solver.track(circle.waypoints[:3], circle.q0))
    assert untimed.dt is None and untimed.times is None


def test_stalled_solution_roundtrip(pa10: rnnik.Robot) -> None:
    sol = rnnik.Solver(pa10).solve([1e300, 0.0, 0.0], CIRCLE_Q0)
    again = roundtrip(sol)
    assert (again.status, again.stop_reason) == (sol.status, sol.stop_reason)
