"""Every command the README shows runs, on the tiny config, so a stale command cannot stay.

Which commands: every backticked command in the command column of the README's tables (a
backticked span there that is not a command must be a path of the repository, like
``config/config.yaml``), every line of its ``bash`` code blocks, and every inline command in its
prose (a span starting with ``snakemake``, ``make``, ``landvar`` or ``python`` and holding no
``<placeholder>``). A command whose program has no test form below fails the test: add one.

How each one is run (its *test form*), always with the repository's Snakefile (``-s``) on a
scratch working directory (``-d``) holding the tiny config (tests/workflow/config), usually a
copy of one finished tiny run shared with test_report.py, and from the repository root as cwd
(so ``--profile profiles/slurm`` resolves as it does for a user):

- ``snakemake`` commands that run no job (``--unlock``, ``--report``, ``--summary``, ``-n``, ...)
  run as written, for real, on a copy of the finished run.
- ``snakemake`` commands that would run jobs run as written with ``--omit-from <every rule of
  the workflow>`` appended, on a copy of the finished run: Snakemake parses the arguments,
  loads and validates the config (``--config`` included), checks what local execution needs
  (``--cores``), resolves the targets and ``--force``/``--forcerun`` targets and builds the
  DAG, then has no job left to run ("Nothing to be done"). A dry run (``-n``) would not do:
  Snakemake 9 skips the ``--cores`` check in a dry run, so ``snakemake -n -f x.nc`` passes
  while ``snakemake -f x.nc`` fails. Rows that promise *which* jobs run are checked, in
  addition, on the command's dry-run plan (the command with ``-n`` appended), in the
  ``test_row_*`` tests.
- the cluster command (``--profile profiles/slurm``): dry run only, on a fresh tiny working
  directory; its real form submits SLURM jobs (``make cluster-test`` runs it on a one-node
  cluster).
- ``make <target> ...``: ``make -n <target> ...`` from the repository root (lists the recipe,
  runs nothing: the real targets build a virtualenv, run the whole pipeline or the whole test
  suite); a command the line's comment names in backticks must appear in that recipe.
- ``landvar ...``: for real, as written, as ``python -m landvar ...`` (``landvar.cli:main``,
  the entry point of the ``landvar`` console script pyproject.toml declares) in a scratch
  directory, with the shared run's numba cache (the examples' grids as written took 7-11 s and
  1.5-3 s with it, 28 s and 6 s with an empty one); every ``--out`` file must be a landvar
  netCDF file, a converged one where it records convergence.
- ``python benchmarks/<script>.py``: with this interpreter (the virtualenv's); with
  ``--rundir DIR`` for real, DIR replaced by a copy of the finished run; otherwise with
  ``--help`` only (the benchmarks run for minutes; ``make timing`` reruns the pipeline).
- ``pip install -e ".[extra]"``: not run (it changes the environment); each extra must be an
  optional-dependency group of pyproject.toml.
- ``export NAME=value`` lines of a code block set the environment of the commands after them;
  not commands to check.

Putting ``snakemake -n -r`` back into the table fails ``test_readme_command`` (``unrecognized
arguments: -r``), and so does dropping ``--cores`` from a command that runs jobs.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from landvar import io
from tests.workflow.helpers import REPO, SNAKEMAKE, make_workdir, snakemake

pytestmark = pytest.mark.workflow

README = REPO / "README.md"
PROGRAMS = ("snakemake", "make", "landvar", "python", "pip")
#: snakemake options after which it runs no job (it reports, unlocks or only plans)
RUNS_NO_JOB = {
    "-n",
    "--dry-run",
    "--dryrun",
    "--unlock",
    "--report",
    "--summary",
    "-S",
    "--detailed-summary",
    "-D",
    "--list-changes",
    "--lc",
    "--list-input-changes",
    "--li",
    "--list-params-changes",
    "--lp",
    "--list-rules",
    "-l",
    "--lint",
    "--help",
    "-h",
    "--version",
}


# --------------------------------------------------------------------------- README parsing


@dataclass(frozen=True)
class Command:
    text: str  # as the README writes it
    origin: str  # where: "table row 'one figure'", "code block line 3", "prose line 40"
    row: str = ""  # the table row's first cell (what the command is for)
    comment: str = ""  # a code block line's comment

    @property
    def argv(self) -> list[str]:
        return shlex.split(self.text)


def _cells(line: str) -> list[str]:
    """Cells of a Markdown table row (a ``|`` inside backticks does not split)."""
    cells, cell, in_code = [], "", False
    for ch in line.strip().strip("|"):
        if ch == "`":
            in_code = not in_code
        if ch == "|" and not in_code:
            cells.append(cell.strip())
            cell = ""
        else:
            cell += ch
    return [*cells, cell.strip()]


def _is_command(span: str) -> bool:
    return span.split(" ", 1)[0] in PROGRAMS and " " in span


def parse_readme(text: str) -> tuple[list[Command], list[str]]:
    """The README's commands, and the backticked spans of command cells that are neither a
    command nor a path of the repository (each is an error)."""
    commands: list[Command] = []
    unknown: list[str] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        fence = re.match(r"^```(\w*)\s*$", line)
        if fence:  # a code block: every line of a shell block is a command
            lang, start = fence.group(1), i + 1
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                if lang in ("bash", "sh", "shell") and lines[i].strip():
                    code, _, comment = lines[i].partition("  #")
                    if code.strip() and not code.strip().startswith("#"):
                        commands.append(
                            Command(code.strip(), f"code block line {i + 1}", comment=comment)
                        )
                i += 1
            assert i < len(lines), f"README: code block from line {start} is not closed"
            i += 1
            continue
        if line.startswith("|"):  # a table: the cells of its "command" column
            header = [c.lower() for c in _cells(line)]
            rows = []
            i += 2  # header and |---| rule
            while i < len(lines) and lines[i].startswith("|"):
                rows.append((i + 1, _cells(lines[i])))
                i += 1
            if "command" in header:
                col = header.index("command")
                for lineno, cells in rows:
                    for span in re.findall(r"`([^`]+)`", cells[col]):
                        if _is_command(span):
                            origin = f"table row '{cells[0]}' (line {lineno})"
                            commands.append(Command(span, origin, row=cells[0]))
                        elif not (REPO / span).exists():
                            unknown.append(f"line {lineno}: `{span}`")
            continue
        for span in re.findall(r"`([^`]+)`", line):  # prose
            if _is_command(span) and "<" not in span:
                commands.append(Command(span, f"prose line {i + 1}"))
        i += 1
    return commands, unknown


COMMANDS, UNKNOWN_SPANS = parse_readme(README.read_text(encoding="utf-8"))
# each command once (the first place it appears names it)
UNIQUE = list({c.text: c for c in reversed(COMMANDS)}.values())[::-1]


def table_row(what: str) -> list[Command]:
    """The commands of the table row whose first cell matches ``what`` (a regex)."""
    found = [c for c in COMMANDS if c.row and re.search(what, c.row)]
    assert found, f"README: no table row matching {what!r} with a command (renamed?)"
    return found


# --------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def every_rule(finished_run: Path) -> list[str]:
    out = snakemake(finished_run, "--list-rules")
    rules = [w for w in map(str.strip, out.stdout.splitlines()) if re.fullmatch(r"\w+", w)]
    assert "all" in rules and "lem_steady_state" in rules, out.stdout
    return rules


def _numba_env(finished_run: Path) -> dict[str, str]:
    # the session's shared cache (tests/workflow/conftest.py), which the finished run filled:
    # numba compiles once per session, not once per command
    return {"NUMBA_CACHE_DIR": os.environ["NUMBA_CACHE_DIR"]}


def _copy(finished_run: Path, tmp_path: Path) -> Path:
    work = tmp_path / "work"
    shutil.copytree(finished_run, work, symlinks=True)
    return work


def _run(cmd: list[str], cwd: Path, env: dict[str, str] | None = None, timeout: float = 600):
    return subprocess.run(
        cmd,
        cwd=cwd,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        env={**os.environ, **(env or {})},
        timeout=timeout,
    )


def _smk(work: Path, args: list[str], env: dict[str, str]):
    """snakemake ARGS on ``work`` from the repository root (as a user in the clone would)."""
    return _run([*SNAKEMAKE, "-d", str(work), *args], cwd=REPO, env=env)


def _ok(out: subprocess.CompletedProcess, command: Command, form: list[str]) -> str:
    text = out.stdout + out.stderr
    assert out.returncode == 0, (
        f"README command `{command.text}` ({command.origin}) fails; test form:\n"
        f"  {shlex.join(form)}\n{text[-3000:]}"
    )
    return text


def _plan(text: str) -> dict[str, int]:
    """Jobs per rule from the "Job stats" table of snakemake's output ({} if nothing to do)."""
    counts: dict[str, int] = {}
    table = text.split("Job stats:", 1)[1] if "Job stats:" in text else ""
    for line in table.splitlines()[3:]:
        parts = line.split()
        if len(parts) != 2 or not parts[1].isdigit() or parts[0] == "total":
            break
        counts[parts[0]] = int(parts[1])
    return counts


