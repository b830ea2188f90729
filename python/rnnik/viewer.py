"""A self-contained 3-D viewer of a planned path: one HTML file that plays the arm's motion.

``write_html(path, robot, trajectory, obstacles=...)`` writes a single HTML file with every script
inline (plotly.js, about 4.8 MB), so it opens from disk in any browser without a network or a
server, and can be shared or attached to a report. It needs the optional dependency plotly
(``pip install "rnnik[viewer]"``); ``import rnnik`` does not.

What the page shows:

- the 3-D scene (drag to orbit, scroll to zoom, right-drag to pan): the arm's links (lines with
  the joints as dots, and capsules where a link has a radius), or, for a robot with link bodies
  (``Robot.collision_geometry`` ``"hulls"``, ``"capsules"`` or ``"user"``), the lines and the
  bodies themselves (``Robot.link_bodies``) as one translucent mesh; the base column, every
  obstacle shape (``rnnik._geometry`` meshes them), the desired path (when given) and the
  reached flange path, and marks on the flange path at the waypoints that are flagged (see
  below);
- controls: play / pause, step back and forth, first / last, a speed factor (1x plays in real
  time: waypoint k at (k + 1) dt), and a time slider; keys: space plays or pauses, the arrow
  keys step;
- a panel with the current waypoint: its status and stop reason, position error, orientation
  error, clearance to the obstacles and to the arm itself, the swept-clearance bound and its
  status, and the integrator's steps and evaluations (fields the trajectory does not carry are
  left out);
- charts against time (or the waypoint index without dt): the checks of every waypoint, the
  position and orientation errors (log scale) and the clearances with their margins, with a
  cursor at the current waypoint.

A waypoint is flagged when it is not converged (status other than ``converged``), when its
obstacle clearance is below ``safety_margin`` (or below 0 when no margin is given) by more than
``MARGIN_SLACK``, likewise its self clearance against ``self_margin``, or when its swept check
did not certify it (``swept_status`` ``contact`` or ``undecided``).

For programs and tests the page exposes what it holds:

- ``window.rnnikViewer``: ``version`` (1), ``frames`` (animation frames, one per waypoint),
  ``waypoints``, ``shapes`` (obstacle shapes drawn), ``links`` (link segments), ``bodies`` (link
  body shapes drawn, 0 without bodies), ``bodyGeometry`` (``Robot.collision_geometry``), ``dof``,
  ``shapeNames``, ``shapeKinds`` (class names), ``fields`` (the optional trajectory fields
  present), ``flagged`` (``{notConverged, margin, selfMargin, swept}``: waypoint indices),
  ``traces`` (plotly trace indices in the scene: ``arm``, ``flange``, ``capsules`` (or null;
  null for a robot with bodies), ``bodies`` (the link bodies' mesh, or null), ``baseColumn`` (or
  null), ``obstacles``), ``graphDiv`` and ``chartsDiv`` (the ids of the
  scene's and the charts' plot elements), and the functions
  ``current()`` (the waypoint shown), ``show(k)``, ``play(speed)``, ``pause()`` and
  ``armPoints()`` (the arm trace's current ``{x, y, z}``);
- data attributes on the root element ``#rnnik-viewer``: ``data-frames``, ``data-waypoints``,
  ``data-shapes``, ``data-links``, ``data-bodies``, ``data-flagged`` (how many waypoints are flagged),
  ``data-current`` (the waypoint shown, updated as it plays) and ``data-ready`` (``"true"`` once
  the plots and the frames are in place, ``"error"`` if plotly could not draw them).

The link bodies are one mesh3d trace, every body shape's display mesh (``Obstacle.display_mesh``,
curved ones at ``rnnik._geometry.LINK_RESOLUTION``) merged; a frame moves its vertices and keeps
its faces. A 100-waypoint page of the Franka Panda is about 8.7 MB with its convex hulls (2680
triangles, some 38 KB a waypoint) and 6.2 MB with its fitted capsules (880 triangles, some 14 KB
a waypoint), against 4.9 MB with bare segments.

Positions in m in the world (base) frame, angles in rad, times in s.
"""

from __future__ import annotations

import html
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from rnnik import _geometry
from rnnik._rnnik import DIAGNOSTIC_FIELDS, InputError, Robot, Trajectory

__all__ = ["write_html", "render_html", "estimate_bytes", "MARGIN_SLACK", "MAX_PAGE_BYTES", "OPTIONAL_FIELDS"]

MARGIN_SLACK = 1e-9
"""How far (m) a clearance may sit below its margin before the waypoint is flagged: the solver
holds a clearance on its margin to round-off while the constraint is active."""

OPTIONAL_FIELDS: tuple[str, ...] = (
    "orientation_error",  # left out when every value is 0: position targets
    "min_self_clearance",
    "swept_clearance",
    "swept_status",
    "stop_reason",
    "residual",
    "steps",
    "rhs_evals",
)
"""Per-waypoint diagnostics shown beside the status, the position error and the clearance
(names in ``rnnik.DIAGNOSTIC_FIELDS``), read as names or numbers by their kind there; the
orientation error is left out when every value is 0."""

_TEXT_FIELDS = frozenset(name for name, kind, _unit, _doc in DIAGNOSTIC_FIELDS if kind == "str")

MAX_PAGE_BYTES = 100_000_000
"""The largest page written by default, bytes (``max_bytes`` raises it): a browser takes tens of
seconds and gigabytes of memory to parse and play a page of some hundred MB. plotly.js is about
4.8 MB of every page; a waypoint adds about 1 KB with bare links and 7 KB with link capsules,
so the default admits some 90,000 or 14,000 waypoints; with link bodies, about 38 KB (the
Panda's hulls) or 14 KB (its fitted capsules), some 2,500 or 7,000 waypoints."""

_PLOTLY_BYTES = 4_900_000
# What a waypoint costs besides its animation frame: the slider step, the chart points and the
# panel's data (measured on the scenarios' pages, rounded up).
_WAYPOINT_OVERHEAD_BYTES = 700

_SWEPT_FAILURES = ("contact", "undecided")
_SPEEDS = (0.1, 0.25, 0.5, 1.0, 2.0, 4.0)
# Frames play at 10 per second when the trajectory has no dt.
_DEFAULT_FRAME_SECONDS = 0.1
_LOG_FLOOR = 1e-17
_COORDINATE_DECIMALS = 6  # 1 µm: far finer than a pixel, and it keeps the file small
_CAPSULE_RESOLUTION = _geometry.LINK_RESOLUTION
# Postures whose link bodies frame the view (evenly spread along the path, the ends included).
_FRAMING_POSTURES = 20

_COLORS = {
    "arm": "#1f5fa8",
    "capsule": "#1f77b4",
    "base": "#6b6b6b",
    "obstacle": "#d62728",
    "plane": "#8c8c8c",
    "desired": "#000000",
    "reached": "#17becf",
    "ok": "#2ca02c",
    "not_converged": "#d62728",
    "margin": "#ff7f0e",
    "self_margin": "#9467bd",
    "swept": "#e377c2",
    "cursor": "#555555",
}

PathLike = Union[str, Path]
FloatArray = npt.NDArray[np.float64]


