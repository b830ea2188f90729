"""Reachability maps: which positions (and tool orientations) an arm reaches among obstacles.

``reach`` lays a grid of positions over the arm's reach (a box around a sphere of the chain's
length about the shoulder, or given bounds) and solves every cell cold from one start, with
``restarts`` when the solver has them: the position alone, or ``orientations`` tool poses per
cell (a fixed set of approach directions x rolls about them). Each cell gets the fraction of its
targets that converged, the best clearance among those solutions and the best manipulability
index ``sqrt(det(Jp Jp^T))`` (``Jp`` the position rows of the geometric Jacobian, m) there.
``ReachMap.save`` writes ``reach.npz``; ``save_figures`` the slices and an overview image.

The cells run in blocks, locally on every core or as Ray tasks (``ray="auto"``); a block's
outcome depends only on its cells, so both give the same map.

Example:
    >>> import rnnik
    >>> m = rnnik.reach(rnnik.Robot.pa10(), resolution=0.2, restarts=0, progress=False)
    >>> m.success.shape
    (11, 11, 11)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np
import numpy.typing as npt

from rnnik._rnnik import InputError, Robot, SettingsError, Solution, Solver
from rnnik.progress import ProgressBar

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "MAX_TARGETS",
    "ReachMap",
    "default_bounds",
    "default_start",
    "grid_axes",
    "reach",
    "save_figures",
    "tool_orientations",
]

_FloatArray = npt.NDArray[np.float64]

MAX_TARGETS = 2**40
"""Cap on the targets (cells x orientations) of one map; a 1 cm map of a 1 m arm with 64
orientations holds about 5e8."""

_BLOCK_TARGETS = 4096
"""Targets per block by default: a few tens of milliseconds of solving per block, so the
progress bar moves, Ctrl-C is served between blocks, and Ray's per-task overhead stays small."""


def default_start(robot: Robot) -> _FloatArray:
    """The start of every cold solve by default, rad or m: the middle of each joint's range
    (ranges wider than [-pi, pi] cut to it first) plus a quarter of its half-width, with the sign
    alternating joint by joint. A bent posture: the middle itself is often a singular one (the
    PA-10 stretched upright), from which targets on the first joint's axis are not found."""
    lower = np.maximum(robot.lower, -np.pi)
    upper = np.minimum(robot.upper, np.pi)
    signs = np.where(np.arange(robot.dof) % 2 == 0, 1.0, -1.0)
    return np.asarray((lower + upper) / 2.0 + 0.25 * signs * (upper - lower) / 2.0, dtype=np.float64)


def default_bounds(robot: Robot) -> tuple[_FloatArray, float]:
    """The shoulder (the first moving point of the chain, m, world frame) and the chain's length
    from it to the flange (the sum of the link segments and the flange offset, m), which bounds
    every reachable flange position for a chain whose segments meet end to end."""
    q = default_start(robot)
    segments = robot.link_segments(q)
    shoulder = np.array(segments[0, 0], dtype=np.float64)
    polyline = np.concatenate([segments.reshape(-1, 3), robot.fk(q)[None, :]])
    length = float(np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum())
    return shoulder, length


def grid_axes(
    lower: npt.ArrayLike, upper: npt.ArrayLike, resolution: float, max_cells: int = MAX_TARGETS
) -> tuple[_FloatArray, ...]:
    """The cell centres along x, y and z: ``lower + resolution * k`` up to ``upper`` (inclusive
    within rounding), m.

    Raises:
        InputError: the bounds are not finite or ``upper < lower`` on an axis.
        SettingsError: ``resolution`` is not a finite length > 0, or the grid would hold more
            than ``max_cells`` cells.
    """
    lo = np.asarray(lower, dtype=np.float64)
    hi = np.asarray(upper, dtype=np.float64)
    if lo.shape != (3,) or hi.shape != (3,) or not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise InputError(f"bounds must be two finite points of shape (3,), got {lo.tolist()} and {hi.tolist()}")
    if np.any(hi < lo):
        axis = "xyz"[int(np.argmax(hi < lo))]
        raise InputError(f"bounds: upper < lower on the {axis} axis ({hi.tolist()} < {lo.tolist()})")
    if not (math.isfinite(resolution) and resolution > 0.0):
        raise SettingsError(f"resolution must be a finite length > 0 (m), got {resolution!r}")
    steps = [float(h - l) / resolution for l, h in zip(lo, hi)]
    counts = [int(math.floor(step + 1e-9)) + 1 if math.isfinite(step) else max_cells + 1 for step in steps]
    if math.prod(counts) > max_cells:
        raise SettingsError(
            f"a grid of {' x '.join(map(str, counts))} cells at {resolution} m is above the cap of "
            f"{max_cells} cells: coarsen the resolution or shrink the bounds"
        )
    return tuple(lo[i] + resolution * np.arange(counts[i], dtype=np.float64) for i in range(3))


