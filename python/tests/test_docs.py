"""The examples in the package docstrings run, and every public name is documented."""

from __future__ import annotations

import doctest
import inspect

import rnnik
from rnnik import cli, metrics, scenarios


def test_package_docstring_example_runs() -> None:
    result = doctest.testmod(rnnik, verbose=False)
    assert result.attempted >= 5 and result.failed == 0


def test_public_api_is_documented() -> None:
    missing = []
    for module in (rnnik, scenarios, metrics, cli):
        for name in getattr(module, "__all__", []):
            obj = getattr(module, name)
            if (inspect.isclass(obj) or callable(obj)) and not (obj.__doc__ or "").strip():
                missing.append(f"{module.__name__}.{name}")
            if inspect.isclass(obj) and obj.__module__ == "rnnik":
                for attr, member in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    if not (getattr(member, "__doc__", None) or "").strip():
                        missing.append(f"{name}.{attr}")
    assert missing == []
    # Units and shapes are part of the docs.
    assert "(N, 3)" in rnnik.Solver.track.__doc__ and " m" in rnnik.Solver.track.__doc__
    assert "rad" in rnnik.Robot.fk.__doc__
