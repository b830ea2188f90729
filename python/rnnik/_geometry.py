"""Triangle meshes of the obstacle shapes, link capsules and link bodies, in the world frame,
for drawing.

Both the matplotlib figures (``rnnik.plot``) and the HTML viewer (``rnnik.viewer``) draw shapes
through this module, so every shape looks the same in both. A mesh is a ``Mesh``: vertices
(V, 3) in m in the world frame and faces (F, 3) of vertex indices, each face counter-clockwise
seen from outside (so the normals point out of the solid, and a closed mesh has a positive
signed volume).

The meshes come from the core (``Obstacle.display_mesh``, ``rnnik._rnnik.capsule_mesh``), so
drawing never re-derives a shape's geometry. An object that is not an ``rnnik.Obstacle`` draws
when its class is named like a shape class (``type(shape).__name__``, one of ``SHAPE_KINDS``)
and it has that class's constructor arguments as attributes (``center`` and ``radius`` for a
``Sphere``, ``half_extents`` and ``pose`` for a ``Box``, ...): it is rebuilt as that class,
with the class's checks. A ``HalfSpace`` is drawn as a square patch of half side
``plane_half_size``. A ``name`` attribute, when present and not empty, names the mesh; otherwise
it is ``obstacle<i>``. Curved surfaces are approximated with ``resolution`` segments around (the
mesh lies inside the true surface, by at most ``r (1 - cos(pi / resolution))``).

A robot with link bodies (``Robot.collision_geometry`` other than ``"segments"``) is drawn by its
bodies: ``link_body_meshes(robot, q)`` gives one mesh per body shape placed at ``q``
(``Robot.link_bodies``), named after its link, and ``merge_meshes`` joins them into one mesh, so
that a figure or a page draws the whole arm as a single surface.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Iterable, Optional

import numpy as np
import numpy.typing as npt

from rnnik import _rnnik
from rnnik._rnnik import HalfSpace, InputError, Obstacle

__all__ = [
    "Mesh",
    "SHAPE_KINDS",
    "obstacle_mesh",
    "obstacle_meshes",
    "capsule_mesh",
    "link_body_meshes",
    "merge_meshes",
    "has_link_bodies",
    "LINK_RESOLUTION",
    "shape_name",
    "signed_volume",
    "bounding_points",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

SHAPE_KINDS: tuple[str, ...] = tuple(cls.__name__ for cls in Obstacle.__subclasses__())
"""The shape class names this module draws: the binding's shape classes, in its order."""

LINK_RESOLUTION = 10
"""Segments around the curved link bodies (capsules, spheres, cylinders) in the figures and the
viewer: an arm is drawn at every shown posture, so its bodies are meshed coarser than the
obstacles (a capsule of 1 cm radius then lies within 0.5 mm of its surface)."""

@dataclass(frozen=True)
class Mesh:
    """A triangle mesh in the world frame.

    Attributes:
        name: the shape's name.
        kind: the shape's class name (one of ``SHAPE_KINDS``), or ``"link"`` for a link capsule.
        vertices: shape (V, 3), m, world frame.
        faces: shape (F, 3), int64 indices into ``vertices``, counter-clockwise seen from outside.
    """

    name: str
    kind: str
    vertices: FloatArray
    faces: IntArray


def shape_name(shape: object, index: int) -> str:
    """The shape's ``name`` attribute, or ``obstacle<index>`` when it has none (or an empty one)."""
    name = getattr(shape, "name", None)
    return str(name) if name else f"obstacle{index}"


def capsule_mesh(a: npt.ArrayLike, b: npt.ArrayLike, radius: float, *, resolution: int = 24,
                 name: str = "capsule", kind: str = "Capsule") -> Mesh:
    """The capsule around segment a -> b (a sphere when a = b).

    Args:
        a: segment start, shape (3,), m, world frame.
        b: segment end, shape (3,), m, world frame.
        radius: m, >= 0.
        resolution: segments around the axis, >= 3.
        name: the mesh's name.
        kind: the mesh's kind.

    Returns:
        The mesh.

    Raises:
        InputError: a point is not 3 finite values or the radius is negative or not finite.
    """
    vertices, faces = _rnnik.capsule_mesh(a, b, float(radius), int(resolution))
    return Mesh(name, kind, vertices, faces)


def has_link_bodies(robot: _rnnik.Robot) -> bool:
    """Whether the robot carries link bodies (``collision_geometry`` other than ``"segments"``)."""
    return str(robot.collision_geometry) != "segments"


