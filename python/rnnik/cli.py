"""The command line: ``python -m rnnik demo`` (also installed as ``rnnik``).

``demo`` tracks the paper's scenarios, writes four figures per scenario and ``metrics.json`` into
the output folder, and prints a table of the metrics.
"""

from __future__ import annotations

import argparse
import json
import sys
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
          the circle with the tool held at one orientation) with the PA-10, write figures and
          metrics.json, and print the metrics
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
    demo.add_argument("--dpi", type=int, default=120, help="resolution of the PNGs (default: 120)")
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
    metrics_path = out / "metrics.json"
    metrics_path.write_text(json.dumps(rows, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {metrics_path}")
    print()
    print(format_table(rows))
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
    except RnnikError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    parser.error(f"unknown command {args.command}")
    return 2
