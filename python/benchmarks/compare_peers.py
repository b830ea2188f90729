#!/usr/bin/env python3
"""Side-by-side benchmark of rnnik against peer IK libraries on the PA-10.

Not part of CI. Set up with ``bash python/benchmarks/setup_peers.sh`` and run with
``.venv-peers/bin/python python/benchmarks/compare_peers.py`` (see README.md beside this file).

Workloads (identical inputs for every library, see docs/method.md sections 1 and 5):

* ``cold``: random reachable targets (FK of random configurations inside the joint limits, fixed
  numpy seed), every solve from the one seed configuration q_seed = (0, 30, 0, 60, 0, 45, 0) deg.
  Position-only (3-D) for every solver that supports it (TRAC-IK takes full poses only).
* ``cold_pose``: the full flange poses of the same configurations, from the same seed, for every
  library; rnnik with 16 restarts, RTB ik_LM with its own restarts (slimit), TRAC-IK with its own
  time budget, the others one local search.
* ``circle_pose``: rnnik's ``circle_pose`` path without its sphere (the circle with the flange held
  at one orientation), each pose solved from the previous solution.
* ``track``: the paper's circle, 100 waypoints, each solved from the previous solution, no obstacle.
* ``track_obstacle``: the same circle with the sphere obstacle (centre (0.6, 0, 0.5), r0 = 0.10,
  safety margin 0.01 m), only for libraries that avoid obstacles (rnnik, mink, Drake).
* ``workcell``: ``rnnik.scenarios.workcell()`` (floor, table, shelf, pole; capsule links and base
  column; tool pointing down, free about its axis; self-collision; margin 0.01 m), the same shapes
  built for mink (MuJoCo geoms) and Drake (collision geometry) from the scenario's obstacle objects.

Every figure of merit is recomputed here from the returned joint angles with this file's own numpy
forward kinematics and segment-sphere distance, independently of every library measured; the
workcell's clearances by a separate rnnik ``Solver.clearances`` on the returned joints (exact
distances, the same for every library) beside this file's own closed forms where they exist.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

# --------------------------------------------------------------------------------------------------
# The PA-10-7C (docs/method.md section 1): standard DH, A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), a_i = 0.
# --------------------------------------------------------------------------------------------------
HALF_PI = math.pi / 2
DH_ALPHA = np.array([-HALF_PI, HALF_PI, -HALF_PI, HALF_PI, -HALF_PI, HALF_PI, 0.0])
DH_D = np.array([0.317, 0.0, 0.450, 0.0, 0.480, 0.0, 0.070])
QLIM_DEG = np.array([177.0, 91.0, 174.0, 137.0, 255.0, 165.0, 360.0])
UPPER = np.radians(QLIM_DEG)
LOWER = -UPPER
VMAX = np.array([1.0, 1.0, 2.0, 2.0, 2 * math.pi, 2 * math.pi, 2 * math.pi])
DOF = 7
JOINT_NAMES = [f"joint{i + 1}" for i in range(DOF)]

FK_CHECKS = [
    (np.zeros(DOF), np.array([0.0, 0.0, 1.317])),
    (np.radians([0, 30, 0, 60, 0, 45, 0]), np.array([0.754497, 0.0, 0.657214])),
]

Q_SEED = np.radians([0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0])
Q_CIRCLE_START = np.radians([10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0])
CIRCLE_CENTER = np.array([0.6, 0.0, 0.5])
CIRCLE_RADIUS = 0.2
CIRCLE_N = 100
DT = 0.1
OBSTACLE_CENTER = np.array([0.6, 0.0, 0.5])
OBSTACLE_RADIUS = 0.10
SAFETY_MARGIN = 0.01

# Success thresholds (the same for every library).
POS_TOL = 1e-6  # m
ROT_TOL = 1e-6  # rad, full-pose work only
LIMIT_SLACK = 1e-9  # rad
CLEARANCE_SLACK = 1e-9  # m

# Peers see the links as thin capsules of this radius; their required surface distance is the
# margin less the radius, so the centre line keeps the same clearance rnnik is asked for.
CAPSULE_RADIUS = 0.005
PEER_SURFACE_DISTANCE = SAFETY_MARGIN - CAPSULE_RADIUS

COLD_SEED = 20240611  # numpy seed of the random cold-solve targets

# The pose circle (rnnik's circle_pose scenario without its sphere): the paper's circle with the
# flange held at one orientation, its z axis along +x tilted 73 deg down, its y axis along -y.
POSE_TILT = math.radians(73.0)
Q_POSE_START = np.radians([-6.94, 24.51, 34.03, 89.28, -24.22, 56.09, -146.03])
COLD_POSE_RESTARTS = 16  # rnnik's restarts on the cold pose solves
RTB_COLD_SLIMIT = 100  # RTB ik_LM searches on the cold pose solves (its default)


# --------------------------------------------------------------------------------------------------
# Own kinematics and geometry (numpy), used to check every library.
# --------------------------------------------------------------------------------------------------
def dh_transform(theta: float, d: float, alpha: float) -> np.ndarray:
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, 0.0],
            [st, ct * ca, -ct * sa, 0.0],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_frames(q: np.ndarray) -> list[np.ndarray]:
    """Frames 0..7 of the DH chain (frame 7 is the flange)."""
    t = np.eye(4)
    frames = [t]
    for i in range(DOF):
        t = t @ dh_transform(float(q[i]), DH_D[i], DH_ALPHA[i])
        frames.append(t)
    return frames


def fk_pose(q: np.ndarray) -> np.ndarray:
    return dh_frames(q)[-1]


def fk_pos(q: np.ndarray) -> np.ndarray:
    return fk_pose(q)[:3, 3]


def link_points(q: np.ndarray) -> np.ndarray:
    """S, E, W, T: origins of DH frames 1, 3, 5, 7 (docs/method.md section 1)."""
    f = dh_frames(q)
    return np.array([f[1][:3, 3], f[3][:3, 3], f[5][:3, 3], f[7][:3, 3]])


def segment_point_distance(m: np.ndarray, n: np.ndarray, c: np.ndarray) -> float:
    d = n - m
    dd = float(d @ d)
    t = 0.0 if dd == 0.0 else min(1.0, max(0.0, float((c - m) @ d) / dd))
    return float(np.linalg.norm(m + t * d - c))


def min_clearance(q: np.ndarray, center: np.ndarray, radius: float) -> float:
    """Smallest signed clearance of the segments S->E, E->W, W->T to a sphere."""
    p = link_points(q)
    return min(segment_point_distance(p[k], p[k + 1], center) for k in range(3)) - radius


def rotation_angle(r1: np.ndarray, r2: np.ndarray) -> float:
    """Angle of r1^T r2 (atan2 form: accurate near zero, unlike acos of the trace)."""
    r = r1.T @ r2
    s = 0.5 * math.sqrt((r[2, 1] - r[1, 2]) ** 2 + (r[0, 2] - r[2, 0]) ** 2 + (r[1, 0] - r[0, 1]) ** 2)
    return float(math.atan2(s, (np.trace(r) - 1.0) / 2.0))


def quat_xyzw(r: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    tr = np.trace(r)
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = 0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
        w, x, y, z = (r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s
    elif r[1, 1] > r[2, 2]:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
        w, x, y, z = (r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s
    else:
        s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
        w, x, y, z = (r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s
    return float(x), float(y), float(z), float(w)


# --------------------------------------------------------------------------------------------------
# Workload inputs.
# --------------------------------------------------------------------------------------------------
def cold_targets(n: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, 7) configurations drawn uniformly inside the limits and their (n, 4, 4) flange poses."""
    rng = np.random.default_rng(COLD_SEED)
    qs = rng.uniform(LOWER, UPPER, size=(n, DOF))
    poses = np.array([fk_pose(q) for q in qs])
    return qs, poses


def pose_circle_rotation() -> np.ndarray:
    """The flange orientation held along the pose circle: z = (cos 73, 0, -sin 73), y = -y_world."""
    z = np.array([math.cos(POSE_TILT), 0.0, -math.sin(POSE_TILT)])
    y = np.array([0.0, -1.0, 0.0])
    return np.column_stack([np.cross(y, z), y, z])


def pose_circle_targets(n: int = CIRCLE_N) -> np.ndarray:
    """(n, 4, 4) poses: the circle's waypoints with the orientation of ``pose_circle_rotation``."""
    poses = np.tile(np.eye(4), (n, 1, 1))
    poses[:, :3, :3] = pose_circle_rotation()
    poses[:, :3, 3] = circle_waypoints(n)
    return poses


def circle_waypoints(n: int = CIRCLE_N) -> np.ndarray:
    """The paper's circle: plane x = 0.6, from (0.6, 0.2, 0.5) counter-clockwise (+y towards +z).

    Waypoint k is at angle 2 pi k / n, so waypoint 0 is the start point and the last one stops one
    step short of closing the circle.
    """
    phi = 2 * math.pi * np.arange(n) / n
    return np.column_stack(
        [
            np.full(n, CIRCLE_CENTER[0]),
            CIRCLE_CENTER[1] + CIRCLE_RADIUS * np.cos(phi),
            CIRCLE_CENTER[2] + CIRCLE_RADIUS * np.sin(phi),
        ]
    )


# --------------------------------------------------------------------------------------------------
# URDF generated from the DH table.
# --------------------------------------------------------------------------------------------------
def pa10_urdf(collision: str | None = None, radii: dict[int, float] | None = None) -> str:
    """The PA-10 as a URDF, generated from the DH table.

    base_link -> joint1 (at the base origin, axis z) -> link1 -> joint2 at xyz=(0,0,d1),
    rpy=(alpha1,0,0) -> ... -> link7 -> fixed flange joint at (0,0,d7) -> flange.
    ``collision="drake"`` adds thin capsules (``drake:capsule``) along the links S->E (in link3),
    E->W (in link5) and W->T (in link7), of radius ``radii[k]`` for link k (default CAPSULE_RADIUS).
    """
    seg_len = {3: DH_D[2], 5: DH_D[4], 7: DH_D[6]}
    ns = ' xmlns:drake="http://drake.mit.edu"' if collision == "drake" else ""
    out = [f'<?xml version="1.0"?>', f'<robot name="pa10"{ns}>']

    def link(name: str, k: int | None) -> None:
        out.append(f'  <link name="{name}">')
        if k is not None:  # KDL (TRAC-IK) rejects an inertia on the root link
            out.append(
                '    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/>'
                '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
            )
        if collision == "drake" and k in seg_len:
            length = seg_len[k]
            radius = (radii or {}).get(k, CAPSULE_RADIUS)
            out.append(
                f'    <collision name="capsule{k}"><origin xyz="0 0 {length / 2:.17g}" rpy="0 0 0"/>'
                f'<geometry><drake:capsule radius="{radius:.17g}" length="{length:.17g}"/>'
                "</geometry></collision>"
            )
        out.append("  </link>")

    link("base_link", None)
    for i in range(DOF):
        if i == 0:
            xyz, rpy = "0 0 0", "0 0 0"
        else:
            xyz, rpy = f"0 0 {DH_D[i - 1]:.17g}", f"{DH_ALPHA[i - 1]:.17g} 0 0"
        parent = "base_link" if i == 0 else f"link{i}"
        out.append(f'  <joint name="joint{i + 1}" type="revolute">')
        out.append(f'    <parent link="{parent}"/><child link="link{i + 1}"/>')
        out.append(f'    <origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="0 0 1"/>')
        out.append(
            f'    <limit lower="{LOWER[i]:.17g}" upper="{UPPER[i]:.17g}" effort="100" '
            f'velocity="{VMAX[i]:.17g}"/>'
        )
        out.append("  </joint>")
        link(f"link{i + 1}", i + 1)
    out.append('  <joint name="flange_joint" type="fixed">')
    out.append('    <parent link="link7"/><child link="flange"/>')
    out.append(f'    <origin xyz="0 0 {DH_D[6]:.17g}" rpy="{DH_ALPHA[6]:.17g} 0 0"/>')
    out.append("  </joint>")
    out.append('  <link name="flange"/>')
    out.append("</robot>")
    return "\n".join(out) + "\n"


