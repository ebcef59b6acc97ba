"""Package faces whose public names are imported on first use (PEP 562).

A lazy face names its public objects once, as the ``from ... import`` statements of a
top-level ``if TYPE_CHECKING:`` block in its ``__init__.py``. Type checkers read that block;
at run time it never runs, and :func:`attach` reads it (with :mod:`ast`) to import a name's
module when the name is first used. :mod:`landvar.sources` reads the same block with
:func:`lazy_names`, so that ``from <package> import <name>`` adds only the module that defines
``<name>`` to a command's import closure, and a change to any other module of the package does
not rerun that command.

Only the standard library is used: :mod:`landvar.sources` runs this while Snakemake parses
the workflow.
"""

from __future__ import annotations

import ast
import importlib
import sys
from collections.abc import Callable
from pathlib import Path


def is_type_checking(test: ast.expr) -> bool:
    """Whether an ``if`` test is ``TYPE_CHECKING`` (bare or as ``typing.TYPE_CHECKING``)."""
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def lazy_names(source: bytes | str, package: str) -> dict[str, tuple[str, str]]:
    """Public name -> (module, attribute) of the imports of the top-level ``if
    TYPE_CHECKING:`` blocks of a package's ``__init__`` source (empty for an eager package).

    Relative imports are resolved against ``package``; ``import x`` statements and star
    imports in the block are refused, since they name no attribute to look up.
    """
    out: dict[str, tuple[str, str]] = {}
    for node in ast.parse(source).body:
        if not (isinstance(node, ast.If) and is_type_checking(node.test)):
            continue
        for stmt in node.body:
            if not isinstance(stmt, ast.ImportFrom) or any(a.name == "*" for a in stmt.names):
                raise ValueError(f"{package}: a lazy face lists 'from module import name' only")
            if stmt.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - stmt.level + 1])
                module = f"{base}.{stmt.module}" if stmt.module else base
            else:
                module = stmt.module or ""
            for alias in stmt.names:
                out[alias.asname or alias.name] = (module, alias.name)
    return out


def attach(
    package: str, init_file: str
) -> tuple[Callable[[str], object], Callable[[], list[str]], list[str]]:
    """``__getattr__``, ``__dir__`` and ``__all__`` of a lazy package face.

    Usage, in the package's ``__init__.py`` after its ``if TYPE_CHECKING:`` block::

        __getattr__, __dir__, __all__ = attach(__name__, __file__)

    A name is imported from its module on first use and then cached in the package's
    namespace, so later lookups are plain attribute reads.
    """
    names = lazy_names(Path(init_file).read_bytes(), package)

    def __getattr__(name: str) -> object:
        target = names.get(name)
        if target is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(target[0]), target[1])
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted({*vars(sys.modules[package]), *names})

    return __getattr__, __dir__, sorted(names)
