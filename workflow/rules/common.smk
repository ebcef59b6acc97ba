# common.smk: config validation, case tables, path helpers, resources, rerun triggers.
#
# Paths in report captions are relative to THIS file; input/output paths are relative to the
# working directory (the repository root, or the --directory of a test run). A malformed
# config stops the run here, before any job, with one line naming the key (config_error).

import hashlib
import json
import sys
from pathlib import Path

from snakemake.utils import validate

from landvar import resources
from landvar.config import ConfigError, check_finite, check_schema, load_schema
from landvar.naming import FIGURES as FIGURE_STEMS
from landvar.naming import (
    is_supplementary,
    lem_case,
    lem_d0_case,
    lem_k0_case,
    ocn_case,
    stripe_case,
)
from landvar.sources import command_hashes

# The interpreter running Snakemake has landvar installed; jobs use the same one.
PYTHON = sys.executable
LANDVAR = f"{PYTHON} -m landvar"
# Every job's thread pools sized to its `threads:`. numba, OpenBLAS and OpenMP default to every
# core, so jobs that Snakemake schedules side by side, one core each, would oversubscribe the
# machine.
PIN_THREADS = "NUMBA_NUM_THREADS={threads} OPENBLAS_NUM_THREADS={threads} OMP_NUM_THREADS={threads} "


def config_error(message):
    """Stop the workflow with one line (no traceback) naming the key and the bad value."""
    sys.exit(f"config error: {message}")


def _require(condition, message):
    if not condition:
        config_error(message)


SCHEMA = Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml"
try:
    check_finite(config)
    check_schema(config, load_schema(SCHEMA))
except ConfigError as _exc:
    config_error(_exc)
validate(config, str(SCHEMA))  # passes now; fills in the schema's defaults


# --------------------------------------------------------------------- cross-field checks


for _name, _sweep in config["lem"]["sweeps"].items():
    _require(
        _sweep["domain"] in config["domains"],
        f"lem.sweeps.{_name}.domain = {_sweep['domain']!r}: not a key of domains",
    )
for _key in ("d0", "k0"):
    if _key in config["lem"]:
        _require(
            config["lem"][_key]["domain"] in config["domains"],
            f"lem.{_key}.domain = {config['lem'][_key]['domain']!r}: not a key of domains",
        )
_lsa = config["stability"].get("continuum")
if _lsa:
    _require(
        _lsa["domain"] in config["domains"],
        f"stability.continuum.domain = {_lsa['domain']!r}: not a key of domains",
    )
_stripe = config["stability"].get("discrete")
if _stripe:
    _require(
        _lsa, "stability.discrete needs stability.continuum (its width l and the merge)"
    )
    _seen = set()
    for _k, _res in enumerate(_stripe["runs"]):
        _where = f"stability.discrete.runs[{_k}]"
        _require(
            _res["cells"] % 2 == 1,
            f"{_where}.cells = {_res['cells']}: must be odd (the divide falls between two rows)",
        )
        _require(
            _res["cells"] not in _seen,
            f"{_where}.cells = {_res['cells']}: a second entry for this resolution",
        )
        _seen.add(_res["cells"])
        for _m in _res["m"]:
            _require(
                _m in _lsa["m"],
                f"{_where}.m: {_m!r} is not one of stability.continuum.m",
            )
    _require(
        _stripe["bracket"][0] < _stripe["bracket"][1],
        f"stability.discrete.bracket = {_stripe['bracket']}: need low < high",
    )
