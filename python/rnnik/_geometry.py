"""Triangle meshes of the obstacle shapes and link capsules, in the world frame, for drawing.

Both the matplotlib figures (``rnnik.plot``) and the HTML viewer (``rnnik.viewer``) draw shapes
through this module, so every shape looks the same in both. A mesh is a ``Mesh``: vertices
(V, 3) in m in the world frame and faces (F, 3) of vertex indices, each face counter-clockwise
seen from outside (so the normals point out of the solid, and a closed mesh has a positive
signed volume).

Shapes are recognised by their class name (``type(shape).__name__``) and read through their
attributes, so any object with the right attributes draws:

==============  ==============================================================================
class name      attributes (m; ``pose`` a (4, 4) homogeneous transform, shape frame -> world)
==============  ==============================================================================
``Sphere``      ``center`` (3,), ``radius``
``Capsule``     ``a`` (3,), ``b`` (3,), ``radius``
``HalfSpace``   ``point`` (3,), ``normal`` (3,): solid on the side opposite the normal; drawn
                as a square patch of half side ``plane_half_size`` centred on ``point``
``Box``         ``half_extents`` (3,), ``pose``
``Cylinder``    ``radius``, ``half_height``, ``pose`` (the axis is the pose's z)
``ConvexHull``  ``points`` (P, 3) in the shape frame, ``pose``: drawn as their convex hull
``TriMesh``     ``vertices`` (V, 3) in the shape frame, ``faces`` (F, 3), ``pose``
==============  ==============================================================================

``pose`` may be absent (identity). A ``name`` attribute, when present and not empty, names the
mesh; otherwise it is ``obstacle<i>``. Curved surfaces are approximated with ``resolution``
segments around (the mesh lies inside the true surface, by at most
``r (1 - cos(pi / resolution))``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Iterable, Optional

import numpy as np
import numpy.typing as npt

from rnnik._rnnik import InputError

__all__ = [
    "Mesh",
    "SHAPE_KINDS",
    "obstacle_mesh",
    "obstacle_meshes",
    "capsule_mesh",
    "convex_hull_faces",
    "shape_name",
    "signed_volume",
    "bounding_points",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

SHAPE_KINDS: tuple[str, ...] = ("Sphere", "Capsule", "HalfSpace", "Box", "Cylinder", "ConvexHull", "TriMesh")
"""The shape class names this module draws."""

# Points closer than this (relative to the point cloud's size) count as one in the hull.
_HULL_RELATIVE_EPS = 1e-10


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


def _attribute(shape: object, kind: str, name: str, attribute: str) -> object:
    value = getattr(shape, attribute, None)
    if value is None:
        raise InputError(f"{kind} {name!r}: missing attribute {attribute!r}")
    return value


def _numeric(shape: object, kind: str, name: str, attribute: str) -> FloatArray:
    try:
        return np.asarray(_attribute(shape, kind, name, attribute), dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InputError(f"{kind} {name!r}: {attribute} is not numeric ({error})") from None


def _vector(shape: object, kind: str, name: str, attribute: str, size: int = 3) -> FloatArray:
    array = _numeric(shape, kind, name, attribute)
    if array.shape != (size,):
        raise InputError(f"{kind} {name!r}: {attribute} has shape {array.shape}, expected ({size},)")
    if not np.all(np.isfinite(array)):
        raise InputError(f"{kind} {name!r}: {attribute} is not finite: {array.tolist()}")
    return array


def _length(shape: object, kind: str, name: str, attribute: str) -> float:
    value = _attribute(shape, kind, name, attribute)
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"{kind} {name!r}: {attribute} is not a number: {value!r}") from None
    if not math.isfinite(number) or number < 0.0:
        raise InputError(f"{kind} {name!r}: {attribute} must be finite and >= 0, got {number}")
    return number


def _points(shape: object, kind: str, name: str, attribute: str) -> FloatArray:
    array = _numeric(shape, kind, name, attribute)
    if array.ndim != 2 or array.shape[1] != 3 or len(array) == 0:
        raise InputError(f"{kind} {name!r}: {attribute} has shape {array.shape}, expected (n, 3) with n >= 1")
    if not np.all(np.isfinite(array)):
        raise InputError(f"{kind} {name!r}: {attribute} holds a non-finite value")
    return array


def _pose(shape: object, kind: str, name: str) -> FloatArray:
    value = getattr(shape, "pose", None)
    if value is None:
        return np.eye(4)
    try:
        pose = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InputError(f"{kind} {name!r}: pose is not numeric ({error})") from None
    if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
        raise InputError(f"{kind} {name!r}: pose must be a finite (4, 4) transform, got shape {pose.shape}")
    return pose


def _transform(pose: FloatArray, vertices: FloatArray) -> FloatArray:
    return np.asarray(vertices @ pose[:3, :3].T + pose[:3, 3], dtype=np.float64)


def shape_name(shape: object, index: int) -> str:
    """The shape's ``name`` attribute, or ``obstacle<index>`` when it has none (or an empty one)."""
    name = getattr(shape, "name", None)
    return str(name) if name else f"obstacle{index}"


