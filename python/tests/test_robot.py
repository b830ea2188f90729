"""Robot: construction, kinematics (golden values, finite differences), URDF, link segments."""

from __future__ import annotations

import numpy as np
import pytest

import rnnik
from conftest import REPO_ROOT, random_configurations


def test_pa10_description(pa10: rnnik.Robot) -> None:
    assert pa10.name == "pa10"
    assert pa10.dof == 7
    assert pa10.joint_names == [f"joint{i}" for i in range(1, 8)]
    assert pa10.joint_kinds == ["revolute"] * 7
    assert pa10.link_names == ["upper_arm", "forearm", "hand"]
    ranges = np.radians([177, 91, 174, 137, 255, 165, 360])
    np.testing.assert_allclose(pa10.upper, ranges, rtol=0, atol=1e-15)
    np.testing.assert_allclose(pa10.lower, -ranges, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(pa10.velocity_limits, [1, 1, 2, 2, 2 * np.pi, 2 * np.pi, 2 * np.pi])
    np.testing.assert_array_equal(pa10.link_radii, [0.0, 0.0, 0.0])
    for array in (pa10.lower, pa10.upper, pa10.velocity_limits):
        assert array.dtype == np.float64 and array.shape == (7,)
    assert "pa10" in repr(pa10) and "upper_arm" in repr(pa10)


def test_fk_golden_values(pa10: rnnik.Robot) -> None:
    np.testing.assert_allclose(pa10.fk(np.zeros(7)), [0.0, 0.0, 1.317], atol=1e-12)
    q = np.radians([0, 30, 0, 60, 0, 45, 0])
    np.testing.assert_allclose(pa10.fk(q), [0.754497, 0.0, 0.657214], atol=5e-7)


def test_fk_accepts_lists_and_stacks(pa10: rnnik.Robot) -> None:
    q = random_configurations(pa10, 5, seed=1)
    stacked = pa10.fk(q)
    assert stacked.shape == (5, 3) and stacked.dtype == np.float64
    for k in range(5):
        np.testing.assert_array_equal(stacked[k], pa10.fk(q[k]))
    np.testing.assert_array_equal(pa10.fk(q[0].tolist()), pa10.fk(q[0]))
    np.testing.assert_array_equal(pa10.fk([0, 0, 0, 0, 0, 0, 0]), [0.0, 0.0, 1.317])
    # Non-contiguous and other dtypes are read in logical order.
    wide = np.zeros((7, 2))
    wide[:, 0] = q[0]
    np.testing.assert_array_equal(pa10.fk(wide[:, 0]), pa10.fk(q[0]))
    np.testing.assert_array_equal(pa10.fk(np.zeros(7, dtype=np.int32)), [0.0, 0.0, 1.317])
    assert pa10.fk(np.zeros((0, 7))).shape == (0, 3)


def test_fk_pose_matches_fk_and_is_a_rigid_transform(pa10: rnnik.Robot) -> None:
    q = random_configurations(pa10, 4, seed=2)
    poses = pa10.fk_pose(q)
    assert poses.shape == (4, 4, 4)
    for k, pose in enumerate(poses):
        np.testing.assert_array_equal(pose[:3, 3], pa10.fk(q[k]))
        np.testing.assert_array_equal(pose[3], [0, 0, 0, 1])
        np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
        assert np.linalg.det(pose[:3, :3]) == pytest.approx(1.0, abs=1e-12)
    # At zero the flange frame is the base frame lifted by 1.317 m (every alpha cancels).
    np.testing.assert_allclose(pa10.fk_pose(np.zeros(7))[:3, :3], np.eye(3), atol=1e-12)


def _rotation_log(r: np.ndarray) -> np.ndarray:
    """The rotation vector of a small rotation matrix (first order is enough for steps of 1e-6)."""
    return 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_jacobian_matches_central_differences(pa10: rnnik.Robot, seed: int) -> None:
    h = 1e-6
    for q in random_configurations(pa10, 5, seed=seed):
        jac = pa10.jacobian(q)
        assert jac.shape == (6, 7)
        numeric = np.zeros((6, 7))
        for i in range(7):
            step = np.zeros(7)
            step[i] = h
            plus, minus = pa10.fk_pose(q + step), pa10.fk_pose(q - step)
            numeric[:3, i] = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
            # Angular velocity: the rotation from the minus to the plus pose, in the base frame.
            numeric[3:, i] = _rotation_log(plus[:3, :3] @ minus[:3, :3].T) / (2 * h)
        np.testing.assert_allclose(jac, numeric, atol=1e-7)


def test_jacobian_stack_and_axes_at_zero(pa10: rnnik.Robot) -> None:
    q = random_configurations(pa10, 3, seed=6)
    stacked = pa10.jacobian(q)
    assert stacked.shape == (3, 6, 7)
    for k in range(3):
        np.testing.assert_array_equal(stacked[k], pa10.jacobian(q[k]))
    # Joint axes at zero: z, +y, z, +y, z, +y, z (docs/method.md §1).
    axes = pa10.jacobian(np.zeros(7))[3:]
    z, y = [0, 0, 1], [0, 1, 0]
    np.testing.assert_allclose(axes.T, [z, y, z, y, z, y, z], atol=1e-12)


def test_link_segments_at_zero(pa10: rnnik.Robot) -> None:
    segments = pa10.link_segments(np.zeros(7))
    assert segments.shape == (3, 2, 3)
    shoulder, elbow, wrist, flange = [0, 0, 0.317], [0, 0, 0.767], [0, 0, 1.247], [0, 0, 1.317]
    np.testing.assert_allclose(segments, [[shoulder, elbow], [elbow, wrist], [wrist, flange]], atol=1e-12)
    q = random_configurations(pa10, 2, seed=7)
    stacked = pa10.link_segments(q)
    assert stacked.shape == (2, 3, 2, 3)
    # The last segment ends at the flange and the segments meet end to start.
    np.testing.assert_allclose(stacked[:, -1, 1], pa10.fk(q), atol=1e-12)
    np.testing.assert_allclose(stacked[:, 1:, 0], stacked[:, :-1, 1], atol=1e-12)


def test_shipped_urdf_equals_builtin(pa10: rnnik.Robot) -> None:
    assert "<robot" in rnnik.PA10_URDF
    urdf = rnnik.Robot.from_urdf_string(rnnik.PA10_URDF, tip_link="flange")
    assert urdf.dof == pa10.dof
    np.testing.assert_allclose(urdf.lower, pa10.lower, atol=1e-12)
    np.testing.assert_allclose(urdf.upper, pa10.upper, atol=1e-12)
    np.testing.assert_allclose(urdf.velocity_limits, pa10.velocity_limits, atol=1e-12)
    assert len(urdf.link_names) == 3
    q = random_configurations(pa10, 20, seed=8)
    np.testing.assert_allclose(urdf.fk_pose(q), pa10.fk_pose(q), atol=1e-12)
    np.testing.assert_allclose(urdf.jacobian(q), pa10.jacobian(q), atol=1e-12)
    np.testing.assert_allclose(urdf.link_segments(q), pa10.link_segments(q), atol=1e-12)


def test_urdf_from_file_and_base_link(tmp_path, pa10: rnnik.Robot) -> None:
    path = tmp_path / "pa10.urdf"
    path.write_text(rnnik.PA10_URDF)
    robot = rnnik.Robot.from_urdf(path, tip_link="flange")
    same = rnnik.Robot.from_urdf(str(path), tip_link="flange", base_link="base_link")
    q = random_configurations(pa10, 3, seed=9)
    np.testing.assert_allclose(robot.fk(q), pa10.fk(q), atol=1e-12)
    np.testing.assert_array_equal(robot.fk(q), same.fk(q))
    # A shorter chain: base to link4 moves with the first four joints only.
    arm = rnnik.Robot.from_urdf(path, tip_link="link4")
    assert arm.dof == 4


@pytest.mark.parametrize(
    ("name", "tip", "dof"), [("ur5_like.urdf", "tool0", 6), ("snake12.urdf", "tip", 12), ("pa10_gripper.urdf", "flange", 7)]
)
def test_other_shipped_urdfs_load_and_differentiate(name: str, tip: str, dof: int) -> None:
    path = REPO_ROOT / "crates" / "rnnik-core" / "data" / name
    robot = rnnik.Robot.from_urdf(path, tip_link=tip)
    assert robot.dof == dof
    q = random_configurations(robot, 3, seed=10)
    h = 1e-6
    for qk in q:
        jac = robot.jacobian(qk)
        for i in range(robot.dof):
            step = np.zeros(robot.dof)
            step[i] = h
            numeric = (robot.fk(qk + step) - robot.fk(qk - step)) / (2 * h)
            np.testing.assert_allclose(jac[:3, i], numeric, atol=1e-7)


def test_with_link_radius_of_one_link(pa10: rnnik.Robot) -> None:
    forearm = pa10.with_link_radius(0.02, link="forearm")
    np.testing.assert_array_equal(forearm.link_radii, [0.0, 0.02, 0.0])
    with pytest.raises(rnnik.ModelError, match="tail"):
        pa10.with_link_radius(0.02, link="tail")
    # The radius moves that link's clearance by exactly the radius.
    sphere = [rnnik.Sphere(center=(0.6, 0.0, 0.5), radius=0.1)]
    q = np.radians([10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0])
    bare = rnnik.Solver(pa10, obstacles=sphere).clearances(q)
    thick = rnnik.Solver(forearm, obstacles=sphere).clearances(q)
    np.testing.assert_allclose(bare - thick, [0.0, 0.02, 0.0], atol=1e-15)


def test_with_link_radius_makes_a_copy(pa10: rnnik.Robot) -> None:
    fat = pa10.with_link_radius(0.05)
    np.testing.assert_array_equal(fat.link_radii, [0.05] * 3)
    np.testing.assert_array_equal(pa10.link_radii, [0.0] * 3)
    assert fat != pa10
    assert pa10 == rnnik.Robot.pa10()
    assert fat == pa10.with_link_radius(0.05)
    assert pa10 != "pa10"


def test_capsule_radius_reduces_clearance(pa10: rnnik.Robot, circle) -> None:
    thin = rnnik.Solver(pa10, obstacles=circle.obstacles)
    fat = rnnik.Solver(pa10, obstacles=circle.obstacles, link_radius=0.02)
    assert fat.link_radius == 0.02
    np.testing.assert_array_equal(fat.robot.link_radii, [0.02] * 3)
    q = random_configurations(pa10, 4, seed=11)
    np.testing.assert_allclose(fat.clearances(q), thin.clearances(q) - 0.02, atol=1e-15)
