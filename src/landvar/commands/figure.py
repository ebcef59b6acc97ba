"""``landvar figure``: render one of the paper's figures from landvar netCDF files.

Figures only read results; the little they compute (routing of a surface for Fig. 4, the fixed
exceedance fit for Fig. 5, mean profiles for Fig. 6) is display work on the stored fields. The
supplementary figures figS1–figS4 (variational checks) read ``landvar diagnose`` files only.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

log = logging.getLogger("landvar.figure")

FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5", "fig6", "figS1", "figS2", "figS3", "figS4")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "figure", choices=FIGURES, help="which figure of the paper (figS*: supplementary)"
    )
    parser.add_argument("inputs", nargs="+", help="netCDF inputs (see the figure's docstring)")
    parser.add_argument("--out", required=True, help="output path without suffix")
    parser.add_argument("--formats", nargs="+", default=["pdf", "png"], help="file formats")
    parser.add_argument("--dpi", type=int, default=200, help="raster resolution")
    parser.add_argument(
        "--x-range", type=float, nargs=2, default=(100.0, 600.0), help="fig6: x range [m]"
    )
    parser.add_argument(
        "--fields-ci", type=float, nargs="+", default=(10.0, 1000.0), help="fig6: CI of fields"
    )


def lem_state(path: str):
    """A :class:`~landvar.plotting.surfaces.SteadyState` and the run's parameters, from a file."""
    from landvar import io
    from landvar.plotting.surfaces import SteadyState

    ds = io.read_dataset(path, kind="lem")
    params = io.read_parameters(ds)
    x = ds["x"].values
    dx = float(x[1] - x[0])
    state = SteadyState(
        elevation=ds["elevation"].values,
        dx=dx,
        m=float(params["m"]),
        ci=_ci(params, ds.attrs),
        label=Path(path).stem,
    )
    return state, params, ds


def _ci(params: dict, attrs) -> float | None:
    """CI of a run as recorded by ``landvar lem``; None for D = 0 or K = 0 runs."""
    if float(params.get("D", 0.0)) == 0.0 or float(params.get("K", 0.0)) == 0.0:
        return None
    for key in ("ci", "channelization_index"):
        if key in attrs:
            return float(attrs[key])
    raise ValueError("the steady state records no channelization index")


def run(args: argparse.Namespace) -> int:
    from landvar.plotting.style import save_figure

    fig = globals()[f"_{args.figure}"](args)
    paths = [f"{args.out}.{fmt}" for fmt in args.formats]
    save_figure(fig, paths, dpi=args.dpi)
    log.info("wrote %s", ", ".join(paths))
    return 0


def _fig1(args):
    from landvar.plotting.surfaces import figure_surface_3d

    state, params, _ = lem_state(args.inputs[0])
    return figure_surface_3d(
        state, K=float(params["K"]), D=float(params["D"]), U=float(params["U"])
    )


def _fig2(args):
    from landvar.plotting.surfaces import figure_lem_grid

    return figure_lem_grid([lem_state(p)[0] for p in args.inputs])


def _fig3(args):
    from landvar import io
    from landvar.plotting.networks import figure_networks

    nets = []
    for path in args.inputs:
        ds = io.read_dataset(path, kind="ocn")
        params = io.read_parameters(ds)
        nets.append((ds["ocn_receiver"].values, ds["ocn_area"].values, params))
    return figure_networks(nets)


def _fig4(args):
    from landvar.grid import RasterGrid
    from landvar.plotting.coordinates import figure_coordinates, pick_segment
    from landvar.routing import accumulate, route_dinf, upstream_fraction

    state, _, _ = lem_state(args.inputs[0])
    grid = RasterGrid.like(state.elevation, state.dx)
    routing = route_dinf(state.elevation, grid)
    area = accumulate(routing, grid.cell_area)
    segment, centre = pick_segment(state.elevation, area, state.dx, width=6 * state.dx)
    catchment = upstream_fraction(routing, segment)
    return figure_coordinates(state.elevation, state.dx, catchment, segment, centre)


def _fig5(args):
    from landvar import io
    from landvar.plotting.distributions import AreaField, figure_area_distributions

    if len(args.inputs) % 2:
        raise ValueError("fig5 takes pairs of inputs: LEM steady state, then its OCN")
    pairs = []
    for lem_file, ocn_file in zip(args.inputs[::2], args.inputs[1::2], strict=True):
        state, _, lem_ds = lem_state(lem_file)
        ocn_ds = io.read_dataset(ocn_file, kind="ocn")
        ocn_params = io.read_parameters(ocn_ds)
        pairs.append(
            (
                state.m,
                AreaField("LEM", lem_ds["specific_catchment_area"].values, state.dx),
                AreaField(
                    f"OCN ($\\gamma={float(ocn_params['gamma']):g}$, {ocn_params['sense']})",
                    ocn_ds["ocn_specific_catchment_area"].values,
                    float(ocn_ds.attrs.get("dx", 1.0)),
                ),
            )
        )
    return figure_area_distributions(pairs)


def _fig6(args):
    from landvar.plotting.surfaces import figure_long_profiles

    states = [lem_state(p)[0] for p in args.inputs]
    return figure_long_profiles(states, tuple(args.x_range), list(args.fields_ci))


def diagnostics_records(paths) -> list[dict]:
    """Diagnostics dicts of ``landvar diagnose`` files, each with ``converged`` (whether its
    steady state reached the residual tolerance) and ``name`` (the file's stem)."""
    from landvar import io
    from landvar.variational.dataset import dataset_to_diagnostics

    records = []
    for path in paths:
        ds = io.read_dataset(path, kind="diagnostics")
        record = dataset_to_diagnostics(ds)
        record["converged"] = int(ds.attrs.get("source_converged", 1)) == 1
        record["name"] = Path(path).stem
        records.append(record)
    return records


def _figS1(args):
    from landvar.plotting.variational import figure_identity_residuals
    from landvar.variational.claims import REGISTRY

    tolerance = next(c.tolerance for c in REGISTRY if c.id == "identity-d0")
    return figure_identity_residuals(diagnostics_records(args.inputs), tolerance=tolerance)


def _figS2(args):
    from landvar.plotting.variational import figure_second_variation

    return figure_second_variation(diagnostics_records(args.inputs))


def _figS3(args):
    from landvar.plotting.variational import figure_dual_perturbations

    return figure_dual_perturbations(diagnostics_records(args.inputs))


def _figS4(args):
    from landvar.plotting.variational import figure_k0_functional

    return figure_k0_functional(diagnostics_records(args.inputs))