def _revolve(profile: Iterable[tuple[float, float]], resolution: int) -> tuple[FloatArray, IntArray]:
    """The surface swept by a profile (radius, z), listed from bottom to top, turned about z.

    Profile points with radius 0 become a single vertex (a pole); the faces that would collapse
    there are dropped.
    """
    rings = list(profile)
    angles = 2.0 * np.pi * np.arange(resolution) / resolution
    cos, sin = np.cos(angles), np.sin(angles)
    vertices: list[FloatArray] = []
    index_of: list[list[int]] = []
    count = 0
    for radius, z in rings:
        if radius == 0.0:
            vertices.append(np.array([[0.0, 0.0, z]]))
            index_of.append([count] * resolution)
            count += 1
        else:
            vertices.append(np.column_stack([radius * cos, radius * sin, np.full(resolution, z)]))
            index_of.append(list(range(count, count + resolution)))
            count += resolution
    faces: list[tuple[int, int, int]] = []
    for i in range(len(rings) - 1):
        lower, upper = index_of[i], index_of[i + 1]
        for j in range(resolution):
            k = (j + 1) % resolution
            # Counter-clockwise seen from outside: around the axis first, then up the profile.
            for face in ((lower[j], lower[k], upper[k]), (lower[j], upper[k], upper[j])):
                if len(set(face)) == 3:
                    faces.append(face)
    return np.vstack(vertices), np.array(faces, dtype=np.int64).reshape(-1, 3)


def _merge(parts: Iterable[tuple[FloatArray, IntArray]]) -> tuple[FloatArray, IntArray]:
    vertices: list[FloatArray] = []
    faces: list[IntArray] = []
    offset = 0
    for v, f in parts:
        vertices.append(v)
        faces.append(f + offset)
        offset += len(v)
    return np.vstack(vertices), np.vstack(faces).astype(np.int64)


