"""landvar.sources: the static import closure behind the rules' rerun triggers.

A synthetic package written in a temporary directory pins each import form the closure must
follow; the real package is checked for dynamic imports the closure cannot see. The workflow
tests check the closure against the modules each job really imported, and that changing any
module reruns exactly the rules that reach it (tests/workflow/test_rerun_triggers.py).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from landvar import sources

FILES = {
    "__init__.py": "",
    "__main__.py": "from landvar.cli import main\n",
    "cli.py": (
        "import importlib\n"
        "COMMANDS: dict[str, tuple[str, str]] = {\n"
        "    'go': ('go', 'help'), 'plot': ('plot_cmd', 'help'), 'pick': ('pick', 'help'),\n"
        "    'whole': ('whole', 'help'), 'alias': ('alias', 'help')}\n"
        "def main():\n"
        "    importlib.import_module('landvar.commands.go')\n"
    ),
    "commands/__init__.py": "",
    "commands/go.py": (
        "from __future__ import annotations\n"
        "def run(args):\n"
        "    from landvar import io\n"  # lazy: inside a function
        "    from ..num import solve\n"  # relative, two levels
        "    try:\n"
        "        import landvar.extra.deep\n"  # dotted, inside try
        "    except ImportError:\n"
        "        pass\n"
    ),
    "commands/plot_cmd.py": "from landvar.draw import style\n",  # namespace package
    "commands/pick.py": (
        "from typing import TYPE_CHECKING\n"
        "from landvar.face import A\n"  # a lazy face's name: its module alone
        "if TYPE_CHECKING:\n"
        "    import landvar.unused\n"  # never runs
        "else:\n"
        "    import landvar.extra\n"  # runs
    ),
    "commands/whole.py": "import landvar.face\n",  # bound: any name, as an attribute
    "commands/alias.py": "from landvar.face import Bee\n",
    "face/__init__.py": (
        "from typing import TYPE_CHECKING\n"
        "from landvar._lazy import attach\n"  # not a module of this synthetic package
        "if TYPE_CHECKING:\n"
        "    from landvar.face.a import A\n"
        "    from .b import B as Bee\n"
        "__getattr__, __dir__, __all__ = attach(__name__, __file__)\n"
    ),
    "face/a.py": "import landvar.grid\n",
    "face/b.py": "",
    "face/c.py": "",
    "io.py": "import os\nimport numpy as np\n",
    "num/__init__.py": "from .solver import solve\n",
    "num/solver.py": "from . import _kernels\n",
    "num/_kernels.py": "import math\n",
    "extra/__init__.py": "",
    "extra/deep.py": "",
    "draw/style.py": "from landvar.grid import Grid\n",  # draw/ has no __init__.py
    "grid.py": "class Grid: ...\n",
    "unused.py": "import landvar.io\n",
}


@pytest.fixture()
def package(tmp_path: Path) -> Path:
    root = tmp_path / "landvar"
    for name, text in FILES.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


def test_modules_of_the_package(package: Path) -> None:
    modules = sources.package_modules(package)
    assert modules["landvar"] == package / "__init__.py"
    assert modules["landvar.num"] == package / "num" / "__init__.py"
    assert modules["landvar.draw.style"] == package / "draw" / "style.py"
    assert "landvar.draw" not in modules  # namespace package: no code of its own


def test_closure_follows_every_import_form(package: Path) -> None:
    got = sources.command_closure("go", package)
    assert got == {
        "landvar",
        "landvar.__main__",
        "landvar.cli",
        "landvar.commands",
        "landvar.commands.go",
        "landvar.io",
        "landvar.num",
        "landvar.num.solver",
        "landvar.num._kernels",
        "landvar.extra",
        "landvar.extra.deep",
    }
    plot = sources.command_closure("plot", package)
    assert {"landvar.draw.style", "landvar.grid"} <= plot
    assert "landvar.num" not in plot and "landvar.unused" not in plot


def test_a_lazy_face_adds_only_the_modules_of_the_names_imported_from_it(package: Path) -> None:
    base = {"landvar", "landvar.__main__", "landvar.cli", "landvar.commands", "landvar.face"}
    pick = sources.command_closure("pick", package)
    assert pick == base | {
        "landvar.commands.pick",
        "landvar.face.a",
        "landvar.grid",
        "landvar.extra",
    }
    assert sources.command_closure("alias", package) == base | {
        "landvar.commands.alias",
        "landvar.face.b",
    }
    assert sources.command_closure("whole", package) == base | {
        "landvar.commands.whole",
        "landvar.face.a",
        "landvar.face.b",
        "landvar.grid",
    }


def test_unknown_command(package: Path) -> None:
    with pytest.raises(ValueError, match="no command 'nope'"):
        sources.command_closure("nope", package)


def test_hash_changes_with_any_byte_of_the_closure_and_nothing_else(package: Path) -> None:
    before = {c: sources.command_hash(c, package) for c in ("go", "plot")}
    (package / "unused.py").write_text("import landvar.io\n# edited\n")
    assert {c: sources.command_hash(c, package) for c in before} == before
    kernels = package / "num" / "_kernels.py"
    kernels.write_text(kernels.read_text() + "# a comment\n")
    after = {c: sources.command_hash(c, package) for c in before}
    assert after["go"] != before["go"] and after["plot"] == before["plot"]


def test_all_hashes_at_once_equal_each_closure_hashed_from_its_files(package: Path) -> None:
    # command_hashes shares one reading of the files; recompute each hash from the closure's
    # files on disk, as the docstring of command_hash defines it
    hashes = sources.command_hashes(package)
    assert set(hashes) == set(sources.command_modules_table(package))
    modules = sources.package_modules(package)
    for command, value in hashes.items():
        digest = hashlib.sha256()
        for name in sorted(sources.command_closure(command, package)):
            digest.update(modules[name].relative_to(package).as_posix().encode() + b"\0")
            digest.update(modules[name].read_bytes() + b"\0")
        assert value == digest.hexdigest()[:16], command
    assert sources.command_hashes(package, commands=["plot"]) == {"plot": hashes["plot"]}
    with pytest.raises(ValueError, match="no command 'nope'"):
        sources.command_hashes(package, commands=["go", "nope"])


def test_the_cli_and_the_lazy_faces_are_the_only_dynamic_imports_of_landvar() -> None:
    """The closure cannot follow ``importlib.import_module``. The CLI's one (the command
    module) is an entry point of every closure; landvar._lazy's imports the names of a lazy
    package face, each of which the face lists as a static import under TYPE_CHECKING, which
    the closure follows to the name's module. A third one would need the same."""
    from landvar._lazy import lazy_names

    found = {
        name: lines
        for name, path in sources.package_modules().items()
        if (lines := sources.dynamic_imports(path))
    }
    assert set(found) == {"landvar.cli", "landvar._lazy"}, found
    modules = sources.package_modules()
    faces = {}
    for name, path in modules.items():
        text = path.read_text(encoding="utf-8")
        if path.name == "__init__.py" and "attach(__name__, __file__)" in text:
            faces[name] = lazy_names(text, name)
    assert set(faces) == {"landvar.lem", "landvar.variational"}
    for name, names in faces.items():
        assert names, name
        for public, (module, _) in names.items():
            assert module in modules, (name, public, module)  # a module the closure knows
    assert sources.command_closure("lem-params") >= {"landvar.lem.params", "landvar._lazy"}


def test_every_command_of_the_cli_has_a_closure() -> None:
    from landvar.cli import COMMANDS

    table = sources.command_modules_table()
    assert table == {command: module for command, (module, _) in COMMANDS.items()}
    for command in table:
        closure = sources.command_closure(command)
        assert {"landvar", "landvar.cli", "landvar.__main__"} <= closure
        assert f"landvar.commands.{table[command]}" in closure
