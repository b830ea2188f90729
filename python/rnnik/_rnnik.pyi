"""rnnik's native core: robots, obstacles, the solver and its results.

Units: metres, radians, seconds; positions in the world frame (the robot's base frame unless it
was placed with ``Robot.with_base``). Every array argument
accepts a numpy array or a (nested) list of real numbers; every array returned is numpy float64
unless said otherwise.
"""

import os
from typing import Any, Callable, ClassVar, Iterable, Literal, Optional, Union, final

import numpy as np
import numpy.typing as npt
from typing_extensions import disjoint_base

_Status = Literal["converged", "target_not_reached", "step_cap", "stalled", "infeasible"]
_StopReason = Literal[
    "converged", "equilibrium", "singular", "step_cap", "evaluation_cap", "stalled", "cancelled", "limits_infeasible"
]
_SweptStatus = Literal["clear", "contact", "undecided", "off"]
_IntegratorName = Literal["rosenbrock", "dopri5"]
_FloatArray = npt.NDArray[np.float64]
_IntArray = npt.NDArray[np.int64]
_BoolArray = npt.NDArray[np.bool_]

__all__ = [
    "Box",
    "Capsule",
    "ConvexHull",
    "Cylinder",
    "DIAGNOSTIC_FIELDS",
    "HalfSpace",
    "INTEGRATORS",
    "InputError",
    "METRIC_KEYS",
    "ModelError",
    "Obstacle",
    "PA10_URDF",
    "Plan",
    "RnnikError",
    "Robot",
    "STATUSES",
    "Scene",
    "SettingsError",
    "Solution",
    "Solver",
    "Sphere",
    "TimedTrajectory",
    "Trajectory",
    "TriMesh",
    "UrdfError",
    "load_scene",
    "pose",
    "retime",
    "__version__",
    "_paper_scenario",
    "_scenario_metrics",
    "_set_progress_factory",
    "capsule_mesh",
]

PA10_URDF: str
"""The shipped URDF of the Mitsubishi PA-10-7C (base ``base_link``, tip ``flange``)."""
STATUSES: tuple[str, ...]
"""Every value ``Solution.status`` takes."""
METRIC_KEYS: list[str]
"""The keys of a scenario's metrics record, in the order the core lists them."""
DIAGNOSTIC_FIELDS: tuple[tuple[str, Literal["bool", "int", "float", "str"], str, str], ...]
"""Every diagnostic ``Solution`` and ``Trajectory`` report, in order, as ``(name, kind, unit,
doc)``: the name of the getter and of the column, the Python type of one value, its unit
(``"m"``, ``"rad"``, ``"s"``, or ``""`` for a count, a flag, a name or a scale-free value) and
what it means for one solve."""
INTEGRATORS: tuple[str, ...]
"""The integrator names ``Solver`` accepts."""
__version__: str

_CollisionMode = Literal["segments", "hulls", "capsules"]

class RnnikError(Exception):
    """Root of every error rnnik raises."""

class InputError(RnnikError, ValueError):
    """Bad input data: a wrong shape, a NaN or infinite value, a value outside its range or limits.
    """

class SettingsError(RnnikError, ValueError):
    """Invalid solver settings (a non-positive gain or tolerance, an unknown integrator...)."""

class ModelError(RnnikError, ValueError):
    """An invalid robot description or change to one (limits, geometry, link radius)."""

class UrdfError(ModelError):
    """A URDF that cannot be loaded: malformed text, an unreadable file, an unknown link, an
    unsupported joint."""

