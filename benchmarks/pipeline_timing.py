"""Wall time of the whole pipeline run cold, and per rule from the rules' benchmark files.

Two forms:

  python benchmarks/pipeline_timing.py [--config config/config.yaml] [--cores all] [--workdir DIR]
      runs the pipeline cold and prints its timing. Cold means: a new scratch directory
      (``--workdir``, by default a new one under $TMPDIR, kept afterwards) whose ``work/`` holds
      only a copy of the config (no results/, logs/ or .snakemake/), and NUMBA_CACHE_DIR set to
      a new, empty ``numba-cache/`` beside it, so every numba function is compiled again. It
      runs ``snakemake -s <repo>/Snakefile -d <workdir>/work --cores all`` (the repository's
      workflow profile applies, as for ``snakemake --cores all`` in the repository), times it
      from outside, and records the measurement in ``work/pipeline_timing.json``.

  python benchmarks/pipeline_timing.py --rundir DIR
      prints the same tables for an existing run directory (the ``-d`` of a snakemake run, e.g.
      the repository itself or ``<workdir>/work`` of an earlier timing), without rerunning. The
      total wall time is the recorded one if this script made the run, else snakemake's own
      "Elapsed time" from the run's last log in .snakemake/log/ (labelled as such).

``make timing`` is the first form (``make timing CONFIG=tests/workflow/config/config.yaml`` for
the tiny test config). The tables come from every ``logs/**/*.bench.tsv``: Snakemake's
``benchmark:`` file of each job (columns ``s``: wall seconds of the job, ``max_rss``: peak
resident memory in MB, sampled by Snakemake, NA for jobs shorter than its first sample,
``cpu_time``: CPU seconds at Snakemake's last sample of the job, taken twice a second
for its first ~15 s and every 30 s after, so up to 30 s of a job's CPU is missing: the CPU
columns are lower bounds). Each file's rule is read from the job blocks in the run's
snakemake logs (``rule <name>:`` ... ``benchmark: <path>``). Per rule: the number of jobs, the
summed and the largest wall seconds, the summed CPU seconds and the largest RSS; then the
slowest jobs. The rule ``all`` (no benchmark) is the one job without a file.
"""

from __future__ import annotations

import argparse
import csv
import datetime as dt
import hashlib
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RECORD = "pipeline_timing.json"


@dataclass
class Job:
    """One benchmark file: a job's wall seconds, CPU seconds and peak RSS (MB)."""

    rule: str
    path: str
    seconds: float
    cpu_seconds: float | None
    max_rss_mb: float | None


def _number(text: str | None) -> float | None:
    try:
        return float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None  # "NA": the job ended before Snakemake's first sample


def _max(values) -> float | None:
    values = [v for v in values if v is not None]
    return max(values) if values else None


def read_benchmark(path: Path) -> tuple[float, float | None, float | None]:
    """(wall s, CPU s, max RSS MB) of one benchmark file (the largest row if it has several)."""
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    if not rows:
        raise ValueError(f"{path}: empty benchmark file")
    return (
        max(float(r["s"]) for r in rows),
        _max(_number(r.get("cpu_time")) for r in rows),
        _max(_number(r.get("max_rss")) for r in rows),
    )


def snakemake_logs(rundir: Path) -> list[Path]:
    return sorted((rundir / ".snakemake" / "log").glob("*.snakemake.log"))


def rules_of_benchmarks(rundir: Path) -> dict[str, str]:
    """benchmark path (relative to the run directory) -> rule, from the run's snakemake logs."""
    rule_of: dict[str, str] = {}
    header = re.compile(r"^(?:local)?rule (\w+):\s*$")
    bench = re.compile(r"^\s+benchmark: (.+?)\s*$")
    for log in snakemake_logs(rundir):
        rule = None
        for line in log.read_text(errors="replace").splitlines():
            m = header.match(line)
            if m:
                rule = m.group(1)
                continue
            if not line.startswith((" ", "\t")):
                rule = None
                continue
            m = bench.match(line)
            if m and rule:
                rule_of[m.group(1)] = rule
    return rule_of


def collect_jobs(rundir: Path) -> list[Job]:
    rule_of = rules_of_benchmarks(rundir)
    jobs = []
    for path in sorted((rundir / "logs").rglob("*.bench.tsv")):
        rel = path.relative_to(rundir).as_posix()
        seconds, cpu, rss = read_benchmark(path)
        rule = rule_of.get(rel, f"? ({path.parent.relative_to(rundir).as_posix()}/)")
        jobs.append(Job(rule, rel, seconds, cpu, rss))
    return jobs


