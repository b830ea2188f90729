"""Bad input raises the named exception with a message that names the argument; nothing crashes."""

from __future__ import annotations

import numpy as np
import pytest

import rnnik
from conftest import CIRCLE_Q0, run_python

NAN, INF = float("nan"), float("inf")


def test_hierarchy() -> None:
    for cls in (rnnik.InputError, rnnik.SettingsError, rnnik.ModelError):
        assert issubclass(cls, rnnik.RnnikError) and issubclass(cls, ValueError)
    assert issubclass(rnnik.UrdfError, rnnik.ModelError)
    assert issubclass(rnnik.RnnikError, Exception) and not issubclass(rnnik.RnnikError, ValueError)
    assert rnnik.RnnikError.__module__ == "rnnik"


@pytest.fixture(scope="module")
def solver() -> rnnik.Solver:
    return rnnik.Solver(rnnik.Robot.pa10(), obstacles=[rnnik.Sphere((0.6, 0.0, 0.5), 0.1)])


ROBOT_CASES = [
    ("fk", np.zeros(6), r"`q` has length 6, expected 7"),
    ("fk", np.zeros((2, 6)), r"`q` must have shape \(7,\) or \(N, 7\), got shape \(2, 6\)"),
    ("fk", np.zeros((1, 2, 7)), r"`q` must have shape"),
    ("fk", 0.0, r"`q` must have shape .* got shape \(\)"),
    ("fk", [0, 0, NAN, 0, 0, 0, 0], r"`q` has a non-finite value NaN at index 2"),
    ("fk", [0, 0, 0, 0, 0, 0, INF], r"`q` has a non-finite value inf at index 6"),
    ("fk", ["a"] * 7, r"`q` must be an array of real numbers"),
    ("fk", [1j] * 7, r"`q` must be an array of real numbers"),
    ("fk", [[0] * 7, [0] * 6], r"`q` must be an array of real numbers"),
    ("fk", None, r"`q`"),
    ("fk_pose", np.zeros(8), r"`q` has length 8, expected 7"),
    ("jacobian", np.full(7, NAN), r"`q` has a non-finite value"),
    ("link_segments", np.zeros(3), r"`q` has length 3, expected 7"),
]


@pytest.mark.parametrize("method, value, message", ROBOT_CASES)
def test_robot_bad_configurations(method: str, value, message: str) -> None:
    robot = rnnik.Robot.pa10()
    with pytest.raises(rnnik.InputError, match=message):
        getattr(robot, method)(value)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(center=(0, 0), radius=0.1), r"`center` has length 2, expected 3"),
        (dict(center=(0, 0, NAN), radius=0.1), r"`center` has a non-finite value"),
        (dict(center=(0, 0, 0), radius=-0.1), r"`radius` = -0.1 is invalid: must be finite and >= 0"),
        (dict(center=(0, 0, 0), radius=NAN), r"`radius` = NaN is invalid"),
        (dict(center=(0, 0, 0), radius=INF), r"`radius` = inf is invalid"),
    ],
)
def test_sphere_bad_input(kwargs, message: str) -> None:
    with pytest.raises(rnnik.InputError, match=message):
        rnnik.Sphere(**kwargs)


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        (dict(safety_margin=-0.01), rnnik.SettingsError, r"`safety_margin` = -0.01 is invalid"),
        (dict(safety_margin=NAN), rnnik.SettingsError, r"`safety_margin`"),
        (dict(integrator="rk4"), rnnik.SettingsError, r"unknown integrator `rk4` \(known: dopri5, rosenbrock\)"),
        (dict(gain=0.0), rnnik.SettingsError, r"`gain` = 0 is invalid"),
        (dict(alpha=-1.0), rnnik.SettingsError, r"`alpha`"),
        (dict(tol=0.0), rnnik.SettingsError, r"`tol`"),
        (dict(position_tol=INF), rnnik.SettingsError, r"`position_tol`"),
        (dict(max_steps=0), rnnik.SettingsError, r"`max_steps` = 0 is invalid: must be >= 1"),
        (dict(max_steps=-5), rnnik.SettingsError, r"`max_steps` = -5 is invalid"),
        (dict(max_rhs_evals=0), rnnik.SettingsError, r"`max_rhs_evals`"),
        (dict(link_radius=-0.02), rnnik.ModelError, r"link radius of `upper_arm` must be finite and >= 0"),
        (dict(link_radius=NAN), rnnik.ModelError, r"link radius"),
        (dict(obstacles=[1.0]), rnnik.InputError, r"`obstacles` is invalid: item 0 has type float"),
        # 0 restarts is valid, so the bound is >= 0 (it said >= 1).
        (dict(restarts=-1), rnnik.SettingsError, r"`restarts` = -1 is invalid: must be >= 0"),
        (dict(restarts=-(2**70)), rnnik.SettingsError, r"`restarts` = -1180591620717411303424 is invalid: must be >= 0"),
        # NaN raised InputError, a negative weight SettingsError: both are the setting's range now.
        (dict(orientation_weights=(NAN, 1.0, 1.0)), rnnik.SettingsError, r"`orientation_weights` = NaN is invalid: every weight"),
        (dict(orientation_weights=(1.0, INF, 1.0)), rnnik.SettingsError, r"`orientation_weights` = inf is invalid: every weight"),
        (dict(orientation_weights=(1.0, -1.0, 1.0)), rnnik.SettingsError, r"`orientation_weights` = -1 is invalid: every weight"),
    ],
)
def test_solver_bad_settings(kwargs, error, message: str) -> None:
    with pytest.raises(error, match=message):
        rnnik.Solver(rnnik.Robot.pa10(), **kwargs)