@final
class Robot:
    """A serial robot arm: movable joints from the base to the tip (flange), and the link segments
    kept clear of obstacles. Immutable; all positions in metres in the world frame, angles in
    radians.

    Build one with `Robot.pa10()`, `Robot.from_urdf(path, tip_link=...)` or
    `Robot.from_urdf_string(xml, tip_link=...)`.
    """

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @staticmethod
    def pa10() -> Robot:
        """The built-in Mitsubishi PA-10-7C (7 revolute joints, standard DH).

        The world frame is on the mounting plate with z up; the flange is at (0, 0, 1.317) m when
        every joint is 0. Link segments: `upper_arm` (shoulder -> elbow), `forearm` (elbow ->
        wrist), `hand` (wrist -> flange).

        Returns:
            Robot: the PA-10.
        """
    @staticmethod
    def from_urdf(
        path: Union[str, os.PathLike[str]],
        tip_link: str,
        base_link: Optional[str] = None,
        *,
        collision: _CollisionMode = "segments",
        package_dirs: Optional[Iterable[Union[str, os.PathLike[str]]]] = None,
        locked: Optional[dict[str, float]] = None,
        srdf: Union[str, os.PathLike[str], None] = None,
    ) -> Robot:
        """Loads the serial chain from `base_link` to `tip_link` of a URDF file.

        Only the joints on the path from the base link to the tip link count; fixed and locked
        joints are folded in. Branches off the path (gripper fingers, mimic joints) add no joint;
        with link bodies their links are held still (at their locked value, else 0 clamped into
        their limits) and their `<collision>` elements join the body of the chain link they hang
        from.

        Args:
            path (str | os.PathLike): the URDF file.
            tip_link (str): the link whose frame is the tip (flange) frame.
            base_link (str | None): the link whose frame is the world frame; None takes the
                root of the tree.
            collision (str): the link geometry: `"segments"` (segments between joint origins,
                `<collision>` not read), `"hulls"` (primitives, meshes as convex hulls) or
                `"capsules"` (one capsule fitted around each element).
            package_dirs (Sequence[str | os.PathLike] | None): folders where `package://pkg/rest`
                meshes are looked for (as `<dir>/pkg/rest` and `<dir>/rest`), before the URDF's
                folder.
            locked (dict[str, float] | None): joints held at a value (rad or m).
            srdf (str | os.PathLike | None): an SRDF whose `<disable_collisions>` pairs are
                excluded from self-collision.

        Returns:
            Robot: the chain.

        Raises:
            UrdfError: the file cannot be read or parsed, a link is unknown, a joint on the chain
                is unsupported or lacks limits, a mesh cannot be found or read, a locked joint is
                not on the tree or held outside its limits, the SRDF is malformed or names an
                unknown link.
        """
    @staticmethod
    def panda(collision: _CollisionMode = "hulls") -> Robot:
        """The Franka Emika Panda, shipped with its collision meshes: 7 revolute joints from
        `panda_link0` to `panda_grasptarget` (between the fingertips, 0.105 m beyond the hand),
        fingers held open at 0.04 m and folded into `panda_hand`'s body.

        Args:
            collision (str): `"segments"`, `"hulls"` or `"capsules"`.

        Returns:
            Robot: the Panda.
        """
    @staticmethod
    def from_urdf_string(
        xml: str,
        tip_link: str,
        base_link: Optional[str] = None,
        *,
        collision: _CollisionMode = "segments",
        package_dirs: Optional[Iterable[Union[str, os.PathLike[str]]]] = None,
        locked: Optional[dict[str, float]] = None,
        srdf: Union[str, os.PathLike[str], None] = None,
    ) -> Robot:
        """Loads the serial chain from `base_link` to `tip_link` of a URDF document, as `from_urdf`
        does a file's (relative mesh names are then resolved against `package_dirs` and the
        current folder).

        Args:
            xml (str): the URDF text.
            tip_link (str): the link whose frame is the tip (flange) frame.
            base_link (str | None): the link whose frame is the world frame; None takes the
                root of the tree.
            collision (str): `"segments"`, `"hulls"` or `"capsules"` (see `from_urdf`).
            package_dirs (Sequence[str | os.PathLike] | None): folders where `package://` and
                relative mesh names are looked for.
            locked (dict[str, float] | None): joints held at a value (rad or m).
            srdf (str | os.PathLike | None): an SRDF file whose `<disable_collisions>` pairs are
                excluded from self-collision.

        Returns:
            Robot: the chain.

        Raises:
            UrdfError: malformed text, an unknown link, an unsupported joint, missing limits, a
                mesh that cannot be found or read, a bad locked joint or SRDF.
        """
    @property
    def name(self) -> str:
        """The robot's name (str)."""
    @property
    def dof(self) -> int:
        """Number of movable joints (int)."""
    @property
    def joint_names(self) -> list[str]:
        """Joint names, base to tip (list of str)."""
    @property
    def joint_kinds(self) -> list[Literal["revolute", "prismatic"]]:
        """Joint kinds, base to tip: `"revolute"` (values in rad) or `"prismatic"` (m)."""
    @property
    def lower(self) -> _FloatArray:
        """Lower position limits, shape (dof,), rad or m."""
    @property
    def upper(self) -> _FloatArray:
        """Upper position limits, shape (dof,), rad or m."""
    @property
    def velocity_limits(self) -> _FloatArray:
        """Speed limits, shape (dof,), rad/s or m/s (`inf` where a joint has none)."""
    @property
    def link_names(self) -> list[str]:
        """Names of the link segments checked against obstacles, base to tip (list of str)."""
    @property
    def link_radii(self) -> _FloatArray:
        """Capsule radius of each link segment, shape (k,), m (0 for a bare segment)."""
    def fk(self, q: npt.ArrayLike) -> _FloatArray:
        """Flange position in the world frame.

        Args:
            q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.

        Returns:
            numpy.ndarray: shape (3,) (or (N, 3) for a stack), m, world frame.
        """
    def fk_pose(self, q: npt.ArrayLike) -> _FloatArray:
        """Flange pose in the world frame as a homogeneous transform.

        Args:
            q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.

        Returns:
            numpy.ndarray: shape (4, 4) (or (N, 4, 4)); rotation block and translation in m.
        """
    def jacobian(self, q: npt.ArrayLike) -> _FloatArray:
        """Geometric Jacobian of the flange in the world frame.

        Args:
            q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.

        Returns:
            numpy.ndarray: shape (6, dof) (or (N, 6, dof)); rows 0-2 linear velocity (m per unit
            joint speed), rows 3-5 angular velocity (rad per unit joint speed).
        """
    def link_segments(self, q: npt.ArrayLike) -> _FloatArray:
        """End points of the link segments checked against obstacles.

        Args:
            q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.

        Returns:
            numpy.ndarray: shape (k, 2, 3) (or (N, k, 2, 3)): for each of the k segments its
            start and end point, m, world frame.
        """
    def with_link_radius(self, radius: float, link: Optional[str] = None) -> Robot:
        """A copy of this robot whose link segments (all, or the one named `link`) are capsules of
        radius `radius`.

        Args:
            radius (float): capsule radius, m, finite and >= 0.
            link (str | None): the segment to change (one of `link_names`); None changes every one.

        Returns:
            Robot: the copy.

        Raises:
            ModelError: the radius is negative or not finite, or the robot has no such link.
        """
    @property
    def acceleration_limits(self) -> _FloatArray:
        """Acceleration limits, shape (dof,), rad/s^2 or m/s^2 (`inf` where a joint has none)."""
    def with_limits(
        self,
        lower: Optional[npt.ArrayLike] = None,
        upper: Optional[npt.ArrayLike] = None,
        velocity: Optional[npt.ArrayLike] = None,
        acceleration: Optional[npt.ArrayLike] = None,
    ) -> Robot:
        """A copy of this robot with some joint limits replaced; each given array has one value per
        joint (a continuous joint may be given a range this way).

        Args:
            lower (array_like | None): lower position limits, shape (dof,), rad or m, finite.
            upper (array_like | None): upper position limits, shape (dof,), each above its lower.
            velocity (array_like | None): speed limits, shape (dof,), rad/s or m/s, > 0 (inf for
                none).
            acceleration (array_like | None): acceleration limits, shape (dof,), rad/s^2 or
                m/s^2, > 0 (inf for none).

        Returns:
            Robot: the copy.

        Raises:
            ModelError: an array of the wrong length, or a value out of its range (naming the
                joint and the field).
        """
    @property
    def chain_links(self) -> list[str]:
        """The links of the chain, base first (list of str): the names `with_link_bodies` takes."""
    @property
    def collision_geometry(self) -> Literal["segments", "hulls", "capsules", "user"]:
        """Where the link bodies came from (str): `"segments"` (no bodies), `"hulls"`,
        `"capsules"` or `"user"`."""
    @property
    def excluded_pairs(self) -> list[tuple[str, str, str]]:
        """The link pairs excluded from self-collision, each `(link_a, link_b, reason)` with reason
        `"adjacent"` (a joint joins them) or `"srdf: <reason>"` (list of tuple)."""
    @property
    def capsule_fit_report(self) -> list[dict[str, Any]]:
        """For bodies fitted as capsules, one dict per `<collision>` element: `link` (the body),
        `source_link` (the URDF link of the element), `element` (its index there),
        `capsule_volume` and `hull_volume` (m^3) and `ratio` (capsule over hull, >= 1). Empty
        for other geometry."""
    def with_link_bodies(self, bodies: dict[str, Iterable[Obstacle]]) -> Robot:
        """A copy of this robot whose link bodies are `bodies`, replacing all it had (links not
        named get none); `collision_geometry` becomes `"user"`.

        Args:
            bodies (dict[str, Sequence[Obstacle]]): link name (one of `chain_links`) -> shapes
                (`Sphere`, `Capsule`, `Box`, `Cylinder`, `ConvexHull`) whose coordinates and
                poses are read in that link's frame, m.

        Returns:
            Robot: the copy.

        Raises:
            ModelError: an unknown link (the message lists the links), or a shape that cannot
                be a body (a half-space, a mesh) or has an invalid field.
        """
    def link_bodies(self, q: npt.ArrayLike) -> list[tuple[str, list[Obstacle]]]:
        """Every link body placed in the world frame at one configuration, for drawing and checks.

        Args:
            q (array_like): joint values, shape (dof,), rad or m.

        Returns:
            list[tuple[str, list[Obstacle]]]: per body (fixed bodies first, then base to tip)
            its link name and its shapes as obstacles in the world frame, each named after the
            link.
        """
    def with_tool(self, transform: npt.ArrayLike) -> Robot:
        """A copy of this robot with a tool (TCP) frame after the flange: `fk`, `fk_pose`,
        `jacobian` and every target then refer to the tool frame. Replaces any earlier tool.

        Args:
            transform (array_like): shape (4, 4), the tool frame in the flange frame (a rigid
                transform, m).

        Returns:
            Robot: the copy.

        Raises:
            InputError: not a (4, 4) rigid transform.
        """
    def with_base(self, transform: npt.ArrayLike) -> Robot:
        """A copy of this robot with its base placed in the world: every position and pose it
        reports, and every target and obstacle a solver is given, are then in the world frame.
        Replaces any earlier placement.

        Args:
            transform (array_like): shape (4, 4), the world frame in the world frame (a rigid
                transform, m).

        Returns:
            Robot: the copy.

        Raises:
            InputError: not a (4, 4) rigid transform.
        """
    @property
    def base_column(self) -> Optional[_FloatArray]:
        """The fixed base column (named `base`): its end points, shape (2, 3), m, world frame, or
        None
        when the chain has none. It never moves, so it takes part in self-collision only; its
        radius is set with `with_link_radius(r, link="base")`."""
    @property
    def base_radius(self) -> Optional[float]:
        """Radius of the base column's capsule (float), m; None without a base column."""
    @property
    def tool(self) -> _FloatArray:
        """The tool frame in the flange frame, shape (4, 4) (identity unless set with `with_tool`).
        """
    @property
    def base(self) -> _FloatArray:
        """The world frame in the world frame, shape (4, 4) (identity unless set with `with_base`).
        """
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, ...]: ...
    @classmethod
    def _from_bytes(cls, data: bytes) -> Robot: ...