# --------------------------------------------------------------------------------------------------
# Peers. Each adapter returns the joint angles it ended at (its best attempt, also on failure) or
# None when the library returns nothing.
# --------------------------------------------------------------------------------------------------
class Peer:
    name = "?"
    version = "?"
    full_pose_only = False
    avoids_obstacles = False
    settings: dict[str, Any] = {}

    def fk(self, q: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def solve(self, target: np.ndarray, q0: np.ndarray, obstacle: bool = False) -> np.ndarray | None:
        """Position-only IK (target (3,)); with obstacle=True, keep the links clear of the sphere."""
        raise NotImplementedError

    def solve_pose(self, pose: np.ndarray, q0: np.ndarray, cold: bool = False) -> np.ndarray | None:
        """Full-pose IK (pose (4, 4): position and orientation of the flange). ``cold`` = a cold
        solve from the one seed, where a library may use its own restarts (RTB's ``slimit``);
        otherwise one local search warm-started from ``q0``."""
        raise NotImplementedError

    def prepare_pose(self, pose: np.ndarray) -> None:
        """Untimed set-up for a new target orientation (Drake rebuilds its program)."""


class RtbPeer(Peer):
    """Robotics Toolbox for Python: DHRobot, C++ ik_LM (Levenberg-Marquardt, Chan damping)."""

    name = "rtb.ik_LM"

    def __init__(self) -> None:
        import roboticstoolbox as rtb

        self.version = rtb.__version__
        links = [
            rtb.RevoluteDH(d=float(DH_D[i]), a=0.0, alpha=float(DH_ALPHA[i]), qlim=[LOWER[i], UPPER[i]])
            for i in range(DOF)
        ]
        self.robot = rtb.DHRobot(links, name="PA10")
        self.ets = self.robot.ets()
        self.kw = dict(ilimit=200, slimit=1, tol=5e-19, joint_limits=True, k=1e-4, method="sugihara")
        self.mask = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
        self.settings = {
            **self.kw,
            "mask (we)": self.mask.tolist(),
            "notes": "tol is on E = 0.5 e^T We e, so 5e-19 means |e| <= 1e-9 m; slimit=1: no random "
            "restarts (one local search from the given seed, as for every other solver); Sugihara "
            "damping (E I + k I): the default Chan damping (k E I) is nearly zero once E ~ 1e-19 and "
            "its last step then throws the arm out of its limits",
        }
        self._tep = np.eye(4)
        # Full pose: every row of the error (position m, orientation rad) weighted 1, so E <=
        # 5e-19 means |e| <= 1e-9 over the six; RTB's own restarts (slimit) on the cold solves.
        self.mask_pose = np.ones(6)
        self.kw_pose = dict(self.kw)
        self.kw_pose_cold = dict(self.kw, slimit=RTB_COLD_SLIMIT)
        self.settings["pose"] = {
            "mask (we)": self.mask_pose.tolist(),
            "track (warm)": self.kw_pose,
            "cold": self.kw_pose_cold,
            "notes": f"tol 5e-19 on E = 0.5 |e|^2 over position (m) and orientation (rad) rows: |e| <= 1e-9; "
            f"cold pose solves use RTB's own random restarts, slimit={RTB_COLD_SLIMIT} searches of "
            "ilimit=200 iterations",
        }

    def fk(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(self.ets.fkine(q).A)[:3, 3]

    def solve(self, target: np.ndarray, q0: np.ndarray, obstacle: bool = False) -> np.ndarray | None:
        tep = self._tep
        tep[:3, 3] = target
        sol = self.ets.ik_LM(tep, q0=q0, mask=self.mask, **self.kw)
        return np.asarray(sol.q, dtype=float)

    def solve_pose(self, pose: np.ndarray, q0: np.ndarray, cold: bool = False) -> np.ndarray | None:
        kw = self.kw_pose_cold if cold else self.kw_pose
        sol = self.ets.ik_LM(pose, q0=q0, mask=self.mask_pose, **kw)
        return np.asarray(sol.q, dtype=float)


class PinocchioPeer(Peer):
    """Pinocchio: damped-least-squares loop in Python on pin.computeFrameJacobian (3 rows)."""

    name = "pinocchio.DLS"

    def __init__(self, urdf: str) -> None:
        import pinocchio as pin

        self.pin = pin
        self.version = pin.__version__
        self.model = pin.buildModelFromXML(urdf)
        self.data = self.model.createData()
        self.fid = self.model.getFrameId("flange")
        self.lo = self.model.lowerPositionLimit.copy()
        self.hi = self.model.upperPositionLimit.copy()
        self.damp = 1e-8
        self.max_iter = 200
        self.eps = 1e-9
        self.settings = {
            "step": "dq = -J^T (J J^T + damp I)^-1 e (full step), q = clip(q + dq, limits)",
            "damp": self.damp,
            "max_iter": self.max_iter,
            "tol |e| (m)": self.eps,
            "jacobian": "computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)[:3]",
            "pose": "e = log6(oMf^-1 oMdes) (flange frame), J_e = -Jlog6(e^-1) J with computeJointJacobians, "
            "updateFramePlacement, getFrameJacobian(..., LOCAL), "
            "dq = -J_e^T (J_e J_e^T + damp I)^-1 e, clipped; stop at |position error| < 1e-9 m and "
            "|log3| < 1e-9 rad, at most 200 iterations; no restarts",
        }

    def fk(self, q: np.ndarray) -> np.ndarray:
        pin = self.pin
        pin.framesForwardKinematics(self.model, self.data, q)
        return np.array(self.data.oMf[self.fid].translation)

    def solve(self, target: np.ndarray, q0: np.ndarray, obstacle: bool = False) -> np.ndarray | None:
        pin, model, data, fid = self.pin, self.model, self.data, self.fid
        q = np.array(q0, dtype=float)
        eye = self.damp * np.eye(3)
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        for _ in range(self.max_iter):
            j = pin.computeFrameJacobian(model, data, q, fid, lwa)[:3]
            pin.updateFramePlacement(model, data, fid)
            err = data.oMf[fid].translation - target
            if math.sqrt(float(err @ err)) < self.eps:
                break
            dq = -j.T @ np.linalg.solve(j @ j.T + eye, err)
            q = np.clip(q + dq, self.lo, self.hi)
        return q

    def solve_pose(self, pose: np.ndarray, q0: np.ndarray, cold: bool = False) -> np.ndarray | None:
        """6-D damped least squares on the SE(3) log in the flange frame (Pinocchio's own IK
        example, with a frame): e = log6(oMf^-1 oMdes), J_e = -Jlog6(e^-1) J_local."""
        pin, model, data, fid = self.pin, self.model, self.data, self.fid
        q = np.array(q0, dtype=float)
        eye = self.damp * np.eye(6)
        local = pin.ReferenceFrame.LOCAL
        o_m_des = pin.SE3(pose[:3, :3].copy(), pose[:3, 3].copy())
        target = pose[:3, 3]
        for _ in range(self.max_iter):
            pin.computeJointJacobians(model, data, q)  # forward kinematics included
            o_m_f = pin.updateFramePlacement(model, data, fid)
            j = pin.getFrameJacobian(model, data, fid, local)
            i_m_d = o_m_f.actInv(o_m_des)
            dp = o_m_f.translation - target
            if math.sqrt(float(dp @ dp)) < self.eps and float(np.linalg.norm(pin.log3(i_m_d.rotation))) < self.eps:
                break
            err = pin.log6(i_m_d).vector
            je = -pin.Jlog6(i_m_d.inverse()) @ j
            dq = -je.T @ np.linalg.solve(je @ je.T + eye, err)
            q = np.clip(q + dq, self.lo, self.hi)
        return q


class MinkPeer(Peer):
    """mink on MuJoCo: FrameTask (position only) + ConfigurationLimit (+ CollisionAvoidanceLimit)."""

    name = "mink"
    avoids_obstacles = True

    def __init__(self, urdf: str) -> None:
        import mink
        import mujoco

        self.mink, self.mujoco = mink, mujoco
        self.version = f"mink {_dist_version('mink')}, mujoco {mujoco.__version__}"
        self.model = self._build(urdf, obstacle=False)
        self.model_obs = self._build(urdf, obstacle=True)
        self.max_iter = 200
        self.eps = 1e-9
        self.dt = 1.0
        self.solver = "daqp"
        self.cfg = mink.Configuration(self.model)
        self.cfg_obs = mink.Configuration(self.model_obs)
        self.task = mink.FrameTask("flange", "site", position_cost=1.0, orientation_cost=0.0, gain=1.0)
        self.task_obs = mink.FrameTask("flange", "site", position_cost=1.0, orientation_cost=0.0, gain=1.0)
        self.task_pose = mink.FrameTask("flange", "site", position_cost=1.0, orientation_cost=1.0, gain=1.0)
        self.limits = [mink.ConfigurationLimit(self.model)]
        self.collision = mink.CollisionAvoidanceLimit(
            self.model_obs,
            geom_pairs=[(["capsule3", "capsule5", "capsule7"], ["obstacle"])],
            minimum_distance_from_collisions=PEER_SURFACE_DISTANCE,
            collision_detection_distance=0.2,
        )
        self.limits_obs = [mink.ConfigurationLimit(self.model_obs), self.collision]
        self.settings = {
            "task": "FrameTask(site 'flange', position_cost=1, orientation_cost=0, gain=1)",
            "qp solver": self.solver,
            "damping": 1e-12,
            "dt": self.dt,
            "max_iter": self.max_iter,
            "tol |e| (m)": self.eps,
            "limits": "ConfigurationLimit(gain=0.95)",
            "obstacle": f"CollisionAvoidanceLimit(gain=0.85, capsules r={CAPSULE_RADIUS} along "
            f"S->E, E->W, W->T vs sphere, minimum_distance={PEER_SURFACE_DISTANCE}, "
            "collision_detection_distance=0.2)",
            "pose": "FrameTask(site 'flange', position_cost=1, orientation_cost=1, gain=1), "
            "ConfigurationLimit; stop at |position error| < 1e-9 m and orientation error < 1e-9 rad, "
            "at most 200 iterations; no restarts",
        }

    def _build(self, urdf: str, obstacle: bool) -> Any:
        mujoco = self.mujoco
        spec = mujoco.MjSpec.from_string(urdf)
        lengths = {3: DH_D[2], 5: DH_D[4], 7: DH_D[6]}
        for k, length in lengths.items():
            body = spec.body(f"link{k}")
            body.add_geom(
                name=f"capsule{k}",
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                fromto=[0, 0, 0, 0, 0, float(length)],
                size=[CAPSULE_RADIUS, 0, 0],
                contype=1,
                conaffinity=1,
            )
        spec.body("link7").add_site(name="flange", pos=[0.0, 0.0, float(DH_D[6])])
        if obstacle:
            spec.worldbody.add_geom(
                name="obstacle",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[OBSTACLE_RADIUS, 0, 0],
                pos=OBSTACLE_CENTER.tolist(),
                contype=1,
                conaffinity=1,
            )
        return spec.compile()

    def fk(self, q: np.ndarray) -> np.ndarray:
        self.cfg.update(q)
        return self.cfg.get_transform_frame_to_world("flange", "site").translation().copy()

    def solve(self, target: np.ndarray, q0: np.ndarray, obstacle: bool = False) -> np.ndarray | None:
        mink = self.mink
        cfg = self.cfg_obs if obstacle else self.cfg
        task = self.task_obs if obstacle else self.task
        limits = self.limits_obs if obstacle else self.limits
        cfg.update(np.asarray(q0, dtype=float))
        task.set_target(mink.SE3.from_translation(np.asarray(target, dtype=float)))
        data = cfg.data
        sid = cfg.model.site("flange").id
        for _ in range(self.max_iter):
            err = data.site_xpos[sid] - target
            if math.sqrt(float(err @ err)) < self.eps:
                break
            vel = mink.solve_ik(cfg, [task], self.dt, self.solver, damping=1e-12, limits=limits)
            cfg.integrate_inplace(vel, self.dt)
        return cfg.q.copy()

    def solve_pose(self, pose: np.ndarray, q0: np.ndarray, cold: bool = False) -> np.ndarray | None:
        mink = self.mink
        cfg, task = self.cfg, self.task_pose
        cfg.update(np.asarray(q0, dtype=float))
        task.set_target(mink.SE3.from_matrix(pose))
        data = cfg.data
        sid = cfg.model.site("flange").id
        target, rot = pose[:3, 3], pose[:3, :3]
        for _ in range(self.max_iter):
            err = data.site_xpos[sid] - target
            if math.sqrt(float(err @ err)) < self.eps and rotation_angle(data.site_xmat[sid].reshape(3, 3), rot) < self.eps:
                break
            try:
                vel = mink.solve_ik(cfg, [task], self.dt, self.solver, damping=1e-12, limits=self.limits)
            except mink.NoSolutionFound:
                break  # the QP failed (seen on cold poses): a failure, judged from the q reached
            cfg.integrate_inplace(vel, self.dt)
        return cfg.q.copy()


class DrakePeer(Peer):
    """Drake: InverseKinematics, PositionConstraint (lower = upper = target), SNOPT."""

    name = "drake.IK"
    avoids_obstacles = True

    def __init__(self, urdf: str) -> None:
        import pydrake
        from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, Sphere
        from pydrake.math import RigidTransform
        from pydrake.multibody.inverse_kinematics import InverseKinematics
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
        from pydrake.solvers import SnoptSolver, SolverOptions
        from pydrake.systems.framework import DiagramBuilder

        self.version = _dist_version("drake") or getattr(pydrake, "__version__", "?")
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        Parser(plant).AddModelsFromString(urdf, "urdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link"))
        plant.RegisterCollisionGeometry(
            plant.world_body(),
            RigidTransform(OBSTACLE_CENTER),
            Sphere(OBSTACLE_RADIUS),
            "obstacle",
            CoulombFriction(0.9, 0.5),
        )
        plant.Finalize()
        bodies = [plant.GetBodyByName(f"link{k}") for k in range(1, 8)]
        robot_geoms = plant.CollectRegisteredGeometries(bodies)
        scene_graph.collision_filter_manager().Apply(
            CollisionFilterDeclaration().ExcludeWithin(robot_geoms)
        )
        self.diagram = builder.Build()
        self.plant = plant
        self.flange = plant.GetFrameByName("flange")
        self.world = plant.world_frame()
        self.snopt = SnoptSolver()
        self.opts = SolverOptions()
        sid = SnoptSolver.id()
        self.opts.SetOption(sid, "Major feasibility tolerance", 1e-10)
        self.opts.SetOption(sid, "Major optimality tolerance", 1e-9)
        self.opts.SetOption(sid, "Major iterations limit", 500)
        # The orientation constraint is trace(R_AB) >= 1 + 2 cos(theta_bound), quadratic in the
        # angle at theta_bound = 0: a feasibility tolerance of 1e-10 on it holds the angle only to
        # about 1e-5 rad, so pose programs get a tighter one.
        self.pose_feasibility = 1e-14
        self.opts_pose = SolverOptions()
        self.opts_pose.SetOption(sid, "Major feasibility tolerance", self.pose_feasibility)
        self.opts_pose.SetOption(sid, "Major optimality tolerance", 1e-9)
        self.opts_pose.SetOption(sid, "Major iterations limit", 500)
        self.progs = {}
        for obstacle in (False, True):
            ctx = self.diagram.CreateDefaultContext()
            pctx = plant.GetMyMutableContextFromRoot(ctx)
            ik = InverseKinematics(plant, pctx, with_joint_limits=True)
            pos = ik.AddPositionConstraint(
                self.flange, np.zeros(3), self.world, np.zeros(3), np.zeros(3)
            )
            if obstacle:
                ik.AddMinimumDistanceLowerBoundConstraint(PEER_SURFACE_DISTANCE, 0.05)
            self.progs[obstacle] = (ctx, pctx, ik, pos.evaluator())
        self.fk_ctx = plant.CreateDefaultContext()
        self._InverseKinematics = InverseKinematics
        self._pose_prog: Any = None
        self._pose_rot: np.ndarray | None = None
        self.settings = {
            "solver": "SNOPT (drake's bundled)",
            "Major feasibility tolerance": 1e-10,
            "Major optimality tolerance": 1e-9,
            "Major iterations limit": 500,
            "cost": "none (feasibility problem)",
            "constraints": "joint limits, PositionConstraint with lower = upper = target",
            "obstacle": "AddMinimumDistanceLowerBoundConstraint(bound="
            f"{PEER_SURFACE_DISTANCE}, influence_distance_offset=0.05) over capsules r="
            f"{CAPSULE_RADIUS} along S->E, E->W, W->T vs the sphere, robot-robot pairs filtered",
            "reuse": "one InverseKinematics program per workload, built once; per solve only the "
            "target bounds and the initial guess change",
            "pose": "PositionConstraint (lower = upper = target) + OrientationConstraint(world, R_target, "
            "flange, I, theta_bound=0), no cost; one program per target orientation, built outside the "
            "timer (once for the pose circle, per target for the cold poses); no restarts; SNOPT Major "
            "feasibility tolerance 1e-14 (the trace form of the orientation constraint is quadratic in "
            "the angle: 1e-10 holds it only to about 1e-5 rad), optimality 1e-9, iterations 500",
        }

    def fk(self, q: np.ndarray) -> np.ndarray:
        self.plant.SetPositions(self.fk_ctx, q)
        return np.asarray(self.plant.CalcRelativeTransform(self.fk_ctx, self.world, self.flange).translation())

    def solve(self, target: np.ndarray, q0: np.ndarray, obstacle: bool = False) -> np.ndarray | None:
        _, _, ik, pos = self.progs[obstacle]
        pos.set_bounds(target, target)
        result = self.snopt.Solve(ik.prog(), q0, self.opts)
        return np.asarray(result.GetSolution(ik.q()), dtype=float)

    def prepare_pose(self, pose: np.ndarray) -> None:
        """A program for this target orientation (Drake's OrientationConstraint has no setter)."""
        from pydrake.math import RotationMatrix

        rot = pose[:3, :3]
        if self._pose_rot is not None and np.array_equal(rot, self._pose_rot):
            return
        ctx = self.diagram.CreateDefaultContext()
        pctx = self.plant.GetMyMutableContextFromRoot(ctx)
        ik = self._InverseKinematics(self.plant, pctx, with_joint_limits=True)
        pos = ik.AddPositionConstraint(self.flange, np.zeros(3), self.world, np.zeros(3), np.zeros(3))
        ik.AddOrientationConstraint(self.world, RotationMatrix(rot.copy()), self.flange, RotationMatrix(), 0.0)
        self._pose_prog = (ctx, pctx, ik, pos.evaluator())
        self._pose_rot = rot.copy()

    def solve_pose(self, pose: np.ndarray, q0: np.ndarray, cold: bool = False) -> np.ndarray | None:
        self.prepare_pose(pose)  # a no-op when the caller prepared it outside the timer
        _, _, ik, pos = self._pose_prog
        target = pose[:3, 3]
        pos.set_bounds(target, target)
        result = self.snopt.Solve(ik.prog(), q0, self.opts_pose)
        return np.asarray(result.GetSolution(ik.q()), dtype=float)


class TracIkPeer(Peer):
    """TRAC-IK through pytracik: full pose only (KDL chain from the URDF)."""

    name = "trac_ik"
    full_pose_only = True

    def __init__(self, urdf: str) -> None:
        import pytracik

        self.pt = pytracik
        self.version = _dist_version("pytracik")
        self.timeout = 0.05
        self.eps = 1e-9
        self.solver = pytracik.TRAC_IK("base_link", "flange", urdf, self.timeout, self.eps, pytracik.SolveType.Speed)
        self.settings = {
            "solve type": "Speed",
            "timeout (s)": self.timeout,
            "epsilon": self.eps,
            "target": "full pose (position + orientation); quaternions computed outside the timer",
        }

    def fk(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(self.pt.fk(self.solver, np.asarray(q, dtype=float)))[:3, 3]

    def solve_pose_q(self, pos: np.ndarray, quat: tuple[float, float, float, float], q0: np.ndarray) -> np.ndarray | None:
        r = self.pt.ik(self.solver, q0, pos[0], pos[1], pos[2], *quat)
        return np.asarray(r[1:], dtype=float) if r[0] >= 0 else None

    def prepare_pose(self, pose: np.ndarray) -> None:
        """The target's quaternion, computed outside the timer."""
        self._quat = quat_xyzw(pose[:3, :3])

    def solve_pose(self, pose: np.ndarray, q0: np.ndarray, cold: bool = False) -> np.ndarray | None:
        return self.solve_pose_q(pose[:3, 3], self._quat, q0)


def _dist_version(name: str) -> str:
    try:
        from importlib.metadata import version

        return version(name)
    except Exception:
        return "?"


# --------------------------------------------------------------------------------------------------
# rnnik adapter. Everything here is guarded: the peers run without it.
# --------------------------------------------------------------------------------------------------
class RnnikSide:
    name = "rnnik"

    def __init__(self) -> None:
        import rnnik

        self.rnnik = rnnik
        self.version = getattr(rnnik, "__version__", None) or _dist_version("rnnik")
        self.robot = rnnik.Robot.pa10()
        self.solver = rnnik.Solver(self.robot)
        self.solver_obs = rnnik.Solver(
            self.robot,
            obstacles=[rnnik.Sphere(center=tuple(OBSTACLE_CENTER), radius=OBSTACLE_RADIUS)],
            safety_margin=SAFETY_MARGIN,
        )
        self.solver_pose_cold = rnnik.Solver(self.robot, restarts=COLD_POSE_RESTARTS, seed=0)
        self.settings = {
            "solver": "rnnik.Solver defaults (tol 1e-12, position_tol 1e-9 m, orientation_tol 1e-9 rad, "
            "orientation_weights (1, 1, 1) m/rad)",
            "track dt": DT,
            "cold pose": f"rnnik.Solver(restarts={COLD_POSE_RESTARTS}, seed=0), otherwise the defaults",
        }

    def scenario_note(self, scenario: str, targets: np.ndarray, q_start: np.ndarray, what: str, extra: str = "") -> str:
        """Compare this file's targets and start with rnnik.scenarios.<scenario>(), if rnnik has it."""
        try:
            sc = getattr(self.rnnik.scenarios, scenario)()
            wp = np.asarray(sc.waypoints, dtype=float)
            q0 = np.asarray(sc.q0, dtype=float)
        except Exception as exc:
            return f"rnnik.scenarios.{scenario}() not usable ({type(exc).__name__}); using this file's"
        if wp.shape != targets.shape:
            return f"rnnik's {scenario} has {wp.shape} waypoints, this file {targets.shape}: using this file's"
        return (f"rnnik's {scenario} vs this file's: max {what} diff {np.max(np.abs(wp - targets)):.1e}, "
                f"q0 diff {np.max(np.abs(q0 - q_start)):.1e} rad (every library gets this file's{extra})")

    def fk(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(self.robot.fk(np.asarray(q, dtype=float)), dtype=float)


# --------------------------------------------------------------------------------------------------
# Measurement.
# --------------------------------------------------------------------------------------------------
@dataclass
class Result:
    solver: str
    workload: str
    version: str = ""
    n: int = 0
    times_s: list[float] = field(default_factory=list)
    pos_err: list[float] = field(default_factory=list)
    rot_err: list[float] = field(default_factory=list)
    limits_ok: list[bool] = field(default_factory=list)
    clearance: list[float] = field(default_factory=list)
    ok: list[bool] = field(default_factory=list)
    returned_none: int = 0
    max_speed_ratio: float | None = None
    note: str = ""
    batch_solves_per_s: float | None = None
    ratio: float | None = None

    def summary(self) -> dict[str, Any]:
        t = np.array(self.times_s) * 1e6
        out: dict[str, Any] = {
            "library": self.solver,
            "workload": self.workload,
            "version": self.version,
            "n": self.n,
            "success": int(sum(self.ok)),
            "success_rate": (sum(self.ok) / self.n) if self.n else None,
            "median_us": float(np.median(t)) if t.size else None,
            "p95_us": float(np.percentile(t, 95)) if t.size else None,
            "max_pos_err_m": _nanmax(self.pos_err),
            "max_rot_err_rad": _nanmax(self.rot_err) if self.rot_err else None,
            "outside_limits": int(sum(1 for ok, e in zip(self.limits_ok, self.pos_err) if not ok and not math.isnan(e))),
            "min_clearance_m": _nanmin(self.clearance) if self.clearance else None,
            "returned_none": self.returned_none,
            "max_speed_ratio": self.max_speed_ratio,
            "ratio_to_rnnik": self.ratio,
            "note": self.note,
        }
        if self.batch_solves_per_s is not None:
            out["batch_solves_per_s"] = self.batch_solves_per_s
        return out


def _nanmax(v: list[float]) -> float | None:
    """Max over the solutions returned (a library returning nothing is counted apart)."""
    a = np.array(v, dtype=float)
    return None if a.size == 0 or np.all(np.isnan(a)) else float(np.nanmax(a))


def _nanmin(v: list[float]) -> float | None:
    a = np.array(v, dtype=float)
    return None if a.size == 0 or np.all(np.isnan(a)) else float(np.nanmin(a))


def judge(res: Result, q: np.ndarray | None, target: np.ndarray, obstacle: bool, pose: np.ndarray | None = None) -> None:
    """Record errors and success of one returned configuration, with this file's own FK."""
    if q is None or q.shape != (DOF,) or not np.all(np.isfinite(q)):
        res.returned_none += 1
        res.pos_err.append(float("nan"))
        if pose is not None:
            res.rot_err.append(float("nan"))
        res.limits_ok.append(False)
        if obstacle or res.clearance is not None:
            res.clearance.append(float("nan"))
        res.ok.append(False)
        return
    t = fk_pose(q)
    e = float(np.linalg.norm(t[:3, 3] - target))
    lim = bool(np.all(q >= LOWER - LIMIT_SLACK) and np.all(q <= UPPER + LIMIT_SLACK))
    ok = e < POS_TOL and lim
    res.pos_err.append(e)
    res.limits_ok.append(lim)
    if pose is not None:
        r = rotation_angle(t[:3, :3], pose[:3, :3])
        res.rot_err.append(r)
        ok = ok and r < ROT_TOL
    c = min_clearance(q, OBSTACLE_CENTER, OBSTACLE_RADIUS)
    res.clearance.append(c)
    if obstacle:
        ok = ok and c >= SAFETY_MARGIN - CLEARANCE_SLACK
    res.ok.append(ok)


def speed_ratio(qs: list[np.ndarray | None], q_start: np.ndarray) -> float | None:
    """max over waypoints and joints of |dq| / (v_max dt): > 1 breaks the speed limits."""
    prev, worst = q_start, 0.0
    for q in qs:
        if q is None or not np.all(np.isfinite(q)):
            return None
        worst = max(worst, float(np.max(np.abs(q - prev) / (VMAX * DT))))
        prev = q
    return worst


def run_cold(peer: Peer, targets: np.ndarray, warmup: int, repeat: int = 1) -> Result:
    res = Result(peer.name, "cold", peer.version)
    for tgt in targets[:warmup]:
        peer.solve(tgt, Q_SEED)
    for rep in range(repeat):
        gc.collect()
        for tgt in targets:
            t0 = time.perf_counter()
            q = peer.solve(tgt, Q_SEED)
            res.times_s.append(time.perf_counter() - t0)
            if rep == 0:
                judge(res, q, tgt, obstacle=False)
    res.clearance = []
    res.n = len(targets)
    return res


def run_cold_pose(name: str, version: str, solve: Callable[[np.ndarray, np.ndarray], np.ndarray | None],
                  poses: np.ndarray, warmup: int, repeat: int = 1,
                  prepare: Callable[[np.ndarray], None] | None = None) -> Result:
    """Every pose solved cold from Q_SEED; ``prepare`` (untimed) runs before each solve."""
    res = Result(name, "cold_pose", version)
    for p in poses[:warmup]:
        if prepare is not None:
            prepare(p)
        solve(p, Q_SEED)
    for rep in range(repeat):
        gc.collect()
        for p in poses:
            if prepare is not None:
                prepare(p)
            t0 = time.perf_counter()
            q = solve(p, Q_SEED)
            res.times_s.append(time.perf_counter() - t0)
            if rep == 0:
                judge(res, q, p[:3, 3], obstacle=False, pose=p)
    res.clearance = []
    res.n = len(poses)
    return res


def run_track_pose(name: str, version: str, step: Callable[[np.ndarray, np.ndarray], np.ndarray | None],
                   poses: np.ndarray, warmup: int, repeat: int = 1,
                   prepare: Callable[[np.ndarray], None] | None = None) -> Result:
    """The pose circle: each pose solved from the previous solution (Q_POSE_START for the first);
    errors judged on the first pass against each waypoint's pose, times pooled over ``repeat``."""
    res = Result(name, "circle_pose", version)
    q = Q_POSE_START.copy()
    for p in poses[:warmup]:
        if prepare is not None:
            prepare(p)
        qn = step(p, q)
        q = qn if qn is not None else q
    for rep in range(repeat):
        gc.collect()
        q = Q_POSE_START.copy()
        qs: list[np.ndarray | None] = []
        for p in poses:
            if prepare is not None:
                prepare(p)
            t0 = time.perf_counter()
            qn = step(p, q)
            res.times_s.append(time.perf_counter() - t0)
            qs.append(qn)
            if qn is not None and np.all(np.isfinite(qn)):
                q = qn
        if rep == 0:
            for qn, p in zip(qs, poses):
                judge(res, qn, p[:3, 3], obstacle=False, pose=p)
            res.max_speed_ratio = speed_ratio(qs, Q_POSE_START)
    res.n = len(poses)
    return res


def run_track(name: str, version: str, step: Callable[[np.ndarray, np.ndarray], np.ndarray | None],
              waypoints: np.ndarray, obstacle: bool, workload: str, warmup: int,
              pose: np.ndarray | None = None, repeat: int = 1) -> Result:
    """Each waypoint solved from the previous solution; errors judged on the first pass, times
    pooled over ``repeat`` passes."""
    res = Result(name, workload, version)
    # warm-up: the first few waypoints, untimed
    q = Q_CIRCLE_START.copy()
    for wp in waypoints[:warmup]:
        qn = step(wp, q)
        q = qn if qn is not None else q
    for rep in range(repeat):
        gc.collect()
        q = Q_CIRCLE_START.copy()
        qs: list[np.ndarray | None] = []
        for wp in waypoints:
            t0 = time.perf_counter()
            qn = step(wp, q)
            res.times_s.append(time.perf_counter() - t0)
            qs.append(qn)
            if qn is not None and np.all(np.isfinite(qn)):
                q = qn
        if rep == 0:
            for qn, wp in zip(qs, waypoints):
                judge(res, qn, wp, obstacle=obstacle, pose=pose)
            res.max_speed_ratio = speed_ratio(qs, Q_CIRCLE_START)
    res.n = len(waypoints)
    return res


# --------------------------------------------------------------------------------------------------
# rnnik runs.
# --------------------------------------------------------------------------------------------------
def rnnik_results(side: RnnikSide, targets: np.ndarray, waypoints: np.ndarray, warmup: int,
                  repeat: int = 1, poses: np.ndarray | None = None,
                  pose_targets: np.ndarray | None = None) -> list[Result]:
    out: list[Result] = []

    def guarded(label: str, fn: Callable[[], list[Result]]) -> None:
        try:
            out.extend(fn())
        except Exception as exc:  # the API may be incomplete while it is being written
            print(f"  rnnik {label}: failed: {type(exc).__name__}: {exc}", file=sys.stderr)
            traceback.print_exc(limit=2, file=sys.stderr)

    def solve_q(solver: Any, target: np.ndarray, q0: np.ndarray) -> np.ndarray:
        return np.asarray(solver.solve(np.asarray(target, dtype=float), np.asarray(q0, dtype=float)).q, dtype=float)

    def cold() -> list[Result]:
        peer = Peer()
        peer.name, peer.version = "rnnik.solve", side.version
        peer.solve = lambda t, q0, obstacle=False: solve_q(side.solver, t, q0)  # type: ignore[method-assign]
        return [run_cold(peer, targets, warmup, repeat)]

    def batch() -> list[Result]:
        if not hasattr(side.solver, "solve_many"):
            print("  rnnik: Solver.solve_many not available, batch row skipped")
            return []
        q0s = np.tile(Q_SEED, (len(targets), 1))
        side.solver.solve_many(targets[:warmup], q0s[:warmup])
        walls = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            sols = side.solver.solve_many(targets, q0s)
            walls.append(time.perf_counter() - t0)
        wall = float(np.median(walls))
        res = Result("rnnik.solve_many", "cold", side.version,
                     note=f"one batch call; time = wall / n (median of {repeat} calls)")
        qs = _batch_q(sols, len(targets))
        for q, tgt in zip(qs, targets):
            judge(res, q, tgt, obstacle=False)
        res.clearance = []
        res.times_s = [wall / len(targets)] * len(targets)
        res.n = len(targets)
        res.batch_solves_per_s = len(targets) / wall
        return [res]

    def warm(obstacle: bool) -> list[Result]:
        solver = side.solver_obs if obstacle else side.solver
        wl = "track_obstacle" if obstacle else "track"
        return [run_track("rnnik.solve(warm)", side.version, lambda wp, q: solve_q(solver, wp, q),
                          waypoints, obstacle, wl, warmup, repeat=repeat)]

    def track(obstacle: bool) -> list[Result]:
        solver = side.solver_obs if obstacle else side.solver
        wl = "track_obstacle" if obstacle else "track"
        solver.track(waypoints, Q_CIRCLE_START, dt=DT)  # warm-up
        trajs, walls = [], []
        for _ in range(repeat):
            t0 = time.perf_counter()
            trajs.append(solver.track(waypoints, Q_CIRCLE_START, dt=DT))
            walls.append(time.perf_counter() - t0)
        traj, wall = trajs[0], float(np.median(walls))
        qs = np.asarray(traj.q, dtype=float)
        res = Result("rnnik.track", wl, side.version)
        for q, wp in zip(qs, waypoints):
            judge(res, q, wp, obstacle=obstacle)
        st = getattr(traj, "solve_time", None)
        if st is not None:
            res.times_s = [float(x) for t in trajs for x in np.asarray(t.solve_time)]
            res.note = f"times: traj.solve_time per waypoint; whole call {wall * 1e6 / len(waypoints):.1f} us/waypoint"
        else:
            res.times_s = [w / len(waypoints) for w in walls for _ in waypoints]
            res.note = "times: whole call / n"
        res.max_speed_ratio = speed_ratio(list(qs), Q_CIRCLE_START)
        conv = np.asarray(getattr(traj, "converged", []), dtype=bool)
        if conv.size:
            res.note += f"; rnnik says converged {int(conv.sum())}/{conv.size}"
        res.n = len(waypoints)
        return [res]

    def cold_pose() -> list[Result]:
        assert poses is not None
        solver = side.solver_pose_cold
        attempts: list[int] = []

        def solve(p: np.ndarray, q0: np.ndarray) -> np.ndarray:
            sol = solver.solve(p, q0)
            attempts.append(int(sol.attempts))
            return np.asarray(sol.q, dtype=float)

        res = run_cold_pose("rnnik.solve", side.version, solve, poses, warmup, repeat)
        a = np.array(attempts[warmup:warmup + len(poses)])
        res.note = (f"restarts={COLD_POSE_RESTARTS} (scrambled Halton starts), time includes them; attempts per "
                    f"solve: mean {a.mean():.2f}, max {a.max()}, {int((a > 1).sum())} solves restarted")
        return [res]

    def batch_pose() -> list[Result]:
        assert poses is not None
        solver = side.solver_pose_cold
        q0s = np.tile(Q_SEED, (len(poses), 1))
        solver.solve_many(poses[:warmup], q0s[:warmup])
        walls = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            sols = solver.solve_many(poses, q0s)
            walls.append(time.perf_counter() - t0)
        wall = float(np.median(walls))
        res = Result("rnnik.solve_many", "cold_pose", side.version,
                     note=f"one batch call, restarts={COLD_POSE_RESTARTS}; time = wall / n (median of {repeat} calls)")
        for q, p in zip(_batch_q(sols, len(poses)), poses):
            judge(res, q, p[:3, 3], obstacle=False, pose=p)
        res.clearance = []
        res.times_s = [wall / len(poses)] * len(poses)
        res.n = len(poses)
        res.batch_solves_per_s = len(poses) / wall
        return [res]

    def warm_pose() -> list[Result]:
        assert pose_targets is not None
        return [run_track_pose("rnnik.solve(warm)", side.version, lambda p, q: solve_q(side.solver, p, q),
                               pose_targets, warmup, repeat)]

    def track_pose() -> list[Result]:
        assert pose_targets is not None
        solver = side.solver
        solver.track(pose_targets, Q_POSE_START, dt=DT)  # warm-up
        trajs, walls = [], []
        for _ in range(repeat):
            t0 = time.perf_counter()
            trajs.append(solver.track(pose_targets, Q_POSE_START, dt=DT))
            walls.append(time.perf_counter() - t0)
        traj, wall = trajs[0], float(np.median(walls))
        qs = np.asarray(traj.q, dtype=float)
        res = Result("rnnik.track", "circle_pose", side.version)
        for q, p in zip(qs, pose_targets):
            judge(res, q, p[:3, 3], obstacle=False, pose=p)
        res.times_s = [float(x) for t in trajs for x in np.asarray(t.solve_time)]
        conv = np.asarray(traj.converged, dtype=bool)
        res.note = (f"times: traj.solve_time per waypoint; whole call {wall * 1e6 / len(pose_targets):.1f} us/waypoint"
                    f"; rnnik says converged {int(conv.sum())}/{conv.size}")
        res.max_speed_ratio = speed_ratio(list(qs), Q_POSE_START)
        res.n = len(pose_targets)
        return [res]

    guarded("cold solve", cold)
    guarded("solve_many", batch)
    guarded("warm solve (circle)", lambda: warm(False))
    guarded("track (circle)", lambda: track(False))
    guarded("warm solve (circle + obstacle)", lambda: warm(True))
    guarded("track (circle + obstacle)", lambda: track(True))
    if poses is not None:
        guarded("cold pose solve", cold_pose)
        guarded("solve_many (poses)", batch_pose)
    if pose_targets is not None:
        guarded("warm solve (pose circle)", warm_pose)
        guarded("track (pose circle)", track_pose)
    return out


def _batch_q(sols: Any, n: int) -> list[np.ndarray | None]:
    q = getattr(sols, "q", None)
    if q is not None:
        a = np.asarray(q, dtype=float)
        return [a[i] for i in range(n)]
    return [np.asarray(s.q, dtype=float) for s in sols]


# --------------------------------------------------------------------------------------------------
# Checks and reporting.
# --------------------------------------------------------------------------------------------------
def check_own_fk() -> None:
    for q, want in FK_CHECKS:
        got = fk_pos(q)
        if not np.allclose(got, want, atol=1e-6):
            raise SystemExit(f"own FK check failed at {np.degrees(q)} deg: {got} != {want}")


def check_fk(name: str, fk: Callable[[np.ndarray], np.ndarray]) -> str:
    """Check a library's FK against the check values of docs/method.md section 1 and this file's own FK."""
    worst_check = max(float(np.linalg.norm(fk(q) - want)) for q, want in FK_CHECKS)
    rng = np.random.default_rng(7)
    worst_own = max(float(np.linalg.norm(fk(q) - fk_pos(q))) for q in rng.uniform(LOWER, UPPER, (20, DOF)))
    ok = worst_check < 1e-6 and worst_own < 1e-9
    msg = f"FK {name}: check values err {worst_check:.1e} m, vs own FK (20 random) {worst_own:.1e} m: {'ok' if ok else 'MISMATCH'}"
    if not ok:
        raise RuntimeError(msg)
    return msg


def fmt(v: Any, spec: str) -> str:
    if v is None:
        return "-"
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    return format(v, spec)


def print_table(rows: list[dict[str, Any]]) -> None:
    hdr = (f"{'workload':<15} {'library':<19} {'success':>9} {'median us':>10} {'p95 us':>10} "
           f"{'max pos err':>11} {'min clear':>10} {'speed':>6} {'x rnnik':>8}")
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        succ = f"{r['success']}/{r['n']}"
        clear = r["min_clearance_m"]
        print(
            f"{r['workload']:<15} {r['library']:<19} {succ:>9} {fmt(r['median_us'], '.1f'):>10} "
            f"{fmt(r['p95_us'], '.1f'):>10} {fmt(r['max_pos_err_m'], '.1e'):>11} "
            f"{fmt(clear, '.5f'):>10} {fmt(r['max_speed_ratio'], '.2f'):>6} "
            f"{fmt(r['ratio_to_rnnik'], '.3g'):>8}"
        )
        extra = []
        if r.get("max_rot_err_rad") is not None:
            extra.append(f"max rot err {r['max_rot_err_rad']:.1e} rad")
        if r["returned_none"]:
            extra.append(f"{r['returned_none']} returned no solution")
        if r["outside_limits"]:
            extra.append(f"{r['outside_limits']} outside joint limits")
        if r.get("batch_solves_per_s") is not None:
            extra.append(f"{r['batch_solves_per_s']:.0f} solves/s")
        if r["note"]:
            extra.append(r["note"])
        if extra:
            print(f"{'':<15} {'':<19}   ({'; '.join(extra)})")


def pose_target_summary(results: list[Result]) -> dict[str, Any]:
    """The pose figures of merit, from one run: speed-ups of rnnik over the peers and success rates."""
    def med(r: Result) -> float:
        return float(np.median(r.times_s))

    def rate(r: Result) -> float:
        return sum(r.ok) / r.n if r.n else float("nan")

    by = {(r.solver, r.workload): r for r in results if r.times_s}
    out: dict[str, Any] = {"lines": ["Pose targets (one run; medians per call, success judged by this script):"]}
    lines = out["lines"]
    warm, track = by.get(("rnnik.solve(warm)", "circle_pose")), by.get(("rnnik.track", "circle_pose"))
    peers = [r for (name, wl), r in by.items() if wl == "circle_pose" and not name.startswith("rnnik")]
    if peers and (warm or track):
        fastest = min(peers, key=med)
        out["circle_pose_fastest_peer"] = fastest.solver
        out["circle_pose_fastest_peer_us"] = med(fastest) * 1e6
        lines.append(f"  pose circle: fastest full-pose peer {fastest.solver} {med(fastest) * 1e6:.1f} us/waypoint "
                     f"({sum(fastest.ok)}/{fastest.n} within tolerance)")
        for label, r in (("rnnik.track", track), ("rnnik.solve(warm)", warm)):
            if r is not None:
                ratio = med(fastest) / med(r)
                out[f"circle_pose_ratio_{label}"] = ratio
                lines.append(f"    {label}: {med(r) * 1e6:.2f} us/waypoint, {sum(r.ok)}/{r.n} within tolerance: "
                             f"{ratio:.1f}x faster (target >= 10x: {'met' if ratio >= 10 else 'MISSED'})")
    cold = by.get(("rnnik.solve", "cold_pose"))
    if cold is not None:
        out["cold_pose_rnnik_us"] = med(cold) * 1e6
        out["cold_pose_rnnik_success"] = rate(cold)
        ok_rate = rate(cold) >= 0.999
        lines.append(f"  cold poses: rnnik.solve (restarts={COLD_POSE_RESTARTS}) {med(cold) * 1e6:.1f} us, success "
                     f"{100 * rate(cold):.1f} % (target >= 99.9 %: {'met' if ok_rate else 'MISSED'})")
        for peer, need in (("trac_ik", 10.0), ("rtb.ik_LM", 5.0)):
            r = by.get((peer, "cold_pose"))
            if r is None:
                continue
            ratio = med(r) / med(cold)
            gap = 100 * (rate(r) - rate(cold))
            out[f"cold_pose_ratio_{peer}"] = ratio
            out[f"cold_pose_success_{peer}"] = rate(r)
            lines.append(f"    vs {peer}: {med(r) * 1e6:.1f} us, success {100 * rate(r):.1f} %: {ratio:.1f}x faster "
                         f"(target >= {need:g}x: {'met' if ratio >= need else 'MISSED'}); rnnik's success "
                         f"{gap:+.1f} points below theirs (allowed 0.1: {'met' if gap <= 0.1 else 'MISSED'})")
    return out


# --------------------------------------------------------------------------------------------------
# The workcell workload: rnnik.scenarios.workcell() (floor, table, shelf, pole, capsule links, base
# column, tool pointing down and free about its axis, self-collision), the same scene for each peer.
# --------------------------------------------------------------------------------------------------
WORKCELL_SEGMENT_LINK = {"upper_arm": 3, "forearm": 5, "hand": 7}  # rnnik segment -> URDF link
WORKCELL_SELF_PAIRS = [("upper_arm", "hand"), ("forearm", "base"), ("hand", "base")]  # as rnnik's pairs
WORKCELL_DETECTION = 0.2  # m: mink's collision_detection_distance
WORKCELL_INFLUENCE = 0.05  # m: Drake's influence_distance_offset
WORKCELL_AXIS_LEVER = 1.0  # m: Drake holds the point this far along the flange z axis
WORKCELL_SLAB_HALF = (5.0, 5.0, 0.5)  # m: half extents of the box Drake gets for a half-space


@dataclass
class WorkcellScene:
    """The workcell's data, read from rnnik.scenarios.workcell() and handed to every library."""

    positions: np.ndarray  # (N, 3) flange positions
    rotation: np.ndarray  # (3, 3) flange orientation of every waypoint (z down); its z axis is free
    q0: np.ndarray
    dt: float
    margin: float
    radii: dict[str, float]  # segment -> capsule radius
    base: tuple[np.ndarray, np.ndarray, float]  # base column end points and radius
    obstacles: list[dict[str, Any]]  # {"kind", "name", ...}: half-space, box, capsule
    scenario: Any  # the rnnik scenario itself (for rnnik and the independent clearance check)


def workcell_scene() -> WorkcellScene:
    """The workcell from rnnik's scenario data, turned into plain arrays for the peers."""
    import rnnik

    sc = rnnik.scenarios.workcell()
    wp = np.asarray(sc.waypoints, dtype=float)
    rots = wp[:, :3, :3]
    if not np.allclose(rots, rots[0], atol=1e-15):
        raise RuntimeError("workcell: the waypoints do not share one orientation")
    robot = sc.robot
    radii = dict(zip(robot.link_names, (float(r) for r in robot.link_radii)))
    if set(radii) != set(WORKCELL_SEGMENT_LINK):
        raise RuntimeError(f"workcell: unexpected link segments {list(radii)}")
    col = np.asarray(robot.base_column, dtype=float)
    obstacles: list[dict[str, Any]] = []
    for i, ob in enumerate(sc.obstacles):
        name = ob.name or f"obstacle{i}"
        if ob.kind == "half_space":
            obstacles.append({"kind": "halfspace", "name": name, "point": np.asarray(ob.point, dtype=float),
                              "normal": np.asarray(ob.normal, dtype=float)})
        elif ob.kind == "box":
            obstacles.append({"kind": "box", "name": name, "half_extents": np.asarray(ob.half_extents, dtype=float),
                              "pose": np.asarray(ob.pose, dtype=float)})
        elif ob.kind == "capsule":
            obstacles.append({"kind": "capsule", "name": name, "a": np.asarray(ob.a, dtype=float),
                              "b": np.asarray(ob.b, dtype=float), "radius": float(ob.radius)})
        else:
            raise RuntimeError(f"workcell: obstacle {name} is a {ob.kind}, which the peers' scenes do not build")
    return WorkcellScene(
        positions=wp[:, :3, 3].copy(), rotation=rots[0].copy(), q0=np.asarray(sc.q0, dtype=float),
        dt=float(sc.dt), margin=float(sc.safety_margin), radii=radii,
        base=(col[0], col[1], float(robot.base_radius)), obstacles=obstacles, scenario=sc,
    )


def frame_with_z(z: np.ndarray) -> np.ndarray:
    """A rotation whose z axis is the unit vector along ``z``."""
    z = z / np.linalg.norm(z)
    x = np.cross([0.0, 1.0, 0.0], z) if abs(z[1]) < 0.9 else np.cross([1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def quat_wxyz(r: np.ndarray) -> list[float]:
    x, y, z, w = quat_xyzw(r)
    return [w, x, y, z]


class WorkcellChecker:
    """Clearances of returned joints, measured with a separate rnnik Solver on the same scene
    (``Solver.clearances``: exact link-obstacle and link-link distances, nothing solved)."""

    def __init__(self, scene: WorkcellScene) -> None:
        import rnnik

        sc = scene.scenario
        self.solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles, orientation_weights=sc.orientation_weights,
                                   self_collision=True, self_margin=sc.safety_margin, safety_margin=sc.safety_margin)
        self.pairs = list(self.solver.pairs)
        self.n_obstacle_pairs = len(self.pairs) - len(WORKCELL_SELF_PAIRS)
        got_self = [tuple(p) for p in self.pairs[self.n_obstacle_pairs:]]
        if got_self != WORKCELL_SELF_PAIRS:
            raise RuntimeError(f"workcell: rnnik's self pairs are {got_self}, the peers' scenes use {WORKCELL_SELF_PAIRS}")

    def clearances(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(self.solver.clearances(np.asarray(q, dtype=float)), dtype=float)


def segment_segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> float:
    """Distance between the segments p1-q1 and p2-q2 (closed form, clamped parameters)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = float(d1 @ d1), float(d2 @ d2), float(d2 @ r)
    c, b = float(d1 @ r), float(d1 @ d2)
    denom = a * e - b * b
    s = min(max((b * f - c * e) / denom, 0.0), 1.0) if denom > 1e-18 * a * e and a > 0 else 0.0
    t = (b * s + f) / e if e > 0 else 0.0
    if t < 0.0:
        t, s = 0.0, (min(max(-c / a, 0.0), 1.0) if a > 0 else 0.0)
    elif t > 1.0:
        t, s = 1.0, (min(max((b - c) / a, 0.0), 1.0) if a > 0 else 0.0)
    return float(np.linalg.norm(p1 + s * d1 - (p2 + t * d2)))


def own_workcell_clearances(q: np.ndarray, scene: WorkcellScene) -> dict[str, float]:
    """This file's own clearances (own FK, closed forms) of the pairs it can compute without a
    geometry library: each link against the floor (half-space) and the pole (capsule), and the
    three self pairs; keyed as ``link-other``. Boxes are left to the rnnik check."""
    pts = link_points(q)  # shoulder, elbow, wrist, flange
    segs = {"upper_arm": (pts[0], pts[1]), "forearm": (pts[1], pts[2]), "hand": (pts[2], pts[3]),
            "base": (scene.base[0], scene.base[1])}
    rad = dict(scene.radii, base=scene.base[2])
    out: dict[str, float] = {}
    for ob in scene.obstacles:
        for link in WORKCELL_SEGMENT_LINK:
            a, b = segs[link]
            if ob["kind"] == "halfspace":
                n = ob["normal"] / np.linalg.norm(ob["normal"])
                out[f"{link}-{ob['name']}"] = float(min((a - ob["point"]) @ n, (b - ob["point"]) @ n)) - rad[link]
            elif ob["kind"] == "capsule":
                out[f"{link}-{ob['name']}"] = segment_segment_distance(a, b, ob["a"], ob["b"]) - rad[link] - ob["radius"]
    for x, y in WORKCELL_SELF_PAIRS:
        out[f"{x}-{y}"] = segment_segment_distance(*segs[x], *segs[y]) - rad[x] - rad[y]
    return out


def tool_axis_angle(q: np.ndarray, rotation: np.ndarray) -> float:
    """Angle between the flange z axis (own FK) and the target's z axis, rad (atan2 form)."""
    z = fk_pose(q)[:3, 2]
    zt = rotation[:, 2]
    return float(math.atan2(np.linalg.norm(np.cross(z, zt)), float(z @ zt)))


def judge_workcell(res: Result, q: np.ndarray | None, target: np.ndarray, scene: WorkcellScene,
                   checker: WorkcellChecker, worst: dict[str, float]) -> None:
    """Position error and tool-axis angle (own FK), joint limits, and the clearance of every
    link-obstacle and link-link pair (checker); success needs all within tolerance."""
    if q is None or q.shape != (DOF,) or not np.all(np.isfinite(q)):
        res.returned_none += 1
        res.pos_err.append(float("nan"))
        res.rot_err.append(float("nan"))
        res.limits_ok.append(False)
        res.clearance.append(float("nan"))
        res.ok.append(False)
        return
    e = float(np.linalg.norm(fk_pos(q) - target))
    r = tool_axis_angle(q, scene.rotation)
    lim = bool(np.all(q >= LOWER - LIMIT_SLACK) and np.all(q <= UPPER + LIMIT_SLACK))
    c = checker.clearances(q)
    own = own_workcell_clearances(q, scene)
    for name, v in zip(checker.pairs, c):
        key = f"{name[0]}-{name[1]}"
        worst[key] = min(worst.get(key, math.inf), float(v))
        if key in own:
            worst["own check |diff|"] = max(worst.get("own check |diff|", 0.0), abs(own[key] - float(v)))
    cmin = float(np.min(c))
    res.pos_err.append(e)
    res.rot_err.append(r)
    res.limits_ok.append(lim)
    res.clearance.append(cmin)
    res.ok.append(e < POS_TOL and r < ROT_TOL and lim and cmin >= scene.margin - CLEARANCE_SLACK)


def workcell_note(res: Result, scene: WorkcellScene, worst: dict[str, float], extra: str = "") -> None:
    """Clearance violations (waypoints with some pair below the margin) and the tightest pairs."""
    c = np.array(res.clearance, dtype=float)
    viol = int(np.sum(~(c >= scene.margin - CLEARANCE_SLACK)))
    diff = worst.pop("own check |diff|", None)
    tight = sorted(worst.items(), key=lambda kv: kv[1])[:2]
    if diff is not None:
        worst["own check |diff|"] = diff
    parts = [f"{viol} waypoints with a clearance violation (< {scene.margin} m, independent check)",
             "tightest: " + ", ".join(f"{k} {v:.5f} m" for k, v in tight)]
    if diff is not None:
        parts.append(f"own closed forms (floor, pole, self pairs) agree to {diff:.1e} m")
    if extra:
        parts.insert(0, extra)
    res.note = "; ".join(parts)
    res.workcell_violations = viol  # type: ignore[attr-defined]


def run_workcell(name: str, version: str, step: Callable[[np.ndarray, np.ndarray], np.ndarray | None],
                 scene: WorkcellScene, checker: WorkcellChecker, warmup: int, repeat: int = 1) -> Result:
    """Each waypoint solved from the previous solution, the first from the scenario's q0; judged on
    the first pass, times pooled over ``repeat`` passes."""
    res = Result(name, "workcell", version)
    q = scene.q0.copy()
    for wp in scene.positions[:warmup]:
        qn = step(wp, q)
        q = qn if qn is not None and np.all(np.isfinite(qn)) else q
    qs: list[np.ndarray | None] = []
    for rep in range(repeat):
        gc.collect()
        q = scene.q0.copy()
        pass_qs: list[np.ndarray | None] = []
        for wp in scene.positions:
            t0 = time.perf_counter()
            qn = step(wp, q)
            res.times_s.append(time.perf_counter() - t0)
            pass_qs.append(qn)
            if qn is not None and np.all(np.isfinite(qn)):
                q = qn
        if rep == 0:
            qs = pass_qs
    worst: dict[str, float] = {}
    for qn, wp in zip(qs, scene.positions):
        judge_workcell(res, qn, wp, scene, checker, worst)
    res.max_speed_ratio = speed_ratio(qs, scene.q0)
    res.n = len(scene.positions)
    workcell_note(res, scene, worst)
    return res


def rnnik_workcell(scene: WorkcellScene, checker: WorkcellChecker, version: str, warmup: int,
                   repeat: int) -> tuple[list[Result], dict[str, Any]]:
    """rnnik on the workcell: ``track`` (its own solve time per waypoint) and warm ``solve``."""
    import rnnik

    sc = scene.scenario
    solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles, orientation_weights=sc.orientation_weights,
                          self_collision=True, self_margin=sc.safety_margin)
    poses = np.asarray(sc.waypoints, dtype=float)
    by_pos = {tuple(p[:3, 3]): p for p in poses}
    out: list[Result] = []

    def warm_step(wp: np.ndarray, q: np.ndarray) -> np.ndarray:
        return np.asarray(solver.solve(by_pos[tuple(wp)], q).q, dtype=float)

    out.append(run_workcell("rnnik.solve(warm)", version, warm_step, scene, checker, warmup, repeat))

    solver.track(sc.waypoints, sc.q0, dt=sc.dt)  # warm-up
    trajs, walls = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        trajs.append(solver.track(sc.waypoints, sc.q0, dt=sc.dt))
        walls.append(time.perf_counter() - t0)
    traj, wall = trajs[0], float(np.median(walls))
    qs = np.asarray(traj.q, dtype=float)
    res = Result("rnnik.track", "workcell", version)
    worst: dict[str, float] = {}
    for q, wp in zip(qs, scene.positions):
        judge_workcell(res, q, wp, scene, checker, worst)
    res.times_s = [float(x) for t in trajs for x in np.asarray(t.solve_time)]
    res.max_speed_ratio = speed_ratio(list(qs), scene.q0)
    res.n = len(scene.positions)
    conv = np.asarray(traj.converged, dtype=bool)
    workcell_note(res, scene, worst, extra=(
        f"times: traj.solve_time per waypoint; whole call {wall * 1e6 / len(qs):.1f} us/waypoint; "
        f"rnnik says converged {int(conv.sum())}/{conv.size}, its min clearance "
        f"{float(np.min(traj.min_clearance)):.5f} m, min self clearance {float(np.min(traj.min_self_clearance)):.5f} m"))
    res.whole_call_us = wall * 1e6 / len(qs)  # type: ignore[attr-defined]
    out.append(res)
    settings = {
        "solver": "rnnik.Solver(robot, obstacles, orientation_weights=(1, 1, 0), self_collision=True, "
        "self_margin=0.01), otherwise the defaults (safety_margin 0.01 m)",
        "track": f"track(waypoints, q0, dt={sc.dt})",
        "solve(warm)": "solve(pose, previous q) per waypoint",
    }
    return out, settings


class MinkWorkcell:
    """mink on the workcell: MuJoCo capsule geoms for the links (the scenario's radii) and the base
    column, a plane, boxes and a capsule for the obstacles, a CollisionAvoidanceLimit over every
    link-obstacle pair and rnnik's three self pairs at the margin; a FrameTask with orientation
    cost (1, 1, 0) (mink's orientation error is a twist in the local frame, so cost 0 on its z
    component leaves the tool free about its axis)."""

    name = "mink"

    def __init__(self, urdf: str, scene: WorkcellScene) -> None:
        import mink
        import mujoco

        self.mink, self.scene = mink, scene
        self.version = f"mink {_dist_version('mink')}, mujoco {mujoco.__version__}"
        spec = mujoco.MjSpec.from_string(urdf)
        lengths = {3: DH_D[2], 5: DH_D[4], 7: DH_D[6]}
        geom = {}
        for seg, k in WORKCELL_SEGMENT_LINK.items():
            geom[seg] = f"capsule{k}"
            spec.body(f"link{k}").add_geom(
                name=geom[seg], type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0, 0, 0, float(lengths[k])],
                size=[scene.radii[seg], 0, 0], contype=1, conaffinity=1)
        spec.body("link7").add_site(name="flange", pos=[0.0, 0.0, float(DH_D[6])])
        a, b, r = scene.base
        geom["base"] = "base_column"
        spec.worldbody.add_geom(name="base_column", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                                fromto=[*a.tolist(), *b.tolist()], size=[r, 0, 0], contype=1, conaffinity=1)
        obstacle_names = []
        for ob in scene.obstacles:
            name = f"ob_{ob['name']}"
            obstacle_names.append(name)
            if ob["kind"] == "halfspace":
                spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_PLANE, pos=ob["point"].tolist(),
                                        quat=quat_wxyz(frame_with_z(ob["normal"])), size=[0, 0, 1],
                                        contype=1, conaffinity=1)
            elif ob["kind"] == "box":
                spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=ob["pose"][:3, 3].tolist(),
                                        quat=quat_wxyz(ob["pose"][:3, :3]), size=ob["half_extents"].tolist(),
                                        contype=1, conaffinity=1)
            else:
                spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                                        fromto=[*ob["a"].tolist(), *ob["b"].tolist()], size=[ob["radius"], 0, 0],
                                        contype=1, conaffinity=1)
        self.model = spec.compile()
        self.cfg = mink.Configuration(self.model)
        links = [geom[s] for s in WORKCELL_SEGMENT_LINK]
        pairs = [(links, obstacle_names)] + [([geom[x]], [geom[y]]) for x, y in WORKCELL_SELF_PAIRS]
        self.limits = [
            mink.ConfigurationLimit(self.model),
            mink.CollisionAvoidanceLimit(self.model, geom_pairs=pairs, minimum_distance_from_collisions=scene.margin,
                                         collision_detection_distance=WORKCELL_DETECTION),
        ]
        self.task = mink.FrameTask("flange", "site", position_cost=1.0, orientation_cost=[1.0, 1.0, 0.0], gain=1.0)
        self.max_iter, self.eps, self.dt, self.solver = 200, 1e-9, 1.0, "daqp"
        self.sid = self.model.site("flange").id
        # Whether the last solve of each target met its stop test (False: QP failure or iteration cap).
        self.reported: dict[tuple[float, ...], bool] = {}
        self.settings = {
            "task": "FrameTask(site 'flange', position_cost=1, orientation_cost=(1, 1, 0), gain=1): the "
            "orientation error is a local-frame twist, zero cost on its z component frees the tool axis",
            "limits": "ConfigurationLimit(gain=0.95), CollisionAvoidanceLimit(gain=0.85, "
            f"minimum_distance_from_collisions={scene.margin}, collision_detection_distance={WORKCELL_DETECTION})",
            "geometry": "capsule geoms with the scenario's radii on link3/link5/link7 and the base column; "
            "obstacles as MuJoCo plane (floor), box (table, shelf), capsule (pole)",
            "pairs": "every link capsule x every obstacle, plus upper_arm-hand, forearm-base column, hand-base column",
            "qp solver": self.solver, "damping": 1e-12, "dt": self.dt, "max_iter": self.max_iter,
            "stop": "|position error| < 1e-9 m and tool-axis angle < 1e-9 rad",
        }

    def fk(self, q: np.ndarray) -> np.ndarray:
        self.cfg.update(q)
        return self.cfg.get_transform_frame_to_world("flange", "site").translation().copy()

    def solve(self, target: np.ndarray, q0: np.ndarray) -> np.ndarray:
        mink, cfg = self.mink, self.cfg
        self.reported.pop(tuple(target), None)
        cfg.update(np.asarray(q0, dtype=float))
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = self.scene.rotation, target
        self.task.set_target(mink.SE3.from_matrix(pose))
        data, zt = cfg.data, self.scene.rotation[:, 2]
        for _ in range(self.max_iter):
            err = data.site_xpos[self.sid] - target
            z = data.site_xmat[self.sid].reshape(3, 3)[:, 2]
            ang = math.atan2(float(np.linalg.norm(np.cross(z, zt))), float(z @ zt))
            if math.sqrt(float(err @ err)) < self.eps and ang < self.eps:
                break
            try:
                vel = mink.solve_ik(cfg, [self.task], self.dt, self.solver, damping=1e-12, limits=self.limits)
            except mink.NoSolutionFound:
                self.reported[tuple(target)] = False
                break  # judged from the q reached
            cfg.integrate_inplace(vel, self.dt)
        else:
            self.reported[tuple(target)] = False  # iteration cap
            return cfg.q.copy()
        self.reported.setdefault(tuple(target), True)
        return cfg.q.copy()