_study = config.get("resolution")
if _study:
    _require(
        _study["domain"] in config["domains"],
        f"resolution.domain = {_study['domain']!r}: not a key of domains",
    )
    _dom = config["domains"][_study["domain"]]
    _res_extent = ((_dom["nx"] - 1) * _dom["dx"], (_dom["ny"] - 1) * _dom["dx"])
    for _dx in _study["dx"]:
        for _axis, _span in zip(("x", "y"), _res_extent):
            _cells = _span / _dx
            _require(
                abs(_cells - round(_cells)) <= 1e-9 * _cells and round(_cells) >= 2,
                f"resolution.dx: {_dx:g} m does not divide the {_span:g} m {_axis} extent of"
                f" domain {_study['domain']!r} into two or more cells",
            )
        _ring = round(_study["ring_fraction"] * _dom["length"] / _dx)
        _require(
            _ring >= 1 and all(2 * _ring < round(_span / _dx) for _span in _res_extent),
            f"resolution.dx: at {_dx:g} m the ring {_study['ring_fraction']:g} l in from the"
            f" edges of domain {_study['domain']!r} is no ring of nodes",
        )
    _require(
        any(abs(_dx - _study["reference_dx"]) <= 1e-9 * _dx for _dx in _study["dx"]),
        f"resolution.reference_dx = {_study['reference_dx']:g}: not one of resolution.dx",
    )
    _require(
        _study["beta_range"][0] < _study["beta_range"][1],
        f"resolution.beta_range = {_study['beta_range']}: need low < high",
    )
for _i, _run in enumerate(config["ocn"]["runs"]):
    _require(
        _run["lattice"] in config["ocn"]["lattices"],
        f"ocn.runs[{_i}].lattice = {_run['lattice']!r}: not a key of ocn.lattices",
    )


# --------------------------------------------------------------------- case tables


def _lem_cases():
    """case name -> parameters of every LEM run of the config (sweeps, then D = 0 runs)."""
    solver = config["lem"]["solver"]
    cases = {}
    for sweep_name, sweep in config["lem"]["sweeps"].items():
        domain = config["domains"][sweep["domain"]]
        # the sweep's run of each (m, ci) with the config's seed, then one replicate per
        # extra seed (its own case name, seed offset like the D = 0 runs)
        replicates = [None] + list(sweep.get("extra_seeds", []))
        for m, ci, replicate in (
            (m, ci, r) for m in sweep["m"] for ci in sweep["ci"] for r in replicates
        ):
            try:
                name = lem_case(sweep["domain"], m, ci, replicate)
            except ValueError as exc:
                config_error(f"lem.sweeps.{sweep_name}.ci = {ci!r}: {exc}")
            start = sweep.get("initial", {}).get("from")
            if name in cases:
                _require(
                    cases[name].get("initial_from") == start,
                    f"lem.sweeps.{sweep_name}.initial: {name} is also run by sweep"
                    f" {cases[name]['sweeps'][0]!r} with another start",
                )
            case = cases.setdefault(
                name,
                dict(
                    name=name,
                    sweeps=[],
                    domain=sweep["domain"],
                    m=float(m),
                    ci=float(ci),
                    D=config["lem"]["D"],
                    K=None,
                    U=config["lem"]["U"],
                    seed=config["seed"] + (replicate or 0),
                    **domain,
                    **solver,
                ),
            )
            if replicate is not None:
                case["replicate"] = replicate
            case["sweeps"].append(sweep_name)
            if start is not None:
                # only sequenced cases carry the key, so adding it reruns nothing else
                case["initial_from"] = start
    d0 = config["lem"].get("d0")
    if d0:
        domain = config["domains"][d0["domain"]]
        for m in d0["m"]:
            for seed in d0["seeds"]:
                name = lem_d0_case(d0["domain"], m, seed)
                cases[name] = dict(
                    name=name,
                    sweeps=["d0"],
                    domain=d0["domain"],
                    m=float(m),
                    ci=None,
                    D=0.0,
                    K=d0["K"],
                    U=config["lem"]["U"],
                    seed=config["seed"] + seed,
                    **domain,
                    **solver,
                )
    k0 = config["lem"].get("k0")
    if k0:
        name = lem_k0_case(k0["domain"])
        cases[name] = dict(
            name=name,
            sweeps=["k0"],
            domain=k0["domain"],
            m=1.0,  # irrelevant without erosion; recorded for completeness
            ci=None,
            D=config["lem"]["D"],
            K=0.0,
            U=config["lem"]["U"],
            seed=config["seed"],
            **config["domains"][k0["domain"]],
            **solver,
        )
    return cases


