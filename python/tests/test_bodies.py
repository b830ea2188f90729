"""Link bodies from the URDF (hulls, capsules), user bodies, locked joints, SRDF exclusions,
joint limits, and the shipped Panda, checked against the URDF composed by hand with numpy."""

import pickle
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import rnnik

DATA = Path(__file__).resolve().parents[2] / "crates" / "rnnik-core" / "data"
PANDA = DATA / "panda" / "panda.urdf"


def _transform(xyz, rpy):
    """URDF origin: translation, then Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cx, sx, cy, sy, cz, sz = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    t = np.eye(4)
    t[:3, :3] = rz @ ry @ rx
    t[:3, 3] = xyz
    return t


def _axis_rotation(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    t = np.eye(4)
    t[:3, :3] = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    return t


def _urdf_chain_pose(path, tip, q):
    """The tip link's pose from the URDF text alone: walk up from the tip, compose down."""
    root = ET.parse(path).getroot()
    by_child = {j.find("child").get("link"): j for j in root.iter("joint")}
    chain = []
    link = tip
    while link in by_child:
        chain.append(by_child[link])
        link = by_child[link].find("parent").get("link")
    chain.reverse()
    values = iter(q)
    t = np.eye(4)
    for joint in chain:
        origin = joint.find("origin")
        xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()]
        rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()]
        t = t @ _transform(xyz, rpy)
        if joint.get("type") == "revolute":
            axis = [float(v) for v in joint.find("axis").get("xyz").split()]
            t = t @ _axis_rotation(axis, next(values))
    return t


@pytest.mark.parametrize(
    "q",
    [
        np.zeros(7),
        np.array([0.3, -0.5, 0.2, -2.0, 0.4, 1.8, 0.7]),
        np.array([-2.5, 1.6, -2.8, -0.1, 2.9, 3.5, -2.9]),
    ],
)
def test_panda_grasp_target_matches_the_urdf_composed_with_numpy(q):
    robot = rnnik.Robot.panda()
    want = _urdf_chain_pose(PANDA, "panda_grasptarget", q)
    np.testing.assert_allclose(robot.fk_pose(q), want, atol=1e-12)


def test_panda_bodies_hulls_and_capsules():
    robot = rnnik.Robot.panda()
    assert robot.collision_geometry == "hulls"
    assert robot.dof == 7
    placed = robot.link_bodies(np.zeros(7))
    names = [name for name, _ in placed]
    assert names == ["panda_link0"] + [f"panda_link{i}" for i in range(1, 8)] + ["panda_hand"]
    hand = dict(placed)["panda_hand"]
    assert len(hand) == 3 and all(isinstance(s, rnnik.ConvexHull) for s in hand)
    assert hand[0].name == "panda_hand"
    capsules = rnnik.Robot.panda(collision="capsules")
    report = capsules.capsule_fit_report
    assert len(report) == 11
    ratios = {(r["link"], r["source_link"]): r["ratio"] for r in report}
    assert all(1.0 <= v < 2.6 for v in ratios.values()), ratios
    assert ratios[("panda_hand", "panda_leftfinger")] == pytest.approx(
        ratios[("panda_hand", "panda_rightfinger")], rel=1e-3
    )
    for _, shapes in capsules.link_bodies(np.zeros(7)):
        assert all(isinstance(s, rnnik.Capsule) for s in shapes)
    assert rnnik.Robot.panda(collision="segments").link_bodies(np.zeros(7)) == []
    with pytest.raises(rnnik.InputError, match="collision mode"):
        rnnik.Robot.panda(collision="spheres")


def test_hull_vertices_are_the_mesh_moved_into_the_world():
    # The hull of link 1 at q: every hull point is a mesh vertex placed by the hand-composed pose.
    robot = rnnik.Robot.panda()
    q = np.array([0.3, -0.5, 0.2, -2.0, 0.4, 1.8, 0.7])
    hull = dict(robot.link_bodies(q))["panda_link3"][0]
    mesh = rnnik.TriMesh.from_file(DATA / "panda" / "meshes" / "collision" / "link3.obj", solid=False)
    pose = _urdf_chain_pose(PANDA, "panda_link3", q[:3])
    world = mesh.vertices @ pose[:3, :3].T + pose[:3, 3]
    points = hull.points @ hull.pose[:3, :3].T + hull.pose[:3, 3]
    nearest = np.min(np.linalg.norm(points[:, None, :] - world[None, :, :], axis=2), axis=1)
    assert nearest.max() < 1e-9


