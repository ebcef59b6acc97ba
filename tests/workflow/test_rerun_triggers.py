"""Rerun triggers: a change to any module of landvar reruns exactly the rules that run it.

Each rule carries ``command_hash(<its landvar command>)`` (landvar.sources), the hash of the
command's static import closure. Two checks, neither trusting that closure:

- every module a job of the finished tiny run really imported (its ``sys.modules``, reported
  in its log: tests/workflow/conftest.py) is in the closure of the command that job ran
  (commands read from Snakemake's own shell lines), so no module a job runs can change
  without rerunning it;
- for *every* module of the package, appending a comment to it in a copy of the repository
  changes the hash of exactly the commands whose closure holds it, and makes ``snakemake -n``
  plan exactly their rules plus what depends on them (Snakemake's rule graph), and nothing when
  no command reaches it. The plan is a function of which rules' hashes changed, so it is asked
  of Snakemake once per distinct set of changed commands, for its first module by name.
"""

from __future__ import annotations

import re
import shutil
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from landvar import sources
from tests.workflow.conftest import IMPORT_REPORT
from tests.workflow.helpers import REPO, planned_jobs, snakemake

pytestmark = pytest.mark.workflow

SHELL_COMMAND = re.compile(r"-m landvar ([a-z-]+) .*> (\S+\.log) 2>&1")


def _copy_sources(target: Path) -> Path:
    """A copy of src/landvar (no caches) under ``target``/src: with ``PYTHONPATH`` on it, the
    workflow (the repository's Snakefile) imports and hashes the copy."""
    shutil.copytree(
        REPO / "src" / "landvar",
        target / "src" / "landvar",
        ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"),
    )
    return target


def _rule_commands(work: Path) -> tuple[dict[str, str], dict[str, str]]:
    """(rule -> landvar command, log file -> landvar command), from Snakemake's shell lines."""
    out = snakemake(work, "-n", "-p", "--forceall", "--cores", "1")
    rule_command: dict[str, str] = {}
    log_command: dict[str, str] = {}
    rule = None
    for line in (out.stdout + out.stderr).splitlines():
        header = re.fullmatch(r"(?:local)?rule (\w+):", line.strip())
        if header:
            rule = header.group(1)
            continue
        match = SHELL_COMMAND.search(line)
        if match and rule:
            command, log = match.groups()
            assert rule_command.setdefault(rule, command) == command, rule
            log_command[log] = command
    return rule_command, log_command


def _downstream(work: Path) -> dict[str, set[str]]:
    """rule -> the rules that (transitively) consume its outputs, from ``--rulegraph``."""
    out = snakemake(work, "--rulegraph", "--forceall", "--cores", "1")
    names = dict(re.findall(r'^\s*(\d+)\[label = "(\w+)"', out.stdout, flags=re.M))
    consumers: dict[str, set[str]] = defaultdict(set)
    for a, b in re.findall(r"^\s*(\d+) -> (\d+)", out.stdout, flags=re.M):
        consumers[names[a]].add(names[b])
    closure: dict[str, set[str]] = {}
    for rule in names.values():
        seen, todo = set(), [rule]
        while todo:
            for nxt in consumers[todo.pop()]:
                if nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
        closure[rule] = seen
    return closure


def test_every_module_a_job_imported_is_in_its_commands_closure(finished_run: Path) -> None:
    _, log_command = _rule_commands(finished_run)
    closures = {c: sources.command_closure(c) for c in set(log_command.values())}
    modules = sources.package_modules()
    root = sources.default_root()
    checked = 0
    for log, command in sorted(log_command.items()):
        reports = [
            line[len(IMPORT_REPORT) :].split()
            for line in (finished_run / log).read_text().splitlines()
            if line.startswith(IMPORT_REPORT)
        ]
        assert len(reports) == 1, log
        # packages without __init__.py (landvar.plotting) are imported but run no code
        namespaces = {n for n in reports[0] if n not in modules}
        for name in namespaces:
            folder = root.joinpath(*name.split(".")[1:])
            assert folder.is_dir() and not (folder / "__init__.py").exists(), (log, name)
        landvar_modules = set(reports[0]) - namespaces
        assert f"landvar.commands.{command.replace('-', '_')}" in landvar_modules, log
        assert landvar_modules <= closures[command], (log, landvar_modules - closures[command])
        checked += 1
    assert checked == len(list((finished_run / "logs").rglob("*.log")))


