"""``landvar resolution``: one case's steady states on every grid, their statistics in physical
units and the dx -> 0 analysis of each (observed order, Richardson limit, asymptotic or not,
the reference grid's error), written to one netCDF file.

The inputs are ``landvar lem`` files of one case: the same m, K, D, U and CI length over the
same physical domain, at three or more distinct dx. Every one is checked before any work. A
steady state that did not reach its residual tolerance is still measured; the file records it
per grid (``converged``) and in ``all_converged``, and the claims do not trust its analysis.
"""

from __future__ import annotations

import argparse
import logging
import math

from landvar.commands import _inputs as inputs

log = logging.getLogger("landvar.resolution")

#: parameters that must agree between the grids of one case (the physics does not change)
SHARED = ("m", "K", "D", "U")

#: the channel network's statistics of each grid (landvar.variational.channels: D8 network,
#: channels a > l/2), reported beside the convergence analysis for the claims of §2
NETWORK = (
    "channel_heads",
    "strahler_max",
    "bifurcation_angle_mean",
    "valley_width",
    "channel_length",
)

#: largest grid whose spectrum is computed by default: 401² (shift-invert on the augmented
#: area-coupled system; 201² takes ~17 s, its factorisation grows faster than the nodes)
STABILITY_MAX_NODES = 401 * 401


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--lem", nargs="+", required=True, help="`landvar lem` files of one case, one per dx"
    )
    parser.add_argument("--out", required=True, help="resolution netCDF to write")
    parser.add_argument("--case", required=True, help="name of the case (without dx)")
    parser.add_argument(
        "--channel-threshold",
        type=float,
        required=True,
        help="channel nodes have specific catchment area a >= this [m]",
    )
    parser.add_argument(
        "--beta-range",
        type=float,
        nargs=2,
        required=True,
        metavar=("X_MIN", "X_MAX"),
        help="range of a [m] over which beta of P(a >= x) is fitted",
    )
    parser.add_argument(
        "--reference-dx",
        type=float,
        default=1.0,
        help="the grid whose error against the limit is reported [m] (default 1, the paper's)",
    )
    parser.add_argument(
        "--stability-max-nodes",
        type=int,
        default=STABILITY_MAX_NODES,
        help="compute sigma_max (leading eigenvalue of the linearised model) of every converged"
        f" grid with at most this many nodes (default {STABILITY_MAX_NODES}; 0: none)",
    )
    parser.add_argument(
        "--ring-fraction",
        type=float,
        default=0.1,
        help="the valley-count ring lies this fraction of l in from the edges (default 0.1)",
    )
    inputs.add_config_hash_option(parser)


def _check_options(args: argparse.Namespace) -> None:
    inputs.check_options(
        args,
        {
            "channel_threshold": ("--channel-threshold", inputs.positive("m")),
            "reference_dx": ("--reference-dx", inputs.positive("m")),
        },
    )
    lo, hi = args.beta_range
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ValueError(f"--beta-range {lo:g} {hi:g}: must satisfy 0 < X_MIN < X_MAX [m]")
    if not 0 < args.ring_fraction < 0.5:
        raise ValueError(f"--ring-fraction {args.ring_fraction:g}: must be in (0, 0.5)")
    if args.stability_max_nodes < 0:
        raise ValueError(f"--stability-max-nodes {args.stability_max_nodes}: must be >= 0")
    if len(args.lem) < 3:
        raise ValueError(f"--lem: {len(args.lem)} file(s); the analysis needs at least 3 grids")