def test_solver_obstacles_must_be_iterable() -> None:
    with pytest.raises(rnnik.InputError, match=r"`obstacles` is invalid: expected an iterable"):
        rnnik.Solver(rnnik.Robot.pa10(), obstacles=3)  # type: ignore[arg-type]
    with pytest.raises(rnnik.InputError, match=r"`robot` must be an rnnik.Robot, got str"):
        rnnik.Solver("pa10")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(max_steps=2**64), r"setting `max_steps` = 18446744073709551616 is invalid: must be <= 18446744073709551615"),
        (dict(max_rhs_evals=2**70), r"setting `max_rhs_evals` = 1180591620717411303424 is invalid"),
        (dict(max_steps=-(2**70)), r"setting `max_steps` = -1180591620717411303424 is invalid: must be >= 1"),
        (dict(max_steps=1.5), r"`max_steps` must be an int, got float"),
        (dict(max_steps="5"), r"`max_steps` must be an int, got str"),
        (dict(max_rhs_evals=True), r"`max_rhs_evals` must be an int, got bool"),
        (dict(safety_margin="a"), r"`safety_margin` must be a real number, got str"),
        (dict(link_radius=None), r"`link_radius` must be a real number, got NoneType"),
        (dict(integrator=3), r"`integrator` must be a str, got int"),
        (dict(gain="x"), r"`gain` must be a real number, got str"),
        (dict(alpha=[1.0]), r"`alpha` must be a real number, got list"),
        (dict(tol=None), r"`tol` must be a real number, got NoneType"),
        (dict(position_tol="1e-9"), r"`position_tol` must be a real number, got str"),
        (dict(pair_clearances="yes"), r"`pair_clearances` must be a bool, got str"),
    ],
)
def test_solver_settings_of_the_wrong_type_or_size_name_the_argument(kwargs, message: str) -> None:
    with pytest.raises(rnnik.SettingsError, match=message):
        rnnik.Solver(rnnik.Robot.pa10(), **kwargs)


def test_integer_settings_accept_numpy_integers_and_the_largest_count() -> None:
    solver = rnnik.Solver(rnnik.Robot.pa10(), max_steps=np.int64(500), max_rhs_evals=2**64 - 1)
    assert (solver.max_steps, solver.max_rhs_evals) == (500, 2**64 - 1)


