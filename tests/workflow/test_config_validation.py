"""Every malformed config stops ``snakemake -n`` before any job, in one line naming the key.

The table below is the contract: each case edits the tiny config (or its YAML text, or adds
command-line ``--config``/``--configfile``), and the dry run must exit non-zero with exactly one
line of output (besides Snakemake's profile notice) that starts with ``config error:`` and
contains the key and the bad value, without a traceback and without creating results/ or logs/.
The cases run concurrently (one snakemake process each, ~2 s of start-up) in a module fixture;
each case is then its own test.
"""

from __future__ import annotations

import subprocess
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from tests.workflow.helpers import TINY, make_workdir, snakemake, tiny_config

pytestmark = pytest.mark.workflow

NAN, INF = float("nan"), float("inf")

#: Snakemake's own informational lines before the Snakefile runs (not error output)
SNAKEMAKE_NOTICES = (
    "Using workflow specific profile",
    "Config file config/config.yaml is extended by additional config",
)


@dataclass(frozen=True)
class Case:
    """One malformed config: an edit of the tiny config and what the message must contain."""

    id: str
    expect: tuple[str, ...]
    edit: Callable[[dict], None] | None = None
    text: Callable[[str], str] | None = None  # edit of the YAML text instead
    args: tuple[str, ...] = ()
    extra_file: str | None = None  # written as extra.yaml, passed with --configfile


def setter(*path_and_value) -> Callable[[dict], None]:
    *path, value = path_and_value

    def edit(cfg: dict) -> None:
        target = cfg
        for part in path[:-1]:
            target = target[part]
        target[path[-1]] = value

    return edit


def deleter(*path) -> Callable[[dict], None]:
    def edit(cfg: dict) -> None:
        target = cfg
        for part in path[:-1]:
            target = target[part]
        del target[path[-1]]

    return edit


def _duplicate_run(cfg: dict) -> None:
    cfg["ocn"]["runs"].append(dict(cfg["ocn"]["runs"][0]))


def _sequenced(source: str, nx: int = 49, dx: float = 2.0, m=(0.5,), ci=(1000,)):
    """Add domain `fine` (the square's extent at ``nx``, ``dx`` unless changed) and sweep `seq`
    on it starting from sweep ``source``."""

    def edit(cfg: dict) -> None:
        cfg["domains"]["fine"] = dict(cfg["domains"]["square"], nx=nx, ny=nx, dx=dx)
        cfg["lem"]["sweeps"]["seq"] = {
            "domain": "fine", "m": list(m), "ci": list(ci), "initial": {"from": source},
        }  # fmt: skip

    return edit


def _sequence_cycle(cfg: dict) -> None:
    _sequenced("fig2")(cfg)
    cfg["lem"]["sweeps"]["fig2"]["initial"] = {"from": "seq"}
    cfg["lem"]["sweeps"]["seq"].update(m=[0.5, 1.5], ci=[10, 1000])


def _two_starts(cfg: dict) -> None:
    _sequenced("fig2")(cfg)
    cfg["lem"]["sweeps"]["again"] = {"domain": "fine", "m": [0.5], "ci": [1000]}


def _rename_domain(cfg: dict) -> None:
    cfg["domains"]["my square"] = cfg["domains"].pop("square")