def dry_run_plan(work: Path, command: Command, env: dict[str, str]) -> dict[str, int]:
    form = [*command.argv[1:], "-n"]
    return _plan(_ok(_smk(work, form, env), command, ["snakemake", *form]))


# --------------------------------------------------------------------------- the test forms


def _check_snakemake(command, finished_run, every_rule, tmp_path) -> None:
    args = command.argv[1:]
    env = _numba_env(finished_run)
    if "--profile" in args:  # the cluster profile: plan only, on a fresh working directory
        work = make_workdir(tmp_path / "fresh")
        form = [*args, "-n"]
        text = _ok(_smk(work, form, env), command, ["snakemake", *form])
        assert _plan(text).get("lem_steady_state"), text[-3000:]
        return
    work = _copy(finished_run, tmp_path)
    if RUNS_NO_JOB & set(args):
        text = _ok(_smk(work, args, env), command, command.argv)
        if "--report" in args:
            report = work / args[args.index("--report") + 1]
            assert report.stat().st_size > 100_000, report
        return
    form = [*args, "--omit-from", *every_rule]
    text = _ok(_smk(work, form, env), command, ["snakemake", *form])
    assert "Nothing to be done" in text, text[-3000:]


def _check_make(command) -> None:
    form = ["make", "-n", *command.argv[1:]]
    text = _ok(_run(form, cwd=REPO), command, form)
    for named in re.findall(r"`([^`]+)`", command.comment):
        assert named in text, f"`{command.text}`: its comment says it runs `{named}`:\n{text}"


