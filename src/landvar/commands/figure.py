"""``landvar figure``: render one of the paper's figures from landvar netCDF files.

Figures only read results; the little they compute (routing of a surface for Fig. 4, the fixed
exceedance fit for Fig. 5, mean profiles for Fig. 6) is display work on the stored fields. The
supplementary figures figS1–figS4 (variational checks) read ``landvar diagnose`` files only,
figS5 (grid convergence) the ``landvar lem`` files of every resolution case at every dx and
the cases' ``landvar resolution`` files, figS6 (the channelization threshold) a ``landvar
stability-lsa`` file and optionally, after it, the ``landvar stability-critical`` file with the
discrete model's thresholds.
"""

from __future__ import annotations

import argparse
import logging
import math
from contextlib import contextmanager
from pathlib import Path

from landvar.commands import _inputs as inputs
from landvar.naming import FIGURES as FIGURE_STEMS

log = logging.getLogger("landvar.figure")

#: the figure keys (``landvar.naming.FIGURES`` holds the list and the file stems)
FIGURES = tuple(FIGURE_STEMS)

#: figures drawn from exactly one input
SINGLE = ("fig1", "fig4")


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
    parser.add_argument(
        "--paper-panel",
        nargs=3,
        action="append",
        metavar=("LETTER", "M", "CI"),
        help="fig2: a panel the paper's text names, e.g. 'b 0.5 1000' for the surface of Fig. 1 "
        "(repeatable; the paper's (j), m 1.5 and CI 1e5, is lettered whenever it is an input)",
    )


def lem_state(path: str):
    """A :class:`~landvar.plotting.surfaces.SteadyState` and the run's parameters, from a file.

    The file must be a complete ``landvar lem`` file on a valid grid (at least 3 x 3 nodes,
    even square spacing, finite elevation; :func:`landvar.commands._inputs.lem_grid`).
    """
    from landvar import io
    from landvar.plotting.surfaces import SteadyState

    ds = inputs.read(path, kind="lem")
    grid, elevation = inputs.lem_grid(ds, path)
    params = io.read_parameters(ds)
    state = SteadyState(
        elevation=elevation,
        dx=grid.dx,
        m=float(params["m"]),
        ci=_ci(params, ds.attrs),
        label=Path(path).stem,
    )
    return state, params, ds


def _ci(params: dict, attrs) -> float | None:
    """CI of a run as recorded by ``landvar lem``; None for D = 0 or K = 0 runs."""
    if float(params["D"]) == 0.0 or float(params["K"]) == 0.0:
        return None
    # "ci" (given with --ci) before "channelization_index" (required, with the default l)
    return float(attrs["ci"] if "ci" in attrs else attrs["channelization_index"])


def supported_formats() -> dict[str, str]:
    """File formats matplotlib can write here: suffix -> description."""
    from matplotlib.backend_bases import FigureCanvasBase

    return dict(FigureCanvasBase.get_supported_filetypes())


def output_paths(args: argparse.Namespace) -> list[str]:
    """The figure's files, after checking --formats, --dpi and --out (before any rendering)."""
    known = supported_formats()
    seen = set()
    for fmt in args.formats:
        if fmt.lower() not in known:
            raise ValueError(
                f"--formats {fmt}: matplotlib cannot write {fmt!r} "
                f"(it writes {', '.join(sorted(known))})"
            )
        if fmt.lower() in seen:
            raise ValueError(f"--formats {fmt}: given twice")
        seen.add(fmt.lower())
    if args.dpi <= 0:
        raise ValueError(f"--dpi {args.dpi}: must be > 0")
    suffix = Path(args.out).suffix[1:]
    if suffix.lower() in known:
        raise ValueError(
            f"--out {args.out}: give the path without suffix (the suffixes come from --formats)"
        )
    paths = [f"{args.out}.{fmt}" for fmt in args.formats]
    for path in paths:
        inputs.check_output(path, "--out", inputs=args.inputs)
    return paths


def check_input_count(args: argparse.Namespace) -> None:
    """Figures drawn from one input take exactly one; fig5 takes pairs."""
    n = len(args.inputs)
    if args.figure in SINGLE and n != 1:
        raise ValueError(f"{args.figure} takes one input (a LEM steady state), got {n}")
    if args.figure == "figS6" and n > 2:
        raise ValueError(
            f"figS6 takes a stability-lsa file and optionally a stability-critical file, got {n}"
        )
    if args.figure == "fig5" and n % 2:
        raise ValueError(
            f"fig5 takes pairs of inputs (LEM steady state, then its OCN), got {n} inputs"
        )


