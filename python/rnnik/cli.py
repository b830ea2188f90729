"""The command line: ``python -m rnnik demo`` and ``python -m rnnik view`` (also installed as
``rnnik``).

``demo`` tracks the paper's scenarios, writes four figures and an HTML viewer per scenario and
``metrics.json`` into the output folder, and prints a table of the metrics. ``view`` writes the
HTML viewer (``rnnik.viewer``) of a scenario or of a saved trajectory.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

from rnnik._address import ADDRESS_FORMS, parse_address
from rnnik._rnnik import INTEGRATORS, RnnikError, SettingsError, __version__

__all__ = ["main", "build_parser", "format_table"]

_DESCRIPTION = """\
rnnik plans joint paths for redundant robot arms with a projection recurrent neural network:
the flange follows a Cartesian path while the joints keep their position and speed limits and
every link keeps a safety margin from the obstacles.

commands:
  demo    track the scenarios (the paper's circle past a sphere and rectangle under one, the
          circle with the tool held at one orientation and a workcell with the PA-10; the
          Franka Panda over a table), write figures, HTML viewers and metrics.json, and print
          the metrics
  view    write the 3-D viewer of a planned path: one self-contained HTML file
  reach   build a reachability map of an arm (PA-10 or a URDF) among a scene: reach.npz and
          figures
  plan    plan a whole path for a URDF arm or the Panda among a scene, time it, and write the
          plan, the timed trajectory (CSV, JointTrajectory JSON), figures and the viewer
"""

_DEMO_DESCRIPTION = """\
Track the scenarios (100 waypoints, dt = 0.1 s, safety margin 0.01 m): with the PA-10 the
paper's circle and rectangle, circle_pose (the circle with the flange held at one orientation:
pose targets) and workcell (a table, a shelf, a pole and the floor, capsule links,
self-collision, a downward tool free about its axis); panda (the Franka Panda with the hulls of
its collision meshes, a table, two boxes and a shelf, self-collision), once with the obstacles
and once without them; and arc, a path planning problem (the PA-10 around its base, which
greedy tracking from the facing start cannot follow: tracked greedily and planned whole,
arc_greedy_* and arc_plan_* figures and pages, arc.json); and write into OUT:
  <scenario>_arm.png        arm postures, desired and reached flange path, obstacle
  <scenario>_joints.png     joint angles with their limits, joint speeds against their limits
  <scenario>_error.png      flange position (and orientation) error per waypoint (log scale)
  <scenario>_clearance.png  link-obstacle clearance with the safety margin, with and
                            without the obstacle constraint
  <scenario>_view.html      the 3-D viewer: the arm moving through the path past the
                            obstacle, with per-waypoint status and clearances (needs plotly;
                            one self-contained file, about 5 MB, opens without a network)
  metrics.json              a JSON array, one object per scenario, with the keys of
                            `cargo run --release --example scenarios -- --json`
"""


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def _number(least: float, strict: bool) -> Callable[[str], float]:
    """A finite number > ``least`` (``strict``) or >= it."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
        if not math.isfinite(value) or value < least or (strict and value == least):
            raise argparse.ArgumentTypeError(f"must be a finite number {'>' if strict else '>='} {least:g}, got {text}")
        return value

    return parse


def _ray_address(text: str) -> str:
    if text == "local":
        return text
    try:
        parse_address(text)
    except SettingsError as error:
        raise argparse.ArgumentTypeError(f"{error}; or 'local'") from None
    return text


