"""rnnik.reach (reachability maps), `python -m rnnik reach`, and rnnik.progress."""

from __future__ import annotations

import io
import json
import math
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import rnnik
from conftest import interrupt_python, run_python
from rnnik import cli
from rnnik.progress import ProgressBar, format_duration
from rnnik.reach import ReachMap, default_bounds, default_start, grid_axes, save_figures, tool_orientations

SHOULDER = np.array([0.0, 0.0, 0.317])  # the PA-10's S, m


@pytest.fixture(scope="module")
def coarse(pa10: rnnik.Robot) -> ReachMap:
    return rnnik.reach(pa10, resolution=0.25, restarts=0, progress=False)


def cell_grid(m: ReachMap) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x, y, z = np.meshgrid(m.x, m.y, m.z, indexing="ij")
    return x, y, z


def test_default_bounds_and_grid(pa10: rnnik.Robot, coarse: ReachMap) -> None:
    shoulder, length = default_bounds(pa10)
    np.testing.assert_allclose(shoulder, SHOULDER, atol=1e-12)
    # S to E 0.45 m, E to W 0.48 m, W to the flange 0.07 m.
    assert length == pytest.approx(1.0, abs=1e-12)
    assert coarse.shape == (9, 9, 9)
    np.testing.assert_allclose(coarse.x, np.linspace(-1.0, 1.0, 9), atol=1e-12)
    np.testing.assert_allclose(coarse.z, 0.317 + np.linspace(-1.0, 1.0, 9), atol=1e-12)
    assert coarse.targets_per_cell == 1 and coarse.orientations.shape == (0, 3, 3)
    assert coarse.robot == "pa10" and coarse.restarts == 0
    np.testing.assert_array_equal(coarse.q0, default_start(pa10))
    # A bent start, inside the limits, away from the upright singular posture.
    q0 = default_start(pa10)
    assert np.all(q0 > pa10.lower) and np.all(q0 < pa10.upper)
    assert np.linalg.svd(pa10.jacobian(q0)[:3], compute_uv=False).min() > 0.05
    axes = grid_axes([0.0, 0.0, 0.0], [0.1, 0.2, 0.0], 0.05)
    assert [len(a) for a in axes] == [3, 5, 1]


def test_coarse_map_matches_an_independent_count(pa10: rnnik.Robot, coarse: ReachMap) -> None:
    x, y, z = cell_grid(coarse)
    distance = np.sqrt(x**2 + y**2 + (z - SHOULDER[2]) ** 2)
    # Inside the reach sphere, away from the first joint's axis and the floor of the base: every
    # cell is reached (124 cells at this resolution).
    inside = (distance > 0.4) & (distance < 0.9) & (np.hypot(x, y) > 0.2) & (z > 0.0)
    assert inside.sum() == 124
    assert np.all(coarse.success[inside] == 1.0)
    # Beyond the chain length nothing is reachable.
    outside = distance > 1.05
    assert outside.sum() > 400
    assert np.all(coarse.success[outside] == 0.0)
    assert np.all(np.isnan(coarse.clearance[outside])) and np.all(np.isnan(coarse.manipulability[outside]))
    # Without obstacles a reached cell's clearance is inf.
    assert np.all(np.isinf(coarse.clearance[inside]))
    # Cell by cell against solves made here, one at a time.
    solver = rnnik.Solver(pa10)
    q0 = default_start(pa10)
    picks = [(6, 4, 5), (2, 6, 4), (4, 4, 4), (0, 0, 0), (5, 5, 6), (8, 4, 4), (4, 7, 3), (3, 1, 6)]
    seen = set()
    for i, j, k in picks:
        sol = solver.solve([coarse.x[i], coarse.y[j], coarse.z[k]], q0)
        assert coarse.success[i, j, k] == float(sol.converged), (i, j, k)
        seen.add(sol.converged)
        if sol.converged:
            # The manipulability index as the product of the position Jacobian's singular values.
            singular = np.linalg.svd(pa10.jacobian(sol.q)[:3], compute_uv=False)
            assert coarse.manipulability[i, j, k] == pytest.approx(np.prod(singular), rel=1e-10)
    assert seen == {True, False}
    assert coarse.reachable_volume() == pytest.approx(coarse.success.sum() * 0.25**3)


def test_obstacles_show_in_the_map(pa10: rnnik.Robot, coarse: ReachMap) -> None:
    sphere = rnnik.Sphere(center=(0.5, 0.0, 0.567), radius=0.2)
    blocked = rnnik.reach(pa10, obstacles=[sphere], resolution=0.25, restarts=0, progress=False, safety_margin=0.02)
    i, j, k = 6, 4, 5  # the cell at the sphere's centre: free without it, blocked with it
    assert (coarse.x[i], coarse.y[j], coarse.z[k]) == pytest.approx((0.5, 0.0, 0.567))
    assert coarse.success[i, j, k] == 1.0 and blocked.success[i, j, k] == 0.0
    reached = blocked.success > 0
    assert 100 < reached.sum() < coarse.success.sum()
    assert np.all(blocked.clearance[reached] >= 0.02 - 1e-9)
    assert np.all(np.isfinite(blocked.clearance[reached]))
    # An obstacle can only take cells away.
    assert np.all(blocked.success <= coarse.success)


def test_save_load_and_figures(coarse: ReachMap, tmp_path: Path) -> None:
    path = coarse.save(tmp_path / "reach.npz")
    again = ReachMap.load(path)
    for name in ("x", "y", "z", "success", "clearance", "manipulability", "orientations", "shoulder", "q0"):
        np.testing.assert_array_equal(getattr(again, name), getattr(coarse, name), err_msg=name)
    assert (again.resolution, again.reach_radius, again.restarts, again.seed, again.robot) == (
        coarse.resolution, coarse.reach_radius, coarse.restarts, coarse.seed, coarse.robot
    )
    with np.load(path) as data:
        assert data["success"].shape == (9, 9, 9)
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(rnnik.InputError, match="missing"):
        ReachMap.load(tmp_path / "other.npz")
    files = save_figures(coarse, tmp_path / "figs", dpi=50)
    assert [f.name for f in files] == ["reach_overview.png", "reach_slices.png"]
    for f in files:
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 5000


def test_cli_reach(coarse: ReachMap, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = cli.main(["reach", "--resolution", "0.25", "--restarts", "0", "--out", str(tmp_path), "--no-progress"])
    assert code == 0
    printed = capsys.readouterr().out
    assert "9 x 9 x 9 = 729 cells" in printed and "reach_overview.png" in printed
    written = ReachMap.load(tmp_path / "reach.npz")
    np.testing.assert_array_equal(written.success, coarse.success)
    np.testing.assert_array_equal(written.manipulability, coarse.manipulability)
    # The same arm from its URDF, on given bounds.
    urdf = tmp_path / "pa10.urdf"
    urdf.write_text(rnnik.PA10_URDF, encoding="utf-8")
    bounds = ["0.25", "-0.25", "0.317", "0.75", "0.25", "0.817"]
    code = cli.main([
        "reach", "--urdf", str(urdf), "--tip", "flange", "--bounds", *bounds, "--resolution", "0.25",
        "--restarts", "0", "--out", str(tmp_path / "urdf"), "--no-progress", "--no-figures",
    ])
    assert code == 0
    part = ReachMap.load(tmp_path / "urdf" / "reach.npz")
    assert part.shape == (3, 3, 3) and not (tmp_path / "urdf" / "reach_overview.png").exists()
    np.testing.assert_array_equal(part.success, coarse.success[5:8, 3:6, 4:7])


def test_cli_reach_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["reach", "--urdf", "arm.urdf", "--out", str(tmp_path)]) == 2
    assert "--tip" in capsys.readouterr().err
    assert cli.main(["reach", "--resolution", "-0.1", "--restarts", "0", "--out", str(tmp_path)]) == 2
    assert "resolution" in capsys.readouterr().err


def test_reach_argument_errors(pa10: rnnik.Robot) -> None:
    with pytest.raises(rnnik.SettingsError, match="resolution"):
        rnnik.reach(pa10, resolution=0.0)
    with pytest.raises(rnnik.SettingsError, match="resolution"):
        rnnik.reach(pa10, resolution=math.nan)
    with pytest.raises(rnnik.SettingsError, match="orientations"):
        rnnik.reach(pa10, orientations=-1)
    with pytest.raises(rnnik.SettingsError, match="restarts"):
        rnnik.reach(pa10, restarts=-2)
    with pytest.raises(rnnik.SettingsError, match="cap"):
        rnnik.reach(pa10, resolution=1e-5, orientations=64, restarts=0)
    with pytest.raises(rnnik.SettingsError, match="cap"):
        rnnik.reach(pa10, resolution=1e-6, restarts=0)
    with pytest.raises(rnnik.SettingsError, match="resolution"):
        rnnik.reach(pa10, resolution=5e-324, restarts=0)
    with pytest.raises(rnnik.SettingsError, match="cap"):
        grid_axes([0, 0, 0], [1, 1, 1], 5e-324)
    with pytest.raises(rnnik.SettingsError, match="resolution"):
        grid_axes([0, 0, 0], [1, 1, 1], 0.0)
    with pytest.raises(rnnik.SettingsError, match="ray"):
        rnnik.reach(pa10, ray=True, restarts=0)  # type: ignore[arg-type]
    with pytest.raises(rnnik.InputError, match="shape"):
        rnnik.reach(pa10, bounds=[0, 0, 0], restarts=0)
    with pytest.raises(rnnik.InputError, match="upper < lower on the y axis"):
        rnnik.reach(pa10, bounds=[[0, 0, 0], [1, -1, 1]], restarts=0)
    with pytest.raises(rnnik.InputError, match="q0"):
        rnnik.reach(pa10, q0=np.zeros(6), restarts=0)
    with pytest.raises(rnnik.InputError, match="limits"):
        rnnik.reach(pa10, q0=np.full(7, 3.5), restarts=0, resolution=0.5)


def test_blocks_do_not_change_the_map(pa10: rnnik.Robot, coarse: ReachMap) -> None:
    other = rnnik.reach(pa10, resolution=0.25, restarts=0, progress=False, block_cells=50, threads=1)
    np.testing.assert_array_equal(other.success, coarse.success)
    np.testing.assert_array_equal(other.manipulability, coarse.manipulability)


def test_tool_orientations() -> None:
    rotations = tool_orientations(64)
    assert rotations.shape == (64, 3, 3)
    eye = np.broadcast_to(np.eye(3), (64, 3, 3))
    np.testing.assert_allclose(np.swapaxes(rotations, 1, 2) @ rotations, eye, atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(rotations), 1.0, atol=1e-12)
    # 16 approach directions (the z columns) x 4 rolls: each direction 4 times in a row, the
    # rolls a quarter turn apart about it.
    approach = rotations[:, :, 2]
    directions = approach[::4]
    np.testing.assert_allclose(approach, np.repeat(directions, 4, axis=0), atol=1e-12)
    cosines = np.einsum("ij,ij->i", rotations[0::4, :, 0], rotations[1::4, :, 0])
    np.testing.assert_allclose(cosines, 0.0, atol=1e-12)
    # Spread over the sphere: no two directions within 30 degrees, the mean near zero.
    gram = directions @ directions.T - 2 * np.eye(16)
    assert np.degrees(np.arccos(gram.max())) > 30.0
    assert np.linalg.norm(directions.mean(axis=0)) < 0.1
    assert tool_orientations(7).shape == (7, 3, 3)  # a prime: 7 directions, 1 roll
    np.testing.assert_array_equal(tool_orientations(64), rotations)
    with pytest.raises(rnnik.SettingsError):
        tool_orientations(0)


def test_pose_cells(pa10: rnnik.Robot) -> None:
    solver = rnnik.Solver(pa10)
    bounds = [[0.25, -0.25, 0.317], [0.75, 0.25, 0.817]]
    m = rnnik.reach(pa10, resolution=0.25, orientations=8, restarts=0, bounds=bounds, progress=False)
    assert m.targets_per_cell == 8 and m.orientations.shape == (8, 3, 3)
    i, j, k = 1, 1, 1
    centre = np.array([m.x[i], m.y[j], m.z[k]])
    count = 0
    for rotation in m.orientations:
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = rotation, centre
        count += solver.solve(pose, default_start(pa10)).converged
    assert m.success[i, j, k] == count / 8
    assert np.all((m.success * 8) == np.round(m.success * 8))


def test_restarts(pa10: rnnik.Robot, coarse: ReachMap) -> None:
    m = rnnik.reach(pa10, resolution=0.25, restarts=8, seed=0, progress=False)
    assert m.restarts == 8
    # A restart only follows an unconverged attempt: cells can only gain.
    assert np.all(m.success >= coarse.success)


def test_reach_restarts_by_default(pa10: rnnik.Robot) -> None:
    assert rnnik.reach(pa10, resolution=0.5, progress=False).restarts == 8


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_draws_on_a_terminal_only() -> None:
    term = _Terminal()
    with ProgressBar(200, "solve_many", True, stream=term, min_interval=0.0) as bar:
        for done in (0, 50, 100, 100, 40, 200):
            bar.update(done)
        assert bar.done == 200
    text = term.getvalue()
    frames = text.split("\r")[1:]
    assert len(frames) == 5  # 0, 50, 100, 200, and the closing frame; repeats and regressions skip
    assert frames[1].startswith("solve_many [#######-") and " 50/200  25.0%" in frames[1]
    assert "ETA" in frames[1] and "elapsed" in frames[-1] and text.endswith("\n")
    assert "200/200 100.0%" in frames[-1]
    for enabled, stream in ((False, _Terminal()), (True, io.StringIO())):
        with ProgressBar(10, "x", enabled, stream=stream) as quiet:
            quiet.update(5)
        assert stream.getvalue() == "" and quiet.done == 5
    with pytest.raises(ValueError):
        ProgressBar(-1)


def test_progress_bar_line_and_eta() -> None:
    bar = ProgressBar(1000, "reach", stream=io.StringIO(), width=10)
    line = bar.line(250, 5.0)
    assert line == "reach [##--------] 250/1,000  25.0% 50/s ETA 15s"
    assert bar.line(1000, 125.0).endswith("8/s elapsed 2m05s")
    assert bar.line(0, 0.0).endswith("-/s ETA ?")
    assert [format_duration(s) for s in (0.4, 59.6, 61, 3600 * 2 + 7 * 60, math.inf)] == ["0s", "1m00s", "1m01s", "2h07m", "?"]


def test_progress_bar_is_thread_safe() -> None:
    term = _Terminal()
    bar = ProgressBar(8000, "t", True, stream=term, min_interval=0.0)

    def work(offset: int) -> None:
        for k in range(1000):
            bar.update(offset * 1000 + k + 1)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    bar.update(8000)
    bar.close()
    assert bar.done == 8000
    # Every frame is whole: no two threads wrote into one another's line.
    for frame in term.getvalue().split("\r")[1:]:
        assert frame.startswith("t [") and frame.rstrip("\n").endswith("\x1b[K")


def test_summarise_several_targets_per_cell(pa10: rnnik.Robot) -> None:
    from rnnik.reach import summarise

    solver = rnnik.Solver(pa10, obstacles=[rnnik.Sphere(center=(0.6, 0.0, 0.5), radius=0.1)])
    # Three cells of four targets each: 4, 2 and 0 of them reachable.
    reachable = [[0.5, 0.3, 0.6], [0.4, -0.4, 0.7], [-0.5, 0.2, 0.5], [0.3, 0.5, 0.9]]
    far = [[1.5, 0.0, 0.3], [0.0, -1.6, 0.3]]
    targets = np.array(reachable + reachable[:2] + far + far + far)
    sols = solver.solve_many(targets, default_start(pa10))
    assert [s.converged for s in sols] == [True] * 6 + [False] * 6
    success, clearance, manipulability = summarise(pa10, sols, 3)
    np.testing.assert_array_equal(success, [1.0, 0.5, 0.0])
    assert clearance[0] == max(s.min_clearance for s in sols[:4])
    assert clearance[1] == max(s.min_clearance for s in sols[4:6])
    index = [np.prod(np.linalg.svd(pa10.jacobian(s.q)[:3], compute_uv=False)) for s in sols[:6]]
    np.testing.assert_allclose(manipulability[:2], [max(index[:4]), max(index[4:6])], rtol=1e-10)
    assert np.isnan(clearance[2]) and np.isnan(manipulability[2])


def test_module_examples_run_and_names_are_documented() -> None:
    import doctest
    import inspect
    import sys

    import rnnik.progress

    reach_module = sys.modules["rnnik.reach"]
    for module in (reach_module, rnnik.progress):
        result = doctest.testmod(module, verbose=False)
        assert result.attempted >= 1 and result.failed == 0, module.__name__
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isclass(obj) or callable(obj):
                assert (obj.__doc__ or "").strip(), f"{module.__name__}.{name}"


def test_cli_reach_with_a_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "scene.json"
    sphere = {"type": "sphere", "name": "ball", "center": [0.5, 0.0, 0.567], "radius": 0.2}
    scene.write_text(json.dumps({"format": "rnnik-scene", "version": 1, "obstacles": [sphere]}), encoding="utf-8")
    args = ["reach", "--scene", str(scene), "--resolution", "0.25", "--restarts", "0", "--out", str(tmp_path),
            "--no-progress", "--no-figures"]
    if not hasattr(rnnik, "load_scene"):
        assert cli.main(args) == 2
        assert "load_scene" in capsys.readouterr().err
        return
    assert cli.main(args) == 0
    written = ReachMap.load(tmp_path / "reach.npz")
    direct = rnnik.reach(rnnik.Robot.pa10(), obstacles=[rnnik.Sphere(center=(0.5, 0.0, 0.567), radius=0.2)],
                         resolution=0.25, restarts=0, progress=False)
    np.testing.assert_array_equal(written.success, direct.success)
    assert written.success[6, 4, 5] == 0.0


def test_ctrl_c_stops_a_local_map_quickly() -> None:
    # time.monotonic is the system's monotonic clock on Linux, shared by both processes, so
    # the delay runs from the signal sent here to the exception caught there.
    code = """
        import time
        import rnnik

        print("mapping", flush=True)
        try:
            rnnik.reach(rnnik.Robot.pa10(), resolution=0.01, restarts=0, progress=False)
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted", time.monotonic(), flush=True)
    """
    out, err, sent, _, _ = interrupt_python(code, "mapping", 2.0)
    words = out.split()
    assert "interrupted" in words, (out, err)
    delay = float(words[words.index("interrupted") + 1]) - sent
    print(f"Ctrl-C on a local map: KeyboardInterrupt {delay * 1000:.0f} ms after SIGINT")
    assert 0.0 < delay < 2.0


def test_cells_beyond_the_reach_sphere_are_not_solved(pa10: rnnik.Robot, coarse: ReachMap,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    reach_module = sys.modules["rnnik.reach"]

    beyond = coarse.beyond_reach
    x, y, z = cell_grid(coarse)
    distance = np.sqrt(x**2 + y**2 + (z - SHOULDER[2]) ** 2)
    np.testing.assert_array_equal(beyond, distance > 1.0 + 1e-6)
    assert coarse.skipped_cells == int(beyond.sum()) == 472  # of 729
    assert np.all(coarse.success[beyond] == 0.0) and np.all(np.isnan(coarse.manipulability[beyond]))
    solved: list[np.ndarray] = []
    original = reach_module._reach_block

    def recording(solver: rnnik.Solver, centres: np.ndarray, *args: object) -> object:
        solved.append(centres)
        return original(solver, centres, *args)

    monkeypatch.setattr(reach_module, "_reach_block", recording)
    again = rnnik.reach(pa10, resolution=0.25, restarts=0, progress=False, block_cells=50)
    centres = np.vstack(solved)
    assert len(centres) == 729 - 472 and max(len(c) for c in solved) == 50
    assert np.linalg.norm(centres - SHOULDER, axis=1).max() <= 1.0 + 1e-6
    np.testing.assert_array_equal(again.success, coarse.success)


def test_reach_sphere_runs_match_a_brute_force_count() -> None:
    from rnnik.reach import _Blocks

    # An offset grid whose spacing does not divide the radius, so cells sit close to the sphere.
    axes = tuple(np.asarray(a) for a in grid_axes([-0.93, -0.41, -0.2], [0.88, 1.07, 1.31], 0.0731))
    centre, radius = np.array([0.011, 0.2, 0.317]), 0.9137
    blocks = _Blocks(axes, centre, radius, 97)
    x, y, z = np.meshgrid(*axes, indexing="ij")
    inside = (x - centre[0]) ** 2 + (y - centre[1]) ** 2 + (z - centre[2]) ** 2 <= radius**2
    flat = np.concatenate([f for f, _ in blocks])
    np.testing.assert_array_equal(flat, np.flatnonzero(inside))  # the same cells, in grid order
    assert blocks.cells == inside.sum() and sum(blocks.sizes) == blocks.cells and max(blocks.sizes) == 97
    every = _Blocks(axes, centre, None, 1000)
    assert every.cells == x.size


def test_a_prismatic_joint_keeps_every_cell() -> None:
    urdf = """<robot name="slide">
      <link name="base"/><link name="carriage"/><link name="arm"/><link name="tip"/>
      <joint name="j1" type="prismatic"><parent link="base"/><child link="carriage"/>
        <origin xyz="0 0 0.1"/><axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="1" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="carriage"/><child link="arm"/>
        <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j3" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="0.3 0 0"/></joint>
    </robot>"""
    robot = rnnik.Robot.from_urdf_string(urdf, tip_link="tip")
    m = rnnik.reach(robot, resolution=0.2, restarts=0, progress=False, bounds=[[-0.4, -0.4, 0.3], [1.0, 0.4, 0.3]])
    # The slide carries the arm past the sphere measured at one configuration: nothing is skipped.
    assert m.skipped_cells == 0
    assert m.success[m.x > 0.75].sum() > 0


def test_estimate_and_the_limits(pa10: rnnik.Robot, coarse: ReachMap, monkeypatch: pytest.MonkeyPatch) -> None:
    reach_module = sys.modules["rnnik.reach"]

    guess = reach_module.estimate(pa10, resolution=0.25, restarts=0, cores=2)
    assert (guess.shape, guess.cells, guess.solved_cells, guess.solves) == ((9, 9, 9), 729, 257, 257)
    assert guess.result_bytes == 729 * 24 and guess.cores == 2
    assert 1e-7 < guess.seconds_per_solve < 1e-2
    assert guess.seconds == pytest.approx(257 * guess.seconds_per_solve / 2)
    line = guess.describe()
    assert "729 cells, 257 within the reach sphere (472 beyond it are unreachable, not solved)" in line
    poses = reach_module.estimate(pa10, resolution=0.25, orientations=8, restarts=0)
    assert poses.solves == 257 * 8 and poses.targets_per_cell == 8
    # Past a limit: refused before anything is solved, unless forced.
    monkeypatch.setattr(reach_module, "MAX_SOLVES", 200)
    with pytest.raises(rnnik.SettingsError, match="257 solves .* above the limit of 200"):
        rnnik.reach(pa10, resolution=0.25, restarts=0, progress=False)
    forced = rnnik.reach(pa10, resolution=0.25, restarts=0, progress=False, force=True)
    np.testing.assert_array_equal(forced.success, coarse.success)
    monkeypatch.setattr(reach_module, "MAX_SOLVES", 10**8)
    monkeypatch.setattr(reach_module, "MAX_RESULT_BYTES", 1000)
    with pytest.raises(rnnik.SettingsError, match="17,496|0.0 GB, above the limit"):
        rnnik.reach(pa10, resolution=0.25, restarts=0, progress=False)


def test_huge_grids_are_refused_at_once() -> None:
    # In a child process: before the limits, a 1e12-cell grid built its block list (and a 4 mm
    # map with two orientations started 1.3e8 solves), far past this test's timeout.
    result = run_python(
        """
        import time
        import rnnik

        pa10 = rnnik.Robot.pa10()
        for kwargs in ({"resolution": 2e-4}, {"resolution": 0.004, "orientations": 2}):
            started = time.monotonic()
            try:
                rnnik.reach(pa10, restarts=0, progress=False, **kwargs)
                print("built")
            except rnnik.SettingsError as error:
                print(f"refused {time.monotonic() - started:.2f} {error}")
        """,
        timeout=90,
    )
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert len(lines) == 2 and all(line.startswith("refused") for line in lines), result.stdout
    assert "10001 x 10001 x 10001 = 1,000,300,030,001 cells" in lines[0] and "machine's" in lines[0]
    assert "solves" in lines[1] and "above the limit of 100,000,000" in lines[1] and "--force" in lines[1]
    assert all(float(line.split()[1]) < 10.0 for line in lines), lines


def test_old_maps_load_without_the_skip_count(coarse: ReachMap, tmp_path: Path) -> None:
    import dataclasses

    fields = {f.name: getattr(coarse, f.name) for f in dataclasses.fields(coarse) if f.name != "skipped_cells"}
    np.savez_compressed(tmp_path / "old.npz", **fields)
    assert ReachMap.load(tmp_path / "old.npz").skipped_cells == 0
    assert ReachMap.load(coarse.save(tmp_path / "new.npz")).skipped_cells == 472