@contextmanager
def _drawing(args: argparse.Namespace):
    """A ValueError of the plotting code, said of the figure and its inputs."""
    try:
        yield
    except ValueError as exc:
        names = ", ".join(args.inputs[:3]) + (", ..." if len(args.inputs) > 3 else "")
        raise ValueError(f"{args.figure} of {names}: {exc}") from None


def run(args: argparse.Namespace) -> int:
    # Every check first: formats, dpi, output paths, number of inputs; the inputs themselves
    # are checked as each figure reads them, before it draws; nothing is written until the
    # whole figure is drawn, and then every format or none (save_figure).
    paths = output_paths(args)
    check_input_count(args)
    from landvar.plotting.style import save_figure

    fig = globals()[f"_{args.figure}"](args)
    save_figure(fig, paths, dpi=args.dpi)
    log.info("wrote %s", ", ".join(paths))
    return 0


def _fig1(args):
    from landvar.plotting.surfaces import figure_surface_3d

    state, params, _ = lem_state(args.inputs[0])
    with _drawing(args):
        return figure_surface_3d(
            state, K=float(params["K"]), D=float(params["D"]), U=float(params["U"])
        )


def _fig2(args):
    from landvar.plotting.surfaces import figure_lem_grid

    letters = {}
    for letter, m, ci in args.paper_panel or ():
        letters[letter] = (_panel_number(m, letter), _panel_number(ci, letter))
    states = [lem_state(p)[0] for p in args.inputs]
    with _drawing(args):
        return figure_lem_grid(states, letters)


