"""Property tests of the solver's guarantees through the Python API (hypothesis, derandomised so
every run sees the same cases): random serial chains written as URDF, random reachable (FK of a
random configuration) and unreachable targets, random spheres and settings. What a result claims
is recomputed independently: the flange error from `Robot.fk`, the clearances from
`Solver.clearances`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rnnik

PROPERTY_SETTINGS = settings(
    max_examples=40,
    derandomize=True,
    database=None,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)

unit = st.floats(0.0, 1.0)


@dataclass
class JointSpec:
    prismatic: bool
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    lower: float
    upper: float
    velocity: float


@st.composite
def joint_specs(draw: st.DrawFn) -> JointSpec:
    prismatic = draw(st.integers(0, 4)) == 0
    xyz = (draw(st.floats(-0.2, 0.2)), draw(st.floats(-0.2, 0.2)), draw(st.floats(0.05, 0.35)))
    rpy = tuple(draw(st.floats(-3.1, 3.1)) for _ in range(3))
    axis = draw(
        st.sampled_from([(0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)])
        | st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(0.3, 1.0))
    )
    scale = 0.3 if prismatic else 3.0
    lower = -scale * draw(st.floats(0.1, 1.0))
    upper = scale * draw(st.floats(0.1, 1.0))
    return JointSpec(prismatic, xyz, rpy, axis, lower, upper, draw(st.floats(0.5, 3.0)))  # type: ignore[arg-type]


def chain_urdf(joints: list[JointSpec]) -> str:
    parts = ['<robot name="random">', '  <link name="base"/>']
    parent = "base"
    for i, j in enumerate(joints, start=1):
        kind = "prismatic" if j.prismatic else "revolute"
        parts.append(
            f'  <link name="l{i}"/><joint name="j{i}" type="{kind}"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="{j.xyz[0]!r} {j.xyz[1]!r} {j.xyz[2]!r}" rpy="{j.rpy[0]!r} {j.rpy[1]!r} {j.rpy[2]!r}"/>'
            f'<axis xyz="{j.axis[0]!r} {j.axis[1]!r} {j.axis[2]!r}"/>'
            f'<limit lower="{j.lower!r}" upper="{j.upper!r}" effort="1" velocity="{j.velocity!r}"/></joint>'
        )
        parent = f"l{i}"
    parts.append(
        f'  <link name="tip"/><joint name="tip_joint" type="fixed"><parent link="{parent}"/><child link="tip"/>'
        '<origin xyz="0 0 0.1"/></joint>'
    )
    parts.append("</robot>")
    return "\n".join(parts)


@dataclass
class Case:
    solver: rnnik.Solver
    q0: np.ndarray
    targets: np.ndarray


def inside(robot: rnnik.Robot, fractions: list[float]) -> np.ndarray:
    return np.clip(robot.lower + np.asarray(fractions) * (robot.upper - robot.lower), robot.lower, robot.upper)


@st.composite
def cases(draw: st.DrawFn) -> Case:
    dof = draw(st.integers(2, 7))
    robot = rnnik.Robot.from_urdf_string(chain_urdf([draw(joint_specs()) for _ in range(dof)]), tip_link="tip")
    robot = robot.with_link_radius(draw(st.floats(0.0, 0.05)))
    spheres = [
        rnnik.Sphere(
            (draw(st.floats(-0.8, 0.8)), draw(st.floats(-0.8, 0.8)), draw(st.floats(-0.2, 1.2))),
            draw(st.floats(0.02, 0.2)),
        )
        for _ in range(draw(st.integers(0, 3)))
    ]
    fractions = st.lists(unit, min_size=dof, max_size=dof)
    targets = []
    for _ in range(3):
        if draw(st.integers(0, 3)) > 0:
            targets.append(robot.fk(inside(robot, draw(fractions))))
        else:
            direction = np.array([draw(st.floats(-1, 1)) for _ in range(3)])
            norm = float(np.linalg.norm(direction))
            direction = direction / norm if norm > 1e-3 else np.array([0.0, 0.0, 1.0])
            targets.append(direction * draw(st.floats(3.0, 10.0)))
    solver = rnnik.Solver(
        robot,
        obstacles=spheres,
        safety_margin=draw(st.floats(0.0, 0.05)),
        integrator=draw(st.sampled_from(["rosenbrock", "dopri5"])),
        gain=draw(st.floats(0.5, 5.0)),
        alpha=draw(st.sampled_from([1.0, 0.3, 3.0])),
        max_steps=draw(st.sampled_from([20000, 20000, 20000, 300])),
    )
    return Case(solver, inside(robot, draw(fractions)), np.array(targets))


def check(solver: rnnik.Solver, target: np.ndarray, q: np.ndarray, status: str, position_error: float,
          min_clearance: float, clearances: np.ndarray | None) -> None:
    robot = solver.robot
    assert np.all(robot.lower <= q) and np.all(q <= robot.upper), (q, robot.lower, robot.upper)
    error = float(np.linalg.norm(robot.fk(q) - target))
    assert abs(error - position_error) <= 1e-12, (error, position_error)
    recomputed = solver.clearances(q)
    # Exact below the culling distance (margin + 0.05 m); a far pair reports a bound, never above
    # the truth and itself beyond the culling distance.
    cull = solver.safety_margin + 0.05
    if clearances is not None:
        near = recomputed <= cull
        np.testing.assert_allclose(clearances[near], recomputed[near], rtol=0, atol=1e-12)
        assert np.all(clearances[~near] <= recomputed[~near] + 1e-12) and np.all(clearances[~near] > cull)
    smallest = float(recomputed.min()) if recomputed.size else float("inf")
    if smallest <= cull:
        assert smallest == min_clearance or abs(smallest - min_clearance) <= 1e-12, (smallest, min_clearance)
    else:
        assert cull < min_clearance <= smallest + 1e-12, (smallest, min_clearance)
    if status == "converged":
        assert error <= solver.position_tol, f"converged with flange error {error:e}"
        assert smallest >= solver.safety_margin - 1e-9, f"converged with clearance {smallest} < margin"


@PROPERTY_SETTINGS
@given(cases())
def test_solves_claim_only_what_holds_and_rerun_bit_identically(case: Case) -> None:
    solver = case.solver
    for target in case.targets:
        solution = solver.solve(target, case.q0)
        assert solution.status in rnnik.STATUSES
        check(solver, target, solution.q, solution.status, solution.position_error, solution.min_clearance,
              solution.clearances)
        again = solver.solve(target, case.q0)
        assert again.q.tobytes() == solution.q.tobytes() and again.status == solution.status
        assert again.steps == solution.steps and again.rhs_evals == solution.rhs_evals
    batch = solver.solve_many(case.targets, case.q0, threads=2)
    singles = [solver.solve(t, case.q0) for t in case.targets]
    assert [s.q.tobytes() for s in batch] == [s.q.tobytes() for s in singles]


@PROPERTY_SETTINGS
@given(cases(), st.floats(0.05, 0.5))
def test_tracks_hold_limits_speeds_and_claims(case: Case, dt: float) -> None:
    solver = case.solver
    path = solver.track(case.targets, case.q0, dt=dt)
    steps = np.abs(np.diff(np.vstack([case.q0, path.q]), axis=0))
    assert np.all(steps <= solver.robot.velocity_limits * dt * (1 + 1e-12) + 1e-15)
    for k, target in enumerate(case.targets):
        check(solver, target, path.q[k], path.status[k], path.position_error[k], path.min_clearance[k],
              path.clearances[k])
    # Without per-pair results: the same path and statuses, no (N, m) arrays.
    lean = rnnik.Solver(
        solver.robot, obstacles=solver.obstacles, safety_margin=solver.safety_margin,
        integrator=solver.integrator, gain=solver.gain, alpha=solver.alpha, max_steps=solver.max_steps,
        pair_clearances=False,
    )
    lean_path = lean.track(case.targets, case.q0, dt=dt)
    assert lean_path.q.tobytes() == path.q.tobytes() and lean_path.status == path.status
    assert lean_path.clearances.shape == (len(case.targets), 0)
    assert lean_path.min_clearance.tobytes() == path.min_clearance.tobytes()