def _sphere_local(radius: float, resolution: int) -> tuple[FloatArray, IntArray]:
    latitudes = np.linspace(-np.pi / 2.0, np.pi / 2.0, max(2, resolution // 2) + 1)
    profile = [(0.0 if i in (0, len(latitudes) - 1) else radius * math.cos(a), radius * math.sin(a))
               for i, a in enumerate(latitudes)]
    return _revolve(profile, resolution)


def _capsule_local(half_length: float, radius: float, resolution: int) -> tuple[FloatArray, IntArray]:
    """A capsule along z from -half_length to +half_length."""
    quarter = max(1, resolution // 4)
    bottom = [(radius * math.sin(a), -half_length - radius * math.cos(a))
              for a in np.linspace(0.0, np.pi / 2.0, quarter + 1)]
    top = [(radius * math.cos(a), half_length + radius * math.sin(a))
           for a in np.linspace(0.0, np.pi / 2.0, quarter + 1)]
    bottom[0] = (0.0, bottom[0][1])
    top[-1] = (0.0, top[-1][1])
    return _revolve(bottom + top, resolution)


def _cylinder_local(radius: float, half_height: float, resolution: int) -> tuple[FloatArray, IntArray]:
    # Caps and side as separate pieces, so the rim stays a sharp edge when shaded.
    return _merge([
        _revolve([(0.0, -half_height), (radius, -half_height)], resolution),
        _revolve([(radius, -half_height), (radius, half_height)], resolution),
        _revolve([(radius, half_height), (0.0, half_height)], resolution),
    ])


def _frame_along(axis: FloatArray) -> FloatArray:
    """A rotation whose third column is the unit vector ``axis``."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, axis)
    x /= np.linalg.norm(x)
    y = np.cross(axis, x)
    return np.column_stack([x, y, axis])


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
    """
    start = np.asarray(a, dtype=np.float64)
    end = np.asarray(b, dtype=np.float64)
    axis = end - start
    length = float(np.linalg.norm(axis))
    resolution = max(3, int(resolution))
    if length < 1e-12:
        vertices, faces = _sphere_local(radius, resolution)
        return Mesh(name, kind, vertices + start, faces)
    vertices, faces = _capsule_local(length / 2.0, radius, resolution)
    rotation = _frame_along(axis / length)
    return Mesh(name, kind, np.asarray(vertices @ rotation.T + (start + end) / 2.0, dtype=np.float64), faces)


def _box_local(half: FloatArray) -> tuple[FloatArray, IntArray]:
    signs = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])
    vertices = signs * half
    # Vertex index = 4 ix + 2 iy + iz; two triangles per face, counter-clockwise from outside.
    faces = np.array([
        [0, 1, 3], [0, 3, 2],  # x = -1
        [4, 6, 7], [4, 7, 5],  # x = +1
        [0, 4, 5], [0, 5, 1],  # y = -1
        [2, 3, 7], [2, 7, 6],  # y = +1
        [0, 2, 6], [0, 6, 4],  # z = -1
        [1, 5, 7], [1, 7, 3],  # z = +1
    ], dtype=np.int64)
    return vertices, faces


def _plane_patch(point: FloatArray, normal: FloatArray, half_size: float) -> tuple[FloatArray, IntArray]:
    rotation = _frame_along(normal)
    u, v = rotation[:, 0], rotation[:, 1]
    corners = np.array([point - half_size * u - half_size * v, point + half_size * u - half_size * v,
                        point + half_size * u + half_size * v, point - half_size * u + half_size * v])
    # Front side along the normal (the free side).
    return corners, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64)


def convex_hull_faces(points: npt.ArrayLike) -> IntArray:
    """The triangles of the convex hull of a point cloud (incremental hull, O(n^2) at worst).

    Points inside the hull, or on it within 1e-10 of the cloud's size, are left out. A flat cloud
    (every point on one plane) gives its convex polygon, triangulated as a fan.

    Args:
        points: shape (P, 3).

    Returns:
        Shape (F, 3), indices into ``points``, counter-clockwise seen from outside.

    Raises:
        InputError: fewer than three distinct points, or all of them on one line.
    """
    cloud = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(cloud) < 3:
        raise InputError(f"a convex hull needs at least 3 points, got {len(cloud)}")
    scale = max(float(np.max(np.abs(cloud - cloud.mean(axis=0)))), 1e-300)
    eps = _HULL_RELATIVE_EPS * scale
    first = int(np.argmin(cloud[:, 0]))
    second = int(np.argmax(np.linalg.norm(cloud - cloud[first], axis=1)))
    direction = cloud[second] - cloud[first]
    if np.linalg.norm(direction) <= eps:
        raise InputError("a convex hull needs at least 3 distinct points, got one point")
    direction /= np.linalg.norm(direction)
    offsets = cloud - cloud[first]
    off_line = offsets - np.outer(offsets @ direction, direction)
    third = int(np.argmax(np.linalg.norm(off_line, axis=1)))
    if np.linalg.norm(off_line[third]) <= eps:
        raise InputError("a convex hull needs points off one line: all points are collinear")
    normal = np.cross(cloud[second] - cloud[first], cloud[third] - cloud[first])
    normal /= np.linalg.norm(normal)
    heights = offsets @ normal
    fourth = int(np.argmax(np.abs(heights)))
    if abs(heights[fourth]) <= eps:
        return _flat_hull(cloud, normal)

    faces: list[tuple[int, int, int]] = []
    tetra = (first, second, third, fourth)
    inside = cloud[list(tetra)].mean(axis=0)
    for face in ((first, second, third), (first, second, fourth), (first, third, fourth), (second, third, fourth)):
        faces.append(_outward(cloud, face, inside))
    planes = [_plane(cloud, f) for f in faces]
    for p in range(len(cloud)):
        if p in tetra:
            continue
        visible = [i for i, (n, d) in enumerate(planes) if float(n @ cloud[p]) - d > eps]
        if not visible:
            continue
        edges = {(f[e], f[(e + 1) % 3]) for i in visible for f in (faces[i],) for e in range(3)}
        horizon = [edge for edge in edges if (edge[1], edge[0]) not in edges]
        keep = set(range(len(faces))) - set(visible)
        faces = [faces[i] for i in sorted(keep)] + [(a, b, p) for a, b in horizon]
        planes = [planes[i] for i in sorted(keep)] + [_plane(cloud, (a, b, p)) for a, b in horizon]
    return np.array(faces, dtype=np.int64)