def _check_landvar(command, finished_run, tmp_path) -> None:
    scripts = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts.get("landvar") == "landvar.cli:main", scripts
    form = [sys.executable, "-m", "landvar", *command.argv[1:]]
    scratch = tmp_path / "cli"
    scratch.mkdir()
    _ok(_run(form, cwd=scratch, env=_numba_env(finished_run), timeout=300), command, form)
    args = command.argv
    for out in (args[i + 1] for i, a in enumerate(args) if a == "--out"):
        ds = io.read_dataset(scratch / out)
        if "converged" in ds.variables:
            assert int(ds["converged"].values) == 1, (command.text, out)


def _check_python(command, finished_run, tmp_path) -> None:
    script = REPO / command.argv[1]
    assert script.is_file(), f"`{command.text}` ({command.origin}): no {script}"
    args = command.argv[2:]
    if "--rundir" in args:
        args[args.index("--rundir") + 1] = str(_copy(finished_run, tmp_path))
        form = [sys.executable, str(script), *args]
    else:
        form = [sys.executable, str(script), "--help"]
    _ok(_run(form, cwd=REPO, env=_numba_env(finished_run)), command, form)


def _check_pip(command) -> None:
    argv = command.argv
    assert argv[:3] == ["pip", "install", "-e"], command.text
    match = re.fullmatch(r"\.(?:\[([\w,-]+)\])?", argv[3])
    assert match, f"`{command.text}`: not an editable install of this repository"
    extras = tomllib.loads((REPO / "pyproject.toml").read_text())["project"][
        "optional-dependencies"
    ]
    for extra in (match.group(1) or "").split(","):
        assert not extra or extra in extras, f"`{command.text}`: pyproject.toml has no [{extra}]"


