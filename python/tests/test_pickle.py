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
    sol = rnnik.Solver(pa10, max_steps=2).solve([1e6, 0.0, 0.0], CIRCLE_Q0)
    assert not sol.converged
    again = roundtrip(sol)
    assert (again.status, again.stop_reason) == (sol.status, sol.stop_reason)


# Run in a child interpreter: a decoder that read out of bounds would kill it, and the parent
# then sees the signal instead of an exception.
CRAFTED = r"""
import pickle, sys
import rnnik

good = rnnik.Solver(rnnik.Robot.pa10()).track([[0.5, 0.0, 0.5]], [0.1, 0.4, 0.0, 0.8, 0.0, 0.5, 0.0])
head = good.__reduce__()[1][0][:18]  # b"rnnik", the version, the kind's length and "trajectory"
assert head.endswith(b"trajectory"), head
big = bytes([0x80, 0x80, 0x80, 0x80, 0x10])  # 2^32 as a varint
# q: no values in a 2^32 x 2^32 matrix (the product wraps to 0); empty per-pair matrices; no
# waypoint; no dt.
crafted = head + b"\x00" + big + big + b"\x00\x00\x00" * 2 + b"\x00\x00"

class Crafted:
    def __reduce__(self):
        return (rnnik.Trajectory._from_bytes, (crafted,))

path = sys.argv[1]
with open(path, "wb") as f:
    f.write(crafted)
for name, load in (("load", lambda: rnnik.Trajectory.load(path)),
                   ("pickle", lambda: pickle.loads(pickle.dumps(Crafted())))):
    try:
        traj = load()
    except rnnik.InputError as e:
        print(name, type(e).__name__, e)
    else:
        print(name, "decoded", traj.q.shape)
"""


def test_a_crafted_trajectory_header_is_refused_without_a_crash(tmp_path) -> None:
    import subprocess
    import sys

    child = subprocess.run([sys.executable, "-c", CRAFTED, str(tmp_path / "crafted.traj")],
                           capture_output=True, text=True, timeout=120)
    assert child.returncode == 0, (child.returncode, child.stdout, child.stderr)
    lines = child.stdout.splitlines()
    assert len(lines) == 2, child.stdout
    for line, name in zip(lines, ("load", "pickle")):
        assert line.startswith(f"{name} InputError"), line
        assert "4294967296 x 4294967296 matrix" in line, line


def test_decoded_objects_are_checked_as_constructed_ones(pa10: rnnik.Robot) -> None:
    robot = pa10.with_link_radius(0.0437)
    data = robot.__reduce__()[1][0]
    bad = data.replace(np.float64(0.0437).tobytes(), np.float64(-1.0).tobytes())
    assert bad != data
    with pytest.raises(rnnik.InputError, match="link radius"):
        rnnik.Robot._from_bytes(bad)


def test_swept_witness_survives_a_round_trip() -> None:
    sc = rnnik.scenarios.workcell()
    solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles, orientation_weights=sc.orientation_weights,
                          self_collision=True, swept_check=True)
    traj = solver.track(sc.waypoints[:20], sc.q0, dt=sc.dt)
    # The bound is below the smallest sampled clearance, which lies on the motion.
    assert np.all(traj.swept_clearance <= traj.swept_witness_clearance)
    assert np.all((traj.swept_witness >= 0.0) & (traj.swept_witness <= 1.0))
    again = roundtrip(traj)
    for name in ("swept_clearance", "swept_witness_clearance", "swept_witness"):
        np.testing.assert_array_equal(getattr(again, name), getattr(traj, name))
    off = rnnik.Solver(sc.robot).track(sc.waypoints[:2], sc.q0)
    assert np.all(np.isnan(off.swept_witness)) and np.all(np.isnan(off.swept_witness_clearance))
