"""The HTML viewer and the shape meshes behind it: every shape becomes a closed, outward mesh in
the right place; the page is self-contained and says what it holds; bad input raises InputError
before anything is written. (The page in a real browser: test_viewer_browser.py.)"""

from __future__ import annotations

import functools
import json
import math
import os
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

import rnnik
from rnnik import _geometry, viewer

from conftest import REPO_ROOT, run_python

# plotly (the viewer extra) is in python/requirements-dev.txt: without it these tests fail, not skip.
import plotly  # noqa: E402,F401


# Stand-ins for the shape classes: named like a class, with its constructor arguments as attributes.
def shape(kind: str, **attributes: Any) -> Any:
    return type(kind, (SimpleNamespace,), {})(**attributes)


def rotation_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def pose(rotation: np.ndarray, translation: Any) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = translation
    return T


# A rotation about (1, 1, 1) by 0.7 rad, so no axis of a shape frame lines up with the world's.
_AXIS = np.ones(3) / math.sqrt(3.0)
_K = np.array([[0, -_AXIS[2], _AXIS[1]], [_AXIS[2], 0, -_AXIS[0]], [-_AXIS[1], _AXIS[0], 0]])
TILT = np.eye(3) + math.sin(0.7) * _K + (1 - math.cos(0.7)) * _K @ _K
TILTED = pose(TILT, [0.3, -0.2, 0.5])

CUBE = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
TETRA_VERTICES = [[0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.2]]
TETRA_FACES = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]


def all_shapes() -> list[Any]:
    """One of each shape, named, away from the arm's path in the circle scenario."""
    return [
        rnnik.Sphere(center=(0.6, 0.0, 0.5), radius=0.1),
        shape("Capsule", a=[0.2, 0.3, 0.9], b=[0.5, 0.3, 1.0], radius=0.05, name="bar"),
        shape("HalfSpace", point=[0.0, 0.0, -0.01], normal=[0.0, 0.0, 2.0], name="floor"),
        shape("Box", half_extents=[0.1, 0.05, 0.2], pose=pose(np.eye(3), [0.3, -0.5, 0.2]), name="crate"),
        shape("Cylinder", radius=0.06, half_height=0.25, pose=pose(rotation_z(0.5), [0.0, 0.5, 0.3]), name="post"),
        shape("ConvexHull", points=CUBE * 0.1, pose=pose(np.eye(3), [-0.4, 0.0, 0.8]), name="rock"),
        shape("TriMesh", vertices=TETRA_VERTICES, faces=TETRA_FACES, pose=pose(np.eye(3), [-0.4, -0.4, 0.3]),
              name="wedge"),
    ]


def assert_closed_and_outward(mesh: _geometry.Mesh) -> None:
    """Every edge is shared by exactly two faces, in opposite directions, and the volume is > 0
    (vertices at the same place count as one: a cylinder's rim is kept sharp by doubling it)."""
    _, weld = np.unique(np.round(mesh.vertices, 12), axis=0, return_inverse=True)
    faces = weld.ravel()[mesh.faces]
    assert all(len(set(face)) == 3 for face in faces.tolist()), "a face is degenerate"
    edges: Counter[tuple[int, int]] = Counter()
    for a, b, c in faces.tolist():
        for edge in ((a, b), (b, c), (c, a)):
            edges[edge] += 1
    assert all(count == 1 for count in edges.values()), "an edge is used twice in one direction"
    assert all(edges[(b, a)] == 1 for a, b in edges), "an edge has no opposite"
    assert _geometry.signed_volume(mesh.vertices, mesh.faces) > 0.0


# --- meshes ---------------------------------------------------------------------------------


def test_sphere_mesh_of_the_real_class() -> None:
    mesh = _geometry.obstacle_mesh(rnnik.Sphere(center=(0.6, 0.0, 0.5), radius=0.1), 2, resolution=48)
    assert (mesh.name, mesh.kind) == ("obstacle2", "Sphere")
    np.testing.assert_allclose(np.linalg.norm(mesh.vertices - [0.6, 0.0, 0.5], axis=1), 0.1, atol=1e-15)
    assert_closed_and_outward(mesh)
    # Inscribed polyhedron: a little under the true volume, 4/3 pi r^3.
    volume = _geometry.signed_volume(mesh.vertices, mesh.faces)
    assert 0.98 * (4 / 3) * math.pi * 1e-3 < volume < (4 / 3) * math.pi * 1e-3


def test_capsule_mesh_hugs_its_segment() -> None:
    a, b = np.array([0.2, 0.3, 0.9]), np.array([0.5, 0.3, 1.0])
    mesh = _geometry.obstacle_mesh(shape("Capsule", a=a, b=b, radius=0.05, name="bar"), resolution=64)
    axis = (b - a) / np.linalg.norm(b - a)
    t = np.clip((mesh.vertices - a) @ axis, 0.0, np.linalg.norm(b - a))
    distance = np.linalg.norm(mesh.vertices - (a + np.outer(t, axis)), axis=1)
    np.testing.assert_allclose(distance, 0.05, atol=1e-12)
    assert_closed_and_outward(mesh)
    exact = math.pi * 0.05**2 * np.linalg.norm(b - a) + (4 / 3) * math.pi * 0.05**3
    assert 0.99 * exact < _geometry.signed_volume(mesh.vertices, mesh.faces) < exact
    # A zero-length capsule is a sphere.
    ball = _geometry.capsule_mesh(a, a, 0.05)
    np.testing.assert_allclose(np.linalg.norm(ball.vertices - a, axis=1), 0.05, atol=1e-15)