def duration(seconds: float) -> str:
    """``3 min 50.2 s`` (or ``42.0 s``)."""
    minutes, rest = divmod(seconds, 60.0)
    return f"{int(minutes)} min {rest:.1f} s" if minutes else f"{rest:.1f} s"


def _fmt(value: float | None, digits: int = 1) -> str:
    return "NA" if value is None else f"{value:.{digits}f}"


def _table(header: list[str], rows: list[list[str]], numeric: set[int]) -> str:
    """A Markdown table, ``numeric`` columns right-aligned (padded: it reads as plain text too)."""
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows, strict=True)]

    def line(cells):
        padded = [
            str(c).rjust(w) if i in numeric else str(c).ljust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ]
        return "| " + " | ".join(padded) + " |"

    rule = ["-" * (w - 1) + ":" if i in numeric else "-" * w for i, w in enumerate(widths)]
    return "\n".join([line(header), "| " + " | ".join(rule) + " |", *map(line, rows)])


def per_rule_table(jobs: list[Job]) -> str:
    by_rule: dict[str, list[Job]] = {}
    for job in jobs:
        by_rule.setdefault(job.rule, []).append(job)
    order = sorted(by_rule, key=lambda r: -sum(j.seconds for j in by_rule[r]))

    def row(name, js):
        cpu = [j.cpu_seconds for j in js if j.cpu_seconds is not None]
        return [
            name,
            str(len(js)),
            _fmt(sum(j.seconds for j in js)),
            _fmt(max(j.seconds for j in js)),
            _fmt(sum(cpu) if cpu else None),
            _fmt(_max(j.max_rss_mb for j in js), 0),
        ]

    rows = [row(r, by_rule[r]) for r in order] + [row("**total**", jobs)]
    header = ["rule", "jobs", "sum wall s", "max wall s", "sum CPU s", "max RSS MB"]
    return _table(header, rows, numeric={1, 2, 3, 4, 5})


def slowest_table(jobs: list[Job], top: int) -> str:
    slow = sorted(jobs, key=lambda j: -j.seconds)[:top]
    rows = [[_fmt(j.seconds), _fmt(j.max_rss_mb, 0), j.rule, f"`{j.path}`"] for j in slow]
    return _table(["wall s", "max RSS MB", "rule", "benchmark file"], rows, numeric={0, 1})


def _last_elapsed(rundir: Path) -> str | None:
    for log in reversed(snakemake_logs(rundir)):
        m = re.search(r"^Elapsed time: (\S+)", log.read_text(errors="replace"), re.MULTILINE)
        if m:
            return f"{m.group(1)} (h:mm:ss, snakemake's own Elapsed time in {log.name})"
    return None


def report(rundir: Path, top: int) -> str:
    jobs = collect_jobs(rundir)
    if not jobs:
        raise SystemExit(f"{rundir}: no logs/**/*.bench.tsv (not a finished pipeline run?)")
    record_path = rundir / RECORD
    out = [f"## Pipeline timing: {rundir}", ""]
    if record_path.exists():
        rec = json.loads(record_path.read_text())
        out += [
            f"- config: `{rec['config']}` (sha256 {rec['config_sha256'][:12]})",
            f"- code: git {rec['git_commit']}, Snakemake {rec['snakemake']}, "
            f"Python {rec['python']}",
            f"- machine: {rec['host']}, {rec['cpus']} CPUs; load average (1 min) "
            f"{rec['load_before']:.2f} before the run, {rec['load_after']:.2f} after",
            f"- run: {rec['started']}, cold (empty results/, logs/, .snakemake/ and "
            "NUMBA_CACHE_DIR)",
            f"- command: `{rec['command']}`",
            f"- **wall time: {duration(rec['wall_seconds'])}** ({rec['wall_seconds']:.1f} s, "
            f"timed around snakemake; exit status {rec['returncode']})",
        ]
    else:
        elapsed = _last_elapsed(rundir)
        out += [
            "- not run by this script: no wall time measured around snakemake; "
            + (f"last run: {elapsed}" if elapsed else "no snakemake log with an Elapsed time")
        ]
    total = sum(j.seconds for j in jobs)
    out += [
        f"- jobs with a benchmark file: {len(jobs)} (the rule `all` has none); "
        f"sum of their wall times {duration(total)} ({total:.1f} s)",
        "",
        per_rule_table(jobs),
        "",
        f"Slowest {min(top, len(jobs))} jobs:",
        "",
        slowest_table(jobs, top),
    ]
    return "\n".join(out)


