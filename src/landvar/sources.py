"""Which source files a ``landvar`` command runs: the static import closure of its module.

The pipeline reruns a rule when the code its command runs changes (``workflow/rules``: each
rule carries :func:`command_hash` of its command as a parameter). The set of files is derived,
never listed by hand: starting from ``landvar/__main__.py``, ``landvar/cli.py`` and the
command's module ``landvar/commands/<module>.py`` (the CLI imports that one by name, the only
dynamic import in the package), every ``import`` and ``from ... import`` statement anywhere in
a module (also those inside functions, which the commands use to import lazily) that names a
module of the package adds that module, and importing a module adds every package above it
that has an ``__init__.py`` (Python runs it first). ``from pkg import name`` adds ``pkg.name``
when it is a submodule, and the module that defines ``name`` when ``pkg`` is a lazy face
(:mod:`landvar._lazy`); ``import pkg`` of a lazy face adds the modules of all its names, which
the code may then reach as attributes. The bodies of ``if TYPE_CHECKING:`` never run and are not
followed. The closure is an over-approximation at module granularity: a command that imports a
module on one branch only depends on it for every invocation.

Only the standard library and :mod:`landvar._lazy` (standard library only) are used, so Snakemake
can compute the hashes while it parses the workflow without compiling any numba code.
"""

from __future__ import annotations

import ast
import hashlib
from collections.abc import Callable, Iterable, Iterator, Mapping
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType

from landvar._lazy import is_type_checking, lazy_names

PACKAGE = "landvar"

#: the modules every command runs before its own: ``python -m landvar`` and the CLI
ENTRY_MODULES = ("landvar.__main__", "landvar.cli")


def default_root() -> Path:
    """The directory of the ``landvar`` package that is imported (and that jobs run)."""
    return Path(__file__).resolve().parent


def package_modules(root: Path | None = None) -> dict[str, Path]:
    """Every module of the package under ``root``: dotted name -> file (``__init__.py`` for
    packages)."""
    root = Path(root or default_root())
    modules: dict[str, Path] = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        if "__pycache__" in parts:
            continue
        if parts[-1] == "__init__":
            parts = parts[:-1]
        modules[".".join((PACKAGE, *parts))] = path
    return modules


def _is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def _resolve_relative(module: str, is_package: bool, level: int, target: str | None) -> str:
    """Absolute name of ``from <level dots><target> import ...`` inside ``module``."""
    base = module.split(".")
    # a package's own __init__ counts as level 1; a module's parent package does
    base = base if is_package else base[:-1]
    if level > 1:
        base = base[: len(base) - (level - 1)]
    return ".".join(base + ([target] if target else []))


@lru_cache(maxsize=1024)
def _imported_names(
    module: str, is_package: bool, source: bytes
) -> tuple[frozenset[str], frozenset[str], frozenset[tuple[str, str]]]:
    """What the import statements of ``module`` (source ``source``) that can run refer to.

    Returns ``(imported, bases, from_names)``: the dotted names of ``import a.b`` statements,
    the bases of ``from`` imports, and the ``(base, name)`` pairs of ``from base import name``
    (``name`` may be a submodule, an attribute, or a name of a lazy face; :func:`_closure`
    tells them apart). Cached by content.
    """
    tree = ast.parse(source)
    imported: set[str] = set()
    bases: set[str] = set()
    pairs: set[tuple[str, str]] = set()
    for node in _statements(tree):
        if isinstance(node, ast.Import):
            imported.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = _resolve_relative(module, is_package, node.level, node.module)
            else:
                base = node.module or ""
            bases.add(base)
            pairs.update((base, alias.name) for alias in node.names if alias.name != "*")
    return frozenset(imported), frozenset(bases), frozenset(pairs)


@lru_cache(maxsize=256)
def _lazy_face(package: str, source: bytes) -> Mapping[str, str]:
    """Name -> module of each name a lazy package face imports on first use (landvar._lazy);
    read-only, since the cache hands the same mapping to every caller."""
    names = lazy_names(source, package)
    return MappingProxyType({name: module for name, (module, _) in names.items()})


def _statements(tree: ast.AST) -> Iterator[ast.stmt]:
    """Every statement of a module that can run, nested ones (in functions, classes,
    if/try/with) included; the bodies of ``if TYPE_CHECKING:`` never run and are skipped.

    Imports are statements, so expressions need not be visited (ast.walk would be ~10x slower).
    """
    todo = [tree]
    while todo:
        node = todo.pop()
        for field in ("body", "orelse", "finalbody", "handlers", "cases"):
            if field == "body" and isinstance(node, ast.If) and is_type_checking(node.test):
                continue
            for child in getattr(node, field, ()):
                if isinstance(child, ast.stmt):
                    yield child
                todo.append(child)


