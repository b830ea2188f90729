"""The stubs and the viewer follow the binding's one list of diagnostics."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import rnnik
from rnnik import _rnnik, _stubgen, viewer

STUBS = Path(__file__).resolve().parents[1] / "rnnik" / "_rnnik.pyi"


def test_committed_stubs_match_the_binding() -> None:
    # Fails when a diagnostic is added, removed or reworded in the core without regenerating.
    assert _stubgen.main(["--check", "--stubs", str(STUBS)]) == 0, "run `python -m rnnik._stubgen`"


@pytest.mark.parametrize("committed, drifted", [
    # A generated diagnostic, and a hand-written method whose docstring the generator copies.
    ('"""Distance from the tool to the target position, m."""', '"""Distance to the target, mm."""'),
    ('"""Flange position in the world frame.', '"""Flange position in the base frame.'),
])
def test_check_reports_a_drifted_docstring(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                           committed: str, drifted: str) -> None:
    stubs = tmp_path / "_rnnik.pyi"
    text = STUBS.read_text(encoding="utf-8")
    assert text.count(committed) == 1
    stubs.write_text(text.replace(committed, drifted), encoding="utf-8")
    assert _stubgen.main(["--check", "--stubs", str(stubs)]) == 1
    assert drifted in capsys.readouterr().out
    assert _stubgen.main(["--stubs", str(stubs)]) == 0
    assert stubs.read_text(encoding="utf-8") == text


def test_a_missing_diagnostic_is_written_back(tmp_path: Path) -> None:
    stubs = tmp_path / "_rnnik.pyi"
    text = STUBS.read_text(encoding="utf-8")
    start = text.index("    @property\n    def complementarity(self) -> float:")
    end = text.index("    @property", start + 1)
    stubs.write_text(text[:start] + text[end:], encoding="utf-8")
    assert _stubgen.main(["--check", "--stubs", str(stubs)]) == 1
    assert _stubgen.main(["--stubs", str(stubs)]) == 0
    assert stubs.read_text(encoding="utf-8") == text


def test_every_diagnostic_is_a_getter_and_a_column() -> None:
    robot = rnnik.Robot.pa10()
    solver = rnnik.Solver(robot)
    q0 = np.full(robot.dof, 0.3)
    target = np.asarray(robot.fk(q0)) + np.array([0.02, 0.0, 0.0])
    solution = solver.solve(target, q0)
    trajectory = solver.track(np.array([target, target]), q0)
    scalar_types = {"bool": bool, "int": int, "float": float, "str": str}
    column_types = {"bool": np.bool_, "int": np.int64, "float": np.float64}
    assert len({name for name, *_ in _rnnik.DIAGNOSTIC_FIELDS}) == len(_rnnik.DIAGNOSTIC_FIELDS)
    for name, kind, unit, doc in _rnnik.DIAGNOSTIC_FIELDS:
        assert unit in ("", "m", "rad", "s"), name
        assert getattr(_rnnik.Solution, name).__doc__ == doc, name
        assert getattr(_rnnik.Trajectory, name).__doc__.startswith(doc), name
        value = getattr(solution, name)
        assert type(value) is scalar_types[kind], (name, value)
        column = getattr(trajectory, name)
        assert len(column) == len(trajectory), name
        if kind == "str":
            assert all(type(v) is str for v in column), name
        else:
            assert column.dtype == column_types[kind], name


def test_solution_and_trajectory_agree_field_by_field() -> None:
    robot = rnnik.Robot.pa10()
    solver = rnnik.Solver(robot)
    q0 = np.full(robot.dof, 0.3)
    target = np.asarray(robot.fk(q0)) + np.array([0.0, 0.03, 0.0])
    trajectory = solver.track(np.array([target]), q0)
    solution = solver.solve(target, q0)
    for name, kind, _unit, _doc in _rnnik.DIAGNOSTIC_FIELDS:
        if name == "solve_time":
            continue
        one, row = getattr(solution, name), getattr(trajectory, name)[0]
        if kind == "float" and math.isnan(one):
            assert math.isnan(row), name
        else:
            assert one == row, name


def test_viewer_fields_are_diagnostics() -> None:
    kinds = {name: kind for name, kind, _unit, _doc in _rnnik.DIAGNOSTIC_FIELDS}
    for name in viewer.OPTIONAL_FIELDS:
        assert name in kinds, f"viewer.OPTIONAL_FIELDS names {name!r}, not a diagnostic"
    assert {n for n in viewer.OPTIONAL_FIELDS if kinds[n] == "str"} == {"swept_status", "stop_reason"}


def test_constructor_defaults_are_the_cores() -> None:
    # The signature's literals (and so the stubs, which stubtest holds to them) against the
    # core's SolverSettings::default().
    import inspect

    parameters = inspect.signature(rnnik.Solver).parameters
    defaults = rnnik.Solver._DEFAULTS
    assert len(defaults) == 17
    for name, value in defaults.items():
        shown = parameters[name].default
        assert type(shown) is type(value) and shown == value, (name, shown, value)


def _stub_literal(alias: str) -> tuple[str, ...]:
    """The values of the ``Literal`` alias ``alias`` of the committed stubs."""
    for node in ast.parse(STUBS.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", None) == alias:
            assert isinstance(node.value, ast.Subscript)
            return tuple(ast.literal_eval(node.value.slice))
    raise AssertionError(f"the stubs have no alias {alias}")


def test_the_status_and_stop_reason_docs_name_every_value() -> None:
    docs = {name: doc for name, _kind, _unit, doc in _rnnik.DIAGNOSTIC_FIELDS}
    assert _stub_literal("_Status") == _rnnik.STATUSES
    for field, alias in (("status", "_Status"), ("stop_reason", "_StopReason")):
        named = tuple(value for value in _stub_literal(alias) if f'`"{value}"`' in docs[field])
        assert named == _stub_literal(alias), f"{field}'s doc lacks {set(_stub_literal(alias)) - set(named)}"