@dataclass
class _Track:
    """The trajectory's per-waypoint fields, checked and as numpy arrays."""

    q: FloatArray
    status: list[str]
    position_error: FloatArray
    min_clearance: FloatArray
    dt: Optional[float]
    optional: dict[str, Any] = field(default_factory=dict)

    @property
    def count(self) -> int:
        return len(self.q)

    @property
    def times(self) -> FloatArray:
        if self.dt is None:
            return np.arange(self.count, dtype=np.float64)
        return np.asarray((np.arange(self.count) + 1.0) * self.dt, dtype=np.float64)


@dataclass
class _Flags:
    not_converged: list[int]
    margin: list[int]
    self_margin: list[int]
    swept: list[int]

    def any(self) -> list[int]:
        return sorted(set(self.not_converged) | set(self.margin) | set(self.self_margin) | set(self.swept))


def _float_field(trajectory: Trajectory, name: str, count: int) -> FloatArray:
    value = getattr(trajectory, name)
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InputError(f"trajectory.{name}: not numbers ({error})") from None
    if array.ndim != 1 or len(array) != count:
        raise InputError(f"trajectory.{name} has shape {array.shape}, expected ({count},) "
                         f"(one value per waypoint of trajectory.q)")
    return array


def _text_field(trajectory: Trajectory, name: str, count: int) -> list[str]:
    values = [str(v) for v in getattr(trajectory, name)]
    if len(values) != count:
        raise InputError(f"trajectory.{name} has {len(values)} entries, expected {count} "
                         f"(one per waypoint of trajectory.q)")
    return values