def test_readme_parses() -> None:
    """The parser finds the commands of every kind of place (so the test below is not vacuous),
    and no command cell holds a span that is neither a command nor a repository path."""
    assert not UNKNOWN_SPANS, f"README command cells with non-commands: {UNKNOWN_SPANS}"
    origins = {c.origin.split(" ", 1)[0] for c in COMMANDS}
    assert origins == {"table", "code", "prose"}, origins
    assert sum(1 for c in COMMANDS if c.row) >= 10
    assert "snakemake --cores all" in {c.text for c in COMMANDS}


@pytest.mark.parametrize("command", UNIQUE, ids=[c.text for c in UNIQUE])
def test_readme_command(command: Command, request: pytest.FixtureRequest, tmp_path) -> None:
    program = command.argv[0]
    if program == "make":
        _check_make(command)
    elif program == "pip":
        _check_pip(command)
    elif program == "export":
        pass  # environment for the commands after it (see the module docstring)
    elif program not in ("snakemake", "landvar", "python"):
        pytest.fail(f"`{command.text}` ({command.origin}): no test form for {program!r}")
    else:  # these need the finished tiny run (its outputs, or its numba cache)
        finished_run = request.getfixturevalue("finished_run")
        if program == "snakemake":
            every_rule = request.getfixturevalue("every_rule")
            _check_snakemake(command, finished_run, every_rule, tmp_path)
        elif program == "landvar":
            _check_landvar(command, finished_run, tmp_path)
        else:
            _check_python(command, finished_run, tmp_path)


def test_cli_commands_named_in_readme() -> None:
    """The CLI section names exactly the subcommands ``landvar --help`` lists, and each has a
    working ``landvar <command> --help``."""
    text = README.read_text(encoding="utf-8")
    section = text.split("## The command-line interface", 1)[1].split("\n\n", 2)[1]
    named = set(re.findall(r"`([a-z][a-z-]*)`", section)) - {"landvar"}
    out = _run([sys.executable, "-m", "landvar", "--help"], cwd=REPO)
    # argparse puts a long name's help on the next line
    listed = set(re.findall(r"^    ([a-z][a-z-]*)(?:  |\n)", out.stdout, re.MULTILINE))
    assert named == listed, f"README names {sorted(named)}, landvar --help lists {sorted(listed)}"
    for sub in sorted(listed):
        out = _run([sys.executable, "-m", "landvar", sub, "--help"], cwd=REPO)
        assert out.returncode == 0 and "usage:" in out.stdout, (sub, out.stderr)


# --------------------------------------------------------------------------- what rows promise


def test_row_why_would_it_rerun(finished_run, tmp_path) -> None:
    """Each command of the row names the reason: here a parameter changed by the config."""
    work = _copy(finished_run, tmp_path)
    config = work / "config" / "config.yaml"
    cfg = yaml.safe_load(config.read_text())
    cfg["domains"]["long"]["length"] = 90.0  # K of the long domain's runs changes
    config.write_text(yaml.safe_dump(cfg))
    for command in table_row(r"why would it rerun"):
        args = command.argv[1:]
        text = _ok(_smk(work, args, _numba_env(finished_run)), command, command.argv)
        assert re.search(r"params (have )?changed", text), (command.text, text[-3000:])