def _resolution_cases():
    """case name -> parameters of every run of the resolution study: each (m, ci) of
    resolution.cases at each dx, on the extent and l of resolution.domain, D, U and the seed of
    the sweeps. Each run but the coarsest starts from the next coarser one (``initial_case``,
    the grid sequencing of ``lem --initial``). Marked ``study``: not diagnosed, not in the
    figures and claims of the sweeps."""
    if not _study:
        return {}
    domain = config["domains"][_study["domain"]]
    solver = {**config["lem"]["solver"], **_study.get("solver", {})}
    cases = {}
    for entry in _study["cases"]:
        coarser = None
        for dx in sorted(_study["dx"], reverse=True):
            try:
                name = lem_case(_study["domain"], entry["m"], entry["ci"], dx=dx)
            except ValueError as exc:
                config_error(f"resolution.cases: ci = {entry['ci']!r}: {exc}")
            _require(name not in cases, f"resolution.cases: {name} is listed twice")
            cases[name] = dict(
                name=name,
                sweeps=[],
                study="resolution",
                domain=_study["domain"],
                m=float(entry["m"]),
                ci=float(entry["ci"]),
                D=config["lem"]["D"],
                K=None,
                U=config["lem"]["U"],
                seed=config["seed"],
                nx=round((domain["nx"] - 1) * domain["dx"] / dx) + 1,
                ny=round((domain["ny"] - 1) * domain["dx"] / dx) + 1,
                dx=float(dx),
                length=domain["length"],
                **solver,
            )
            if coarser is not None:
                cases[name]["initial_case"] = coarser
            coarser = name
    return cases


def _ocn_cases():
    """case name -> parameters of every OCN run of the config."""
    cases = {}
    for run in config["ocn"]["runs"]:
        seed = run.get("seed", 1)
        name = ocn_case(run["lattice"], run["gamma"], run["sense"], seed)
        _require(name not in cases, f"ocn.runs: {name} is listed twice")
        cases[name] = dict(
            name=name,
            lattice=run["lattice"],
            gamma=float(run["gamma"]),
            sense=run["sense"],
            seed=config["seed"] + seed,
            patience=config["ocn"]["patience"],
            initial=config["ocn"]["initial"],
            link_length=config["ocn"]["link_length"],
            **config["ocn"]["lattices"][run["lattice"]],
        )
    return cases


def _extent(case):
    """Physical size of a case's domain [m]: x extent, y extent, CI length."""
    return (
        (case["nx"] - 1) * case["dx"],
        (case["ny"] - 1) * case["dx"],
        case["length"],
    )


def _resolve_starts(cases):
    """Give each case of a sweep with ``initial: {from: <sweep>}`` its ``initial_case``: the
    case of the same (m, ci) in that sweep, over the same physical domain (grid sequencing
    or continuation). Refuses unknown sweeps, missing (m, ci), other extents and cycles.
    """
    sweeps = config["lem"]["sweeps"]
    for case in cases.values():
        source = case.get("initial_from")
        if source is None:
            continue
        key = f"lem.sweeps.{case['sweeps'][0]}.initial.from = {source!r}"
        _require(source in sweeps, f"{key}: not a key of lem.sweeps")
        replicate = case.get("replicate")
        start = lem_case(sweeps[source]["domain"], case["m"], case["ci"], replicate)
        seed_text = f", seed {replicate}" if replicate is not None else ""
        _require(
            start in cases and source in cases[start]["sweeps"],
            f"{key}: that sweep has no run with m = {case['m']:g}, ci = {case['ci']:g}"
            + seed_text,
        )
        other = cases[start]
        mine, theirs = _extent(case), _extent(other)
        _require(
            all(abs(a - b) <= 1e-9 * max(abs(a), 1.0) for a, b in zip(mine, theirs)),
            f"{key}: domain {other['domain']!r} spans {theirs[0]:g} m x {theirs[1]:g} m"
            f" (length {theirs[2]:g} m), domain {case['domain']!r} {mine[0]:g} m x"
            f" {mine[1]:g} m (length {mine[2]:g} m): a start must cover the same domain",
        )
        case["initial_case"] = start
    for name in cases:
        seen, current = [name], cases[name].get("initial_case")
        while current is not None:
            _require(
                current not in seen,
                f"lem.sweeps: the initial.from links form a cycle ({' -> '.join(seen + [current])})",
            )
            seen.append(current)
            current = cases[current].get("initial_case")
    return cases


