"""Scenario metrics: the record the Rust core measures (``rnnik_core::scenarios::ScenarioMetrics``),
which the Rust example prints too (``cargo run --release --example scenarios -- --json``).

``run_scenario`` tracks a scenario twice, with the obstacles and without them (the unconstrained
path, measured against the scene's obstacles afterwards), and ``ScenarioRun.metrics`` gives the
JSON-ready record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from rnnik._rnnik import METRIC_KEYS as _CORE_METRIC_KEYS
from rnnik._rnnik import Solver, Trajectory, _scenario_metrics
from rnnik.scenarios import Scenario

__all__ = [
    "ScenarioRun",
    "run_scenario",
    "METRIC_KEYS",
]

METRIC_KEYS: tuple[str, ...] = tuple(_CORE_METRIC_KEYS)
"""The keys of a metrics record, in the order the core lists them."""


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
        measured: the metrics record the core measured (``metrics`` returns a copy).
    """

    scenario: Scenario
    integrator: str
    trajectory: Trajectory
    unconstrained: Trajectory
    unconstrained_clearance: npt.NDArray[np.float64]
    measured: dict[str, Any]

    def metrics(self) -> dict[str, Any]:
        """The metrics record (keys ``METRIC_KEYS``), as the core measured it; non-finite
        numbers are None.

        Returns:
            scenario (str), waypoints and converged (counts), max_position_error (m),
            max_orientation_error (rad; 0 for position targets), min_clearance (m),
            min_clearance_by_kind (m, by obstacle shape), min_self_clearance (m),
            swept_unclear (count), min_swept_clearance (m), safety_margin (m),
            max_limit_violation (rad), max_speed_ratio (step from q0 to the first waypoint
            included), unconstrained_min_clearance (m), unconstrained_max_position_error (m),
            integrator (str), rhs_evals_median, rhs_evals_max, median_solve_us (µs).
        """
        record = dict(self.measured)
        record["min_clearance_by_kind"] = dict(record["min_clearance_by_kind"])
        return record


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
    measured = _scenario_metrics(
        scenario.name, solver, scenario.q0, scenario.dt, trajectory, unconstrained
    )
    return ScenarioRun(
        scenario=scenario,
        integrator=solver.integrator,
        trajectory=trajectory,
        unconstrained=unconstrained,
        unconstrained_clearance=per_waypoint,
        measured=measured,
    )