def test_box_mesh_is_its_eight_corners_under_the_pose() -> None:
    half = np.array([0.1, 0.2, 0.3])
    mesh = _geometry.obstacle_mesh(shape("Box", half_extents=half, pose=TILTED, name="table"))
    assert (mesh.name, len(mesh.vertices), len(mesh.faces)) == ("table", 8, 12)
    local = (mesh.vertices - TILTED[:3, 3]) @ TILT
    np.testing.assert_allclose(np.abs(local), np.broadcast_to(half, (8, 3)), atol=1e-15)
    assert_closed_and_outward(mesh)
    assert _geometry.signed_volume(mesh.vertices, mesh.faces) == pytest.approx(8 * 0.1 * 0.2 * 0.3, rel=1e-12)


def test_cylinder_axis_is_the_pose_z() -> None:
    mesh = _geometry.obstacle_mesh(shape("Cylinder", radius=0.1, half_height=0.5, pose=TILTED), resolution=64)
    local = (mesh.vertices - TILTED[:3, 3]) @ TILT
    assert local[:, 2].min() == pytest.approx(-0.5) and local[:, 2].max() == pytest.approx(0.5)
    radial = np.linalg.norm(local[:, :2], axis=1)
    assert radial.max() == pytest.approx(0.1, abs=1e-15)
    assert_closed_and_outward(mesh)
    exact = math.pi * 0.1**2 * 1.0
    assert 0.99 * exact < _geometry.signed_volume(mesh.vertices, mesh.faces) < exact


def test_convex_hull_of_a_cube_with_points_inside() -> None:
    inside = np.random.default_rng(3).uniform(0.1, 0.9, size=(40, 3))
    points = np.vstack([inside[:20], CUBE, inside[20:]])
    mesh = _geometry.obstacle_mesh(shape("ConvexHull", points=points, pose=TILTED))
    assert len(mesh.vertices) == 8  # only the corners are on the hull
    np.testing.assert_allclose(np.sort((mesh.vertices - TILTED[:3, 3]) @ TILT, axis=0),
                               np.sort(CUBE, axis=0), atol=1e-14)
    assert_closed_and_outward(mesh)
    assert _geometry.signed_volume(mesh.vertices, mesh.faces) == pytest.approx(1.0, rel=1e-12)


def test_convex_hull_of_a_random_cloud_holds_every_point() -> None:
    points = np.random.default_rng(7).normal(size=(300, 3))
    mesh = _geometry.obstacle_mesh(rnnik.ConvexHull(points=points))
    assert_closed_and_outward(mesh)
    # Its vertices are points of the cloud, and no point lies outside any face.
    assert all(np.min(np.linalg.norm(points - v, axis=1)) < 1e-15 for v in mesh.vertices)
    a, b, c = (mesh.vertices[mesh.faces[:, k]] for k in range(3))
    normals = np.cross(b - a, c - a)
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    heights = np.einsum("fk,fpk->fp", normals, points[None, :, :] - a[:, None, :])
    assert heights.max() <= 1e-12


def test_flat_and_degenerate_hulls_are_refused_by_the_class() -> None:
    square = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.5, 0.5, 0]]
    with pytest.raises(rnnik.InputError, match="ConvexHull 'slab'.*do not span a volume"):
        _geometry.obstacle_mesh(shape("ConvexHull", points=square, name="slab"))
    with pytest.raises(rnnik.InputError, match="ConvexHull 'pebble'.*do not span a volume"):
        _geometry.obstacle_mesh(shape("ConvexHull", points=[[1, 1, 1]] * 4, name="pebble"))


def test_trimesh_is_moved_by_its_pose() -> None:
    mesh = _geometry.obstacle_mesh(shape("TriMesh", vertices=TETRA_VERTICES, faces=TETRA_FACES, pose=TILTED))
    np.testing.assert_allclose(mesh.vertices, np.array(TETRA_VERTICES) @ TILT.T + TILTED[:3, 3], atol=1e-15)
    np.testing.assert_array_equal(mesh.faces, TETRA_FACES)
    assert_closed_and_outward(mesh)
    assert _geometry.signed_volume(mesh.vertices, mesh.faces) == pytest.approx(0.2**3 / 6, rel=1e-12)


def test_half_space_patch_faces_along_the_normal() -> None:
    plane = shape("HalfSpace", point=[0.0, 0.0, 0.2], normal=[0.0, 3.0, 4.0])
    mesh = _geometry.obstacle_mesh(plane, plane_half_size=0.5, plane_center=[1.0, 1.0, 1.0])
    normal = np.array([0.0, 0.6, 0.8])
    np.testing.assert_allclose((mesh.vertices - [0.0, 0.0, 0.2]) @ normal, 0.0, atol=1e-15)
    a, b, c = mesh.vertices[mesh.faces[0]]
    face_normal = np.cross(b - a, c - a)
    np.testing.assert_allclose(face_normal / np.linalg.norm(face_normal), normal, atol=1e-15)
    # Centred on the projection of plane_center, side 2 * half.
    centre = np.array([1.0, 1.0, 1.0])
    projected = centre - ((centre - [0.0, 0.0, 0.2]) @ normal) * normal
    np.testing.assert_allclose(mesh.vertices.mean(axis=0), projected, atol=1e-15)
    assert np.linalg.norm(mesh.vertices[0] - mesh.vertices[1]) == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        (shape("Torus", radius=1.0), "cannot draw a shape of type 'Torus'"),
        (shape("Sphere", center=[0, 0], radius=1.0), r"Sphere 'obstacle4': `center` has length 2, expected 3"),
        (shape("Sphere", center=[0, 0, 0], radius=-1.0), "`radius` = -1 is invalid: must be finite and >= 0"),
        (shape("Sphere", radius=1.0), "missing attribute 'center'"),
        (shape("Capsule", a=[0, 0, 0], b=[0, 0, math.nan], radius=0.1), "`b` has a non-finite value"),
        (shape("HalfSpace", point=[0, 0, 0], normal=[0, 0, 0]), "`normal` must be non-zero"),
        (shape("Box", half_extents=[0.1, -0.1, 0.1]), "`half_extents` must be finite, > 0"),
        (shape("Box", half_extents=[0.1, 0.1, 0.1], pose=np.eye(3)), r"`pose` must have shape \(4, 4\)"),
        (shape("Cylinder", radius=0.1, half_height=math.inf), "`half_height` must be finite"),
        (shape("ConvexHull", points=[[0, 0], [1, 1]]), r"`points` must have shape \(N, 3\)"),
        (shape("TriMesh", vertices=TETRA_VERTICES, faces=[[0, 1, 4]]), "indexes vertex 4, but there are 4"),
        (shape("TriMesh", vertices=TETRA_VERTICES, faces=[[0, 1.5, 2]]), "1.5 is not a vertex index"),
    ],
)
def test_bad_shapes_raise_input_error(bad: Any, message: str) -> None:
    with pytest.raises(rnnik.InputError, match=message):
        _geometry.obstacle_mesh(bad, 4)