def _read_grids(args: argparse.Namespace):
    """Every input's dataset, grid, elevation and parameters, checked to be one case."""
    from landvar import io
    from landvar.grid import same_extent

    runs = []
    for path in args.lem:
        ds = inputs.read(path, kind="lem", option="--lem")
        grid, elevation = inputs.lem_grid(ds, f"--lem {path}")
        params = io.read_parameters(ds)
        if "ci_length" not in ds.attrs:
            raise ValueError(f"--lem {path}: records no ci_length (a run made from --ci)")
        runs.append((path, ds, grid, elevation, params))
    first_path, first_ds, first_grid, _, first = runs[0]
    length = float(first_ds.attrs["ci_length"])
    seen = {}
    for path, ds, grid, _, params in runs:
        for key in SHARED:
            if not math.isclose(float(params[key]), float(first[key]), rel_tol=1e-12):
                raise ValueError(
                    f"--lem {path}: {key} = {params[key]} but {first_path} has {first[key]}:"
                    " the grids of a case share their physics"
                )
        if not (float(params["D"]) > 0 and float(params["K"]) > 0):
            raise ValueError(f"--lem {path}: K and D must be > 0 (a steady state with a CI)")
        if not math.isclose(float(ds.attrs["ci_length"]), length, rel_tol=1e-12):
            raise ValueError(f"--lem {path}: CI length differs from {first_path}'s")
        if not same_extent(grid, first_grid):
            raise ValueError(
                f"--lem {path}: spans {grid.length_x:g} m x {grid.length_y:g} m, {first_path}"
                f" {first_grid.length_x:g} m x {first_grid.length_y:g} m: one domain per case"
            )
        key = round(grid.dx, 12)
        if key in seen:
            raise ValueError(f"--lem {path}: dx {grid.dx:g} m again (also {seen[key]})")
        seen[key] = path
    if not any(math.isclose(g.dx, args.reference_dx, rel_tol=1e-9) for _, _, g, _, _ in runs):
        raise ValueError(
            f"--reference-dx {args.reference_dx:g}: no input has this dx"
            f" ({', '.join(f'{g.dx:g}' for _, _, g, _, _ in runs)} m)"
        )
    runs.sort(key=lambda run: -run[2].dx)  # coarsest first
    return runs, length


def _relaxation_time(run) -> float:
    from landvar.lem import params_from_dataset

    return params_from_dataset(run[1]).relaxation_time()


def _sigma_max(elevation, ds, grid, converged: bool, max_nodes: int) -> float:
    """Leading growth rate [1/yr] of a converged grid's steady state (NaN if not computed)."""
    if not converged or grid.nx * grid.ny > max_nodes:
        return math.nan
    from landvar.lem import params_from_dataset, steady_state_spectrum

    spectrum = steady_state_spectrum(elevation, params_from_dataset(ds))
    log.info("dx %g m: sigma_max %.4g per yr", grid.dx, spectrum.sigma_max)
    return float(spectrum.sigma_max)


def _network_statistics(elevation, dx: float, length: float, reference_dx: float) -> dict:
    """:data:`NETWORK` of one grid's steady state; bifurcation angles over the same length on
    every grid (``ANGLE_REACH`` links of the reference grid). NaN if the D8 network has pits."""
    from landvar.variational.channels import (
        ANGLE_REACH,
        CHANNEL_FRACTION,
        channel_statistics,
        valley_width,
    )
    from landvar.variational.dual import d8_receivers

    try:
        receivers = d8_receivers(elevation, dx)
    except ValueError:  # interior pits: no steepest-descent network
        return dict.fromkeys(NETWORK, math.nan)
    threshold = CHANNEL_FRACTION * length
    reach = max(1, round(ANGLE_REACH * reference_dx / dx))
    stats = channel_statistics(receivers, elevation.shape, dx, threshold, reach=reach)
    stats.update(valley_width(elevation, receivers, dx, threshold))
    return {name: float(stats[name]) for name in NETWORK}