LEM_CASES = _resolve_starts({**_lem_cases(), **_resolution_cases()})
#: the LEM runs whose diagnostics the claims and the supplementary figures read (not the
#: resolution study's, which have their own analysis)
DIAGNOSED_LEM_CASES = [n for n, c in LEM_CASES.items() if "study" not in c]
OCN_CASES = _ocn_cases()


#: resolution case (name without dx) -> its runs' LEM case names, coarsest grid first
RESOLUTION_CASES = {}
for _name, _c in LEM_CASES.items():
    if _c.get("study") == "resolution":
        RESOLUTION_CASES.setdefault(
            lem_case(_c["domain"], _c["m"], _c["ci"]), []
        ).append(_name)


def lem_cases_of(sweep, replicates=False):
    """Case names of one sweep, in config order (m outer, ci inner); with ``replicates`` its
    extra-seed runs too (the figures show the config seed's runs, the claims read all).
    """
    return [
        c["name"]
        for c in LEM_CASES.values()
        if sweep in c["sweeps"] and (replicates or "replicate" not in c)
    ]


def lem_initial_input(wildcards):
    """The steady state a sequenced case starts from (none for a random start)."""
    start = LEM_CASES[wildcards.case].get("initial_case")
    return [] if start is None else [lem_path(start)]


def lem_initial_args(wildcards):
    """``--initial FILE`` of ``landvar lem`` for a sequenced case, else nothing."""
    return " ".join(f"--initial {path}" for path in lem_initial_input(wildcards))


def lem_case_for(key, domain, m, ci):
    """The LEM case a figure shows; ``key`` is the config key that asks for it."""
    name = lem_case(domain, m, ci)
    _require(
        name in LEM_CASES,
        f"{key} = (domain {domain!r}, m = {m:g}, ci = {ci:g}): no lem sweep runs {name}",
    )
    return name


# --------------------------------------------------------------------- CLI arguments


def _options(values):
    """``--key value`` pairs for the landvar CLI (None values are left out)."""
    parts = []
    for key, value in values.items():
        if value is None:
            continue
        if isinstance(value, bool):
            value = str(value).lower()
        parts.append(
            f"--{key} {value!r}" if isinstance(value, str) else f"--{key} {value}"
        )
    return " ".join(parts)


def lem_params_args(wildcards):
    """Options of ``landvar lem-params`` for one LEM case."""
    c = LEM_CASES[wildcards.case]
    return _options(
        {
            "nx": c["nx"],
            "ny": c["ny"],
            "dx": c["dx"],
            "m": c["m"],
            "ci": c["ci"],
            "length": c["length"] if c["ci"] is not None else None,
            "K": c["K"],
            "D": c["D"],
            "U": c["U"],
            "seed": c["seed"],
            "perturbation": c["perturbation"],
            "tol": c["tolerance"],
            "max-steps": c["max_steps"],
            "max-wall-time": c["max_wall_seconds"],
            "config-sha256": case_config_hash(LEM_CASES, wildcards.case),
        }
    )


def ocn_params_args(wildcards):
    """Options of ``landvar ocn-params`` for one OCN run."""
    c = OCN_CASES[wildcards.net]
    return _options(
        {
            "nx": c["nx"],
            "ny": c["ny"],
            "gamma": c["gamma"],
            "sense": c["sense"],
            "seed": c["seed"],
            "patience": c["patience"],
            "initial": c["initial"],
            "link-length": int(c["link_length"]),
            "config-sha256": case_config_hash(OCN_CASES, wildcards.net),
        }
    )


# --------------------------------------------------------------------- paths


def lem_params_path(case):
    return f"results/params/lem/{case}.nc"


def lem_path(case):
    return f"results/lem/{case}.nc"


def ocn_params_path(case):
    return f"results/params/ocn/{case}.nc"


def ocn_path(case):
    return f"results/ocn/{case}.nc"


def diagnostics_path(case):
    return f"results/diagnostics/{case}.nc"


def resolution_path(study):
    return f"results/resolution/{study}.nc"


def resolution_inputs(wildcards):
    """The LEM files of one resolution case, coarsest grid first."""
    return [lem_path(n) for n in RESOLUTION_CASES[wildcards.study]]