@pytest.mark.parametrize(
    "threads, message",
    [
        (0, r"setting `threads` = 0 is invalid: must be >= 1"),
        (-2, r"setting `threads` = -2 is invalid: must be >= 1"),
        (1025, r"setting `threads` = 1025 is invalid: must be <= 1024"),
        (10**6, r"setting `threads` = 1000000 is invalid: must be <= 1024"),
        (2**63, r"setting `threads` = 9223372036854775808 is invalid: must be <= 1024"),
        (2**64, r"setting `threads` = 18446744073709551616 is invalid"),
        (1.5, r"`threads` must be an int, got float"),
        ("2", r"`threads` must be an int, got str"),
    ],
)
def test_threads_out_of_range_or_of_the_wrong_type_is_a_settings_error(solver: rnnik.Solver, threads, message: str) -> None:
    with pytest.raises(rnnik.SettingsError, match=message):
        solver.solve_many(np.zeros((3, 3)), CIRCLE_Q0, threads=threads)


def test_the_thread_cap_itself_is_allowed_and_quick(solver: rnnik.Solver) -> None:
    """1024 threads for three targets starts three workers, not 1024: the same results at once."""
    import time

    targets = np.array([[0.5, 0.0, 0.5], [0.4, 0.1, 0.6], [0.3, -0.2, 0.7]])
    started = time.perf_counter()
    many = solver.solve_many(targets, CIRCLE_Q0, threads=1024)
    assert time.perf_counter() - started < 5.0
    one = solver.solve_many(targets, CIRCLE_Q0, threads=1)
    assert [s.q.tobytes() for s in many] == [s.q.tobytes() for s in one]


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: rnnik.Robot.from_urdf(5, "flange"), r"`path` must be a str or os.PathLike, got int"),  # type: ignore[arg-type]
        (lambda: rnnik.Robot.from_urdf("robot.urdf", 5), r"`tip_link` must be a str, got int"),  # type: ignore[arg-type]
        (lambda: rnnik.Robot.from_urdf_string(5, "flange"), r"`xml` must be a str, got int"),  # type: ignore[arg-type]
        (lambda: rnnik.Robot.from_urdf_string(rnnik.PA10_URDF, "flange", 5), r"`base_link` must be a str, got int"),  # type: ignore[arg-type]
        (lambda: rnnik.Robot.pa10().with_link_radius("a"), r"`radius` must be a real number, got str"),  # type: ignore[arg-type]
        (lambda: rnnik.Robot.pa10().with_link_radius(0.1, link=5), r"`link` must be a str, got int"),  # type: ignore[arg-type]
    ],
)
def test_robot_arguments_of_the_wrong_type_name_the_argument(call, message: str) -> None:
    with pytest.raises(rnnik.InputError, match=message):
        call()