def run(args: argparse.Namespace) -> int:
    _check_options(args)
    inputs.check_output(args.out, inputs=args.lem)
    runs, length = _read_grids(args)

    import numpy as np
    import xarray as xr

    from landvar import io
    from landvar.resolution import STATISTICS, StatisticsSettings, analyse
    from landvar.resolution.statistics import ring_indices

    settings = StatisticsSettings(
        length=length,
        channel_threshold=args.channel_threshold,
        beta_range=tuple(args.beta_range),
        ring_fraction=args.ring_fraction,
    )
    ring = settings.ring_fraction * length
    for path, _, grid, _, _ in runs:
        try:
            ring_indices(grid.shape, int(round(ring / grid.dx)))
        except ValueError:
            raise ValueError(
                f"--lem {path}: {grid.ny} x {grid.nx} nodes at dx {grid.dx:g} m hold no ring"
                f" {ring:g} m in from the edges (--ring-fraction {args.ring_fraction:g})"
            ) from None

    from landvar.resolution import steady_state_statistics

    dx = [grid.dx for _, _, grid, _, _ in runs]
    table = {name: [] for name in STATISTICS}
    network = {name: [] for name in NETWORK}
    converged = []
    for path, ds, grid, elevation, _ in runs:
        stats = steady_state_statistics(elevation, grid.dx, settings)
        for name in STATISTICS:
            table[name].append(stats[name])
        for name, value in _network_statistics(
            elevation, grid.dx, length, args.reference_dx
        ).items():
            network[name].append(value)
        converged.append(inputs.flag(ds, path, "converged"))
        log.info(
            "%s (dx %g m): %s", path, grid.dx, ", ".join(f"{k} {v:.4g}" for k, v in stats.items())
        )
    results = analyse(dx, table, args.reference_dx)
    sigma = [
        _sigma_max(elevation, ds, grid, ok, args.stability_max_nodes)
        for (_, ds, grid, elevation, _), ok in zip(runs, converged, strict=True)
    ]

    variables = {
        "dx": ("grid", np.asarray(dx)),
        "nx": ("grid", np.asarray([g.nx for _, _, g, _, _ in runs], dtype=np.int64)),
        "ny": ("grid", np.asarray([g.ny for _, _, g, _, _ in runs], dtype=np.int64)),
        "converged": ("grid", np.asarray(converged, dtype=np.int8)),
        "max_residual": (
            "grid",
            np.asarray([float(ds["max_residual"].values) for _, ds, _, _, _ in runs]),
        ),
        "sigma_max": ("grid", np.asarray(sigma, dtype=float)),
        "relaxation_time": ((), _relaxation_time(runs[0])),
        "all_converged": ((), np.int8(all(converged))),
        "reference_dx": ((), float(args.reference_dx)),
        "channel_threshold": ((), settings.channel_threshold),
        "beta_x_min": ((), settings.beta_range[0]),
        "beta_x_max": ((), settings.beta_range[1]),
        "ring_distance": ((), ring),
        "length": ((), length),
    }
    for name in NETWORK:
        variables[f"network_{name}"] = ("grid", np.asarray(network[name], dtype=float))
    reasons = {}
    for name in STATISTICS:
        convergence, error = results[name]
        variables[name] = ("grid", np.asarray(table[name], dtype=float))
        variables[f"{name}_order"] = ((), convergence.order)
        variables[f"{name}_limit"] = ((), convergence.limit)
        variables[f"{name}_asymptotic"] = ((), np.int8(convergence.asymptotic))
        variables[f"{name}_reference_error"] = ((), error)
        reasons[f"{name}_reason"] = convergence.reason or "asymptotic"
    out = xr.Dataset(variables)
    first = runs[0][4]
    params = {
        "m": float(first["m"]),
        "ci": float(first["K"]) * length ** (float(first["m"]) + 1) / float(first["D"]),
        "K": float(first["K"]),
        "D": float(first["D"]),
        "U": float(first["U"]),
        "length": length,
        "dx": dx,
        "channel_threshold": settings.channel_threshold,
        "beta_range": list(settings.beta_range),
        "reference_dx": float(args.reference_dx),
        "ring_fraction": settings.ring_fraction,
        "sources": " ".join(str(path) for path, _, _, _, _ in runs),
        "sources_params_sha256": " ".join(
            str(ds.attrs["params_sha256"]) for _, ds, _, _, _ in runs
        ),
    }
    out = io.attach_parameters(out, params, args.config_sha256)
    out.attrs.update(reasons)
    out.attrs["case"] = args.case
    stopped = [f"{g.dx:g} m" for (_, _, g, _, _), ok in zip(runs, converged, strict=True) if not ok]
    out.attrs["analysis_note"] = (
        f"not trusted: the steady state at dx = {', '.join(stopped)} did not converge"
        if stopped
        else "every grid's steady state converged"
    )
    io.write_dataset(out, args.out, kind="resolution")
    for name in STATISTICS:
        convergence, error = results[name]
        log.info(
            "%s: p = %.3g, limit %.4g, %s, error at dx %g m: %.3g",
            name,
            convergence.order,
            convergence.limit,
            convergence.reason or "asymptotic",
            args.reference_dx,
            error,
        )
    if not all(converged):
        log.warning(
            "%s: some steady states did not converge; the analysis is not trusted", args.case
        )
    return 0
