"""The scenarios, as plain records: the paper's two (a circle past a sphere, a rectangle under
one; reconstructed from the paper, see ``docs/method.md``) and the circle with the tool held at
one orientation (pose targets).

Each tracks 100 waypoints over 10 s (dt = 0.1 s) with the PA-10, speed limits in the box and a
safety margin of 0.01 m. The data come from the Rust core (``rnnik_core::scenarios``), so Python
and Rust solve exactly the same problem.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from rnnik._rnnik import Obstacle, Robot, _paper_scenario

__all__ = [
    "Scenario",
    "paper_circle",
    "paper_rectangle",
    "paper_circle_pose",
    "workcell",
    "panda_table",
    "all_scenarios",
    "by_name",
    "NAMES",
]

NAMES: tuple[str, ...] = ("circle", "rectangle", "circle_pose", "workcell", "panda")
"""The scenario names, in the order ``all_scenarios`` returns them."""


@dataclass(frozen=True, eq=False)
class Scenario:
    """A tracking scene: robot, obstacles, path, start and timing.

    Attributes:
        name: ``"circle"``, ``"rectangle"``, ``"circle_pose"``, ``"workcell"`` or ``"panda"``.
        robot: the robot (the PA-10; the Franka Panda with hull bodies for ``"panda"``).
        obstacles: the obstacles.
        waypoints: the targets, what ``Solver.track`` takes (read-only): positions, shape
            (N, 3), m, world frame, or poses, shape (N, 4, 4); waypoint k is reached at time
            (k + 1) dt.
        positions: the waypoints' positions, shape (N, 3), m (read-only).
        q0: start configuration, shape (dof,), rad (read-only).
        dt: time between waypoints, s.
        safety_margin: clearance to keep between links and obstacles (and between links, with
            self-collision), m.
        orientation_weights: the orientation weights of pose targets (m/rad per tool axis; a
            zero frees that axis).
        self_collision: whether the arm's own links are kept apart too.
    """

    name: str
    robot: Robot
    obstacles: tuple[Obstacle, ...]
    waypoints: npt.NDArray[np.float64]
    positions: npt.NDArray[np.float64]
    q0: npt.NDArray[np.float64]
    dt: float
    safety_margin: float
    orientation_weights: tuple[float, float, float] = (1.0, 1.0, 1.0)
    self_collision: bool = False

    @property
    def times(self) -> npt.NDArray[np.float64]:
        """Time at which each waypoint is reached, (k + 1) dt, shape (N,), s."""
        return np.asarray((np.arange(len(self.waypoints)) + 1.0) * self.dt, dtype=np.float64)


def by_name(name: str) -> Scenario:
    """The scenario called ``name``.

    Args:
        name: ``"circle"``, ``"rectangle"``, ``"circle_pose"``, ``"workcell"`` or ``"panda"``.

    Returns:
        The scenario.

    Raises:
        InputError: the name is unknown.
    """
    data = _paper_scenario(name)
    waypoints = np.array(data["waypoints"], dtype=np.float64)
    positions = np.array(data["positions"], dtype=np.float64)
    q0 = np.array(data["q0"], dtype=np.float64)
    positions.setflags(write=False)
    waypoints.setflags(write=False)
    q0.setflags(write=False)
    return Scenario(
        name=str(data["name"]),
        robot=data["robot"],
        obstacles=tuple(data["obstacles"]),
        waypoints=waypoints,
        positions=positions,
        q0=q0,
        dt=float(data["dt"]),
        safety_margin=float(data["safety_margin"]),
        orientation_weights=tuple(float(w) for w in data["orientation_weights"]),  # type: ignore[arg-type]
        self_collision=bool(data["self_collision"]),
    )


def paper_circle() -> Scenario:
    """The circle: plane x = 0.6 m, centre (0.6, 0, 0.5) m, radius 0.2 m, from (0.6, 0.2, 0.5)
    counter-clockwise from +y towards +z, past a sphere of radius 0.10 m at the centre.

    Returns:
        The scenario.
    """
    return by_name("circle")


def paper_rectangle() -> Scenario:
    """The rectangle: plane z = 0.6 m, corners (0.4, -0.2) -> (0.6, -0.2) -> (0.6, 0.2) ->
    (0.4, 0.2) -> back, 25 waypoints per side, under a sphere of radius 0.10 m at (0.3, 0, 0.8).

    Returns:
        The scenario.
    """
    return by_name("rectangle")


def paper_circle_pose() -> Scenario:
    """The circle of ``paper_circle`` with its sphere, the flange held at one orientation: its z
    axis along +x tilted 73 degrees down, its y axis along -y. Tilted that far, the hand has to
    pass the sphere, so the clearance constraint binds, while every pose stays reachable; the
    waypoints are (N, 4, 4) poses.

    Returns:
        The scenario.
    """
    return by_name("circle_pose")


def workcell() -> Scenario:
    """A workcell: the PA-10 with capsule links among a floor (half-space), a table and a shelf
    (boxes) and a pole (capsule); the tool points down, free to turn about its axis, along a
    circle of radius 0.18 m above the table; self-collision on. Planned without the obstacles the
    forearm cuts into the pole; with them the pole's constraint binds at the margin.

    Returns:
        The scenario.
    """
    return by_name("workcell")


def panda_table() -> Scenario:
    """The Franka Panda with the convex hulls of its collision meshes as link bodies, over a
    table between two boxes and under a shelf: the hand, pointing down, moves 0.3 m along x,
    0.25 m above the table; left to itself the elbow rises 5.9 mm into the shelf, with the
    shelf's constraint it rides at the margin. Self-collision on.

    Returns:
        The scenario.
    """
    return by_name("panda")


def all_scenarios() -> list[Scenario]:
    """Every scenario: the paper's circle and rectangle, the pose circle, the workcell, the Panda.

    Returns:
        ``[paper_circle(), paper_rectangle(), paper_circle_pose(), workcell(), panda_table()]``.
    """
    return [by_name(name) for name in NAMES]