CASES = [
    # --- NaN and infinity (YAML .nan / .inf), which JSON Schema's bounds let through
    Case("D-nan", ("lem.D", "nan"), setter("lem", "D", NAN)),
    Case("U-minus-inf", ("lem.U", "-inf"), setter("lem", "U", -INF)),
    Case("dx-nan", ("domains.square.dx", "nan"), setter("domains", "square", "dx", NAN)),
    Case("length-inf", ("domains.long.length", "inf"), setter("domains", "long", "length", INF)),
    Case("K-d0-inf", ("lem.d0.K", "inf"), setter("lem", "d0", "K", INF)),
    Case(
        "perturbation-nan",
        ("lem.solver.perturbation", "nan"),
        setter("lem", "solver", "perturbation", NAN),
    ),
    Case(
        "wall-inf",
        ("lem.solver.max_wall_seconds", "inf"),
        setter("lem", "solver", "max_wall_seconds", INF),
    ),
    Case("gamma-nan", ("ocn.runs[1].gamma", "nan"), setter("ocn", "runs", 1, "gamma", NAN)),
    Case(
        "ci-inf", ("lem.sweeps.fig2.ci[1]", "inf"), setter("lem", "sweeps", "fig2", "ci", [10, INF])
    ),
    Case(
        "m-nan", ("lem.sweeps.fig2.m[0]", "nan"), setter("lem", "sweeps", "fig2", "m", [NAN, 1.5])
    ),
    Case(
        "x-range-inf",
        ("figures.fig6.x_range[1]", "inf"),
        setter("figures", "fig6", "x_range", [60.0, INF]),
    ),
    Case("fig1-ci-nan", ("figures.fig1.ci", "nan"), setter("figures", "fig1", "ci", NAN)),
    # --- values out of range or of the wrong type
    Case(
        "tolerance-2",
        ("lem.solver.tolerance", "2.0", "< 1"),
        setter("lem", "solver", "tolerance", 2.0),
    ),
    Case(
        "tolerance-0", ("lem.solver.tolerance", "0", "> 0"), setter("lem", "solver", "tolerance", 0)
    ),
    Case("D-negative", ("lem.D", "-0.005"), setter("lem", "D", -0.005)),
    Case("U-zero", ("lem.U", "0"), setter("lem", "U", 0)),
    Case("nx-2", ("domains.square.nx", "2", ">= 3"), setter("domains", "square", "nx", 2)),
    Case("nx-string", ("domains.square.nx", "'many'"), setter("domains", "square", "nx", "many")),
    Case("nx-float", ("domains.square.nx", "25.5"), setter("domains", "square", "nx", 25.5)),
    Case("nx-bool", ("domains.square.nx", "True"), setter("domains", "square", "nx", True)),
    Case("dx-zero", ("domains.square.dx", "0"), setter("domains", "square", "dx", 0)),
    Case(
        "length-negative", ("domains.long.length", "-96"), setter("domains", "long", "length", -96)
    ),
    Case("seed-negative", ("seed", "-1"), setter("seed", -1)),
    Case(
        "extra-seeds-zero",
        ("lem.sweeps.fig6.extra_seeds[0]", "0"),
        setter("lem", "sweeps", "fig6", "extra_seeds", [0, 1]),
    ),
    Case(
        "extra-seeds-twice",
        ("lem.sweeps.fig6.extra_seeds", "[1, 1]"),
        setter("lem", "sweeps", "fig6", "extra_seeds", [1, 1]),
    ),
    Case("seed-float", ("seed", "1.5"), setter("seed", 1.5)),
    Case("max-steps-0", ("lem.solver.max_steps", "0"), setter("lem", "solver", "max_steps", 0)),
    Case(
        "perturbation-negative",
        ("lem.solver.perturbation", "-0.001"),
        setter("lem", "solver", "perturbation", -1e-3),
    ),
    Case("patience-0", ("ocn.patience", "0"), setter("ocn", "patience", 0)),
    Case("initial-unknown", ("ocn.initial", "'spiral'"), setter("ocn", "initial", "spiral")),
    Case("link-length-string", ("ocn.link_length", "'yes'"), setter("ocn", "link_length", "yes")),
    Case(
        "sense-unknown",
        ("ocn.runs[0].sense", "'minimise'"),
        setter("ocn", "runs", 0, "sense", "minimise"),
    ),
    Case(
        "lattice-nx-1", ("ocn.lattices.small.nx", "1"), setter("ocn", "lattices", "small", "nx", 1)
    ),
    Case(
        "d0-seed-negative",
        ("lem.d0.seeds[0]", "-1"),
        setter("lem", "d0", "seeds", [-1]),
    ),
    Case("d0-K-zero", ("lem.d0.K", "0"), setter("lem", "d0", "K", 0)),
    Case("dpi-10", ("figures.dpi", "10"), setter("figures", "dpi", 10)),
    Case("dpi-huge", ("figures.dpi", "100000"), setter("figures", "dpi", 100000)),
    Case("format-jpg", ("figures.formats[0]", "'jpg'"), setter("figures", "formats", ["jpg"])),
    Case("formats-empty", ("figures.formats", "[]"), setter("figures", "formats", [])),
    Case(
        "supplementary-unknown",
        ("figures.supplementary[0]", "'figS9'"),
        setter("figures", "supplementary", ["figS9"]),
    ),
    Case(
        "x-range-one-value",
        ("figures.fig6.x_range", "[60.0]"),
        setter("figures", "fig6", "x_range", [60.0]),
    ),
    Case("m-empty", ("lem.sweeps.fig2.m", "[]"), setter("lem", "sweeps", "fig2", "m", [])),
    Case(
        "m-repeated",
        ("lem.sweeps.fig2.m", "[0.5, 0.5]", "unique"),
        setter("lem", "sweeps", "fig2", "m", [0.5, 0.5]),
    ),
    Case(
        "m-negative", ("lem.sweeps.fig2.m[0]", "-0.5"), setter("lem", "sweeps", "fig2", "m", [-0.5])
    ),
    Case("ci-zero", ("lem.sweeps.fig2.ci[0]", "0"), setter("lem", "sweeps", "fig2", "ci", [0])),
    Case("max-mem-tiny", ("max_mem_mb", "10"), setter("max_mem_mb", 10)),
    # --- unknown, missing and misnamed keys
    Case("unknown-top-key", ("sede", "unknown key"), setter("sede", 7)),
    Case("unknown-lem-key", ("lem.ci_vales", "unknown key"), setter("lem", "ci_vales", [1, 2])),
    Case(
        "unknown-domain-key",
        ("domains.square.nz", "unknown key"),
        setter("domains", "square", "nz", 5),
    ),
    Case("missing-U", ("lem", "missing key 'U'"), deleter("lem", "U")),
    Case("missing-dx", ("domains.long", "missing key 'dx'"), deleter("domains", "long", "dx")),
    Case(
        "missing-fig6-sweep", ("lem.sweeps", "missing key 'fig6'"), deleter("lem", "sweeps", "fig6")
    ),
    Case(
        "missing-fig2-sweep", ("lem.sweeps", "missing key 'fig2'"), deleter("lem", "sweeps", "fig2")
    ),
    Case("missing-figures", ("missing key 'figures'",), deleter("figures")),
    Case(
        "missing-gamma", ("ocn.runs[0]", "missing key 'gamma'"), deleter("ocn", "runs", 0, "gamma")
    ),
    Case("no-ocn-runs", ("ocn.runs", "[]"), setter("ocn", "runs", [])),
    Case("domain-name-space", ("domains", "'my square'"), _rename_domain),
    # --- references between keys
    Case(
        "sweep-domain-unknown",
        ("lem.sweeps.fig2.domain", "'nowhere'"),
        setter("lem", "sweeps", "fig2", "domain", "nowhere"),
    ),
    Case(
        "d0-domain-unknown",
        ("lem.d0.domain", "'nowhere'"),
        setter("lem", "d0", "domain", "nowhere"),
    ),
    Case(
        "k0-domain-unknown",
        ("lem.k0.domain", "'nowhere'"),
        setter("lem", "k0", "domain", "nowhere"),
    ),
    Case(
        "run-lattice-unknown",
        ("ocn.runs[0].lattice", "'big'"),
        setter("ocn", "runs", 0, "lattice", "big"),
    ),
    Case(
        "initial-from-unknown",
        ("lem.sweeps.seq.initial.from", "'fig9'", "not a key of lem.sweeps"),
        _sequenced("fig9"),
    ),
    Case(
        "initial-from-missing-case",
        ("lem.sweeps.seq.initial.from", "'fig2'", "m = 1, ci = 1000"),
        _sequenced("fig2", m=(1.0,)),
    ),
    Case(
        "initial-from-other-extent",
        ("lem.sweeps.seq.initial.from", "'fig2'", "spans 96 m x 96 m", "same domain"),
        _sequenced("fig2", nx=49, dx=3.0),
    ),
    Case("initial-from-cycle", ("lem.sweeps", "cycle", "fine_m0.5_ci1e1"), _sequence_cycle),
    Case(
        "initial-two-starts",
        ("lem.sweeps.", "fine_m0.5_ci1e3", "again", "seq", "another start"),
        _two_starts,
    ),
    Case(
        "initial-unknown-key",
        ("lem.sweeps.seq.initial", "unknown key"),
        lambda cfg: (_sequenced("fig2")(cfg), cfg["lem"]["sweeps"]["seq"]["initial"].update(x=1)),
    ),
    Case("run-twice", ("ocn.runs", "small_gamma1.5_min_seed1", "twice"), _duplicate_run),
    Case("fig1-case-not-run", ("figures.fig1", "ci = 10000"), setter("figures", "fig1", "ci", 1e4)),
    Case("fig4-case-not-run", ("figures.fig4", "m = 1"), setter("figures", "fig4", "m", 1.0)),
    Case("fig5-ci-not-run", ("figures.fig5", "ci = 100"), setter("figures", "fig5", "ci", 100)),
    Case(
        "fig5-m-no-ocn", ("figures.fig5.m", "1", "gamma = 0"), setter("figures", "fig5", "m", [1.0])
    ),
    Case(
        "fig3-lattice-unknown",
        ("figures.fig3.lattice", "'nosuch'"),
        setter("figures", "fig3", "lattice", "nosuch"),
    ),
    Case(
        "x-range-reversed",
        ("figures.fig6.x_range", "[276.0, 60.0]"),
        setter("figures", "fig6", "x_range", [276.0, 60.0]),
    ),
    Case(
        "x-range-outside",
        ("figures.fig6.x_range", "[60.0, 5000.0]"),
        setter("figures", "fig6", "x_range", [60.0, 5000.0]),
    ),
    Case(
        "x-range-negative",
        ("figures.fig6.x_range", "[-10.0, 60.0]"),
        setter("figures", "fig6", "x_range", [-10.0, 60.0]),
    ),
    Case(
        "x-range-no-column",
        ("figures.fig6.x_range", "[1.0, 2.0]", "interior column"),
        setter("figures", "fig6", "x_range", [1.0, 2.0]),
    ),
    Case(
        "fields-ci-not-run",
        ("figures.fig6.fields_ci", "1000"),
        setter("figures", "fig6", "fields_ci", [10, 1000]),
    ),
    Case(
        "ci-no-short-name",
        ("lem.sweeps.fig2.ci", "1234.56789012345"),
        setter("lem", "sweeps", "fig2", "ci", [10, 1234.56789012345]),
    ),
    Case("figS4-without-k0", ("figS4_k0_functional", "lem.k0"), deleter("lem", "k0")),
    Case(
        "figS6-without-stability",
        ("figS6_channelization_threshold", "stability.continuum"),
        deleter("stability"),
    ),
    Case(
        "stability-domain-unknown",
        ("stability.continuum.domain", "'nowhere'"),
        setter("stability", "continuum", "domain", "nowhere"),
    ),
    Case(
        "stability-points-8",
        ("stability.continuum.points", "8", ">= 16"),
        setter("stability", "continuum", "points", 8),
    ),
    Case(
        "stability-m-zero",
        ("stability.continuum.m[0]", "0"),
        setter("stability", "continuum", "m", [0, 1.5]),
    ),
    Case(
        "stripe-cells-even",
        ("stability.discrete.runs[0].cells", "20", "odd"),
        setter("stability", "discrete", "runs", [{"cells": 20, "m": [1.5]}]),
    ),
    Case(
        "stripe-m-not-in-continuum",
        ("stability.discrete.runs[0].m", "1.0", "stability.continuum.m"),
        setter("stability", "discrete", "runs", [{"cells": 19, "m": [1.0]}]),
    ),
    # --- the resolution block
    Case(
        "resolution-unknown-key",
        ("resolution.dxs", "unknown key"),
        setter("resolution", "dxs", [1.0]),
    ),
    Case(
        "resolution-unknown-solver-key",
        ("resolution.solver.tolerance", "unknown key"),
        setter("resolution", "solver", {"tolerance": 1e-3}),
    ),
    Case(
        "resolution-domain-unknown",
        ("resolution.domain", "'nowhere'"),
        setter("resolution", "domain", "nowhere"),
    ),
    Case(
        "resolution-two-dx",
        ("resolution.dx", "[4.0, 2.0]"),
        setter("resolution", "dx", [4.0, 2.0]),
    ),
    Case(
        "resolution-dx-not-dividing",
        ("resolution.dx", "3 m", "40 m x extent"),
        setter("resolution", "dx", [4.0, 3.0, 2.0]),
    ),
    Case(
        "resolution-dx-negative",
        ("resolution.dx[1]", "-2"),
        setter("resolution", "dx", [4.0, -2.0, 1.0]),
    ),
    Case(
        "resolution-no-ring",
        ("resolution.dx", "at 20 m", "no ring"),
        setter("resolution", "dx", [20.0, 4.0, 2.0]),
    ),
    Case(
        "resolution-reference-not-run",
        ("resolution.reference_dx = 0.5", "not one of resolution.dx"),
        setter("resolution", "reference_dx", 0.5),
    ),
    Case(
        "resolution-beta-range-reversed",
        ("resolution.beta_range", "[20.0, 8.0]"),
        setter("resolution", "beta_range", [20.0, 8.0]),
    ),
    Case(
        "resolution-case-no-m",
        ("resolution.cases[0]", "'m'"),
        setter("resolution", "cases", [{"ci": 1000}]),
    ),
    Case(
        "resolution-case-twice",
        ("resolution.cases", "small_m0.5_ci1e3_dx4", "listed twice"),
        setter("resolution", "cases", [{"m": 0.5, "ci": 1000}, {"m": 0.5, "ci": 1e3}]),
    ),
    Case(
        "resolution-ci-no-short-name",
        ("resolution.cases", "1234.56789012345"),
        setter("resolution", "cases", [{"m": 0.5, "ci": 1234.56789012345}]),
    ),
    Case(
        "resolution-ring-fraction-half",
        ("resolution.ring_fraction", "0.5"),
        setter("resolution", "ring_fraction", 0.5),
    ),
    Case(
        "figS5-without-resolution",
        ("figS5_grid_convergence", "resolution"),
        deleter("resolution"),
    ),
    # --- grids too large for one job (landvar.resources)
    Case(
        "lem-grid-huge",
        ("domains.square", "nx = 1000000", "max_mem_mb = 16000"),
        setter("domains", "square", "nx", 1_000_000),
    ),
    Case(
        "ocn-lattice-huge",
        ("ocn.lattices.small", "nx = 10000000", "max_mem_mb"),
        setter("ocn", "lattices", "small", "nx", 10_000_000),
    ),
    Case(
        "max-mem-override",
        ("domains.square", "max_mem_mb = 1000"),
        args=("--config", "max_mem_mb=1000"),
    ),
    # --- the YAML text itself
    Case(
        "duplicate-key",
        ("config/config.yaml:", "'nx' is given twice"),
        text=lambda t: t.replace("    nx: 25\n", "    nx: 25\n    nx: 31\n", 1),
    ),
    Case(
        "duplicate-top-key",
        ("config/config.yaml:", "'seed' is given twice"),
        text=lambda t: t + "seed: 8\n",
    ),
    Case(
        "syntax-error",
        ("config/config.yaml:", "YAML syntax error"),
        text=lambda t: t.replace("m: [0.5, 1.5]", "m: [0.5, 1.5", 1),
    ),
    Case(
        "tab-indent",
        ("config/config.yaml:", "YAML syntax error"),
        text=lambda t: t.replace("    nx: 25", "\tnx: 25", 1),
    ),
    Case("top-level-list", ("config/config.yaml", "mapping"), text=lambda t: "- seed\n- 7\n"),
    # --- overrides on the command line
    Case("override-seed-negative", ("seed", "-1"), args=("--config", "seed=-1")),
    Case("override-seed-string", ("seed", "'abc'"), args=("--config", "seed=abc")),
    Case(
        "configfile-duplicate",
        ("extra.yaml:2:", "'seed' is given twice"),
        extra_file="seed: 3\nseed: 4\n",
    ),
]


