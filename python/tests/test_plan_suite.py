"""A suite of Cartesian path problems on two 7-joint arms (the Franka Panda and the KUKA iiwa
shipped with the tests), planned whole and judged by an independent checker written from the
URDF text: forward kinematics composed with numpy (0.1 mm, 0.1 degree), every joint step under
7 degrees, and no vertex of any link body's mesh inside a box obstacle. (Greedy tracking follows
these from a cold start too; the problem greedy tracking fails is the PA-10's arc, in
`test_plan.py` and the demo.)"""

from __future__ import annotations

import math
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import rnnik

DATA = Path(__file__).resolve().parents[2] / "crates" / "rnnik-core" / "data"
STEP = math.radians(7.0)
DOWN = np.diag([1.0, -1.0, -1.0])


def _transform(xyz: list[float], rpy: list[float]) -> np.ndarray:
    r, p, y = rpy
    cx, sx, cy, sy, cz, sz = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    t = np.eye(4)
    t[:3, :3] = (np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
                 @ np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]]))
    t[:3, 3] = xyz
    return t


def _rotation(axis: list[float], angle: float) -> np.ndarray:
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    t = np.eye(4)
    t[:3, :3] = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    return t


def urdf_pose(path: Path, tip: str, q: np.ndarray) -> np.ndarray:
    """The tip's pose from the URDF text alone."""
    root = ET.parse(path).getroot()
    by_child = {j.find("child").get("link"): j for j in root.iter("joint")}  # type: ignore[union-attr]
    chain = []
    link = tip
    while link in by_child:
        chain.append(by_child[link])
        link = by_child[link].find("parent").get("link")  # type: ignore[union-attr]
    values = iter(q)
    t = np.eye(4)
    for joint in reversed(chain):
        origin = joint.find("origin")
        xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
        rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
        t = t @ _transform(xyz, rpy)
        if joint.get("type") in ("revolute", "continuous"):
            axis = joint.find("axis")
            t = t @ _rotation([float(v) for v in axis.get("xyz").split()], next(values))  # type: ignore[union-attr]
    return t


def _rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _poses(points: np.ndarray, rotations: list[np.ndarray] | None = None) -> np.ndarray:
    rotations = rotations or [DOWN] * len(points)
    return np.stack([rnnik.pose(p, rotation=r) for p, r in zip(points, rotations)])


def _problems() -> dict[str, tuple[str, np.ndarray]]:
    """name -> (arm, targets)."""
    t = np.linspace(0.0, 1.0, 80)
    line = np.stack([np.full_like(t, 0.45), -0.2 + 0.4 * t, np.full_like(t, 0.4)], axis=1)
    phi = 2 * math.pi * t
    circle = np.stack([0.45 + 0.12 * np.cos(phi), 0.12 * np.sin(phi), np.full_like(t, 0.35)], axis=1)
    corners = np.array([[0.35, -0.1], [0.55, -0.1], [0.55, 0.1], [0.35, 0.1], [0.35, -0.1]])
    square = np.concatenate([np.linspace(a, b, 20, endpoint=False) for a, b in zip(corners[:-1], corners[1:])])
    square = np.concatenate([square, np.full((len(square), 1), 0.3)], axis=1)
    spin = [DOWN @ _rot_z(a) for a in np.radians(np.linspace(-45.0, 45.0, 80))]
    in_place = np.tile([0.45, 0.0, 0.45], (80, 1))
    letter_l = np.concatenate([np.stack([np.full(40, 0.5), np.full(40, -0.1), np.linspace(0.5, 0.35, 40)], axis=1),
                               np.stack([np.full(40, 0.5), np.linspace(-0.1, 0.1, 40), np.full(40, 0.35)], axis=1)])
    return {
        "panda_line": ("panda", _poses(line)),
        "panda_circle": ("panda", _poses(circle)),
        "panda_square": ("panda", _poses(square)),
        "panda_rotation_in_place": ("panda", _poses(in_place, spin)),
        "iiwa_line": ("iiwa", _poses(line)),
        "iiwa_letter_l": ("iiwa", _poses(letter_l)),
    }


ARMS = {
    "panda": (DATA / "panda" / "panda.urdf", "panda_grasptarget"),
    "iiwa": (DATA / "iiwa" / "model.urdf", "lbr_iiwa_link_7"),
}


def _robot(arm: str) -> rnnik.Robot:
    if arm == "panda":
        return rnnik.Robot.panda(collision="capsules")
    path, tip = ARMS[arm]
    return rnnik.Robot.from_urdf(path, tip_link=tip, collision="capsules")


def _scene() -> list[rnnik.Obstacle]:
    return [
        rnnik.Box(half_extents=(0.4, 0.6, 0.02), pose=rnnik.pose([0.55, 0.0, -0.02]), name="table"),
        rnnik.Box(half_extents=(0.05, 0.05, 0.1), pose=rnnik.pose([0.7, 0.3, 0.1]), name="crate"),
    ]


def _inside_boxes(points: np.ndarray, boxes: list[rnnik.Obstacle]) -> int:
    inside = 0
    for box in boxes:
        pose = np.asarray(box.pose)  # type: ignore[attr-defined]
        local = (points - pose[:3, 3]) @ pose[:3, :3]
        inside += int(np.sum(np.all(np.abs(local) < np.asarray(box.half_extents) - 1e-9, axis=1)))  # type: ignore[attr-defined]
    return inside


def check_plan(arm: str, targets: np.ndarray, q: np.ndarray, scene: list[rnnik.Obstacle], robot: rnnik.Robot) -> None:
    path, tip = ARMS[arm]
    assert q.shape == (len(targets), robot.dof)
    for k in range(len(targets)):
        pose = urdf_pose(path, tip, q[k])
        assert np.linalg.norm(pose[:3, 3] - targets[k][:3, 3]) <= 1e-4, k
        cos = (np.trace(pose[:3, :3].T @ targets[k][:3, :3]) - 1) / 2
        assert math.degrees(math.acos(min(1.0, max(-1.0, cos)))) <= 0.1, k
        vertices = np.concatenate([s.display_mesh(8)[0] for _, shapes in robot.link_bodies(q[k]) for s in shapes])
        assert _inside_boxes(vertices, scene) == 0, k
    assert np.max(np.abs(np.diff(q, axis=0))) <= STEP * (1 + 1e-12)
    assert np.all(q >= robot.lower) and np.all(q <= robot.upper)


@pytest.mark.parametrize("name", list(_problems()))
def test_the_suite_is_planned_and_passes_the_independent_check(name: str) -> None:
    arm, targets = _problems()[name]
    robot = _robot(arm)
    scene = _scene()
    solver = rnnik.Solver(robot, obstacles=scene, safety_margin=0.005, self_collision=True, swept_check=True,
                          restarts=16)
    started = time.perf_counter()
    plan = solver.plan(targets, max_joint_step=STEP)
    elapsed = time.perf_counter() - started
    print(f"{name}: valid {plan.valid}, {len(targets)} waypoints, {elapsed * 1e3:.0f} ms, "
          f"{len(plan.report['branches'])} branches, {plan.report['recoveries']} rounds")
    assert plan.valid, plan.report["reason"]
    check_plan(arm, targets, plan.trajectory.q, scene, robot)