Q_OUT = CIRCLE_Q0.copy()
Q_OUT[1] = 2.0  # joint2's limit is 91 deg = 1.588 rad


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda s: s.solve([0.5, 0.0], CIRCLE_Q0), r"`target` must have shape \(3,\) or \(4, 4\), got shape \(2,\)"),
        (lambda s: s.solve([[0.5, 0.0, 0.5]], CIRCLE_Q0), r"`target` must have shape \(3,\) or \(4, 4\)"),
        (lambda s: s.solve(np.diag([1.0, -1.0, 1.0, 1.0]), CIRCLE_Q0), r"`target`: rotation block has determinant -1"),
        (lambda s: s.solve(-np.eye(4), CIRCLE_Q0), r"`target`: last row is"),
        (lambda s: s.solve(np.eye(4) + 1e-3, CIRCLE_Q0), r"`target`: last row is"),
        (lambda s: s.solve(np.diag([1.0, 1.1, 1.0, 1.0]), CIRCLE_Q0), r"`target`: rotation block is not orthonormal"),
        (lambda s: s.track(np.stack([np.eye(4), np.diag([1.0, -1.0, 1.0, 1.0])]), CIRCLE_Q0),
         r"`waypoints`\[1\]: rotation block has determinant -1"),
        (lambda s: s.solve([0.5, NAN, 0.5], CIRCLE_Q0), r"`target` has a non-finite value NaN at index 1"),
        (lambda s: s.solve([0.5, 0.0, 0.5], CIRCLE_Q0[:6]), r"`q0` has length 6, expected 7"),
        (lambda s: s.solve([0.5, 0.0, 0.5], np.full(7, INF)), r"`q0` has a non-finite value inf"),
        (lambda s: s.solve([0.5, 0.0, 0.5], Q_OUT), r"`q0`\[1\] \(joint `joint2`\) = 2 lies outside its limits"),
        (lambda s: s.track(np.zeros((4, 2)), CIRCLE_Q0), r"`waypoints` must have shape \(N, 3\) or \(N, 4, 4\), got shape \(4, 2\)"),
        (lambda s: s.track([0.5, 0.0, 0.5], CIRCLE_Q0), r"`waypoints` must have shape \(N, 3\) or \(N, 4, 4\), got shape \(3,\)"),
        (lambda s: s.track([[0.5, 0.0, INF]], CIRCLE_Q0), r"`waypoints` has a non-finite value inf at index 2"),
        (lambda s: s.track([[0.5, 0.0, 0.5]], CIRCLE_Q0, dt=0.0), r"`dt` = 0 is invalid: must be finite and > 0"),
        (lambda s: s.track([[0.5, 0.0, 0.5]], CIRCLE_Q0, dt=-0.1), r"`dt` = -0.1 is invalid"),
        (lambda s: s.track([[0.5, 0.0, 0.5]], CIRCLE_Q0, dt=NAN), r"`dt` = NaN is invalid"),
        (lambda s: s.track([[0.5, 0.0, 0.5]], CIRCLE_Q0, dt=INF), r"`dt` = inf is invalid"),
        (lambda s: s.track([[0.5, 0.0, 0.5]], Q_OUT, dt=0.1), r"`q0`\[1\] \(joint `joint2`\)"),
        (lambda s: s.solve_many(np.zeros((3, 2)), CIRCLE_Q0), r"`targets` must have shape \(N, 3\) or \(N, 4, 4\)"),
        (lambda s: s.solve_many(np.zeros((3, 3)), np.zeros((2, 7))), r"`q0s` must have shape \(7,\) or \(3, 7\)"),
        (lambda s: s.solve_many(np.zeros((3, 3)), np.zeros(6)), r"`q0s` has length 6, expected 7"),
        # The row as well as the joint: row 1, joint 1 (`q0s`[1] alone named only the joint).
        (lambda s: s.solve_many(np.zeros((2, 3)), np.stack([CIRCLE_Q0, Q_OUT])), r"`q0s`\[1, 1\] \(row 1, joint `joint2`\)"),
        (lambda s: s.check_batch(np.zeros((3, 3)), np.stack([CIRCLE_Q0, CIRCLE_Q0, Q_OUT])), r"`q0s`\[2, 1\] \(row 2, joint `joint2`\)"),
        (lambda s: s.certify_path(np.stack([CIRCLE_Q0, Q_OUT])), r"`qs`\[1, 1\] \(row 1, joint `joint2`\)"),
        (lambda s: s.clearances(np.zeros(5)), r"`q` has length 5, expected 7"),
        # (7,) was refused after a message that offered it.
        (lambda s: s.certify_path(CIRCLE_Q0), r"`qs` must have shape \(N, 7\), got shape \(7,\)$"),
        (lambda s: s.certify_path(np.zeros((2, 6))), r"`qs` must have shape \(N, 7\), got shape \(2, 6\)$"),
        (lambda s: s.certify_path(np.zeros(6)), r"`qs` must have shape \(N, 7\), got shape \(6,\)$"),
    ],
)
def test_solve_bad_input(solver: rnnik.Solver, call, message: str) -> None:
    with pytest.raises(rnnik.InputError, match=message):
        call(solver)


