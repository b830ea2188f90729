"""The paper's two scenarios, reconstructed (DESIGN §5), as plain records.

Both track 100 waypoints over 10 s (dt = 0.1 s) with the PA-10, speed limits in the box and a
safety margin of 0.01 m. The data come from the Rust core (``rnnik_core::scenarios``), so Python
and Rust solve exactly the same problem.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from rnnik._rnnik import Robot, Sphere, _paper_scenario

__all__ = ["Scenario", "paper_circle", "paper_rectangle", "paper_scenarios", "by_name", "NAMES"]

NAMES: tuple[str, ...] = ("circle", "rectangle")
"""The scenario names, in the order ``paper_scenarios`` returns them."""


@dataclass(frozen=True, eq=False)
class Scenario:
    """A tracking scene: robot, obstacles, path, start and timing.

    Attributes:
        name: ``"circle"`` or ``"rectangle"``.
        robot: the robot (the PA-10).
        obstacles: the obstacle spheres.
        waypoints: flange waypoints, shape (N, 3), m, base frame (read-only); waypoint k is
            reached at time (k + 1) dt.
        q0: start configuration, shape (dof,), rad (read-only).
        dt: time between waypoints, s.
        safety_margin: clearance to keep between links and obstacles, m.
    """

    name: str
    robot: Robot
    obstacles: tuple[Sphere, ...]
    waypoints: npt.NDArray[np.float64]
    q0: npt.NDArray[np.float64]
    dt: float
    safety_margin: float

    @property
    def times(self) -> npt.NDArray[np.float64]:
        """Time at which each waypoint is reached, (k + 1) dt, shape (N,), s."""
        return np.asarray((np.arange(len(self.waypoints)) + 1.0) * self.dt, dtype=np.float64)


def by_name(name: str) -> Scenario:
    """The paper scenario called ``name``.

    Args:
        name: ``"circle"`` or ``"rectangle"``.

    Returns:
        The scenario.

    Raises:
        InputError: the name is unknown.
    """
    data = _paper_scenario(name)
    waypoints = np.array(data["waypoints"], dtype=np.float64)
    q0 = np.array(data["q0"], dtype=np.float64)
    waypoints.setflags(write=False)
    q0.setflags(write=False)
    return Scenario(
        name=str(data["name"]),
        robot=data["robot"],
        obstacles=tuple(data["obstacles"]),
        waypoints=waypoints,
        q0=q0,
        dt=float(data["dt"]),
        safety_margin=float(data["safety_margin"]),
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


def paper_scenarios() -> list[Scenario]:
    """Both paper scenarios, circle first.

    Returns:
        ``[paper_circle(), paper_rectangle()]``.
    """
    return [by_name(name) for name in NAMES]