def tool_orientations(count: int) -> _FloatArray:
    """``count`` tool rotations (world frame), shape (count, 3, 3): approach directions (the tool
    z axis) spread over the sphere on a golden spiral, times rolls about each, evenly spaced.

    ``count`` = directions x rolls with rolls the largest divisor of ``count`` not above its
    cube root (64 = 16 directions x 4 rolls; a prime count gives one roll). The set depends on
    ``count`` alone.

    Raises:
        SettingsError: ``count`` < 1.
    """
    if count < 1:
        raise SettingsError(f"orientations must be >= 1 for a set of tool rotations, got {count}")
    rolls = max(d for d in range(1, int(round(count ** (1.0 / 3.0))) + 1) if count % d == 0)
    directions = count // rolls
    k = np.arange(directions, dtype=np.float64)
    z = 1.0 - (2.0 * k + 1.0) / directions
    ring = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = k * math.pi * (3.0 - math.sqrt(5.0))
    approach = np.stack([ring * np.cos(phi), ring * np.sin(phi), z], axis=1)
    out = np.empty((count, 3, 3), dtype=np.float64)
    for i, a in enumerate(approach):
        helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        x0 = np.cross(helper, a)
        x0 /= np.linalg.norm(x0)
        y0 = np.cross(a, x0)
        for j in range(rolls):
            angle = 2.0 * math.pi * j / rolls
            x = math.cos(angle) * x0 + math.sin(angle) * y0
            out[i * rolls + j] = np.column_stack([x, np.cross(a, x), a])
    return out


@dataclasses.dataclass
class ReachMap:
    """A reachability map on a grid of cells (x, y, z cell centres, m, world frame).

    Per-cell arrays have shape (len(x), len(y), len(z)).

    Attributes:
        x, y, z: cell centres along each axis, m.
        success: fraction of the cell's targets (1, or one per orientation) that converged.
        clearance: the largest ``min_clearance`` among the cell's converged solutions, m (NaN
            when none converged; inf without obstacles).
        manipulability: the largest ``sqrt(det(Jp Jp^T))`` among them, m (NaN when none).
        orientations: the tool rotations tried per cell, shape (K, 3, 3) (K = 0: position only).
        resolution: grid spacing, m.
        shoulder: the shoulder, m; reach_radius: the chain length from it, m.
        restarts, seed: the solver's restart settings (0: no restarts).
        q0: the start of every solve, rad or m.
        robot: the robot's name.
    """

    x: _FloatArray
    y: _FloatArray
    z: _FloatArray
    success: _FloatArray
    clearance: _FloatArray
    manipulability: _FloatArray
    orientations: _FloatArray
    resolution: float
    shoulder: _FloatArray
    reach_radius: float
    restarts: int
    seed: int
    q0: _FloatArray
    robot: str

    @property
    def shape(self) -> tuple[int, int, int]:
        """Cells along x, y and z."""
        return (len(self.x), len(self.y), len(self.z))

    @property
    def targets_per_cell(self) -> int:
        """Targets solved per cell: the orientation count, or 1 for position only."""
        return max(1, len(self.orientations))

    def reachable_volume(self, threshold: float = 1.0) -> float:
        """Volume of the cells whose success fraction is >= ``threshold`` (default: every
        target of the cell converged), m^3."""
        return float(np.count_nonzero(self.success >= threshold - 1e-12)) * self.resolution**3

    def save(self, path: Union[str, Path]) -> Path:
        """Writes the map as an ``.npz`` file (numpy arrays, one per attribute) and returns its
        path. ``ReachMap.load`` reads it back."""
        path = Path(path)
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        with path.open("wb") as handle:
            np.savez_compressed(handle, **fields)
        return path

    @classmethod
    def load(cls, path: Union[str, Path]) -> ReachMap:
        """Reads a map written by ``save``.

        Raises:
            InputError: the file lacks a field of the map.
        """
        with np.load(Path(path), allow_pickle=False) as data:
            missing = [f.name for f in dataclasses.fields(cls) if f.name not in data.files]
            if missing:
                raise InputError(f"{path}: not a reach map, missing {', '.join(missing)}")
            values: dict[str, Any] = {}
            for f in dataclasses.fields(cls):
                value = data[f.name]
                if f.name in ("resolution", "reach_radius"):
                    values[f.name] = float(value)
                elif f.name in ("restarts", "seed"):
                    values[f.name] = int(value)
                elif f.name == "robot":
                    values[f.name] = str(value)
                else:
                    values[f.name] = np.asarray(value, dtype=np.float64)
        return cls(**values)