MINIMAL_URDF = """
<robot name="two">
  <link name="base"/><link name="a"/><link name="b"/>
  <joint name="j1" type="{kind}">
    <parent link="base"/><child link="a"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    {limit}
  </joint>
  <joint name="j2" type="revolute">
    <parent link="a"/><child link="b"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
"""
LIMIT = '<limit lower="-1" upper="1" velocity="1" effort="1"/>'


def test_minimal_urdf_loads() -> None:
    robot = rnnik.Robot.from_urdf_string(MINIMAL_URDF.format(kind="revolute", limit=LIMIT), tip_link="b")
    assert robot.dof == 2 and robot.name == "two" and robot.joint_names == ["j1", "j2"]
    np.testing.assert_allclose(robot.fk([0, 0]), [0, 0, 0.6])
    prismatic = rnnik.Robot.from_urdf_string(MINIMAL_URDF.format(kind="prismatic", limit=LIMIT), tip_link="b")
    assert prismatic.joint_kinds == ["prismatic", "revolute"]
    np.testing.assert_allclose(prismatic.fk([0.2, 0]), [0, 0, 0.8])


@pytest.mark.parametrize(
    "xml, kwargs, message",
    [
        ("<robot name='x'><link name='a'>", dict(tip_link="a"), r"malformed URDF"),
        ("not xml at all", dict(tip_link="a"), r"malformed URDF"),
        ("", dict(tip_link="a"), r"malformed URDF"),
        (MINIMAL_URDF.format(kind="revolute", limit=LIMIT), dict(tip_link="hand"), r"unknown link `hand` \(the URDF has: base, a, b\)"),
        (MINIMAL_URDF.format(kind="revolute", limit=LIMIT), dict(tip_link="b", base_link="nope"), r"unknown link `nope`"),
        (MINIMAL_URDF.format(kind="revolute", limit=LIMIT), dict(tip_link="a", base_link="b"), r"tip link `a` is not below base link `b`"),
        (MINIMAL_URDF.format(kind="floating", limit=""), dict(tip_link="b"), r"unsupported type `floating`"),
        (MINIMAL_URDF.format(kind="revolute", limit=""), dict(tip_link="b"), r"joint `j1` of type `revolute` needs a <limit>"),
        (MINIMAL_URDF.format(kind="revolute", limit='<limit lower="1" upper="-1" velocity="1" effort="1"/>'),
         dict(tip_link="b"), r"joint `j1` has invalid limits"),
        (MINIMAL_URDF.format(kind="fixed", limit="").replace('type="revolute"', 'type="fixed"'), dict(tip_link="b"),
         r"has no movable joint"),
    ],
)
def test_bad_urdf(xml: str, kwargs, message: str) -> None:
    with pytest.raises(rnnik.UrdfError, match=message):
        rnnik.Robot.from_urdf_string(xml, **kwargs)


def test_urdf_value_errors_name_the_element_joint_attribute_and_line() -> None:
    bad_lower = MINIMAL_URDF.format(kind="revolute", limit='<limit lower="-1.0x" upper="1" velocity="1" effort="1"/>')
    with pytest.raises(rnnik.UrdfError) as caught:
        rnnik.Robot.from_urdf_string(bad_lower, tip_link="b")
    assert str(caught.value) == 'URDF line 6: <limit> of joint `j1` has lower="-1.0x", which is not a number'
    short_xyz = MINIMAL_URDF.format(kind="revolute", limit=LIMIT).replace('xyz="0 0 0.5"', 'xyz="0 0.5"')
    with pytest.raises(rnnik.UrdfError, match=r'line 9: <origin> of joint `j2` has xyz="0 0.5", which is not 3 numbers'):
        rnnik.Robot.from_urdf_string(short_xyz, tip_link="b")
    with pytest.raises(rnnik.UrdfError, match=r"not well-formed XML: .* at 2:\d+"):
        rnnik.Robot.from_urdf_string("<robot name='x'>\n<link name='a'></robot>", tip_link="a")