def test_from_urdf_with_locked_joints_and_srdf(tmp_path):
    srdf = tmp_path / "panda.srdf"
    srdf.write_text(
        '<robot name="panda"><disable_collisions link1="panda_link0" link2="panda_link2" reason="Never"/>'
        '<disable_collisions link1="panda_rightfinger" link2="panda_link6" reason="Default"/></robot>'
    )
    robot = rnnik.Robot.from_urdf(
        PANDA,
        tip_link="panda_grasptarget",
        collision="hulls",
        locked={"panda_joint7": 0.4, "panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02},
        srdf=srdf,
    )
    assert robot.dof == 6
    assert robot.joint_names == [f"panda_joint{i}" for i in range(1, 7)]
    q6 = np.array([0.3, -0.5, 0.2, -2.0, 0.4, 1.8])
    want = _urdf_chain_pose(PANDA, "panda_grasptarget", np.append(q6, 0.4))
    np.testing.assert_allclose(robot.fk_pose(q6), want, atol=1e-12)
    extra = [p for p in robot.excluded_pairs if p[2] != "adjacent"]
    assert extra == [("panda_link0", "panda_link2", "srdf: Never"), ("panda_link6", "panda_hand", "srdf: Default")]
    adjacent = [p[:2] for p in robot.excluded_pairs if p[2] == "adjacent"]
    assert ("panda_link7", "panda_link8") in adjacent and len(adjacent) == 10
    with pytest.raises(rnnik.UrdfError, match="panda_joint4.*outside the joint's limits"):
        rnnik.Robot.from_urdf(PANDA, tip_link="panda_hand", locked={"panda_joint4": 1.0})
    with pytest.raises(rnnik.UrdfError, match="no such joint"):
        rnnik.Robot.from_urdf(PANDA, tip_link="panda_hand", locked={"elbow": 0.0})
    srdf.write_text('<robot><disable_collisions link1="panda_link0" link2="camera"/></robot>')
    with pytest.raises(rnnik.UrdfError, match="panda.srdf.*unknown link `camera`"):
        rnnik.Robot.from_urdf(PANDA, tip_link="panda_hand", srdf=srdf)


def test_meshes_are_found_through_package_dirs_and_missing_ones_name_the_candidates(tmp_path):
    moved = tmp_path / "panda.urdf"
    moved.write_text(PANDA.read_text())
    with pytest.raises(rnnik.UrdfError, match=r"panda_link0.*collision 0 mesh.*tried"):
        rnnik.Robot.from_urdf(moved, tip_link="panda_hand", collision="hulls")
    robot = rnnik.Robot.from_urdf(moved, tip_link="panda_hand", collision="hulls", package_dirs=[DATA / "panda"])
    assert robot.collision_geometry == "hulls"
    assert len(robot.link_bodies(np.zeros(7))) == 9


def test_user_bodies_are_read_in_the_link_frame():
    robot = rnnik.Robot.panda(collision="segments")
    user = robot.with_link_bodies(
        {
            "panda_link4": [rnnik.Capsule(a=(0, 0, 0), b=(0, 0, 0.1), radius=0.06)],
            "panda_link0": [rnnik.Box(half_extents=(0.1, 0.1, 0.05))],
        }
    )
    assert user.collision_geometry == "user"
    q = np.array([0.3, -0.5, 0.2, -2.0, 0.4, 1.8, 0.7])
    placed = dict(user.link_bodies(q))
    pose = _urdf_chain_pose(PANDA, "panda_link4", q[:4])
    capsule = placed["panda_link4"][0]
    np.testing.assert_allclose(capsule.b, pose[:3, :3] @ [0, 0, 0.1] + pose[:3, 3], atol=1e-12)
    np.testing.assert_allclose(placed["panda_link0"][0].pose, np.eye(4), atol=1e-15)
    with pytest.raises(rnnik.ModelError, match="unknown link `forearm`.*panda_link4"):
        robot.with_link_bodies({"forearm": []})
    with pytest.raises(rnnik.InputError, match="half_space"):
        robot.with_link_bodies({"panda_link1": [rnnik.HalfSpace(point=(0, 0, 0), normal=(0, 0, 1))]})
    assert pickle.loads(pickle.dumps(user)) == user


def test_with_limits_round_trip_and_errors():
    robot = rnnik.Robot.panda()
    assert np.all(np.isinf(robot.acceleration_limits))
    acc = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
    limited = robot.with_limits(velocity=np.full(7, 1.0), acceleration=acc)
    np.testing.assert_array_equal(limited.acceleration_limits, acc)
    np.testing.assert_array_equal(limited.velocity_limits, np.ones(7))
    np.testing.assert_array_equal(limited.lower, robot.lower)
    back = pickle.loads(pickle.dumps(limited))
    assert back == limited
    np.testing.assert_array_equal(back.acceleration_limits, acc)
    with pytest.raises(rnnik.ModelError, match="panda_joint2.*acceleration"):
        robot.with_limits(acceleration=[1, 0, 1, 1, 1, 1, 1])
    with pytest.raises(rnnik.ModelError, match="`upper` has 3 values"):
        robot.with_limits(upper=[1, 2, 3])
    with pytest.raises(rnnik.ModelError, match="lower"):
        robot.with_limits(lower=np.full(7, np.nan))


def test_from_urdf_string_reads_bodies_locks_and_srdf_like_from_urdf(tmp_path):
    # The Panda's URDF text with its meshes found through package_dirs: the same robot as from
    # the file.
    xml = PANDA.read_text()
    text = rnnik.Robot.from_urdf_string(xml, tip_link="panda_grasptarget", collision="hulls",
                                        package_dirs=[PANDA.parent], locked={"panda_finger_joint1": 0.04,
                                                                             "panda_finger_joint2": 0.04})
    file = rnnik.Robot.from_urdf(PANDA, tip_link="panda_grasptarget", collision="hulls",
                                 locked={"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04})
    q = np.array([0.3, -0.5, 0.2, -2.0, 0.4, 1.8, 0.7])
    assert text.collision_geometry == "hulls"
    placed_text, placed_file = text.link_bodies(q), file.link_bodies(q)
    assert [name for name, _ in placed_text] == [name for name, _ in placed_file]
    for (_, a), (_, b) in zip(placed_text, placed_file):
        for sa, sb in zip(a, b):
            np.testing.assert_allclose(sa.display_mesh()[0], sb.display_mesh()[0], atol=1e-12)
    # Without package_dirs the text's meshes are not found, and the error names them.
    with pytest.raises(rnnik.UrdfError, match="link0.obj"):
        rnnik.Robot.from_urdf_string(xml, tip_link="panda_grasptarget", collision="hulls", package_dirs=[tmp_path])
    # Plain segments as before.
    plain = rnnik.Robot.from_urdf_string(xml, tip_link="panda_grasptarget")
    assert plain.collision_geometry == "segments" and plain.dof == 7
