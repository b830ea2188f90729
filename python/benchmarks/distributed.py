#!/usr/bin/env python3
"""Solves per second locally and through Ray on this machine, Ray's overhead per task, and what
a 1 cm reachability map of the PA-10 with 64 orientations per cell costs.

Not part of CI. Needs the ray extra (``pip install -r python/requirements-ray.txt``); run from
the repository root with the venv active::

    python python/benchmarks/distributed.py            # about two minutes on 2 cores
    python python/benchmarks/distributed.py --quick    # smaller batches, one timed pass

Workloads (PA-10, no obstacle, every solve from ``default_start`` of ``rnnik/reach.py``):

* ``map``: the cell centres of the reach job's default grid at 5 cm (a box around the sphere of
  the chain length about the shoulder: reachable and unreachable cells as the job meets them).
* ``reachable``: FK of random configurations (fixed seed), as in the peer comparison.

Local runs call ``Solver.solve_many`` with 1 thread and with one per core; Ray runs call
``rnnik.distributed.solve_many`` on a local Ray instance of all cores, after a warm-up call that
starts its workers. Every time is the median of ``--repeat`` passes. The estimate multiplies
the measured per-solve cost of the map workload (pose targets when this build takes them, else
positions, said so in the output) by the solves of a 1 cm map, and adds the measured per-task
overhead for the tasks such a map needs.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time
from typing import Any, Callable

import numpy as np

import rnnik
import rnnik.distributed
from rnnik.reach import _cell_targets, default_bounds, default_start, grid_axes, tool_orientations


def median_time(run: Callable[[], Any], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        run()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as handle:
            for line in handle:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def map_cells(robot: rnnik.Robot, resolution: float) -> np.ndarray:
    shoulder, radius = default_bounds(robot)
    half = math.ceil(radius / resolution - 1e-9)
    axes = grid_axes(shoulder - half * resolution, shoulder + half * resolution, resolution)
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="smaller batches, one timed pass")
    parser.add_argument("--repeat", type=int, default=3, help="timed passes per measurement (default 3)")
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args()
    repeat = 1 if args.quick else args.repeat
    cores = os.cpu_count() or 1
    robot = rnnik.Robot.pa10()
    solver = rnnik.Solver(robot)
    q0 = default_start(robot)
    rng = np.random.default_rng(7)
    cells = map_cells(robot, 0.10 if args.quick else 0.05)
    lower, upper = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
    configurations = (lower + upper) / 2 + (upper - lower) / 4 * rng.uniform(-1.0, 1.0, (len(cells), robot.dof))
    reachable = robot.fk(configurations)
    out: dict[str, Any] = {
        "nproc": cores,
        "cpu": cpu_model(),
        "date": time.strftime("%Y-%m-%d"),
        "ray": __import__("ray").__version__,
        "targets": len(cells),
    }
    print(f"nproc {cores}, {out['cpu']}, Ray {out['ray']}, {out['date']}; {len(cells):,} targets per workload")

    local: dict[str, dict[str, float]] = {}
    for name, targets in (("map", cells), ("reachable", reachable)):
        solver.solve_many(targets[:1000], q0)
        one = median_time(lambda: solver.solve_many(targets, q0, threads=1), repeat)
        every = median_time(lambda: solver.solve_many(targets, q0), repeat)
        local[name] = {"us_per_solve_1_thread": 1e6 * one / len(targets), "solves_per_s_1": len(targets) / one,
                       "solves_per_s_all": len(targets) / every}
        print(f"local {name:9s}: {1e6 * one / len(targets):7.2f} us per solve on 1 thread "
              f"({len(targets) / one:,.0f}/s); {cores} threads {len(targets) / every:,.0f}/s")
    out["local"] = local

    # What a Solution costs to cross the object store: pickled in the task, unpickled here.
    import pickle

    sols = solver.solve_many(reachable[:20_000], q0)
    dump = median_time(lambda: pickle.dumps(sols, protocol=5), repeat)
    blob = pickle.dumps(sols, protocol=5)
    load = median_time(lambda: pickle.loads(blob), repeat)
    out["pickle"] = {"us_dump": 1e6 * dump / len(sols), "us_load": 1e6 * load / len(sols), "bytes": len(blob) / len(sols)}
    print(f"Solution pickle: {1e6 * dump / len(sols):.1f} us to pickle, {1e6 * load / len(sols):.1f} us to unpickle, "
          f"{len(blob) / len(sols):.0f} bytes ({len(sols):,} in one list)")

    # Where the map's time goes: converged and unconverged solves apart.
    sols = solver.solve_many(cells, q0)
    hit = np.array([s.converged for s in sols])
    t_hit = median_time(lambda: solver.solve_many(cells[hit], q0, threads=1), repeat) / max(1, hit.sum())
    t_miss = median_time(lambda: solver.solve_many(cells[~hit], q0, threads=1), repeat) / max(1, (~hit).sum())
    out["map_split"] = {"converged_fraction": float(hit.mean()), "us_converged": 1e6 * t_hit, "us_unconverged": 1e6 * t_miss}
    print(f"map split: {100 * hit.mean():.1f}% converge at {1e6 * t_hit:.2f} us, the rest at {1e6 * t_miss:.2f} us (1 thread)")

    import ray

    ray.init(num_cpus=cores, include_dashboard=False, log_to_driver=False, configure_logging=False)
    try:
        rnnik.distributed.solve_many(solver, cells[:20_000], q0, chunk_size=1000, progress=False)  # warm-up
        distributed: dict[str, dict[str, float]] = {}
        for name, targets in (("map", cells), ("reachable", reachable)):
            for chunk in (1024, 4096, 16384):
                t = median_time(
                    lambda: rnnik.distributed.solve_many(solver, targets, q0, chunk_size=chunk, progress=False), repeat
                )
                distributed[f"{name}/{chunk}"] = {"solves_per_s": len(targets) / t, "tasks": math.ceil(len(targets) / chunk)}
                print(f"ray   {name:9s} chunk {chunk:6d}: {len(targets) / t:,.0f}/s "
                      f"({len(targets) / t / local[name]['solves_per_s_all']:.2f}x local)")
        out["ray"] = distributed
        # Overhead per task: tasks of one target each, so the solve itself is negligible.
        tiny = cells[:400]
        t = median_time(lambda: rnnik.distributed.solve_many(solver, tiny, q0, chunk_size=1, progress=False), repeat)
        out["task_overhead_ms_wall"] = 1e3 * t / len(tiny)
        out["task_overhead_ms_cpu"] = 1e3 * t * cores / len(tiny)
        print(f"ray per task: {1e3 * t / len(tiny):.2f} ms of wall time ({1e3 * t * cores / len(tiny):.2f} ms of a "
              f"CPU) per one-target task, {len(tiny)} tasks on {cores} CPUs")
        # The reach job itself, locally and over Ray (blocks return per-cell summaries only).
        resolution = 0.10 if args.quick else 0.05
        t_local = median_time(lambda: rnnik.reach(robot, resolution=resolution, restarts=0, progress=False), repeat)
        t_ray = median_time(
            lambda: rnnik.reach(robot, resolution=resolution, restarts=0, progress=False, ray="local"), repeat
        )
        out["reach"] = {"cells": len(cells), "local_s": t_local, "ray_s": t_ray}
        print(f"reach {resolution * 100:g} cm, {len(cells):,} cells: {t_local:.3f} s local, {t_ray:.3f} s over Ray")
    finally:
        ray.shutdown()

    # The estimate: a 1 cm map, 64 orientations per cell.
    grid = map_cells(robot, 0.01)
    solves = len(grid) * 64
    sample = cells[:: max(1, len(cells) // 400)]
    try:
        targets: np.ndarray = _cell_targets(sample, tool_orientations(64))
        t = median_time(lambda: solver.solve_many(targets, q0, threads=1), repeat)
        cost, kind = t / len(targets), f"pose targets (measured on {len(targets):,}: {len(sample)} cells x 64)"
    except rnnik.InputError:
        targets = cells
        cost, kind = local["map"]["us_per_solve_1_thread"] * 1e-6, "position targets (this build takes no poses)"
    # Restarts (8, the reach job's default) rerun only unconverged solves.
    try:
        restarting = rnnik.Solver(robot, restarts=8, seed=0)  # type: ignore[call-arg]
        t = median_time(lambda: restarting.solve_many(targets, q0, threads=1), repeat)
        restart_factor, restart_kind = (t / len(targets)) / cost, "measured on the same targets"
    except TypeError:
        split = out["map_split"]
        mean = split["converged_fraction"] * split["us_converged"] + (1 - split["converged_fraction"]) * split["us_unconverged"]
        worst = split["converged_fraction"] * split["us_converged"] + (1 - split["converged_fraction"]) * 9 * split["us_unconverged"]
        restart_factor, restart_kind = worst / mean, "upper bound: every unconverged solve runs 9 attempts"
    out["restarts_8_factor"] = {"factor": restart_factor, "kind": restart_kind}
    print(f"restarts = 8 multiply the cost by {restart_factor:.2f} ({restart_kind})")
    tasks = solves / 4096
    one_machine = solves * cost / cores
    cluster = solves * cost / 100 + tasks * out["task_overhead_ms_cpu"] * 1e-3 / 100
    out["estimate"] = {"cells": len(grid), "solves": solves, "us_per_solve": 1e6 * cost, "cost_kind": kind,
                       "one_machine_h": one_machine / 3600, "cluster_100_h": cluster / 3600,
                       "with_restarts_one_machine_h": restart_factor * one_machine / 3600,
                       "with_restarts_cluster_100_h": restart_factor * cluster / 3600}
    print(f"1 cm map: {len(grid):,} cells x 64 = {solves:,} solves at {1e6 * cost:.2f} us per solve per core "
          f"({kind}): {one_machine / 3600:.2f} h on {cores} cores, {cluster / 60:.1f} min on 100 cores "
          f"(with {tasks:,.0f} tasks of 4096 targets); with 8 restarts x{restart_factor:.2f}: "
          f"{restart_factor * one_machine / 3600:.2f} h and {restart_factor * cluster / 60:.1f} min")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(out, handle, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