def _git_commit() -> str:
    def git(*args):
        return subprocess.run(
            ["git", "-C", str(REPO), *args], capture_output=True, text=True, check=False
        ).stdout.strip()

    commit = git("rev-parse", "--short=12", "HEAD") or "unknown"
    return commit + (" (uncommitted changes)" if git("status", "--porcelain") else "")


def _snakemake_version() -> str:
    out = subprocess.run(
        [sys.executable, "-m", "snakemake", "--version"], capture_output=True, text=True
    )
    return out.stdout.strip() or "unknown"


def run_cold(config: Path, workdir: Path | None, cores: str) -> Path:
    """Run the pipeline cold in a new directory; returns its snakemake working directory."""
    if workdir is None:
        root = Path(tempfile.mkdtemp(prefix="landvar-timing-"))
    else:
        root = workdir.resolve()
        if root.exists() and any(root.iterdir()):
            raise SystemExit(f"--workdir {root} is not empty: a cold run needs a new directory")
        root.mkdir(parents=True, exist_ok=True)
    work = root / "work"
    (work / "config").mkdir(parents=True)
    shutil.copy(config, work / "config" / "config.yaml")
    numba_cache = root / "numba-cache"
    numba_cache.mkdir()
    log = root / "snakemake.out"
    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        "-s",
        str(REPO / "Snakefile"),
        "-d",
        str(work),
        "--cores",
        cores,
    ]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(numba_cache))
    try:
        shown = config.resolve().relative_to(REPO).as_posix()
    except ValueError:
        shown = str(config.resolve())
    print(f"timing `snakemake --cores {cores}` on {shown}, cold, in {work}", flush=True)
    print(f"  (snakemake's output: {log}; NUMBA_CACHE_DIR={numba_cache})", flush=True)
    started = dt.datetime.now(dt.UTC)
    load_before = os.getloadavg()[0]
    t0 = time.perf_counter()
    with log.open("w") as f:
        proc = subprocess.run(
            cmd, stdin=subprocess.DEVNULL, stdout=f, stderr=subprocess.STDOUT, env=env
        )
    wall = time.perf_counter() - t0
    record = {
        "config": shown,
        "config_sha256": hashlib.sha256(config.read_bytes()).hexdigest(),
        "git_commit": _git_commit(),
        "snakemake": _snakemake_version(),
        "python": platform.python_version(),
        "host": platform.node(),
        "cpus": os.cpu_count(),
        "cores": cores,
        "command": f"snakemake --cores {cores}",
        "started": started.strftime("%Y-%m-%d %H:%M UTC"),
        "load_before": load_before,
        "load_after": os.getloadavg()[0],
        "wall_seconds": wall,
        "returncode": proc.returncode,
    }
    (work / RECORD).write_text(json.dumps(record, indent=2) + "\n")
    if proc.returncode != 0:
        tail = log.read_text(errors="replace").splitlines()[-40:]
        print("\n".join(tail), file=sys.stderr)
        raise SystemExit(f"snakemake failed (exit status {proc.returncode}); see {log}")
    return work


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="Without --rundir: runs the pipeline cold first (see the module docstring).",
    )
    parser.add_argument(
        "--config",
        type=Path,
        default=REPO / "config" / "config.yaml",
        help="config to time (copied into the scratch directory; default: config/config.yaml)",
    )
    parser.add_argument("--cores", default="all", help="snakemake --cores (default: all)")
    parser.add_argument(
        "--workdir",
        type=Path,
        help="scratch directory of the cold run (new or empty; default: a new temporary one)",
    )
    parser.add_argument(
        "--rundir",
        type=Path,
        help="print the tables of this existing run directory instead of running",
    )
    parser.add_argument("--top", type=int, default=10, help="slowest jobs to list (default 10)")
    args = parser.parse_args(argv)
    if args.rundir is not None:
        rundir = args.rundir.resolve()
    else:
        if not args.config.is_file():
            parser.error(f"--config {args.config}: no such file")
        rundir = run_cold(args.config, args.workdir, args.cores)
    print(report(rundir, args.top))
    return 0


if __name__ == "__main__":
    sys.exit(main())
