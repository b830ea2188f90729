"""The command line: the demo writes readable PNGs and a metrics.json that meets the bounds."""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys

import pytest

from rnnik import cli, metrics

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == PNG_SIGNATURE
    assert data[12:16] == b"IHDR"
    width, height = struct.unpack(">II", data[16:24])
    return width, height


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "rnnik", *args],
        capture_output=True,
        text=True,
        timeout=600,
        env=dict(os.environ, MPLBACKEND="Agg"),
    )


@pytest.fixture(scope="module")
def demo_out(tmp_path_factory) -> tuple[object, subprocess.CompletedProcess[str]]:
    out = tmp_path_factory.mktemp("demo") / "out"
    return out, _run("demo", "--scenario", "all", "--out", str(out))


def test_demo_writes_pngs(demo_out) -> None:
    out, result = demo_out
    assert result.returncode == 0, result.stderr
    for scenario in ("circle", "rectangle", "circle_pose", "workcell", "panda"):
        for figure in ("arm", "joints", "error", "clearance"):
            path = out / f"{scenario}_{figure}.png"
            data = path.read_bytes()
            width, height = _png_size(data)
            assert width >= 600 and height >= 400, (path, width, height)
            assert len(data) > 20_000, path  # a real picture, not a blank canvas
            assert data.endswith(b"IEND\xaeB`\x82"), path


def test_demo_metrics_json(demo_out) -> None:
    out, result = demo_out
    assert result.returncode == 0, result.stderr
    rows = json.loads((out / "metrics.json").read_text())
    assert [r["scenario"] for r in rows] == ["circle", "rectangle", "circle_pose", "workcell", "panda"]
    for row in rows:
        assert tuple(row) == metrics.METRIC_KEYS
        assert row["waypoints"] == 100 and row["converged"] == 100
        assert row["max_position_error"] <= 1e-6
        assert row["max_speed_ratio"] <= 1.0
        assert row["max_limit_violation"] == 0.0
        assert row["min_clearance"] >= row["safety_margin"] - 1e-9
        assert row["unconstrained_min_clearance"] < row["safety_margin"]
        assert row["integrator"] == "rosenbrock"
        assert row["rhs_evals_max"] >= row["rhs_evals_median"] >= 1
        assert row["median_solve_us"] > 0
    # The table names every metric.
    for key in metrics.METRIC_KEYS[1:]:
        assert key in result.stdout


def test_demo_one_scenario_other_integrator(tmp_path) -> None:
    result = _run("demo", "--scenario", "rectangle", "--integrator", "dopri5", "--no-figures", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    rows = json.loads((tmp_path / "metrics.json").read_text())
    assert [(r["scenario"], r["integrator"], r["converged"]) for r in rows] == [("rectangle", "dopri5", 100)]
    assert not list(tmp_path.glob("*.png"))


def test_help_explains_the_demo() -> None:
    result = _run("--help")
    assert result.returncode == 0
    assert "demo" in result.stdout and "projection recurrent neural network" in result.stdout
    result = _run("demo", "--help")
    assert result.returncode == 0
    for word in ("--scenario", "--out", "--integrator", "metrics.json", "clearance"):
        assert word in result.stdout
    assert _run().returncode == 2
    bad = _run("demo", "--integrator", "rk4")
    assert bad.returncode == 2 and "invalid choice" in bad.stderr


def test_format_table() -> None:
    table = cli.format_table([{"scenario": "a", "x": 1.0, "y": None, "z": 1e-12}])
    assert "x" in table and "-" in table and "1.00e-12" in table
    assert cli.format_table([]) == ""


def test_demo_plans_the_arc_greedy_tracking_cannot_follow(demo_out) -> None:
    out, result = demo_out
    assert result.returncode == 0, result.stderr
    arc = json.loads((out / "arc.json").read_text())
    assert arc["greedy_first_failure"] is not None and arc["greedy_converged"] < arc["waypoints"]
    assert arc["plan_valid"] is True
    assert arc["plan_max_step"] <= arc["max_joint_step"] * (1 + 1e-12)
    for label in ("greedy", "plan"):
        for figure in ("arm", "joints", "error", "clearance"):
            assert (out / f"arc_{label}_{figure}.png").read_bytes()[:8] == PNG_SIGNATURE
    assert "greedy tracking fails at waypoint" in result.stdout
