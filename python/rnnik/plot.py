"""Matplotlib figures of a tracked path: arm postures in 3-D, joint angles against their limits,
the tracking error and the link-obstacle clearance.

Every function takes an existing ``ax`` (or ``fig``) or makes a new figure with pyplot, and returns
what it drew on. ``save_scenario_figures`` draws on plain ``matplotlib.figure.Figure`` objects, so it
needs no display and leaves pyplot's state alone (the Agg backend is used to write the PNGs).

Joint angles are drawn in degrees (prismatic joints in m); everything else in m and s. A robot with
link bodies (``Robot.collision_geometry`` other than ``"segments"``: hulls, fitted capsules or the
user's) is drawn with them, one translucent surface per shown posture in that posture's colour.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional, Sequence, Union

import matplotlib
import numpy as np
import numpy.typing as npt
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.colors import LightSource
from mpl_toolkits.mplot3d import Axes3D
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from rnnik import _geometry
from rnnik._rnnik import Robot, Trajectory

__all__ = [
    "plot_arm_3d",
    "plot_joints",
    "plot_tracking_error",
    "plot_clearance",
    "save_scenario_figures",
    "FIGURE_NAMES",
    "LINK_BODIES_GID",
]

FIGURE_NAMES: tuple[str, ...] = ("arm", "joints", "error", "clearance")
"""The figures ``save_scenario_figures`` writes, as ``{prefix}_{name}.png``."""

_OBSTACLE_COLOR = "tab:red"
_PLANE_COLOR = "0.5"
_MARGIN_COLOR = "tab:red"
_FREE_COLOR = "tab:orange"
_BODY_ALPHA = 0.22
LINK_BODIES_GID = "rnnik-link-bodies"
"""The ``gid`` of the surfaces (``Poly3DCollection``) that ``plot_arm_3d`` draws for the link
bodies, one per shown posture, so that a caller can find (or restyle) them among the obstacles."""


def _times(count: int, dt: Optional[float]) -> tuple[npt.NDArray[np.float64], str]:
    """x values for waypoints 0..count-1: (k + 1) dt in s, or the waypoint index without dt."""
    if dt is None:
        return np.arange(count, dtype=np.float64), "waypoint"
    return np.asarray((np.arange(count) + 1.0) * float(dt), dtype=np.float64), "time (s)"


def _new_axes(ax: Optional[Axes]) -> Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.figure(figsize=(8.0, 4.5)).add_subplot()


def _new_axes_3d(ax: Optional[Axes3D]) -> Axes3D:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    axes = plt.figure(figsize=(8.0, 6.8)).add_subplot(projection="3d")
    assert isinstance(axes, Axes3D)
    return axes


def _draw_obstacles(ax: Axes3D, obstacles: Sequence[object], meshes: Sequence[_geometry.Mesh],
                    center: npt.NDArray[np.float64], half: float) -> None:
    """Draws every obstacle shape as a translucent mesh; a half-space as a square across the view
    (centred on the projection of ``center``, half side ``half``)."""
    for index, (shape, mesh) in enumerate(zip(obstacles, meshes)):
        plane = mesh.kind == "HalfSpace"
        if plane:
            mesh = _geometry.obstacle_mesh(shape, index, plane_half_size=half, plane_center=center)
        if len(mesh.faces) == 0:
            # A shape of no size (a sphere of radius 0): a point.
            ax.scatter(*mesh.vertices.mean(axis=0), color=_OBSTACLE_COLOR, marker="x", depthshade=False)
            continue
        collection = Poly3DCollection(
            mesh.vertices[mesh.faces],
            facecolors=_PLANE_COLOR if plane else _OBSTACLE_COLOR,
            linewidths=0.0,
            alpha=0.18 if plane else 0.28,
            shade=True,
            lightsource=LightSource(azdeg=225.0, altdeg=45.0),
        )
        ax.add_collection3d(collection)


def _draw_link_bodies(ax: Axes3D, mesh: _geometry.Mesh, color: object) -> None:
    """Draws a posture's merged link bodies as one translucent surface."""
    if len(mesh.faces) == 0:
        return
    collection = Poly3DCollection(
        mesh.vertices[mesh.faces],
        facecolors=color,
        linewidths=0.0,
        alpha=_BODY_ALPHA,
        shade=True,
        lightsource=LightSource(azdeg=225.0, altdeg=45.0),
    )
    collection.set_gid(LINK_BODIES_GID)
    ax.add_collection3d(collection)