_Pose = Optional[npt.ArrayLike]
_Path = Union[str, "os.PathLike[str]"]

@disjoint_base
class Obstacle:
    """The base class of every obstacle shape (it cannot be made directly).

    Every shape has a `name` (None unless given), compares equal to a shape with the same
    fields, pickles, and prints as its constructor call. Positions in the world (base) frame, m.
    """

    @property
    def name(self) -> Optional[str]:
        """The name given (str), or None."""
    @property
    def kind(self) -> str:
        """The shape's kind as scenes spell it: `"sphere"`, `"capsule"`, `"half_space"`, `"box"`,
        `"cylinder"`, `"convex_hull"` or `"trimesh"`."""
    def display_mesh(self, resolution: int = 24, plane_half_size: float = 1.0) -> tuple[_FloatArray, _IntArray]:
        """A triangle mesh of the shape for drawing, in the world frame.

        Each face winds counter-clockwise seen from outside (a closed mesh has a positive signed
        volume). Curved surfaces are inscribed in the true one, with `resolution` segments around
        (within `r (1 - cos(pi / resolution))` of it); a half-space is a square patch of half side
        `plane_half_size` centred on its point, facing along its normal.

        Args:
            resolution (int): segments around curved surfaces (at least 3 are used).
            plane_half_size (float): half the side of a half-space's patch, m, finite and > 0.

        Returns:
            tuple[numpy.ndarray, numpy.ndarray]: vertices, shape (V, 3), m, world frame, and
            faces, shape (F, 3), int64 vertex indices.

        Raises:
            InputError: `plane_half_size` is not finite and > 0.
        """
    def clearance(self, a: npt.ArrayLike, b: npt.ArrayLike, link_radius: float = 0.0) -> float:
        """Signed clearance (m) of the capsule of `link_radius` around segment `a -> b` to this
        obstacle (negative inside where the shape has an inside).

        Args:
            a (array_like): segment start, shape (3,), m, every coordinate within +-1e6.
            b (array_like): segment end, shape (3,), m, every coordinate within +-1e6.
            link_radius (float): capsule radius, m, >= 0 and <= 1e6.

        Returns:
            float: the clearance, m.

        Raises:
            InputError: a point is not 3 finite values within +-1e6 m, or the radius is negative,
                not finite or beyond 1e6 m.
        """
    def __eq__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class Sphere(Obstacle):
    """A sphere obstacle: centre (m, world frame) and radius (m).

    Args:
        center (array_like): centre, shape (3,), m.
        radius (float): radius, m, finite and >= 0 (-0.0 is read as 0: a point).
        name (str | None): a name for messages and scenes.

    Raises:
        InputError: the centre is not 3 finite values or the radius is negative or not finite.
    """

    def __new__(cls, center: npt.ArrayLike, radius: float, name: Optional[str] = None) -> Sphere: ...
    @property
    def center(self) -> _FloatArray:
        """Centre, shape (3,), m."""
    @property
    def radius(self) -> float:
        """Radius (float), m."""

@final
class Capsule(Obstacle):
    """A capsule obstacle: the points within `radius` of segment `a -> b` (m, world frame).

    Args:
        a (array_like): first end of the axis, shape (3,), m.
        b (array_like): second end of the axis, shape (3,), m.
        radius (float): radius, m, >= 0 (-0.0 is read as 0: a segment).
        name (str | None): a name for messages and scenes.

    Raises:
        InputError: a point is not 3 finite values or the radius is negative or not finite.
    """

    def __new__(cls, a: npt.ArrayLike, b: npt.ArrayLike, radius: float, name: Optional[str] = None) -> Capsule: ...
    @property
    def a(self) -> _FloatArray:
        """First end of the axis, shape (3,), m."""
    @property
    def b(self) -> _FloatArray:
        """Second end of the axis, shape (3,), m."""
    @property
    def radius(self) -> float:
        """Radius (float), m."""

@final
class HalfSpace(Obstacle):
    """A half-space obstacle (a floor, a wall): the solid lies on the side of the plane through
    `point` opposite `normal`. The normal is normalised.

    Args:
        point (array_like): a point on the boundary plane, shape (3,), m.
        normal (array_like): outward normal, shape (3,), non-zero.
        name (str | None): a name for messages and scenes.

    Raises:
        InputError: a value is not finite or the normal is zero.
    """

    def __new__(cls, point: npt.ArrayLike, normal: npt.ArrayLike, name: Optional[str] = None) -> HalfSpace: ...
    @property
    def point(self) -> _FloatArray:
        """A point on the boundary plane, shape (3,), m."""
    @property
    def normal(self) -> _FloatArray:
        """Unit outward normal, shape (3,)."""

@final
class Box(Obstacle):
    """A box obstacle: `|x_i| <= half_extents[i]` in its own frame, placed by `pose`.

    Args:
        half_extents (array_like): half side lengths along the box's x, y, z, shape (3,), m, > 0.
        pose (array_like | None): world from box frame, a (4, 4) rigid transform; None = identity.
        name (str | None): a name for messages and scenes.

    Raises:
        InputError: a size is not finite and > 0, or the pose is not a rigid transform.
    """

    def __new__(cls, half_extents: npt.ArrayLike, pose: _Pose = None, name: Optional[str] = None) -> Box: ...
    @property
    def half_extents(self) -> _FloatArray:
        """Half side lengths, shape (3,), m."""
    @property
    def pose(self) -> _FloatArray:
        """World from box frame, shape (4, 4)."""

@final
class Cylinder(Obstacle):
    """A solid cylinder obstacle whose axis is the z axis of its pose.

    Args:
        radius (float): radius, m, > 0.
        half_height (float): half the length along the axis, m, > 0.
        pose (array_like | None): world from cylinder frame, (4, 4); None = identity.
        name (str | None): a name for messages and scenes.

    Raises:
        InputError: a size is not finite and > 0, or the pose is not a rigid transform.
    """

    def __new__(
        cls, radius: float, half_height: float, pose: _Pose = None, name: Optional[str] = None
    ) -> Cylinder: ...
    @property
    def radius(self) -> float:
        """Radius (float), m."""
    @property
    def half_height(self) -> float:
        """Half the length along the axis (float), m."""
    @property
    def pose(self) -> _FloatArray:
        """World from cylinder frame, shape (4, 4) (the axis is its third column)."""

@final
class ConvexHull(Obstacle):
    """A convex-hull obstacle: the hull of at least four non-coplanar points, placed by `pose`.

    Args:
        points (array_like): shape (N, 3), m, in the hull's frame; N >= 4, not all coplanar.
        pose (array_like | None): world from hull frame, (4, 4); None = identity.
        name (str | None): a name for messages and scenes.

    Raises:
        InputError: fewer than four non-coplanar points, a non-finite value, or a bad pose.
    """

    def __new__(cls, points: npt.ArrayLike, pose: _Pose = None, name: Optional[str] = None) -> ConvexHull: ...
    @property
    def points(self) -> _FloatArray:
        """The points, shape (N, 3), m, hull frame."""
    @property
    def pose(self) -> _FloatArray:
        """World from hull frame, shape (4, 4)."""