def _writable_file(path: Path) -> Optional[str]:
    """Why ``path`` cannot be written as a file (None when it can), checked before the work."""
    folder = path.parent
    if path.is_dir():
        return f"{path} is a folder, not a file"
    if not folder.is_dir():
        return f"cannot write {path}: folder {folder} does not exist" if not folder.exists() else \
            f"cannot write {path}: {folder} is not a folder"
    if not os.access(folder, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        return f"cannot write {path}: permission denied"
    return None


def _writable_folder(path: Path) -> Optional[str]:
    """Makes the output folder ``path`` (and its parents) and says why it cannot be written
    (None when it can)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        return f"cannot make the output folder {path}: {error.strerror or error}"
    if not os.access(path, os.W_OK | os.X_OK):
        return f"cannot write into the output folder {path}: permission denied"
    return None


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
        choices=("circle", "rectangle", "circle_pose", "workcell", "panda", "arc", "all"),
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
    demo.add_argument("--dpi", type=_positive_int, default=120, help="resolution of the PNGs (default: 120)")
    _add_view_parser(commands)
    _add_reach_command(commands)
    from rnnik.plan_cli import add_plan_command

    add_plan_command(commands)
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

    names = scenarios.NAMES if args.scenario == "all" else () if args.scenario == "arc" else (args.scenario,)
    out: Path = args.out
    problem = _writable_folder(out)
    if problem is not None:
        return _fail(args, problem)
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
    if args.scenario in ("all", "arc"):
        from rnnik.plan_cli import demo_arc

        demo_arc(out, figures=not args.no_figures, html=not args.no_html, dpi=args.dpi)
    if not rows:
        return 0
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
    source.add_argument("--scenario", choices=("circle", "rectangle", "circle_pose", "workcell", "panda"),
                        help="track a scenario (as the demo does) and view it")
    source.add_argument("--trajectory", type=Path, metavar="FILE", help="a saved trajectory (Trajectory.save)")
    view.add_argument("--out", type=Path, required=True, metavar="FILE.html", help="the HTML file to write")
    view.add_argument("--scene", type=Path, metavar="FILE",
                      help="the obstacles of a saved trajectory: a scene file (rnnik.load_scene)")
    view.add_argument("--allow-outside-meshes", action="store_true",
                      help="let the scene's mesh files lie outside its folder (refused by default)")
    view.add_argument("--urdf", type=Path, metavar="FILE", help="the robot of a saved trajectory (default: PA-10)")
    view.add_argument("--tip", metavar="LINK", help="the URDF's tip link (required with --urdf)")
    view.add_argument("--base-link", metavar="LINK", help="the URDF's base link (default: its root)")
    view.add_argument("--safety-margin", type=_number(0.0, False), metavar="M",
                      help="link-obstacle margin to check a saved trajectory against, m (default: none)")
    view.add_argument("--self-margin", type=_number(0.0, False), metavar="M",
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
                          title=f"{scenario.name}: the {scenario.robot.name} past the obstacles",
                          safety_margin=scenario.safety_margin, waypoints=scenario.waypoints)
    except ImportError as error:
        print(f"note: no {path.name}: {error}", file=sys.stderr)
        return
    print(f"wrote {path} ({_size(path)} in {time.perf_counter() - start:.2f} s)")


def _view(args: argparse.Namespace) -> int:
    import rnnik
    from rnnik import scenarios, viewer

    # Before any tracking: a scenario takes seconds to track, and the page would be lost.
    problem = _writable_file(args.out)
    if problem is not None:
        return _fail(args, f"--out: {problem}")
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
        title = args.title or f"{scenario.name}: the {scenario.robot.name} past the obstacles"
    else:
        if args.urdf is not None and not args.tip:
            print("error: --urdf needs --tip (the tip link)", file=sys.stderr)
            return 2
        trajectory = rnnik.Trajectory.load(str(args.trajectory))
        robot = (rnnik.Robot.pa10() if args.urdf is None
                 else rnnik.Robot.from_urdf(str(args.urdf), tip_link=args.tip, base_link=args.base_link))
        obstacles = []
        if args.scene is not None:
            scene = rnnik.load_scene(str(args.scene), allow_outside=args.allow_outside_meshes)
            obstacles = scene.obstacles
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


def _fail(args: argparse.Namespace, message: str) -> int:
    """Reports bad input in one line, as argparse does (``prog command: error: ...``), and
    returns its exit code, 2."""
    text = " ".join(str(message).split())
    print(f"python -m rnnik {args.command}: error: {text}", file=sys.stderr)
    return 2


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs the command line with ``argv`` (default: ``sys.argv[1:]``) and returns the exit code:
    0 done, 2 bad input (a bad option, file, scene, robot, address or setting, said in one line
    on stderr), 1 a missing optional dependency, 3 a plan with no valid path, 130 Ctrl-C."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:
        # argparse has printed its usage and the error (or the help): the code, not an exit.
        return stop.code if isinstance(stop.code, int) else 2
    if args.command is None:
        parser.print_help()
        return 2
    try:
        if args.command == "demo":
            return _demo(args)
        if args.command == "view":
            return _view(args)
        if args.command == "reach":
            return _reach(args)
        if args.command == "plan":
            from rnnik.plan_cli import run_plan

            return run_plan(args)
    except (RnnikError, OSError) as error:
        # Bad input reaches here from the library (a setting, a file, a scene, an address):
        # its message says what is wrong, and a traceback would add nothing.
        return _fail(args, str(error) or type(error).__name__)
    except ImportError as error:
        print(f"python -m rnnik {args.command}: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"python -m rnnik {args.command}: interrupted", file=sys.stderr)
        return 130
    parser.error(f"unknown command {args.command}")
    return 2


_REACH_DESCRIPTION = """\
Build a reachability map: a grid of positions over the arm's reach (a box around a sphere of
the chain length about the shoulder, or --bounds), every cell solved cold from one start, as a
position or with K tool orientations (approach directions x rolls), with restarts. Writes into OUT:
  reach.npz           grid axes x, y, z (m), per-cell success fraction, best clearance (m),
                      best manipulability sqrt(det(Jp Jp^T)) (m), and the settings
  reach_overview.png  vertical and horizontal slices through the shoulder, manipulability,
                      the share of cells by success and the reachable volume
  reach_slices.png    horizontal slices of the success fraction