def resolution_args(wildcards):
    """Options of ``landvar resolution`` for one case, from the resolution block."""
    entries = {
        "runs": RESOLUTION_CASES[wildcards.study],
        **{
            k: _study[k]
            for k in (
                "channel_threshold",
                "beta_range",
                "reference_dx",
                "ring_fraction",
            )
        },
    }
    digest = case_config_hash({"resolution": entries}, "resolution")
    return (
        f"--case {wildcards.study} --channel-threshold {_study['channel_threshold']}"
        f" --beta-range {_study['beta_range'][0]} {_study['beta_range'][1]}"
        f" --reference-dx {_study['reference_dx']} --ring-fraction {_study['ring_fraction']}"
        f" --config-sha256 {digest}"
    )


def resolution_mem_mb(wildcards):
    """The finest grid's LEM estimate (each grid is read and routed in turn)."""
    return max(
        resources.lem_memory_mb(*_grid(LEM_CASES, n))
        for n in RESOLUTION_CASES[wildcards.study]
    )


#: every resolution case's analysis, which the claims and figS5 read
RESOLUTION_RESULTS = [resolution_path(c) for c in RESOLUTION_CASES]


#: the continuum stability analysis' file, built when the config has stability.continuum
STABILITY_LSA = "results/stability/lsa.nc"
HAS_STABILITY_LSA = bool(_lsa)


def stability_lsa_args(wildcards):
    """Options of ``landvar stability-lsa`` from ``stability.continuum``."""
    c = config["stability"]["continuum"]
    entries = dict(c, length=config["domains"][c["domain"]]["length"])
    digest = case_config_hash({"stability": entries}, "stability")
    return (
        f"--m {' '.join(str(m) for m in c['m'])}"
        f" --ci-curve {' '.join(str(ci) for ci in c['ci_curve'])}"
        f" --points {c['points']} --length {entries['length']} --config-sha256 {digest}"
    )


#: the discrete thresholds, one file per (m, cells), and their merge with the continuum's
STRIPE_CASES = (
    {
        stripe_case(m, r["cells"]): {
            "m": m,
            "cells": r["cells"],
            "ci_curve": r.get("ci_curve", []),
        }
        for r in _stripe["runs"]
        for m in r["m"]
    }
    if _stripe
    else {}
)
STABILITY_CRITICAL = "results/stability/ci_critical.nc"
HAS_STABILITY_CRITICAL = bool(_stripe)


def stripe_path(case):
    return f"results/stability/{case}.nc"


def stability_discrete_args(wildcards):
    """Options of ``landvar stability-discrete`` for one (m, cells) from stability.discrete."""
    case = STRIPE_CASES[wildcards.case]
    d = config["stability"]["discrete"]
    width = config["domains"][config["stability"]["continuum"]["domain"]]["length"]
    curve = case["ci_curve"]
    entries = {
        "m": case["m"],
        "cells": case["cells"],
        "width": width,
        "D": config["lem"]["D"],
        "U": config["lem"]["U"],
        "ci_curve": curve,
        **{
            k: d[k]
            for k in (
                "period",
                "bracket",
                "scan",
                "rtol",
                "dt",
                "t_end",
                "dt_curve",
                "t_end_curve",
                "seed",
            )
        },
    }
    digest = case_config_hash({"stability": entries}, "stability")
    return (
        f"--m {case['m']} --cells {case['cells']} --width {width} --period {d['period']}"
        f" --bracket {d['bracket'][0]} {d['bracket'][1]}"
        f" --scan {' '.join(str(v) for v in d['scan'])} --rtol {d['rtol']}"
        + (f" --ci-curve {' '.join(str(c) for c in curve)}" if curve else "")
        + f" --dt {d['dt']} --t-end {d['t_end']} --dt-curve {d['dt_curve']}"
        f" --t-end-curve {d['t_end_curve']} --seed {d['seed']}"
        f" --D {config['lem']['D']} --U {config['lem']['U']} --config-sha256 {digest}"
    )


def stability_results():
    """What the claims and figS6 read: the continuum file, and the merge when there is one."""
    return [STABILITY_LSA] + ([STABILITY_CRITICAL] if HAS_STABILITY_CRITICAL else [])