def test_an_explicit_zero_limit_and_an_isolated_tip_say_what_they_are() -> None:
    zero = MINIMAL_URDF.format(kind="revolute", limit='<limit lower="0" upper="0" velocity="0" effort="0"/>')
    with pytest.raises(rnnik.UrdfError, match=r"joint `j1` of type `revolute` has an explicit <limit> with lower = upper = 0 \(line 6\)"):
        rnnik.Robot.from_urdf_string(zero, tip_link="b")
    island = MINIMAL_URDF.format(kind="revolute", limit=LIMIT).replace('<link name="b"/>', '<link name="b"/><link name="island"/>')
    with pytest.raises(rnnik.UrdfError, match=r"tip link `island` is connected to no joint \(an isolated link\)"):
        rnnik.Robot.from_urdf_string(island, tip_link="island")
    with pytest.raises(rnnik.UrdfError, match=r"tip link `base` is the root of the URDF tree"):
        rnnik.Robot.from_urdf_string(island, tip_link="base")


def test_missing_urdf_file(tmp_path) -> None:
    with pytest.raises(rnnik.UrdfError, match=r"cannot read URDF file"):
        rnnik.Robot.from_urdf(tmp_path / "missing.urdf", tip_link="flange")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot")
    with pytest.raises(rnnik.UrdfError, match=r"bad.urdf"):
        rnnik.Robot.from_urdf(bad, tip_link="flange")


def test_with_link_radius_bad() -> None:
    for radius in (-1.0, NAN, INF):
        with pytest.raises(rnnik.ModelError, match="link radius"):
            rnnik.Robot.pa10().with_link_radius(radius)


