"""The command line: ``python -m rnnik demo`` and ``python -m rnnik view`` (also installed as
``rnnik``).

``demo`` tracks the paper's scenarios, writes four figures and an HTML viewer per scenario and
``metrics.json`` into the output folder, and prints a table of the metrics. ``view`` writes the
HTML viewer (``rnnik.viewer``) of a scenario or of a saved trajectory.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any, Optional, Sequence

from rnnik._rnnik import INTEGRATORS, RnnikError, __version__

__all__ = ["main", "build_parser", "format_table"]

_DESCRIPTION = """\
rnnik plans joint paths for redundant robot arms with a projection recurrent neural network:
the flange follows a Cartesian path while the joints keep their position and speed limits and
every link keeps a safety margin from the obstacles.

commands:
  demo    track the scenarios (the paper's circle past a sphere and rectangle under one, and
          the circle with the tool held at one orientation) with the PA-10, write figures,
          HTML viewers and metrics.json, and print the metrics
  view    write the 3-D viewer of a planned path: one self-contained HTML file
"""

_DEMO_DESCRIPTION = """\
Track the scenarios with the PA-10 (100 waypoints, dt = 0.1 s, safety margin 0.01 m): the
paper's circle and rectangle, and circle_pose (the circle with the flange held at one
orientation: pose targets),
once with the obstacle and once without it, and write into OUT:
  <scenario>_arm.png        arm postures, desired and reached flange path, obstacle
  <scenario>_joints.png     joint angles with their limits, joint speeds against their limits
  <scenario>_error.png      flange position (and orientation) error per waypoint (log scale)
  <scenario>_clearance.png  link-obstacle clearance with the safety margin, with and
                            without the obstacle constraint
  <scenario>_view.html      the 3-D viewer: the arm moving through the path past the
                            obstacle, with per-waypoint status and clearances (needs plotly;
                            one self-contained file, about 5 MB, opens without a network)
  metrics.json              a JSON array, one object per scenario, with the keys of
                            `cargo run --release --example paper_scenarios -- --json`