@final
class TriMesh(Obstacle):
    """A triangle-mesh obstacle, placed by `pose`.

    With `solid=True` (the default) the mesh must be closed and consistently oriented with
    outward normals; clearances are then signed (negative inside). With `solid=False` any mesh is
    accepted and the clearance is to its surface only: a link wholly inside is not detected.

    Args:
        vertices (array_like): shape (V, 3), m, mesh frame.
        faces (array_like): vertex indices, shape (M, 3), counter-clockwise seen from outside.
        pose (array_like | None): world from mesh frame, (4, 4); None = identity.
        solid (bool): whether the mesh bounds a solid.
        name (str | None): a name for messages and scenes.

    Raises:
        InputError: a face indexing past the vertices, a non-finite value, a bad pose, or an
            open or inconsistently oriented mesh with `solid=True`.
    """

    def __new__(
        cls,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        pose: _Pose = None,
        solid: bool = True,
        name: Optional[str] = None,
    ) -> TriMesh: ...
    @staticmethod
    def from_file(
        path: _Path, pose: _Pose = None, solid: bool = True, name: Optional[str] = None, scale: float = 1.0
    ) -> TriMesh:
        """Reads a mesh from an STL or OBJ file.

        Only a regular file (or a link to one) of at most 256 MiB is read; an OBJ file's
        `mtllib` lines are ignored.

        Args:
            path (str | os.PathLike): the `.stl` or `.obj` file.
            pose (array_like | None): world from mesh frame, (4, 4); None = identity.
            solid (bool): whether the mesh bounds a solid (see the class).
            name (str | None): a name for messages and scenes.
            scale (float): factor applied to the file's coordinates (0.001 for millimetres), > 0.

        Returns:
            TriMesh: the mesh.

        Raises:
            InputError: the file cannot be read or parsed, is not a regular file, is larger than
                256 MiB, or the mesh is invalid.
        """
    @property
    def vertices(self) -> _FloatArray:
        """Vertex positions, shape (V, 3), m, mesh frame."""
    @property
    def faces(self) -> _IntArray:
        """Triangles, shape (M, 3), int64 vertex indices."""
    @property
    def pose(self) -> _FloatArray:
        """World from mesh frame, shape (4, 4)."""
    @property
    def solid(self) -> bool:
        """Whether the mesh bounds a solid (bool)."""

@final
class Scene:
    """A list of obstacles, with the JSON scene format (`to_json`, `from_json`, `load_scene`).

    Args:
        obstacles (Iterable[Obstacle]): the obstacles, in order.

    Raises:
        InputError: an item is not an Obstacle.
    """

    def __new__(cls, obstacles: Optional[Iterable[Obstacle]] = None) -> Scene: ...
    @property
    def obstacles(self) -> list[Obstacle]:
        """The obstacles (list of Obstacle), in order."""
    def to_json(self) -> str:
        """The scene as JSON text (meshes inline).

        Returns:
            str: the document (`{"format": "rnnik-scene", "version": 1, "obstacles": [...]}`).
        """
    @staticmethod
    def from_json(text: str, base_dir: Optional[_Path] = None, allow_outside: bool = False) -> Scene:
        """Reads a scene from JSON text.

        Args:
            text (str): the document (a leading byte order mark is skipped).
            base_dir (str | os.PathLike | None): folder that mesh `file` entries are relative to
                (None: the current directory).
            allow_outside (bool): whether a mesh `file` may lie outside `base_dir`; by default a
                path that leaves it (through `..`, as an absolute path or through a symbolic link)
                is refused, so a scene from elsewhere reads no other file.

        Returns:
            Scene: the scene.

        Raises:
            InputError: not a scene, or an obstacle with an unknown type or field, a bad value, a
                mesh file that cannot be read or lies outside `base_dir` (naming the obstacle and
                the field).
        """
    def __len__(self) -> int: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

def capsule_mesh(
    a: npt.ArrayLike, b: npt.ArrayLike, radius: float, resolution: int = 24
) -> tuple[_FloatArray, _IntArray]:
    """The triangle mesh of the capsule around segment `a -> b` (a sphere when `a = b`), for
    drawing links.

    Args:
        a (array_like): segment start, shape (3,), m, world frame.
        b (array_like): segment end, shape (3,), m, world frame.
        radius (float): m, finite and >= 0.
        resolution (int): segments around the axis (at least 3 are used).

    Returns:
        tuple[numpy.ndarray, numpy.ndarray]: vertices, shape (V, 3), m, world frame, and faces,
        shape (F, 3), int64 vertex indices, counter-clockwise seen from outside.

    Raises:
        InputError: a point is not 3 finite values within +-1e6 m, or the radius is negative or
            not finite.
    """

def load_scene(path: _Path, allow_outside: bool = False) -> Scene:
    """Reads a scene file (mesh files named in it are found next to it).

    Args:
        path (str | os.PathLike): the JSON scene file, a regular file of at most 256 MiB.
        allow_outside (bool): whether a mesh `file` may lie outside the scene file's folder; by
            default a path that leaves it (through `..`, as an absolute path or through a
            symbolic link) is refused.

    Returns:
        Scene: the scene.

    Raises:
        InputError: the file cannot be read or is not a valid scene, or a mesh file lies outside
            its folder.
    """

@final
class Solution:
    """The outcome of one waypoint solve: joint values and the evidence for them.

    Only `status == "converged"` is success: residual <= tol, position error <= position_tol (and
    orientation error <= orientation_tol for a pose target) and every constraint held. Distances
    in m, angles in rad, times in s, world frame. Picklable.
    """

    # Diagnostics: generated by `python -m rnnik._stubgen` from rnnik.DIAGNOSTIC_FIELDS.
    @property
    def converged(self) -> bool:
        """Whether the status is `"converged"`."""
    @property
    def status(self) -> _Status:
        """The outcome: `"converged"`, `"target_not_reached"`, `"step_cap"`, `"stalled"` or
        `"infeasible"`; only `"converged"` is success."""
    @property
    def stop_reason(self) -> _StopReason:
        """Why the integrator stopped (the last attempt's reason): `"converged"`, `"equilibrium"`,
        `"singular"`, `"step_cap"`, `"evaluation_cap"`, `"stalled"` or `"cancelled"`; or
        `"limits_infeasible"` when the waypoint's limits admit no configuration (an acceleration
        limit that cannot stop a joint before its position limit)."""
    @property
    def position_error(self) -> float:
        """Distance from the tool to the target position, m."""
    @property
    def orientation_error(self) -> float:
        """Angle between the tool's and the target's orientation, rad (of the constrained axis when
        one tool axis is free); 0 for a position target."""
    @property
    def min_clearance(self) -> float:
        """Smallest signed clearance of any link to any obstacle, m; `inf` without obstacles. The
        constraints hold when it is >= the safety margin."""
    @property
    def min_self_clearance(self) -> float:
        """Smallest signed clearance between two of the arm's links, m; `inf` without
        self-collision."""
    @property
    def residual(self) -> float:
        """The network residual at the end (m^2 scale)."""
    @property
    def stationarity(self) -> float:
        """KKT stationarity `|| x - P(x - grad L) ||` at the end (m^2 scale)."""
    @property
    def max_violation(self) -> float:
        """Largest constraint violation `max(0, max_j g_j)`, m."""
    @property
    def complementarity(self) -> float:
        """Complementarity `max_j y_j |g_j|`."""
    @property
    def active_constraints(self) -> int:
        """Number of active constraints (clearance within 1e-6 m of the margin or below it)."""
    @property
    def swept_clearance(self) -> float:
        """Certified lower bound of every clearance (obstacles and self), m, along the straight
        joint-space motion from the previous waypoint (the start for the first) to this one; NaN
        without `swept_check` and for a single solve. A lower bound in every status: negative for
        `"contact"` and `"undecided"`."""
    @property
    def swept_status(self) -> _SweptStatus:
        """What the swept check found for that motion: `"clear"`, `"contact"`, `"undecided"` or
        `"off"` (without `swept_check`)."""
    @property
    def swept_witness_clearance(self) -> float:
        """The smallest clearance the swept check sampled along that motion, m: the motion comes
        this close, so its true minimum lies between `swept_clearance` and this. NaN without the
        check."""
    @property
    def swept_witness(self) -> float:
        """Where that sample lies along the motion, a fraction in [0, 1] (0 the previous waypoint, 1
        this one); NaN without the check, or without pairs."""
    @property
    def steps(self) -> int:
        """Accepted integrator steps, summed over every attempt."""
    @property
    def rejected_steps(self) -> int:
        """Rejected integrator steps, summed over every attempt."""
    @property
    def rhs_evals(self) -> int:
        """Right-hand-side evaluations, summed over every attempt."""
    @property
    def jacobian_evals(self) -> int:
        """Jacobian evaluations and factorisations, summed over every attempt (0 for dopri5)."""
    @property
    def attempts(self) -> int:
        """Attempts made: 1, plus the restarts used."""
    @property
    def solve_time(self) -> float:
        """Wall time of the solve, s (the swept check's time is not in it): the only field that
        varies between identical runs."""
    # End of the generated diagnostics.
    @property
    def q(self) -> _FloatArray:
        """Joint values, shape (dof,), rad or m."""
    @property
    def position(self) -> _FloatArray:
        """Tool position reached, shape (3,), m, world frame."""
    @property
    def pose(self) -> _FloatArray:
        """Tool pose reached, shape (4, 4), a homogeneous transform in the world frame."""
    @property
    def multipliers(self) -> _FloatArray:
        """Constraint multipliers y >= 0, shape (m,), one per pair (`Solver.pairs` order)."""
    @property
    def clearances(self) -> _FloatArray:
        """Signed clearance of each pair, shape (m,), m (`Solver.pairs` order)."""
    def __reduce__(self) -> tuple[Any, ...]: ...
    @classmethod
    def _from_bytes(cls, data: bytes) -> Solution: ...

