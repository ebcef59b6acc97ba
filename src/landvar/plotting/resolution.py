"""Supplementary Fig. S5: grid convergence of steady states.

Top: one row per case, its steady state at every dx side by side (shaded relief, the same
physical extent and one colour scale per row, elevation in metres). Below: each statistic of
:data:`landvar.resolution.STATISTICS` against dx on log axes, one line per case, with the
Richardson limit (dashed) where the three finest grids are in the asymptotic range and the
reference grid marked. Plain arrays and records in (already read by the caller), a
:class:`matplotlib.figure.Figure` out.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import colors, ticker
from matplotlib.figure import Figure
from numpy.typing import NDArray

from landvar.plotting.style import ELEVATION_CMAP, STYLE, hillshade, new_figure
from landvar.plotting.surfaces import ci_label

#: axis label of each statistic
LABELS = {
    "mean_elevation": "mean elevation [m]",
    "relief": "relief [m]",
    "hypsometric_integral": "hypsometric integral",
    "drainage_density": "drainage density [1/m]",
    "valley_count": "valleys crossing the l/10 ring",
    "max_area_ratio": "max a / l",
    "beta": r"$\beta$ of $P(a \geq x)$",
    "lattice_fraction": "lattice-scale fraction",
}


def _shade(ax, elevation: NDArray[np.float64], dx: float, vmax: float) -> None:
    import matplotlib

    ny, nx = elevation.shape
    extent = (0, (nx - 1) * dx, 0, (ny - 1) * dx)
    rgb = matplotlib.colormaps[ELEVATION_CMAP](np.clip(elevation / vmax, 0, 1))[..., :3]
    # the light in the physical units of the row, so every dx is lit alike
    shade = hillshade(elevation / vmax * max(extent) * 0.1, dx)[..., None]
    ax.imshow(rgb * (0.45 + 0.55 * shade), extent=extent, origin="lower", interpolation="nearest")
    ax.set_xticks([])
    ax.set_yticks([])


def figure_grid_convergence(
    cases: Sequence[Mapping[str, object]], statistics: Sequence[str]
) -> Figure:
    """Supplementary Fig. S5.

    Parameters
    ----------
    cases : sequence of mappings
        One per case: ``label`` (str), ``m``, ``ci``, ``reference_dx`` [m], ``surfaces`` (a list
        of (dx [m], elevation [m], converged) coarsest first) and, per statistic ``s`` of
        ``statistics``, ``s`` (values per grid, same order as ``dx``), ``dx``, ``s_limit``,
        ``s_asymptotic`` and ``s_order``; optionally ``sigma_max`` [1/yr] per grid and
        ``relaxation_time`` [yr] (an unstable grid's relief is titled so, in red).
    statistics : sequence of str
        The statistics to plot, one panel each.
    """
    with plt.rc_context(STYLE):  # axes made after new_figure get the style too
        return _build(cases, statistics)


def _build(cases: Sequence[Mapping[str, object]], statistics: Sequence[str]) -> Figure:
    if not cases:
        raise ValueError("no resolution case to draw")
    columns = max(len(c["surfaces"]) for c in cases)
    n_stat = len(statistics)
    stat_cols = 4
    stat_rows = -(-n_stat // stat_cols)
    width = 7.2
    relief_h = width / max(columns, stat_cols) * 1.05
    fig = new_figure(width, relief_h * len(cases) + 1.85 * stat_rows + 0.4)
    outer = fig.add_gridspec(
        2, 1, height_ratios=[relief_h * len(cases), 1.85 * stat_rows], hspace=0.3
    )
    top = outer[0].subgridspec(len(cases), columns + 1, width_ratios=[1] * columns + [0.05])
    import matplotlib

    cmap = matplotlib.colormaps[ELEVATION_CMAP]
    colours = matplotlib.colormaps["tab10"].colors
    for row, case in enumerate(cases):
        vmax = max(float(np.max(h)) for _, h, _ in case["surfaces"]) or 1.0
        for col, (dx, h, converged) in enumerate(case["surfaces"]):
            ax = fig.add_subplot(top[row, col])
            _shade(ax, h, dx, vmax)
            ny, nx = h.shape
            title = f"dx = {dx:g} m ({ny}×{nx})"
            sigma = np.asarray(case.get("sigma_max", [np.nan] * columns), dtype=float)
            tr = float(case.get("relaxation_time", np.nan))
            unstable = converged and col < sigma.size and sigma[col] > 0
            if not converged:
                title += "\nnot converged"
            elif unstable:
                title += f"\nunstable: σ_max t_r = {sigma[col] * tr:.3g}"
            ax.set_title(title, fontsize=7, color="red" if not converged or unstable else "black")
            if col == 0:
                ax.set_ylabel(f"{case['label']}\nm = {case['m']:g}, {ci_label(case['ci'])}")
        cax = fig.add_subplot(top[row, columns])
        fig.colorbar(
            matplotlib.cm.ScalarMappable(norm=colors.Normalize(0, vmax), cmap=cmap),
            cax=cax,
            label="h [m]",
        )
    bottom = outer[1].subgridspec(stat_rows, stat_cols, hspace=0.75, wspace=0.5)
    every_dx = sorted({float(h) for case in cases for h in np.asarray(case["dx"])})
    for k, name in enumerate(statistics):
        ax = fig.add_subplot(bottom[k // stat_cols, k % stat_cols])
        positive = True
        notes = []
        for j, case in enumerate(cases):
            dx = np.asarray(case["dx"], dtype=float)
            values = np.asarray(case[name], dtype=float)
            positive &= bool(np.all(values[np.isfinite(values)] > 0))
            colour = colours[j % len(colours)]
            ax.plot(dx, values, "o-", color=colour, ms=3, lw=1, label=case["label"])
            order = float(case[f"{name}_order"])
            asymptotic = bool(int(case[f"{name}_asymptotic"]))
            if asymptotic:
                ax.axhline(float(case[f"{name}_limit"]), color=colour, ls="--", lw=0.8)
            text = f"p = {order:.2g}" if np.isfinite(order) else "p: n/a"
            notes.append((text + ("" if asymptotic else " (not asympt.)"), colour))
            ax.axvline(float(case["reference_dx"]), color="0.6", ls=":", lw=0.8)
        ax.set_xscale("log")
        ax.xaxis.set_major_locator(ticker.FixedLocator(every_dx))
        ax.xaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_locator(ticker.NullLocator())
        if positive:
            ax.set_yscale("log")
            ax.yaxis.set_major_locator(ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:.3g}"))
            ax.yaxis.set_minor_locator(ticker.NullLocator())
            low, high = ax.get_ylim()
            if high / low < 3:  # a narrow range: a few plain ticks within it
                locator = ticker.MaxNLocator(4)
                ax.yaxis.set_major_locator(locator)
                # as many decimals as the ticks need to be written exactly (3 significant
                # digits repeat labels on a range like 21.2-21.4)
                ticks = locator.tick_values(low, high)
                digits = next(
                    (d for d in range(7) if np.allclose(ticks, np.round(ticks, d), rtol=1e-9)), 6
                )
                ax.yaxis.set_major_formatter(
                    ticker.FuncFormatter(lambda v, _, d=digits: f"{v:.{d}f}")
                )
        ax.set_xlim(max(every_dx) * 1.25, min(every_dx) / 1.25)  # refinement to the right
        ax.set_xlabel("dx [m]")
        if len(notes) == 1:  # one case: its order under the title
            ax.set_title(f"{LABELS.get(name, name)}\n{notes[0][0]}", fontsize=7)
            continue
        ax.set_title(LABELS.get(name, name), fontsize=7)
        for i, (text, colour) in enumerate(notes):
            ax.text(
                0.03,
                0.95 - 0.11 * i,
                text,
                transform=ax.transAxes,
                fontsize=6,
                color=colour,
                va="top",
            )
    if len(cases) > 1:
        handles, labels = fig.axes[-1].get_legend_handles_labels()
        fig.legend(
            handles,
            labels,
            loc="lower center",
            ncol=min(len(cases), 4),
            frameon=False,
            bbox_to_anchor=(0.5, -0.03),
            fontsize=6,
        )
    fig.text(
        0.5,
        0.005,
        "dashed: Richardson dx → 0 limit (only where the three finest grids are asymptotic); "
        "dotted: the reference grid",
        ha="center",
        fontsize=6,
    )
    return fig