"""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m rnnik``."""
    parser = argparse.ArgumentParser(
        prog="python -m rnnik",
        description=_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"rnnik {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    demo = commands.add_parser(
        "demo",
        help="track the paper's scenarios, write figures and metrics.json",
        description=_DEMO_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    demo.add_argument(
        "--scenario",
        choices=("circle", "rectangle", "circle_pose", "all"),
        default="all",
        help="which scenario to run (default: all)",
    )
    demo.add_argument("--out", type=Path, default=Path("out"), help="output folder (default: out)")
    demo.add_argument(
        "--integrator",
        choices=INTEGRATORS,
        default="rosenbrock",
        help="network integrator (default: rosenbrock, the fast one; dopri5 is the paper's baseline)",
    )
    demo.add_argument("--no-figures", action="store_true", help="write metrics.json only")
    demo.add_argument("--no-html", action="store_true", help="write no HTML viewers")
    demo.add_argument("--dpi", type=int, default=120, help="resolution of the PNGs (default: 120)")
    _add_view_parser(commands)
    return parser


def _cell(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.4g}" if abs(value) >= 1e-3 or value == 0.0 else f"{value:.2e}"
    return str(value)


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    """The metrics as a text table: one column per scenario, one line per metric."""
    if not rows:
        return ""
    keys = list(rows[0].keys())
    width = max(len(k) for k in keys)
    header = " " * width + "".join(f"  {str(r['scenario']):>14}" for r in rows)
    lines = [header]
    for key in keys:
        if key == "scenario":
            continue
        lines.append(f"{key:<{width}}" + "".join(f"  {_cell(r[key]):>14}" for r in rows))
    return "\n".join(lines)


def _demo(args: argparse.Namespace) -> int:
    # Figures go to files only: no display is needed or used.
    import matplotlib

    matplotlib.use("Agg")
    from rnnik import metrics, plot, scenarios

    names = scenarios.NAMES if args.scenario == "all" else (args.scenario,)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for name in names:
        scenario = scenarios.by_name(name)
        run = metrics.run_scenario(scenario, integrator=args.integrator)
        rows.append(run.metrics())
        if not args.no_figures:
            files = plot.save_scenario_figures(
                scenario,
                run.trajectory,
                out,
                unconstrained_clearance=run.unconstrained_clearance,
                position_tol=1e-9,
                dpi=args.dpi,
            )
            for path in files:
                print(f"wrote {path}")
            if not args.no_html:
                _demo_view(scenario, run.trajectory, out / f"{name}_view.html")
    metrics_path = out / "metrics.json"
    metrics_path.write_text(json.dumps(rows, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {metrics_path}")
    print()
    print(format_table(rows))
    return 0


_VIEW_DESCRIPTION = """\
Write the 3-D viewer of a planned path: one self-contained HTML file (every script inline, no
network needed to open it) that plays the arm through the path with the obstacles drawn, with
play / pause, a time slider, a speed factor, and per waypoint the status, position and
orientation error and clearances, marking the waypoints that fail a check.

  python -m rnnik view --scenario circle --out circle.html
  python -m rnnik view --trajectory path.rnnik --scene cell.json --out path.html
  python -m rnnik view --trajectory path.rnnik --urdf arm.urdf --tip tool0 --out path.html

A saved trajectory (Trajectory.save) is drawn with the PA-10 unless --urdf gives the robot.
"""


def _add_view_parser(commands: Any) -> None:
    view = commands.add_parser(
        "view",
        help="write the 3-D viewer of a planned path (one HTML file)",
        description=_VIEW_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    source = view.add_mutually_exclusive_group(required=True)
    source.add_argument("--scenario", choices=("circle", "rectangle", "circle_pose"),
                        help="track a scenario (as the demo does) and view it")
    source.add_argument("--trajectory", type=Path, metavar="FILE", help="a saved trajectory (Trajectory.save)")
    view.add_argument("--out", type=Path, required=True, metavar="FILE.html", help="the HTML file to write")
    view.add_argument("--scene", type=Path, metavar="FILE",
                      help="the obstacles of a saved trajectory: a scene file (rnnik.load_scene)")
    view.add_argument("--urdf", type=Path, metavar="FILE", help="the robot of a saved trajectory (default: PA-10)")
    view.add_argument("--tip", metavar="LINK", help="the URDF's tip link (required with --urdf)")
    view.add_argument("--base-link", metavar="LINK", help="the URDF's base link (default: its root)")
    view.add_argument("--safety-margin", type=float, metavar="M",
                      help="link-obstacle margin to check a saved trajectory against, m (default: none)")
    view.add_argument("--self-margin", type=float, metavar="M",
                      help="link-link margin to check a saved trajectory against, m (default: none)")
    view.add_argument("--integrator", choices=INTEGRATORS, default="rosenbrock",
                      help="network integrator for --scenario (default: rosenbrock)")
    view.add_argument("--title", help="the page title")


def _size(path: Path) -> str:
    return f"{path.stat().st_size / 1e6:.1f} MB"


def _demo_view(scenario: Any, trajectory: Any, path: Path) -> None:
    """The demo's HTML viewer of one scenario; skipped, with a note, when plotly is missing."""
    from rnnik import viewer

    start = time.perf_counter()
    try:
        viewer.write_html(path, scenario.robot, trajectory, scenario.obstacles,
                          title=f"{scenario.name}: the PA-10 past the obstacle",
                          safety_margin=scenario.safety_margin, waypoints=scenario.waypoints)
    except ImportError as error:
        print(f"note: no {path.name}: {error}", file=sys.stderr)
        return
    print(f"wrote {path} ({_size(path)} in {time.perf_counter() - start:.2f} s)")


def _view(args: argparse.Namespace) -> int:
    import rnnik
    from rnnik import scenarios, viewer

    if args.scenario is not None:
        if args.scene or args.urdf:
            print("error: --scene and --urdf go with --trajectory, not --scenario", file=sys.stderr)
            return 2
        from rnnik import metrics

        scenario = scenarios.by_name(args.scenario)
        # Tracked exactly as the demo tracks it (the scenario's own solver settings).
        trajectory: Any = metrics.run_scenario(scenario, integrator=args.integrator).trajectory
        robot, obstacles = scenario.robot, list(scenario.obstacles)
        margin = scenario.safety_margin if args.safety_margin is None else args.safety_margin
        waypoints: Any = scenario.waypoints
        title = args.title or f"{scenario.name}: the PA-10 past the obstacle"
    else:
        load = getattr(rnnik.Trajectory, "load", None)
        if load is None:
            print("error: this build of rnnik cannot load saved trajectories", file=sys.stderr)
            return 1
        if args.urdf is not None and not args.tip:
            print("error: --urdf needs --tip (the tip link)", file=sys.stderr)
            return 2
        trajectory = load(str(args.trajectory))
        robot = (rnnik.Robot.pa10() if args.urdf is None
                 else rnnik.Robot.from_urdf(str(args.urdf), tip_link=args.tip, base_link=args.base_link))
        obstacles = []
        if args.scene is not None:
            load_scene = getattr(rnnik, "load_scene", None)
            if load_scene is None:
                print("error: this build of rnnik cannot load scene files", file=sys.stderr)
                return 1
            scene = load_scene(str(args.scene))
            obstacles = list(getattr(scene, "obstacles", scene))
        margin, waypoints = args.safety_margin, None
        title = args.title or f"{args.trajectory.name} ({robot.name})"
    start = time.perf_counter()
    try:
        path = viewer.write_html(args.out, robot, trajectory, obstacles, title=title, safety_margin=margin,
                                 self_margin=args.self_margin, waypoints=waypoints)
    except ImportError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    print(f"wrote {path} ({_size(path)} in {time.perf_counter() - start:.2f} s)")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs the command line with ``argv`` (default: ``sys.argv[1:]``) and returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        if args.command == "demo":
            return _demo(args)
        if args.command == "view":
            return _view(args)
    except RnnikError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    except OSError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    parser.error(f"unknown command {args.command}")
    return 2