def test_display_meshes_come_from_the_core_for_every_class() -> None:
    """Obstacle.display_mesh: (V, 3) float64 and (F, 3) int64, closed and outward for every
    bounded shape; the patch size is checked; link capsules from the core's capsule."""
    for stand_in in all_shapes():
        kind = type(stand_in).__name__
        real = stand_in if isinstance(stand_in, rnnik.Obstacle) else getattr(rnnik, kind)(
            **{k: v for k, v in vars(stand_in).items() if k != "name"})
        vertices, faces = real.display_mesh(resolution=16, plane_half_size=0.5)
        assert vertices.dtype == np.float64 and faces.dtype == np.int64, kind
        assert vertices.shape[1] == 3 and faces.shape[1] == 3 and faces.max() < len(vertices), kind
        if kind != "HalfSpace":
            assert_closed_and_outward(_geometry.Mesh("", kind, vertices, faces))
    sphere = rnnik.Sphere(center=(0.0, 0.0, 0.0), radius=0.1)
    # 24 around, 13 rings of which two are poles: as the meshes drawn before the core made them.
    assert sphere.display_mesh()[0].shape == (2 + 11 * 24, 3)
    assert sphere.display_mesh(resolution=1)[0].shape == sphere.display_mesh(resolution=3)[0].shape
    with pytest.raises(rnnik.InputError, match="plane_half_size"):
        rnnik.HalfSpace(point=(0, 0, 0), normal=(0, 0, 1)).display_mesh(plane_half_size=0.0)
    vertices, faces = rnnik._rnnik.capsule_mesh([0, 0, 0], [0.5, 0, 0], 0.05, 32)
    assert_closed_and_outward(_geometry.Mesh("link", "link", vertices, faces))
    with pytest.raises(rnnik.InputError, match="radius"):
        rnnik._rnnik.capsule_mesh([0, 0, 0], [0.5, 0, 0], -0.05)


@pytest.mark.parametrize("index", range(1, 7))
def test_the_real_shape_classes_draw_like_the_stand_ins(index: int) -> None:
    """Each real shape class meshes exactly as its stand-in with the same attributes (the
    attributes this module reads are the classes' own)."""
    stand_in = all_shapes()[index]
    kind = type(stand_in).__name__
    cls = getattr(rnnik, kind)
    fields = {key: value for key, value in vars(stand_in).items() if key != "name"}
    real = cls(**fields)
    expected = _geometry.obstacle_mesh(stand_in, 3, plane_half_size=0.7)
    mesh = _geometry.obstacle_mesh(real, 3, plane_half_size=0.7)
    assert mesh.kind == kind
    np.testing.assert_allclose(mesh.vertices, expected.vertices, atol=1e-12)
    np.testing.assert_array_equal(mesh.faces, expected.faces)


def test_every_shape_kind_draws() -> None:
    meshes = _geometry.obstacle_meshes(all_shapes())
    assert [m.kind for m in meshes] == list(_geometry.SHAPE_KINDS)
    assert [m.name for m in meshes] == ["obstacle0", "bar", "floor", "crate", "post", "rock", "wedge"]


# --- the page -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def circle_track(circle_solver: rnnik.Solver, circle: Any) -> rnnik.Trajectory:
    return circle_solver.track(circle.waypoints, circle.q0, dt=circle.dt)


def page_data(page: str, name: str = "rnnik-data") -> dict[str, Any]:
    """A JSON element of the page: ``rnnik-data`` (what the panel shows), ``rnnik-scene-figure``
    or ``rnnik-charts-figure`` (the plotly figures)."""
    match = re.search(f'<script type="application/json" id="{name}">(.*?)</script>', page, re.S)
    assert match is not None
    data: dict[str, Any] = json.loads(match.group(1))
    return data


def root_attributes(page: str) -> dict[str, str]:
    match = re.search(r'<div id="rnnik-viewer" ([^>]*)>', page)
    assert match is not None
    return dict(re.findall(r'(data-[a-z-]+)="([^"]*)"', match.group(1)))


