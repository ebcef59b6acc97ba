"""``landvar claims``: the claims table from the diagnostics of every run."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from landvar.commands import _inputs as inputs

log = logging.getLogger("landvar.claims")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("diagnostics", nargs="+", help="files written by `landvar diagnose`")
    parser.add_argument("--out", required=True, help="claims netCDF (one row per claim)")
    parser.add_argument("--markdown", help="also write the table as Markdown here")
    parser.add_argument(
        "--stability",
        help="channelization threshold: `landvar stability-critical`'s file (continuum and "
        "discrete) or `landvar stability-lsa`'s (continuum only)",
    )
    parser.add_argument(
        "--resolution",
        nargs="+",
        default=[],
        help="grid convergence: `landvar resolution` files (one row per case)",
    )


def run(args: argparse.Namespace) -> int:
    # Every check first: output paths, the inputs (each once, each a complete diagnostics file)
    every_input = args.diagnostics + ([args.stability] if args.stability else []) + args.resolution
    inputs.check_output(args.out, inputs=every_input)
    if args.markdown:
        inputs.check_output(args.markdown, "--markdown", inputs=every_input)
        if inputs.same_file(Path(args.out), Path(args.markdown)):
            raise ValueError(f"--markdown {args.markdown}: is the --out file too")
    seen: set[str] = set()
    for path in args.diagnostics + args.resolution:
        key = str(Path(path).resolve())
        if key in seen:
            raise ValueError(f"{path}: given twice (each run must count once)")
        seen.add(key)

    import numpy as np
    import xarray as xr

    from landvar import io
    from landvar.variational import evaluate, render_markdown
    from landvar.variational.claims import rows_to_records
    from landvar.variational.dataset import dataset_to_diagnostics

    sources = [inputs.read(p, kind="diagnostics") for p in args.diagnostics]
    # whether each steady state reached its residual tolerance: required, never assumed
    converged = [
        inputs.flag(ds, p, "source_converged")
        for p, ds in zip(args.diagnostics, sources, strict=True)
    ]
    # A steady state that did not reach its residual tolerance is not a steady state of the
    # equation: it is listed, never measured.
    excluded = [
        f"{p} (max|R|/U = {float(ds.attrs['source_max_residual']):.2g})"
        for p, ds, ok in zip(args.diagnostics, sources, converged, strict=True)
        if not ok
    ]
    diags = [dataset_to_diagnostics(ds) for ds, ok in zip(sources, converged, strict=True) if ok]
    if excluded:
        log.warning("left out %d unconverged steady state(s): %s", len(excluded), excluded)
    if args.stability:
        lsa = inputs.read(
            args.stability, kind=("stability-lsa", "stability-critical"), option="--stability"
        )
        record = {name: np.asarray(var.values) for name, var in lsa.variables.items()}
        diags.append({**record, "kind": "stability-lsa"})
    studies = [inputs.read(p, kind="resolution", option="--resolution") for p in args.resolution]
    for ds in studies:
        # every grid is kept, converged or not: the row says when one did not
        record = {name: np.asarray(var.values) for name, var in ds.variables.items()}
        reasons = {k: str(v) for k, v in ds.attrs.items() if k.endswith("_reason")}
        case = {"case": str(ds.attrs["case"]), "m": ds.attrs["param_m"], "ci": ds.attrs["param_ci"]}
        diags.append({**record, **reasons, "kind": "resolution", **case})
    rows = evaluate(diags)
    records = rows_to_records(rows)
    columns = {}
    for key in records[0]:
        values = [r[key] for r in records]
        kind = "f8" if all(isinstance(v, float | int) for v in values) else str
        columns[key] = ("claim", np.asarray(values, dtype=kind))
    ds = xr.Dataset(columns)
    # the table's parameters are its inputs: their files and the hashes of what made them
    table_inputs = {
        "diagnostics": " ".join(str(p) for p in args.diagnostics),
        "diagnostics_params_sha256": " ".join(str(d.attrs.get("params_sha256")) for d in sources),
    }
    if args.stability:
        table_inputs["stability"] = str(args.stability)
        table_inputs["stability_params_sha256"] = str(lsa.attrs.get("params_sha256"))
    if args.resolution:
        table_inputs["resolution"] = " ".join(str(p) for p in args.resolution)
        table_inputs["resolution_params_sha256"] = " ".join(
            str(d.attrs.get("params_sha256")) for d in studies
        )
    ds = io.attach_parameters(ds, table_inputs)
    ds.attrs["excluded_unconverged"] = "; ".join(excluded) or "none"
    counts = {}
    for r in rows:
        counts[r.verdict] = counts.get(r.verdict, 0) + 1
    log.info("%d claims: %s", len(rows), ", ".join(f"{v} {k}" for k, v in sorted(counts.items())))
    note = ""
    if excluded:
        note = "Left out because their residual tolerance was not reached: " + "; ".join(excluded)
        note += ".\n\n"
    markdown = "# Claims of the paper, measured\n\n" + note + render_markdown(rows)
    # the table and its Markdown rendering appear together or not at all
    outputs = [args.out] + ([args.markdown] if args.markdown else [])
    with io.atomic_outputs(outputs) as temps:
        io.write_netcdf(ds, temps[0], kind="claims")
        if args.markdown:
            temps[1].write_text(markdown)
    return 0
