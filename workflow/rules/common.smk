# common.smk: config validation, case tables, path helpers, resources, rerun triggers.
#
# Paths in validate() and report captions are relative to THIS file; input/output paths are
# relative to the working directory (the repository root, or the --directory of a test run).

import hashlib
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from landvar.naming import lem_case, lem_d0_case, lem_k0_case, ocn_case

validate(config, "../schemas/config.schema.yaml")

SRC = Path(workflow.basedir) / "src" / "landvar"
# The interpreter running Snakemake has landvar installed; jobs use the same one.
PYTHON = sys.executable
LANDVAR = f"{PYTHON} -m landvar"


# --------------------------------------------------------------------- cross-field checks


def _require(condition, message):
    if not condition:
        raise WorkflowError(f"config: {message}")


for _name, _sweep in config["lem"]["sweeps"].items():
    _require(
        _sweep["domain"] in config["domains"],
        f"lem.sweeps.{_name}.domain {_sweep['domain']!r} is not a key of domains",
    )
for _key in ("no_diffusion", "no_erosion"):
    if _key in config["lem"]:
        _require(
            config["lem"][_key]["domain"] in config["domains"],
            f"lem.{_key}.domain is not a key of domains",
        )
for _i, _run in enumerate(config["ocn"]["runs"]):
    _require(
        _run["lattice"] in config["ocn"]["lattices"],
        f"ocn.runs[{_i}].lattice {_run['lattice']!r} is not a key of ocn.lattices",
    )


# --------------------------------------------------------------------- case tables