def _plane(cloud: FloatArray, face: tuple[int, int, int]) -> tuple[FloatArray, float]:
    a, b, c = cloud[list(face)]
    normal = np.cross(b - a, c - a)
    normal /= max(float(np.linalg.norm(normal)), 1e-300)
    return normal, float(normal @ a)


def _outward(cloud: FloatArray, face: tuple[int, int, int], inside: FloatArray) -> tuple[int, int, int]:
    normal, offset = _plane(cloud, face)
    return face if float(normal @ inside) < offset else (face[0], face[2], face[1])


def _flat_hull(cloud: FloatArray, normal: FloatArray) -> IntArray:
    """The convex polygon of a flat cloud (monotone chain in the plane), as a fan."""
    rotation = _frame_along(normal)
    planar = (cloud - cloud[0]) @ rotation[:, :2]
    order = sorted(range(len(cloud)), key=lambda i: (planar[i, 0], planar[i, 1]))

    def cross(o: int, a: int, b: int) -> float:
        return float((planar[a, 0] - planar[o, 0]) * (planar[b, 1] - planar[o, 1])
                     - (planar[a, 1] - planar[o, 1]) * (planar[b, 0] - planar[o, 0]))

    def chain(indices: list[int]) -> list[int]:
        hull: list[int] = []
        for i in indices:
            while len(hull) >= 2 and cross(hull[-2], hull[-1], i) <= 0.0:
                hull.pop()
            hull.append(i)
        return hull

    lower, upper = chain(order), chain(order[::-1])
    polygon = lower[:-1] + upper[:-1]
    return np.array([(polygon[0], polygon[i], polygon[i + 1]) for i in range(1, len(polygon) - 1)], dtype=np.int64)


def _trimesh(shape: object, kind: str, name: str) -> tuple[FloatArray, IntArray]:
    vertices = _points(shape, kind, name, "vertices")
    raw = getattr(shape, "faces", None)
    if raw is None:
        raise InputError(f"{kind} {name!r}: missing attribute 'faces'")
    try:
        faces = np.asarray(raw)
    except (TypeError, ValueError) as error:
        raise InputError(f"{kind} {name!r}: faces are not integers ({error})") from None
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise InputError(f"{kind} {name!r}: faces have shape {faces.shape}, expected (F, 3) with F >= 1")
    if not np.issubdtype(faces.dtype, np.integer):
        raise InputError(f"{kind} {name!r}: faces must be integer vertex indices, got {faces.dtype}")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise InputError(f"{kind} {name!r}: a face index is outside 0..{len(vertices) - 1}")
    return vertices, faces.astype(np.int64)


