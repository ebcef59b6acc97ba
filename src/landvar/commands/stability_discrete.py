"""``landvar stability-discrete``: CI_cr of the LEM's own discrete unchannelled stripe.

For one m and one resolution (``--cells`` across the stripe, so dx = l / cells): the CI where
the transient growth rate of a small perturbation of the x-invariant steady state changes sign,
first on a stripe ``--period`` widths long, then, after a scan of one-wavelength stripes at that
CI for the fastest period, on the stripe of that period (``landvar.stability.discrete.
stripe_threshold``); the transients at CI_cr (1 ∓ margin) that confirm it (one decays, one
grows); and the growth rate on the long stripe at the CI values of ``--ci-curve``,
extrapolated to dt → 0.
"""

from __future__ import annotations

import argparse
import logging
import time

from landvar.commands import _inputs as inputs

log = logging.getLogger("landvar.stability-discrete")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from landvar.stability.discrete import TransientSearch

    def default(name: str):
        return inputs.default_of(TransientSearch, name)

    parser.add_argument("--out", required=True, help="netCDF file to write")
    parser.add_argument("--m", type=float, required=True, help="area exponent m")
    parser.add_argument(
        "--cells",
        type=int,
        required=True,
        help="cells across the stripe, odd (the divide falls between two rows); dx = l / cells",
    )
    parser.add_argument(
        "--width", type=float, default=100.0, help="stripe width l [m] between the outlet rows"
    )
    parser.add_argument(
        "--period", type=float, default=2.0, help="length of the periodic stripe, in widths l"
    )
    inputs.bracket_option(parser, required=True)
    parser.add_argument(
        "--scan",
        type=float,
        nargs=3,
        default=(0.3, 0.6, 0.01),
        metavar=("FROM", "TO", "STEP"),
        help="one-wavelength stripes scanned for the fastest period, in widths l",
    )
    parser.add_argument(
        "--rtol", type=float, default=default("rtol"), help="relative tolerance of CI_cr (Brent)"
    )
    parser.add_argument(
        "--ci-curve",
        type=float,
        nargs="*",
        default=[],
        help="CI values at which the growth rate is tabulated (none: only CI_cr)",
    )
    parser.add_argument("--dt", type=float, default=5e-3, help="step of the threshold runs [l²/D]")
    parser.add_argument(
        "--dt-curve", type=float, default=1e-3, help="coarser step of the tabulated rates [l²/D]"
    )
    parser.add_argument(
        "--t-end", type=float, default=1.0, help="length of each threshold run [l²/D]"
    )
    parser.add_argument(
        "--t-end-curve", type=float, default=0.5, help="length of each tabulated run [l²/D]"
    )
    parser.add_argument(
        "--seed", type=int, default=default("seed"), help="seed of the random perturbation"
    )
    parser.add_argument(
        "--margin",
        type=float,
        default=default("margin"),
        help="relative offset of the confirming runs",
    )
    parser.add_argument("--D", type=float, default=0.005, help="diffusivity [m²/yr]")
    parser.add_argument("--U", type=float, default=0.01, help="uplift rate [m/yr]")
    inputs.add_config_hash_option(parser)


def _check(args: argparse.Namespace) -> None:
    rules = {
        "m": ("--m", inputs.positive()),
        "cells": ("--cells", inputs.at_least(3)),
        "width": ("--width", inputs.positive("m")),
        "period": ("--period", inputs.positive()),
        "dt": ("--dt", inputs.positive()),
        "dt_curve": ("--dt-curve", inputs.positive()),
        "t_end": ("--t-end", inputs.positive()),
        "t_end_curve": ("--t-end-curve", inputs.positive()),
        "seed": ("--seed", inputs.at_least(0)),
        "margin": ("--margin", inputs.open_unit),
        "rtol": ("--rtol", inputs.open_unit),
        "D": ("--D", inputs.positive("m2/yr")),
        "U": ("--U", inputs.positive("m/yr")),
    }
    inputs.check_options(args, rules)
    if args.cells % 2 == 0:
        raise ValueError(
            f"--cells {args.cells}: must be odd, so that the divide falls between two rows"
        )
    for value in args.ci_curve:
        if problem := inputs.positive()(value):
            raise ValueError(f"--ci-curve {inputs.show(value)}: {problem}")
    start, stop, step = args.scan
    if not (0 < start < stop and 0 < step <= stop - start):
        raise ValueError(
            f"--scan {' '.join(map(inputs.show, args.scan))}: need 0 < FROM < TO, 0 < STEP"
        )
    inputs.check_bracket(args.bracket)
    for flag, dt, t_end in (
        ("--dt", args.dt, args.t_end),
        ("--dt-curve", args.dt_curve, args.t_end_curve),
    ):
        if dt > t_end / 20:
            raise ValueError(f"{flag} {inputs.show(dt)}: at most 1/20 of the run's length")