def test_changing_any_module_reruns_exactly_the_rules_that_run_it(
    finished_run: Path, tmp_path: Path
) -> None:
    work = tmp_path / "work"
    shutil.copytree(finished_run, work, symlinks=True)
    rule_command, _ = _rule_commands(work)
    downstream = _downstream(work)
    modules = sorted(sources.package_modules())
    commands = sorted(set(rule_command.values()))
    closures = {c: sources.command_closure(c) for c in commands}
    workers = 3
    repos = [_copy_sources(tmp_path / f"repo{i}") for i in range(workers)]
    # the copies hold the same bytes as the repository the run was made with: nothing to do
    env = {"PYTHONPATH": str(repos[0] / "src")}
    assert planned_jobs(work, "--nolock", env=env) == {}
    before = sources.command_hashes(repos[0] / "src" / "landvar", commands)

    # Every module, by the hashes the Snakefile reads: touching it changes the hash of exactly
    # the commands whose closure holds it. Snakemake's plan depends only on which rules' hash
    # params changed, so one module of each set of changed commands is then touched for
    # snakemake -n (a plan per module took ~90 dry runs; there are ~30 distinct sets).
    changed: dict[str, frozenset[str]] = {}
    for module in modules:
        path = sources.package_modules(repos[0] / "src" / "landvar")[module]
        original = path.read_bytes()
        try:
            path.write_bytes(original + b"\n# touched by test_rerun_triggers\n")
            after = sources.command_hashes(repos[0] / "src" / "landvar", commands)
        finally:
            path.write_bytes(original)
        changed[module] = frozenset(c for c in commands if after[c] != before[c])
    wrong = {
        m: (sorted(c), sorted(x for x in commands if m in closures[x]))
        for m, c in changed.items()
        if c != {x for x in commands if m in closures[x]}
    }
    assert not wrong, wrong
    chosen = {cs: m for m, cs in sorted(changed.items(), reverse=True)}  # first by name wins
    representatives = sorted(chosen.values())

    def plan_after_touching(index: int, module: str) -> tuple[str, set[str]]:
        repo = repos[index % workers]
        path = sources.package_modules(repo / "src" / "landvar")[module]
        original = path.read_bytes()
        try:
            path.write_bytes(original + b"\n# touched by test_rerun_triggers\n")
            counts = planned_jobs(work, "--nolock", env={"PYTHONPATH": str(repo / "src")})
        finally:
            path.write_bytes(original)
        return module, set(counts)

    # each worker owns one copy of the repository; modules are dealt out round-robin and each
    # worker's share runs in order, so no copy is edited by two dry runs at once
    def worker(index: int) -> list[tuple[str, set[str]]]:
        return [plan_after_touching(index, m) for m in representatives[index::workers]]

    with ThreadPoolExecutor(max_workers=workers) as pool:
        planned = dict(pair for part in pool.map(worker, range(workers)) for pair in part)

    mismatches = {}
    for module in representatives:
        direct = {rule for rule, command in rule_command.items() if command in changed[module]}
        expected = set(direct)
        for rule in direct:
            expected |= downstream[rule]
        if planned[module] != expected:
            mismatches[module] = (sorted(expected), sorted(planned[module]))
    assert not mismatches, mismatches
    # the table is not vacuous: the core modules reach every rule, an unused one none, and
    # the sets are many
    everything = set(rule_command) | {"all"}
    assert planned[chosen[changed["landvar.io"]]] == everything
    assert changed["landvar.config"] == frozenset()
    assert len(representatives) >= 20, representatives
