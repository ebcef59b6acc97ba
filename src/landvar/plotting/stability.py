"""Supplementary Fig. S6: the channelization threshold of the stripe (linear stability).

Draws what ``landvar stability-lsa`` and ``landvar stability-critical`` stored: the fastest
growth rate against CI per m and the critical CI against m, from the continuum theory (with and
without D∞'s turning) and the discrete model. Nothing is computed here beyond unit conversions
for display.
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


_DISCRETE_MARKERS = ["D", "^", "v", "s", "P"]


def figure_channelization_threshold(lsa: xr.Dataset, critical: xr.Dataset | None = None) -> Figure:
    """(a) fastest growth rate [D / l²] against CI per m (symmetric-log axis): continuum theory
    (solid), the same with D∞'s turning 4/π (dashed) and the discrete model (markers);
    (b) CI_cr(m) by each method with the paper's 37 at m = 1; (c) the critical wavelength over
    the stripe width. ``critical`` is ``landvar stability-critical``'s file."""
    with plt.rc_context(STYLE):
        fig = new_figure(7.0, 2.9)
        ax_rate, ax_ci, ax_wave = fig.subplots(
            1, 3, gridspec_kw={"width_ratios": [1.35, 1.0, 0.75]}
        )
        ms = lsa["m"].values
        ci = lsa["ci"].values
        has_dinf = "sigma_max_lsa_dinf" in lsa
        cells = critical["cells"].values if critical is not None else np.array([], dtype=int)
        dxs = critical["dx"].values if critical is not None else np.array([])
        for k, m in enumerate(ms):
            colour = _PALETTE[k % len(_PALETTE)]
            label = f"$m={format_real(float(m))}$"
            ax_rate.plot(ci, lsa["sigma_max_lsa"].values[k], "-", color=colour, label=label)
            if has_dinf:
                ax_rate.plot(ci, lsa["sigma_max_lsa_dinf"].values[k], "--", color=colour, lw=0.8)
            crit = float(lsa["ci_critical_lsa"].values[k])
            ax_rate.plot([crit], [0.0], "o", color=colour, ms=3)
            if critical is None:
                continue
            i = int(np.flatnonzero(critical["m"].values == m)[0])
            for j, _ in enumerate(cells):
                rate = critical["sigma_discrete"].values[i, j]
                keep = np.isfinite(rate)
                if keep.any():
                    ax_rate.plot(critical["ci_discrete"].values[keep], rate[keep],
                                 _DISCRETE_MARKERS[j % len(_DISCRETE_MARKERS)], color=colour,
                                 ms=3.5, mfc="none", mew=0.9)  # fmt: skip
        ax_rate.axhline(0.0, color="0.5", lw=0.6)
        ax_rate.set_xscale("log")
        ax_rate.set_yscale("symlog", linthresh=1.0)
        ax_rate.set_xlabel("CI")
        ax_rate.set_ylabel(r"$\sigma_{\max}\, l^2 / D$")
        ax_rate.set_title("(a) fastest growth rate", loc="left", fontsize=7)
        handles, labels = ax_rate.get_legend_handles_labels()
        styles = [(plt.Line2D([], [], color="0.3"), "continuum")]
        if has_dinf:
            styles.append((plt.Line2D([], [], color="0.3", ls="--", lw=0.8), r"D$\infty$ turning"))
        for j, dx in enumerate(dxs):
            marker = _DISCRETE_MARKERS[j % len(_DISCRETE_MARKERS)]
            if np.isfinite(critical["sigma_discrete"].values[:, j]).any():
                line = plt.Line2D([], [], color="0.3", ls="", marker=marker, ms=3.5, mfc="none")
                styles.append((line, f"discrete, dx = {dx:.3g} m"))
        ax_rate.legend(handles + [h for h, _ in styles], labels + [t for _, t in styles],
                       frameon=False, fontsize=5.5, loc="upper left")  # fmt: skip

        width = float(lsa.attrs.get("param_length", 1.0))
        methods = [("ci_critical_lsa", "wavelength_lsa", "o-", "#1f4e79", 1.2,
                    "continuum linear theory")]  # fmt: skip
        if "ci_critical_lsa_dinf" in lsa:
            methods.append(("ci_critical_lsa_dinf", "wavelength_lsa_dinf", "o--", "#6a3d9a", 0.8,
                            r"continuum, D$\infty$ turning $4/\pi$"))  # fmt: skip
        values = []
        for ci_name, wave_name, style, colour, lw, label in methods:
            values.append(lsa[ci_name].values)
            ax_ci.plot(ms, lsa[ci_name].values, style, color=colour, ms=2.5, lw=lw, label=label)
            ax_wave.plot(ms, lsa[wave_name].values / width, style, color=colour, ms=2.5, lw=lw)
        for j, dx in enumerate(dxs):
            found = critical["ci_critical_discrete"].values[:, j]
            keep = np.isfinite(found)
            values.append(found[keep])
            marker = _DISCRETE_MARKERS[j % len(_DISCRETE_MARKERS)]
            style = dict(color="#e69f00", ms=4, mfc="none", mew=0.9, ls="")
            ax_ci.plot(critical["m"].values[keep], found[keep], marker=marker,
                       label=f"discrete model, dx = {dx:.3g} m", **style)  # fmt: skip
            wave = critical["wavelength_discrete"].values[keep, j] / width
            ax_wave.plot(critical["m"].values[keep], wave, marker=marker, **style)
        ax_ci.plot([1.0], [PAPER_CI_CRITICAL_M1], "*", color="#c0392b", ms=8, label="paper (m = 1)")
        for m, c, parity in zip(ms, lsa["ci_critical_lsa"].values, lsa["parity_lsa"].values,
                                strict=True):  # fmt: skip
            ax_ci.annotate(str(parity), (m, c), textcoords="offset points", xytext=(0, 4),
                           ha="center", fontsize=5, color="0.4")  # fmt: skip
        ax_ci.set_xlabel("m")
        ax_ci.set_ylabel(r"CI$_{cr}$")
        ax_ci.set_title("(b) critical CI", loc="left", fontsize=7)
        every = np.concatenate([np.ravel(v) for v in values] + [[PAPER_CI_CRITICAL_M1]])
        lo, hi = np.nanmin(every), np.nanmax(every)
        pad = 0.1 * max(hi - lo, 1.0)
        ax_ci.set_ylim(lo - pad, hi + pad)
        ax_ci.legend(frameon=False, fontsize=5, loc="center", bbox_to_anchor=(0.45, 0.41))
        ax_wave.set_xlabel("m")
        ax_wave.set_ylabel(r"$\lambda_{cr} / l$")
        ax_wave.set_title("(c) critical wavelength", loc="left", fontsize=7)
        fig.tight_layout()
        return fig
