"""`python -m rnnik plan` and its path CSV reader."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import rnnik
from rnnik.cli import main
from rnnik.plan_cli import read_path_csv


def _write(tmp_path: Path, text: str, name: str = "path.csv") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_paths_read_as_positions_or_poses_in_either_quaternion_order(tmp_path: Path) -> None:
    positions = read_path_csv(_write(tmp_path, "x,y,z\n0.4,0,0.5\n# a comment\n\n0.5,0.1,0.5\n"))
    np.testing.assert_array_equal(positions, [[0.4, 0.0, 0.5], [0.5, 0.1, 0.5]])
    half = math.sqrt(0.5)
    xyzw = read_path_csv(_write(tmp_path, f"0,0,0,0,0,{half},{half}\n1,2,3,0,0,0,1\n"))
    wxyz = read_path_csv(_write(tmp_path, f"0,0,0,{half},0,0,{half}\n1,2,3,1,0,0,0\n", "b.csv"), "wxyz")
    assert xyzw.shape == (2, 4, 4)
    # A quarter turn about z: x goes to y.
    np.testing.assert_allclose(xyzw[0, :3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(xyzw[1, :3, 3], [1, 2, 3])
    np.testing.assert_allclose(wxyz, xyzw, atol=1e-12)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0,0,0\n0,x,0\n", "line 2, column 2: 'x' is not a number"),
        ("0,0,0\n0,nan,0\n", "line 2, column 2: nan is not finite"),
        ("0,0,0\n0,0,0,0,0,0,1\n", "line 2: 7 values where the lines before have 3"),
        ("0,0\n", "line 1: 2 values"),
        ("0,0,0,0,0,0,2\n0,0,0,0,0,0,1\n", "line 1, columns 4-7: the quaternion's norm is 2"),
        ("0,0,0\n", "1 waypoint(s); a path needs at least 2"),
        ("x,y,z\n", "0 waypoint(s)"),
    ],
)
def test_bad_paths_name_the_line_and_column(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(rnnik.InputError, match=None) as caught:
        read_path_csv(_write(tmp_path, text))
    assert message in str(caught.value), str(caught.value)


def test_an_unreadable_path_file_is_an_input_error(tmp_path: Path) -> None:
    with pytest.raises(rnnik.InputError, match="cannot read the path file"):
        read_path_csv(tmp_path / "missing.csv")


def _line(tmp_path: Path, z: float = 0.5, n: int = 12) -> Path:
    rows = "".join(f"0.45,{y},{z},1,0,0,0\n" for y in np.linspace(-0.1, 0.1, n))
    return _write(tmp_path, "x,y,z,qx,qy,qz,qw\n" + rows)


def test_the_plan_command_writes_a_valid_plan_and_its_timing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    code = main(["plan", "--panda", "--collision", "capsules", "--path", str(_line(tmp_path)),
                 "--out", str(out), "--no-html", "--no-figures"])
    assert code == 0, capsys.readouterr()
    plan = json.loads((out / "plan.json").read_text())
    assert plan["valid"] is True and plan["report"]["chosen"] is not None
    traj = rnnik.Trajectory.load(out / "trajectory.rnnik")
    assert len(traj) == 12 and bool(traj.converged.all())
    # Independently: the steps and the pose of every waypoint.
    robot = rnnik.Robot.panda(collision="capsules")
    assert np.max(np.abs(np.diff(traj.q, axis=0))) <= math.radians(7) * (1 + 1e-12)
    for k, y in enumerate(np.linspace(-0.1, 0.1, 12)):
        assert np.linalg.norm(robot.fk(traj.q[k]) - [0.45, y, 0.5]) <= 1e-7
    message = json.loads((out / "joint_trajectory.json").read_text())
    assert message["joint_names"] == robot.joint_names and len(message["points"]) == 12
    header = (out / "timed.csv").read_text().splitlines()[0]
    assert header.startswith("time,panda_joint1")


def test_a_path_out_of_reach_exits_3_with_the_reason(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["plan", "--panda", "--collision", "segments", "--path", str(_line(tmp_path, z=3.0, n=4)),
                 "--out", str(tmp_path / "out"), "--no-html", "--no-figures"])
    assert code == 3
    assert "not valid" in capsys.readouterr().out
    plan = json.loads((tmp_path / "out" / "plan.json").read_text())
    assert plan["valid"] is False and plan["report"]["reason"]


def test_bad_plan_input_is_one_line_and_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = _write(tmp_path, "0,0,0\n0,oops,0\n")
    assert main(["plan", "--panda", "--path", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "line 2, column 2" in err and "Traceback" not in err
    assert main(["plan", "--urdf", str(bad), "--path", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "--tip" in capsys.readouterr().err
    good = _line(tmp_path)
    assert main(["plan", "--panda", "--path", str(good), "--max-joint-step-deg", "0", "--out", str(tmp_path / "o")]) == 2
    assert "max-joint-step-deg" in capsys.readouterr().err