def obstacle_mesh(shape: object, index: int = 0, *, resolution: int = 24, plane_half_size: float = 1.0,
                  plane_center: Optional[npt.ArrayLike] = None) -> Mesh:
    """The triangle mesh of one obstacle shape, in the world frame.

    Args:
        shape: a shape (see the module docs for the class names and attributes).
        index: the shape's position in its list, for the default name ``obstacle<index>``.
        resolution: segments around curved surfaces, >= 3.
        plane_half_size: half the side of the square drawn for a ``HalfSpace``, m.
        plane_center: the square is centred on this point's projection onto the plane, shape
            (3,), m (default: the half-space's ``point``), so that it spans a given view.

    Returns:
        The mesh.

    Raises:
        InputError: an unknown shape class, or an attribute that is missing, of the wrong shape,
            not finite, or a negative length.
    """
    kind = type(shape).__name__
    name = shape_name(shape, index)
    resolution = max(3, int(resolution))
    builder = _BUILDERS.get(kind)
    if builder is None and kind != "HalfSpace":
        raise InputError(f"obstacle {index} ({name!r}): cannot draw a shape of type {kind!r}; "
                         f"known shapes: {', '.join(SHAPE_KINDS)}")
    if builder is None:
        vertices, faces = _build_half_space(shape, kind, name, plane_half_size, plane_center)
    else:
        vertices, faces = builder(shape, kind, name, resolution)
    return Mesh(name, kind, np.ascontiguousarray(vertices, dtype=np.float64), np.ascontiguousarray(faces, dtype=np.int64))


def _build_sphere(shape: object, kind: str, name: str, resolution: int) -> tuple[FloatArray, IntArray]:
    center = _vector(shape, kind, name, "center")
    vertices, faces = _sphere_local(_length(shape, kind, name, "radius"), resolution)
    return vertices + center, faces


def _build_capsule(shape: object, kind: str, name: str, resolution: int) -> tuple[FloatArray, IntArray]:
    mesh = capsule_mesh(_vector(shape, kind, name, "a"), _vector(shape, kind, name, "b"),
                        _length(shape, kind, name, "radius"), resolution=resolution)
    return mesh.vertices, mesh.faces


def _build_half_space(shape: object, kind: str, name: str, half: float,
                      center: Optional[npt.ArrayLike]) -> tuple[FloatArray, IntArray]:
    point = _vector(shape, kind, name, "point")
    normal = _vector(shape, kind, name, "normal")
    length = float(np.linalg.norm(normal))
    if length == 0.0:
        raise InputError(f"{kind} {name!r}: the normal is zero")
    normal = normal / length
    if center is not None:
        c = np.asarray(center, dtype=np.float64).reshape(3)
        point = c - float((c - point) @ normal) * normal
    return _plane_patch(point, normal, half)


def _build_box(shape: object, kind: str, name: str, _resolution: int) -> tuple[FloatArray, IntArray]:
    half = _vector(shape, kind, name, "half_extents")
    if np.any(half < 0.0):
        raise InputError(f"{kind} {name!r}: half_extents must be >= 0, got {half.tolist()}")
    vertices, faces = _box_local(half)
    return _transform(_pose(shape, kind, name), vertices), faces


def _build_cylinder(shape: object, kind: str, name: str, resolution: int) -> tuple[FloatArray, IntArray]:
    vertices, faces = _cylinder_local(_length(shape, kind, name, "radius"),
                                      _length(shape, kind, name, "half_height"), resolution)
    return _transform(_pose(shape, kind, name), vertices), faces


def _build_convex_hull(shape: object, kind: str, name: str, _resolution: int) -> tuple[FloatArray, IntArray]:
    points = _points(shape, kind, name, "points")
    try:
        faces = convex_hull_faces(points)
    except InputError as error:
        raise InputError(f"{kind} {name!r}: {error}") from None
    used = np.unique(faces)
    remap = np.full(len(points), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return _transform(_pose(shape, kind, name), points[used]), remap[faces]


def _build_trimesh(shape: object, kind: str, name: str, _resolution: int) -> tuple[FloatArray, IntArray]:
    vertices, faces = _trimesh(shape, kind, name)
    return _transform(_pose(shape, kind, name), vertices), faces


_Builder = Callable[[object, str, str, int], tuple[FloatArray, IntArray]]
_BUILDERS: dict[str, _Builder] = {
    "Sphere": _build_sphere,
    "Capsule": _build_capsule,
    "Box": _build_box,
    "Cylinder": _build_cylinder,
    "ConvexHull": _build_convex_hull,
    "TriMesh": _build_trimesh,
}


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