def figure_paths(stem):
    return [f"figures/{stem}.{fmt}" for fmt in config["figures"]["formats"]]


# --------------------------------------------------------------------- figure inputs
#
# Every figure's inputs are resolved here, while the workflow is parsed, so a figure that asks
# for a run the config does not make stops the run before any job (one line naming the key).

FIG = config["figures"]
FIGURE_OPTIONS = f"--formats {' '.join(FIG['formats'])} --dpi {FIG['dpi']}"


def _fig1_inputs():
    f = FIG["fig1"]
    return [lem_path(lem_case_for("figures.fig1", f["domain"], f["m"], f["ci"]))]


def _fig2_inputs():
    return [lem_path(c) for c in lem_cases_of("fig2")]


def _fig3_inputs():
    lattice = FIG["fig3"]["lattice"]
    names = [n for n, c in OCN_CASES.items() if c["lattice"] == lattice]
    _require(names, f"figures.fig3.lattice = {lattice!r}: no ocn run uses this lattice")
    return [ocn_path(n) for n in names]


def _fig4_inputs():
    f = FIG["fig4"]
    return [lem_path(lem_case_for("figures.fig4", f["domain"], f["m"], f["ci"]))]


def _fig5_inputs():
    """For each m: the LEM steady state, then the OCN with gamma = 1 - m (min if m < 1)."""
    f = FIG["fig5"]
    paths = []
    for m in f["m"]:
        sense = "min" if m < 1 else "max"
        nets = [
            n
            for n, c in OCN_CASES.items()
            if c["lattice"] == f["lattice"]
            and abs(c["gamma"] - (1 - m)) < 1e-12
            and c["sense"] == sense
        ]
        _require(
            nets,
            f"figures.fig5.m = {m:g}: no ocn run on {f['lattice']!r} with gamma = {1 - m:g},"
            f" sense {sense}",
        )
        case = lem_case_for("figures.fig5", f["domain"], m, f["ci"])
        paths += [lem_path(case), ocn_path(nets[0])]
    return paths


def _fig6_inputs():
    f = FIG["fig6"]
    cases = [LEM_CASES[c] for c in lem_cases_of("fig6")]
    x0, x1 = f["x_range"]
    for c in cases:
        width = (c["nx"] - 1) * c["dx"]
        inner = [i * c["dx"] for i in range(1, c["nx"] - 1) if x0 <= i * c["dx"] <= x1]
        _require(
            0 <= x0 < x1 <= width and inner,
            f"figures.fig6.x_range = {[x0, x1]}: must be increasing, within the {width:g} m of"
            f" domain {c['domain']!r} and hold an interior column",
        )
    ran = {c["ci"] for c in cases}
    for ci in f["fields_ci"]:
        _require(
            float(ci) in ran,
            f"figures.fig6.fields_ci: {ci:g} is not a ci of lem.sweeps.fig6"
            f" ({', '.join(f'{v:g}' for v in sorted(ran))})",
        )
    return [lem_path(c["name"]) for c in cases]


# Supplementary figures read diagnostics only. The figure command selects the runs a panel
# shows with the claims' own predicates (landvar.variational.claims), so these lists are the
# runs that can appear; the CI threshold of negligible diffusion is not repeated here.


def _eroding_lem_cases(exclude_m1=False):
    return [
        n
        for n in DIAGNOSED_LEM_CASES
        if LEM_CASES[n]["K"] != 0.0 and not (exclude_m1 and LEM_CASES[n]["m"] == 1.0)
    ]


def _figS1_inputs():
    """Every eroding LEM run (the K = 0 run has no erosion identities)."""
    return [diagnostics_path(n) for n in _eroding_lem_cases()]


def _figS2_inputs():
    """Eroding LEM runs with m != 1 (J2 is constant for m = 1)."""
    names = _eroding_lem_cases(exclude_m1=True)
    _require(
        names,
        "figures.supplementary lists figS2_second_variation: no LEM run has m != 1",
    )
    return [diagnostics_path(n) for n in names]


def _figS3_inputs():
    """Eroding LEM runs and OCNs with m = 1 - gamma != 1 (every reroute is neutral at m = 1)."""
    nets = [n for n, c in OCN_CASES.items() if c["gamma"] != 0.0]
    return _figS2_inputs() + [diagnostics_path(n) for n in nets]