def test_page_is_self_contained_and_says_what_it_holds(tmp_path: Path, circle: Any, circle_track: Any) -> None:
    path = viewer.write_html(tmp_path / "circle.html", circle.robot, circle_track, circle.obstacles,
                             title="circle <test>", safety_margin=circle.safety_margin, waypoints=circle.waypoints)
    page = path.read_text(encoding="utf-8")
    # Every script inline: no external script, stylesheet, image or frame.
    assert re.findall(r"<script[^>]*\ssrc=", page) == []
    assert re.findall(r"<(link|img|iframe)\b", page) == []
    assert page.count("<script") >= 3 and "Plotly.newPlot" in page and "Plotly.addFrames" in page
    assert "<title>circle &lt;test&gt;</title>" in page
    assert 4_000_000 < len(page.encode()) < 6_000_000  # plotly.js is about 4.8 MB of it
    assert root_attributes(page) == {"data-frames": "100", "data-waypoints": "100", "data-shapes": "1",
                                     "data-links": "3", "data-bodies": "0", "data-flagged": "0",
                                     "data-current": "0", "data-ready": "false"}
    data = page_data(page)
    assert (data["frames"], data["shapes"], data["links"], data["dof"]) == (100, 1, 3, 7)
    assert data["shapeKinds"] == ["Sphere"] and data["shapeNames"] == ["obstacle0"]
    assert data["flagged"] == {"notConverged": [], "margin": [], "selfMargin": [], "swept": []}
    assert data["times"][0] == pytest.approx(0.1) and data["times"][-1] == pytest.approx(10.0)
    assert data["frameSeconds"] == pytest.approx(0.1)
    np.testing.assert_allclose(data["min_clearance"], circle_track.min_clearance)
    assert data["status"] == ["converged"] * 100
    assert set(data["traces"]) == {"arm", "flange", "capsules", "bodies", "baseColumn", "obstacles"}
    assert data["traces"]["capsules"] is None and len(data["traces"]["obstacles"]) == 1
    # The PA-10 has bare segments: no link bodies.
    assert (data["traces"]["bodies"], data["bodies"], data["bodyGeometry"]) == (None, 0, "segments")
    # The trajectory carries the self-collision and swept-check fields (inf, NaN and "off" here).
    assert set(data["fields"]) == {"stop_reason", "residual", "steps", "rhs_evals", "min_self_clearance",
                                   "swept_clearance", "swept_status"}
    scene = page_data(page, "rnnik-scene-figure")
    assert len(scene["frames"]) == 100 and len(scene["layout"]["sliders"][0]["steps"]) == 100
    assert [t["type"] for t in scene["data"]].count("mesh3d") == 1
    charts = page_data(page, "rnnik-charts-figure")
    assert data["cursors"] == len(charts["layout"]["shapes"]) == 3  # checks, position error, clearance


def test_page_frames_hold_the_arm_at_each_waypoint(circle: Any, circle_track: Any) -> None:
    """The frames carry the link points of each waypoint, to the µm the page rounds them to."""
    page = viewer.render_html(circle.robot, circle_track, circle.obstacles)
    frames = page_data(page, "rnnik-scene-figure")["frames"]
    assert [f["name"] for f in frames] == [str(k) for k in range(100)]
    segments = circle.robot.link_segments(circle_track.q)
    arm_index = page_data(page)["traces"]["arm"]
    for k in (0, 37, 99):
        arm = frames[k]["data"][frames[k]["traces"].index(arm_index)]
        points = np.column_stack([arm["x"], arm["y"], arm["z"]])
        expected = np.vstack([segments[k, 0, 0], segments[k, :, 1]])
        np.testing.assert_allclose(points, expected, atol=5e-7)


class FakeTrajectory:
    """A planned trajectory with some fields replaced (``changes``); the rest are the real one's.
    By default the swept and self checks report clear waypoints and a tiny orientation error."""

    def __init__(self, real: Any, **changes: Any) -> None:
        self._real = real
        count = len(real.q)
        self.orientation_error = np.full(count, 1e-12)
        self.min_self_clearance = np.full(count, 0.05)
        self.swept_clearance = np.full(count, 0.002)
        self.swept_status = ["clear"] * count
        for name, value in changes.items():
            setattr(self, name, value)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._real, name)


def test_flags_and_optional_fields(circle: Any, circle_track: Any) -> None:
    status = list(circle_track.status)
    status[5] = "step_cap"
    clearance = np.array(circle_track.min_clearance)
    clearance[40] = circle.safety_margin - 2e-9  # below the margin by more than the slack
    clearance[41] = circle.safety_margin - 0.5e-9  # on it, to round-off: not flagged
    self_clearance = np.full(100, 0.05)
    self_clearance[60] = 0.001
    swept = ["clear"] * 100
    swept[70], swept[71], swept[72] = "contact", "undecided", "off"
    fake = FakeTrajectory(circle_track, status=status, min_clearance=clearance,
                          min_self_clearance=self_clearance, swept_status=swept)
    page = viewer.render_html(circle.robot, fake, circle.obstacles, safety_margin=circle.safety_margin,
                              self_margin=0.01)
    data = page_data(page)
    assert data["flagged"] == {"notConverged": [5], "margin": [40], "selfMargin": [60], "swept": [70, 71]}
    assert data["flagsOf"][5] == ["not converged"] and data["flagsOf"][70] == ["swept"]
    assert root_attributes(page)["data-flagged"] == "5"
    assert set(data["fields"]) == set(viewer.OPTIONAL_FIELDS)
    assert data["fields"]["swept_status"][71] == "undecided"
    for k in (5, 40, 60, 70, 71):
        assert f'data-waypoint="{k}"' in page
    # Without a margin only penetration is flagged.
    data = page_data(viewer.render_html(circle.robot, fake, circle.obstacles))
    assert data["flagged"]["margin"] == [] and data["flagged"]["selfMargin"] == []


def test_infinite_clearance_and_no_dt(pa10: rnnik.Robot, circle: Any) -> None:
    traj = rnnik.Solver(pa10).track(circle.waypoints[:12], circle.q0)  # no obstacles, no dt
    data = page_data(viewer.render_html(pa10, traj))
    assert data["min_clearance"] == ["inf"] * 12 and data["times"] is None and data["shapes"] == 0
    assert data["frameSeconds"] == pytest.approx(0.1)


class RobotWithColumn:
    """A robot whose fixed base column (``robot.base_column``) is replaced by ``column``."""

    def __init__(self, robot: rnnik.Robot, column: Any) -> None:
        self._robot = robot
        self.base_column = column

    def __getattr__(self, name: str) -> Any:
        return getattr(self._robot, name)