def link_body_meshes(robot: _rnnik.Robot, q: npt.ArrayLike, *, resolution: int = LINK_RESOLUTION) -> list[Mesh]:
    """The meshes of the robot's link bodies at one configuration, in the world frame: one per
    body shape (``Robot.link_bodies``: fixed bodies first, then base to tip), named after its
    link, of kind the shape's class name. Empty for a robot without bodies.

    Args:
        robot: the robot.
        q: joint values, shape (dof,), rad or m.
        resolution: segments around curved surfaces, >= 3.

    Returns:
        The meshes.

    Raises:
        InputError: ``q`` does not have the robot's joint count or is not finite.
    """
    meshes = []
    for link, shapes in robot.link_bodies(q):
        for shape in shapes:
            vertices, faces = shape.display_mesh(max(3, int(resolution)))
            meshes.append(Mesh(str(link), type(shape).__name__, np.ascontiguousarray(vertices, dtype=np.float64),
                               np.ascontiguousarray(faces, dtype=np.int64)))
    return meshes


def merge_meshes(meshes: Iterable[Mesh], *, name: str = "merged", kind: str = "merged") -> Mesh:
    """One mesh holding every face of ``meshes`` (their vertices stacked in order, each face
    renumbered into the stack); no faces and no vertices when ``meshes`` is empty."""
    vertices, faces = [], []
    offset = 0
    for mesh in meshes:
        vertices.append(mesh.vertices)
        faces.append(mesh.faces + offset)
        offset += len(mesh.vertices)
    if not vertices:
        return Mesh(name, kind, np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    return Mesh(name, kind, np.vstack(vertices), np.vstack(faces))


def _as_obstacle(shape: object, index: int, name: str) -> Obstacle:
    """``shape`` itself when it is an ``rnnik.Obstacle``, else the shape class of its class name
    built from its attributes."""
    if isinstance(shape, Obstacle):
        return shape
    kind = type(shape).__name__
    cls = getattr(_rnnik, kind, None) if kind in SHAPE_KINDS else None
    if cls is None:
        raise InputError(f"obstacle {index} ({name!r}): cannot draw a shape of type {kind!r}; "
                         f"known shapes: {', '.join(SHAPE_KINDS)}")
    arguments = {}
    for parameter in inspect.signature(cls).parameters.values():
        if parameter.name == "name":
            continue
        value = getattr(shape, parameter.name, None)
        if value is None and parameter.default is inspect.Parameter.empty:
            raise InputError(f"{kind} {name!r}: missing attribute {parameter.name!r}")
        if value is not None:
            arguments[parameter.name] = value
    try:
        obstacle: Obstacle = cls(**arguments)
    except InputError as error:
        raise InputError(f"{kind} {name!r}: {error}") from None
    return obstacle


def obstacle_mesh(shape: object, index: int = 0, *, resolution: int = 24, plane_half_size: float = 1.0,
                  plane_center: Optional[npt.ArrayLike] = None) -> Mesh:
    """The triangle mesh of one obstacle shape, in the world frame.

    Args:
        shape: an ``rnnik.Obstacle``, or an object named and shaped like one (see the module docs).
        index: the shape's position in its list, for the default name ``obstacle<index>``.
        resolution: segments around curved surfaces, >= 3.
        plane_half_size: half the side of the square drawn for a ``HalfSpace``, m, > 0.
        plane_center: the square is centred on this point's projection onto the plane, shape
            (3,), m (default: the half-space's ``point``), so that it spans a given view.

    Returns:
        The mesh.

    Raises:
        InputError: an unknown shape class, or attributes the shape class refuses.
    """
    name = shape_name(shape, index)
    obstacle = _as_obstacle(shape, index, name)
    kind = type(obstacle).__name__
    vertices, faces = obstacle.display_mesh(max(3, int(resolution)), float(plane_half_size))
    if plane_center is not None and isinstance(obstacle, HalfSpace):
        # Slide the patch within its plane, so that it is centred under plane_center.
        center = np.asarray(plane_center, dtype=np.float64).reshape(3)
        offset = center - obstacle.point
        vertices = vertices + (offset - float(offset @ obstacle.normal) * obstacle.normal)
    return Mesh(name, kind, np.ascontiguousarray(vertices, dtype=np.float64), np.ascontiguousarray(faces, dtype=np.int64))


def obstacle_meshes(shapes: Iterable[object], *, resolution: int = 24, plane_half_size: float = 1.0) -> list[Mesh]:
    """The meshes of a list of shapes (``obstacle_mesh`` of each, with its index).

    Raises:
        InputError: a shape cannot be drawn (see ``obstacle_mesh``).
    """
    return [obstacle_mesh(s, i, resolution=resolution, plane_half_size=plane_half_size)
            for i, s in enumerate(shapes)]


def signed_volume(vertices: npt.ArrayLike, faces: npt.ArrayLike) -> float:
    """The signed volume enclosed by a triangle mesh, m^3 (positive when the faces are
    counter-clockwise seen from outside and the mesh is closed)."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if f.size == 0:
        return 0.0
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def bounding_points(meshes: Iterable[Mesh], skip_kinds: Optional[set[str]] = None) -> FloatArray:
    """Every vertex of the meshes, shape (n, 3) (none of the kinds in ``skip_kinds``)."""
    chunks = [m.vertices for m in meshes if not skip_kinds or m.kind not in skip_kinds]
    return np.vstack(chunks) if chunks else np.zeros((0, 3))
