"""Every array-taking entry point reads its input by its strides: C order, Fortran order, negative
strides, broadcast (zero-stride) and sliced views of the same values give identical results.

A Fortran-ordered (N, 3) array once read column-major silently: FK 0.93 m off and a circle
reported converged while the flange was 0.86 m away. These tests fail on that reading.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest

import rnnik


def layouts(a: np.ndarray) -> Iterator[tuple[str, np.ndarray]]:
    """The same logical values as `a` in several memory layouts (each checked to really differ)."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    yield "c_order", a
    if a.ndim >= 2:
        f = np.asfortranarray(a)
        assert f.flags.f_contiguous and not f.flags.c_contiguous
        yield "f_order", f
        # `.T` of a C-ordered transpose: what `np.array([x, y, z]).T` gives.
        yield "transposed", np.ascontiguousarray(a.T).T
    # Negative strides along the first axis: reversed storage, read back in reverse.
    reversed_storage = np.ascontiguousarray(a[::-1])[::-1]
    assert reversed_storage.strides[0] < 0
    yield "negative_stride", reversed_storage
    # Every other element of a larger buffer.
    padded = np.zeros((2 * a.shape[0],) + a.shape[1:])
    padded[::2] = a
    yield "sliced", padded[::2]
    if a.shape[0] >= 1 and np.all(a == a[0]):
        yield "broadcast", np.broadcast_to(a[0], a.shape)


