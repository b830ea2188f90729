"""Shared fixtures and helpers for the rnnik test suite."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import NamedTuple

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


class Interrupted(NamedTuple):
    """What `interrupt_python` saw: the child's output, when SIGINT was sent (`time.monotonic`,
    the system's monotonic clock on Linux, shared with the child), how long the child took to exit
    after it, and its exit code."""

    out: str
    err: str
    sent: float
    exited: float
    returncode: int


def interrupt_python(code: str, ready: str, after: float, *args: str) -> Interrupted:
    """Runs `code` (dedented, with `args` in `sys.argv[1:]`) in a fresh interpreter, waits for it
    to print the line `ready`, lets it run `after` seconds more, checks it is still running, and
    sends it SIGINT; the child is killed if it has not exited 60 s later."""
    child = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout is not None
        assert child.stdout.readline().strip() == ready
        time.sleep(after)
        assert child.poll() is None, child.communicate()
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
        exited = time.monotonic() - sent
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    return Interrupted(out, err, sent, exited, child.returncode)
