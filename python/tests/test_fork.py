"""A process forked after `solve_many` has run can use `solve_many` itself: the batch pool is
rebuilt per process (rayon's global pool would leave the child waiting forever for threads that
were never copied into it). Each check runs in a fresh interpreter with a timeout, so a hang
fails the test instead of stalling the run."""

from __future__ import annotations

from conftest import run_python

PRELUDE = """
import os, sys, time
import multiprocessing as mp
import numpy as np
import rnnik

q0 = np.radians([10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0])
solver = rnnik.Solver(rnnik.Robot.pa10(), obstacles=[rnnik.Sphere((0.6, 0.0, 0.5), 0.1)])
angles = np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)
targets = np.stack([0.5 + 0.1 * np.cos(angles), 0.1 * np.sin(angles), np.full(12, 0.5)], axis=1)

def batch(threads):
    return [s.q.tobytes() for s in solver.solve_many(targets, q0, threads=threads)]

# The parent uses every kind of pool first: one per core, an explicit count, the calling thread.
expected = batch(None)
assert batch(2) == expected and batch(1) == expected
"""


def test_solve_many_in_a_multiprocessing_fork_child() -> None:
    result = run_python(
        PRELUDE
        + """
def child(queue, threads):
    queue.put(batch(threads))

ctx = mp.get_context("fork")
for threads in (None, 2):
    queue = ctx.Queue()
    process = ctx.Process(target=child, args=(queue, threads))
    process.start()
    try:
        got = queue.get(timeout=60)
    except Exception:
        process.kill()  # a hung child must not outlive the test
        raise AssertionError(f"threads={threads}: the forked child hung in solve_many")
    process.join(60)
    assert process.exitcode == 0, process.exitcode
    assert got == expected, f"threads={threads}: the child's batch differs"
# The parent's own pool still works after its children.
assert batch(None) == expected
print("OK")
""",
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().endswith("OK"), result.stdout


def test_solve_many_in_an_os_fork_child_and_grandchild() -> None:
    result = run_python(
        PRELUDE
        + """
def wait(pid, seconds=60.0):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status)
        time.sleep(0.01)
    os.kill(pid, 9)
    raise AssertionError(f"forked process {pid} hung in solve_many")

pid = os.fork()
if pid == 0:
    code = 0
    try:
        if batch(None) != expected:
            code = 3
        # A grandchild, forked from a process whose own pool is now in use.
        grandchild = os.fork()
        if grandchild == 0:
            os._exit(0 if batch(None) == expected else 5)
        if wait(grandchild) != 0:
            code = 6
    except BaseException:
        code = 4
    os._exit(code)
assert wait(pid) == 0
print("OK")
""",
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().endswith("OK"), result.stdout