class DrakeWorkcell:
    """Drake on the workcell: InverseKinematics with the position fixed, the flange z axis along the
    target's (a point on it held in place: z free), and a minimum-distance constraint over
    every link-obstacle pair and rnnik's three self pairs (the others filtered), SNOPT."""

    name = "drake.IK"

    def __init__(self, urdf: str, scene: WorkcellScene) -> None:
        import pydrake
        from pydrake.geometry import Box, Capsule, CollisionFilterDeclaration, GeometrySet
        from pydrake.math import RigidTransform, RotationMatrix
        from pydrake.multibody.inverse_kinematics import InverseKinematics
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
        from pydrake.solvers import SnoptSolver, SolverOptions
        from pydrake.systems.framework import DiagramBuilder

        self.scene = scene
        self.version = _dist_version("drake") or getattr(pydrake, "__version__", "?")
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        Parser(plant).AddModelsFromString(urdf, "urdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link"))
        friction = CoulombFriction(0.9, 0.5)

        def capsule_pose(a: np.ndarray, b: np.ndarray) -> Any:
            return RigidTransform(RotationMatrix(frame_with_z(b - a)), (a + b) / 2)

        a, b, r = scene.base
        base_id = plant.RegisterCollisionGeometry(plant.world_body(), capsule_pose(a, b),
                                                  Capsule(r, float(np.linalg.norm(b - a))), "base_column", friction)
        for ob in scene.obstacles:
            if ob["kind"] == "halfspace":
                # Drake has no capsule-half-space signed distance: a slab whose top face is the plane,
                # far wider than the arm's reach, stands in for it.
                n = ob["normal"] / np.linalg.norm(ob["normal"])
                shape = Box(2 * WORKCELL_SLAB_HALF[0], 2 * WORKCELL_SLAB_HALF[1], 2 * WORKCELL_SLAB_HALF[2])
                pose = RigidTransform(RotationMatrix(frame_with_z(n)), ob["point"] - WORKCELL_SLAB_HALF[2] * n)
            elif ob["kind"] == "box":
                shape = Box(*(2 * ob["half_extents"]).tolist())
                pose = RigidTransform(RotationMatrix(ob["pose"][:3, :3].copy()), ob["pose"][:3, 3].copy())
            else:
                shape = Capsule(ob["radius"], float(np.linalg.norm(ob["b"] - ob["a"])))
                pose = capsule_pose(ob["a"], ob["b"])
            plant.RegisterCollisionGeometry(plant.world_body(), pose, shape, f"ob_{ob['name']}", friction)
        plant.Finalize()
        ids = {}
        for seg, k in WORKCELL_SEGMENT_LINK.items():
            (ids[seg],) = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(f"link{k}"))
        ids["base"] = base_id
        # Only rnnik's self pairs stay: the adjacent link pairs (they share a joint) are filtered.
        mgr = scene_graph.collision_filter_manager()
        for x, y in (("upper_arm", "forearm"), ("forearm", "hand"), ("upper_arm", "base")):
            mgr.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(ids[x]), GeometrySet(ids[y])))
        self.diagram = builder.Build()
        self.plant = plant
        self.flange = plant.GetFrameByName("flange")
        self.world = plant.world_frame()
        self.ctx = self.diagram.CreateDefaultContext()
        pctx = plant.GetMyMutableContextFromRoot(self.ctx)
        self.ik = InverseKinematics(plant, pctx, with_joint_limits=True)
        self.pos = self.ik.AddPositionConstraint(self.flange, np.zeros(3), self.world, np.zeros(3), np.zeros(3)).evaluator()
        # The tool axis: the point 1 m along the flange z axis held at target + z_target (lower = upper).
        # Its error is linear in the angle, unlike the cosine of AngleBetweenVectorsConstraint, and it
        # leaves the flange free about its z axis.
        self.axis = self.ik.AddPositionConstraint(self.flange, np.array([0.0, 0.0, WORKCELL_AXIS_LEVER]), self.world,
                                                  np.zeros(3), np.zeros(3)).evaluator()
        self.ik.AddMinimumDistanceLowerBoundConstraint(scene.margin, WORKCELL_INFLUENCE)
        self.snopt = SnoptSolver()
        self.opts = SolverOptions()
        sid = SnoptSolver.id()
        self.feasibility = 1e-10
        self.opts.SetOption(sid, "Major feasibility tolerance", self.feasibility)
        self.opts.SetOption(sid, "Major optimality tolerance", 1e-9)
        self.opts.SetOption(sid, "Major iterations limit", 500)
        self.fk_ctx = plant.CreateDefaultContext()
        self.reported: dict[tuple[float, ...], bool] = {}  # the library's own success flag, last solve per target
        self.settings = {
            "solver": "SNOPT (drake's bundled)",
            "Major feasibility tolerance": self.feasibility,
            "Major optimality tolerance": 1e-9,
            "Major iterations limit": 500,
            "cost": "none (feasibility problem)",
            "constraints": "joint limits; PositionConstraint lower = upper = target; "
            f"a second PositionConstraint holding the point (0, 0, {WORKCELL_AXIS_LEVER}) of the flange frame at "
            f"target + {WORKCELL_AXIS_LEVER} z_target (the tool axis, linear in its angle; z free); "
            f"AddMinimumDistanceLowerBoundConstraint(bound={scene.margin}, influence_distance_offset="
            f"{WORKCELL_INFLUENCE})",
            "geometry": "drake:capsule with the scenario's radii on link3/link5/link7, base column capsule, "
            f"the floor as a Box of half extents {WORKCELL_SLAB_HALF} whose top face is the plane (Drake has no "
            "capsule-HalfSpace distance), Box (table, shelf), Capsule (pole) on the world body; adjacent link pairs "
            "filtered, so the pairs are rnnik's",
            "reuse": "one program, built once; per solve only the target bounds and the initial guess change",
        }

    def fk(self, q: np.ndarray) -> np.ndarray:
        self.plant.SetPositions(self.fk_ctx, q)
        return np.asarray(self.plant.CalcRelativeTransform(self.fk_ctx, self.world, self.flange).translation())

    def solve(self, target: np.ndarray, q0: np.ndarray) -> np.ndarray:
        self.pos.set_bounds(target, target)
        tip = target + WORKCELL_AXIS_LEVER * self.scene.rotation[:, 2]
        self.axis.set_bounds(tip, tip)
        result = self.snopt.Solve(self.ik.prog(), q0, self.opts)
        self.reported[tuple(target)] = bool(result.is_success())
        return np.asarray(result.GetSolution(self.ik.q()), dtype=float)