Cells beyond the reach sphere (the chain length about the shoulder) are marked unreachable
without a solve. The cost (cells, solves, memory, a rough time) is printed first; a map past 1e8
solves or 4 GiB is refused unless --force (--dry-run prints the estimate and stops).
"""


def _add_reach_command(commands: Any) -> None:
    """Registers ``python -m rnnik reach``."""
    reach = commands.add_parser(
        "reach",
        help="build a reachability map (reach.npz and figures)",
        description=_REACH_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    reach.add_argument("--urdf", type=Path, help="the arm's URDF (default: the PA-10)")
    reach.add_argument("--tip", help="the URDF's tip link (needed with --urdf)")
    reach.add_argument("--base", help="the URDF's base link (default: its root)")
    reach.add_argument("--scene", type=Path, help="obstacles from a scene JSON file")
    reach.add_argument("--allow-outside-meshes", action="store_true",
                       help="let the scene's mesh files lie outside its folder (refused by default)")
    reach.add_argument("--resolution", type=_number(0.0, True), default=0.05, help="grid spacing, m (default: 0.05)")
    reach.add_argument("--orientations", type=_count, default=0, metavar="K",
                       help="tool orientations per cell (default: 0, position only)")
    reach.add_argument("--restarts", type=_count, default=8, help="restarts per unconverged solve (default: 8)")
    reach.add_argument("--seed", type=_count, default=0, help="seed of the restart starts (default: 0)")
    reach.add_argument("--bounds", type=float, nargs=6, metavar=("X0", "Y0", "Z0", "X1", "Y1", "Z1"),
                       help="grid corners, m, world frame (default: around the reach sphere)")
    reach.add_argument("--safety-margin", type=_number(0.0, False), default=0.01,
                       help="clearance to obstacles, m (default: 0.01)")
    reach.add_argument("--ray", metavar="auto|local|ADDRESS", type=_ray_address,
                       help=f"spread the cells over Ray: start a local one (local) or join a cluster, {ADDRESS_FORMS}")
    reach.add_argument("--force", action="store_true",
                       help="build a map past the limits (1e8 solves, 4 GiB of map; see docs/scale.md)")
    reach.add_argument("--dry-run", action="store_true", help="print the estimate of the map's cost and stop")
    reach.add_argument("--out", type=Path, default=Path("out"), help="output folder (default: out)")
    reach.add_argument("--no-figures", action="store_true", help="write reach.npz only")
    reach.add_argument("--no-progress", action="store_true", help="no progress bar")
    reach.add_argument("--dpi", type=_positive_int, default=120, help="resolution of the PNGs (default: 120)")


def _reach(args: argparse.Namespace) -> int:
    import time

    import rnnik
    from rnnik.reach import estimate, reach, save_figures

    if args.urdf is not None:
        if args.tip is None:
            print("error: --urdf needs --tip (the URDF's tip link)", file=sys.stderr)
            return 2
        robot = rnnik.Robot.from_urdf(args.urdf, tip_link=args.tip, base_link=args.base)
    else:
        robot = rnnik.Robot.pa10()
    obstacles: Any = ()
    if args.scene is not None:
        scene = rnnik.load_scene(args.scene, allow_outside=args.allow_outside_meshes)
        obstacles = scene.obstacles
    bounds = None if args.bounds is None else [args.bounds[:3], args.bounds[3:]]
    settings: dict[str, Any] = {"obstacles": obstacles, "resolution": args.resolution,
                                "orientations": args.orientations, "restarts": args.restarts, "seed": args.seed,
                                "bounds": bounds, "safety_margin": args.safety_margin}
    guess = estimate(robot, **settings)
    print(f"estimate: {guess.describe()}", flush=True)
    guess.check(args.force)
    if args.dry_run:
        return 0
    out: Path = args.out
    # Before the work: a map can take hours, and then it would be lost.
    problem = _writable_folder(out)
    if problem is not None:
        return _fail(args, problem)
    started = time.perf_counter()
    result = reach(robot, ray=args.ray, progress=not args.no_progress, force=args.force, **settings)
    elapsed = time.perf_counter() - started
    print(f"wrote {result.save(out / 'reach.npz')}")
    if not args.no_figures:
        import matplotlib

        matplotlib.use("Agg")
        for path in save_figures(result, out, dpi=args.dpi):
            print(f"wrote {path}")
    cells = result.success.size
    solves = (cells - result.skipped_cells) * result.targets_per_cell
    print(
        f"{robot.name}: {result.shape[0]} x {result.shape[1]} x {result.shape[2]} = {cells:,} cells at "
        f"{result.resolution:g} m, {result.targets_per_cell} target(s) each: {solves:,} solves in {elapsed:.2f} s "
        f"({result.skipped_cells:,} cells beyond the reach sphere marked unreachable, not solved)"
    )
    print(
        f"fully reachable: {int((result.success >= 1).sum()):,} cells ({result.reachable_volume():.4g} m^3); "
        f"partly: {int(((result.success > 0) & (result.success < 1)).sum()):,}"
    )
    return 0