def run(args: argparse.Namespace) -> int:
    _check(args)
    inputs.check_output(args.out)
    import numpy as np
    import xarray as xr

    from landvar import io
    from landvar.stability.discrete import (
        PeriodicStripe,
        TransientSearch,
        extrapolated_rate,
        stripe_threshold,
    )

    ny = args.cells + 1
    dx = args.width / args.cells
    nx = max(3, int(round(args.period * args.width / dx)))

    def stripe(ci: float, columns: int = nx) -> PeriodicStripe:
        return PeriodicStripe(ny, columns, args.width, args.m, ci, D=args.D, U=args.U)

    start, stop, step = args.scan
    scan = np.unique(np.round(np.arange(start, stop + step / 2, step) * args.width / dx))
    scan = scan[scan >= 3]  # a lattice wave needs 3 columns
    start_time = time.perf_counter()
    log.info(
        "m = %g: stripe %d x %d nodes (dx = %.4g m, periodic length %.4g m); scanning periods "
        "of %d-%d columns",
        args.m, ny, nx, dx, nx * dx, scan[0], scan[-1],
    )  # fmt: skip
    found = stripe_threshold(
        stripe,
        columns=nx,
        scan=scan.astype(int),
        bracket=tuple(args.bracket),
        search=TransientSearch(
            dt=args.dt, t_end=args.t_end, seed=args.seed, rtol=args.rtol, margin=args.margin
        ),
    )
    crit = found.critical
    log.info(
        "long stripe: CI_cr = %.5g; fastest one-wavelength stripe at that CI: %d columns "
        "(%.4g m, rate %.3g)",
        found.search.ci, found.columns, found.wavelength, float(np.max(found.scan_rates)),
    )  # fmt: skip
    log.info(
        "CI_cr = %.5g (%.1f s): rate %.3g at CI %.4g, %.3g at CI %.4g",
        crit.ci, time.perf_counter() - start_time, crit.below.rate,
        crit.ci * (1 - crit.margin), crit.above.rate, crit.ci * (1 + crit.margin),
    )  # fmt: skip
    curve = np.asarray(sorted(args.ci_curve), dtype=float)
    rates = np.empty((3, curve.size))
    for j, ci in enumerate(curve):
        rates[:, j] = extrapolated_rate(
            stripe(ci), dt=args.dt_curve, t_end=args.t_end_curve, seed=args.seed
        )
        log.info(
            "CI = %g: rate %.4g (dt %g: %.4g, dt %g: %.4g)",
            ci, rates[0, j], args.dt_curve, rates[1, j], args.dt_curve / 2, rates[2, j],
        )  # fmt: skip
    log.info("done in %.1f s", time.perf_counter() - start_time)
    scalar = ()
    ds = xr.Dataset(
        {
            "ci_critical_discrete": (scalar, crit.ci),
            "wavelength_discrete": (scalar, found.wavelength),
            "ci_critical_long": (scalar, found.search.ci),
            "scan_wavelength": (("scan",), found.scan_columns * dx),
            "scan_sigma": (("scan",), found.scan_rates),
            "ci_below": (scalar, crit.ci * (1 - crit.margin)),
            "ci_above": (scalar, crit.ci * (1 + crit.margin)),
            "sigma_below": (scalar, crit.below.rate),
            "sigma_above": (scalar, crit.above.rate),
            "sigma_discrete": (("ci",), rates[0]),
            "sigma_discrete_dt": (("ci",), rates[1]),
            "sigma_discrete_half": (("ci",), rates[2]),
        },
        coords={"ci": ("ci", curve)},
        attrs={
            "title": "channelization threshold of the discrete unchannelled stripe",
            "m": float(args.m),
            "dx": dx,
            "ny": ny,
            "nx": nx,
            "threshold_runs": found.search.evaluations + len(scan) + crit.evaluations,
            "critical_columns": found.columns,
        },
    )
    params = {
        "m": float(args.m),
        "cells": int(args.cells),
        "width": float(args.width),
        "period": float(args.period),
        "bracket": [float(b) for b in args.bracket],
        "ci_curve": [float(c) for c in curve],
        "dt": float(args.dt),
        "dt_curve": float(args.dt_curve),
        "t_end": float(args.t_end),
        "t_end_curve": float(args.t_end_curve),
        "seed": int(args.seed),
        "margin": float(args.margin),
        "scan": [float(v) for v in args.scan],
        "rtol": float(args.rtol),
        "D": float(args.D),
        "U": float(args.U),
    }
    ds = io.attach_parameters(ds, params, args.config_sha256)
    io.write_dataset(ds, args.out, kind="stability-discrete")
    return 0