def _base_trace(page: str) -> Any:
    traces = [t for t in page_data(page, "rnnik-scene-figure")["data"] if t.get("name") == "base column (fixed)"]
    assert len(traces) <= 1
    return np.column_stack([traces[0]["x"], traces[0]["y"], traces[0]["z"]]) if traces else None


def test_base_column(circle: Any, circle_track: Any) -> None:
    # The robot's own column, when it has one.
    column = [[0.0, 0.0, 0.05], [0.0, 0.0, 0.317]]
    page = viewer.render_html(RobotWithColumn(circle.robot, column), circle_track)
    np.testing.assert_allclose(_base_trace(page), column)
    assert page_data(page)["traces"]["baseColumn"] is not None
    # None: no column drawn.
    page = viewer.render_html(RobotWithColumn(circle.robot, None), circle_track)
    assert _base_trace(page) is None and page_data(page)["traces"]["baseColumn"] is None
    # The PA-10's own: from the mounting plate up to the shoulder.
    np.testing.assert_allclose(_base_trace(viewer.render_html(circle.robot, circle_track)),
                               [[0.0, 0.0, 0.0], [0.0, 0.0, 0.317]], atol=1e-9)
    with pytest.raises(rnnik.InputError, match="base_column has shape"):
        viewer.render_html(RobotWithColumn(circle.robot, [0.0, 0.0, 1.0]), circle_track)


def test_capsule_links_are_animated(circle: Any, circle_track: Any) -> None:
    robot = circle.robot.with_link_radius(0.04, link="forearm")
    data = page_data(viewer.render_html(robot, circle_track, all_shapes()))
    assert data["traces"]["capsules"] is not None and data["shapes"] == 7
    assert data["traces"]["bodies"] is None
    assert data["shapeKinds"] == list(_geometry.SHAPE_KINDS)


# --- link bodies ----------------------------------------------------------------------------

# The Panda's flange pointing down, 0.5 m out and 0.4 m up (world frame, m).
PANDA_TARGET = rnnik.pose([0.5, 0.0, 0.4], quat_wxyz=(0.0, 1.0, 0.0, 0.0))


@functools.cache
def panda_line(count: int = 5) -> tuple[np.ndarray, Any]:
    """A short straight line of poses for the Panda (4 cm along y, the flange down) and its
    track from a cold solve of the first pose: (poses (count, 4, 4), trajectory)."""
    robot = rnnik.Robot.panda(collision="hulls")
    start = rnnik.Solver(robot, restarts=16).solve(PANDA_TARGET, (robot.lower + robot.upper) / 2.0)
    assert start.converged, start.status
    poses = np.repeat(PANDA_TARGET[None], count, axis=0)
    poses[:, 1, 3] = np.linspace(0.0, 0.04, count)
    trajectory = rnnik.Solver(robot).track(poses, start.q, dt=0.1)
    assert list(trajectory.status) == ["converged"] * count
    return poses, trajectory


def user_bodies() -> rnnik.Robot:
    """The Panda with two bodies of the user's, in their links' frames."""
    return rnnik.Robot.panda(collision="segments").with_link_bodies({
        "panda_link4": [rnnik.Sphere(center=(0.0, 0.0, 0.0), radius=0.07)],
        "panda_hand": [rnnik.Box(half_extents=(0.03, 0.1, 0.03), pose=np.eye(4)),
                       rnnik.Cylinder(radius=0.02, half_height=0.05, pose=np.eye(4))],
    })


def body_triangles(robot: rnnik.Robot, q: np.ndarray) -> tuple[int, int]:
    """The vertices and triangles of the display meshes of the robot's bodies at ``q``, at the
    resolution the figures and the viewer use."""
    meshes = [shape.display_mesh(_geometry.LINK_RESOLUTION) for _, shapes in robot.link_bodies(q) for shape in shapes]
    return sum(v.shape[0] for v, _ in meshes), sum(f.shape[0] for _, f in meshes)


# (robot, collision_geometry, body shapes, triangles per frame at LINK_RESOLUTION)
BODY_ROBOTS = {
    "hulls": (lambda: rnnik.Robot.panda(collision="hulls"), "hulls", 11, 2680),
    "capsules": (lambda: rnnik.Robot.panda(collision="capsules"), "capsules", 11, 880),
    "user": (user_bodies, "user", 3, 132),
}


@pytest.mark.parametrize("kind", list(BODY_ROBOTS))
def test_link_bodies_are_one_mesh_moved_by_every_frame(kind: str) -> None:
    make, geometry, shapes, triangles = BODY_ROBOTS[kind]
    robot = make()
    poses, trajectory = panda_line()
    page = viewer.render_html(robot, trajectory, waypoints=poses)
    data = page_data(page)
    assert (data["frames"], data["bodies"], data["bodyGeometry"]) == (5, shapes, geometry)
    assert root_attributes(page)["data-bodies"] == str(shapes)
    assert data["traces"]["capsules"] is None and data["traces"]["bodies"] is not None
    scene = page_data(page, "rnnik-scene-figure")
    body = scene["data"][data["traces"]["bodies"]]
    assert (body["type"], body["name"]) == ("mesh3d", f"link bodies ({geometry})")
    assert [t["type"] for t in scene["data"]].count("mesh3d") == 1  # no obstacles: the bodies alone
    # The arm's joint-origin polyline is still drawn and moved.
    assert scene["data"][data["traces"]["arm"]]["type"] == "scatter3d"
    frames = scene["frames"]
    assert len(frames) == len(trajectory.q) == 5
    for k, frame in enumerate(frames):
        assert frame["traces"] == [data["traces"]["arm"], data["traces"]["bodies"], data["traces"]["flange"]]
        moved = frame["data"][1]
        # The faces stay those the trace was drawn with: the frame sends only the vertices.
        assert "i" not in moved
        vertices = np.column_stack([moved["x"], moved["y"], moved["z"]])
        expected = _geometry.merge_meshes(_geometry.link_body_meshes(robot, trajectory.q[k]))
        assert body_triangles(robot, trajectory.q[k]) == (len(vertices), len(body["i"])) == \
            (len(expected.vertices), triangles)
        np.testing.assert_allclose(vertices, expected.vertices, atol=5e-7)
        np.testing.assert_array_equal(np.column_stack([body["i"], body["j"], body["k"]]), expected.faces)
    # The bodies move with the arm along the line (4 cm along y).
    first, last = (np.column_stack([frames[k]["data"][1][a] for a in "xyz"]) for k in (0, 4))
    assert np.max(np.abs(last - first)) > 0.01
    # The estimate knows the bodies.
    assert abs(viewer.estimate_bytes(robot, trajectory, waypoints=poses) / len(page.encode()) - 1) < 0.2


