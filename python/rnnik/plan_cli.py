"""``python -m rnnik plan``: plan a whole Cartesian path for a URDF arm (or the shipped Panda)
among a scene, time it, and write the plan, the timed trajectory, figures and the viewer page.

The path is a CSV file, one waypoint per line: ``x,y,z`` (positions, m, world frame) or
``x,y,z,q1,q2,q3,q4`` (poses: the tool's orientation as a unit quaternion, in the order
``--quaternion-order`` names, ``xyzw`` by default). A first line that is not numbers is a header
and skipped; blank lines and lines starting with ``#`` are skipped. A value that does not parse,
a NaN, a line of another width or a quaternion whose norm is not 1 (to 1e-6) is an error naming
the line and the column.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from rnnik._rnnik import InputError

__all__ = ["read_path_csv", "add_plan_command", "run_plan"]

QUATERNION_NORM_TOL = 1e-6
"""How far from 1 a path quaternion's norm may be."""

_PLAN_DESCRIPTION = """\
Plan a whole Cartesian path: every waypoint within the tolerances, every joint step within
--max-joint-step-deg (7 by default), every clearance kept and every motion certified clear
(rnnik.Solver.plan), then time it under the robot's speed limits and --acceleration (TOPP-RA).
Writes into OUT:
  plan.json            valid, the search's report (branches, where each died, cold solves)
  trajectory.rnnik     the joint path with its diagnostics (rnnik.Trajectory.load)
  timed.csv            time, positions, velocities and accelerations per waypoint
  joint_trajectory.json  the shape of ROS trajectory_msgs/JointTrajectory
  plan_arm.png, plan_joints.png, plan_error.png, plan_clearance.png   figures
  plan_view.html       the 3-D viewer (needs plotly)
Exit code 0 when the plan is valid, 3 when no valid path was found (the files are still written,
for the branch that got furthest), 2 for bad input.
"""


def read_path_csv(path: Path, quaternion_order: str = "xyzw") -> npt.NDArray[np.float64]:
    """Reads a path CSV (see the module documentation).

    Args:
        path: the file.
        quaternion_order: ``"xyzw"`` or ``"wxyz"``.

    Returns:
        (N, 3) positions or (N, 4, 4) poses, N >= 2.

    Raises:
        InputError: the file cannot be read, or a line, a value or a quaternion is bad (named by
            line and column), or fewer than 2 waypoints.
    """
    if quaternion_order not in ("xyzw", "wxyz"):
        raise InputError(f"quaternion order must be xyzw or wxyz, got {quaternion_order!r}")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read the path file {path}: {error}") from None
    rows: list[list[float]] = []
    width: Optional[int] = None
    for number, fields in enumerate(csv.reader(text.splitlines()), start=1):
        if not fields or not "".join(fields).strip() or fields[0].lstrip().startswith("#"):
            continue
        values: list[float] = []
        for column, field in enumerate(fields, start=1):
            try:
                value = float(field)
            except ValueError:
                if not rows and width is None and column == 1:
                    values = []
                    break  # a header line
                raise InputError(f"{path} line {number}, column {column}: {field.strip()!r} is not a number") from None
            if not math.isfinite(value):
                raise InputError(f"{path} line {number}, column {column}: {field.strip()} is not finite")
            values.append(value)
        else:
            if len(values) not in (3, 7):
                raise InputError(
                    f"{path} line {number}: {len(values)} values; a waypoint is x,y,z or x,y,z and a quaternion (7)"
                )
            if width is not None and len(values) != width:
                raise InputError(f"{path} line {number}: {len(values)} values where the lines before have {width}")
            width = len(values)
            if width == 7:
                norm = math.sqrt(sum(v * v for v in values[3:]))
                if abs(norm - 1.0) > QUATERNION_NORM_TOL:
                    raise InputError(
                        f"{path} line {number}, columns 4-7: the quaternion's norm is {norm:.9g}, not 1 "
                        f"(to {QUATERNION_NORM_TOL:g})"
                    )
            rows.append(values)
            continue
        if width is None and not rows and not values:
            width = None  # the header: nothing to do
    if len(rows) < 2:
        raise InputError(f"{path}: {len(rows)} waypoint(s); a path needs at least 2")
    data = np.asarray(rows, dtype=np.float64)
    if data.shape[1] == 3:
        return data
    q = data[:, 3:] if quaternion_order == "xyzw" else data[:, [4, 5, 6, 3]]
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    poses = np.zeros((len(data), 4, 4))
    poses[:, 0, 0] = 1 - 2 * (y * y + z * z)
    poses[:, 0, 1] = 2 * (x * y - z * w)
    poses[:, 0, 2] = 2 * (x * z + y * w)
    poses[:, 1, 0] = 2 * (x * y + z * w)
    poses[:, 1, 1] = 1 - 2 * (x * x + z * z)
    poses[:, 1, 2] = 2 * (y * z - x * w)
    poses[:, 2, 0] = 2 * (x * z - y * w)
    poses[:, 2, 1] = 2 * (y * z + x * w)
    poses[:, 2, 2] = 1 - 2 * (x * x + y * y)
    poses[:, :3, 3] = data[:, :3]
    poses[:, 3, 3] = 1.0
    return poses