def test_row_redo_one_run_only(finished_run, tmp_path) -> None:
    work = _copy(finished_run, tmp_path)
    for command in table_row(r"^redo one run only"):
        assert dry_run_plan(work, command, _numba_env(finished_run)) == {"lem_steady_state": 1}


def test_row_redo_one_run_and_its_dependents(finished_run, tmp_path) -> None:
    work = _copy(finished_run, tmp_path)
    for command in table_row(r"^redo one run and everything"):
        plan = dry_run_plan(work, command, _numba_env(finished_run))
        assert plan.get("lem_steady_state") == 1, plan
        # its diagnostics, the claims and the figures that read it (tiny config: fig1 does)
        assert {"diagnose_lem", "claims_table", "fig1_surface_3d", "all"} <= set(plan), plan
        assert "ocn_optimise" not in plan and "lem_params" not in plan, plan


def test_row_force_one_rule(finished_run, tmp_path) -> None:
    work = _copy(finished_run, tmp_path)
    for command in table_row(r"^force one rule"):
        args = command.argv
        rule = args[args.index("--forcerun") + 1]
        plan = dry_run_plan(work, command, _numba_env(finished_run))
        assert plan.get(rule) == 1, plan


def test_row_change_a_parameter(finished_run, tmp_path) -> None:
    """``--config key=value`` reruns what the value changes, and nothing if it changes nothing.

    The README's ``seed=7`` is the tiny config's own seed (nothing to redo); the same command
    with seed + 1 must redo every seeded parameter file (and what follows from them).
    """
    work = _copy(finished_run, tmp_path)
    env = _numba_env(finished_run)
    config = yaml.safe_load((work / "config" / "config.yaml").read_text())
    for command in table_row(r"^change a parameter"):
        argv = command.argv
        if "--config" not in argv:
            continue
        key, value = argv[argv.index("--config") + 1].split("=", 1)
        assert key == "seed", f"`{command.text}`: this test knows what a new seed reruns only"
        plan = dry_run_plan(work, command, env)
        if int(value) == config["seed"]:
            assert plan == {}, plan
        else:
            assert plan.get("lem_params") and plan.get("ocn_params"), plan
        changed = [a.replace(f"seed={value}", f"seed={int(value) + 1}") for a in argv]
        plan = dry_run_plan(work, Command(shlex.join(changed), command.origin), env)
        assert plan.get("lem_params") and plan.get("ocn_params"), plan


def test_row_unlock_after_a_kill(finished_run, tmp_path) -> None:
    """A Snakemake killed with -9 leaves its lock; the row's command lifts it, then a rerun
    completes."""
    (unlock,) = [c for c in table_row(r"after a crash") if "--unlock" in c.argv]
    work = _copy(finished_run, tmp_path)
    env = _numba_env(finished_run)
    target = "results/lem/square_m0.5_ci1e3.nc"
    proc = subprocess.Popen(
        [*SNAKEMAKE, "-d", str(work), "--cores", "1", "--force", target],
        cwd=REPO,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, **env},
        start_new_session=True,
    )
    # killed once both lock files hold their paths (the output lock is written last)
    locks = work / ".snakemake" / "locks"
    deadline = time.monotonic() + 120
    while not any(target in lock.read_text() for lock in locks.glob("*.output.lock")):
        assert proc.poll() is None, "snakemake ended before it was seen holding its lock"
        assert time.monotonic() < deadline, "snakemake never took its lock"
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    # the same command again: refused (Snakemake checks the lock only when it has jobs to run)
    again = ["--cores", "1", "--force", target]
    blocked = _smk(work, again, env)
    assert blocked.returncode != 0, blocked.stdout + blocked.stderr
    assert "cannot be locked" in blocked.stdout + blocked.stderr, blocked.stdout + blocked.stderr
    _ok(_smk(work, unlock.argv[1:], env), unlock, unlock.argv)
    _ok(_smk(work, again, env), unlock, ["snakemake", *again])
    assert int(io.read_dataset(work / target, kind="lem")["converged"].values) == 1