def workcell_target_summary(results: list[Result]) -> dict[str, Any]:
    """rnnik's speed-up per waypoint over mink and Drake on the workcell, and its violations."""
    rows = {r.solver: r for r in results if r.workload == "workcell"}
    lines, out = [], {}
    for via in ("rnnik.track", "rnnik.solve(warm)"):
        own = rows.get(via)
        if own is None or not own.times_s:
            continue
        med = float(np.median(own.times_s))
        viol = getattr(own, "workcell_violations", None)
        out[via] = {"median_us": med * 1e6, "violations": viol, "success": int(sum(own.ok)), "n": own.n}
        lines.append(f"workcell {via}: {med * 1e6:.1f} us per waypoint, {int(sum(own.ok))}/{own.n} success, "
                     f"{viol} clearance violations (target 0): {'met' if viol == 0 else 'MISSED'}")
        for peer in ("mink", "drake.IK"):
            pr = rows.get(peer)
            if pr is None or not pr.times_s:
                continue
            x = float(np.median(pr.times_s)) / med
            out[via][peer] = x
            lines.append(f"  vs {peer}: {x:.1f}x faster per waypoint (target >= 10x): "
                         f"{'met' if x >= 10 else 'MISSED'}")
    return {"lines": lines, **out}


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "?"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small run: 50 cold targets")
    ap.add_argument("--targets", type=int, default=None, help="number of cold targets (default 500, 50 with --quick)")
    ap.add_argument("--json", metavar="PATH", help="write machine-readable results to PATH")
    ap.add_argument("--only", default="", help="comma-separated subset of: rnnik,rtb,pinocchio,mink,drake,tracik")
    ap.add_argument("--warmup", type=int, default=5, help="untimed warm-up solves before each timed loop")
    ap.add_argument("--workcell-only", action="store_true",
                    help="run only the workcell workload (rnnik, mink, Drake)")
    ap.add_argument("--no-workcell", action="store_true", help="leave out the workcell workload")
    ap.add_argument("--repeat", type=int, default=None,
                    help="timed passes over each workload, times pooled (default 3, 1 with --quick)")
    args = ap.parse_args(argv)

    n_cold = args.targets or (50 if args.quick else 500)
    repeat = max(1, args.repeat or (1 if args.quick else 3))
    only = {s.strip() for s in args.only.split(",") if s.strip()}
    want = lambda key: not only or key in only  # noqa: E731

    check_own_fk()
    _, poses = cold_targets(n_cold)
    targets = poses[:, :3, 3].copy()
    waypoints = circle_waypoints()
    pose_targets = pose_circle_targets()
    print(f"rnnik peer comparison: {n_cold} cold targets (numpy seed {COLD_SEED}), circle {len(waypoints)} waypoints,"
          f" {repeat} timed pass(es) per workload after {args.warmup} warm-up solves")
    print(f"machine: {os.cpu_count()} cpus, {cpu_model()}, Python {platform.python_version()}, numpy {np.__version__}")
    print(f"success: |position error| < {POS_TOL:g} m and within joint limits (+{LIMIT_SLACK:g} rad)"
          f"; obstacle workload also clearance >= {SAFETY_MARGIN} - {CLEARANCE_SLACK:g} m (own numpy check)")
    if not args.no_workcell:
        print(f"workcell: also tool-axis angle < {ROT_TOL:g} rad and every pair's clearance >= 0.01 - "
              f"{CLEARANCE_SLACK:g} m (a separate rnnik Solver.clearances, and own closed forms where they exist)")

    # The URDFs are written to a temporary directory (removed at exit) and read back from there.
    tmpdir = tempfile.TemporaryDirectory(prefix="rnnik-peers-")
    urdf_files = {}
    for variant, collision in (("plain", None), ("drake", "drake")):
        path = os.path.join(tmpdir.name, f"pa10_{variant}.urdf")
        with open(path, "w") as f:
            f.write(pa10_urdf(collision=collision))
        urdf_files[variant] = path

    def read(variant: str) -> str:
        with open(urdf_files[variant]) as f:
            return f.read()

    urdf = read("plain")

    results: list[Result] = []
    status: dict[str, str] = {}
    settings: dict[str, Any] = {}

    # ---- the workcell (rnnik's scenario data, the same shapes for mink and Drake)
    workcell_summary: dict[str, Any] | None = None
    if not args.no_workcell:
        try:
            scene = workcell_scene()
            checker = WorkcellChecker(scene)
        except Exception as exc:
            status["workcell"] = f"not run: the scene comes from rnnik.scenarios.workcell(): {type(exc).__name__}: {exc}"
            print(f"workcell: {status['workcell']}")
        else:
            print(f"workcell: {len(scene.positions)} waypoints, {len(scene.obstacles)} obstacles "
                  f"({', '.join(o['kind'] + ' ' + o['name'] for o in scene.obstacles)}), link radii "
                  f"{scene.radii}, base column r={scene.base[2]}, margin {scene.margin} m, "
                  f"{len(checker.pairs)} pairs checked with a separate rnnik Solver.clearances")
            radii = {WORKCELL_SEGMENT_LINK[s_]: r_ for s_, r_ in scene.radii.items()}
            wc_makers: list[tuple[str, Callable[[], Any]]] = [
                ("mink", lambda: MinkWorkcell(urdf, scene)),
                ("drake", lambda: DrakeWorkcell(pa10_urdf(collision="drake", radii=radii), scene)),
            ]
            if want("rnnik"):
                try:
                    rows_, settings["rnnik workcell"] = rnnik_workcell(scene, checker, _dist_version("rnnik"),
                                                                       args.warmup, repeat)
                    results.extend(rows_)
                except Exception as exc:
                    status["rnnik workcell"] = f"failed: {type(exc).__name__}: {exc}"
                    traceback.print_exc()
            for key, make in wc_makers:
                if not want(key):
                    continue
                try:
                    wpeer = make()
                    print(check_fk(wpeer.name + " (workcell)", wpeer.fk))
                    print(f"running {wpeer.name} on the workcell ...", flush=True)
                    results.append(run_workcell(wpeer.name, wpeer.version, wpeer.solve, scene, checker,
                                                args.warmup, repeat))
                    own = [wpeer.reported.get(tuple(p_), False) for p_ in scene.positions]
                    results[-1].note += (f"; the library's own success flag: {sum(own)}/{len(own)}"
                                         if key == "drake" else f"; stop test met: {sum(own)}/{len(own)}")
                    settings[f"{wpeer.name} workcell"] = wpeer.settings
                    status[f"{key} workcell"] = f"ok ({wpeer.version})"
                except Exception as exc:
                    status[f"{key} workcell"] = f"failed: {type(exc).__name__}: {exc}"
                    traceback.print_exc()
            workcell_summary = workcell_target_summary(results)

    # ---- rnnik
    if want("rnnik") and not args.workcell_only:
        try:
            side = RnnikSide()
        except Exception as exc:
            status["rnnik"] = f"not importable/usable: {type(exc).__name__}: {exc}"
            print(f"rnnik: {status['rnnik']} -- measuring the peers only")
        else:
            try:
                print(check_fk("rnnik", side.fk))
            except Exception as exc:
                print(f"rnnik: FK check: {exc}")
            print(side.scenario_note("paper_circle", waypoints, Q_CIRCLE_START, "waypoint (m)"))
            print(side.scenario_note("paper_circle_pose", pose_targets, Q_POSE_START, "pose entry",
                                     ", without the sphere"))
            status["rnnik"] = f"ok ({side.version})"
            settings["rnnik"] = side.settings
            results.extend(rnnik_results(side, targets, waypoints, args.warmup, repeat, poses=poses,
                                         pose_targets=pose_targets))

    # ---- peers
    factories: list[tuple[str, Callable[[], Peer]]] = [
        ("rtb", RtbPeer),
        ("pinocchio", lambda: PinocchioPeer(urdf)),
        ("mink", lambda: MinkPeer(urdf)),
        ("drake", lambda: DrakePeer(read("drake"))),
        ("tracik", lambda: TracIkPeer(urdf)),
    ]
    for key, make in factories:
        if not want(key) or args.workcell_only:
            continue
        try:
            peer = make()
            print(check_fk(peer.name, peer.fk))
        except Exception as exc:
            status[key] = f"unavailable: {type(exc).__name__}: {exc}"
            print(f"{key}: {status[key]}")
            continue
        status[key] = f"ok ({peer.version})"
        settings[peer.name] = peer.settings
        print(f"running {peer.name} ({peer.version}) ...", flush=True)
        try:
            if isinstance(peer, TracIkPeer):
                results.append(run_cold_pose(peer.name, peer.version, lambda p, q0: peer.solve_pose(p, q0, cold=True),
                                             poses, args.warmup, repeat, prepare=peer.prepare_pose))
                results[-1].note = "TRAC-IK's own random restarts within its time budget"
                results.append(run_track_pose(peer.name, peer.version, lambda p, q: peer.solve_pose(p, q),
                                              pose_targets, args.warmup, repeat, prepare=peer.prepare_pose))
                rot0 = fk_pose(Q_CIRCLE_START)[:3, :3]
                quat0 = quat_xyzw(rot0)
                pose0 = np.eye(4)
                pose0[:3, :3] = rot0
                r = run_track(peer.name, peer.version, lambda wp, q: peer.solve_pose_q(wp, quat0, q),  # type: ignore[attr-defined]
                              waypoints, False, "track_pose", args.warmup, pose=pose0, repeat=repeat)
                r.note = "full pose: orientation of FK(q_start) held along the circle, different work"
                results.append(r)
                continue
            results.append(run_cold(peer, targets, args.warmup, repeat))
            results.append(run_track(peer.name, peer.version, lambda wp, q: peer.solve(wp, q), waypoints,
                                     False, "track", args.warmup, repeat=repeat))
            if peer.avoids_obstacles:
                results.append(run_track(peer.name, peer.version, lambda wp, q: peer.solve(wp, q, obstacle=True),
                                         waypoints, True, "track_obstacle", args.warmup, repeat=repeat))
            results.append(run_cold_pose(peer.name, peer.version, lambda p, q0: peer.solve_pose(p, q0, cold=True),
                                         poses, args.warmup, repeat, prepare=peer.prepare_pose))
            if isinstance(peer, RtbPeer):
                results[-1].note = f"RTB's own random restarts: slimit={RTB_COLD_SLIMIT}"
            else:
                results[-1].note = "one local search from the seed (no restarts in the library)"
            results.append(run_track_pose(peer.name, peer.version, lambda p, q: peer.solve_pose(p, q),
                                          pose_targets, args.warmup, repeat, prepare=peer.prepare_pose))
        except Exception as exc:
            status[key] += f"; run failed: {type(exc).__name__}: {exc}"
            traceback.print_exc()

    # ---- ratios to rnnik (per-call perf_counter rows: cold -> rnnik.solve, track -> rnnik.solve(warm))
    ref: dict[str, float] = {}
    for r in results:
        if r.solver in ("rnnik.solve", "rnnik.solve(warm)") and r.times_s:
            ref[r.workload] = float(np.median(r.times_s))
    for r in results:
        base = ref.get(r.workload) or ref.get({"cold_pose": "cold", "track_pose": "track"}.get(r.workload, ""))
        if base and r.times_s:
            r.ratio = float(np.median(r.times_s)) / base

    order = {"cold": 0, "cold_pose": 1, "track": 2, "track_pose": 3, "track_obstacle": 4, "circle_pose": 5,
             "workcell": 6}
    rows = [r.summary() for r in sorted(results, key=lambda r: order.get(r.workload, 9))]
    print()
    print_table(rows)
    print()
    print("speed = max |dq| / (v_max dt) along the circle (dt = 0.1 s; > 1 breaks the speed limits;"
          " only rnnik.track enforces them). x rnnik = median / rnnik's per-call median of the same"
          " workload (rnnik.solve for cold, rnnik.solve(warm) for the circles).")
    for key, st in status.items():
        print(f"  {key}: {st}")
    pose_summary = pose_target_summary(results)
    if len(pose_summary["lines"]) > 1:
        print()
        for line in pose_summary["lines"]:
            print(line)
    if workcell_summary is not None:
        print()
        for line in workcell_summary["lines"]:
            print(line)

    if args.json:
        doc = {
            "machine": {"nproc": os.cpu_count(), "cpu": cpu_model(), "python": platform.python_version(),
                        "numpy": np.__version__, "platform": platform.platform()},
            "inputs": {"cold_targets": n_cold, "repeat": repeat, "warmup": args.warmup, "cold_seed": COLD_SEED, "q_seed_deg": np.degrees(Q_SEED).tolist(),
                       "circle_waypoints": len(waypoints), "q_circle_start_deg": np.degrees(Q_CIRCLE_START).tolist(),
                       "obstacle": {"center": OBSTACLE_CENTER.tolist(), "radius": OBSTACLE_RADIUS},
                       "safety_margin": SAFETY_MARGIN, "peer_capsule_radius": CAPSULE_RADIUS,
                       "success": {"pos_tol_m": POS_TOL, "rot_tol_rad": ROT_TOL, "limit_slack_rad": LIMIT_SLACK,
                                   "clearance_slack_m": CLEARANCE_SLACK}},
            "status": status,
            "settings": settings,
            "pose_targets": pose_summary,
            "workcell_targets": workcell_summary,
            "results": rows,
        }
        with open(args.json, "w") as f:
            json.dump(doc, f, indent=2, default=_json_default)
        print(f"wrote {args.json}")
    tmpdir.cleanup()
    return 0


def _json_default(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    return str(o)


if __name__ == "__main__":
    sys.exit(main())