def _read_track(robot: Robot, trajectory: Trajectory) -> _Track:
    try:
        q = np.asarray(trajectory.q, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InputError(f"trajectory.q: not numbers ({error})") from None
    if q.ndim != 2:
        raise InputError(f"trajectory.q has shape {q.shape}, expected (N, dof)")
    if q.shape[1] != robot.dof:
        raise InputError(f"trajectory.q has {q.shape[1]} joint values per waypoint, but robot "
                         f"{robot.name!r} has {robot.dof} joints")
    if len(q) == 0:
        raise InputError("the trajectory has no waypoints: nothing to show")
    bad = np.argwhere(~np.isfinite(q))
    if len(bad):
        raise InputError(f"trajectory.q[{bad[0][0]}, {bad[0][1]}] is not finite")
    count = len(q)
    dt_value = trajectory.dt
    dt: Optional[float] = None
    if dt_value is not None:
        dt = _real(dt_value, "trajectory.dt", "s")
        if not math.isfinite(dt) or dt <= 0.0:
            raise InputError(f"trajectory.dt must be finite and > 0, got {dt}")
    track = _Track(
        q=q,
        status=_text_field(trajectory, "status", count),
        position_error=_float_field(trajectory, "position_error", count),
        min_clearance=_float_field(trajectory, "min_clearance", count),
        dt=dt,
    )
    for name in OPTIONAL_FIELDS:
        if name in _TEXT_FIELDS:
            track.optional[name] = _text_field(trajectory, name, count)
            continue
        values = _float_field(trajectory, name, count)
        if name == "orientation_error" and not np.any(values > 0.0):
            # The core reports 0 for position targets: no orientation was tracked.
            continue
        track.optional[name] = values
    return track


def _real(value: object, name: str, unit: str) -> float:
    """``value`` as a float; anything but a real number (a string, a bool, an array) is an
    InputError that names it."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name} must be a number ({unit}), got {value!r} ({type(value).__name__})")
    return float(value)


def _margin(value: Optional[float], name: str) -> Optional[float]:
    if value is None:
        return None
    margin = _real(value, name, "m")
    if not math.isfinite(margin) or margin < 0.0:
        raise InputError(f"{name} must be finite and >= 0, got {margin}")
    return margin


def _read_waypoints(waypoints: Optional[npt.ArrayLike], count: int) -> Optional[FloatArray]:
    if waypoints is None:
        return None
    try:
        array = np.asarray(waypoints, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InputError(f"waypoints: not numbers ({error})") from None
    if array.ndim == 3 and array.shape[1:] == (4, 4):
        array = array[:, :3, 3]
    if array.ndim != 2 or array.shape[1] != 3:
        raise InputError(f"waypoints have shape {array.shape}, expected (N, 3) positions or (N, 4, 4) poses")
    if len(array) != count:
        raise InputError(f"{len(array)} waypoints for a trajectory of {count}")
    if not np.all(np.isfinite(array)):
        raise InputError("waypoints hold a non-finite value")
    return array


def _flags(track: _Track, safety_margin: Optional[float], self_margin: Optional[float]) -> _Flags:
    obstacle_floor = (safety_margin or 0.0) - MARGIN_SLACK
    self_floor = (self_margin or 0.0) - MARGIN_SLACK
    self_clearance = track.optional.get("min_self_clearance")
    swept_status = track.optional.get("swept_status")
    return _Flags(
        not_converged=[k for k, s in enumerate(track.status) if s != "converged"],
        margin=[int(k) for k in np.flatnonzero(track.min_clearance < obstacle_floor)],
        self_margin=[] if self_clearance is None else [int(k) for k in np.flatnonzero(self_clearance < self_floor)],
        swept=[] if swept_status is None else [k for k, s in enumerate(swept_status) if s in _SWEPT_FAILURES],
    )


def _base_column(robot: Robot) -> FloatArray:
    """The fixed base column's segments, shape (m, 2, 3) (m may be 0)."""
    column = robot.base_column
    if column is None:
        return np.zeros((0, 2, 3))
    try:
        array = np.asarray(column, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InputError(f"robot {robot.name!r}: base_column is not a segment ({error})") from None
    if array.size % 6 or not np.all(np.isfinite(array)):
        raise InputError(f"robot {robot.name!r}: base_column has shape {array.shape}, expected (2, 3) or (m, 2, 3)")
    if array.size == 0:
        return np.zeros((0, 2, 3))
    return array.reshape(-1, 2, 3)


def _polyline(segments: FloatArray) -> list[Optional[list[float]]]:
    """The points of a chain of segments, with None where one does not start at the previous end."""
    points: list[Optional[list[float]]] = [_round(segments[0, 0])]
    last = segments[0, 0]
    for start, end in segments:
        if float(np.linalg.norm(start - last)) > 1e-9:
            points.append(None)
            points.append(_round(start))
        points.append(_round(end))
        last = end
    return points


def _round(point: npt.ArrayLike) -> list[float]:
    return [round(float(v), _COORDINATE_DECIMALS) for v in np.asarray(point).ravel()]


def _xyz(points: Sequence[Optional[Sequence[float]]]) -> dict[str, list[Optional[float]]]:
    return {axis: [None if p is None else p[i] for p in points] for i, axis in enumerate("xyz")}


def _finite_or_none(values: Iterable[float]) -> list[Optional[float]]:
    return [float(v) if math.isfinite(float(v)) else None for v in values]


def _json_number(value: float) -> Union[float, str]:
    value = float(value)
    if math.isfinite(value):
        return value
    return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")


def _import_plotly() -> Any:
    try:
        import plotly.graph_objects as go
        from plotly import io as pio
        from plotly.subplots import make_subplots
    except ImportError as error:
        raise ImportError("rnnik.viewer needs plotly: pip install 'rnnik[viewer]'") from error
    return go, pio, make_subplots


def _capsule_frame(segments: FloatArray, radii: FloatArray) -> tuple[FloatArray, npt.NDArray[np.int64]]:
    merged = _geometry.merge_meshes(_geometry.capsule_mesh(a, b, float(r), resolution=_CAPSULE_RESOLUTION)
                                    for (a, b), r in zip(segments, radii) if r > 0.0)
    return merged.vertices, merged.faces


@dataclass
class _Scene:
    """Everything the page draws, computed before plotly is touched."""

    title: str
    robot: Robot
    track: _Track
    flags: _Flags
    segments: FloatArray  # (N, k, 2, 3)
    flange: FloatArray  # (N, 3)
    radii: FloatArray
    link_names: list[str]
    base: FloatArray  # (m, 2, 3)
    # Where the link bodies came from ("hulls", "capsules", "user"), None for a robot of bare
    # segments (drawn as capsules where a link has a radius).
    body_geometry: Optional[str]
    body_count: int  # body shapes drawn per frame
    body_kinds: tuple[str, ...]  # their shape classes
    meshes: list[_geometry.Mesh]
    waypoints: Optional[FloatArray]
    safety_margin: Optional[float]
    self_margin: Optional[float]
    center: FloatArray
    half: float


def _build_scene(robot: Robot, trajectory: Trajectory, obstacles: Iterable[object], title: Optional[str],
                 safety_margin: Optional[float], self_margin: Optional[float],
                 waypoints: Optional[npt.ArrayLike]) -> _Scene:
    if title is not None and not isinstance(title, str):
        raise TypeError(f"title must be a string, got {title!r} ({type(title).__name__})")
    track = _read_track(robot, trajectory)
    safety = _margin(safety_margin, "safety_margin")
    self_m = _margin(self_margin, "self_margin")
    targets = _read_waypoints(waypoints, track.count)
    segments = np.asarray(robot.link_segments(track.q), dtype=np.float64).reshape(track.count, -1, 2, 3)
    if segments.shape[1] == 0:
        raise InputError(f"robot {robot.name!r} has no link segments to draw")
    flange = np.asarray(robot.fk(track.q), dtype=np.float64).reshape(track.count, 3)
    base = _base_column(robot)
    shapes = list(obstacles)
    # Frame the arm, the paths and the bounded shapes; a half-space is drawn across that view.
    solid = _geometry.obstacle_meshes([s for s in shapes if type(s).__name__ != "HalfSpace"])
    cloud = [segments.reshape(-1, 3), flange, base.reshape(-1, 3), _geometry.bounding_points(solid)]
    body_geometry = str(robot.collision_geometry) if _geometry.has_link_bodies(robot) else None
    body_count = 0
    body_kinds: set[str] = set()
    if body_geometry is not None:
        # The bodies reach past the joint origins by their size; a bounded sample of postures
        # frames them (every frame's are meshed only when the page is built, after the size check).
        for k in sorted({int(k) for k in np.linspace(0, track.count - 1, min(track.count, _FRAMING_POSTURES))}):
            bodies = _geometry.link_body_meshes(robot, track.q[k], resolution=_CAPSULE_RESOLUTION)
            body_count = len(bodies)
            body_kinds.update(m.kind for m in bodies)
            cloud.append(_geometry.bounding_points(bodies))
    if targets is not None:
        cloud.append(targets)
    points = np.vstack(cloud)
    low, high = points.min(axis=0), points.max(axis=0)
    center = (low + high) / 2.0
    half = max(float(np.max(high - low)) / 2.0, 0.05) * 1.1
    meshes = [
        _geometry.obstacle_mesh(s, i, plane_half_size=1.5 * half, plane_center=center)
        for i, s in enumerate(shapes)
    ]
    flags = _flags(track, safety, self_m)
    return _Scene(
        title=title if title is not None else f"{robot.name}: {track.count} waypoints",
        robot=robot,
        track=track,
        flags=flags,
        segments=segments,
        flange=flange,
        radii=np.asarray(robot.link_radii, dtype=np.float64),
        link_names=list(robot.link_names),
        base=base,
        body_geometry=body_geometry,
        body_count=body_count,
        body_kinds=tuple(sorted(body_kinds)),
        meshes=meshes,
        waypoints=targets,
        safety_margin=safety,
        self_margin=self_m,
        center=center,
        half=half,
    )


def _arm_frame(scene: _Scene, k: int) -> dict[str, Any]:
    """The arm trace's points at waypoint ``k``."""
    return _xyz(_polyline(scene.segments[k]))


def _capsules_frame(scene: _Scene, k: int) -> dict[str, Any]:
    """The link capsules' mesh at waypoint ``k``."""
    vertices, faces = _capsule_frame(scene.segments[k], scene.radii)
    return {"x": _round(vertices[:, 0]), "y": _round(vertices[:, 1]), "z": _round(vertices[:, 2]),
            "i": faces[:, 0].tolist(), "j": faces[:, 1].tolist(), "k": faces[:, 2].tolist()}


def _bodies_mesh(scene: _Scene, k: int) -> _geometry.Mesh:
    """The link bodies at waypoint ``k``, merged into one mesh."""
    return _geometry.merge_meshes(
        _geometry.link_body_meshes(scene.robot, scene.track.q[k], resolution=_CAPSULE_RESOLUTION),
        name="link bodies", kind="link")


def _bodies_frame(mesh: _geometry.Mesh, with_faces: bool) -> dict[str, Any]:
    """The link bodies' trace data: the vertices, and the faces when ``with_faces``."""
    data: dict[str, Any] = {"x": _round(mesh.vertices[:, 0]), "y": _round(mesh.vertices[:, 1]),
                            "z": _round(mesh.vertices[:, 2])}
    if with_faces:
        data.update(i=mesh.faces[:, 0].tolist(), j=mesh.faces[:, 1].tolist(), k=mesh.faces[:, 2].tolist())
    return data


def _flange_frame(scene: _Scene, k: int, flagged: bool) -> dict[str, Any]:
    """The flange marker at waypoint ``k``, red when the waypoint is flagged."""
    color = _COLORS["not_converged"] if flagged else _COLORS["ok"]
    return {**_xyz([_round(scene.flange[k])]), "marker": {"color": color, "size": 7, "symbol": "circle"}}


def _page_bytes(scene: _Scene) -> int:
    """About how large the page of ``scene`` will be, bytes, reckoned before any figure is made:
    plotly.js, the first waypoint's animation frame (every frame has its size) plus what each
    waypoint adds besides, and the obstacle meshes (about 11 bytes a coordinate, 6 an index)."""
    frame = [_arm_frame(scene, 0), _flange_frame(scene, 0, False)]
    static = list(scene.meshes)
    if scene.body_geometry is not None:
        # The frames move the vertices; the faces are sent once (see _add_animated_traces).
        bodies = _bodies_mesh(scene, 0)
        frame.append(_bodies_frame(bodies, with_faces=False))
        static.append(bodies)
    elif np.any(scene.radii > 0.0):
        frame.append(_capsules_frame(scene, 0))
    per_waypoint = len(json.dumps(frame, separators=(",", ":"))) + _WAYPOINT_OVERHEAD_BYTES
    meshes = sum(11 * m.vertices.size + 6 * m.faces.size for m in static)
    return _PLOTLY_BYTES + scene.track.count * per_waypoint + meshes


def _scene_figure(scene: _Scene) -> tuple[Any, dict[str, Any]]:
    """The 3-D figure (shapes, arm, paths, frames, slider) and the trace indices the page's
    script needs."""
    go, _, _ = _import_plotly()
    fig = go.Figure()
    traces = _add_static_traces(go, fig, scene)
    traces.update(_add_animated_traces(go, fig, scene))
    _scene_layout(fig, scene)
    return fig, traces


def _add_static_traces(go: Any, fig: Any, scene: _Scene) -> dict[str, Any]:
    """The traces that do not move: obstacles, the base column, the paths and the flagged
    waypoints. Returns the indices of the obstacles' and the base column's traces."""
    flags = scene.flags
    traces: dict[str, Any] = {"obstacles": []}

    def add(trace: Any) -> int:
        fig.add_trace(trace)
        return len(fig.data) - 1

    for mesh in scene.meshes:
        plane = mesh.kind == "HalfSpace"
        traces["obstacles"].append(add(go.Mesh3d(
            x=_round(mesh.vertices[:, 0]), y=_round(mesh.vertices[:, 1]), z=_round(mesh.vertices[:, 2]),
            i=mesh.faces[:, 0].tolist(), j=mesh.faces[:, 1].tolist(), k=mesh.faces[:, 2].tolist(),
            color=_COLORS["plane" if plane else "obstacle"], opacity=0.3 if plane else 0.45,
            flatshading=mesh.kind in ("Box", "ConvexHull", "TriMesh", "HalfSpace"),
            name=f"{mesh.name} ({mesh.kind})", showlegend=True, hoverinfo="name",
            lighting={"ambient": 0.55, "diffuse": 0.8, "specular": 0.15},
        )))
    traces["baseColumn"] = None
    if len(scene.base):
        points: list[Optional[list[float]]] = []
        for a, b in scene.base:
            points += [_round(a), _round(b), None]
        traces["baseColumn"] = add(go.Scatter3d(
            **_xyz(points[:-1]), mode="lines", line={"color": _COLORS["base"], "width": 14},
            name="base column (fixed)", hoverinfo="name",
        ))
    if scene.waypoints is not None:
        add(go.Scatter3d(**_xyz([_round(p) for p in scene.waypoints]), mode="lines",
                         line={"color": _COLORS["desired"], "width": 3, "dash": "dash"},
                         name="desired path", hoverinfo="name"))
    add(go.Scatter3d(**_xyz([_round(p) for p in scene.flange]), mode="lines",
                     line={"color": _COLORS["reached"], "width": 4}, name="flange path (reached)",
                     hoverinfo="name"))
    marks = (
        ("not_converged", flags.not_converged, "x", "not converged"),
        ("margin", flags.margin, "diamond", "closer than the margin"),
        ("self_margin", flags.self_margin, "square", "closer to itself than the self margin"),
        ("swept", flags.swept, "circle-open", "swept check not clear"),
    )
    for key, indices, symbol, label in marks:
        if indices:
            add(go.Scatter3d(
                **_xyz([_round(scene.flange[k]) for k in indices]), mode="markers",
                marker={"color": _COLORS[key], "size": 6, "symbol": symbol},
                name=f"{label} ({len(indices)})", text=[f"waypoint {k}" for k in indices], hoverinfo="text+name",
            ))
    return traces


def _add_animated_traces(go: Any, fig: Any, scene: _Scene) -> dict[str, Any]:
    """The arm, its link bodies (or its capsules) and the flange marker at waypoint 0, and one
    frame per waypoint moving them. Returns their trace indices (`bodies` None without link
    bodies, `capsules` None without capsules; a robot with bodies has no capsule trace).

    The link bodies are one mesh, the merged bodies of the waypoint. A body keeps its faces
    from one posture to the next, so a frame carries only the moved vertices and the trace keeps
    the faces it was drawn with (plotly merges a frame into its trace, attribute by attribute);
    should the faces of any waypoint differ, every frame carries its own."""
    flagged = set(scene.flags.any())
    has_bodies = scene.body_geometry is not None
    has_capsules = not has_bodies and bool(np.any(scene.radii > 0.0))
    body_meshes = [_bodies_mesh(scene, k) for k in range(scene.track.count)] if has_bodies else []
    same_faces = all(np.array_equal(m.faces, body_meshes[0].faces) for m in body_meshes)

    def add(trace: Any) -> int:
        fig.add_trace(trace)
        return len(fig.data) - 1

    def arm(k: int) -> dict[str, Any]:
        return _arm_frame(scene, k)

    def capsules(k: int) -> dict[str, Any]:
        return _capsules_frame(scene, k)

    def flange_marker(k: int) -> dict[str, Any]:
        return _flange_frame(scene, k, k in flagged)

    traces: dict[str, Any] = {}
    traces["arm"] = add(go.Scatter3d(
        **arm(0), mode="lines+markers", line={"color": _COLORS["arm"], "width": 9},
        marker={"color": "#0b2545", "size": 4}, name="arm links", hoverinfo="name",
    ))
    traces["capsules"] = None
    if has_capsules:
        traces["capsules"] = add(go.Mesh3d(**capsules(0), color=_COLORS["capsule"], opacity=0.5,
                                           name="link capsules", showlegend=True, hoverinfo="name"))
    traces["bodies"] = None
    if has_bodies:
        traces["bodies"] = add(go.Mesh3d(
            **_bodies_frame(body_meshes[0], with_faces=True), color=_COLORS["capsule"], opacity=0.5,
            flatshading=set(scene.body_kinds) <= {"Box", "ConvexHull"}, name=f"link bodies ({scene.body_geometry})",
            showlegend=True, hoverinfo="name",
        ))
    traces["flange"] = add(go.Scatter3d(**flange_marker(0), mode="markers", name="flange now", hoverinfo="name"))

    # One frame per waypoint: the arm, its bodies or capsules and the flange marker there.
    moving = [traces["capsules"]] if has_capsules else ([traces["bodies"]] if has_bodies else [])
    animated = [traces["arm"]] + moving + [traces["flange"]]
    frames = []
    for k in range(scene.track.count):
        data = [{"type": "scatter3d", **arm(k)}]
        if has_capsules:
            data.append({"type": "mesh3d", **capsules(k)})
        if has_bodies:
            data.append({"type": "mesh3d", **_bodies_frame(body_meshes[k], with_faces=not same_faces)})
        data.append({"type": "scatter3d", **flange_marker(k)})
        frames.append(go.Frame(name=str(k), data=data, traces=animated))
    fig.frames = frames
    return traces


def _scene_layout(fig: Any, scene: _Scene) -> None:
    """The 3-D scene's axes, camera, legend and the waypoint slider."""
    track = scene.track
    times = track.times
    step_args = {"mode": "immediate", "frame": {"duration": 0, "redraw": True}, "transition": {"duration": 0}}
    steps = [{"method": "animate", "label": (f"{times[k]:.2f} s (#{k})" if track.dt is not None else f"#{k}"),
              "args": [[str(k)], step_args]} for k in range(track.count)]
    half, c = scene.half, scene.center
    axis = {"showbackground": True, "backgroundcolor": "#f4f6f8", "gridcolor": "#d0d4d8", "zerolinecolor": "#b0b4b8"}
    fig.update_layout(
        template="plotly_white",
        margin={"l": 0, "r": 0, "t": 0, "b": 0},
        uirevision="rnnik",
        scene={
            "xaxis": {**axis, "title": {"text": "x (m)"}, "range": [c[0] - half, c[0] + half]},
            "yaxis": {**axis, "title": {"text": "y (m)"}, "range": [c[1] - half, c[1] + half]},
            "zaxis": {**axis, "title": {"text": "z (m)"}, "range": [c[2] - half, c[2] + half]},
            "aspectmode": "cube",
            "dragmode": "turntable",
            "camera": {"eye": {"x": 1.4, "y": -1.5, "z": 0.8}, "up": {"x": 0, "y": 0, "z": 1}},
            "domain": {"x": [0.0, 1.0], "y": [0.1, 1.0]},
        },
        legend={"x": 0.0, "y": 1.0, "xanchor": "left", "yanchor": "top", "bgcolor": "rgba(255,255,255,0.75)",
                "font": {"size": 11}},
        sliders=[{
            "active": 0, "steps": steps, "x": 0.02, "len": 0.96, "y": 0.08, "yanchor": "top",
            "pad": {"t": 0, "b": 0}, "ticklen": 2, "minorticklen": 0,
            "font": {"color": "rgba(0,0,0,0)", "size": 1},
            "currentvalue": {"prefix": "at ", "font": {"size": 13, "color": "#333"}, "xanchor": "left"},
            "transition": {"duration": 0},
        }],
        hovermode="closest",
    )


def _checks_chart(go: Any, fig: Any, scene: _Scene, row: int) -> None:
    """The checks chart (row `row`): one line per check, a green dot at each waypoint where it
    holds, a red cross where it fails."""
    track, flags = scene.track, scene.flags
    times = track.times
    index = list(range(track.count))
    checks: list[tuple[str, list[int]]] = [("converged", flags.not_converged), ("obstacle margin", flags.margin)]
    if "min_self_clearance" in track.optional:
        checks.append(("self margin", flags.self_margin))
    if "swept_status" in track.optional:
        checks.append(("swept bound", flags.swept))
    ok_x: list[float] = []
    ok_y: list[str] = []
    ok_k: list[int] = []
    bad_x: list[float] = []
    bad_y: list[str] = []
    bad_k: list[int] = []
    for label, failing in checks:
        failed = set(failing)
        for k in index:
            xs, ys, ks = (bad_x, bad_y, bad_k) if k in failed else (ok_x, ok_y, ok_k)
            xs.append(float(times[k]))
            ys.append(label)
            ks.append(k)
    fig.add_trace(go.Scatter(x=ok_x, y=ok_y, customdata=ok_k, mode="markers", showlegend=False,
                             marker={"color": _COLORS["ok"], "size": 4}, name="holds",
                             hovertemplate="waypoint %{customdata}: %{y} holds<extra></extra>"), row=row, col=1)
    fig.add_trace(go.Scatter(x=bad_x, y=bad_y, customdata=bad_k, mode="markers", showlegend=False,
                             marker={"color": _COLORS["not_converged"], "size": 8, "symbol": "x"}, name="fails",
                             hovertemplate="waypoint %{customdata}: %{y} fails<extra></extra>"), row=row, col=1)
    labels = [label for label, _ in checks]
    fig.update_yaxes(row=row, col=1, type="category", categoryorder="array", categoryarray=labels[::-1],
                     tickfont={"size": 10}, fixedrange=True)


def _charts_figure(scene: _Scene) -> Any:
    """The 2-D charts against time: the checks, the errors and the clearances. The page moves a
    cursor (layout shape i on chart i) to the current waypoint."""
    go, _, make_subplots = _import_plotly()
    track, flags = scene.track, scene.flags
    times = track.times
    time_title = "time (s)" if track.dt is not None else "waypoint"
    orientation = track.optional.get("orientation_error")
    has_orientation = orientation is not None and bool(np.any(np.isfinite(orientation)))
    charts = ["checks", "position"] + (["orientation"] if has_orientation else []) + ["clearance"]
    heights = {"checks": 0.16, "position": 0.26, "orientation": 0.22, "clearance": 0.36}
    titles = {"position": "position error (m)", "orientation": "orientation error (rad)", "clearance": "clearance (m)"}
    fig = make_subplots(rows=len(charts), cols=1, shared_xaxes=True, vertical_spacing=0.05,
                        row_heights=[heights[c] for c in charts])
    row_of = {name: r + 1 for r, name in enumerate(charts)}
    index = list(range(track.count))

    _checks_chart(go, fig, scene, row_of["checks"])

    def line_chart(name: str, series: list[tuple[str, FloatArray, str, bool, list[int]]], log: bool,
                   hlines: list[tuple[str, float, str]]) -> None:
        """Curves (label, values, colour, dotted, the waypoints it flags) with the flagged ones crossed."""
        row = row_of[name]
        for label, values, color, dashed, failing in series:
            ys = _finite_or_none(np.maximum(values, _LOG_FLOOR) if log else values)
            fig.add_trace(go.Scatter(
                x=times.tolist(), y=ys, customdata=index, mode="lines+markers", marker={"size": 3},
                line={"color": color, "width": 1.6, "dash": "dot" if dashed else "solid"}, name=label,
                hovertemplate=f"waypoint %{{customdata}}: {label} %{{y:.3e}}<extra></extra>"), row=row, col=1)
            if failing:
                fig.add_trace(go.Scatter(
                    x=[float(times[k]) for k in failing], y=[ys[k] for k in failing], customdata=failing,
                    mode="markers", marker={"color": _COLORS["not_converged"], "size": 8, "symbol": "x"},
                    showlegend=False, hovertemplate="waypoint %{customdata}: flagged<extra></extra>"), row=row, col=1)
        for label, level, color in hlines:
            fig.add_trace(go.Scatter(x=[float(times[0]), float(times[-1])], y=[level, level], mode="lines",
                                     line={"color": color, "width": 1.2, "dash": "dash"}, name=label,
                                     hoverinfo="name"), row=row, col=1)
        fig.update_yaxes(row=row, col=1, type="log" if log else "linear", title_text=titles[name],
                         title_font={"size": 11}, exponentformat="e" if log else "none")

    line_chart("position", [("position error", track.position_error, _COLORS["arm"], False, flags.not_converged)],
               True, [])
    if has_orientation and orientation is not None:
        line_chart("orientation",
                   [("orientation error", orientation, _COLORS["self_margin"], False, flags.not_converged)], True, [])
    series = [("clearance to obstacles", track.min_clearance, _COLORS["arm"], False, flags.margin)]
    self_clearance = track.optional.get("min_self_clearance")
    has_self = self_clearance is not None and bool(np.any(np.isfinite(self_clearance)))
    if has_self and self_clearance is not None:
        series.append(("clearance to itself", self_clearance, _COLORS["self_margin"], False, flags.self_margin))
    swept = track.optional.get("swept_clearance")
    if swept is not None and np.any(np.isfinite(swept)):
        series.append(("swept clearance bound", swept, _COLORS["swept"], True, flags.swept))
    hlines = [("safety margin", scene.safety_margin, _COLORS["margin"])] if scene.safety_margin is not None else []
    if scene.self_margin is not None and has_self:
        hlines.append(("self margin", scene.self_margin, _COLORS["self_margin"]))
    hlines.append(("contact (0 m)", 0.0, "#999999"))
    line_chart("clearance", series, False, hlines)

    pad = 0.02 * max(float(times[-1] - times[0]), 1.0)
    fig.update_xaxes(range=[float(times[0]) - pad, float(times[-1]) + pad])
    fig.update_xaxes(row=len(charts), col=1, title_text=time_title, title_font={"size": 11})
    # The cursors: one vertical line per chart, spanning its height.
    cursors = []
    for r in range(1, len(charts) + 1):
        suffix = "" if r == 1 else str(r)
        cursors.append({"type": "line", "xref": f"x{suffix}", "yref": f"y{suffix} domain", "x0": float(times[0]),
                        "x1": float(times[0]), "y0": 0, "y1": 1, "line": {"color": _COLORS["cursor"], "width": 1.5}})
    fig.update_layout(
        template="plotly_white", margin={"l": 70, "r": 10, "t": 10, "b": 90}, shapes=cursors, hovermode="closest",
        legend={"orientation": "h", "x": 0.0, "y": -0.08, "xanchor": "left", "yanchor": "top", "font": {"size": 11}},
    )
    return fig


# The page is one screen high: the views take what the header leaves (at least 360 px), so the
# scene's time slider, at its foot, is on screen in a window of 1200 x 800 or more.
_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 0; color: #222; }
#rnnik-viewer { padding: 10px 16px; box-sizing: border-box; height: 100vh; min-height: 520px;
                display: flex; flex-direction: column; }
#rnnik-viewer h1 { font-size: 18px; margin: 4px 0; }
.rnnik-summary { font-size: 13px; color: #444; margin-bottom: 6px; }
.rnnik-controls { display: flex; gap: 6px; align-items: center; flex-wrap: wrap; font-size: 13px; margin: 6px 0; }
.rnnik-controls button { font-size: 13px; padding: 3px 10px; cursor: pointer; }
.rnnik-status { font-size: 13px; border: 1px solid #ddd; border-radius: 4px; padding: 6px 10px;
                display: flex; flex-wrap: wrap; gap: 4px 18px; min-height: 2.6em; }
.rnnik-status b { font-weight: 600; }
.rnnik-bad { color: #c62828; font-weight: 600; }
.rnnik-good { color: #2e7d32; font-weight: 600; }
.rnnik-flagged { font-size: 12px; margin-top: 6px; }
.rnnik-flagged button { font-size: 11px; padding: 1px 5px; margin: 1px; cursor: pointer; }
#rnnik-viewer > * { flex: none; }
#rnnik-viewer > .rnnik-views { display: flex; gap: 8px; margin-top: 6px; flex: 1 1 0; min-height: 360px; }
#rnnik-plot { flex: 3 1 0; min-width: 0; }
#rnnik-charts { flex: 2 1 0; min-width: 0; }
"""

_SCRIPT = """
(function () {
  var gd = document.getElementById("rnnik-plot");
  var charts = document.getElementById("rnnik-charts");
  var root = document.getElementById("rnnik-viewer");
  function json(id) { return JSON.parse(document.getElementById(id).textContent); }
  var d = json("rnnik-data"), sceneFigure = json("rnnik-scene-figure"), chartsFigure = json("rnnik-charts-figure");
  var n = d.frames, current = 0, playing = false;
  var playButton = document.getElementById("rnnik-play");
  var speedSelect = document.getElementById("rnnik-speed");
  var panel = document.getElementById("rnnik-status");
  var still = {mode: "immediate", frame: {duration: 0, redraw: true}, transition: {duration: 0}};
  function num(v, digits, unit) {
    if (v === null || v === undefined) { return "\\u2014"; }
    if (typeof v === "string") { return v === "inf" ? "none (\\u221e)" : (v === "nan" ? "\\u2014" : v); }
    var a = Math.abs(v);
    var s = (a !== 0 && (a < 1e-3 || a >= 1e4)) ? v.toExponential(2) : v.toFixed(digits);
    return s + (unit ? " " + unit : "");
  }
  function esc(text) {
    return String(text).replace(/[&<>"]/g, function (c) {
      return {"&": "&amp;", "<": "&lt;", ">": "&gt;", "\\"": "&quot;"}[c];
    });
  }
  function item(label, value, bad) {
    return "<span>" + label + ": <b" + (bad ? " class=\\"rnnik-bad\\"" : "") + ">" + value + "</b></span>";
  }
  function render(k) {
    var f = d.fields, flags = d.flagsOf[k], out = [];
    out.push(item("waypoint", k + " / " + (n - 1)));
    if (d.times) { out.push(item("t", d.times[k].toFixed(2) + " s")); }
    out.push("<span>status: <b class=\\"" + (d.status[k] === "converged" ? "rnnik-good" : "rnnik-bad") + "\\">" +
             esc(d.status[k]) + "</b>" + (f.stop_reason ? " (" + esc(f.stop_reason[k]) + ")" : "") + "</span>");
    out.push(item("position error", num(d.position_error[k], 4, "m"), d.status[k] !== "converged"));
    if (f.orientation_error) { out.push(item("orientation error", num(f.orientation_error[k], 4, "rad"))); }
    out.push(item("clearance to obstacles", num(d.min_clearance[k], 4, "m"), flags.indexOf("margin") >= 0));
    if (f.min_self_clearance) {
      out.push(item("clearance to itself", num(f.min_self_clearance[k], 4, "m"), flags.indexOf("self margin") >= 0));
    }
    if (f.swept_clearance || f.swept_status) {
      out.push(item("swept bound", (f.swept_clearance ? num(f.swept_clearance[k], 4, "m") : "") +
                    (f.swept_status ? " (" + esc(f.swept_status[k]) + ")" : ""), flags.indexOf("swept") >= 0));
    }
    if (f.residual) { out.push(item("residual", num(f.residual[k], 3))); }
    if (f.steps) { out.push(item("steps", f.steps[k])); }
    if (f.rhs_evals) { out.push(item("evaluations", f.rhs_evals[k])); }
    if (flags.length) { out.push("<span class=\\"rnnik-bad\\">flagged: " + flags.join(", ") + "</span>"); }
    panel.innerHTML = out.join("");
  }
  function setCurrent(k) {
    current = k;
    root.dataset.current = String(k);
    render(k);
    // The charts are a figure of their own, so a frame redraws only the 3-D scene; their
    // cursors are layout shapes, cheap to move.
    var t = d.times ? d.times[k] : k, cursor = {};
    for (var i = 0; i < d.cursors; i++) {
      cursor["shapes[" + i + "].x0"] = t;
      cursor["shapes[" + i + "].x1"] = t;
    }
    Plotly.relayout(charts, cursor).catch(function () {});
    // The slider follows only its own steps; keep it on the waypoint shown.
    if (gd._fullLayout && gd._fullLayout.sliders.length && gd._fullLayout.sliders[0].active !== k) {
      Plotly.relayout(gd, {"sliders[0].active": k}).catch(function () {});
    }
  }
  function setPlaying(on) {
    playing = on;
    playButton.textContent = on ? "\\u275a\\u275a pause" : "\\u25b6 play";
  }
  function show(k) {
    k = Math.max(0, Math.min(n - 1, Math.round(k)));
    setPlaying(false);
    setCurrent(k);
    return Plotly.animate(gd, [String(k)], still).catch(function () {});
  }
  function play(speed) {
    if (speed) { speedSelect.value = String(speed); }
    var factor = parseFloat(speedSelect.value) || 1;
    var start = current >= n - 1 ? 0 : current + 1;
    var names = [];
    for (var i = start; i < n; i++) { names.push(String(i)); }
    setPlaying(true);
    // The last frame ends the play (see plotly_animatingframe), not the promise: plotly may
    // settle it before the frames have been shown.
    return Plotly.animate(gd, names, {
      mode: "immediate", transition: {duration: 0},
      frame: {duration: 1000 * d.frameSeconds / factor, redraw: true}
    }).catch(function () {});
  }
  function pause() {
    setPlaying(false);
    return Plotly.animate(gd, [null], {mode: "immediate", frame: {duration: 0, redraw: false},
                                       transition: {duration: 0}}).catch(function () {});
  }
  function start() {
  gd.on("plotly_animatingframe", function (e) {
    var k = parseInt(e.name, 10);
    if (isNaN(k)) { return; }
    setCurrent(k);
    if (current === n - 1) { setPlaying(false); }
  });
  charts.on("plotly_click", function (e) {
    var k = e.points && e.points.length ? e.points[0].customdata : undefined;
    if (typeof k === "number") { show(k); }
  });
  playButton.addEventListener("click", function () { if (playing) { pause(); } else { play(); } });
  speedSelect.addEventListener("change", function () { if (playing) { play(); } });
  document.getElementById("rnnik-first").addEventListener("click", function () { show(0); });
  document.getElementById("rnnik-last").addEventListener("click", function () { show(n - 1); });
  document.getElementById("rnnik-back").addEventListener("click", function () { show(current - 1); });
  document.getElementById("rnnik-forward").addEventListener("click", function () { show(current + 1); });
  Array.prototype.forEach.call(document.querySelectorAll("[data-waypoint]"), function (b) {
    b.addEventListener("click", function () { show(parseInt(b.dataset.waypoint, 10)); });
  });
  document.addEventListener("keydown", function (e) {
    if (e.target && (e.target.tagName === "SELECT" || e.target.tagName === "INPUT")) { return; }
    if (e.key === " ") { e.preventDefault(); if (playing) { pause(); } else { play(); } }
    else if (e.key === "ArrowRight") { show(current + 1); }
    else if (e.key === "ArrowLeft") { show(current - 1); }
  });
  window.rnnikViewer = {
    version: 1, frames: d.frames, waypoints: d.frames, shapes: d.shapes, links: d.links, dof: d.dof,
    bodies: d.bodies, bodyGeometry: d.bodyGeometry,
    shapeNames: d.shapeNames, shapeKinds: d.shapeKinds, fields: Object.keys(d.fields), flagged: d.flagged,
    traces: d.traces, graphDiv: gd.id, chartsDiv: charts.id,
    current: function () { return current; },
    show: show, play: play, pause: pause,
    armPoints: function () {
      var t = gd.data[d.traces.arm];
      return {x: Array.from(t.x), y: Array.from(t.y), z: Array.from(t.z)};
    }
  };
  setCurrent(0);
  root.dataset.ready = "true";
  }
  var config = {displaylogo: false, responsive: true, scrollZoom: true};
  Promise.all([
    Plotly.newPlot(gd, sceneFigure.data, sceneFigure.layout, config).then(function () {
      return Plotly.addFrames(gd, sceneFigure.frames);
    }),
    Plotly.newPlot(charts, chartsFigure.data, chartsFigure.layout, {displaylogo: false, responsive: true})
  ]).then(start, function (error) {
    root.dataset.ready = "error";
    throw error;
  });
})();
"""


def _page_data(scene: _Scene, traces: dict[str, Any]) -> dict[str, Any]:
    track, flags = scene.track, scene.flags
    flags_of: list[list[str]] = [[] for _ in range(track.count)]
    for label, indices in (("not converged", flags.not_converged), ("margin", flags.margin),
                           ("self margin", flags.self_margin), ("swept", flags.swept)):
        for k in indices:
            flags_of[k].append(label)
    fields: dict[str, list[Any]] = {}
    for name, values in track.optional.items():
        if isinstance(values, list):
            fields[name] = values
        elif name in ("steps", "rhs_evals"):
            fields[name] = [int(v) for v in values]
        else:
            fields[name] = [_json_number(v) for v in values]
    return {
        "frames": track.count,
        "shapes": len(scene.meshes),
        "links": int(scene.segments.shape[1]),
        "bodies": scene.body_count,
        "bodyGeometry": scene.body_geometry or "segments",
        "dof": int(track.q.shape[1]),
        "shapeNames": [m.name for m in scene.meshes],
        "shapeKinds": [m.kind for m in scene.meshes],
        "times": None if track.dt is None else [round(float(t), 9) for t in track.times],
        "frameSeconds": track.dt if track.dt is not None else _DEFAULT_FRAME_SECONDS,
        "status": track.status,
        "position_error": [_json_number(v) for v in track.position_error],
        "min_clearance": [_json_number(v) for v in track.min_clearance],
        "fields": fields,
        "flagged": {"notConverged": flags.not_converged, "margin": flags.margin,
                    "selfMargin": flags.self_margin, "swept": flags.swept},
        "flagsOf": flags_of,
        "traces": traces,
    }


def _summary(scene: _Scene) -> str:
    track = scene.track
    converged = sum(1 for s in track.status if s == "converged")
    parts = [f"{track.count} waypoints", f"{converged} converged",
             f"max position error {float(np.max(track.position_error)):.2e} m"]
    orientation = track.optional.get("orientation_error")
    if orientation is not None and np.any(np.isfinite(orientation)):
        parts.append(f"max orientation error {float(np.nanmax(orientation)):.2e} rad")
    low = float(np.min(track.min_clearance))
    if math.isfinite(low):
        margin = f" (margin {scene.safety_margin:g} m)" if scene.safety_margin is not None else ""
        parts.append(f"min clearance {low:.4f} m{margin}")
    self_clearance = track.optional.get("min_self_clearance")
    if self_clearance is not None and np.any(np.isfinite(self_clearance)):
        parts.append(f"min self clearance {float(np.min(self_clearance)):.4f} m")
    if scene.body_geometry is not None:
        parts.append(f"link bodies: {scene.body_geometry} ({scene.body_count} shapes)")
    parts.append(f"{len(scene.meshes)} obstacle shape{'s' if len(scene.meshes) != 1 else ''}")
    parts.append(f"{len(scene.flags.any())} flagged")
    return ", ".join(parts)


def _json_for_script(text: str) -> str:
    """JSON text that is safe inside a ``<script>`` element: every ``<``, ``>`` and ``&`` (JSON
    has them only inside strings) as a unicode escape (``<`` as ``\\u003c``), the same string.
    Escaping ``</`` alone is not enough: ``<!--<script>`` in a name puts the HTML parser in a
    state where the element's own end tag no longer ends it, and the later scripts become text."""
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _checked_size(scene: _Scene, max_bytes: Optional[int]) -> None:
    if max_bytes is None:
        return
    if isinstance(max_bytes, bool) or not isinstance(max_bytes, (int, np.integer)) or max_bytes < 1:
        raise InputError(f"max_bytes must be a whole number of bytes >= 1 or None, got {max_bytes!r}")
    size = _page_bytes(scene)
    if size > max_bytes:
        raise InputError(
            f"the page would be about {size / 1e6:.0f} MB ({scene.track.count} waypoints, "
            f"{len(scene.meshes)} obstacle shapes), above max_bytes = {max_bytes / 1e6:g} MB: "
            f"view part of the path or every k-th waypoint, or pass a larger max_bytes (None: no limit)"
        )


def estimate_bytes(robot: Robot, trajectory: Trajectory, obstacles: Iterable[object] = (), *,
                   waypoints: Optional[npt.ArrayLike] = None) -> int:
    """About how many bytes the page of this path would take (within some 20 %), reckoned from
    the first waypoint's frame and the obstacle meshes without building the page.

    Raises:
        InputError: see ``write_html``.
    """
    return _page_bytes(_build_scene(robot, trajectory, obstacles, None, None, None, waypoints))


def render_html(robot: Robot, trajectory: Trajectory, obstacles: Iterable[object] = (), title: Optional[str] = None,
                safety_margin: Optional[float] = None, self_margin: Optional[float] = None, *,
                waypoints: Optional[npt.ArrayLike] = None, max_bytes: Optional[int] = MAX_PAGE_BYTES) -> str:
    """The viewer page as a string (``write_html`` without the file); see ``write_html``.

    Raises:
        InputError: see ``write_html``.
        TypeError: ``title`` is not a string.
        ImportError: plotly is not installed.
    """
    scene = _build_scene(robot, trajectory, obstacles, title, safety_margin, self_margin, waypoints)
    _checked_size(scene, max_bytes)
    scene_figure, traces = _scene_figure(scene)
    charts_figure = _charts_figure(scene)
    _, pio, _ = _import_plotly()
    from plotly.offline import get_plotlyjs

    data = _page_data(scene, traces)
    data["cursors"] = len(charts_figure.layout.shapes)
    figures = {
        "rnnik-scene-figure": pio.to_json(scene_figure, validate=False),
        "rnnik-charts-figure": pio.to_json(charts_figure, validate=False),
        "rnnik-data": json.dumps(data, allow_nan=False, separators=(",", ":")),
    }
    escaped = {key: _json_for_script(text) for key, text in figures.items()}
    blobs = "\n".join(f'<script type="application/json" id="{key}">{text}</script>' for key, text in escaped.items())
    flagged = scene.flags.any()
    flagged_html = ""
    if flagged:
        shown = flagged[:60]
        buttons = "".join(f'<button type="button" data-waypoint="{k}">{k}</button>' for k in shown)
        more = f" and {len(flagged) - len(shown)} more" if len(flagged) > len(shown) else ""
        flagged_html = f'<div class="rnnik-flagged">flagged waypoints: {buttons}{more}</div>'
    speeds = "".join(f'<option value="{s:g}"{" selected" if s == 1.0 else ""}>{s:g}x</option>' for s in _SPEEDS)
    attributes = {
        "data-frames": data["frames"], "data-waypoints": data["frames"], "data-shapes": data["shapes"],
        "data-links": data["links"], "data-bodies": data["bodies"], "data-flagged": len(flagged), "data-current": 0, "data-ready": "false",
    }
    root_attributes = " ".join(f'{key}="{value}"' for key, value in attributes.items())
    title_text = html.escape(scene.title)
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="rnnik viewer">
<title>{title_text}</title>
<style>{_STYLE}</style>
</head>
<body>
<div id="rnnik-viewer" {root_attributes}>
<h1>{title_text}</h1>
<div class="rnnik-summary">{html.escape(_summary(scene))}</div>
<div class="rnnik-controls">
<button type="button" id="rnnik-first" title="first waypoint">|&#x25C0; first</button>
<button type="button" id="rnnik-back" title="previous waypoint (left arrow)">&#x25C0; back</button>
<button type="button" id="rnnik-play" title="play / pause (space)">&#x25B6; play</button>
<button type="button" id="rnnik-forward" title="next waypoint (right arrow)">next &#x25B6;</button>
<button type="button" id="rnnik-last" title="last waypoint">last &#x25B6;|</button>
<label>speed <select id="rnnik-speed">{speeds}</select></label>
<span>1x = real time; drag the scene to orbit, scroll to zoom</span>
</div>
<div class="rnnik-status" id="rnnik-status"></div>
{flagged_html}
<div class="rnnik-views">
<div id="rnnik-plot"></div>
<div id="rnnik-charts"></div>
</div>
</div>
{blobs}
<script>window.PlotlyConfig = {{MathJaxConfig: "local"}};</script>
<script>{get_plotlyjs()}</script>
<script>{_SCRIPT}</script>
</body>
</html>
"""


def write_html(path: PathLike, robot: Robot, trajectory: Trajectory, obstacles: Iterable[object] = (),
               title: Optional[str] = None, safety_margin: Optional[float] = None,
               self_margin: Optional[float] = None, *, waypoints: Optional[npt.ArrayLike] = None,
               max_bytes: Optional[int] = MAX_PAGE_BYTES) -> Path:
    """Writes the viewer of a planned path as one self-contained HTML file.

    Everything is checked and the page is built before the file is opened, so bad input leaves
    no file behind. A robot with link bodies is drawn with them (see the module docs): a
    100-waypoint page of the Panda is about 8.7 MB with ``Robot.panda(collision="hulls")``
    (written in some 2.5 s) and 6.2 MB with ``collision="capsules"``, against 4.9 MB with bare
    segments.

    Args:
        path: the file to write (its folder must exist).
        robot: the robot that planned the path; its link bodies, when it has them, are drawn
            at every waypoint.
        trajectory: the planned path (``Solver.track`` or ``rnnik.Trajectory.load``): its joint
            values, status, errors and clearances, its ``dt`` and the fields in
            ``OPTIONAL_FIELDS``.
        obstacles: the obstacle shapes, drawn in the world frame (see ``rnnik._geometry``).
        title: the page title (default: the robot's name and the waypoint count).
        safety_margin: the link-obstacle clearance the solver kept, m: drawn as a line, and
            waypoints closer than it are flagged (without it, only penetration is flagged).
        self_margin: the same for the link-link clearance, m.
        waypoints: the desired path, shape (N, 3) positions or (N, 4, 4) poses, m, drawn dashed.
        max_bytes: the largest page to write, bytes (default ``MAX_PAGE_BYTES``, 100 MB; None:
            no limit); the size is reckoned (``estimate_bytes``) before the page is built.

    Returns:
        The path written.

    Raises:
        InputError: the trajectory's joint count differs from the robot's, its fields differ
            in length, it is empty or holds a non-finite joint value, ``dt`` or a margin is not a
            number, a margin is negative or not finite, the waypoints do not match, an obstacle
            cannot be drawn, or the page would be larger than ``max_bytes``.
        TypeError: ``title`` is not a string.
        ImportError: plotly is not installed.
    """
    page = render_html(robot, trajectory, obstacles, title, safety_margin, self_margin, waypoints=waypoints,
                       max_bytes=max_bytes)
    target = Path(path)
    target.write_text(page, encoding="utf-8")
    return target