class BodiesThatChange:
    """A robot whose link bodies change their faces between waypoints: a sphere at the flange,
    then a box there."""

    collision_geometry = "user"

    def __init__(self, robot: rnnik.Robot, split: float) -> None:
        self._robot = robot
        self.split = split  # rad: the sphere below this first joint value, the box from it on

    def link_bodies(self, q: Any) -> list[tuple[str, list[Any]]]:
        centre = self._robot.fk(q)
        if q[0] < self.split:
            return [("panda_hand", [rnnik.Sphere(center=centre, radius=0.05)])]
        return [("panda_hand", [rnnik.Box(half_extents=(0.05, 0.05, 0.05), pose=pose(np.eye(3), centre))])]

    def __getattr__(self, name: str) -> Any:
        return getattr(self._robot, name)


def test_frames_carry_their_faces_when_the_faces_change() -> None:
    poses, trajectory = panda_line()
    q = np.asarray(trajectory.q)
    robot = BodiesThatChange(rnnik.Robot.panda(collision="segments"), float(np.median(q[:, 0])))
    assert len(set(q[:, 0] < robot.split)) == 2, "the line must use both bodies"
    page = viewer.render_html(robot, trajectory)  # type: ignore[arg-type]
    data = page_data(page)
    frames = page_data(page, "rnnik-scene-figure")["frames"]
    for k, frame in enumerate(frames):
        moved = frame["data"][frame["traces"].index(data["traces"]["bodies"])]
        triangles = 12 if q[k, 0] >= robot.split else len(rnnik.Sphere(center=(0, 0, 0), radius=1.0)
                                                           .display_mesh(_geometry.LINK_RESOLUTION)[1])
        assert len(moved["x"]) > 0 and len(moved["i"]) == len(moved["j"]) == len(moved["k"]) == triangles


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"position_error": np.zeros(99)}, r"trajectory.position_error has shape \(99,\), expected \(100,\)"),
        ({"status": ["converged"] * 101}, "trajectory.status has 101 entries, expected 100"),
        ({"swept_status": ["clear"] * 3}, "trajectory.swept_status has 3 entries"),
        ({"min_self_clearance": np.zeros((100, 2))}, r"trajectory.min_self_clearance has shape \(100, 2\)"),
        ({"q": np.zeros((100, 6))}, "6 joint values per waypoint, but robot 'pa10' has 7 joints"),
        ({"q": np.zeros((0, 7))}, "no waypoints"),
        ({"q": np.full((100, 7), math.nan)}, r"trajectory.q\[0, 0\] is not finite"),
        ({"dt": -0.1}, "trajectory.dt must be finite and > 0"),
    ],
)
def test_bad_trajectories_raise_before_writing(tmp_path: Path, circle: Any, circle_track: Any,
                                               changes: dict[str, Any], message: str) -> None:
    path = tmp_path / "bad.html"
    with pytest.raises(rnnik.InputError, match=message):
        viewer.write_html(path, circle.robot, FakeTrajectory(circle_track, **changes), circle.obstacles)
    assert not path.exists()


def test_bad_arguments_raise_before_writing(tmp_path: Path, circle: Any, circle_track: Any) -> None:
    path = tmp_path / "bad.html"
    six = rnnik.Robot.from_urdf_string(rnnik.PA10_URDF, tip_link="link6")  # the PA-10 less its last joint
    cases: list[tuple[dict[str, Any], str]] = [
        ({"safety_margin": -0.01}, "safety_margin must be finite and >= 0"),
        ({"self_margin": math.nan}, "self_margin must be finite"),
        ({"waypoints": circle.waypoints[:50]}, "50 waypoints for a trajectory of 100"),
        ({"waypoints": np.zeros((100, 2))}, r"waypoints have shape \(100, 2\)"),
        ({"obstacles": [*circle.obstacles, shape("Cone", radius=1.0)]}, "obstacle 1 .*'Cone'"),
    ]
    for kwargs, message in cases:
        arguments = {"obstacles": circle.obstacles, **kwargs}
        with pytest.raises(rnnik.InputError, match=message):
            viewer.write_html(path, circle.robot, circle_track, **arguments)
        assert not path.exists()
    assert six.dof == 6
    with pytest.raises(rnnik.InputError, match="7 joint values per waypoint, but robot 'pa10' has 6 joints"):
        viewer.write_html(path, six, circle_track)
    assert not path.exists()


def test_waypoint_poses_are_accepted(circle: Any, circle_track: Any) -> None:
    poses = np.tile(np.eye(4), (100, 1, 1))
    poses[:, :3, 3] = circle.waypoints
    page = viewer.render_html(circle.robot, circle_track, waypoints=poses)
    assert page_data(page)["frames"] == 100