def _figS4_inputs():
    """The K = 0 run."""
    names = [n for n, c in LEM_CASES.items() if c["K"] == 0.0]
    _require(
        names,
        "figures.supplementary lists figS4_k0_functional, which needs lem.k0",
    )
    return [diagnostics_path(n) for n in names]


def _figS5_inputs():
    """Every resolution run (the shaded reliefs), then every case's analysis."""
    _require(
        _study,
        "figures.supplementary lists figS5_grid_convergence, which needs resolution",
    )
    return [lem_path(n) for runs in RESOLUTION_CASES.values() for n in runs] + (
        RESOLUTION_RESULTS
    )


def _figS6_inputs():
    """The continuum stability analysis."""
    _require(
        _lsa,
        "figures.supplementary lists figS6_channelization_threshold, which needs"
        " stability.continuum",
    )
    return stability_results()


#: figure key (landvar.naming.FIGURES, the one list of figures) -> resolver of its inputs
_FIGURE_RESOLVERS = {
    "fig1": _fig1_inputs,
    "fig2": _fig2_inputs,
    "fig3": _fig3_inputs,
    "fig4": _fig4_inputs,
    "fig5": _fig5_inputs,
    "fig6": _fig6_inputs,
    "figS1": _figS1_inputs,
    "figS2": _figS2_inputs,
    "figS3": _figS3_inputs,
    "figS4": _figS4_inputs,
    "figS5": _figS5_inputs,
    "figS6": _figS6_inputs,
}
if set(_FIGURE_RESOLVERS) != set(FIGURE_STEMS):  # a figure added on one side only
    raise RuntimeError(
        "common.smk: figure resolvers and landvar.naming.FIGURES disagree:"
        f" {sorted(set(_FIGURE_RESOLVERS) ^ set(FIGURE_STEMS))}"
    )
#: figure stem -> resolver, for every figure of the package
FIGURE_RESOLVERS = {FIGURE_STEMS[k]: _FIGURE_RESOLVERS[k] for k in FIGURE_STEMS}
#: figure stem -> its input files, for every figure the default target builds
FIGURE_INPUTS = {
    stem: FIGURE_RESOLVERS[stem]()
    for key, stem in FIGURE_STEMS.items()
    if not is_supplementary(key) or stem in FIG["supplementary"]
}


def figure_inputs(stem):
    """Input files of one figure rule: resolved above, or (for a supplementary figure the
    config leaves out, asked for by name) when Snakemake needs them."""
    if stem in FIGURE_INPUTS:
        return FIGURE_INPUTS[stem]
    return lambda wildcards: FIGURE_RESOLVERS[stem]()


def figure_args(key):
    """Options of ``landvar figure <key>`` besides its inputs and --out."""
    args = FIGURE_OPTIONS
    fig1 = FIG["fig1"]
    fig1_case = lem_case(fig1["domain"], fig1["m"], fig1["ci"])
    if key == "fig2" and fig1_case in lem_cases_of("fig2"):
        # the paper's Fig. 2 caption: its panel (b) is the surface of Fig. 1
        args += " --paper-panel b {m} {ci}".format(**fig1)
    if key == "fig6":
        f = FIG["fig6"]
        args += " --x-range " + " ".join(str(v) for v in f["x_range"])
        args += " --fields-ci " + " ".join(str(v) for v in f["fields_ci"])
    return args


# --------------------------------------------------------------------- resources
#
# Memory and time come from landvar.resources, the model the CLI also checks its grids with.
# A run that cannot fit max_mem_mb stops the workflow here, not as a MemoryError in its job.


def _grid(case_table, case):
    c = case_table[case]
    return c["nx"], c["ny"]


def diagnose_lem_options(wildcards):
    """``--x-window`` of Fig. 6 for the runs of the fig6 sweep: the mean profile, and the
    claim on its shape, are taken over the window the figure and the paper use."""
    case = LEM_CASES.get(wildcards.case, {})
    window = FIG.get("fig6", {}).get("x_range")
    if window and "fig6" in case.get("sweeps", []):
        return "--x-window {} {}".format(*window)
    return ""