def test_crash_prone_inputs_in_a_subprocess() -> None:
    """Inputs that could overflow a stack, divide by zero or poison the cache: each must come back
    as an exception or a status, and the interpreter must live to print OK."""
    result = run_python(
        """
        import pickle
        import numpy as np
        import rnnik

        robot = rnnik.Robot.pa10()
        q0 = np.radians([10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0])
        solver = rnnik.Solver(robot, obstacles=[rnnik.Sphere((0.6, 0.0, 0.5), 0.1)])

        def expect(error, f):
            try:
                f()
            except error:
                return
            raise AssertionError(f"{f} did not raise {error}")

        # A deeply nested document (the XML reader recurses per level).
        expect(rnnik.UrdfError, lambda: rnnik.Robot.from_urdf_string("<robot>" + "<a>" * 200000, tip_link="a"))
        expect(rnnik.UrdfError, lambda: rnnik.Robot.from_urdf_string("\\x00" * 1000, tip_link="a"))
        # Extreme but finite targets and starts: a status, not a crash.
        for target in ([1e6, 0.0, 0.0], [0.0, 0.0, 0.0], [0.6, 0.0, 0.5], [1e-300, -1e-300, 0.0]):
            sol = solver.solve(target, q0)
            assert sol.status in rnnik.STATUSES, sol
        # Beyond the 1e6 m coordinate bound a target is refused, not solved to an infinite error.
        expect(rnnik.InputError, lambda: solver.solve([1e300, 0.0, 0.0], q0))
        assert solver.solve([0.5, 0.0, 0.5], robot.lower).status in rnnik.STATUSES
        assert solver.solve([0.5, 0.0, 0.5], robot.upper).status in rnnik.STATUSES
        # Zero-radius sphere on the arm's axis, zero margin, a link inside the obstacle at the start.
        on_axis = rnnik.Solver(robot, obstacles=[rnnik.Sphere((0.0, 0.0, 0.5), 0.0)], safety_margin=0.0)
        assert on_axis.solve([0.5, 0.0, 0.5], np.zeros(7)).status in rnnik.STATUSES
        inside = rnnik.Solver(robot, obstacles=[rnnik.Sphere((0.0, 0.0, 0.6), 0.2)])
        sol = inside.solve([0.5, 0.0, 0.5], np.zeros(7))
        assert sol.status in rnnik.STATUSES and np.isfinite(sol.q).all()
        # Huge and odd dtypes.
        expect(rnnik.InputError, lambda: robot.fk(np.zeros(10**6)))
        expect(rnnik.InputError, lambda: robot.fk(np.array([object()] * 7)))
        expect(rnnik.InputError, lambda: robot.fk(np.zeros(7, dtype="datetime64[s]")))
        assert robot.fk(np.zeros(7, dtype=bool)).shape == (3,)
        assert robot.fk(np.zeros(7, dtype=np.float32)).shape == (3,)
        # Corrupt pickled states: truncated, foreign or mislabelled bytes.
        good = robot.__reduce__()[1][0]
        for blob in [b"", b"rnnik", good[:-3], good[:12], b"x" * 64, rnnik.Solution.__reduce__(sol)[1][0]]:
            expect(rnnik.InputError, lambda: rnnik.Robot._from_bytes(blob))
            expect(rnnik.InputError, lambda: rnnik.Trajectory._from_bytes(blob))
        expect(TypeError, lambda: rnnik.Robot._from_bytes(None))
        # The solver still works after all that.
        assert solver.solve([0.6, 0.2, 0.5], q0).converged
        print("OK")
        """
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().endswith("OK"), result.stdout


def test_restarts_zero_is_valid_and_the_certify_path_stack_of_one_row() -> None:
    solver = rnnik.Solver(rnnik.Robot.pa10(), restarts=0)
    assert solver.restarts == 0
    bounds, statuses = solver.certify_path(CIRCLE_Q0[None, :])
    assert len(bounds) == 0 and statuses == []


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(quat_wxyz=np.array([True, False, False, False])), "quat_wxyz"),
        (dict(quat_xyzw=[False, False, False, True]), "quat_xyzw"),
        (dict(rotation=np.eye(3, dtype=bool)), "rotation"),
    ],
)
def test_boolean_rotations_are_refused_naming_the_argument(kwargs, name: str) -> None:
    # They used to read as the identity rotation.
    with pytest.raises(rnnik.InputError, match=rf"`{name}` must be an array of real numbers: got an array of dtype bool"):
        rnnik.pose((0.5, 0.0, 0.5), **kwargs)
    # The same numbers as integers are a rotation.
    numbers = {key: np.asarray(value, dtype=int) for key, value in kwargs.items()}
    np.testing.assert_array_equal(rnnik.pose((0.5, 0.0, 0.5), **numbers)[:3, :3], np.eye(3))


SLIDER_URDF = """
<robot name="slider">
  <link name="base"/><link name="carriage"/><link name="tip"/>
  <joint name="rail" type="prismatic"><parent link="base"/><child link="carriage"/>
    <axis xyz="1 0 0"/><limit lower="-1e300" upper="1e300" velocity="1" effort="1"/></joint>
  <joint name="wrist" type="revolute"><parent link="carriage"/><child link="tip"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>
"""


def test_configurations_that_put_a_link_beyond_the_scale_are_refused() -> None:
    robot = rnnik.Robot.from_urdf_string(SLIDER_URDF, tip_link="tip").with_link_radius(0.01)
    solver = rnnik.Solver(robot, obstacles=[rnnik.Box((0.1, 0.1, 0.1)), rnnik.Sphere((0.0, 0.0, 0.0), 0.1)])
    assert np.all(np.isfinite(solver.clearances([1.0, 0.0])))
    # A box's clearance at 1e300 was a PanicException from parry, a sphere's a NaN.
    with pytest.raises(rnnik.InputError, match=r"`q` puts link `.*` at the coordinate 1e300, beyond \+-1e6 m"):
        solver.clearances([1e300, 0.0])
    with pytest.raises(rnnik.InputError, match=r"`q`\[1\] puts link `.*` at the coordinate -2e6"):
        solver.clearances([[0.5, 0.0], [-2e6, 0.0]])