def _cell_targets(
    centres: _FloatArray, orientations: _FloatArray
) -> _FloatArray:
    """Targets for a block of cells: the positions (M, 3), or cell-major poses (M * K, 4, 4)."""
    if len(orientations) == 0:
        return centres
    count = len(centres) * len(orientations)
    poses = np.zeros((count, 4, 4), dtype=np.float64)
    poses[:, :3, :3] = np.tile(orientations, (len(centres), 1, 1))
    poses[:, :3, 3] = np.repeat(centres, len(orientations), axis=0)
    poses[:, 3, 3] = 1.0
    return poses


def _block_centres(axes: tuple[_FloatArray, ...], begin: int, end: int) -> _FloatArray:
    """The centres of cells ``begin..end`` of the grid on ``axes``, x-major (the order of
    ``numpy.meshgrid(x, y, z, indexing="ij")``), shape (end - begin, 3), m."""
    shape = tuple(len(a) for a in axes)
    i, j, k = np.unravel_index(np.arange(begin, end), shape)
    return np.column_stack([axes[0][i], axes[1][j], axes[2][k]])


def _manipulability(robot: Robot, q: _FloatArray) -> _FloatArray:
    """``sqrt(det(Jp Jp^T))`` at each row of ``q`` (N, dof), m."""
    if len(q) == 0:
        return np.zeros(0)
    jp = robot.jacobian(q)[:, :3, :]
    det = np.linalg.det(jp @ np.swapaxes(jp, 1, 2))
    return np.asarray(np.sqrt(np.maximum(det, 0.0)), dtype=np.float64)


def summarise(
    robot: Robot, solutions: Sequence[Solution], cells: int
) -> tuple[_FloatArray, _FloatArray, _FloatArray]:
    """Per-cell success fraction, best clearance and best manipulability of ``solutions``, which
    hold the same number of targets for each of ``cells`` cells, cell-major."""
    per_cell = len(solutions) // cells if cells else 0
    converged = np.fromiter((s.converged for s in solutions), dtype=bool, count=len(solutions))
    clearance = np.fromiter((s.min_clearance for s in solutions), dtype=np.float64, count=len(solutions))
    manip = np.full(len(solutions), np.nan)
    hits = np.flatnonzero(converged)
    if len(hits):
        manip[hits] = _manipulability(robot, np.stack([solutions[int(k)].q for k in hits]))
    clearance[~converged] = np.nan
    converged_2d = converged.reshape(cells, per_cell)
    success = converged_2d.mean(axis=1)
    any_hit = converged_2d.any(axis=1)
    best_clearance = np.full(cells, np.nan)
    best_manip = np.full(cells, np.nan)
    best_clearance[any_hit] = np.nanmax(clearance.reshape(cells, per_cell)[any_hit], axis=1)
    best_manip[any_hit] = np.nanmax(manip.reshape(cells, per_cell)[any_hit], axis=1)
    return success, best_clearance, best_manip