def add_plan_command(commands: Any) -> None:
    """Registers ``python -m rnnik plan``."""
    plan = commands.add_parser(
        "plan",
        help="plan a whole path, time it, write the plan, figures and the viewer",
        description=_PLAN_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    robot = plan.add_mutually_exclusive_group(required=True)
    robot.add_argument("--urdf", type=Path, help="the arm's URDF")
    robot.add_argument("--panda", action="store_true", help="the shipped Franka Panda")
    plan.add_argument("--tip", help="the URDF's tip link (needed with --urdf)")
    plan.add_argument("--base", help="the URDF's base link (default: its root)")
    plan.add_argument("--collision", choices=("segments", "hulls", "capsules"), default="hulls",
                      help="link geometry (default: hulls; segments for the paper's model)")
    plan.add_argument("--package-dir", type=Path, action="append", default=[],
                      help="a folder package:// names resolve in (repeatable)")
    plan.add_argument("--scene", type=Path, help="obstacles from a scene JSON file")
    plan.add_argument("--path", type=Path, required=True, help="the path CSV (x,y,z[,quaternion])")
    plan.add_argument("--quaternion-order", choices=("xyzw", "wxyz"), default="xyzw",
                      help="the quaternion columns' order (default: xyzw)")
    plan.add_argument("--max-joint-step-deg", type=float, default=7.0,
                      help="the largest step of a joint between waypoints, degrees (default: 7)")
    plan.add_argument("--acceleration", type=float, default=5.0,
                      help="joint acceleration limit for the timing, rad/s^2 (default: 5)")
    plan.add_argument("--safety-margin", type=float, default=0.01, help="clearance to obstacles, m (default: 0.01)")
    plan.add_argument("--no-self-collision", action="store_true", help="do not keep the links apart")
    plan.add_argument("--seed", type=int, default=0, help="the search's seed (default: 0)")
    plan.add_argument("--out", type=Path, default=Path("out"), help="output folder (default: out)")
    plan.add_argument("--no-figures", action="store_true", help="no PNGs")
    plan.add_argument("--no-html", action="store_true", help="no viewer page")


def run_plan(args: argparse.Namespace) -> int:
    """Runs ``python -m rnnik plan`` (see its description)."""
    import rnnik

    if args.urdf is not None and args.tip is None:
        raise InputError("--urdf needs --tip (the URDF's tip link)")
    if not (math.isfinite(args.max_joint_step_deg) and args.max_joint_step_deg > 0.0):
        raise InputError(f"--max-joint-step-deg must be finite and > 0, got {args.max_joint_step_deg}")
    if not (math.isfinite(args.acceleration) and args.acceleration > 0.0):
        raise InputError(f"--acceleration must be finite and > 0, got {args.acceleration}")
    targets = read_path_csv(args.path, args.quaternion_order)
    if args.panda:
        robot = rnnik.Robot.panda(collision=args.collision)
    else:
        robot = rnnik.Robot.from_urdf(args.urdf, tip_link=args.tip, base_link=args.base, collision=args.collision,
                                      package_dirs=[str(d) for d in args.package_dir])
    obstacles: Any = ()
    if args.scene is not None:
        obstacles = rnnik.load_scene(args.scene).obstacles
    solver = rnnik.Solver(robot, obstacles=list(obstacles), safety_margin=args.safety_margin,
                          self_collision=not args.no_self_collision, swept_check=True, restarts=16)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    plan = solver.plan(targets, max_joint_step=math.radians(args.max_joint_step_deg), seed=args.seed,
                       progress=True)
    report = plan.report
    (out / "plan.json").write_text(json.dumps({"valid": plan.valid, "report": report}, indent=2, default=str))
    print(f"wrote {out / 'plan.json'}")
    traj = plan.trajectory
    traj.save(out / "trajectory.rnnik")
    print(f"wrote {out / 'trajectory.rnnik'}")
    if len(traj) >= 2:
        limited = robot.with_limits(acceleration=np.full(robot.dof, args.acceleration))
        timed = traj.retime(robot=limited)
        timed.to_csv(out / "timed.csv")
        (out / "joint_trajectory.json").write_text(timed.to_json())
        print(f"wrote {out / 'timed.csv'}, {out / 'joint_trajectory.json'} ({timed.duration:.3f} s)")
    _figures(args, robot, obstacles, targets, traj, out)
    status = "valid" if plan.valid else f"not valid: {report['reason']}"
    print(f"{robot.name}: {len(targets)} waypoints, {len(report['branches'])} branches, "
          f"{report['cold_solves']} cold solves, {report['recoveries']} re-seeding rounds; {status}")
    return 0 if plan.valid else 3


def _figures(args: argparse.Namespace, robot: Any, obstacles: Any, targets: Any, traj: Any, out: Path) -> None:
    """The figures and the viewer page of the plan (what got planned, when it is short)."""
    from rnnik.scenarios import Scenario

    if len(traj) == 0:
        return
    positions = targets if targets.ndim == 2 else targets[:, :3, 3]
    n = len(traj)
    scenario = Scenario(name="plan", robot=robot, obstacles=tuple(obstacles), waypoints=targets[:n],
                        positions=positions[:n], q0=traj.q[0], dt=traj.dt or 1.0,
                        safety_margin=args.safety_margin, orientation_weights=(1.0, 1.0, 1.0),
                        self_collision=not args.no_self_collision)
    if not args.no_figures:
        import matplotlib

        matplotlib.use("Agg")
        from rnnik import plot

        for path in plot.save_scenario_figures(scenario, traj, out, prefix="plan"):
            print(f"wrote {path}")
    if not args.no_html:
        try:
            from rnnik import viewer

            viewer.write_html(out / "plan_view.html", robot, traj, list(obstacles), title="plan")
            print(f"wrote {out / 'plan_view.html'}")
        except ImportError as error:
            print(f"no viewer page: {error}")


def arc_scenario() -> tuple[Any, float]:
    """The demo's path-planning problem: the PA-10's flange along a horizontal arc around its
    base from 10 to 340 degrees of azimuth (radius 0.5 m, height 0.6 m, 120 waypoints, steps of
    at most 0.1 rad). The base joint turns +-177 degrees, so the arm facing the first waypoint
    (where a greedy tracker starts) runs out of range near the end of the arc, while the arm
    leaning back over its shoulder covers it all.

    Returns:
        The scenario (its ``q0`` the facing start) and the largest joint step (rad).
    """
    import rnnik
    from rnnik.scenarios import Scenario

    phi = np.radians(np.linspace(10.0, 340.0, 120))
    positions = np.stack([0.5 * np.cos(phi), 0.5 * np.sin(phi), np.full(len(phi), 0.6)], axis=1)
    robot = rnnik.Robot.pa10()
    facing = rnnik.Solver(robot, restarts=16).solve(positions[0], [0.17, 0.5, 0.0, 1.0, 0.0, 0.5, 0.0])
    scenario = Scenario(name="arc", robot=robot, obstacles=(), waypoints=positions, positions=positions,
                        q0=facing.q, dt=1.0, safety_margin=0.01)
    return scenario, 0.1


def demo_arc(out: Path, *, figures: bool = True, html: bool = True, dpi: int = 120) -> dict[str, Any]:
    """The demo's path-planning part: the arc of ``arc_scenario`` tracked greedily from the
    facing start (it fails) and planned whole (``Solver.plan``); writes ``arc_greedy_*`` and
    ``arc_plan_*`` figures and viewer pages and ``arc.json``.

    Returns:
        What ``arc.json`` holds: the greedy track's first failing waypoint, the plan's validity,
        its branches, re-seeding rounds and cost.
    """
    import rnnik

    scenario, step = arc_scenario()
    robot = scenario.robot
    stepped = rnnik.Solver(robot.with_limits(velocity=np.full(robot.dof, step)))
    greedy = stepped.track(scenario.waypoints, scenario.q0, dt=1.0)
    failing = np.flatnonzero(~greedy.converged)
    plan = rnnik.Solver(robot, restarts=16).plan(scenario.waypoints, max_joint_step=step)
    summary = {
        "waypoints": len(scenario.waypoints),
        "max_joint_step": step,
        "greedy_first_failure": int(failing[0]) if len(failing) else None,
        "greedy_converged": int(greedy.converged.sum()),
        "plan_valid": plan.valid,
        "plan_branches": len(plan.report["branches"]),
        "plan_recoveries": plan.report["recoveries"],
        "plan_cost": plan.report["cost"],
        "plan_max_step": float(np.max(np.abs(np.diff(plan.trajectory.q, axis=0)))) if len(plan.trajectory) > 1 else None,
    }
    (out / "arc.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {out / 'arc.json'}")
    for label, traj in (("greedy", greedy), ("plan", plan.trajectory)):
        if figures:
            import matplotlib

            matplotlib.use("Agg")
            from rnnik import plot

            for path in plot.save_scenario_figures(scenario, traj, out, prefix=f"arc_{label}", dpi=dpi):
                print(f"wrote {path}")
        if html:
            try:
                from rnnik import viewer

                viewer.write_html(out / f"arc_{label}_view.html", robot, traj, (), title=f"arc: {label}")
                print(f"wrote {out / f'arc_{label}_view.html'}")
            except ImportError as error:
                print(f"no viewer page: {error}")
    print(f"arc: greedy tracking fails at waypoint {summary['greedy_first_failure']} of {summary['waypoints']}; "
          f"the plan is {'valid' if plan.valid else 'not valid'} ({summary['plan_branches']} branches, "
          f"{summary['plan_recoveries']} re-seeding rounds)")
    return summary