def _lem_cases():
    """case name -> parameters of every LEM run of the config (sweeps, then D = 0 runs)."""
    solver = config["lem"]["solver"]
    cases = {}
    for sweep_name, sweep in config["lem"]["sweeps"].items():
        domain = config["domains"][sweep["domain"]]
        for m in sweep["m"]:
            for ci in sweep["ci"]:
                name = lem_case(sweep["domain"], m, ci)
                cases.setdefault(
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
                        seed=config["seed"],
                        **domain,
                        **solver,
                    ),
                )["sweeps"].append(sweep_name)
    d0 = config["lem"].get("no_diffusion")
    if d0:
        domain = config["domains"][d0["domain"]]
        for m in d0["m"]:
            for seed in d0["seeds"]:
                name = lem_d0_case(d0["domain"], m, seed)
                cases[name] = dict(
                    name=name,
                    sweeps=["no_diffusion"],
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
    k0 = config["lem"].get("no_erosion")
    if k0:
        name = lem_k0_case(k0["domain"])
        cases[name] = dict(
            name=name,
            sweeps=["no_erosion"],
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


def _ocn_cases():
    """case name -> parameters of every OCN run of the config."""
    cases = {}
    for run in config["ocn"]["runs"]:
        seed = run.get("seed", 1)
        name = ocn_case(run["lattice"], run["gamma"], run["sense"], seed)
        _require(name not in cases, f"ocn.runs lists {name} twice")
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


LEM_CASES = _lem_cases()
OCN_CASES = _ocn_cases()


def lem_cases_of(sweep):
    """Case names of one sweep, in config order (m outer, ci inner)."""
    return [c["name"] for c in LEM_CASES.values() if sweep in c["sweeps"]]


def lem_case_for(domain, m, ci):
    name = lem_case(domain, m, ci)
    _require(name in LEM_CASES, f"figures refer to {name}, which no lem sweep runs")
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


def figure_paths(stem):
    return [f"figures/{stem}.{fmt}" for fmt in config["figures"]["formats"]]


# --------------------------------------------------------------------- figure inputs

FIG = config["figures"]
FIGURE_OPTIONS = f"--formats {' '.join(FIG['formats'])} --dpi {FIG['dpi']}"


def fig1_input(wildcards):
    f = FIG["fig1"]
    return lem_path(lem_case_for(f["domain"], f["m"], f["ci"]))


def fig3_inputs(wildcards):
    lattice = FIG["fig3"]["lattice"]
    names = [n for n, c in OCN_CASES.items() if c["lattice"] == lattice]
    _require(names, f"figures.fig3.lattice {lattice!r} has no ocn run")
    return [ocn_path(n) for n in names]


def fig4_input(wildcards):
    f = FIG["fig4"]
    return lem_path(lem_case_for(f["domain"], f["m"], f["ci"]))


def fig5_inputs(wildcards):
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
            f"figures.fig5 needs an ocn run on {f['lattice']} with gamma = {1 - m:g}, {sense}",
        )
        paths += [lem_path(lem_case_for(f["domain"], m, f["ci"])), ocn_path(nets[0])]
    return paths


# Supplementary figures read diagnostics only. The figure command selects the runs a panel
# shows with the claims' own predicates (landvar.variational.claims), so these lists are the
# runs that can appear; the CI threshold of negligible diffusion is not repeated here.


def _eroding_lem_cases(exclude_m1=False):
    return [
        n
        for n, c in LEM_CASES.items()
        if c["K"] != 0.0 and not (exclude_m1 and c["m"] == 1.0)
    ]


def figS1_inputs(wildcards):
    """Every eroding LEM run (the K = 0 run has no erosion identities)."""
    return [diagnostics_path(n) for n in _eroding_lem_cases()]


def figS2_inputs(wildcards):
    """Eroding LEM runs with m != 1 (J2 is constant for m = 1)."""
    names = _eroding_lem_cases(exclude_m1=True)
    _require(names, "figures.supplementary lists figS2, but no LEM run has m != 1")
    return [diagnostics_path(n) for n in names]


def figS3_inputs(wildcards):
    """Eroding LEM runs and OCNs with m = 1 - gamma != 1 (every reroute is neutral at m = 1)."""
    nets = [n for n, c in OCN_CASES.items() if c["gamma"] != 0.0]
    return figS2_inputs(wildcards) + [diagnostics_path(n) for n in nets]


def figS4_inputs(wildcards):
    """The K = 0 run."""
    names = [n for n, c in LEM_CASES.items() if c["K"] == 0.0]
    _require(names, "figures.supplementary lists figS4, which needs lem.no_erosion")
    return [diagnostics_path(n) for n in names]


def sweep_inputs(sweep):
    def inputs(wildcards):
        return [lem_path(c) for c in lem_cases_of(sweep)]

    return inputs


# --------------------------------------------------------------------- resources


def _nodes(case_table, case):
    c = case_table[case]
    return c["nx"] * c["ny"]


def diagnose_lem_options(wildcards):
    """``--x-window`` of Fig. 6 for the runs of the fig6 sweep: the mean profile, and the
    claim on its shape, are taken over the window the figure and the paper use."""
    case = LEM_CASES.get(wildcards.case, {})
    window = FIG.get("fig6", {}).get("x_range")
    if window and "fig6" in case.get("sweeps", []):
        return "--x-window {} {}".format(*window)
    return ""


def lem_mem_mb(wildcards):
    # Peak RSS of `landvar lem` (one sparse LU per step; /usr/bin/time -f %M, 5 steps) was
    # 0.39 GB at 256^2, 0.99 GB at 512^2 and 3.6 GB at 1024^2, i.e. ~3.4 kB per node;
    # `landvar diagnose` of the 1024^2 file peaked at 2.0 GB. A 1 GB floor for the
    # interpreter, numba and xarray plus twice that slope: 8 GB at 1024^2, 1.1 GB at 101^2.
    return int(1000 + _nodes(LEM_CASES, wildcards.case) / 150)


def lem_runtime(wildcards):
    # minutes; ~10 min at 1e4 nodes, ~50 min at 7e4, ~14 h at 1e6 (a 1024^2 run)
    return int(5 + _nodes(LEM_CASES, wildcards.case) / 1500)


def ocn_mem_mb(wildcards):
    return int(500 + _nodes(OCN_CASES, wildcards.net) / 1000)


def ocn_runtime(wildcards):
    return int(5 + _nodes(OCN_CASES, wildcards.net) / 5000)


# --------------------------------------------------------------------- rerun triggers


def code_hash(*subpackages):
    """Short hash of the sources a stage depends on (used in params: to trigger reruns).

    Snakemake sees the shell command, not the installed package; hashing exactly the
    subpackages a rule depends on reruns that stage, and only it, when its code changes.
    """
    digest = hashlib.sha256()
    for sub in subpackages:
        target = SRC / sub
        files = (
            sorted(target.rglob("*.py"))
            if target.is_dir()
            else [target.with_suffix(".py")]
        )
        for path in files:
            digest.update(path.relative_to(SRC).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def case_config_hash(case_table, case):
    """Hash of the config entries that define one case (its provenance ``config_sha256``).

    Only the case's own entries are hashed, so editing an unrelated key neither changes the
    file nor reruns the case.
    """
    import json

    text = json.dumps(case_table[case], sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


# --------------------------------------------------------------------- wildcards


def _alternatives(names):
    import re

    return "|".join(re.escape(n) for n in sorted(names)) or "(?!x)x"


# case: a LEM run, net: an OCN run; both enumerate the config's names exactly.
wildcard_constraints:
    case=_alternatives(LEM_CASES),
    net=_alternatives(OCN_CASES),
