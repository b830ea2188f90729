"""Pose targets from Python: ``rnnik.pose``, pose solves, tracks and batches, free tool axes,
restarts, tool and base frames, saving and pickling."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

import rnnik

Q0 = np.radians([10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0])


def rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    """The angle of a^T b (rad), from the quaternion with atan2 (exact at small angles)."""
    m = a.T @ b
    w = np.sqrt(max(0.0, 1.0 + np.trace(m))) / 2.0
    v = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / 4.0
    return float(2.0 * np.arctan2(np.linalg.norm(v), w)) if w > 1e-3 else float(np.arccos(np.clip((np.trace(m) - 1) / 2, -1, 1)))


def test_pose_builds_exact_transforms_from_each_rotation_form() -> None:
    half = np.sqrt(0.5)
    t_wxyz = rnnik.pose([0.1, 0.2, 0.3], quat_wxyz=(half, 0.0, 0.0, half))
    t_xyzw = rnnik.pose([0.1, 0.2, 0.3], quat_xyzw=(0.0, 0.0, half, half))
    rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    t_matrix = rnnik.pose([0.1, 0.2, 0.3], rotation=rz)
    for t in (t_wxyz, t_xyzw, t_matrix):
        assert t.shape == (4, 4)
        np.testing.assert_allclose(t[:3, :3], rz, atol=1e-15)
        np.testing.assert_array_equal(t[:3, 3], [0.1, 0.2, 0.3])
        np.testing.assert_array_equal(t[3], [0.0, 0.0, 0.0, 1.0])
    np.testing.assert_array_equal(rnnik.pose([1.0, 2.0, 3.0])[:3, :3], np.eye(3))
    # Slightly off unit norm or orthonormality: made exact.
    t = rnnik.pose([0, 0, 0], quat_wxyz=(1.0 + 5e-7, 0.0, 0.0, 0.0))
    np.testing.assert_array_equal(t[:3, :3], np.eye(3))
    t = rnnik.pose([0, 0, 0], rotation=rz + 1e-8)
    np.testing.assert_allclose(t[:3, :3].T @ t[:3, :3], np.eye(3), atol=1e-15)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(quat_wxyz=(1.0, 0.0, 0.0, 0.1)), r"`quat_wxyz`: quaternion norm"),
        (dict(quat_xyzw=(0.0, 0.0, 0.0, 0.0)), r"`quat_xyzw`: quaternion norm 0"),
        (dict(rotation=np.diag([1.0, 1.0, -1.0])), r"`rotation`: rotation block has determinant -1"),
        (dict(rotation=np.eye(3) * 1.01), r"`rotation`: rotation block is not orthonormal"),
        (dict(rotation=np.eye(2)), r"`rotation` must have shape \(3, 3\)"),
        (dict(quat_wxyz=(1.0, 0.0, 0.0, 0.0), rotation=np.eye(3)), r"at most one of"),
        (dict(quat_wxyz=(1.0, 0.0, np.nan, 0.0)), r"`quat_wxyz` has a non-finite value"),
    ],
)
def test_pose_refuses_what_is_not_a_rotation(kwargs: dict, message: str) -> None:
    with pytest.raises(rnnik.InputError, match=message):
        rnnik.pose([0.0, 0.0, 0.0], **kwargs)


def test_pose_solve_reaches_position_and_orientation() -> None:
    robot = rnnik.Robot.pa10()
    solver = rnnik.Solver(robot, restarts=8)
    q_goal = Q0 + np.array([0.3, -0.2, 0.4, -0.3, 0.5, 0.2, -0.6])
    target = robot.fk_pose(q_goal)
    sol = solver.solve(target, Q0)
    assert sol.converged, sol
    assert sol.position_error <= 1e-9 and sol.orientation_error <= 1e-9
    assert sol.pose.shape == (4, 4)
    reached = robot.fk_pose(sol.q)
    np.testing.assert_allclose(reached, sol.pose, atol=1e-15)
    assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) <= 1e-9
    assert rotation_angle(reached[:3, :3], target[:3, :3]) <= 1e-8
    # A position target leaves the orientation free: its orientation error is 0.
    assert solver.solve(target[:3, 3], Q0).orientation_error == 0.0


def test_pose_circle_scenario_tracks_to_nanometres() -> None:
    sc = rnnik.scenarios.paper_circle_pose()
    assert sc.waypoints.shape == (100, 4, 4) and sc.positions.shape == (100, 3)
    solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles, safety_margin=sc.safety_margin)
    traj = solver.track(sc.waypoints, sc.q0, dt=sc.dt)
    assert traj.all_converged
    assert traj.position_error.max() <= 1e-9 and traj.orientation_error.max() <= 1e-9
    assert traj.min_clearance.min() >= sc.safety_margin - 1e-9
    # Checked independently from FK.
    poses = sc.robot.fk_pose(traj.q)
    assert np.max(np.linalg.norm(poses[:, :3, 3] - sc.positions, axis=1)) <= 1e-9
    assert max(rotation_angle(p[:3, :3], w[:3, :3]) for p, w in zip(poses, sc.waypoints)) <= 1e-8


def test_free_tool_axis_lets_the_tool_spin() -> None:
    robot = rnnik.Robot.pa10()
    free = rnnik.Solver(robot, orientation_weights=(1.0, 1.0, 0.0))
    assert free.orientation_weights == (1.0, 1.0, 0.0)
    q_goal = Q0 + 0.2
    target = robot.fk_pose(q_goal)
    spun = target.copy()
    c, s = np.cos(1.3), np.sin(1.3)
    spun[:3, :3] = target[:3, :3] @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    a, b = free.solve(target, Q0), free.solve(spun, Q0)
    assert a.converged and b.converged
    # The tool's z axis is on target in both; the rotation about it is free.
    for sol in (a, b):
        z = robot.fk_pose(sol.q)[:3, 2]
        assert np.arccos(np.clip(z @ target[:3, 2], -1, 1)) <= 1e-7
    with pytest.raises(rnnik.SettingsError, match="orientation_weights"):
        rnnik.Solver(robot, orientation_weights=(0.0, 0.0, 1.0))
    with pytest.raises(rnnik.SettingsError, match="orientation_weights"):
        rnnik.Solver(robot, orientation_weights=(1.0, -1.0, 1.0))


def test_restarts_are_seeded_and_counted() -> None:
    robot = rnnik.Robot.pa10()
    rng = np.random.default_rng(4)
    qs = robot.lower + (robot.upper - robot.lower) * rng.uniform(0.05, 0.95, size=(200, 7))
    targets = robot.fk_pose(qs)
    plain = rnnik.Solver(robot)
    restarted = rnnik.Solver(robot, restarts=16, seed=3)
    assert restarted.restarts == 16 and restarted.seed == 3
    zero = np.zeros(7)
    without = plain.solve_many(targets, zero)
    with_restarts = restarted.solve_many(targets, zero)
    assert sum(s.converged for s in with_restarts) >= sum(s.converged for s in without)
    assert sum(s.converged for s in with_restarts) == 200
    assert all(s.attempts == 1 for s in without)
    assert any(s.attempts > 1 for s in with_restarts)
    # Bit-identical whatever the threads, and equal to one-by-one solves.
    again = restarted.solve_many(targets, zero, threads=1)
    assert [s.q.tobytes() for s in again] == [s.q.tobytes() for s in with_restarts]
    for k in range(0, 200, 37):
        assert restarted.solve(targets[k], zero).q.tobytes() == with_restarts[k].q.tobytes()
    with pytest.raises(rnnik.SettingsError, match="restarts"):
        rnnik.Solver(robot, restarts=-1)


def test_tool_and_base_frames() -> None:
    robot = rnnik.Robot.pa10()
    tool = rnnik.pose([0.0, 0.0, 0.12], quat_wxyz=(np.cos(0.2), np.sin(0.2), 0.0, 0.0))
    base = rnnik.pose([0.5, -0.3, 0.8], quat_wxyz=(np.cos(0.4), 0.0, 0.0, np.sin(0.4)))
    placed = robot.with_tool(tool).with_base(base)
    np.testing.assert_array_equal(placed.tool, tool)
    np.testing.assert_allclose(placed.base, base, atol=1e-16)
    q = Q0 + 0.1
    np.testing.assert_allclose(placed.fk_pose(q), base @ robot.fk_pose(q) @ tool, atol=1e-14)
    np.testing.assert_allclose(placed.fk(q), (base @ robot.fk_pose(q) @ tool)[:3, 3], atol=1e-14)
    segments = robot.link_segments(q)
    moved = placed.link_segments(q)
    np.testing.assert_allclose(moved, segments @ base[:3, :3].T + base[:3, 3], atol=1e-14)
    # Pickled with the robot.
    back = pickle.loads(pickle.dumps(placed))
    assert back == placed and back != robot
    np.testing.assert_array_equal(back.fk_pose(q), placed.fk_pose(q))
    # Solving in the world frame.
    solver = rnnik.Solver(placed)
    sol = solver.solve(placed.fk_pose(q), Q0)
    assert sol.converged and sol.position_error <= 1e-9
    with pytest.raises(rnnik.InputError, match="`transform`"):
        robot.with_tool(np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(rnnik.InputError, match=r"`transform` must have shape \(4, 4\)"):
        robot.with_base(np.eye(3))


def test_trajectories_save_load_and_pickle_exactly(tmp_path: Path) -> None:
    sc = rnnik.scenarios.paper_circle_pose()
    solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles, restarts=2)
    traj = solver.track(sc.waypoints, sc.q0, dt=sc.dt)
    path = tmp_path / "circle_pose.rnnik"
    traj.save(path)
    loaded = rnnik.Trajectory.load(path)
    for name in ("q", "position_error", "orientation_error", "min_clearance", "clearances", "multipliers", "solve_time"):
        assert np.asarray(getattr(loaded, name)).tobytes() == np.asarray(getattr(traj, name)).tobytes(), name
    assert loaded.dt == traj.dt and loaded.status == traj.status
    again = pickle.loads(pickle.dumps(traj))
    assert again.q.tobytes() == traj.q.tobytes()
    s = solver.solve(sc.waypoints[0], sc.q0)
    s2 = pickle.loads(pickle.dumps(s))
    assert s2.pose.tobytes() == s.pose.tobytes() and s2.attempts == s.attempts
    solver2 = pickle.loads(pickle.dumps(solver))
    assert solver2.restarts == 2 and solver2.solve(sc.waypoints[0], sc.q0).q.tobytes() == s.q.tobytes()
    (tmp_path / "junk").write_bytes(b"not a trajectory")
    with pytest.raises(rnnik.InputError, match="cannot read trajectory"):
        rnnik.Trajectory.load(tmp_path / "junk")
    with pytest.raises(rnnik.InputError, match="cannot access"):
        rnnik.Trajectory.load(tmp_path / "missing")


def test_pairs_name_every_constraint() -> None:
    robot = rnnik.Robot.pa10()
    solver = rnnik.Solver(robot, obstacles=[rnnik.Sphere((0.6, 0, 0.5), 0.1), rnnik.Sphere((0, 0.6, 0.5), 0.1)])
    assert solver.pairs == [(link, f"obstacle{o}") for link in robot.link_names for o in range(2)]
    assert len(solver.clearances(Q0)) == len(solver.pairs) == solver.constraint_count