def _reach_block(
    solver: Solver, centres: _FloatArray, q0: _FloatArray, orientations: _FloatArray, threads: Optional[int]
) -> tuple[_FloatArray, _FloatArray, _FloatArray]:
    """One block of cells, solved on ``threads`` threads (None: one per core) and summarised."""
    solutions = solver.solve_many(_cell_targets(centres, orientations), q0, threads=threads)
    return summarise(solver.robot, solutions, len(centres))


def _reach_task(
    solver: Solver, centres: _FloatArray, q0: _FloatArray, orientations: _FloatArray, cpus: int
) -> tuple[_FloatArray, _FloatArray, _FloatArray]:
    """One block as a Ray task, on the CPUs Ray gave it."""
    from rnnik.distributed import _assigned_cpus

    return _reach_block(solver, centres, q0, orientations, _assigned_cpus(cpus))


def _check_count(name: str, value: int, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < least:
        raise SettingsError(f"{name} must be an integer >= {least}, got {value!r}")
    return int(value)


def reach(
    robot: Robot,
    obstacles: Iterable[Any] = (),
    resolution: float = 0.05,
    orientations: int = 0,
    restarts: int = 8,
    seed: int = 0,
    bounds: Optional[npt.ArrayLike] = None,
    ray: Optional[str] = None,
    progress: bool = True,
    *,
    q0: Optional[npt.ArrayLike] = None,
    safety_margin: float = 0.01,
    block_cells: Optional[int] = None,
    threads: Optional[int] = None,
    cpus_per_task: int = 1,
) -> ReachMap:
    """Builds a reachability map of ``robot`` among ``obstacles``.

    Every cell is solved cold from ``q0``: its centre as a position target, or with
    ``orientations`` > 0 that many (4, 4) pose targets (``tool_orientations``) at its centre.

    Args:
        robot: the arm.
        obstacles: the obstacles (as for ``rnnik.Solver``).
        resolution: grid spacing, m, >= 1e-6.
        orientations: tool orientations per cell, >= 0 (0: position only).
        restarts: restarts of an unconverged solve from other starts (the solver's
            ``restarts``), >= 0; passed to the solver only when > 0.
        seed: scrambles the restart starts (the solver's ``seed``).
        bounds: the grid's corners ``[[x0, y0, z0], [x1, y1, z1]]``, m, world frame; None: the
            box around the sphere of the chain length about the shoulder.
        ray: None solves in this process; ``"local"`` uses the Ray of this process or starts a
            local one; ``"auto"`` or an address joins a Ray cluster.
        progress: a progress bar with an ETA on stderr when it is a terminal.
        q0: the start of every solve, shape (dof,); None: ``default_start(robot)``.
        safety_margin: clearance kept to the obstacles, m.
        block_cells: cells per block (per Ray task); None: about 4096 targets per block.
        threads: worker threads of a local run; None: one per core.
        cpus_per_task: CPUs per Ray task.

    Returns:
        The map.

    Raises:
        SettingsError: resolution, orientations, restarts or the block size out of range, or a
            grid above ``MAX_TARGETS`` targets.
        InputError: bad bounds or q0, or a bad obstacle.
        KeyboardInterrupt: Ctrl-C (between blocks locally; Ray tasks are cancelled).
    """
    if not (isinstance(resolution, (int, float)) and math.isfinite(resolution) and resolution >= 1e-6):
        raise SettingsError(f"resolution must be a finite length >= 1e-6 m, got {resolution!r}")
    if ray is not None and not isinstance(ray, str):
        raise SettingsError(f"ray must be None, 'local', 'auto' or a cluster address, got {ray!r}")
    orientations = _check_count("orientations", orientations, 0)
    restarts = _check_count("restarts", restarts, 0)
    seed = _check_count("seed", seed, 0)
    shoulder, radius = default_bounds(robot)
    if bounds is None:
        half = math.ceil(radius / resolution - 1e-9)
        lower = shoulder - half * resolution
        upper = shoulder + half * resolution
    else:
        corners = np.asarray(bounds, dtype=np.float64)
        if corners.shape != (2, 3):
            raise InputError(f"bounds must have shape (2, 3), got {corners.shape}")
        lower, upper = corners[0], corners[1]
    per_cell = max(1, orientations)
    x, y, z = grid_axes(lower, upper, float(resolution), max_cells=MAX_TARGETS // per_cell)
    rotations = tool_orientations(orientations) if orientations else np.zeros((0, 3, 3))
    cells = len(x) * len(y) * len(z)
    block = _BLOCK_TARGETS // per_cell if block_cells is None else block_cells
    block = _check_count("block_cells", max(1, block) if block_cells is None else block, 1)
    start = default_start(robot) if q0 is None else np.asarray(q0, dtype=np.float64)
    options: dict[str, Any] = {"restarts": restarts, "seed": seed} if restarts > 0 else {}
    try:
        solver = Solver(robot, obstacles=list(obstacles), safety_margin=safety_margin, **options)
    except TypeError as error:
        if not options:
            raise
        raise SettingsError(f"restarts = {restarts}: this build's Solver takes no restarts ({error}); use 0") from error
    if start.shape != (robot.dof,):
        raise InputError(f"q0 must have shape ({robot.dof},), got {start.shape}")
    # Checked once here, as every block would check it, before anything is solved.
    solver.check_batch(_block_centres((x, y, z), 0, 1), start)
    # Blocks are made when they are needed: a 1 cm grid holds millions of cells.
    ranges = [(k, min(k + block, cells)) for k in range(0, cells, block)]
    sizes = [end - begin for begin, end in ranges]
    if ray is None:
        parts = []
        with ProgressBar(cells, "reach", progress) as bar:
            bar.update(0)
            for begin, end in ranges:
                parts.append(_reach_block(solver, _block_centres((x, y, z), begin, end), start, rotations, threads))
                bar.update(end)
    else:
        from rnnik import distributed

        address = None if ray == "local" else ray
        parts = distributed.map_chunks(
            _reach_task,
            solver,
            [(_block_centres((x, y, z), begin, end), start, rotations) for begin, end in ranges],
            sizes=sizes,
            address=address,
            cpus_per_task=cpus_per_task,
            progress=progress,
            label="reach",
        )
    shape = (len(x), len(y), len(z))

    def gather(i: int) -> _FloatArray:
        values = np.concatenate([p[i] for p in parts]) if parts else np.zeros(0)
        return values.reshape(shape)

    return ReachMap(
        x=x,
        y=y,
        z=z,
        success=gather(0),
        clearance=gather(1),
        manipulability=gather(2),
        orientations=rotations,
        resolution=float(resolution),
        shoulder=shoulder,
        reach_radius=radius,
        restarts=restarts,
        seed=seed,
        q0=start,
        robot=robot.name,
    )


def _nearest(axis: _FloatArray, value: float) -> int:
    return int(np.argmin(np.abs(axis - value)))


def plot_slices(m: ReachMap, count: int = 9) -> Figure:
    """Horizontal slices (z = const) of the success fraction, ``count`` of them evenly spread
    from the bottom of the grid to its top, in one figure."""
    import matplotlib.pyplot as plt

    count = max(1, min(count, len(m.z)))
    picks = np.unique(np.linspace(0, len(m.z) - 1, count).round().astype(int))
    cols = math.ceil(math.sqrt(len(picks)))
    rows = math.ceil(len(picks) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.0 * rows), squeeze=False, constrained_layout=True)
    extent = (m.x[0] - m.resolution / 2, m.x[-1] + m.resolution / 2, m.y[0] - m.resolution / 2, m.y[-1] + m.resolution / 2)
    image = None
    for ax, k in zip(axes.flat, picks):
        image = ax.imshow(m.success[:, :, k].T, origin="lower", extent=extent, vmin=0.0, vmax=1.0, cmap="viridis")
        ax.set_title(f"z = {m.z[k]:.3f} m", fontsize=9)
        ax.set_xlabel("x (m)", fontsize=8)
        ax.set_ylabel("y (m)", fontsize=8)
        ax.set_aspect("equal")
    for ax in list(axes.flat)[len(picks) :]:
        ax.set_visible(False)
    if image is not None:
        fig.colorbar(image, ax=axes, shrink=0.8, label="success fraction")
    fig.suptitle(f"{m.robot}: reachability, horizontal slices")
    return fig


def plot_overview(m: ReachMap) -> Figure:
    """One image to read at a glance: the success fraction in the vertical plane through the
    shoulder (x-z) and in the horizontal one (x-y), the manipulability index in the x-z plane,
    and the share of the grid by success fraction, with the reachable volume."""
    import matplotlib.pyplot as plt

    j = _nearest(m.y, float(m.shoulder[1]))
    k = _nearest(m.z, float(m.shoulder[2]))
    h = m.resolution / 2
    xz = (m.x[0] - h, m.x[-1] + h, m.z[0] - h, m.z[-1] + h)
    xy = (m.x[0] - h, m.x[-1] + h, m.y[0] - h, m.y[-1] + h)
    fig, axes = plt.subplots(2, 2, figsize=(10, 8.5), constrained_layout=True)
    sphere = np.linspace(0, 2 * math.pi, 200)
    ring_x = m.shoulder[0] + m.reach_radius * np.cos(sphere)
    ring_o = m.reach_radius * np.sin(sphere)

    ax = axes[0, 0]
    im = ax.imshow(m.success[:, j, :].T, origin="lower", extent=xz, vmin=0, vmax=1, cmap="viridis")
    ax.plot(ring_x, m.shoulder[2] + ring_o, "w--", lw=0.8, label="chain length about the shoulder")
    ax.set_title(f"success fraction, vertical slice y = {m.y[j]:.3f} m")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.legend(loc="lower right", fontsize=7)
    fig.colorbar(im, ax=ax, shrink=0.85)

    ax = axes[0, 1]
    im = ax.imshow(m.success[:, :, k].T, origin="lower", extent=xy, vmin=0, vmax=1, cmap="viridis")
    ax.plot(ring_x, m.shoulder[1] + ring_o, "w--", lw=0.8)
    ax.set_title(f"success fraction, horizontal slice z = {m.z[k]:.3f} m")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.colorbar(im, ax=ax, shrink=0.85)

    ax = axes[1, 0]
    im = ax.imshow(m.manipulability[:, j, :].T, origin="lower", extent=xz, cmap="magma")
    ax.set_title("best manipulability sqrt(det(Jp Jp^T)), vertical slice")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    fig.colorbar(im, ax=ax, shrink=0.85, label="m")

    ax = axes[1, 1]
    per_cell = m.targets_per_cell
    if per_cell <= 20:
        # Every possible fraction j / K as its own bar.
        levels = np.arange(per_cell + 1) / per_cell
        counts = np.bincount(np.rint(m.success.ravel() * per_cell).astype(np.int64), minlength=per_cell + 1)
        ax.bar(levels, counts, width=0.8 / per_cell, color="tab:blue")
        ax.set_xlim(-0.6 / per_cell, 1.0 + 0.6 / per_cell)
        if per_cell <= 10:
            ax.set_xticks(levels)
    else:
        counts, _, _ = ax.hist(m.success.ravel(), bins=20, range=(0.0, 1.0), color="tab:blue")
    ax.set_ylim(0, 1.45 * max(1.0, float(np.max(counts))))
    ax.set_xlabel("success fraction of a cell")
    ax.set_ylabel("cells")
    cells = m.success.size
    text = (
        f"cells: {m.shape[0]} x {m.shape[1]} x {m.shape[2]} = {cells:,} at {100 * m.resolution:.3g} cm\n"
        f"targets per cell: {m.targets_per_cell}; restarts: {m.restarts}\n"
        f"fully reachable: {np.count_nonzero(m.success >= 1):,} cells, {m.reachable_volume():.3f} m^3\n"
        f"partly reachable: {np.count_nonzero((m.success > 0) & (m.success < 1)):,} cells"
    )
    ax.text(
        0.5, 0.97, text, transform=ax.transAxes, ha="center", va="top", fontsize=8, family="monospace",
        bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "0.7"},
    )
    ax.set_title("cells by success fraction")
    fig.suptitle(f"{m.robot}: reachability map")
    return fig


def save_figures(m: ReachMap, out: Union[str, Path], dpi: int = 120) -> list[Path]:
    """Writes ``reach_overview.png`` and ``reach_slices.png`` into ``out`` and returns their paths."""
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, make in (("reach_overview.png", plot_overview), ("reach_slices.png", plot_slices)):
        fig = make(m)
        path = out / name
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        paths.append(path)
    return paths