def _posture_points(segments: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The polyline through a posture's link segments, shape (k + 1, 3) (or more where segments
    do not meet end to start)."""
    points = [segments[0, 0]]
    for start, end in segments:
        if np.linalg.norm(start - points[-1]) > 1e-9:
            points.append(start)
        points.append(end)
    return np.array(points)


def plot_arm_3d(
    robot: Robot,
    trajectory: Trajectory,
    waypoints: npt.ArrayLike,
    obstacles: Sequence[object] = (),
    ax: Optional[Axes3D] = None,
    every: int = 10,
    *,
    dt: Optional[float] = None,
    title: Optional[str] = None,
) -> Axes3D:
    """Arm postures along the path, the desired and the reached flange path, and the obstacles.

    Each shown posture is drawn as the polyline of its link segments (the joints as dots) and,
    for a robot with link bodies, as its bodies (``Robot.link_bodies``, meshed by
    ``rnnik._geometry``) merged into one translucent ``Poly3DCollection`` in the posture's colour,
    with ``gid`` ``LINK_BODIES_GID``.

    Args:
        robot: the robot that tracked the path.
        trajectory: the tracked path (``Solver.track``).
        waypoints: the desired flange path, shape (N, 3), m, base frame.
        obstacles: the obstacle shapes (spheres, capsules, half-spaces, boxes, cylinders, convex
            hulls, triangle meshes), drawn as translucent surfaces; a half-space as a square
            across the view.
        ax: a 3-D axes to draw on (``projection="3d"``); None makes a new figure.
        every: draw the arm at every ``every``-th waypoint (and at the last one).
        dt: time between waypoints, s, for the colour scale (default: ``trajectory.dt``).
        title: the axes title (default: a description of the plot).

    Returns:
        The axes drawn on.
    """
    ax = _new_axes_3d(ax)
    waypoints = np.asarray(waypoints, dtype=np.float64).reshape(-1, 3)
    q = np.asarray(trajectory.q)
    count = len(q)
    dt = trajectory.dt if dt is None else dt
    times, time_label = _times(count, dt)
    cloud = [waypoints]
    # Mesh (and so check) every shape before drawing anything.
    obstacles = list(obstacles)
    meshes = _geometry.obstacle_meshes(obstacles)
    bodies = _geometry.has_link_bodies(robot)

    if len(waypoints):
        ax.plot(*waypoints.T, color="black", linestyle="--", linewidth=1.2, label="desired path")
    if count:
        flange = np.asarray(robot.fk(q)).reshape(-1, 3)
        ax.plot(*flange.T, color="tab:blue", linewidth=1.8, alpha=0.8, label="flange path (reached)")
        step = max(1, int(every))
        shown = sorted(set(range(0, count, step)) | {count - 1})
        segments = np.asarray(robot.link_segments(q[shown]))
        cmap = matplotlib.colormaps["viridis"]
        norm = matplotlib.colors.Normalize(vmin=float(times[0]), vmax=float(max(times[-1], times[0] + 1e-12)))
        for k, posture in zip(shown, segments):
            points = _posture_points(posture)
            base = np.array([[points[0, 0], points[0, 1], 0.0], points[0]])
            ax.plot(*base.T, color="0.55", linewidth=3.0, solid_capstyle="round")
            ax.plot(*points.T, color=cmap(norm(times[k])), linewidth=2.2, marker="o", markersize=3.0)
            cloud.append(points)
            cloud.append(base)
            if bodies:
                mesh = _geometry.merge_meshes(_geometry.link_body_meshes(robot, q[k]), name="link bodies",
                                              kind="link")
                _draw_link_bodies(ax, mesh, cmap(norm(times[k])))
                cloud.append(mesh.vertices)
        mappable = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
        ax.figure.colorbar(mappable, ax=ax, shrink=0.6, pad=0.1, label=f"arm posture at {time_label}")
    if len(waypoints):
        ax.scatter(*waypoints[0], color="black", marker="o", s=30, depthshade=False, label="first waypoint")

    # Equal scale on all axes, so the sphere looks round and the links keep their lengths.
    if not count:
        # Nothing tracked: frame the arm at its zero posture.
        cloud.append(np.asarray(robot.link_segments(np.clip(np.zeros(robot.dof), robot.lower, robot.upper))).reshape(-1, 3))
    cloud.append(_geometry.bounding_points(meshes, skip_kinds={"HalfSpace"}))
    allpoints = np.vstack(cloud)
    low, high = allpoints.min(axis=0), allpoints.max(axis=0)
    centre, half = (low + high) / 2.0, max(float(np.max(high - low)) / 2.0, 1e-3) * 1.05
    _draw_obstacles(ax, obstacles, meshes, centre, half)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], color=matplotlib.colormaps["viridis"](0.5), linewidth=2.2, marker="o",
                          markersize=3.0, label=f"arm links (every {max(1, int(every))} waypoints)"))
    handles.append(Line2D([], [], color="0.55", linewidth=3.0, label="base column (fixed)"))
    if bodies and count:
        handles.append(Patch(color=matplotlib.colormaps["viridis"](0.5), alpha=0.4,
                             label=f"link bodies ({robot.collision_geometry})"))
    if obstacles:
        handles.append(Patch(color=_OBSTACLE_COLOR, alpha=0.35, label="obstacle"))
    ax.legend(handles=handles, loc="upper left", fontsize="small")
    ax.set_title(title if title is not None else f"{robot.name}: arm postures along the path")
    return ax


def _joint_scale(kind: str) -> tuple[float, str]:
    return (180.0 / math.pi, "deg") if kind == "revolute" else (1.0, "m")


def plot_joints(
    robot: Robot,
    trajectory: Trajectory,
    dt: Optional[float] = None,
    *,
    q0: Optional[npt.ArrayLike] = None,
    fig: Optional[Figure] = None,
    title: Optional[str] = None,
) -> Figure:
    """Joint values against time, one panel per joint with its limit bands, and the joint speeds
    as a fraction of their limits.

    Args:
        robot: the robot that tracked the path.
        trajectory: the tracked path.
        dt: time between waypoints, s (default: ``trajectory.dt``; without one the x axis is the
            waypoint index and no speeds are drawn).
        q0: the start configuration, shape (dof,), rad or m: drawn at t = 0 and used for the
            speed of the first step.
        fig: the figure to draw on (its axes are replaced); None makes a new figure.
        title: the figure title.

    Returns:
        The figure.
    """
    q = np.asarray(trajectory.q)
    dof = robot.dof
    dt = trajectory.dt if dt is None else dt
    times, time_label = _times(len(q), dt)
    if q0 is not None and dt is not None:
        q = np.vstack([np.asarray(q0, dtype=np.float64).reshape(1, dof), q])
        times = np.concatenate([[0.0], times])
    panels = dof + (1 if dt is not None else 0)
    cols = 2 if panels > 3 else 1
    rows = math.ceil(panels / cols)
    if fig is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(10.0, 1.9 * rows + 0.8))
    fig.clear()
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False).ravel()
    lower, upper = robot.lower, robot.upper
    banded = False

    for i, ax in enumerate(axes[:dof]):
        scale, unit = _joint_scale(robot.joint_kinds[i])
        values = q[:, i] * scale if len(q) else np.zeros(0)
        lo, hi = lower[i] * scale, upper[i] * scale
        ax.plot(times, values, color="tab:blue", linewidth=1.6, label="joint value")
        if len(values):
            vmin, vmax = float(values.min()), float(values.max())
            pad = max(0.15 * (vmax - vmin), 5.0 if unit == "deg" else 0.01)
            view_lo, view_hi = vmin - pad, vmax + pad
        else:
            view_lo, view_hi = -1.0, 1.0
        # Draw the limits where they fall inside the view, and say where they are anyway.
        for limit, side in ((lo, "below"), (hi, "above")):
            if not math.isfinite(limit):
                continue
            if view_lo <= limit <= view_hi:
                ax.axhline(limit, color=_MARGIN_COLOR, linestyle="--", linewidth=1.0)
            if side == "below" and limit > view_lo:
                ax.axhspan(view_lo, limit, color=_MARGIN_COLOR, alpha=0.15)
                banded = True
            if side == "above" and limit < view_hi:
                ax.axhspan(limit, view_hi, color=_MARGIN_COLOR, alpha=0.15)
                banded = True
        ax.set_ylim(view_lo, view_hi)
        limits = f"limits [{lo:.0f}, {hi:.0f}] {unit}" if unit == "deg" else f"limits [{lo:.3g}, {hi:.3g}] m"
        ax.set_title(f"{robot.joint_names[i]}  ({limits})", fontsize="small")
        ax.set_ylabel(f"angle ({unit})" if unit == "deg" else "position (m)")
        ax.grid(True, alpha=0.3)

    if dt is not None:
        ax = axes[dof]
        if len(q) >= 2:
            ratio = np.abs(np.diff(q, axis=0)) / (robot.velocity_limits * float(dt))
            for i in range(dof):
                ax.plot(times[1:], ratio[:, i], linewidth=1.0, label=robot.joint_names[i])
        ax.axhline(1.0, color=_MARGIN_COLOR, linestyle="--", linewidth=1.0, label="speed limit")
        # Head room above the limit line for the legend.
        ax.set_ylim(0.0, 1.5)
        ax.set_ylabel("|dq| / (v_max dt)")
        ax.set_title("joint speeds as a fraction of their limits", fontsize="small")
        ax.legend(fontsize="x-small", ncol=4, loc="upper right")
        ax.grid(True, alpha=0.3)
    for ax in axes[panels:]:
        ax.set_visible(False)
    for ax in axes[max(0, panels - cols): panels]:
        ax.set_xlabel(time_label)
        ax.xaxis.set_tick_params(labelbottom=True)
    handles: list[Artist] = [Line2D([], [], color="tab:blue", linewidth=1.6, label="joint value")]
    if banded:
        handles.append(Patch(color=_MARGIN_COLOR, alpha=0.3, label="outside the joint limits"))
    else:
        handles.append(Patch(color="none", label="joint limits: out of view (see the titles)"))
    fig.legend(handles=handles, loc="upper right", fontsize="small")
    fig.suptitle(title if title is not None else f"{robot.name}: joint values", x=0.02, ha="left")
    fig.tight_layout()
    return fig


def plot_tracking_error(
    trajectory: Trajectory,
    dt: Optional[float] = None,
    ax: Optional[Axes] = None,
    *,
    position_tol: Optional[float] = None,
    title: Optional[str] = None,
) -> Axes:
    """Flange position error at each waypoint, log scale.

    Args:
        trajectory: the tracked path.
        dt: time between waypoints, s (default: ``trajectory.dt``; none: waypoint index).
        ax: the axes to draw on; None makes a new figure.
        position_tol: the solver's position tolerance, m, drawn as a line when given.
        title: the axes title.

    Returns:
        The axes drawn on.
    """
    ax = _new_axes(ax)
    dt = trajectory.dt if dt is None else dt
    error = np.asarray(trajectory.position_error)
    times, time_label = _times(len(error), dt)
    # Exact zeros have no place on a log axis; draw them at the floor of float64 resolution.
    shown = np.maximum(error, 1e-17)
    converged = np.asarray(trajectory.converged, dtype=bool)
    ax.semilogy(times, shown, color="tab:blue", linewidth=1.2, marker=".", markersize=4, label="position error (m)")
    orientation = np.asarray(getattr(trajectory, "orientation_error", np.zeros_like(error)))
    if np.any(orientation > 0.0):
        # A pose path: the orientation error (rad) on the same log axis.
        ax.semilogy(times, np.maximum(orientation, 1e-17), color="tab:purple", linewidth=1.2, marker=".",
                    markersize=4, label="orientation error (rad)")
    if np.any(~converged):
        ax.semilogy(times[~converged], shown[~converged], linestyle="none", marker="x", color="tab:red",
                    markersize=7, label="not converged")
    if position_tol is not None:
        ax.axhline(position_tol, color=_MARGIN_COLOR, linestyle="--", linewidth=1.0,
                   label=f"position tolerance ({position_tol:g} m)")
    ax.set_xlabel(time_label)
    ax.set_ylabel("tracking error (m, rad)" if np.any(orientation > 0.0) else "flange position error (m)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper right", fontsize="small")
    if title is None:
        worst = float(error.max()) if error.size else 0.0
        title = f"tracking error (max {worst:.2e} m, {int(converged.sum())}/{len(error)} converged)"
        if np.any(orientation > 0.0):
            title = (f"tracking error (max {worst:.2e} m, {float(orientation.max()):.2e} rad, "
                     f"{int(converged.sum())}/{len(error)} converged)")
    ax.set_title(title)
    return ax


def plot_clearance(
    trajectory: Trajectory,
    dt: Optional[float] = None,
    safety_margin: Optional[float] = None,
    ax: Optional[Axes] = None,
    *,
    unconstrained: Optional[npt.ArrayLike] = None,
    link_names: Optional[Sequence[str]] = None,
    title: Optional[str] = None,
) -> Axes:
    """Smallest link-obstacle clearance at each waypoint, with the safety margin.

    Args:
        trajectory: the tracked path (planned with obstacles).
        dt: time between waypoints, s (default: ``trajectory.dt``; none: waypoint index).
        safety_margin: the clearance the solver kept, m, drawn as a line with the region below it
            shaded.
        ax: the axes to draw on; None makes a new figure.
        unconstrained: the smallest clearance of the same path planned without the obstacles,
            shape (N,), m (``ScenarioRun.unconstrained_clearance``), drawn dashed.
        link_names: names of the link segments; with one obstacle, each link's clearance is drawn
            thin under these names.
        title: the axes title.

    Returns:
        The axes drawn on.
    """
    ax = _new_axes(ax)
    dt = trajectory.dt if dt is None else dt
    clearance = np.asarray(trajectory.min_clearance)
    times, time_label = _times(len(clearance), dt)
    per_pair = np.asarray(trajectory.clearances)
    if link_names is not None and per_pair.ndim == 2 and per_pair.shape[1] == len(link_names):
        for j, name in enumerate(link_names):
            ax.plot(times, per_pair[:, j], linewidth=0.9, alpha=0.7, label=f"{name} (planned)")
    ax.plot(times, clearance, color="tab:blue", linewidth=2.0, label="smallest clearance (planned)")
    lows = [float(np.min(clearance[np.isfinite(clearance)], initial=math.inf))]
    curves = [clearance]
    if unconstrained is not None:
        free = np.asarray(unconstrained, dtype=np.float64)
        ax.plot(times[: len(free)], free, color=_FREE_COLOR, linestyle="--", linewidth=1.6,
                label="smallest clearance (planned without the obstacle)")
        lows.append(float(np.min(free[np.isfinite(free)], initial=math.inf)))
        curves.append(free)
    ax.axhline(0.0, color="0.3", linewidth=0.8)
    # The view follows the smallest-clearance curves (and the margin), where the story is; the
    # per-link curves may run off the top.
    highs = [float(np.max(c[np.isfinite(c)], initial=-math.inf)) for c in curves]
    values = [v for v in lows + highs if math.isfinite(v)] + [0.0]
    if safety_margin is not None:
        values.append(safety_margin)
    bottom, top = min(values), max(values)
    pad = 0.08 * max(top - bottom, 1e-3)
    bottom, top = bottom - pad, top + 2.5 * pad
    if safety_margin is not None:
        ax.axhline(safety_margin, color=_MARGIN_COLOR, linestyle="--", linewidth=1.2,
                   label=f"safety margin ({safety_margin:g} m)")
        ax.axhspan(bottom, safety_margin, color=_MARGIN_COLOR, alpha=0.08, label="closer than the margin")
    ax.set_ylim(bottom, top)
    ax.set_xlabel(time_label)
    ax.set_ylabel("link-obstacle clearance (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", borderaxespad=0.0)
    if title is None:
        worst = lows[0]
        title = "clearance to the obstacles" + (f" (min {worst:.4f} m)" if math.isfinite(worst) else "")
    ax.set_title(title)
    return ax


PathLike = Union[str, Path]


def save_scenario_figures(
    scenario: object,
    trajectory: Trajectory,
    out_dir: PathLike,
    *,
    unconstrained_clearance: Optional[npt.ArrayLike] = None,
    position_tol: Optional[float] = None,
    prefix: Optional[str] = None,
    dpi: int = 120,
) -> list[Path]:
    """Writes the four figures of a tracked scenario as PNGs.

    Args:
        scenario: an ``rnnik.scenarios.Scenario`` (or any object with ``name``, ``robot``,
            ``obstacles``, ``waypoints``, ``q0``, ``dt`` and ``safety_margin``).
        trajectory: the path tracked with the obstacles.
        out_dir: the folder to write to (created if missing).
        unconstrained_clearance: the smallest clearance of the path planned without the obstacles,
            shape (N,), m, for the clearance figure.
        position_tol: the solver's position tolerance, m, for the error figure.
        prefix: the file name prefix (default: the scenario's name).
        dpi: resolution of the PNGs.

    Returns:
        The files written: ``{prefix}_arm.png``, ``{prefix}_joints.png``, ``{prefix}_error.png``,
        ``{prefix}_clearance.png``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    name = str(getattr(scenario, "name"))
    prefix = prefix or name
    robot: Robot = getattr(scenario, "robot")
    dt = float(getattr(scenario, "dt"))
    margin = float(getattr(scenario, "safety_margin"))
    obstacles: Sequence[object] = tuple(getattr(scenario, "obstacles"))
    written: list[Path] = []

    def save(fig: Figure, figure_name: str) -> None:
        path = out / f"{prefix}_{figure_name}.png"
        fig.savefig(path, dpi=dpi)
        written.append(path)

    fig = Figure(figsize=(8.0, 6.8), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    assert isinstance(ax, Axes3D)
    positions = getattr(scenario, "positions", None)
    if positions is None:
        positions = getattr(scenario, "waypoints")
    plot_arm_3d(robot, trajectory, positions, obstacles, ax=ax, every=10, dt=dt,
                title=f"{name}: arm postures every 10 waypoints")
    ax.view_init(elev=18.0, azim=-50.0)
    save(fig, "arm")

    fig = Figure(figsize=(10.0, 9.0))
    plot_joints(robot, trajectory, dt, q0=getattr(scenario, "q0"), fig=fig,
                title=f"{name}: joint values and speeds")
    save(fig, "joints")

    fig = Figure(figsize=(8.0, 4.5), layout="constrained")
    plot_tracking_error(trajectory, dt, ax=fig.add_subplot(), position_tol=position_tol)
    fig.axes[0].set_title(f"{name}: " + fig.axes[0].get_title())
    save(fig, "error")

    fig = Figure(figsize=(11.0, 4.8), layout="constrained")
    plot_clearance(trajectory, dt, margin, ax=fig.add_subplot(), unconstrained=unconstrained_clearance,
                   link_names=robot.link_names if len(obstacles) == 1 else None)
    fig.axes[0].set_title(f"{name}: " + fig.axes[0].get_title())
    save(fig, "clearance")
    return written