def test_plotly_is_imported_only_to_write_a_page() -> None:
    result = run_python("""
        import sys
        import rnnik, rnnik.viewer, rnnik.plot
        assert "plotly" not in sys.modules, "importing rnnik loaded plotly"
        sys.modules["plotly"] = None  # as if it were not installed
        sc = rnnik.scenarios.paper_circle()
        traj = rnnik.Solver(sc.robot).track(sc.waypoints[:3], sc.q0)
        try:
            rnnik.viewer.render_html(sc.robot, traj)
        except ImportError as error:
            print(error)
    """)
    assert result.returncode == 0, result.stderr
    assert "pip install 'rnnik[viewer]'" in result.stdout


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "rnnik", *args], capture_output=True, text=True, timeout=300,
                          cwd=cwd, env=dict(os.environ, MPLBACKEND="Agg"))


def test_cli_view_scenario(tmp_path: Path) -> None:
    result = _cli("view", "--scenario", "rectangle", "--out", "rect.html", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert re.search(r"wrote rect\.html \(\d\.\d MB in \d+\.\d\d s\)", result.stdout)
    data = page_data((tmp_path / "rect.html").read_text(encoding="utf-8"))
    assert (data["frames"], data["shapes"]) == (100, 1)
    assert data["flagged"]["notConverged"] == [] and data["flagged"]["margin"] == []


def test_cli_view_pose_scenario_shows_the_orientation_error(tmp_path: Path) -> None:
    result = _cli("view", "--scenario", "circle_pose", "--out", "pose.html", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    page = (tmp_path / "pose.html").read_text(encoding="utf-8")
    data = page_data(page)
    assert data["frames"] == 100 and "orientation_error" in data["fields"]
    assert max(data["fields"]["orientation_error"]) <= 1e-6
    charts = page_data(page, "rnnik-charts-figure")
    assert data["cursors"] == len(charts["layout"]["shapes"]) == 4  # the orientation error has a chart
    # The desired path from the (N, 4, 4) targets: their positions.
    scene = page_data(page, "rnnik-scene-figure")
    desired = [t for t in scene["data"] if t.get("name") == "desired path"][0]
    positions = rnnik.scenarios.by_name("circle_pose").positions
    np.testing.assert_allclose(np.column_stack([desired["x"], desired["y"], desired["z"]]), positions, atol=5e-7)


def test_cli_view_errors(tmp_path: Path) -> None:
    result = _cli("view", "--out", "x.html", cwd=tmp_path)
    assert result.returncode == 2 and "--scenario" in result.stderr
    result = _cli("view", "--scenario", "circle", "--trajectory", "t", "--out", "x.html", cwd=tmp_path)
    assert result.returncode == 2 and "not allowed with" in result.stderr
    result = _cli("view", "--scenario", "circle", "--scene", "cell.json", "--out", "x.html", cwd=tmp_path)
    assert result.returncode == 2 and "--scene and --urdf go with --trajectory" in result.stderr
    result = _cli("view", "--scenario", "square", "--out", "x.html", cwd=tmp_path)
    assert result.returncode == 2 and "invalid choice" in result.stderr
    help_text = _cli("view", "--help", cwd=tmp_path).stdout
    for word in ("--trajectory", "--scene", "--urdf", "--tip", "self-contained"):
        assert word in help_text
    assert not list(tmp_path.iterdir())


def test_cli_view_saved_trajectory(tmp_path: Path, circle: Any, circle_track: Any) -> None:
    circle_track.save(str(tmp_path / "circle.traj"))
    result = _cli("view", "--trajectory", "circle.traj", "--out", "saved.html", "--safety-margin", "0.01",
                  cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    data = page_data((tmp_path / "saved.html").read_text(encoding="utf-8"))
    assert (data["frames"], data["shapes"], data["dof"]) == (100, 0, 7)
    assert data["status"] == list(circle_track.status)
    if hasattr(rnnik, "load_scene") and hasattr(rnnik, "Scene"):
        scene = rnnik.Scene(obstacles=list(circle.obstacles))
        (tmp_path / "scene.json").write_text(scene.to_json(), encoding="utf-8")
        result = _cli("view", "--trajectory", "circle.traj", "--scene", "scene.json", "--out", "scene.html",
                      cwd=tmp_path)
        assert result.returncode == 0, result.stderr
        assert page_data((tmp_path / "scene.html").read_text(encoding="utf-8"))["shapes"] == 1
    result = _cli("view", "--trajectory", "circle.traj", "--urdf", "arm.urdf", "--out", "x.html", cwd=tmp_path)
    assert result.returncode == 2 and "--tip" in result.stderr


def test_cli_view_loads_a_trajectory_and_a_scene(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, circle: Any,
                                                 circle_track: Any, capsys: pytest.CaptureFixture[str]) -> None:
    """The --trajectory and --scene path of ``view``, through stand-ins for ``Trajectory.load``
    and ``load_scene``: what they return is what is drawn."""
    from rnnik import cli

    status = list(circle_track.status)
    status[3] = "stalled"
    saved = FakeTrajectory(circle_track, status=status)
    loaded: list[str] = []

    class Trajectory:
        @staticmethod
        def load(path: str) -> Any:
            loaded.append(path)
            return saved

    def load_scene(path: str, allow_outside: bool = False) -> Any:
        assert not allow_outside
        loaded.append(path)
        return SimpleNamespace(obstacles=all_shapes())

    monkeypatch.setattr(rnnik, "Trajectory", Trajectory)
    monkeypatch.setattr(rnnik, "load_scene", load_scene)
    out = tmp_path / "saved.html"
    code = cli.main(["view", "--trajectory", str(tmp_path / "path.traj"), "--scene", str(tmp_path / "cell.json"),
                     "--safety-margin", "0.01", "--self-margin", "0.02", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    assert loaded == [str(tmp_path / "path.traj"), str(tmp_path / "cell.json")]
    assert "wrote" in capsys.readouterr().out
    page = out.read_text(encoding="utf-8")
    data = page_data(page)
    assert (data["frames"], data["shapes"], data["dof"]) == (100, 7, 7)
    assert data["flagged"]["notConverged"] == [3]
    # flange path + marks + arm + flange marker; no desired path for a saved trajectory
    names = [t.get("name") for t in page_data(page, "rnnik-scene-figure")["data"]]
    assert "desired path" not in names and "not converged (1)" in names
    assert "path.traj" in re.search(r"<title>(.*?)</title>", page).group(1)
    # A URDF robot whose joint count differs: InputError, reported, nothing written.
    urdf = tmp_path / "six.urdf"
    urdf.write_text(rnnik.PA10_URDF, encoding="utf-8")
    bad = tmp_path / "bad.html"
    code = cli.main(["view", "--trajectory", "t", "--urdf", str(urdf), "--tip", "link6", "--out", str(bad)])
    assert code == 2 and not bad.exists()
    assert "7 joint values per waypoint, but robot 'pa10' has 6 joints" in capsys.readouterr().err


def test_demo_writes_a_viewer_per_scenario(tmp_path: Path) -> None:
    result = _cli("demo", "--scenario", "circle", "--dpi", "30", "--out", "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert re.search(r"wrote out/circle_view\.html \(\d\.\d MB in \d+\.\d\d s\)", result.stdout)
    page = (tmp_path / "out" / "circle_view.html").read_text(encoding="utf-8")
    assert root_attributes(page)["data-frames"] == "100"
    result = _cli("demo", "--scenario", "circle", "--no-html", "--dpi", "30", "--out", "plain", cwd=tmp_path)
    assert result.returncode == 0 and not list((tmp_path / "plain").glob("*.html"))


def test_viewer_docs_match_the_page() -> None:
    """docs/viewer.md names every count and attribute the page exposes."""
    docs = (REPO_ROOT / "docs" / "viewer.md").read_text(encoding="utf-8")
    for name in ("window.rnnikViewer", "frames", "shapes", "links", "flagged", "armPoints", "data-frames",
                 "data-shapes", "data-current", "data-ready", "--enable-unsafe-swiftshader"):
        assert name in docs, name
    for name in ("data-frames", "data-shapes", "data-links", "data-flagged", "data-current", "data-ready"):
        assert name in viewer.__doc__


def test_json_in_the_page_cannot_open_a_comment_or_a_script(circle: Any, circle_track: Any) -> None:
    name = "<!--<script>&</script>"
    shapes = [shape("Sphere", center=[0.6, 0.0, 0.5], radius=0.1, name=name)]
    page = viewer.render_html(circle.robot, circle_track, shapes, title=name)
    for key in ("rnnik-data", "rnnik-scene-figure", "rnnik-charts-figure"):
        body = re.search(f'<script type="application/json" id="{key}">(.*?)</script>', page, re.S)
        assert body is not None and not set("<>&") & set(body.group(1)), key
    assert page_data(page)["shapeNames"] == [name]  # the same string once parsed
    names = [t.get("name") for t in page_data(page, "rnnik-scene-figure")["data"]]
    assert f"{name} (Sphere)" in names


def test_arguments_of_the_wrong_type_raise_typed_errors(circle: Any, circle_track: Any) -> None:
    with pytest.raises(TypeError, match="title must be a string, got 123 \\(int\\)"):
        viewer.render_html(circle.robot, circle_track, title=123)  # type: ignore[arg-type]
    with pytest.raises(rnnik.InputError, match="trajectory.dt must be a number \\(s\\), got 'x'"):
        viewer.render_html(circle.robot, FakeTrajectory(circle_track, dt="x"))
    with pytest.raises(rnnik.InputError, match="safety_margin must be a number \\(m\\), got '0.01'"):
        viewer.render_html(circle.robot, circle_track, safety_margin="0.01")  # type: ignore[arg-type]
    with pytest.raises(rnnik.InputError, match="self_margin must be a number"):
        viewer.render_html(circle.robot, circle_track, self_margin=True)
    with pytest.raises(rnnik.InputError, match="max_bytes"):
        viewer.render_html(circle.robot, circle_track, max_bytes=0)


def test_page_size_is_estimated_and_guarded(tmp_path: Path, circle: Any, circle_track: Any) -> None:
    bare = viewer.render_html(circle.robot, circle_track, circle.obstacles)
    capsules = circle.robot.with_link_radius(0.05)
    thick = viewer.render_html(capsules, circle_track, circle.obstacles)
    for robot, page in ((circle.robot, bare), (capsules, thick)):
        guess = viewer.estimate_bytes(robot, circle_track, circle.obstacles)
        size = len(page.encode())
        print(f"estimate {guess:,} B for a page of {size:,} B ({guess / size - 1:+.1%})")
        assert abs(guess / size - 1) < 0.2
    # Past the limit: refused before the page is built, nothing written.
    path = tmp_path / "big.html"
    with pytest.raises(rnnik.InputError, match="the page would be about 6 MB \\(100 waypoints, 1 obstacle shapes\\), "
                                               "above max_bytes = 5 MB"):
        viewer.write_html(path, capsules, circle_track, circle.obstacles, max_bytes=5_000_000)
    assert not path.exists()
    many = FakeTrajectory(circle_track)
    for name in ("q", "status", "position_error", "min_clearance", *viewer.OPTIONAL_FIELDS):
        value = getattr(many, name)
        setattr(many, name, list(value) * 1000 if isinstance(value, list) else np.concatenate([value] * 1000))
    with pytest.raises(rnnik.InputError, match="100000 waypoints"):
        viewer.write_html(path, capsules, many, circle.obstacles)
    assert viewer.MAX_PAGE_BYTES == 100_000_000 and not path.exists()
    assert len(viewer.render_html(circle.robot, circle_track, max_bytes=None)) > 4_000_000
