"""The paper's scenarios: the bounds docs/method.md §5 gives, and equality with the Rust core."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess

import numpy as np
import pytest

import rnnik
from rnnik import metrics, scenarios
from conftest import REPO_ROOT


def test_scenario_records(circle, rectangle) -> None:
    assert [s.name for s in scenarios.all_scenarios()] == ["circle", "rectangle", "circle_pose", "workcell", "panda"]
    for sc in (circle, rectangle):
        assert sc.robot == rnnik.Robot.pa10()
        assert sc.waypoints.shape == (100, 3) and sc.waypoints.dtype == np.float64
        assert sc.q0.shape == (7,)
        assert (sc.dt, sc.safety_margin) == (0.1, 0.01)
        assert len(sc.obstacles) == 1
        np.testing.assert_allclose(sc.times, np.arange(1, 101) * 0.1)
        with pytest.raises(ValueError):
            sc.waypoints[0, 0] = 1.0  # read-only
    assert circle.obstacles[0] == rnnik.Sphere((0.6, 0.0, 0.5), 0.1)
    assert rectangle.obstacles[0] == rnnik.Sphere((0.3, 0.0, 0.8), 0.1)
    np.testing.assert_allclose(circle.waypoints[0], [0.6, 0.2, 0.5])
    np.testing.assert_allclose(circle.waypoints[25], [0.6, 0.0, 0.7], atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(circle.waypoints - [0.6, 0.0, 0.5], axis=1), 0.2)
    np.testing.assert_allclose(rectangle.waypoints[[0, 25, 50, 75]], [[0.4, -0.2, 0.6], [0.6, -0.2, 0.6],
                                                                      [0.6, 0.2, 0.6], [0.4, 0.2, 0.6]])
    np.testing.assert_allclose(circle.q0, np.radians([10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0]))
    # The start misses the first waypoint by about 4e-5 m (rounded angles, docs/method.md §5).
    miss = np.linalg.norm(circle.robot.fk(circle.q0) - circle.waypoints[0])
    assert 1e-6 < miss < 1e-3
    with pytest.raises(rnnik.InputError, match="unknown scenario"):
        scenarios.by_name("triangle")


# DOPRI5, the paper's baseline, runs on the paper's two scenarios: on pose paths its residual
# floor keeps it at the step cap (120,000 evaluations a waypoint), minutes of test time for a
# result the pose tests already pin.
DOPRI5_SCENARIOS = ("circle", "rectangle")


def scenario_names(integrator: str) -> tuple[str, ...]:
    return scenarios.NAMES if integrator == "rosenbrock" else DOPRI5_SCENARIOS


@pytest.fixture(scope="module", params=["rosenbrock", "dopri5"])
def runs(request) -> dict[str, metrics.ScenarioRun]:
    return {
        name: metrics.run_scenario(scenarios.by_name(name), integrator=request.param)
        for name in scenario_names(request.param)
    }


def test_paper_scenario_bounds(runs) -> None:
    # Every scenario the integrator runs (DOPRI5: the paper's two, see DOPRI5_SCENARIOS).
    integrator = next(iter(runs.values())).integrator
    assert tuple(runs) == scenario_names(integrator)
    for name, run in runs.items():
        check_scenario_bounds(name, run)


def check_scenario_bounds(name: str, run: metrics.ScenarioRun) -> None:
    row = run.metrics()
    assert tuple(row) == metrics.METRIC_KEYS
    assert row["scenario"] == name
    assert row["waypoints"] == 100
    assert row["converged"] == 100, run.trajectory.status
    assert row["max_position_error"] <= 1e-6
    assert row["max_orientation_error"] <= 1e-9
    assert row["max_speed_ratio"] <= 1.0
    assert row["max_limit_violation"] == 0.0
    assert row["min_clearance"] >= row["safety_margin"] - 1e-9
    # Without the obstacle constraint the same path brings a link closer than the margin, so
    # the constrained result above is the constraint's doing (and this test can fail).
    assert row["unconstrained_min_clearance"] < row["safety_margin"]
    if name != "circle_pose":
        assert row["unconstrained_min_clearance"] < 0.0  # it even cuts into the obstacle
    # Every motion between waypoints is certified clear of contact.
    assert row["swept_unclear"] == 0 and row["min_swept_clearance"] >= 0.0
    if name == "workcell":
        # The pole (a capsule) binds; the boxes and the floor are kept clear; links apart.
        kinds = row["min_clearance_by_kind"]
        assert set(kinds) == {"half_space", "box", "capsule"}
        assert abs(kinds["capsule"] - 0.01) < 1e-6 and kinds["box"] > 0.01 and kinds["half_space"] > 0.2
        assert row["min_self_clearance"] >= row["safety_margin"] - 1e-9
        assert row["max_orientation_error"] <= 1e-9
    assert row["integrator"] == run.integrator
    assert row["rhs_evals_median"] <= row["rhs_evals_max"]
    # The constraint binds: at some waypoint a link rides on the margin (counted active, with its
    # clearance on the margin to 1e-6 m). How long it stays there depends on the integrator's path
    # along the arm's self-motion: equilibria with the link a little off the margin are as valid.
    active = run.trajectory.active_constraints > 0
    assert active.sum() >= 1
    np.testing.assert_allclose(run.trajectory.min_clearance[active], 0.01, atol=1e-6)


def test_rosenbrock_is_faster_than_dopri5() -> None:
    sc = scenarios.paper_circle()
    rows = {kind: metrics.run_scenario(sc, integrator=kind).metrics() for kind in ("rosenbrock", "dopri5")}
    assert rows["rosenbrock"]["rhs_evals_max"] < rows["dopri5"]["rhs_evals_max"]


def _cargo() -> str:
    cargo = shutil.which("cargo")
    # The test command runs from the repository with cargo on the PATH; anything else is a broken setup.
    assert cargo is not None, "cargo is not on the PATH"
    assert (REPO_ROOT / "Cargo.toml").exists(), f"{REPO_ROOT} is not the repository checkout"
    return cargo


@pytest.fixture(scope="module", params=["rosenbrock", "dopri5"])
def rust_rows(request) -> tuple[str, list[dict]]:
    """The JSON lines of the Rust example, run on the same scenarios."""
    cargo = _cargo()
    result = subprocess.run(
        [cargo, "run", "--quiet", "--release", "-p", "rnnik-core", "--example", "scenarios", "--",
         "--json", "--integrator", request.param]
        + [arg for name in scenario_names(request.param) for arg in ("--scenario", name)],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=900,
        env=dict(os.environ),
    )
    assert result.returncode == 0, result.stderr
    rows = [json.loads(line) for line in result.stdout.splitlines() if line.startswith("{")]
    return request.param, rows


def test_python_equals_rust_core(rust_rows) -> None:
    integrator, rows = rust_rows
    assert [r["scenario"] for r in rows] == list(scenario_names(integrator))
    for rust in rows:
        python = metrics.run_scenario(scenarios.by_name(rust["scenario"]), integrator=integrator).metrics()
        assert set(python) == set(rust)
        for key, value in rust.items():
            if key == "median_solve_us":
                continue  # wall time
            # Same core, same inputs: the numbers agree to the last bit.
            assert python[key] == value, (rust["scenario"], key, python[key], value)


def test_metrics_come_from_the_core_and_check_their_input(circle) -> None:
    # Measured by the core: a run's record is what the binding returns for its trajectories.
    run = metrics.run_scenario(circle)
    solver = rnnik.Solver(circle.robot, obstacles=circle.obstacles, safety_margin=circle.safety_margin)
    row = rnnik._rnnik._scenario_metrics("circle", solver, circle.q0, circle.dt, run.trajectory,
                                        run.unconstrained)
    assert tuple(row) == metrics.METRIC_KEYS
    for key in ("max_limit_violation", "max_speed_ratio", "unconstrained_min_clearance", "min_clearance_by_kind"):
        assert row[key] == run.metrics()[key], key
    assert row["min_self_clearance"] is None  # inf (no self-collision pairs) is not JSON
    with pytest.raises(rnnik.InputError, match="q0"):
        rnnik._rnnik._scenario_metrics("circle", solver, circle.q0[:3], circle.dt, run.trajectory, run.unconstrained)
    with pytest.raises(rnnik.InputError, match="dt"):
        rnnik._rnnik._scenario_metrics("circle", solver, circle.q0, 0.0, run.trajectory, run.unconstrained)


def test_pair_kinds() -> None:
    workcell = scenarios.workcell()
    solver = rnnik.Solver(workcell.robot, obstacles=workcell.obstacles, self_collision=True)
    kinds = solver.pair_kinds
    assert len(kinds) == len(solver.pairs) == solver.constraint_count
    obstacle_names = {o.name for o in workcell.obstacles}
    bodies = set(workcell.robot.link_names) | {"base"}
    for kind, (a, b) in zip(kinds, solver.pairs):
        assert kind in ("link_obstacle", "link_link")
        assert (b in obstacle_names) == (kind == "link_obstacle") and a in bodies
    assert "link_link" in kinds and kinds.index("link_link") == kinds.count("link_obstacle")
