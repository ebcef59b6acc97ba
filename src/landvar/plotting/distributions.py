"""Fig. 5: specific catchment area fields and exceedance probabilities, OCN against LEM."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib import colors
from matplotlib.figure import Figure
from numpy.typing import NDArray

from landvar.exceedance import default_fit_range, exceedance, fit_exceedance_exponent
from landvar.naming import format_real
from landvar.plotting.style import new_figure


@dataclass(frozen=True)
class AreaField:
    """A specific catchment area field a [m] on a lattice of spacing dx [m]."""

    label: str
    a: NDArray[np.float64]
    dx: float

    def interior_cells(self) -> NDArray[np.float64]:
        """Areas of the interior nodes in cells (a / dx), the sample of the exceedance fit."""
        return (self.a[1:-1, 1:-1] / self.dx).ravel()

    def fit(self):
        ny, nx = self.a.shape
        lo, hi = default_fit_range(nx, ny)
        return fit_exceedance_exponent(self.interior_cells(), lo, hi, unit=1.0)


def figure_area_distributions(pairs: Sequence[tuple[float, AreaField, AreaField]]) -> Figure:
    """One row per m: LEM a field, OCN a field, and P(a >= x) of both with the fitted power law.

    The fit (one fixed rule, :mod:`landvar.exceedance`) is drawn over its range for both; the
    paper shows the OCN fit.
    """
    fig = new_figure(7.6, 2.6 * len(pairs))
    grid = fig.add_gridspec(
        len(pairs), 5, width_ratios=[1, 1, 0.06, 0.6, 1.35], wspace=0.12, hspace=0.45
    )
    letters = iter("abcdefgh")
    for row, (m, lem, ocn) in enumerate(pairs):
        vmax = max(lem.a.max() / lem.dx, ocn.a.max() / ocn.dx)
        norm = colors.LogNorm(vmin=1.0, vmax=vmax)
        for col, field in enumerate((lem, ocn)):
            ax = fig.add_subplot(grid[row, col])
            cells = np.where(field.a > 0, field.a / field.dx, np.nan)
            im = ax.imshow(cells, origin="lower", cmap="Blues", norm=norm, interpolation="nearest")
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"({next(letters)}) {field.label}", loc="left", fontsize=7)
            if col == 0:
                ax.set_ylabel(f"$m={format_real(m)}$")
        fig.colorbar(im, cax=fig.add_subplot(grid[row, 2]), label=r"$a/\Delta x$ [cells]")
        ax = fig.add_subplot(grid[row, 4])
        for field, colour in ((ocn, "#c0392b"), (lem, "#1f4e79")):
            x, p = exceedance(field.interior_cells())
            fit = field.fit()
            name = field.label.split(" ")[0]
            ax.loglog(x, p, ".", ms=2.5, color=colour, label=name)
            xs = np.geomspace(fit.x_min, fit.x_max, 20)
            ax.loglog(
                xs,
                10**fit.intercept * xs ** (-fit.beta),
                "--",
                lw=1.4,
                color="black" if field is ocn else "#7f7f7f",
                zorder=3,
                label=rf"{name} fit: $x^{{-{fit.beta:.2f}}}$",
            )
        ax.set_xlabel(r"$x$ [cells]")
        ax.set_ylabel(r"$P(a/\Delta x \geq x)$")
        ax.yaxis.set_label_position("right")
        ax.yaxis.tick_right()
        ax.set_title(f"({next(letters)}) exceedance", loc="left", fontsize=7)
        ax.legend(frameon=False, fontsize=6)
    return fig