def dynamic_imports(path: Path) -> list[int]:
    """Line numbers of ``importlib.import_module(...)`` / ``__import__(...)`` calls in a file.

    The closure cannot follow them; the CLI's one (the command module) is an entry point.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            if name in ("import_module", "__import__"):
                lines.append(node.lineno)
    return lines


def _parents(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def import_closure(roots: Iterable[str], root: Path | None = None) -> set[str]:
    """Modules of the package that importing ``roots`` runs (see the module docstring)."""
    modules = package_modules(root)
    return _closure(roots, modules, lambda name: modules[name].read_bytes(), root)


def _closure(
    roots: Iterable[str],
    modules: dict[str, Path],
    source: Callable[[str], bytes],
    root: Path | None,
) -> set[str]:
    def face(name: str) -> Mapping[str, str]:
        if name not in modules or not _is_package(modules[name]):
            return {}
        return _lazy_face(name, source(name))

    seen: set[str] = set()
    todo = list(roots)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        if name not in modules:
            raise ValueError(f"{name} is not a module of {PACKAGE} under {root}")
        seen.add(name)
        # packages without __init__.py (namespace packages) run no code of their own
        todo.extend(p for p in _parents(name) if p in modules and p not in seen)
        imported, bases, pairs = _imported_names(name, _is_package(modules[name]), source(name))
        refs = set(imported) | bases
        bound = set(imported)  # modules bound to a name, whose attributes the code may use
        for base, attr in pairs:
            if f"{base}.{attr}" in modules:  # a submodule
                refs.add(f"{base}.{attr}")
                bound.add(f"{base}.{attr}")
            lazy = face(base)
            if attr in lazy:  # a lazy face's name: its module alone
                refs.add(lazy[attr])
        # a lazy face bound to a name (``import pkg``) can reach all its names as attributes
        for ref in bound:
            refs.update(face(ref).values())
        todo.extend(ref for ref in refs if ref in modules and ref not in seen)
    return seen


def command_modules_table(root: Path | None = None) -> dict[str, str]:
    """The CLI's subcommand -> module table (``landvar.cli.COMMANDS``), read from the source.

    Read statically (``ast.literal_eval`` of the assignment) so the table and the files it
    points to come from the same tree.
    """
    cli = package_modules(root)[f"{PACKAGE}.cli"]
    return _commands_table(cli.read_bytes(), cli)


def _commands_table(source: bytes, cli: Path) -> dict[str, str]:
    for node in ast.parse(source).body:
        target = node.target if isinstance(node, ast.AnnAssign) else None
        if isinstance(node, ast.Assign) and len(node.targets) == 1:
            target = node.targets[0]
        if isinstance(target, ast.Name) and target.id == "COMMANDS" and node.value is not None:
            table = ast.literal_eval(node.value)
            return {command: module for command, (module, _help) in table.items()}
    raise ValueError(f"{cli} defines no COMMANDS table")


def _roots(command: str, table: dict[str, str]) -> tuple[str, ...]:
    if command not in table:
        raise ValueError(f"landvar has no command {command!r} (known: {', '.join(table)})")
    return (*ENTRY_MODULES, f"{PACKAGE}.commands.{table[command]}")


def command_closure(command: str, root: Path | None = None) -> set[str]:
    """Modules that ``landvar <command>`` runs: entry modules plus its command module."""
    return import_closure(_roots(command, command_modules_table(root)), root)


def command_hash(command: str, root: Path | str | None = None) -> str:
    """Short SHA-256 of the files ``landvar <command>`` runs (names and bytes, sorted by name).

    Any byte of any of them (a comment included) changes it; no other file does.
    """
    return command_hashes(root, commands=(command,))[command]


def command_hashes(
    root: Path | str | None = None, commands: Iterable[str] | None = None
) -> dict[str, str]:
    """:func:`command_hash` of each of ``commands`` (default: every command of the CLI), from
    one reading of the package's files.

    The workflow takes all its rules' hashes from one call while Snakemake parses it: hashing
    command by command read and parsed the same files once per rule.
    """
    root = Path(root).resolve() if root else default_root()
    modules = package_modules(root)
    data: dict[str, bytes] = {}

    def source(name: str) -> bytes:
        if name not in data:
            data[name] = modules[name].read_bytes()
        return data[name]

    cli = f"{PACKAGE}.cli"
    table = _commands_table(source(cli), modules[cli])
    hashes = {}
    for command in table if commands is None else commands:
        digest = hashlib.sha256()
        for name in sorted(_closure(_roots(command, table), modules, source, root)):
            digest.update(modules[name].relative_to(root).as_posix().encode())
            digest.update(b"\0")
            digest.update(source(name))
            digest.update(b"\0")
        hashes[command] = digest.hexdigest()[:16]
    return hashes


def main() -> None:
    """Print which commands each module of the package reaches (``python -m landvar.sources``)."""
    commands = list(command_modules_table())
    closures = {c: command_closure(c) for c in commands}
    for name in sorted(package_modules()):
        users = [c for c in commands if name in closures[c]]
        print(f"{name:40s} {' '.join(users) or '-'}")


if __name__ == "__main__":
    main()
