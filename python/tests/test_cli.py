"""`python -m rnnik`: bad input ends in one error line and exit code 2, never a traceback, and
is found before any work (tracking a scenario, building a map)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rnnik import cli


def run_cli(*args: str, cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "rnnik", *args], capture_output=True, text=True, timeout=timeout,
                          cwd=cwd, env=dict(os.environ, MPLBACKEND="Agg"))


def assert_bad_input(result: subprocess.CompletedProcess[str], *words: str) -> str:
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr, result.stderr
    line = result.stderr.strip().splitlines()[-1]
    assert "error:" in line and all(w in line for w in words), result.stderr
    return line


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["demo", "--dpi", "0"], ["--dpi", "must be >= 1, got 0"]),
        (["demo", "--dpi", "-5"], ["--dpi", "must be >= 1"]),
        (["reach", "--dpi", "0"], ["--dpi"]),
        (["reach", "--ray", "garbage"], ["--ray", "'garbage' is not 'auto'"]),
        (["reach", "--ray", "http://head:10001"], ["--ray", "scheme must be ray://"]),
        (["reach", "--resolution", "0"], ["--resolution", "must be a finite number > 0"]),
        (["reach", "--resolution", "nan"], ["--resolution"]),
        (["reach", "--restarts", "-1"], ["--restarts", "must be >= 0"]),
        (["reach", "--orientations", "x"], ["--orientations", "not a whole number"]),
        (["reach", "--safety-margin", "-0.1"], ["--safety-margin"]),
        (["view", "--scenario", "circle", "--out", "x.html", "--safety-margin", "inf"], ["--safety-margin"]),
    ],
)
def test_bad_options_end_in_one_line_and_exit_2(tmp_path: Path, args: list[str], words: list[str]) -> None:
    assert_bad_input(run_cli(*args, cwd=tmp_path), *words)
    assert not list(tmp_path.iterdir())


def test_main_returns_the_code_instead_of_exiting(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["demo", "--dpi", "0"]) == 2
    assert "--dpi" in capsys.readouterr().err
    assert cli.main(["--version"]) == 0


def test_ray_client_address_with_no_cluster_ends_in_one_line(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    # Nothing listens on port 1: refused at once by the connection probe, before Ray tries.
    args = ["reach", "--resolution", "0.5", "--restarts", "0", "--no-figures", "--no-progress", "--out", "m"]
    for address in ("ray://127.0.0.1:1", "127.0.0.1:1"):
        started = time.monotonic()
        line = assert_bad_input(run_cli(*args, "--ray", address, cwd=tmp_path), "nothing listens at 127.0.0.1:1")
        assert time.monotonic() - started < 60, line


def test_view_checks_the_output_before_tracking(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    from rnnik import metrics

    def no_tracking(*args: object, **kwargs: object) -> None:
        raise AssertionError("the scenario was tracked before the output was checked")

    monkeypatch.setattr(metrics, "run_scenario", no_tracking)
    (tmp_path / "file").write_text("x", encoding="utf-8")
    cases = [
        (tmp_path / "missing" / "x.html", "folder"),
        (tmp_path, "is a folder"),
        (tmp_path / "file" / "x.html", "is not a folder"),
    ]
    for out, words in cases:
        assert cli.main(["view", "--scenario", "circle", "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--out" in err and words in err, err


def test_reach_checks_the_output_folder_before_the_map(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    import rnnik.reach

    reach_module = sys.modules["rnnik.reach"]

    def no_map(*args: object, **kwargs: object) -> None:
        raise AssertionError("the map was built before the output was checked")

    monkeypatch.setattr(reach_module, "reach", no_map)
    (tmp_path / "file").write_text("x", encoding="utf-8")
    code = cli.main(["reach", "--resolution", "0.5", "--restarts", "0", "--out", str(tmp_path / "file" / "out")])
    assert code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot make the output folder" in err, err
    assert callable(rnnik.reach)


def test_reach_prints_the_estimate_and_refuses_past_the_limits(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    reach_module = sys.modules["rnnik.reach"]
    args = ["reach", "--resolution", "0.25", "--restarts", "0", "--no-figures", "--no-progress",
            "--out", str(tmp_path / "m")]
    assert cli.main([*args, "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("estimate: 9 x 9 x 9 = 729 cells, 257 within the reach sphere") and "MB" in out
    assert not (tmp_path / "m").exists()
    monkeypatch.setattr(reach_module, "MAX_SOLVES", 100)
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert "257 solves" in err and "--force" in err and err.count("\n") == 1
    assert cli.main([*args, "--force"]) == 0
    printed = capsys.readouterr().out
    assert "472 cells beyond the reach sphere marked unreachable, not solved" in printed
    assert "257 solves" in printed


def test_scene_meshes_outside_the_scene_folder_need_the_flag(tmp_path: Path) -> None:
    import json

    (tmp_path / "part.obj").write_text("v 3 0 0\nv 4 0 0\nv 3 1 0\nv 3 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
    (tmp_path / "cell").mkdir()
    scene = {"format": "rnnik-scene", "version": 1, "obstacles": [{"type": "trimesh", "file": "../part.obj"}]}
    (tmp_path / "cell" / "scene.json").write_text(json.dumps(scene))
    args = ["reach", "--scene", "cell/scene.json", "--resolution", "0.5", "--dry-run", "--no-progress"]
    assert_bad_input(run_cli(*args, cwd=tmp_path), "outside the scene's folder")
    allowed = run_cli(*args, "--allow-outside-meshes", cwd=tmp_path)
    assert allowed.returncode == 0, allowed.stderr
