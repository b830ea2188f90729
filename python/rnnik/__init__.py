"""rnnik: joint path planning for redundant robot arms with a projection recurrent neural network.

Give it a Cartesian path for the tool (positions, or full poses made with ``rnnik.pose``) and it
finds joint values waypoint by waypoint that track the path, keep the joint position and speed
limits, and keep every link at least a safety margin away from obstacles. Units: metres, radians,
seconds; positions in the world frame (the robot's base frame unless it was placed with
``Robot.with_base``); arrays are numpy float64.

Example:
    >>> import rnnik
    >>> robot = rnnik.Robot.pa10()
    >>> solver = rnnik.Solver(robot, obstacles=[rnnik.Sphere(center=(0.6, 0.0, 0.5), radius=0.1)])
    >>> sc = rnnik.scenarios.paper_circle()
    >>> traj = solver.track(sc.waypoints, sc.q0, dt=sc.dt)
    >>> bool(traj.converged.all())
    True

Modules:
    scenarios: the scenarios (``paper_circle``, ``paper_rectangle``, ``paper_circle_pose``).
    metrics: the scenario metrics (the same keys as the Rust example's JSON).
    plot: matplotlib figures of a tracked path (imported on demand: it needs matplotlib).
    cli: ``python -m rnnik demo`` (also the ``rnnik`` command).
    reach: reachability maps (``rnnik.reach(robot, ...)``, ``python -m rnnik reach``).
    distributed: ``solve_many`` over a Ray cluster (needs ``pip install rnnik[ray]``; not
        imported by ``import rnnik``).
    progress: the terminal progress bar of long batch work.
"""

from __future__ import annotations

from rnnik import progress, scenarios
from rnnik._rnnik import (
    INTEGRATORS,
    PA10_URDF,
    STATUSES,
    Box,
    Capsule,
    ConvexHull,
    Cylinder,
    HalfSpace,
    InputError,
    ModelError,
    Obstacle,
    RnnikError,
    Robot,
    Scene,
    SettingsError,
    Solution,
    Solver,
    Sphere,
    Plan,
    TimedTrajectory,
    Trajectory,
    TriMesh,
    UrdfError,
    __version__,
    _set_progress_factory,
    load_scene,
    pose,
    retime,
)
from rnnik.reach import reach

# The binding draws the bars of `progress=True` with whatever factory is registered here: it
# never imports this package itself.
_set_progress_factory(progress.ProgressBar)

__all__ = [
    "INTEGRATORS",
    "PA10_URDF",
    "STATUSES",
    "Box",
    "Capsule",
    "ConvexHull",
    "Cylinder",
    "HalfSpace",
    "InputError",
    "ModelError",
    "Obstacle",
    "RnnikError",
    "Robot",
    "Scene",
    "SettingsError",
    "Solution",
    "Solver",
    "Sphere",
    "Plan",
    "TimedTrajectory",
    "Trajectory",
    "TriMesh",
    "UrdfError",
    "__version__",
    "load_scene",
    "pose",
    "reach",
    "retime",
    "scenarios",
]
