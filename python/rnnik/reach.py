"""Reachability maps: which positions (and tool orientations) an arm reaches among obstacles.

``reach`` lays a grid of positions over the arm's reach (a box around a sphere of the chain's
length about the shoulder, or given bounds) and solves every cell cold from one start, with
the solver's ``restarts``: the position alone, or ``orientations`` tool poses per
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
import os
import time
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np
import numpy.typing as npt

from rnnik._address import parse_address
from rnnik._rnnik import InputError, Robot, SettingsError, Solution, Solver
from rnnik.progress import ProgressBar

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "MAX_RESULT_BYTES",
    "MAX_SOLVES",
    "MAX_TARGETS",
    "SAMPLE_TARGETS",
    "ReachEstimate",
    "ReachMap",
    "default_bounds",
    "default_start",
    "estimate",
    "grid_axes",
    "reach",
    "save_figures",
    "tool_orientations",
]

_FloatArray = npt.NDArray[np.float64]

MAX_TARGETS = 2**40
"""Cap on the targets (cells x orientations) of one map; a 1 cm map of a 1 m arm with 64
orientations holds about 5e8."""

MAX_SOLVES = 100_000_000
"""Solves of one map (solved cells x targets per cell) above which ``reach`` refuses unless
forced: some 20 min to several hours on a 2-core machine (8-75 us a solve, more with restarts
and obstacles). A 1 cm PA-10 map of positions needs 4.2e6; with 64 orientations, 2.7e8."""

MAX_RESULT_BYTES = 4 * 2**30
"""Memory of one map's per-cell arrays (24 bytes a cell) above which ``reach`` refuses unless
forced: 4 GiB, about 1.8e8 cells (a 3.5 mm grid over the PA-10's reach)."""

SAMPLE_TARGETS = 128
"""Targets solved on one core to measure the cost of a solve for the estimate."""

REACH_SLACK = 1e-6
"""How far beyond the chain length (m) a cell centre must lie to be skipped: a target within
the solver's position tolerance (1e-9 m) of the sphere may still converge, and the chain length
is a sum with round-off."""

_BYTES_PER_CELL = 3 * 8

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
        skipped_cells: cells beyond the reach sphere (``beyond_reach``), marked unreachable
            without a solve (0 in a map saved before cells were skipped).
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
    skipped_cells: int = 0

    @property
    def shape(self) -> tuple[int, int, int]:
        """Cells along x, y and z."""
        return (len(self.x), len(self.y), len(self.z))

    @property
    def beyond_reach(self) -> npt.NDArray[np.bool_]:
        """Cells whose centre lies farther than ``reach_radius + REACH_SLACK`` from the
        shoulder, per cell: no flange position of a revolute chain is there. ``reach`` skips
        them (unless the sphere does not bound the arm; then ``skipped_cells`` is 0)."""
        x, y, z = np.meshgrid(self.x, self.y, self.z, indexing="ij")
        d2 = (x - self.shoulder[0]) ** 2 + (y - self.shoulder[1]) ** 2 + (z - self.shoulder[2]) ** 2
        return np.asarray(d2 > (self.reach_radius + REACH_SLACK) ** 2)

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
            optional = {f.name for f in dataclasses.fields(cls) if f.default is not dataclasses.MISSING}
            missing = [f.name for f in dataclasses.fields(cls) if f.name not in data.files and f.name not in optional]
            if missing:
                raise InputError(f"{path}: not a reach map, missing {', '.join(missing)}")
            values: dict[str, Any] = {}
            for f in dataclasses.fields(cls):
                if f.name not in data.files:
                    continue
                value = data[f.name]
                if f.name in ("resolution", "reach_radius"):
                    values[f.name] = float(value)
                elif f.name in ("restarts", "seed", "skipped_cells"):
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


def _sphere_bounds_reach(robot: Robot, shoulder: _FloatArray, length: float) -> bool:
    """Whether the sphere of ``length`` about ``shoulder`` bounds every flange position: the
    chain is all revolute joints, and at configurations spread over the limits the shoulder stays
    put and the polyline through the link points keeps its length (rigid links between joints).
    A prismatic joint, or a first segment that does not start on the first joint's axis, fails."""
    if any(kind != "revolute" for kind in robot.joint_kinds):
        return False
    rng = np.random.default_rng(0)
    lower, upper = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
    for q in rng.uniform(lower, upper, size=(8, robot.dof)):
        segments = robot.link_segments(q)
        polyline = np.concatenate([segments.reshape(-1, 3), robot.fk(q)[None, :]])
        here = float(np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum())
        if np.linalg.norm(segments[0, 0] - shoulder) > 1e-9 or abs(here - length) > 1e-9 * max(1.0, length):
            return False
    return True


def _z_runs(
    axes: tuple[_FloatArray, ...], i: int, centre: _FloatArray, radius: Optional[float]
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """For the cells of x index ``i``: per y index j, the z indices ``lo[j] <= k < hi[j]`` of the
    cells whose centres lie within ``radius`` of ``centre`` (a ball cuts a z line in one
    interval), or every z index when ``radius`` is None."""
    x, y, z = axes
    ny, nz = len(y), len(z)
    if radius is None:
        return np.zeros(ny, dtype=np.int64), np.full(ny, nz, dtype=np.int64)
    r2 = radius * radius
    d2 = (x[i] - centre[0]) ** 2 + (y - centre[1]) ** 2
    step = (z[-1] - z[0]) / (nz - 1) if nz > 1 else 1.0
    half = np.sqrt(np.maximum(r2 - d2, 0.0)) / step
    middle = (centre[2] - z[0]) / step
    lo = np.clip(np.ceil(middle - half), 0, nz).astype(np.int64)
    hi = np.clip(np.floor(middle + half) + 1, 0, nz).astype(np.int64)
    hi = np.maximum(hi, lo)

    def inside(k: npt.NDArray[np.int64]) -> npt.NDArray[np.bool_]:
        return np.asarray(d2 + (z[np.clip(k, 0, nz - 1)] - centre[2]) ** 2 <= r2)

    # The interval from the formula can be a cell off by round-off: settle each end on the
    # exact test, the one ``ReachMap.beyond_reach`` makes.
    for _ in range(2):
        lo -= (lo > 0) & (lo < hi) & inside(lo - 1)
        lo += (lo < hi) & ~inside(lo)
        hi += (hi < nz) & (hi > lo) & inside(hi)
        hi -= (hi > lo) & ~inside(hi - 1)
    empty = (d2 > r2) | (hi <= lo)
    lo[empty] = 0
    hi[empty] = 0
    return lo, hi


class _Blocks:
    """The blocks of cells to solve, made one at a time as they are asked for, in grid order
    (x-major): each is the flat indices of up to ``size`` cells within the reach ball (or every
    cell) and their centres. Only one x slab's run bounds are held at a time."""

    def __init__(self, axes: tuple[_FloatArray, ...], centre: _FloatArray, radius: Optional[float], size: int) -> None:
        self.axes = axes
        self.centre = centre
        self.radius = radius
        self.size = size
        self.shape = tuple(len(a) for a in axes)
        self.cells = sum(int((hi - lo).sum()) for lo, hi in (self._runs(i) for i in range(self.shape[0])))

    def _runs(self, i: int) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        return _z_runs(self.axes, i, self.centre, self.radius)

    @property
    def sizes(self) -> list[int]:
        full, rest = divmod(self.cells, self.size)
        return [self.size] * full + ([rest] if rest else [])

    def __iter__(self) -> Iterator[tuple[npt.NDArray[np.int64], _FloatArray]]:
        ny, nz = self.shape[1], self.shape[2]
        pending: list[npt.NDArray[np.int64]] = []
        held = 0
        for i in range(self.shape[0]):
            lo, hi = self._runs(i)
            counts = hi - lo
            total = int(counts.sum())
            if total == 0:
                continue
            starts = np.concatenate([[0], np.cumsum(counts)])
            taken = 0
            while taken < total:
                take = min(total - taken, self.size - held)
                ordinal = np.arange(taken, taken + take, dtype=np.int64)
                j = np.searchsorted(starts, ordinal, side="right") - 1
                k = lo[j] + ordinal - starts[j]
                pending.append((i * ny + j) * nz + k)
                held += take
                taken += take
                if held == self.size:
                    yield self._block(pending)
                    pending, held = [], 0
        if held:
            yield self._block(pending)

    def _block(self, pieces: list[npt.NDArray[np.int64]]) -> tuple[npt.NDArray[np.int64], _FloatArray]:
        flat = np.concatenate(pieces)
        i, j, k = np.unravel_index(flat, self.shape)
        return flat, np.column_stack([self.axes[0][i], self.axes[1][j], self.axes[2][k]])


class _Chunks:
    """``_Blocks`` as the sequence ``distributed.map_chunks`` reads in order: chunk k is the
    centres of block k with the start and rotations; the flat indices stay here."""

    def __init__(self, blocks: _Blocks, start: _FloatArray, rotations: _FloatArray) -> None:
        self._iterator = iter(blocks)
        self._count = len(blocks.sizes)
        self._next = 0
        self.flat: dict[int, npt.NDArray[np.int64]] = {}
        self._start, self._rotations = start, rotations

    def __len__(self) -> int:
        return self._count

    def __getitem__(self, k: int) -> tuple[_FloatArray, _FloatArray, _FloatArray]:
        if k != self._next:
            raise IndexError(f"blocks are made in order: asked for {k}, next is {self._next}")
        flat, centres = next(self._iterator)
        self.flat[k] = flat
        self._next += 1
        return centres, self._start, self._rotations


@dataclasses.dataclass(frozen=True)
class ReachEstimate:
    """What a map will cost, reckoned before anything is solved.

    Attributes:
        shape: cells along x, y and z.
        cells: cells of the grid.
        solved_cells: cells within the reach sphere (the chain length about the shoulder),
            solved; the others are marked unreachable without a solve. All cells when the
            sphere does not bound the arm's reach (a prismatic joint).
        targets_per_cell: targets solved per cell (orientations, or 1).
        solves: ``solved_cells * targets_per_cell``.
        result_bytes: memory of the map's per-cell arrays, bytes (24 per cell).
        seconds_per_solve: the cost of one solve on one core, s, measured on a sample of the
            map's own targets (up to ``SAMPLE_TARGETS``, spread over the solved cells); 0
            without solves.
        cores: the cores the time is reckoned for.
        seconds: ``solves * seconds_per_solve / cores``, s: a rough figure (the sample's
            reachable share can differ from the map's).
    """

    shape: tuple[int, int, int]
    cells: int
    solved_cells: int
    targets_per_cell: int
    solves: int
    result_bytes: int
    seconds_per_solve: float
    cores: int
    seconds: float

    def describe(self) -> str:
        """One line: cells, solves, memory and time."""
        from rnnik.progress import format_duration

        nx, ny, nz = self.shape
        skipped = self.cells - self.solved_cells
        return (
            f"{nx} x {ny} x {nz} = {self.cells:,} cells, {self.solved_cells:,} within the reach sphere "
            f"({skipped:,} beyond it are unreachable, not solved); {self.solves:,} solves at about "
            f"{self.seconds_per_solve * 1e6:.0f} us each: about {format_duration(self.seconds)} on "
            f"{self.cores} core{'s' if self.cores != 1 else ''}; the map takes {self.result_bytes / 1e6:,.1f} MB"
        )

    def check(self, force: bool = False) -> None:
        """Raises SettingsError past the limits: above ``MAX_SOLVES`` solves or
        ``MAX_RESULT_BYTES`` of map unless ``force``, and above this machine's memory always."""
        physical = _physical_memory()
        if physical is not None and self.result_bytes > physical:
            raise SettingsError(
                f"the map would take {self.result_bytes / 1e9:,.1f} GB, more than this machine's "
                f"{physical / 1e9:,.1f} GB: coarsen the resolution or shrink the bounds"
            )
        if force:
            return
        if self.solves > MAX_SOLVES:
            raise SettingsError(
                f"the map needs {self.solves:,} solves (about {self.seconds / 3600:,.1f} h on {self.cores} cores), "
                f"above the limit of {MAX_SOLVES:,}: coarsen the resolution, shrink the bounds, or force it "
                f"(force=True, --force)"
            )
        if self.result_bytes > MAX_RESULT_BYTES:
            raise SettingsError(
                f"the map would take {self.result_bytes / 1e9:,.1f} GB, above the limit of "
                f"{MAX_RESULT_BYTES / 1e9:,.1f} GB: coarsen the resolution, shrink the bounds, or force it "
                f"(force=True, --force)"
            )


def _physical_memory() -> Optional[int]:
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):
        return None


@dataclasses.dataclass
class _Plan:
    """A map's grid, solver, blocks and estimate, before anything is solved."""

    axes: tuple[_FloatArray, _FloatArray, _FloatArray]
    rotations: _FloatArray
    solver: Solver
    start: _FloatArray
    shoulder: _FloatArray
    radius: float
    sphere: bool
    blocks: _Blocks
    restarts: int
    seed: int
    resolution: float
    estimate: ReachEstimate


def _plan(
    robot: Robot,
    obstacles: Iterable[Any],
    resolution: float,
    orientations: int,
    restarts: int,
    seed: int,
    bounds: Optional[npt.ArrayLike],
    q0: Optional[npt.ArrayLike],
    safety_margin: float,
    block_cells: Optional[int],
    cores: int,
) -> _Plan:
    if not (isinstance(resolution, (int, float)) and math.isfinite(resolution) and resolution >= 1e-6):
        raise SettingsError(f"resolution must be a finite length >= 1e-6 m, got {resolution!r}")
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
    cells = len(x) * len(y) * len(z)
    result_bytes = _BYTES_PER_CELL * cells
    physical = _physical_memory()
    if physical is not None and result_bytes > physical:
        # Before the blocks are counted, which takes a pass over the grid's rows.
        raise SettingsError(
            f"a grid of {len(x)} x {len(y)} x {len(z)} = {cells:,} cells would take {result_bytes / 1e9:,.1f} GB, "
            f"more than this machine's {physical / 1e9:,.1f} GB: coarsen the resolution or shrink the bounds"
        )
    rotations = tool_orientations(orientations) if orientations else np.zeros((0, 3, 3))
    block = _BLOCK_TARGETS // per_cell if block_cells is None else block_cells
    block = _check_count("block_cells", max(1, block) if block_cells is None else block, 1)
    start = default_start(robot) if q0 is None else np.asarray(q0, dtype=np.float64)
    solver = Solver(robot, obstacles=list(obstacles), safety_margin=safety_margin, restarts=restarts, seed=seed)
    if start.shape != (robot.dof,):
        raise InputError(f"q0 must have shape ({robot.dof},), got {start.shape}")
    axes = (x, y, z)
    # Checked once here, as every block would check it, before anything is solved.
    solver.check_batch(_block_centres(axes, 0, 1), start)
    sphere = _sphere_bounds_reach(robot, shoulder, radius)
    reach_ball = radius + REACH_SLACK if sphere else None
    blocks = _Blocks(axes, shoulder, reach_ball, block)
    solves = blocks.cells * per_cell
    per_solve = _seconds_per_solve(solver, blocks, start, rotations) if solves else 0.0
    estimate = ReachEstimate(
        shape=(len(x), len(y), len(z)),
        cells=cells,
        solved_cells=blocks.cells,
        targets_per_cell=per_cell,
        solves=solves,
        result_bytes=result_bytes,
        seconds_per_solve=per_solve,
        cores=cores,
        seconds=solves * per_solve / cores,
    )
    return _Plan(axes, rotations, solver, start, shoulder, radius, sphere, blocks, restarts, seed, float(resolution),
                 estimate)


def _seconds_per_solve(solver: Solver, blocks: _Blocks, start: _FloatArray, rotations: _FloatArray) -> float:
    """One core's time per solve, s, on up to ``SAMPLE_TARGETS`` of the map's own targets
    spread evenly over its solved cells (and their orientations)."""
    per_cell = max(1, len(rotations))
    count = min(SAMPLE_TARGETS, blocks.cells * per_cell)
    picks = np.unique(np.linspace(0, blocks.cells * per_cell - 1, count).round().astype(np.int64))
    cells = picks // per_cell
    # The picked cells' centres, found by walking the blocks' run bounds slab by slab.
    nx, ny, nz = blocks.shape
    centres = np.empty((len(picks), 3))
    seen = 0
    cursor = 0
    for i in range(nx):
        if cursor == len(cells):
            break
        lo, hi = blocks._runs(i)
        counts = hi - lo
        total = int(counts.sum())
        inside = cells[cursor:][cells[cursor:] < seen + total]
        if len(inside):
            starts = np.concatenate([[0], np.cumsum(counts)])
            ordinal = inside - seen
            j = np.searchsorted(starts, ordinal, side="right") - 1
            k = lo[j] + ordinal - starts[j]
            centres[cursor:cursor + len(inside)] = np.column_stack(
                [np.full(len(inside), blocks.axes[0][i]), blocks.axes[1][j], blocks.axes[2][k]]
            )
            cursor += len(inside)
        seen += total
    targets: _FloatArray = centres
    if len(rotations):
        targets = np.zeros((len(picks), 4, 4))
        targets[:, :3, :3] = rotations[picks % per_cell]
        targets[:, :3, 3] = centres
        targets[:, 3, 3] = 1.0
    began = time.perf_counter()
    solver.solve_many(targets, start, threads=1)
    return (time.perf_counter() - began) / len(picks)


def estimate(
    robot: Robot,
    obstacles: Iterable[Any] = (),
    resolution: float = 0.05,
    orientations: int = 0,
    restarts: int = 8,
    seed: int = 0,
    bounds: Optional[npt.ArrayLike] = None,
    *,
    q0: Optional[npt.ArrayLike] = None,
    safety_margin: float = 0.01,
    cores: Optional[int] = None,
) -> ReachEstimate:
    """What ``reach`` with these arguments would cost: cells, solves, memory and a rough time,
    from a sample of its own targets solved here (a fraction of a second), nothing else solved.

    Args:
        robot, obstacles, resolution, orientations, restarts, seed, bounds, q0, safety_margin:
            as for ``reach``.
        cores: the cores to reckon the time for; None: this machine's.

    Raises:
        As ``reach`` (its argument checks), except the limits: ``ReachEstimate.check`` applies
        them.
    """
    count = (os.cpu_count() or 1) if cores is None else _check_count("cores", cores, 1)
    return _plan(robot, obstacles, resolution, orientations, restarts, seed, bounds, q0, safety_margin, None,
                 count).estimate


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
    force: bool = False,
) -> ReachMap:
    """Builds a reachability map of ``robot`` among ``obstacles``.

    Every cell within the reach sphere (the chain length about the shoulder, which bounds every
    flange position of a revolute chain) is solved cold from ``q0``: its centre as a position
    target, or with ``orientations`` > 0 that many (4, 4) pose targets (``tool_orientations``)
    at its centre. Cells beyond the sphere are marked unreachable (success 0, clearance and
    manipulability NaN) without a solve; ``ReachMap.skipped_cells`` counts them.

    Before anything is solved, the cost is reckoned (``estimate``) and the map is refused past
    ``MAX_SOLVES`` solves or ``MAX_RESULT_BYTES`` of map unless ``force``; a map larger than this
    machine's memory is refused always. The blocks of cells are made one at a time as they are
    solved (with Ray, as tasks are submitted: a bounded number in flight).

    Args:
        robot: the arm.
        obstacles: the obstacles (as for ``rnnik.Solver``).
        resolution: grid spacing, m, >= 1e-6.
        orientations: tool orientations per cell, >= 0 (0: position only).
        restarts: restarts of an unconverged solve from other starts (the solver's
            ``restarts``), >= 0.
        seed: scrambles the restart starts (the solver's ``seed``).
        bounds: the grid's corners ``[[x0, y0, z0], [x1, y1, z1]]``, m, world frame; None: the
            box around the sphere of the chain length about the shoulder.
        ray: None solves in this process; ``"local"`` uses the Ray of this process or starts a
            local one; ``"auto"`` or an address (``host:port``, ``ray://host:port``) joins a
            Ray cluster.
        progress: a progress bar with an ETA on stderr when it is a terminal.
        q0: the start of every solve, shape (dof,); None: ``default_start(robot)``.
        safety_margin: clearance kept to the obstacles, m.
        block_cells: cells per block (per Ray task); None: about 4096 targets per block.
        threads: worker threads of a local run; None: one per core.
        cpus_per_task: CPUs per Ray task.
        force: build a map past ``MAX_SOLVES`` or ``MAX_RESULT_BYTES``.

    Returns:
        The map.

    Raises:
        SettingsError: resolution, orientations, restarts or the block size out of range, a
            grid above ``MAX_TARGETS`` targets, a map past the limits (see above), or a
            malformed Ray address.
        InputError: bad bounds or q0, or a bad obstacle.
        ClusterError: (``rnnik.distributed``) no Ray cluster could be joined at ``ray``.
        KeyboardInterrupt: Ctrl-C (between blocks locally; Ray tasks are cancelled).
    """
    if ray is not None and not isinstance(ray, str):
        raise SettingsError(f"ray must be None, 'local', 'auto' or a cluster address, got {ray!r}")
    if ray is not None and ray != "local":
        parse_address(ray)
    cores = threads if threads is not None else (os.cpu_count() or 1)
    plan = _plan(robot, obstacles, resolution, orientations, restarts, seed, bounds, q0, safety_margin, block_cells,
                 max(1, int(cores)))
    plan.estimate.check(force)
    x, y, z = plan.axes
    shape = (len(x), len(y), len(z))
    success = np.zeros(shape)
    clearance = np.full(shape, np.nan)
    manipulability = np.full(shape, np.nan)

    def store(flat: npt.NDArray[np.int64], part: tuple[_FloatArray, _FloatArray, _FloatArray]) -> None:
        success.flat[flat], clearance.flat[flat], manipulability.flat[flat] = part

    blocks = plan.blocks
    if ray is None:
        with ProgressBar(blocks.cells, "reach", progress) as bar:
            bar.update(0)
            done = 0
            for flat, centres in blocks:
                store(flat, _reach_block(plan.solver, centres, plan.start, plan.rotations, threads))
                done += len(flat)
                bar.update(done)
    else:
        from rnnik import distributed

        chunks = _Chunks(blocks, plan.start, plan.rotations)
        distributed.map_chunks(
            _reach_task,
            plan.solver,
            chunks,  # type: ignore[arg-type]
            sizes=blocks.sizes,
            address=None if ray == "local" else ray,
            cpus_per_task=cpus_per_task,
            progress=progress,
            label="reach",
            collect=lambda k, part: store(chunks.flat.pop(k), part),
        )
    return ReachMap(
        x=x,
        y=y,
        z=z,
        success=success,
        clearance=clearance,
        manipulability=manipulability,
        orientations=plan.rotations,
        resolution=plan.resolution,
        shoulder=plan.shoulder,
        reach_radius=plan.radius,
        restarts=plan.restarts,
        seed=plan.seed,
        q0=plan.start,
        robot=robot.name,
        skipped_cells=plan.estimate.cells - blocks.cells,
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