def _panel_number(text: str, letter: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value <= 0:
        raise ValueError(f"--paper-panel {letter}: {text!r} must be a positive number")
    return value


def _fig3(args):
    from landvar import io
    from landvar.plotting.networks import figure_networks

    nets = []
    for path in args.inputs:
        ds = inputs.read(path, kind="ocn")
        receivers = inputs.ocn_network(ds, path)
        params = io.read_parameters(ds)
        nets.append((receivers, ds["ocn_area"].values, params))
    with _drawing(args):
        return figure_networks(nets)


def _fig4(args):
    from landvar.grid import RasterGrid
    from landvar.plotting.coordinates import figure_coordinates, pick_segment
    from landvar.routing import accumulate, route_dinf, upstream_fraction

    state, _, _ = lem_state(args.inputs[0])
    with _drawing(args):
        grid = RasterGrid.like(state.elevation, state.dx)
        routing = route_dinf(state.elevation, grid)
        area = accumulate(routing, grid.cell_area)
        segment, centre = pick_segment(state.elevation, area, state.dx, width=6 * state.dx)
        catchment = upstream_fraction(routing, segment)
        return figure_coordinates(state.elevation, state.dx, catchment, segment, centre)


def _fig5(args):
    from landvar import io
    from landvar.exceedance import check_fit_possible
    from landvar.plotting.distributions import AreaField, figure_area_distributions

    pairs = []
    for lem_file, ocn_file in zip(args.inputs[::2], args.inputs[1::2], strict=True):
        state, _, lem_ds = lem_state(lem_file)
        check_fit_possible(state.elevation.shape, lem_file)
        ocn_ds = inputs.read(ocn_file, kind="ocn")
        check_fit_possible(inputs.ocn_network(ocn_ds, ocn_file).shape, ocn_file)
        ocn_params = io.read_parameters(ocn_ds)
        pairs.append(
            (
                state.m,
                AreaField("LEM", lem_ds["specific_catchment_area"].values, state.dx),
                AreaField(
                    f"OCN ($\\gamma={float(ocn_params['gamma']):g}$, {ocn_params['sense']})",
                    ocn_ds["ocn_specific_catchment_area"].values,
                    float(ocn_ds.attrs["dx"]),
                ),
            )
        )
    with _drawing(args):
        return figure_area_distributions(pairs)


def _fig6(args):
    import numpy as np

    from landvar.plotting.surfaces import figure_long_profiles

    loaded = [lem_state(p) for p in args.inputs]
    states = [state for state, _, _ in loaded]
    x0, x1 = args.x_range
    if not (math.isfinite(x0) and math.isfinite(x1) and x0 < x1):
        raise ValueError(
            f"--x-range {x0:g} {x1:g}: must be two finite x values [m], the first smaller"
        )
    for path, state in zip(args.inputs, states, strict=True):
        x = np.arange(state.elevation.shape[1]) * state.dx
        if not ((x >= x0) & (x <= x1)).any():
            raise ValueError(
                f"--x-range {x0:g} {x1:g}: selects no column of {path} (x from 0 to {x[-1]:g} m)"
            )
    cis = sorted({s.ci for s in states if s.ci is not None})
    for ci in args.fields_ci[:2]:
        if float(ci) not in cis:
            have = ", ".join(f"{c:g}" for c in cis) or "none"
            raise ValueError(
                f"--fields-ci {ci:g}: no input has CI = {ci:g} (the inputs have {have})"
            )
    null = _unchannelled_relief(loaded)
    with _drawing(args):
        return figure_long_profiles(states, tuple(args.x_range), list(args.fields_ci), null)


def _unchannelled_relief(loaded):
    """(CI, relief [m]) of the 1-D unchannelled stripe profile over the inputs' CI range, in
    their U, D and l (None unless the runs share m, U, D and l): fig6 (d)'s null."""
    import numpy as np

    from landvar.variational.claims import unchannelled_profile

    runs = set()
    for state, p, ds in loaded:
        ny, nx = state.elevation.shape
        length = float(ds.attrs.get("ci_length", min(nx - 1, ny - 1) * state.dx))
        runs.add((float(p["m"]), float(p["U"]), float(p["D"]), length))
    cis = [state.ci for state, _, _ in loaded if state.ci is not None]
    if len(runs) != 1 or len(cis) < 2:
        return None
    ((m, U, D, length),) = runs
    ci = np.geomspace(min(cis), max(cis), 25)
    scale = U * length**2 / D  # H is in units of U l²/D
    return ci, np.array([scale * unchannelled_profile(float(c), m)[1] for c in ci])


def diagnostics_records(paths) -> list[dict]:
    """Diagnostics dicts of ``landvar diagnose`` files, each with ``converged`` (whether its
    steady state reached the residual tolerance) and ``name`` (the file's stem)."""
    from landvar.variational.dataset import dataset_to_diagnostics

    records = []
    for path in paths:
        ds = inputs.read(path, kind="diagnostics")
        record = dataset_to_diagnostics(ds)
        # required in the file (io.LAYOUTS), never assumed
        record["converged"] = inputs.flag(ds, path, "source_converged")
        record["name"] = Path(path).stem
        records.append(record)
    return records


def _figS1(args):
    from landvar.plotting.variational import figure_identity_residuals
    from landvar.variational.claims import REGISTRY

    tolerance = next(c.tolerance for c in REGISTRY if c.id == "identity-d0")
    records = diagnostics_records(args.inputs)
    with _drawing(args):
        return figure_identity_residuals(records, tolerance=tolerance)


def _figS2(args):
    from landvar.plotting.variational import figure_second_variation

    records = diagnostics_records(args.inputs)
    with _drawing(args):
        return figure_second_variation(records)


def _figS3(args):
    from landvar.plotting.variational import figure_dual_perturbations

    records = diagnostics_records(args.inputs)
    with _drawing(args):
        return figure_dual_perturbations(records)


def _figS4(args):
    from landvar.plotting.variational import figure_k0_functional

    records = diagnostics_records(args.inputs)
    with _drawing(args):
        return figure_k0_functional(records)


def _figS5(args):
    import numpy as np

    from landvar import io
    from landvar.plotting.resolution import figure_grid_convergence
    from landvar.resolution import STATISTICS

    lem_files, studies = {}, []
    for path in args.inputs:
        kind = inputs.read(path, kind=("lem", "resolution")).attrs["landvar_kind"]
        if kind == "lem":
            lem_files[Path(path).name] = path
        else:
            studies.append((path, inputs.read(path, kind="resolution")))
    if not studies:
        raise ValueError("figS5 takes `landvar resolution` files (and their LEM files), got none")
    cases = []
    for path, ds in studies:
        params = io.read_parameters(ds)
        surfaces = []
        for source in str(params["sources"]).split():
            name = Path(source).name
            if name not in lem_files:
                raise ValueError(f"{path}: its grid {source} is not among the inputs")
            lem_ds = inputs.read(lem_files[name], kind="lem")
            grid, elevation = inputs.lem_grid(lem_ds, lem_files[name])
            ok = inputs.flag(lem_ds, lem_files[name], "converged")
            surfaces.append((grid.dx, elevation, ok))
        record = {name: np.asarray(var.values) for name, var in ds.variables.items()}
        record.update(
            label=str(ds.attrs["case"]),
            m=float(params["m"]),
            ci=float(params["ci"]),
            reference_dx=float(ds["reference_dx"].values),
            surfaces=surfaces,
        )
        cases.append(record)
    with _drawing(args):
        return figure_grid_convergence(cases, STATISTICS)


def _figS6(args):
    from landvar.plotting.stability import figure_channelization_threshold

    lsa = inputs.read(args.inputs[0], kind="stability-lsa")
    critical = None
    if len(args.inputs) > 1:
        critical = inputs.read(args.inputs[1], kind="stability-critical")
    with _drawing(args):
        return figure_channelization_threshold(lsa, critical)