def _run(root: Path, case: Case) -> tuple[Path, subprocess.CompletedProcess[str]]:
    if case.text is not None:
        work = make_workdir(root)
        (work / "config" / "config.yaml").write_text(case.text(TINY.read_text()))
    else:
        cfg = tiny_config()
        if case.edit is not None:
            case.edit(cfg)
        work = make_workdir(root, cfg)
    args = list(case.args)
    if case.extra_file is not None:
        (work / "extra.yaml").write_text(case.extra_file)
        args += ["--configfile", str(work / "extra.yaml")]
    return work, snakemake(work, "-n", "--cores", "1", *args, check=False, timeout=120)


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple]:
    root = tmp_path_factory.mktemp("bad-configs")
    with ThreadPoolExecutor(max_workers=3) as pool:
        futures = {c.id: pool.submit(_run, root / c.id, c) for c in CASES}
        return {name: f.result() for name, f in futures.items()}


def test_the_table_is_large_and_its_ids_unique() -> None:
    assert len(CASES) >= 60
    assert len({c.id for c in CASES}) == len(CASES)


def test_the_unedited_tiny_config_passes(tmp_path: Path) -> None:
    out = snakemake(make_workdir(tmp_path), "-n", "--cores", "1", "--quiet", check=False)
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_malformed_config_stops_before_any_job(outcomes: dict, case: Case) -> None:
    work, out = outcomes[case.id]
    text = out.stdout + out.stderr
    lines = [
        line
        for line in text.splitlines()
        if line.strip() and not line.startswith(SNAKEMAKE_NOTICES)
    ]
    assert out.returncode != 0, text
    assert "Traceback" not in text, text
    assert len(lines) == 1, text
    assert lines[0].startswith("config error: "), text
    for part in case.expect:
        assert part in lines[0], (part, lines[0])
    assert not (work / "results").exists() and not (work / "logs").exists()


def test_yaml_dump_of_the_table_is_unambiguous() -> None:
    """Every edited config survives YAML (NaN as .nan, inf as .inf), so a case tests what its
    edit says: dumping what was read back gives the same text."""
    for case in CASES:
        if case.edit is None:
            continue
        cfg = tiny_config()
        case.edit(cfg)
        text = yaml.safe_dump(cfg)
        assert yaml.safe_dump(yaml.safe_load(text)) == text, case.id