def lem_mem_mb(wildcards):
    return resources.lem_memory_mb(*_grid(LEM_CASES, wildcards.case))


def lem_runtime(wildcards):
    c = LEM_CASES[wildcards.case]
    minutes = resources.lem_runtime_min(*_grid(LEM_CASES, wildcards.case))
    if "study" in c:
        # a resolution run may have a longer wall limit than its grid's estimate: the job
        # must outlast the solver's own limit, so that the run ends unconverged, not killed
        minutes = max(minutes, int(c["max_wall_seconds"] // 60) + 10)
    return minutes


def ocn_mem_mb(wildcards):
    return resources.ocn_memory_mb(*_grid(OCN_CASES, wildcards.net))


def ocn_runtime(wildcards):
    return resources.ocn_runtime_min(*_grid(OCN_CASES, wildcards.net))


MAX_MEM_MB = config["max_mem_mb"]
for _name, _c in LEM_CASES.items():
    _need = resources.lem_memory_mb(_c["nx"], _c["ny"])
    _require(
        _need <= MAX_MEM_MB,
        f"domains.{_c['domain']} (nx = {_c['nx']}, ny = {_c['ny']}): run {_name} needs about"
        f" {_need} MiB, more than max_mem_mb = {MAX_MEM_MB}",
    )
for _name, _c in OCN_CASES.items():
    _need = resources.ocn_memory_mb(_c["nx"], _c["ny"])
    _require(
        _need <= MAX_MEM_MB,
        f"ocn.lattices.{_c['lattice']} (nx = {_c['nx']}, ny = {_c['ny']}): run {_name} needs"
        f" about {_need} MiB, more than max_mem_mb = {MAX_MEM_MB}",
    )


# --------------------------------------------------------------------- rerun triggers
#
# Each rule's params carry command_hash(<its landvar command>): a hash of every package file
# that command imports, found from the sources (landvar.sources), so a change to any of them
# reruns the rule and a change elsewhere does not. All commands are hashed at once, reading
# and parsing each file once.
COMMAND_HASHES = command_hashes()


def command_hash(command):
    """landvar.sources.command_hash of ``command`` (one of the CLI's commands)."""
    return COMMAND_HASHES[command]


def case_config_hash(case_table, case):
    """Hash of the config entries that define one case (its provenance ``config_sha256``).

    Only the case's own entries are hashed, so editing an unrelated key neither changes the
    file nor reruns the case.
    """
    text = json.dumps(case_table[case], sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


# --------------------------------------------------------------------- targets and start-up

#: every file the paper's figures and claims are made from: a missing one is rebuilt
INTERMEDIATES = (
    [lem_params_path(c) for c in LEM_CASES]
    + [lem_path(c) for c in LEM_CASES]
    + [ocn_params_path(n) for n in OCN_CASES]
    + [ocn_path(n) for n in OCN_CASES]
    + [diagnostics_path(n) for n in [*DIAGNOSED_LEM_CASES, *OCN_CASES]]
    + RESOLUTION_RESULTS
    + ["results/claims.nc"]
    + ([STABILITY_LSA] if _lsa else [])
    + [stripe_path(c) for c in STRIPE_CASES]
    + ([STABILITY_CRITICAL] if HAS_STABILITY_CRITICAL else [])
)
ALL_TARGETS = (
    [p for stem in FIGURE_INPUTS for p in figure_paths(stem)]
    + ["figures/claims.md"]
    + INTERMEDIATES
)


onstart:
    # temporaries of writers killed before their rename (kill -9, a node lost): never
    # trusted, and deleted here, where Snakemake's lock guarantees no job of ours is writing
    from landvar.io import sweep_temporaries

    for _path in sweep_temporaries("results", "figures"):
        print(f"removed the leftover temporary {_path}", file=sys.stderr)


# --------------------------------------------------------------------- wildcards


def _alternatives(names):
    import re

    return "|".join(re.escape(n) for n in sorted(names)) or "(?!x)x"


# case: a LEM run, net: an OCN run, study: a resolution case; each enumerates the config's
# names exactly.
wildcard_constraints:
    case=_alternatives(LEM_CASES),
    net=_alternatives(OCN_CASES),
    study=_alternatives(RESOLUTION_CASES),
