"""Shared fixtures and helpers for the rnnik test suite."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import rnnik

REPO_ROOT = Path(__file__).resolve().parents[2]

# The circle scenario's start (docs/method.md §5), rad.
CIRCLE_Q0 = np.radians([10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0])


@pytest.fixture(scope="session")
def pa10() -> rnnik.Robot:
    return rnnik.Robot.pa10()


@pytest.fixture(scope="session")
def circle() -> rnnik.scenarios.Scenario:
    return rnnik.scenarios.paper_circle()


@pytest.fixture(scope="session")
def rectangle() -> rnnik.scenarios.Scenario:
    return rnnik.scenarios.paper_rectangle()


@pytest.fixture(scope="session")
def circle_solver(circle: rnnik.scenarios.Scenario) -> rnnik.Solver:
    return rnnik.Solver(circle.robot, obstacles=circle.obstacles, safety_margin=circle.safety_margin)


def random_configurations(robot: rnnik.Robot, count: int, seed: int, fraction: float = 0.8) -> np.ndarray:
    """`count` configurations drawn uniformly from the middle `fraction` of each joint's range
    (ranges wider than 2 pi are cut to [-pi, pi] first)."""
    rng = np.random.default_rng(seed)
    lower = np.maximum(robot.lower, -np.pi)
    upper = np.minimum(robot.upper, np.pi)
    middle, half = (lower + upper) / 2.0, fraction * (upper - lower) / 2.0
    return middle + half * rng.uniform(-1.0, 1.0, size=(count, robot.dof))


def run_python(code: str, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    """Runs `code` in a fresh interpreter, so a crash (abort, segfault) fails the test that asked
    for it instead of killing the test run."""
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )
