"""rnnik.distributed: solve_many over Ray equals the local call; errors, Ctrl-C, the extra.

One local Ray cluster of 2 CPUs serves the whole module (scripts/test.sh installs the extra).
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import ray

import rnnik
import rnnik.distributed
from conftest import CIRCLE_Q0, interrupt_python, random_configurations, run_python
from rnnik import cli
from rnnik.reach import ReachMap, reach

# Every Solution field must take part in the comparison; solve_time is measured, so it varies.
_CORE_FIELDS = {
    "q", "converged", "status", "stop_reason", "position", "position_error", "min_clearance", "residual",
    "stationarity", "max_violation", "complementarity", "active_constraints", "multipliers", "clearances",
    "steps", "rejected_steps", "rhs_evals", "jacobian_evals",
}


@pytest.fixture(scope="module", autouse=True)
def cluster() -> Iterator[str]:
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    try:
        yield ray.get_runtime_context().gcs_address
    finally:
        ray.shutdown()


@pytest.fixture(scope="module")
def obstacle_solver() -> rnnik.Solver:
    obstacles = [rnnik.Sphere(center=(0.6, 0.0, 0.5), radius=0.1), rnnik.Sphere(center=(-0.3, 0.4, 0.9), radius=0.15)]
    return rnnik.Solver(rnnik.Robot.pa10(), obstacles=obstacles, safety_margin=0.01)


def solution_fields(solution: rnnik.Solution) -> dict[str, object]:
    names = {n for n in dir(solution) if not n.startswith("_") and not callable(getattr(solution, n))}
    assert _CORE_FIELDS <= names, f"fields missing from Solution: {_CORE_FIELDS - names}"
    return {n: getattr(solution, n) for n in sorted(names - {"solve_time"})}


def assert_same(a: rnnik.Solution, b: rnnik.Solution, where: int) -> None:
    fa, fb = solution_fields(a), solution_fields(b)
    for name, value in fa.items():
        other = fb[name]
        if isinstance(value, np.ndarray):
            assert value.dtype == other.dtype and np.array_equal(value, other, equal_nan=True), (where, name)
        elif isinstance(value, float):
            assert value == other or (math.isnan(value) and math.isnan(other)), (where, name, value, other)
        else:
            assert value == other, (where, name, value, other)


def free_cpus_within(seconds: float) -> float:
    """Waits until the cluster shows both CPUs free (its resource view lags the tasks by up to
    about a second) and returns how long that took, s; fails after ``seconds``."""
    started = time.monotonic()
    while ray.available_resources().get("CPU", 0.0) != 2.0:
        assert time.monotonic() - started < seconds, ray.available_resources()
        time.sleep(0.05)
    return time.monotonic() - started


def workspace_targets(count: int, seed: int) -> np.ndarray:
    """Positions over the PA-10's reach and past it, so every status turns up."""
    rng = np.random.default_rng(seed)
    return rng.uniform([-1.1, -1.1, -0.8], [1.1, 1.1, 1.4], size=(count, 3))


def test_solve_many_equals_local_field_by_field(obstacle_solver: rnnik.Solver) -> None:
    pa10 = obstacle_solver.robot
    targets = workspace_targets(20_000, seed=90)
    seeds = random_configurations(pa10, 20_000, seed=91, fraction=0.5)
    local = obstacle_solver.solve_many(targets, seeds)
    statuses = {s.status for s in local}
    assert {"converged", "target_not_reached"} <= statuses
    assert 0.3 < np.mean([s.converged for s in local]) < 0.9
    for chunk_size in (4096, 777):
        remote = rnnik.distributed.solve_many(obstacle_solver, targets, seeds, chunk_size=chunk_size, progress=False)
        assert len(remote) == len(local)
        for k, (a, b) in enumerate(zip(remote, local)):
            assert_same(a, b, k)
    # One start for every target (q0s of shape (dof,)) is shipped whole with each chunk.
    shared = rnnik.distributed.solve_many(obstacle_solver, targets[:3000], CIRCLE_Q0, chunk_size=1000, progress=False)
    for k, (a, b) in enumerate(zip(shared, obstacle_solver.solve_many(targets[:3000], CIRCLE_Q0))):
        assert_same(a, b, k)


def test_comparison_catches_a_difference(obstacle_solver: rnnik.Solver) -> None:
    # The field check above must be able to fail: another start changes the solutions.
    targets = workspace_targets(50, seed=92)
    a = obstacle_solver.solve_many(targets, CIRCLE_Q0)
    b = obstacle_solver.solve_many(targets, CIRCLE_Q0 + 0.01)
    with pytest.raises(AssertionError):
        for k, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, k)


def test_input_order_is_kept(obstacle_solver: rnnik.Solver) -> None:
    pa10 = obstacle_solver.robot
    # Reachable targets from per-target starts, in chunks of 7: 43 tasks that finish in any order.
    targets = pa10.fk(random_configurations(pa10, 300, seed=93, fraction=0.5))
    seeds = random_configurations(pa10, 300, seed=94, fraction=0.5)
    remote = rnnik.distributed.solve_many(obstacle_solver, targets, seeds, chunk_size=7, progress=False)
    converged = np.array([s.converged for s in remote])
    assert converged.mean() > 0.8
    reached = np.array([s.position for s in remote])
    np.testing.assert_allclose(reached[converged], targets[converged], atol=1e-9)
    for k in (0, 6, 7, 150, 299):
        assert_same(remote[k], obstacle_solver.solve(targets[k], seeds[k]), k)
    assert rnnik.distributed.solve_many(obstacle_solver, np.zeros((0, 3)), CIRCLE_Q0) == []


def _local_error(solver: rnnik.Solver, targets: object, q0s: object) -> BaseException:
    with pytest.raises(Exception) as caught:
        solver.solve_many(targets, q0s)
    return caught.value


@pytest.mark.parametrize("case", ["nan_target", "q0_outside", "q0_rows", "target_shape"])
def test_bad_input_raises_the_local_error_before_any_task(obstacle_solver: rnnik.Solver, case: str) -> None:
    targets = workspace_targets(20_000, seed=95)
    q0s: np.ndarray = np.tile(CIRCLE_Q0, (20_000, 1))
    if case == "nan_target":
        targets[12_345, 1] = np.nan
    elif case == "q0_outside":
        q0s[17_000, 3] = 4.0
    elif case == "q0_rows":
        q0s = q0s[:-1]
    else:
        targets = targets[:, :2]
    local = _local_error(obstacle_solver, targets, q0s)
    assert isinstance(local, rnnik.InputError)
    started = time.monotonic()
    with pytest.raises(type(local)) as caught:
        rnnik.distributed.solve_many(obstacle_solver, targets, q0s, chunk_size=100, progress=False)
    assert str(caught.value) == str(local)
    # Raised by the check, before any chunk was shipped: far quicker than solving 200 tasks.
    assert time.monotonic() - started < 1.0
    # The cluster is free and answers.
    free_cpus_within(5.0)
    ok = rnnik.distributed.solve_many(obstacle_solver, np.tile([0.5, 0.2, 0.6], (10, 1)), CIRCLE_Q0, progress=False)
    assert all(s.converged for s in ok)


def test_check_batch_matches_solve_many(obstacle_solver: rnnik.Solver) -> None:
    good = workspace_targets(5, seed=96)
    assert obstacle_solver.check_batch(good, CIRCLE_Q0) is None
    assert obstacle_solver.check_batch(good, np.tile(CIRCLE_Q0, (5, 1))) is None
    bad_cases = [
        (np.vstack([good, [[0.1, np.inf, 0.2]]]), CIRCLE_Q0),
        (good, np.tile(CIRCLE_Q0, (4, 1))),
        (good, CIRCLE_Q0[:6]),
        (good.ravel(), CIRCLE_Q0),
        (good, np.full(7, 10.0)),
    ]
    for targets, q0s in bad_cases:
        local = _local_error(obstacle_solver, targets, q0s)
        with pytest.raises(type(local)) as caught:
            obstacle_solver.check_batch(targets, q0s)
        assert str(caught.value) == str(local)


def test_pose_targets(obstacle_solver: rnnik.Solver) -> None:
    pa10 = obstacle_solver.robot
    q = random_configurations(pa10, 2000, seed=97, fraction=0.5)
    poses = pa10.fk_pose(q)
    local = obstacle_solver.solve_many(poses, CIRCLE_Q0)
    remote = rnnik.distributed.solve_many(obstacle_solver, poses, CIRCLE_Q0, chunk_size=300, progress=False)
    assert len(remote) == 2000
    for k, (a, b) in enumerate(zip(remote, local)):
        assert_same(a, b, k)


def test_restart_solver() -> None:
    solver = rnnik.Solver(rnnik.Robot.pa10(), restarts=4, seed=3)
    targets = workspace_targets(3000, seed=98)
    local = solver.solve_many(targets, CIRCLE_Q0)
    remote = rnnik.distributed.solve_many(solver, targets, CIRCLE_Q0, chunk_size=500, progress=False)
    assert max(s.attempts for s in local) > 1
    for k, (a, b) in enumerate(zip(remote, local)):
        assert_same(a, b, k)


def test_reach_over_ray_equals_local() -> None:
    pa10 = rnnik.Robot.pa10()
    obstacles = [rnnik.Sphere(center=(0.5, 0.0, 0.6), radius=0.15)]
    local = reach(pa10, obstacles=obstacles, resolution=0.2, restarts=0, progress=False)
    remote = reach(pa10, obstacles=obstacles, resolution=0.2, restarts=0, progress=False, ray="local", block_cells=97)
    for name in ("success", "clearance", "manipulability"):
        np.testing.assert_array_equal(getattr(remote, name), getattr(local, name), err_msg=name)
    assert 0.2 < local.success.mean() < 0.5


def test_cli_reach_over_ray(tmp_path: Path) -> None:
    args = ["reach", "--resolution", "0.25", "--restarts", "0", "--no-progress", "--no-figures"]
    assert cli.main([*args, "--ray", "local", "--out", str(tmp_path / "ray")]) == 0
    assert cli.main([*args, "--out", str(tmp_path / "local")]) == 0
    remote, local = ReachMap.load(tmp_path / "ray" / "reach.npz"), ReachMap.load(tmp_path / "local" / "reach.npz")
    np.testing.assert_array_equal(remote.success, local.success)
    np.testing.assert_array_equal(remote.manipulability, local.manipulability)
    assert remote.success.sum() > 100


def test_argument_checks(obstacle_solver: rnnik.Solver) -> None:
    targets = workspace_targets(10, seed=99)
    with pytest.raises(rnnik.SettingsError, match="chunk_size"):
        rnnik.distributed.solve_many(obstacle_solver, targets, CIRCLE_Q0, chunk_size=0)
    with pytest.raises(rnnik.SettingsError, match="cpus_per_task"):
        rnnik.distributed.solve_many(obstacle_solver, targets, CIRCLE_Q0, cpus_per_task=0)
    with pytest.raises(rnnik.SettingsError, match="max_retries"):
        rnnik.distributed.solve_many(obstacle_solver, targets, CIRCLE_Q0, max_retries=-1)


def test_ctrl_c_cancels_the_tasks_quickly(cluster: str) -> None:
    code = f"""
        import time
        import numpy as np, ray, rnnik, rnnik.distributed

        ray.init(address={cluster!r}, log_to_driver=False, configure_logging=False)
        solver = rnnik.Solver(rnnik.Robot.pa10(), obstacles=[rnnik.Sphere((0.6, 0.0, 0.5), 0.1)])
        rng = np.random.default_rng(0)
        targets = rng.uniform([-1.1, -1.1, -0.8], [1.1, 1.1, 1.4], size=(1_500_000, 3))
        print("solving", flush=True)
        started = time.monotonic()
        try:
            rnnik.distributed.solve_many(solver, targets, np.zeros(7), chunk_size=5000, progress=False)
            print("finished", time.monotonic() - started, flush=True)
        except KeyboardInterrupt:
            raised = time.monotonic()
            print("interrupted", raised, raised - started, flush=True)
            # The cancelled tasks give their CPUs back.
            for _ in range(200):
                if ray.available_resources().get("CPU", 0.0) == 2.0:
                    break
                time.sleep(0.05)
            print("freed", time.monotonic() - raised, ray.available_resources().get("CPU", 0.0), flush=True)
    """
    out, err, sent, exited, _ = interrupt_python(code, "solving", 3.0)  # 3 s: tasks are running
    lines = {line.split()[0]: line.split()[1:] for line in out.splitlines() if line.strip()}
    assert "interrupted" in lines, (out, err)
    # time.monotonic is the system's monotonic clock on Linux, shared by both processes.
    delay, ran = float(lines["interrupted"][0]) - sent, float(lines["interrupted"][1])
    freed_after, cpus = float(lines["freed"][0]), float(lines["freed"][1])
    print(f"Ctrl-C: KeyboardInterrupt {delay * 1000:.0f} ms after SIGINT (after {ran:.1f} s of solving); "
          f"CPUs back after {freed_after:.2f} s more; process gone {exited:.2f} s after SIGINT")
    assert 0.0 < delay < 2.0
    assert cpus == 2.0 and freed_after < 5.0
    free_cpus_within(5.0)


def test_import_without_ray_says_what_to_install() -> None:
    result = run_python(
        """
        import sys
        sys.modules["ray"] = None  # as if Ray were not installed
        import rnnik
        assert "ray" not in sys.modules or sys.modules["ray"] is None
        m = rnnik.reach(rnnik.Robot.pa10(), resolution=0.4, restarts=0, progress=False)
        print("local reach", m.success.shape)
        try:
            import rnnik.distributed
        except ImportError as error:
            print("ImportError:", error)
        """
    )
    assert result.returncode == 0, result.stderr
    assert "local reach (7, 7, 7)" in result.stdout
    assert "ImportError: rnnik.distributed needs Ray" in result.stdout
    assert "pip install rnnik[ray]" in result.stdout


def test_import_rnnik_does_not_import_ray() -> None:
    result = run_python(
        """
        import sys
        import rnnik, rnnik.reach, rnnik.progress, rnnik.cli
        print("ray" in sys.modules)
        """
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "False"


def test_cpus_per_task_above_every_node_raises_at_once(cluster: str) -> None:
    # In a child process joined to the 2-CPU cluster, so that a call that never returns (Ray
    # keeps a 3-CPU task pending for ever) fails this test by its timeout instead of hanging it.
    result = run_python(
        f"""
        import time
        import numpy as np, rnnik, rnnik.distributed

        solver = rnnik.Solver(rnnik.Robot.pa10())
        started = time.monotonic()
        try:
            rnnik.distributed.solve_many(solver, np.tile([0.5, 0.1, 0.6], (10, 1)), np.zeros(7),
                                         address={cluster!r}, cpus_per_task=3, progress=False)
            print("returned")
        except rnnik.SettingsError as error:
            print("SettingsError", time.monotonic() - started, error)
        """,
        timeout=90,
    )
    assert result.returncode == 0, result.stderr
    words = result.stdout.split()
    assert words[0] == "SettingsError", result.stdout
    assert "cpus_per_task = 3" in result.stdout and "CPUs per node: 2" in result.stdout, result.stdout
    assert float(words[1]) < 20.0  # the join itself; no task was submitted
    free_cpus_within(5.0)


def test_address_forms_are_checked_before_ray() -> None:
    from rnnik._address import parse_address

    assert parse_address("ray://127.0.0.1:10001").client
    assert (parse_address("head.example:6379").host, parse_address("head.example:6379").port) == ("head.example", 6379)
    assert parse_address("[::1]:6379").host == "::1"
    assert parse_address("auto").host is None
    bad = ["garbage", "ray://:10001", "ray://head", "http://head:10001", "head:0", "head:99999", "head:port",
           "999.1.1.1:6379", "-head:6379", "ray://head:10001/x", ""]
    for address in bad:
        with pytest.raises(rnnik.SettingsError, match="Ray address"):
            parse_address(address)
        # Raised by the form check even though this process already has Ray.
        with pytest.raises(rnnik.SettingsError, match="Ray address"):
            rnnik.distributed.connect(address)
    with pytest.raises(rnnik.SettingsError, match="must be a string"):
        parse_address(6379)
    with pytest.raises(rnnik.SettingsError, match="timeout"):
        rnnik.distributed.connect("auto", timeout=0)
    with pytest.raises(rnnik.SettingsError, match="Ray address"):
        reach(rnnik.Robot.pa10(), resolution=0.5, restarts=0, ray="garbage", progress=False)


_BAD_ADDRESS = """
    import os, socket, sys, threading, time
    import rnnik, rnnik.distributed

    address = sys.argv[1]
    if "SILENT" in address:
        # A port that accepts connections and never says a word: Ray waits on it for minutes.
        server = socket.create_server(("127.0.0.1", 0))
        held = []
        threading.Thread(target=lambda: [held.append(server.accept()) for _ in range(100)], daemon=True).start()
        address = address.replace("SILENT", f"127.0.0.1:{server.getsockname()[1]}")
    started = time.monotonic()
    try:
        rnnik.distributed.connect(address, timeout=float(sys.argv[2]))
        print("connected")
    except rnnik.distributed.ClusterError as error:
        assert isinstance(error, rnnik.RnnikError) and isinstance(error, ConnectionError)
        print("ClusterError", time.monotonic() - started, error)
"""


def _connect_in_child(address: str, timeout: float) -> tuple[float, str]:
    import subprocess
    import textwrap

    # Ray's token authentication off, as on a cluster that runs without it: with it on, Ray
    # refuses an address at once for want of a token, before it would wait on the port.
    env = dict(__import__("os").environ, RAY_AUTH_MODE="disabled")
    result = subprocess.run([sys.executable, "-c", textwrap.dedent(_BAD_ADDRESS), address, str(timeout)],
                            capture_output=True, text=True, timeout=120, env=env)
    assert result.returncode == 0, result.stderr
    words = result.stdout.split()
    assert words and words[0] == "ClusterError", (result.stdout, result.stderr[-2000:])
    return float(words[1]), result.stdout


@pytest.mark.parametrize("address", ["127.0.0.1:1", "ray://127.0.0.1:1"])
def test_connect_to_a_closed_port_fails_at_once(address: str) -> None:
    elapsed, text = _connect_in_child(address, 30.0)
    assert elapsed < 2.0 and "nothing listens at 127.0.0.1:1 (connection refused)" in text, text


@pytest.mark.parametrize("address", ["SILENT", "ray://SILENT"])
def test_connect_to_a_silent_port_times_out(address: str) -> None:
    elapsed, text = _connect_in_child(address, 3.0)
    print(f"{address}: ClusterError after {elapsed:.2f} s with a 3 s timeout")
    assert 3.0 <= elapsed < 6.0 and "no Ray cluster answered within 3 s (timeout)" in text, text


def test_ray_client_is_installed() -> None:
    # ray:// needs Ray's client (grpcio), which the extra pins.
    import grpc  # noqa: F401

    requirements = (Path(__file__).resolve().parents[1] / "requirements-ray.txt").read_text(encoding="utf-8")
    assert "grpcio==" in requirements
    pyproject = (Path(__file__).resolve().parents[2] / "pyproject.toml").read_text(encoding="utf-8")
    assert 'ray = ["ray[client]==2.61.0"]' in pyproject


def test_reach_over_ray_makes_blocks_as_tasks_are_submitted(monkeypatch: pytest.MonkeyPatch) -> None:
    reach_module = sys.modules["rnnik.reach"]
    outstanding: list[int] = []
    original = reach_module._Chunks.__getitem__

    def counting(self: object, k: int) -> object:
        chunk = original(self, k)
        outstanding.append(len(self.flat))  # type: ignore[attr-defined]
        return chunk

    monkeypatch.setattr(reach_module._Chunks, "__getitem__", counting)
    pa10 = rnnik.Robot.pa10()
    remote = reach(pa10, resolution=0.25, restarts=0, progress=False, ray="local", block_cells=3)
    local = reach(pa10, resolution=0.25, restarts=0, progress=False)
    np.testing.assert_array_equal(remote.success, local.success)
    # 257 solved cells in 86 blocks, at most 8 in flight (4 per CPU of the 2-CPU cluster, at least 8).
    assert len(outstanding) == 86 and max(outstanding) <= 8, outstanding