def random_configurations(robot: rnnik.Robot, count: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo, hi = robot.lower, robot.upper
    return np.asarray(lo + (hi - lo) * rng.uniform(0.05, 0.95, size=(count, robot.dof)))


def assert_same_for_layouts(a: np.ndarray, f: Callable[[np.ndarray], Any]) -> None:
    expected = f(np.ascontiguousarray(a))
    for name, view in layouts(a):
        np.testing.assert_array_equal(f(view), expected, err_msg=f"layout {name}")


@pytest.fixture(scope="module")
def robot() -> rnnik.Robot:
    return rnnik.Robot.pa10()


@pytest.fixture(scope="module")
def solver(robot: rnnik.Robot) -> rnnik.Solver:
    return rnnik.Solver(robot, obstacles=[rnnik.Sphere(center=(0.6, 0.0, 0.5), radius=0.1)])


@pytest.mark.parametrize("method", ["fk", "fk_pose", "jacobian", "link_segments"])
def test_robot_stacks_read_by_strides(robot: rnnik.Robot, method: str) -> None:
    qs = random_configurations(robot, 5)
    assert_same_for_layouts(qs, getattr(robot, method))
    # And the stacked result equals the one-by-one result, row by row.
    stacked = getattr(robot, method)(np.asfortranarray(qs))
    for k in range(len(qs)):
        np.testing.assert_array_equal(stacked[k], getattr(robot, method)(qs[k]))


def test_fortran_fk_matches_rows(robot: rnnik.Robot) -> None:
    # The finding: a (dof, N) array transposed is F-ordered; its rows are the configurations.
    qs = random_configurations(robot, 3)
    transposed = np.array([qs[:, j] for j in range(robot.dof)]).T
    assert transposed.flags.f_contiguous
    np.testing.assert_array_equal(robot.fk(transposed), np.array([robot.fk(q) for q in qs]))


def test_solver_clearances_read_by_strides(solver: rnnik.Solver) -> None:
    qs = random_configurations(solver.robot, 4)
    assert_same_for_layouts(qs, solver.clearances)


def test_track_reads_waypoints_by_strides(solver: rnnik.Solver) -> None:
    sc = rnnik.scenarios.paper_circle()
    wp = np.asarray(sc.waypoints)[:20]

    def track(waypoints: np.ndarray) -> np.ndarray:
        traj = solver.track(waypoints, sc.q0, dt=sc.dt)
        assert traj.converged.all()
        return np.asarray(traj.q)

    assert_same_for_layouts(wp, track)
    # The circle built column-wise with `.T` is tracked to the circle, not 0.86 m off it.
    ys, zs = wp[:, 1].copy(), wp[:, 2].copy()
    xs = np.full_like(ys, 0.6)
    traj = solver.track(np.array([xs, ys, zs]).T, sc.q0, dt=sc.dt)
    assert traj.converged.all()
    flange = solver.robot.fk(traj.q)
    assert np.max(np.linalg.norm(flange - wp, axis=1)) < 1e-9


def test_solve_many_reads_targets_and_starts_by_strides(solver: rnnik.Solver) -> None:
    robot = solver.robot
    qs = random_configurations(robot, 6, seed=7)
    targets = robot.fk(qs)
    q0s = random_configurations(robot, 6, seed=8)

    def by_targets(t: np.ndarray) -> np.ndarray:
        return np.array([s.q for s in solver.solve_many(t, q0s[0], threads=1)])

    def by_starts(q: np.ndarray) -> np.ndarray:
        return np.array([s.q for s in solver.solve_many(targets, q, threads=1)])

    assert_same_for_layouts(targets, by_targets)
    assert_same_for_layouts(q0s, by_starts)
    # A shared start broadcast to every row equals the shared start itself.
    shared = np.broadcast_to(q0s[0], q0s.shape)
    np.testing.assert_array_equal(by_starts(shared), by_targets(targets))


def test_vectors_read_by_strides(solver: rnnik.Solver) -> None:
    sc = rnnik.scenarios.paper_circle()
    target = np.asarray(sc.waypoints[0], dtype=np.float64)
    q0 = np.asarray(sc.q0, dtype=np.float64)
    expected = solver.solve(target, q0).q
    sliced = np.zeros(6)
    sliced[::2] = target
    column = np.asfortranarray(np.tile(target, (4, 1)))[:, 0:3][1]
    for name, t in [("sliced", sliced[::2]), ("f_order_row", column), ("broadcast", np.broadcast_to(target, (2, 3))[1])]:
        np.testing.assert_array_equal(solver.solve(t, q0).q, expected, err_msg=name)
    reversed_q0 = np.ascontiguousarray(q0[::-1])[::-1]
    np.testing.assert_array_equal(solver.solve(target, reversed_q0).q, expected)
    np.testing.assert_array_equal(solver.solve(target[::1], q0[::1]).q, expected)
    np.testing.assert_array_equal(solver.solve(np.ascontiguousarray(target[::-1])[::-1], q0).q, expected)


def test_pose_targets_read_by_strides(solver: rnnik.Solver) -> None:
    robot = solver.robot
    qs = random_configurations(robot, 6, seed=12)
    poses = robot.fk_pose(qs)  # (6, 4, 4)
    q0 = np.asarray(rnnik.scenarios.paper_circle().q0)

    def by_targets(t: np.ndarray) -> np.ndarray:
        return np.array([s.q for s in solver.solve_many(t, q0, threads=1)])

    def tracked(t: np.ndarray) -> np.ndarray:
        return np.asarray(solver.track(t, q0).q)

    assert_same_for_layouts(poses, by_targets)
    assert_same_for_layouts(poses, tracked)
    # One (4, 4) target: Fortran order, negative strides, a slice of a larger buffer.
    expected = solver.solve(poses[0], q0).q
    one = np.ascontiguousarray(poses[0])
    padded = np.zeros((8, 8))
    padded[::2, ::2] = one
    for name, t in [("f_order", np.asfortranarray(one)), ("transposed", np.ascontiguousarray(one.T).T),
                    ("negative_stride", np.ascontiguousarray(one[::-1])[::-1]), ("sliced", padded[::2, ::2])]:
        np.testing.assert_array_equal(solver.solve(t, q0).q, expected, err_msg=name)
    # The batch check reads them the same way (it raises nothing for any layout).
    for _, t in layouts(poses):
        solver.check_batch(t, q0)


def test_transforms_rotations_and_paths_read_by_strides(solver: rnnik.Solver) -> None:
    robot = solver.robot
    tool = rnnik.pose([0.01, -0.02, 0.1], quat_wxyz=(np.cos(0.3), 0.0, np.sin(0.3), 0.0))
    variants = [("f_order", np.asfortranarray(tool)), ("transposed", np.ascontiguousarray(tool.T).T),
                ("negative_stride", np.ascontiguousarray(tool[::-1])[::-1])]
    q = random_configurations(robot, 1, seed=2)[0]
    for name, t in variants:
        np.testing.assert_array_equal(robot.with_tool(t).fk_pose(q), robot.with_tool(tool).fk_pose(q), err_msg=name)
        np.testing.assert_array_equal(robot.with_base(t).fk_pose(q), robot.with_base(tool).fk_pose(q), err_msg=name)
    rotation = np.ascontiguousarray(tool[:3, :3])
    for name, r in [("f_order", np.asfortranarray(rotation)), ("transposed", np.ascontiguousarray(rotation.T).T),
                    ("negative_stride", np.ascontiguousarray(rotation[::-1])[::-1])]:
        np.testing.assert_array_equal(rnnik.pose([0, 0, 0], rotation=r), rnnik.pose([0, 0, 0], rotation=rotation),
                                      err_msg=name)
    quat = np.array([np.cos(0.3), 0.0, np.sin(0.3), 0.0])
    np.testing.assert_array_equal(rnnik.pose([0, 0, 0], quat_wxyz=np.ascontiguousarray(quat[::-1])[::-1]),
                                  rnnik.pose([0, 0, 0], quat_wxyz=quat))
    path = random_configurations(robot, 5, seed=3)

    def certified(qs: np.ndarray) -> np.ndarray:
        bounds, statuses = solver.certify_path(qs)
        return np.asarray(bounds)

    assert_same_for_layouts(path, certified)


def test_obstacle_geometry_read_by_strides() -> None:
    cube = np.array([[x, y, z] for x in (-0.1, 0.1) for y in (-0.1, 0.1) for z in (-0.1, 0.1)]) + [0.5, 0.0, 0.5]
    faces = np.array([[0, 2, 3], [0, 3, 1], [4, 5, 7], [4, 7, 6], [0, 1, 5], [0, 5, 4],
                      [2, 6, 7], [2, 7, 3], [0, 4, 6], [0, 6, 2], [1, 3, 7], [1, 7, 5]])[:, [0, 2, 1]]
    pose = rnnik.pose([0.0, 0.1, 0.0], quat_wxyz=(np.cos(0.2), 0.0, 0.0, np.sin(0.2)))
    hull = rnnik.ConvexHull(points=cube, pose=pose)
    mesh = rnnik.TriMesh(vertices=cube, faces=faces, pose=pose)
    for name, v in layouts(cube):
        assert rnnik.ConvexHull(points=v, pose=np.asfortranarray(pose)) == hull, name
    faces = np.ascontiguousarray(faces)
    for name, f in [("f_order", np.asfortranarray(faces)), ("transposed", np.ascontiguousarray(faces.T).T),
                    ("negative_stride", np.ascontiguousarray(faces[::-1])[::-1])]:
        assert rnnik.TriMesh(vertices=np.asfortranarray(cube), faces=f, pose=pose) == mesh, name
    box = rnnik.Box(half_extents=np.ascontiguousarray([0.3, 0.2, 0.1][::-1])[::-1], pose=pose)
    assert box == rnnik.Box(half_extents=[0.3, 0.2, 0.1], pose=np.ascontiguousarray(pose[::-1])[::-1])


def test_scenario_metrics_read_q0_by_its_strides() -> None:
    from rnnik import scenarios
    from rnnik._rnnik import _scenario_metrics

    scenario = scenarios.by_name("circle")
    solver = rnnik.Solver(scenario.robot, obstacles=scenario.obstacles, safety_margin=scenario.safety_margin)
    free = rnnik.Solver(scenario.robot, safety_margin=scenario.safety_margin)
    trajectory = solver.track(scenario.waypoints, scenario.q0, dt=scenario.dt)
    unconstrained = free.track(scenario.waypoints, scenario.q0, dt=scenario.dt)
    q0 = np.asarray(scenario.q0, dtype=np.float64)
    expected = _scenario_metrics(scenario.name, solver, q0, scenario.dt, trajectory, unconstrained)
    for name, view in layouts(q0):
        measured = _scenario_metrics(scenario.name, solver, view, scenario.dt, trajectory, unconstrained)
        assert {k: v for k, v in measured.items() if k != "median_solve_us"} == {
            k: v for k, v in expected.items() if k != "median_solve_us"
        }, name


# Entry points of the third stage: plans, retiming, limits, placed link bodies.


def _arc(n: int) -> np.ndarray:
    phi = np.radians(np.linspace(10.0, 100.0, n))
    return np.stack([0.5 * np.cos(phi), 0.5 * np.sin(phi), np.full(n, 0.6)], axis=1)


def test_plan_reads_targets_q0_and_steps_by_their_strides(robot: rnnik.Robot) -> None:
    solver = rnnik.Solver(robot, restarts=16)
    targets = _arc(12)
    q0 = solver.solve(targets[0], [0.17, 0.5, 0.0, 1.0, 0.0, 0.5, 0.0]).q
    steps = np.full(7, 0.1)
    assert_same_for_layouts(targets, lambda t: solver.plan(t, max_joint_step=0.1).trajectory.q)
    poses = np.stack([rnnik.pose(p, rotation=np.diag([1.0, -1.0, -1.0])) for p in targets])
    assert_same_for_layouts(poses, lambda t: solver.plan(t, max_joint_step=0.1).trajectory.q)
    assert_same_for_layouts(np.stack([q0, q0]), lambda q: solver.plan(targets, q0=q[0], max_joint_step=0.1).trajectory.q)
    assert_same_for_layouts(np.stack([steps, steps]), lambda s: solver.plan(targets, max_joint_step=s[1]).trajectory.q)


def test_retime_reads_the_path_and_limits_by_their_strides(robot: rnnik.Robot) -> None:
    q = random_configurations(robot, 6)
    v, a = np.full(7, 1.5), np.full(7, 4.0)
    assert_same_for_layouts(q, lambda p: rnnik.retime(p, v, a).times)
    assert_same_for_layouts(np.stack([v, v]), lambda s: rnnik.retime(q, s[0], a).times)
    assert_same_for_layouts(np.stack([a, a]), lambda s: rnnik.retime(q, v, s[1]).velocities)


def test_limits_and_placed_bodies_read_by_their_strides(robot: rnnik.Robot) -> None:
    lower = robot.lower + 0.01
    assert_same_for_layouts(np.stack([lower, lower]), lambda x: robot.with_limits(lower=x[0]).lower)
    panda = rnnik.Robot.panda(collision="capsules")
    qs = random_configurations(panda, 3)
    assert_same_for_layouts(
        qs, lambda q: np.concatenate([s.display_mesh(6)[0].ravel() for _, shapes in panda.link_bodies(q[1]) for s in shapes])
    )
