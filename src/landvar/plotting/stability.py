"""Supplementary Fig. S6: the channelization threshold of the stripe (linear stability).

Draws what ``landvar stability-lsa`` stored: the fastest growth rate against CI per m and the
critical CI against m. Nothing is computed here beyond unit conversions for display.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from landvar.naming import format_real
from landvar.plotting.style import STYLE, new_figure

#: the paper's CI_cr for m = 1 (§2, from Bonetti et al. 2020)
PAPER_CI_CRITICAL_M1 = 37.0

_PALETTE = ["#1f4e79", "#e69f00", "#c0392b", "#009e73", "#6a3d9a", "#7f7f7f"]


def figure_channelization_threshold(lsa: xr.Dataset) -> Figure:
    """(a) fastest growth rate [D / l²] against CI per m (symmetric-log axis); (b) CI_cr(m) with
    the paper's 37 at m = 1 and the critical wavelength over the stripe width."""
    with plt.rc_context(STYLE):
        fig = new_figure(7.0, 2.8)
        ax_rate, ax_ci = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.35, 1.0]})
        ms = lsa["m"].values
        ci = lsa["ci"].values
        for k, m in enumerate(ms):
            colour = _PALETTE[k % len(_PALETTE)]
            label = f"$m={format_real(float(m))}$"
            ax_rate.plot(ci, lsa["sigma_max_lsa"].values[k], "-", color=colour, label=label)
            if "sigma_max_even_lsa" in lsa:
                ax_rate.plot(ci, lsa["sigma_max_even_lsa"].values[k], ":", color=colour, lw=1)
            crit = float(lsa["ci_critical_lsa"].values[k])
            ax_rate.plot([crit], [0.0], "o", color=colour, ms=3)
        ax_rate.axhline(0.0, color="0.5", lw=0.6)
        ax_rate.set_xscale("log")
        ax_rate.set_yscale("symlog", linthresh=1.0)
        ax_rate.set_xlabel("CI")
        ax_rate.set_ylabel(r"$\sigma_{\max}\, l^2 / D$")
        ax_rate.set_title(
            "(a) fastest growth rate (solid; dotted: even modes)", loc="left", fontsize=7
        )
        ax_rate.legend(frameon=False, fontsize=6)

        crit = lsa["ci_critical_lsa"].values
        ax_ci.plot(ms, crit, "o-", color="#1f4e79", ms=3, label="continuum linear theory")
        ax_ci.plot([1.0], [PAPER_CI_CRITICAL_M1], "*", color="#c0392b", ms=8, label="paper (m = 1)")
        for m, c, parity in zip(ms, crit, lsa["parity_lsa"].values, strict=True):
            ax_ci.annotate(str(parity), (m, c), textcoords="offset points", xytext=(0, 4),
                           ha="center", fontsize=5, color="0.4")  # fmt: skip
        ax_ci.set_xlabel("m")
        ax_ci.set_ylabel(r"CI$_{cr}$")
        ax_ci.set_title("(b) critical CI and wavelength", loc="left", fontsize=7)
        lo, hi = np.nanmin(crit), np.nanmax(crit)
        pad = 0.15 * max(hi - lo, 1.0)
        ax_ci.set_ylim(min(lo, PAPER_CI_CRITICAL_M1) - pad, max(hi, PAPER_CI_CRITICAL_M1) + pad)
        wave = ax_ci.twinx()
        width = float(lsa.attrs.get("param_length", 1.0))
        wave.plot(ms, lsa["wavelength_lsa"].values / width, "s--", color="#009e73", ms=2.5,
                  lw=0.8, label=r"wavelength $\lambda_{cr}/l$")  # fmt: skip
        wave.set_ylabel(r"$\lambda_{cr} / l$", color="#009e73")
        wave.spines["right"].set_visible(True)
        wave.tick_params(axis="y", colors="#009e73")
        handles = ax_ci.get_legend_handles_labels()
        extra = wave.get_legend_handles_labels()
        ax_ci.legend(handles[0] + extra[0], handles[1] + extra[1], frameon=False, fontsize=6,
                     loc="upper left")  # fmt: skip
        fig.tight_layout()
        return fig
