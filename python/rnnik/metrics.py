"""Scenario metrics: the same keys and definitions as the Rust example
(``cargo run --release --example paper_scenarios -- --json``).

``run_scenario`` tracks a scenario twice, with the obstacles and without them (the unconstrained
path, measured against the scene's obstacles afterwards), and ``ScenarioRun.metrics`` gives the
JSON-ready record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from rnnik._rnnik import Robot, Solver, Trajectory
from rnnik.scenarios import Scenario

__all__ = [
    "ScenarioRun",
    "run_scenario",
    "max_limit_violation",
    "max_speed_ratio",
    "finite_or_none",
    "METRIC_KEYS",
]

METRIC_KEYS: tuple[str, ...] = (
    "scenario",
    "waypoints",
    "converged",
    "max_position_error",
    "max_orientation_error",
    "min_clearance",
    "min_clearance_by_kind",
    "min_self_clearance",
    "swept_unclear",
    "min_swept_clearance",
    "safety_margin",
    "max_limit_violation",
    "max_speed_ratio",
    "unconstrained_min_clearance",
    "unconstrained_max_position_error",
    "integrator",
    "rhs_evals_median",
    "rhs_evals_max",
    "median_solve_us",
)
"""The keys of a metrics record, in the order the Rust example prints them."""


def finite_or_none(value: float) -> Optional[float]:
    """``value`` as a float, or None when it is NaN or infinite (JSON has no such numbers)."""
    value = float(value)
    return value if math.isfinite(value) else None


def max_limit_violation(robot: Robot, q: npt.ArrayLike) -> float:
    """Largest distance outside the joint position limits over a path.

    Args:
        robot: the robot.
        q: joint values, shape (N, dof), rad or m.

    Returns:
        max(0, lower - q, q - upper) over every joint and row, rad or m.
    """
    q = np.asarray(q, dtype=np.float64)
    if q.size == 0:
        return 0.0
    below = float(np.max(robot.lower - q))
    above = float(np.max(q - robot.upper))
    return max(0.0, below, above)


def max_speed_ratio(robot: Robot, q: npt.ArrayLike, q0: npt.ArrayLike, dt: float) -> float:
    """Largest |q_k - q_(k-1)| / (v_max dt) over a path, the step from q0 to the first row included.

    Args:
        robot: the robot.
        q: joint values, shape (N, dof), rad or m.
        q0: the start, shape (dof,).
        dt: time between waypoints, s.

    Returns:
        The ratio; <= 1 means the speed limits held.
    """
    q = np.asarray(q, dtype=np.float64)
    if q.size == 0:
        return 0.0
    path = np.vstack([np.asarray(q0, dtype=np.float64)[None, :], q])
    steps = np.abs(np.diff(path, axis=0))
    return float(np.max(steps / (robot.velocity_limits * dt)))


def _median(values: npt.ArrayLike) -> float:
    values = np.asarray(values, dtype=np.float64)
    return float(np.median(values)) if values.size else math.nan


@dataclass(frozen=True)
class ScenarioRun:
    """A scenario tracked with and without its obstacles.

    Attributes:
        scenario: the scenario.
        integrator: the integrator's name.
        trajectory: the path planned with the obstacles.
        unconstrained: the same path planned without them.
        unconstrained_clearance: smallest clearance of the unconstrained path to the scene's
            obstacles at each waypoint, shape (N,), m.
        clearance_by_kind: smallest clearance of the planned path to each kind of obstacle
            shape (``"sphere"``, ``"box"``, ...), m.
    """

    scenario: Scenario
    integrator: str
    trajectory: Trajectory
    unconstrained: Trajectory
    unconstrained_clearance: npt.NDArray[np.float64]
    clearance_by_kind: dict[str, float]

    def metrics(self) -> dict[str, Any]:
        """The metrics record (keys ``METRIC_KEYS``); non-finite numbers become None.

        Returns:
            scenario (str), waypoints and converged (counts), max_position_error (m),
            max_orientation_error (rad; 0 for position targets),
            min_clearance (m), safety_margin (m), max_limit_violation (rad),
            max_speed_ratio (step from q0 to the first waypoint included),
            unconstrained_min_clearance (m), unconstrained_max_position_error (m),
            integrator (str), rhs_evals_median, rhs_evals_max, median_solve_us (µs).
        """
        sc, traj, free = self.scenario, self.trajectory, self.unconstrained
        rhs = traj.rhs_evals.astype(np.float64)
        return {
            "scenario": sc.name,
            "waypoints": len(traj),
            "converged": int(np.count_nonzero(traj.converged)),
            "max_position_error": finite_or_none(np.max(traj.position_error, initial=0.0)),
            "max_orientation_error": finite_or_none(np.max(traj.orientation_error, initial=0.0)),
            "min_clearance": finite_or_none(np.min(traj.min_clearance, initial=math.inf)),
            "min_clearance_by_kind": dict(sorted(self.clearance_by_kind.items())),
            "min_self_clearance": finite_or_none(np.min(traj.min_self_clearance, initial=math.inf)),
            "swept_unclear": int(traj.swept_unclear),
            "min_swept_clearance": finite_or_none(np.nanmin(traj.swept_clearance))
            if np.any(~np.isnan(traj.swept_clearance))
            else None,
            "safety_margin": sc.safety_margin,
            "max_limit_violation": finite_or_none(max_limit_violation(sc.robot, traj.q)),
            "max_speed_ratio": finite_or_none(max_speed_ratio(sc.robot, traj.q, sc.q0, sc.dt)),
            "unconstrained_min_clearance": finite_or_none(
                np.min(self.unconstrained_clearance, initial=math.inf)
            ),
            "unconstrained_max_position_error": finite_or_none(
                np.max(free.position_error, initial=0.0)
            ),
            "integrator": self.integrator,
            "rhs_evals_median": finite_or_none(_median(rhs)),
            "rhs_evals_max": float(np.max(rhs, initial=0.0)),
            "median_solve_us": finite_or_none(_median(traj.solve_time * 1e6)),
        }


def run_scenario(scenario: Scenario, integrator: str = "rosenbrock") -> ScenarioRun:
    """Tracks ``scenario`` with its obstacles and without them.

    Args:
        scenario: the scene.
        integrator: ``"rosenbrock"`` or ``"dopri5"``.

    Returns:
        The two trajectories and the unconstrained path's clearance to the scene's obstacles.

    Raises:
        SettingsError: the integrator is unknown.
    """
    solver = Solver(
        scenario.robot,
        obstacles=scenario.obstacles,
        safety_margin=scenario.safety_margin,
        integrator=integrator,
        orientation_weights=scenario.orientation_weights,
        self_collision=scenario.self_collision,
        self_margin=scenario.safety_margin,
        swept_check=True,
    )
    trajectory = solver.track(scenario.waypoints, scenario.q0, dt=scenario.dt)
    free = Solver(
        scenario.robot,
        safety_margin=scenario.safety_margin,
        integrator=integrator,
        orientation_weights=scenario.orientation_weights,
    )
    unconstrained = free.track(scenario.waypoints, scenario.q0, dt=scenario.dt)
    # Measured with the obstacle solver: the same clearance function the constraint uses.
    clearances = np.asarray(solver.clearances(unconstrained.q))
    per_waypoint = (
        clearances.min(axis=1)
        if clearances.ndim == 2 and clearances.shape[1] > 0
        else np.full(len(unconstrained), math.inf)
    )
    # Each pair names its obstacle: its name, or obstacle<i> for the i-th.
    planned = np.asarray(solver.clearances(trajectory.q))
    kinds = {}
    for i, obstacle in enumerate(scenario.obstacles):
        kinds[obstacle.name if obstacle.name is not None else f"obstacle{i}"] = str(obstacle.kind)
    by_kind: dict[str, float] = {}
    for j, (_, other) in enumerate(solver.pairs):
        if other in kinds:
            kind = kinds[other]
            by_kind[kind] = min(by_kind.get(kind, math.inf), float(planned[:, j].min()))
    return ScenarioRun(
        scenario=scenario,
        integrator=solver.integrator,
        trajectory=trajectory,
        unconstrained=unconstrained,
        unconstrained_clearance=per_waypoint,
        clearance_by_kind=by_kind,
    )
