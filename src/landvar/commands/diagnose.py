"""``landvar diagnose``: variational diagnostics of one LEM steady state or one OCN."""

from __future__ import annotations

import argparse
import logging

log = logging.getLogger("landvar.diagnose")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--lem", help="steady state written by `landvar lem`")
    source.add_argument("--ocn", help="network written by `landvar ocn`")
    parser.add_argument("--out", required=True, help="diagnostics netCDF to write")
    parser.add_argument(
        "--x-window",
        type=float,
        nargs=2,
        default=None,
        help="x range [m] of the mean elevation profile (default: all interior columns)",
    )
    parser.add_argument("--n-dual", type=int, default=2000, help="reroutes of the dual test")


def run(args: argparse.Namespace) -> int:
    from landvar import io
    from landvar.variational import diagnose_network, diagnose_steady_state
    from landvar.variational.dataset import diagnostics_to_dataset

    if args.lem:
        ds = io.read_dataset(args.lem, kind="lem")
        p = io.read_parameters(ds)
        x = ds["x"].values
        diag = diagnose_steady_state(
            ds["elevation"].values,
            float(x[1] - x[0]),
            float(p["m"]),
            float(p["K"]),
            float(p["D"]),
            float(p["U"]),
            length=float(ds.attrs["ci_length"]) if "ci_length" in ds.attrs else None,
            seed=int(p.get("seed", 0)),
            n_dual=args.n_dual,
            x_window=tuple(args.x_window) if args.x_window else None,
        )
        source = args.lem
        converged = int(ds["converged"].values) if "converged" in ds else 1
        residual = float(ds["max_residual"].values) if "max_residual" in ds else float("nan")
    else:
        ds = io.read_dataset(args.ocn, kind="ocn")
        p = io.read_parameters(ds)
        receivers = ds["ocn_receiver"].values
        diag = diagnose_network(
            receivers.ravel(),
            receivers.shape,
            float(p["gamma"]),
            sense=str(p["sense"]),
            seed=int(p.get("seed", 0)),
            n_dual=args.n_dual,
        )
        source = args.ocn
        converged, residual = 1, float("nan")
    out = diagnostics_to_dataset(diag)
    # whether the steady state reached its residual tolerance: the claims leave it out if not
    out.attrs["source_converged"] = converged
    out.attrs["source_max_residual"] = residual
    out = io.attach_parameters(out, p, ds.attrs.get("config_sha256"))
    out.attrs["source"] = str(source)
    out.attrs["source_params_sha256"] = ds.attrs.get("params_sha256", "")
    io.write_dataset(out, args.out, kind="diagnostics")
    log.info("wrote %d diagnostics of %s to %s", len(diag), source, args.out)
    return 0
