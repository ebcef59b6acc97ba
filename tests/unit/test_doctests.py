"""Every docstring example in the package runs and prints what it says."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import landvar


def _modules() -> list[str]:
    names = ["landvar"]
    for info in pkgutil.walk_packages(landvar.__path__, prefix="landvar."):
        if not info.name.endswith(".__main__"):  # importing it runs the command line
            names.append(info.name)
    return sorted(names)


def _with_examples() -> list[str]:
    finder = doctest.DocTestFinder()
    out = []
    for name in _modules():
        module = importlib.import_module(name)
        if any(t.examples for t in finder.find(module, module=module)):
            out.append(name)
    return out


MODULES = _with_examples()


def test_the_package_has_examples():
    # the routing, LEM and OCN packages document their entry points by example
    assert {"landvar.routing", "landvar.lem", "landvar.ocn"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"