@final
class Trajectory:
    """A tracked path: row k holds the solution at waypoint k, reached at time (k + 1) dt.

    Distances in m, angles in rad, times in s, world frame. Picklable.
    """

    # Diagnostics: generated by `python -m rnnik._stubgen` from rnnik.DIAGNOSTIC_FIELDS.
    @property
    def converged(self) -> _BoolArray:
        """Whether the status is `"converged"`.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def status(self) -> list[_Status]:
        """The outcome: `"converged"`, `"target_not_reached"`, `"step_cap"`, `"stalled"` or
        `"infeasible"`; only `"converged"` is success.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def stop_reason(self) -> list[_StopReason]:
        """Why the integrator stopped (the last attempt's reason): `"converged"`, `"equilibrium"`,
        `"singular"`, `"step_cap"`, `"evaluation_cap"`, `"stalled"` or `"cancelled"`; or
        `"limits_infeasible"` when the waypoint's limits admit no configuration (an acceleration
        limit that cannot stop a joint before its position limit).

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def position_error(self) -> _FloatArray:
        """Distance from the tool to the target position, m.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def orientation_error(self) -> _FloatArray:
        """Angle between the tool's and the target's orientation, rad (of the constrained axis when
        one tool axis is free); 0 for a position target.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def min_clearance(self) -> _FloatArray:
        """Smallest signed clearance of any link to any obstacle, m; `inf` without obstacles. The
        constraints hold when it is >= the safety margin.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def min_self_clearance(self) -> _FloatArray:
        """Smallest signed clearance between two of the arm's links, m; `inf` without
        self-collision.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def residual(self) -> _FloatArray:
        """The network residual at the end (m^2 scale).

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def stationarity(self) -> _FloatArray:
        """KKT stationarity `|| x - P(x - grad L) ||` at the end (m^2 scale).

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def max_violation(self) -> _FloatArray:
        """Largest constraint violation `max(0, max_j g_j)`, m.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def complementarity(self) -> _FloatArray:
        """Complementarity `max_j y_j |g_j|`.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def active_constraints(self) -> _IntArray:
        """Number of active constraints (clearance within 1e-6 m of the margin or below it).

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def swept_clearance(self) -> _FloatArray:
        """Certified lower bound of every clearance (obstacles and self), m, along the straight
        joint-space motion from the previous waypoint (the start for the first) to this one; NaN
        without `swept_check` and for a single solve. A lower bound in every status: negative for
        `"contact"` and `"undecided"`.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def swept_status(self) -> list[_SweptStatus]:
        """What the swept check found for that motion: `"clear"`, `"contact"`, `"undecided"` or
        `"off"` (without `swept_check`).

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def swept_witness_clearance(self) -> _FloatArray:
        """The smallest clearance the swept check sampled along that motion, m: the motion comes
        this close, so its true minimum lies between `swept_clearance` and this. NaN without the
        check.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def swept_witness(self) -> _FloatArray:
        """Where that sample lies along the motion, a fraction in [0, 1] (0 the previous waypoint, 1
        this one); NaN without the check, or without pairs.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def steps(self) -> _IntArray:
        """Accepted integrator steps, summed over every attempt.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def rejected_steps(self) -> _IntArray:
        """Rejected integrator steps, summed over every attempt.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def rhs_evals(self) -> _IntArray:
        """Right-hand-side evaluations, summed over every attempt.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def jacobian_evals(self) -> _IntArray:
        """Jacobian evaluations and factorisations, summed over every attempt (0 for dopri5).

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def attempts(self) -> _IntArray:
        """Attempts made: 1, plus the restarts used.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    @property
    def solve_time(self) -> _FloatArray:
        """Wall time of the solve, s (the swept check's time is not in it): the only field that
        varies between identical runs.

        One value per waypoint: shape (N,) (a list of N for names).
        """
    # End of the generated diagnostics.
    @property
    def q(self) -> _FloatArray:
        """Joint values, shape (N, dof), rad or m."""
    @property
    def swept_unclear(self) -> int:
        """How many motions the swept check did not certify clear (int)."""
    @property
    def multipliers(self) -> _FloatArray:
        """Constraint multipliers, shape (N, m)."""
    @property
    def clearances(self) -> _FloatArray:
        """Signed clearance of every pair, shape (N, m), m (`Solver.pairs` order)."""
    @property
    def dt(self) -> Optional[float]:
        """Time between waypoints given to `track` (float, s), or None without one."""
    @property
    def times(self) -> Optional[_FloatArray]:
        """Time at which each waypoint is reached, (k + 1) dt, shape (N,), s; None when tracked
        without dt."""
    @property
    def converged_count(self) -> int:
        """How many waypoints converged (int)."""
    @property
    def all_converged(self) -> bool:
        """Whether every waypoint converged (bool)."""
    def retime(
        self,
        velocity_limits: Optional[npt.ArrayLike] = None,
        acceleration_limits: Optional[npt.ArrayLike] = None,
        robot: Optional[Robot] = None,
    ) -> TimedTrajectory:
        """The path `q` (row 0 first; the track's start is not part of it) timed time-optimally
        under per-joint velocity and acceleration limits (TOPP-RA), starting and ending at rest:
        a C2 cubic spline through the rows over their joint-space arc length, on a grid of
        max(1000, 4 N) points with every waypoint on it. At the waypoints the limits hold to
        1e-6 relative; between them, to the grid's discretisation error (about 1e-3).

        Args:
            velocity_limits (array_like | None): shape (dof,), rad/s or m/s, each > 0 (inf for
                none); None: `robot.velocity_limits` (then `robot` is needed).
            acceleration_limits (array_like | None): shape (dof,), rad/s^2 or m/s^2, each > 0 (inf
                for none); None: `robot.acceleration_limits`, when the robot has a finite one.
            robot (Robot | None): the arm tracked, for its velocity and acceleration limits and
                joint names (else the joints are `joint_1`, ...).

        Returns:
            TimedTrajectory: times, positions, velocities and accelerations per waypoint.

        Raises:
            InputError: a missing or wrong-shaped limit, a limit not > 0, a path of fewer than 2
                distinct configurations, or a robot of another dof.
        """
    def save(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes the trajectory to a file in rnnik's own binary format (exact: every float bit for
        bit), to be read back with `Trajectory.load`.

        Args:
            path (str | os.PathLike): the file to write.

        Raises:
            InputError: the file cannot be written.
        """
    @classmethod
    def load(cls, path: Union[str, os.PathLike[str]]) -> Trajectory:
        """Reads a trajectory written by `Trajectory.save`.

        Args:
            path (str | os.PathLike): the file.

        Returns:
            Trajectory: the trajectory saved.

        Raises:
            InputError: the file cannot be read or does not hold a trajectory.
        """
    def __len__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, ...]: ...
    @classmethod
    def _from_bytes(cls, data: bytes) -> Trajectory: ...

@final
class Plan:
    """A planned path: the trajectory (the chosen path, or the branch that got furthest when none is
    whole), whether the whole path meets the contract, and what the search tried."""

    @property
    def trajectory(self) -> Trajectory:
        """The path: one row per waypoint, with the diagnostics of a final forward pass over it
        (fewer rows than waypoints when no path was found: the branch that got furthest)."""
    @property
    def valid(self) -> bool:
        """Whether the whole path meets the contract: every waypoint converged within its
        tolerances with every clearance kept, every joint step within the limit, every motion
        between waypoints certified clear."""
    @property
    def report(self) -> dict[str, Any]:
        """What the search tried, as a dict: `branches` (a list of dicts with `origin` ("start" or
        "reseed"), `reseeded_at` (int | None), `died_at` (int | None), `cause` (str | None),
        `length` (joint path length, rad or m)), `cold_solves`, `recoveries`,
        `waypoints_solved`, `chosen` (index into `branches` | None), `cost` (the chosen path's
        length; inf without one) and `reason` (why no path was found | None)."""
    def __repr__(self) -> str: ...

@final
class TimedTrajectory:
    """A joint path with times: positions, velocities and accelerations at every waypoint, time
    from 0 (s), starting and ending at rest. Made by `Trajectory.retime`.

    Units: rad, rad/s, rad/s^2 (m, m/s, m/s^2 for prismatic joints), s.
    """

    @property
    def joint_names(self) -> list[str]:
        """The joints' names (list of str), one per column: the robot's, or `joint_1`, ... when
        retimed without one."""
    @property
    def times(self) -> _FloatArray:
        """Time of every waypoint, shape (N,), s, from 0."""
    @property
    def positions(self) -> _FloatArray:
        """Joint positions, shape (N, dof), rad or m (the path's own waypoints)."""
    @property
    def velocities(self) -> _FloatArray:
        """Joint velocities, shape (N, dof), rad/s or m/s."""
    @property
    def accelerations(self) -> _FloatArray:
        """Joint accelerations, shape (N, dof), rad/s^2 or m/s^2."""
    @property
    def duration(self) -> float:
        """Total duration (float), s."""
    def to_joint_trajectory(self) -> dict[str, Any]:
        """The trajectory in the shape of ROS `trajectory_msgs/JointTrajectory` (ROS 2 field
        names), JSON-serialisable: `header` (zero stamp, empty frame), `joint_names`, and
        `points`, each with `positions`, `velocities`, `accelerations`, `effort` (empty),
        `time_from_start` (`{"sec": int, "nanosec": int}`) and `time_from_start_sec` (float, s).

        Returns:
            dict: the message.
        """
    def to_json(self) -> str:
        """`to_joint_trajectory()` as JSON text.

        Returns:
            str: the JSON.
        """
    def to_csv(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes the trajectory as CSV: the header `time,<name>...,v_<name>...,a_<name>...`
        (positions, velocities, accelerations, one column per joint each), then one line per
        waypoint; every number reads back exactly (`TimedTrajectory.from_csv`).

        Args:
            path (str | os.PathLike): the file to write.

        Raises:
            InputError: a joint name holds a comma, a quote or a line break, or the file cannot
                be written.
        """
    @staticmethod
    def from_csv(path: Union[str, os.PathLike[str]]) -> TimedTrajectory:
        """Reads a CSV file written by `to_csv`.

        Args:
            path (str | os.PathLike): the file.

        Returns:
            TimedTrajectory: the trajectory written.

        Raises:
            InputError: the file cannot be read or is not such a CSV (the message names the line).
        """
    def __len__(self) -> int: ...

@final
class Solver:
    """Plans joint values for tool targets (positions or full poses) with the projection recurrent
    network, keeping the joint position limits, the speed limits (when tracking with a time step)
    and a clearance of `safety_margin` between every link and every obstacle.

    A solver is immutable and thread-safe: `solve`, `track` and `solve_many` release the GIL, so
    several Python threads can solve with one solver at once.

    Args:
        robot (Robot): the arm.
        obstacles (Iterable[Obstacle]): the obstacles, any shapes (none by default); no name may
            be that of a link or `base` (pair names would be ambiguous).
        safety_margin (float): clearance kept between links and obstacles, m, >= 0.
        link_radius (float): if > 0, every link becomes a capsule of this radius (m); 0 keeps
            the robot's own link radii.
        integrator (str): `"rosenbrock"` (linearly implicit, the fast default) or `"dopri5"`
            (explicit Dormand-Prince 5(4), the paper's baseline).
        gain (float): network gain lambda, 1/s of network time, > 0.
        alpha (float): network scaling alpha, > 0 (the equilibria do not depend on it).
        tol (float): stop when the network residual is <= tol (m^2 scale), > 0.
        position_tol (float): ... and the tool is within position_tol of the target position, m, >
        0.
        orientation_weights (tuple of 3 floats | None): for pose targets, the weight of the
            orientation error about the tool's x, y and z axes, m/rad, >= 0 (None: 1, 1, 1); one
            weight 0 frees that axis (a drill, a nozzle: the tool may turn about it freely).
        orientation_tol (float): a pose waypoint converges only with the orientation error <=
            orientation_tol, rad, > 0.
        restarts (int): for cold solves (`solve`, `solve_many`; never `track`), restarts from a
            seeded low-discrepancy sequence over the joint limits when an attempt ends
            unconverged; the first converged attempt wins, else the best. >= 0.
        seed (int): scrambles the restart sequence (>= 0); the same seed gives the same results.
        max_steps (int): cap on integrator steps per waypoint, >= 1.
        max_rhs_evals (int): cap on right-hand-side evaluations per waypoint, >= 1.
        posture_weight (float): weight of the posture objective 1/2 w |q - posture|^2, >= 0 (0:
            off): among the configurations that meet the target it prefers those nearer the
            reference, never at the cost of position_tol or orientation_tol (a waypoint's
            self-motion moves w / (1 + w) of the way to the objectives' optimum per solve).
        posture (array_like | None): the posture reference, shape (dof,), rad or m, inside the
            joint limits (None: mid-range of every joint, 0 for a joint without two finite limits).
        least_motion_weight (float): weight of the least-motion objective 1/2 w |q - q_prev|^2,
            >= 0 (0: off), q_prev the previous waypoint's solution when tracking, the start of a
            cold solve; with the posture objective it damps the pull towards the reference.
        pair_clearances (bool): whether a trajectory keeps the clearance and multiplier of every
            link-obstacle pair at every waypoint (two (N, m) arrays, 16 m bytes a waypoint);
            False keeps only each waypoint's smallest clearance (the arrays have 0 columns), so
            huge scenes tracked along long paths fit in memory. Solves are the same either way.
        acceleration_limits (array_like | None): every joint's acceleration limit, shape (dof,),
            rad/s^2 or m/s^2, each > 0 (inf frees a joint). A track with `dt` then keeps
            `|q_k - 2 q_(k-1) + q_(k-2)| <= a dt^2` from its second waypoint on (the start is
            `q_(-1)`; the first waypoint has no acceleration bound: the start's velocity is not
            known). A waypoint whose limits cannot all be met (an acceleration that cannot stop a
            joint before its position limit) gets the status `"infeasible"` with the stop reason
            `"limits_infeasible"`. None: no acceleration limits.

    Raises:
        SettingsError: a setting is out of range or the integrator is unknown.
        InputError: an obstacle is invalid, or named like a body of the robot (a link or `base`).
        ModelError: the link radius is negative or not finite.
    """

    _DEFAULTS: ClassVar[dict[str, Any]]
    """The core's default of every number, name and flag the constructor takes, by argument
    name: the constructor's defaults equal these."""

    def __new__(
        cls,
        robot: Robot,
        obstacles: Optional[Iterable[Obstacle]] = None,
        safety_margin: float = 0.01,
        link_radius: float = 0.0,
        integrator: str = "rosenbrock",
        gain: float = 1.0,
        alpha: float = 1.0,
        tol: float = 1e-12,
        position_tol: float = 1e-9,
        max_steps: int = 20000,
        max_rhs_evals: int = 200000,
        pair_clearances: bool = True,
        orientation_weights: Optional[tuple[float, float, float]] = None,
        orientation_tol: float = 1e-9,
        restarts: int = 0,
        seed: int = 0,
        self_collision: bool = False,
        self_margin: float = 0.01,
        ignore_pairs: Optional[Iterable[tuple[str, str]]] = None,
        swept_check: bool = False,
        acceleration_limits: Optional[npt.ArrayLike] = None,
        posture_weight: float = 0.0,
        posture: Optional[npt.ArrayLike] = None,
        least_motion_weight: float = 0.0,
    ) -> Solver: ...
    def solve(self, target: npt.ArrayLike, q0: npt.ArrayLike) -> Solution:
        """Solves for one tool target from `q0`, with the joint limits as the box (and restarts,
        when
        the solver has them).

        Args:
            target (array_like): shape (3,), a position (m, world frame), or (4, 4), a pose (a
                homogeneous transform; see `rnnik.pose`).
            q0 (array_like): start configuration, shape (dof,), rad or m, inside the limits.

        Returns:
            Solution: the result; check `status` (an unreachable target is a status, not an error).

        Raises:
            InputError: a wrong shape, a non-finite value, a pose whose rotation is not one, or q0
                outside the joint limits.
        """
    def plan(
        self,
        targets: npt.ArrayLike,
        q0: Optional[npt.ArrayLike] = None,
        max_joint_step: Union[float, npt.ArrayLike, None] = None,
        dt: Optional[float] = None,
        seed: int = 0,
        branches: int = 8,
        start_attempts: int = 64,
        reseeds: int = 16,
        max_recoveries: int = 16,
        threads: Optional[int] = None,
        progress: bool = False,
    ) -> Plan:
        """Plans the whole path: joint values for every waypoint within the tolerances, every joint
        step within `max_joint_step` (or the speed limits times `dt`), every clearance kept and
        every motion between waypoints certified clear, or an honest report of why none was
        found.

        The search: distinct IK solutions of waypoint 0 (or `q0`) tracked forward in parallel;
        where every branch has died, fresh IK solutions at the furthest waypoint reached, tracked
        backwards to waypoint 0 and then forwards; of the whole branches, the shortest joint path.
        Deterministic for a seed, bounded by the caps.

        Args:
            targets (array_like): shape (N, 3), positions (m, world frame), or (N, 4, 4), poses;
                N >= 2.
            q0 (array_like | None): where the path starts, shape (dof,); None: anywhere.
            max_joint_step (float | array_like | None): the largest step of each joint between
                waypoints, rad or m, > 0 (one value for every joint, or shape (dof,)); None: the
                speed limits times `dt`.
            dt (float | None): time between waypoints, s, > 0; needed without `max_joint_step`.
            seed (int): the seed of the starts.
            branches (int): the most distinct starts at waypoint 0, >= 1.
            start_attempts (int): cold solves tried at waypoint 0, >= 1.
            reseeds (int): fresh IK solutions tried per re-seeding round.
            max_recoveries (int): re-seeding rounds, at most.
            threads (int | None): worker threads for the branches; None: one per core.
            progress (bool): draw a progress bar on stderr (only when stderr is a terminal).

        Returns:
            Plan: `valid`, `trajectory` and `report`.

        Raises:
            InputError: fewer than 2 waypoints, a wrong shape, a non-finite value, q0 outside the
                limits, a step limit that is not > 0, or neither a step limit nor dt.
            SettingsError: a cap of 0, or threads out of range.
            KeyboardInterrupt: Ctrl-C during the call.
        """
    def track(
        self, waypoints: npt.ArrayLike, q0: npt.ArrayLike, dt: Optional[float] = None, progress: bool = False
    ) -> Trajectory:
        """Tracks a path: every waypoint is solved, warm-started from the previous solution (q0 for
        the first).

        With `dt` the box also holds the speed limits, |q_k - q_(k-1)| <= v_max dt, and waypoint k
        is reached at time (k + 1) dt.

        Args:
            waypoints (array_like): shape (N, 3), positions (m, world frame), or (N, 4, 4), poses.
            q0 (array_like): start configuration, shape (dof,), rad or m, inside the limits.
            dt (float | None): time between waypoints, s, > 0; None: no speed limits.
            progress (bool): draw a progress bar on stderr while it runs (only when stderr is a
                terminal).

        Returns:
            Trajectory: joint values and diagnostics per waypoint.

        Raises:
            InputError: a wrong shape, a non-finite value, a pose whose rotation is not one, q0
                outside the limits, or dt <= 0.
            KeyboardInterrupt: Ctrl-C during the call (it stops within a waypoint).
        """
    def solve_many(
        self,
        targets: npt.ArrayLike,
        q0s: npt.ArrayLike,
        threads: Optional[int] = None,
        progress: bool = False,
    ) -> list[Solution]:
        """Solves every target independently (cold, with the solver's restarts), in parallel.

        Results come in input order and equal those of solving one by one, whatever the thread
        count or batch split.

        Args:
            targets (array_like): shape (N, 3), positions (m, world frame), or (N, 4, 4), poses.
            q0s (array_like): one start for all, shape (dof,), or one per target, shape (N, dof).
            threads (int | None): worker threads, 1 to 1024 (never more are started than there
                are targets); None: one per core.
            progress (bool): draw a progress bar on stderr while it runs (only when stderr is a
                terminal).

        Returns:
            list of Solution: one per target.

        Raises:
            InputError: a wrong shape, a non-finite value, a start outside the limits.
            SettingsError: threads is not an int in 1..=1024.
            KeyboardInterrupt: Ctrl-C during the call (every worker stops within a solve).
        """
    def clearances(self, q: npt.ArrayLike) -> _FloatArray:
        """Signed clearance of every pair at a configuration.

        Measures any path against this solver's obstacles, e.g. one planned without them; the
        joint values need not lie inside the limits.

        Args:
            q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.

        Returns:
            numpy.ndarray: shape (m,) (or (N, m)), m, in `Solver.pairs` order.

        Raises:
            InputError: a wrong shape, a non-finite value, or a configuration that puts a link
                beyond +-1e6 m (naming its row).
        """
    @property
    def robot(self) -> Robot:
        """The robot solved for, with `link_radius` applied (Robot)."""
    @property
    def obstacles(self) -> list[Obstacle]:
        """The obstacles (list of Obstacle)."""
    @property
    def safety_margin(self) -> float:
        """Clearance kept between every link and every obstacle (float), m."""
    @property
    def link_radius(self) -> float:
        """The link radius given to the constructor (float), m (0: the robot's own radii)."""
    @property
    def integrator(self) -> _IntegratorName:
        """The integrator's name: `"rosenbrock"` or `"dopri5"`."""
    @property
    def gain(self) -> float:
        """Network gain lambda (float), 1/s of network time."""
    @property
    def alpha(self) -> float:
        """Network scaling alpha (float)."""
    @property
    def tol(self) -> float:
        """Residual tolerance (float, m^2 scale)."""
    @property
    def position_tol(self) -> float:
        """Position tolerance (float), m."""
    @property
    def max_steps(self) -> int:
        """Cap on integrator steps per waypoint (int)."""
    @property
    def max_rhs_evals(self) -> int:
        """Cap on right-hand-side evaluations per waypoint (int)."""
    @property
    def pair_clearances(self) -> bool:
        """Whether trajectories keep the clearance and multiplier of every pair (bool)."""
    @property
    def constraint_count(self) -> int:
        """Number of constraints, one per pair (int)."""
    @property
    def pairs(self) -> list[tuple[str, str]]:
        """The clearance constraints: one `(link, other)` pair of names per constraint, in the order
        of every per-pair array (`clearances`, `multipliers`): first each link segment against
        each obstacle within the arm's reach (named, or `obstacle<i>`), link by link; then, with
        self-collision, the pairs of links (`base` the base column) that can come apart.
        `pair_kinds` tells the two apart."""
    @property
    def pair_kinds(self) -> list[str]:
        """The kind of each pair, in `pairs` order: `"link_obstacle"` or `"link_link"`."""
    @property
    def excluded_pairs(self) -> list[tuple[str, str, str]]:
        """The pairs left out: `(body, body, reason)` with reason `"out_of_reach"` (an obstacle no
        configuration brings near: beyond the chain's length from the base), `"adjacent"` (two
        links that share a joint), `"never_apart"` (two links that overlap at every one of a fixed
        set of sampled configurations, decided without the margin, so `self_margin` never removes
        a pair) or `"ignored"` (in `ignore_pairs`)."""
    @property
    def self_collision(self) -> bool:
        """Whether the arm's own links are kept apart (bool)."""
    @property
    def self_margin(self) -> float:
        """Clearance kept between the arm's links (float), m."""
    @property
    def swept_check(self) -> bool:
        """Whether tracks certify the clearance between waypoints (bool)."""
    def certify_path(self, qs: npt.ArrayLike) -> tuple[_FloatArray, list[str]]:
        """Certifies the clearance (obstacles and self) along each straight joint-space motion of a
        path, as `track` does with `swept_check=True`.

        Args:
            qs (array_like): joint values, shape (N, dof) (a stack, even of one row), rad or m,
                inside the limits.

        Returns:
            tuple[numpy.ndarray, list of str]: for each of the N - 1 motions, the certified lower
            bound of every clearance along it (m, in every status; negative for `"contact"`),
            and its status `"clear"`, `"contact"` or `"undecided"`.

        Raises:
            InputError: a shape other than (N, dof), a non-finite value or a configuration outside
                the limits (naming its row).
        """
    @property
    def orientation_weights(self) -> tuple[float, float, float]:
        """Orientation weights about the tool's x, y and z axes (tuple of 3 floats), m/rad."""
    @property
    def orientation_tol(self) -> float:
        """Orientation tolerance (float), rad."""
    @property
    def restarts(self) -> int:
        """Restarts of a cold solve (int)."""
    @property
    def acceleration_limits(self) -> Optional[_FloatArray]:
        """Every joint's acceleration limit a track keeps (float array (dof,), rad/s^2 or m/s^2),
        or None without acceleration limits."""
    @property
    def seed(self) -> int:
        """Seed of the restart sequence (int)."""
    def __reduce__(self) -> tuple[Any, ...]: ...
    @classmethod
    def _from_bytes(cls, data: bytes, link_radius: float) -> Solver: ...
    def check_batch(self, targets: npt.ArrayLike, q0s: npt.ArrayLike) -> None:
        """Checks a batch as `solve_many` does, without solving: the same conversion, the same
        checks, the same errors. Lets a caller that splits the batch (`rnnik.distributed`) reject
        bad input before any part of it runs.

        Args:
            targets (array_like): shape (N, 3), positions (m, world frame), or (N, 4, 4), poses.
            q0s (array_like): one start for all, shape (dof,), or one per target, shape (N, dof).

        Raises:
            InputError: a wrong shape, a non-finite value, or a start outside the limits.
        """

def _paper_scenario(name: str) -> dict[str, Any]:
    """The data of a scenario (`"circle"`, `"rectangle"`, `"circle_pose"`, `"workcell"` or
    `"panda"`) as a
    dict: `name`,
    `robot`, `obstacles`, `waypoints` (the targets: (N, 3) positions, or (N, 4, 4) poses),
    `positions` (N, 3), `q0` (dof,), `dt` and `safety_margin`."""

def _scenario_metrics(
    scenario: str,
    solver: Solver,
    q0: npt.ArrayLike,
    dt: float,
    trajectory: Trajectory,
    unconstrained: Trajectory,
) -> dict[str, Any]:
    """The metrics of a scenario (`rnnik_core::scenarios::ScenarioMetrics`) as a dict in the core's
    key order, NaN and infinite numbers as None: `trajectory` planned by `solver` from `q0` with
    waypoints `dt` s apart, `unconstrained` the same targets planned without obstacles."""

def _set_progress_factory(factory: Optional[Callable[[int, str, bool], Any]]) -> None:
    """Registers the factory of the progress bars that calls with ``progress=True`` draw: called as
    ``factory(total, label, True)``, it returns an object with ``update(done)`` and ``close()``
    (``rnnik.progress.ProgressBar``, which ``import rnnik`` registers). None removes it, and
    then no bar is drawn."""

def retime(
    q: npt.ArrayLike,
    velocity_limits: npt.ArrayLike,
    acceleration_limits: npt.ArrayLike,
    joint_names: Optional[list[str]] = None,
) -> TimedTrajectory:
    """Times any joint path time-optimally under per-joint velocity and acceleration limits
    (TOPP-RA), as `Trajectory.retime` does.

    Args:
        q (array_like): the path, shape (N, dof), rad or m, at least 2 distinct rows.
        velocity_limits (array_like): shape (dof,), rad/s or m/s, each > 0 (inf for none).
        acceleration_limits (array_like): shape (dof,), rad/s^2 or m/s^2, each > 0 (inf for none).
        joint_names (Sequence[str] | None): one per joint (None: `joint_1`, ...).

    Returns:
        TimedTrajectory: times, positions, velocities and accelerations per row.

    Raises:
        InputError: a wrong shape, a non-finite value, a limit not > 0, or fewer than 2
            distinct rows.
    """

def pose(
    position: npt.ArrayLike,
    quat_wxyz: Optional[npt.ArrayLike] = None,
    quat_xyzw: Optional[npt.ArrayLike] = None,
    rotation: Optional[npt.ArrayLike] = None,
) -> _FloatArray:
    """A pose target as a (4, 4) homogeneous transform, from a position and exactly one rotation.

    The quaternion's order is named by its keyword, never guessed: `quat_wxyz=(w, x, y, z)` or
    `quat_xyzw=(x, y, z, w)` (SciPy's order). A quaternion whose norm is within 1e-6 of 1 is
    normalised; a 3 x 3 `rotation` orthonormal to 1e-6 with determinant +1 is projected onto the
    nearest rotation. Without a rotation the pose has the identity orientation.

    Args:
        position (array_like): shape (3,), m.
        quat_wxyz (array_like | None): shape (4,), scalar first.
        quat_xyzw (array_like | None): shape (4,), scalar last.
        rotation (array_like | None): shape (3, 3), a rotation matrix.

    Returns:
        numpy.ndarray: shape (4, 4), float64; rotation block exactly orthonormal.

    Raises:
        InputError: more than one rotation given, a wrong shape, a non-finite value, a boolean
            array, a quaternion off unit norm, or a matrix that is not a proper rotation (a
            reflection included).
    """
