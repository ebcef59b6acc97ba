"""``landvar diagnose``: variational diagnostics of one LEM steady state or one OCN."""

from __future__ import annotations

import argparse
import logging
import math

from landvar.commands import _inputs as inputs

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
    from landvar.variational.diagnose import N_DUAL

    parser.add_argument(
        "--n-dual", type=int, default=N_DUAL, help=f"reroutes of the dual test ({N_DUAL})"
    )


def run(args: argparse.Namespace) -> int:
    # Every check first: options, output path, the input file and its grid; then the work.
    if args.n_dual < 1:
        raise ValueError(f"--n-dual {args.n_dual}: must be at least 1")
    if args.x_window is not None:
        x0, x1 = args.x_window
        if not (math.isfinite(x0) and math.isfinite(x1) and x0 < x1):
            raise ValueError(
                f"--x-window {x0:g} {x1:g}: must be two finite x values [m], the first smaller"
            )
    inputs.check_output(args.out, inputs=[args.lem or args.ocn])
    from landvar import io
    from landvar.exceedance import check_fit_possible

    if args.lem:
        option, source = "--lem", args.lem
        ds = inputs.read(source, kind="lem", option=option)
        grid, elevation = inputs.lem_grid(ds, f"{option} {source}")
        check_fit_possible(grid.shape, f"{option} {source}")
        p = io.read_parameters(ds)
        if args.x_window is not None:
            x0, x1 = args.x_window
            if not ((grid.x >= x0) & (grid.x <= x1)).any():
                raise ValueError(
                    f"--x-window {x0:g} {x1:g}: selects no column of {source} "
                    f"(x from 0 to {grid.length_x:g} m)"
                )
        # whether the steady state reached its residual tolerance: the claims leave it out if
        # not. Required in the file (io.LAYOUTS), never assumed.
        converged = int(inputs.flag(ds, source, "converged"))
        residual = float(ds["max_residual"].values)

        def compute():
            from landvar.variational import diagnose_steady_state

            return diagnose_steady_state(
                elevation,
                grid.dx,
                float(p["m"]),
                float(p["K"]),
                float(p["D"]),
                float(p["U"]),
                length=float(ds.attrs["ci_length"]) if "ci_length" in ds.attrs else None,
                seed=int(p["seed"]),
                n_dual=args.n_dual,
                x_window=tuple(args.x_window) if args.x_window else None,
                objective_history=(
                    ds["objective_history"].values if "objective_history" in ds else None
                ),
                physical_steps=int(ds.attrs.get("transient_steps", 0)),
            )
    else:
        option, source = "--ocn", args.ocn
        ds = inputs.read(source, kind="ocn", option=option)
        receivers = inputs.ocn_network(ds, f"{option} {source}")
        check_fit_possible(receivers.shape, f"{option} {source}")
        p = io.read_parameters(ds)
        # an OCN has no residual tolerance: any network is a valid one
        converged, residual = 1, float("nan")

        def compute():
            from landvar.variational import diagnose_network

            return diagnose_network(
                receivers.ravel(),
                receivers.shape,
                float(p["gamma"]),
                sense=str(p["sense"]),
                seed=int(p["seed"]),
                n_dual=args.n_dual,
            )

    from landvar.variational.dataset import diagnostics_to_dataset

    try:
        diag = compute()
    except ValueError as exc:  # what the diagnostics need of a grid beyond the checks above
        raise ValueError(f"{option} {source}: cannot be diagnosed: {exc}") from None
    out = diagnostics_to_dataset(diag)
    out.attrs["source_converged"] = converged
    out.attrs["source_max_residual"] = residual
    out = io.attach_parameters(out, p, ds.attrs.get("config_sha256"))
    out.attrs["source"] = str(source)
    out.attrs["source_params_sha256"] = ds.attrs["params_sha256"]
    io.write_dataset(out, args.out, kind="diagnostics")
    log.info("wrote %d diagnostics of %s to %s", len(diag), source, args.out)
    return 0
