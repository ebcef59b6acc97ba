"""Supplementary figures of the variational checks (science notes §5–6), from diagnostics only.

Every function takes diagnostics records: the dicts of
:func:`landvar.variational.dataset.dataset_to_diagnostics` (one per ``landvar diagnose`` file)
with two extra keys, ``converged`` (whether the steady state reached its residual tolerance)
and ``name`` (the case name). Nothing here computes more than ratios and selections for display;
every curve and value is stored in the diagnostics files.

- :func:`figure_identity_residuals` (S1): relative residuals of the paper's identities, all runs;
- :func:`figure_second_variation` (S2): δ²J2 of along-flow, random and cross-flow variations
  against the exact formula and the paper's eq. 2nd_var_D0, and J2 along h + εg;
- :func:`figure_dual_perturbations` (S3): distributions of the change of Σ A^(1−m) under
  single-link reroutes, per m;
- :func:`figure_k0_functional` (S4): the paper's and the corrected K = 0 functional along
  h_ss + εg.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from landvar.naming import format_real
from landvar.plotting.style import STYLE, new_figure

Record = Mapping[str, object]

#: residuals below this are drawn at it (exact zeros cannot sit on a log axis)
RESIDUAL_FLOOR = 1e-17

_FAMILY_STYLE = {  # family -> (marker, colour, label)
    "along": ("o", "#1f4e79", r"along the flow, $g=\varphi(h)$"),
    "random": ("s", "#7f7f7f", "random smooth"),
    "cross": ("^", "#c0392b", "cross-flow (smooth modes at the spectrum's m − 1 end)"),
}


def _styled(build: Callable[..., Figure]) -> Callable[..., Figure]:
    """Build the whole figure inside the landvar style, so that axes, ticks and legends created
    after :func:`new_figure` get its font sizes and spines too."""

    @functools.wraps(build)
    def wrapper(*args, **kwargs) -> Figure:
        with plt.rc_context(STYLE):
            return build(*args, **kwargs)

    return wrapper


def _num(d: Record, key: str) -> float:
    v = d.get(key)
    if v is None:
        return math.nan
    arr = np.asarray(v)
    return float(arr) if arr.ndim == 0 else math.nan


def _arr(d: Record, key: str) -> np.ndarray:
    v = d.get(key)
    return np.empty(0) if v is None else np.atleast_1d(np.asarray(v, dtype=float))


def _converged(d: Record) -> bool:
    """Whether a record's steady state reached its residual tolerance: required, never assumed
    (``landvar.commands.figure.diagnostics_records`` sets it from the file)."""
    if "converged" not in d:
        raise ValueError(f"diagnostics record {d.get('name', '')!r} has no 'converged' entry")
    return bool(d["converged"])


def _m_colours(ms: Sequence[float]) -> dict[float, str]:
    palette = ["#1f4e79", "#e69f00", "#c0392b", "#009e73", "#6a3d9a", "#7f7f7f"]
    return {m: palette[k % len(palette)] for k, m in enumerate(sorted(set(ms)))}


def _m_text(m: float) -> str:
    return f"$m={format_real(m)}$"


def _eroding_lem(records: Sequence[Record]) -> list[Record]:
    return [d for d in records if d.get("kind") == "lem" and _num(d, "K") > 0]


def _panel_title(ax: Axes, letter: str, text: str) -> None:
    ax.set_title(f"({letter}) {text}", loc="left", fontsize=7)


# --------------------------------------------------------------------------- S1


def _residual_points(ax, runs, key, x_of, colours, continuum_key=None, jitter=None):
    """|residual| of each run at x_of(run): filled if converged, open if not; the continuum
    quadrature form (if given) as small grey diamonds at the same x."""
    for k, d in enumerate(runs):
        value = abs(_num(d, key))
        if not np.isfinite(value):
            continue
        x = x_of(d) * (jitter(k, d) if jitter else 1.0)
        colour = colours[_num(d, "m")]
        marker = "o" if int(_num(d, "nx")) == int(_num(d, "ny")) else "^"
        filled = _converged(d)
        ax.plot(
            x,
            max(value, RESIDUAL_FLOOR),
            marker=marker,
            ms=5,
            ls="none",
            color=colour,
            mfc=colour if filled else "white",
            mew=1.0,
            zorder=3,
        )
        if continuum_key is not None:
            cont = abs(_num(d, continuum_key))
            if np.isfinite(cont):
                ax.plot(x, max(cont, RESIDUAL_FLOOR), "D", ms=3, color="#b0b0b0", zorder=2)


@_styled
def figure_identity_residuals(records: Sequence[Record], tolerance: float = 1e-5) -> Figure:
    """S1: relative residuals of the identities over every eroding steady state.

    (a) the D = 0 identity ``Σ cell_area h = (dx²/K) Σ F a^(1−m) U`` on the D = 0 runs, by m;
    (b) the general-D identity in its exact grid form ``(dx²/K) Σ F a^(1−m) (U + D Δ₅h)`` and
    (c) the paper's boundary form ``(U/K)∫a^(1−m) + (D/K)∮a^(1−m)∂h/∂n`` on the D > 0 runs, by
    CI. Colour = m, circle = square domain, triangle = elongated domain, open = steady state
    not converged; small grey diamonds = the continuum quadrature of the same identity
    (trapezoid rule, D∞ a, no link factor F). ``tolerance`` is drawn as the claims' bar.
    """
    runs = _eroding_lem(records)
    d0 = [d for d in runs if _num(d, "D") == 0.0]
    diffusive = [d for d in runs if _num(d, "D") > 0.0]
    colours = _m_colours([_num(d, "m") for d in runs])
    fig = new_figure(7.4, 2.9)
    axes = fig.subplots(1, 3, sharey=True, gridspec_kw={"width_ratios": [0.7, 1, 1]})
    m_sorted = sorted({_num(d, "m") for d in d0})

    def seed_jitter(k, d):
        same = [e for e in d0 if _num(e, "m") == _num(d, "m")]
        i = next(j for j, e in enumerate(same) if e is d)
        return 1.0 + 0.06 * (i - (len(same) - 1) / 2) / max(_num(d, "m"), 1e-9)

    _residual_points(
        axes[0], d0, "residual_d0_grid", lambda d: _num(d, "m"), colours, "residual_d0", seed_jitter
    )
    axes[0].set_xticks(m_sorted, [format_real(m) for m in m_sorted])
    if m_sorted:
        axes[0].set_xlim(min(m_sorted) - 0.35, max(m_sorted) + 0.35)
    axes[0].set_xlabel("$m$ (seeds side by side)")
    _panel_title(
        axes[0],
        "a",
        "$D=0$ identity\n" + r"$\Sigma h\,\Delta x^2=\frac{\Delta x^2}{K}\Sigma Fa^{1-m}U$",
    )
    m_all = sorted({_num(d, "m") for d in diffusive})

    def m_jitter(k, d):
        i = m_all.index(_num(d, "m"))
        return 10 ** (0.06 * (i - (len(m_all) - 1) / 2))

    for ax, key, cont, title in (
        (
            axes[1],
            "residual_grid",
            "residual_dh",
            "$D>0$, exact grid form\n"
            + r"$\Sigma h\,\Delta x^2=\frac{\Delta x^2}{K}\Sigma Fa^{1-m}(U+D\Delta_5 h)$",
        ),
        (
            axes[2],
            "residual_boundary_grid",
            "residual_boundary",
            "$D>0$, paper's boundary form\n"
            + r"$\int h=\frac{U}{K}\int a^{1-m}+\frac{D}{K}\oint a^{1-m}\partial_n h$",
        ),
    ):
        _residual_points(ax, diffusive, key, lambda d: _num(d, "ci"), colours, cont, m_jitter)
        ax.set_xscale("log")
        ax.set_xlabel(r"$C_I$")
        _panel_title(ax, "bc"[ax is axes[2]], title)
    axes[0].set_yscale("log")
    axes[0].set_ylabel(r"|relative residual| of $\int h$")
    for ax in axes[:2]:
        ax.axhline(tolerance, color="black", ls="--", lw=0.8)
        ax.text(
            0.02,
            tolerance * 1.6,
            f"claims' tolerance {tolerance:g}",
            transform=ax.get_yaxis_transform(),
            fontsize=6,
        )
    for ax in axes:
        ax.axhline(1.0, color="#d0d0d0", lw=0.6, zorder=1)
        ax.grid(True, which="major", axis="y", color="#eeeeee", lw=0.5)
        if not ax.lines:
            ax.text(0.5, 0.5, "no runs", transform=ax.transAxes, ha="center", color="#7f7f7f")
    handles = [
        Line2D([], [], ls="none", marker="o", color=c, label=_m_text(m)) for m, c in colours.items()
    ]
    handles += [
        Line2D([], [], ls="none", marker="o", color="black", mfc="white", label="not converged"),
        Line2D([], [], ls="none", marker="^", color="black", label="elongated domain"),
        Line2D([], [], ls="none", marker="D", ms=3, color="#b0b0b0", label="continuum quadrature"),
    ]
    fig.legend(
        handles=handles,
        loc="lower center",
        ncol=len(handles),
        frameon=False,
        fontsize=6,
        bbox_to_anchor=(0.5, -0.01),
    )
    fig.subplots_adjust(wspace=0.08, bottom=0.2)
    return fig


# --------------------------------------------------------------------------- S2


def _representative(runs: Sequence[Record]) -> Record:
    """The run whose lines S2 draws: a D = 0 run if any (first in input order), else the
    highest CI."""
    d0 = [d for d in runs if _num(d, "D") == 0.0]
    return d0[0] if d0 else max(runs, key=lambda d: _num(d, "ci"))


@_styled
def figure_second_variation(records: Sequence[Record]) -> Figure:
    """S2: the second variation of J2 = (U/K)^(1/m) ∫|∇h|^p against the paper's formula.

    Runs: converged eroding steady states with negligible diffusion (D = 0, or diffusion
    supporting ≤ 5 % of Σh: ``claims.negligible_diffusion``) and m ≠ 1; one column per m. Top:
    the finite-difference curvature d²J2[h + εg]/dε² of every stored variation divided by
    |paper's eq. 2nd_var_D0|, against the variation's cross-flow fraction f⊥. The exact discrete
    second variation lies on the line sign(1 − m)·(1 − (m + 1) f⊥) (it changes sign at
    f⊥ = 1/(m + 1)); the paper's formula is sign(1 − m) whatever g. Bottom: J2 along h + εg for
    the first variation of each family of one run, with the first-order term ε δJ2 removed (the
    steady state is not a critical point of J2: δJ2 ≠ 0), against ½ δ²J2 ε² (exact, solid) and the
    paper's value (dashed), in units of ½ |δ²J2_paper| ε_s² with ε = η ε_s.
    """
    from landvar.variational.claims import negligible_diffusion

    runs = [
        d
        for d in _eroding_lem(records)
        if _converged(d)
        and negligible_diffusion(d)
        and _num(d, "m") != 1.0
        and _arr(d, "sv_along_fd").size
    ]
    if not runs:
        raise ValueError(
            "no converged m != 1 steady state with negligible diffusion (D = 0, or diffusion "
            "supporting <= 5 % of sum h) has a second-variation block"
        )
    ms = sorted({_num(d, "m") for d in runs})
    fig = new_figure(3.3 * len(ms) + 0.4, 5.8)
    axes = fig.subplots(2, len(ms), squeeze=False)
    letters = iter("abcdefghij")
    for col, m in enumerate(ms):
        group = [d for d in runs if _num(d, "m") == m]
        sign = math.copysign(1.0, 1.0 - m)
        ax = axes[0, col]
        worst = 0.0
        for fam, (marker, colour, _) in _FAMILY_STYLE.items():
            xs, ys = [], []
            for d in group:
                fd, paper = _arr(d, f"sv_{fam}_fd"), _arr(d, f"sv_{fam}_paper")
                full = _arr(d, f"sv_{fam}_full")
                if not fd.size:
                    continue
                xs.append(_arr(d, f"sv_{fam}_cross_fraction"))
                ys.append(fd / np.abs(paper))
                worst = max(worst, float(np.max(np.abs(fd - full) / np.abs(full))))
            if xs:
                ax.plot(
                    np.concatenate(xs),
                    np.concatenate(ys),
                    marker=marker,
                    ls="none",
                    ms=4,
                    mfc="none",
                    color=colour,
                    zorder=3,
                )
        f = np.linspace(0.0, 1.0, 2)
        ax.plot(f, sign * (1.0 - (m + 1.0) * f), color="black", lw=1.0)
        ax.axhline(sign, color="black", ls="--", lw=1.0)
        ax.axhline(0.0, color="#b0b0b0", lw=0.6)
        ax.axvline(1.0 / (m + 1.0), color="#b0b0b0", ls=":", lw=0.8)
        ax.text(
            1.0 / (m + 1.0) + 0.01,
            0.03 if sign > 0 else 0.93,
            r"$f_\perp=1/(m+1)$",
            transform=ax.get_xaxis_transform(),
            fontsize=6,
            color="#7f7f7f",
        )
        lo, hi = sorted((sign * 1.15, -sign * (m + 0.15)))
        ax.set_ylim(lo, hi)
        ax.axhspan(0.0, sign * 10, color="#e8f1e4", zorder=0)
        ax.text(  # on the side of the shaded half the exact line leaves free
            0.02 if sign > 0 else 0.98,
            sign * 0.06,
            f"sign of $1-m$: paper's {'minimum' if sign > 0 else 'maximum'}",
            ha="left" if sign > 0 else "right",
            va="bottom" if sign > 0 else "top",
            fontsize=6,
            color="#3a6b35",
        )
        ax.set_xlim(0.0, 1.0)
        ax.set_xlabel(r"cross-flow fraction $f_\perp$ of $g$")
        ax.set_ylabel(r"FD $\delta^2J_2\ /\ |\delta^2J_2^{paper}|$")
        n_d0 = sum(_num(d, "D") == 0.0 for d in group)
        _panel_title(
            ax,
            next(letters),
            f"{_m_text(m)}: {n_d0} run(s) with $D=0$, {len(group) - n_d0} with $D>0$\n"
            f"(diffusion $\\leq5\\%$ of $\\Sigma h$); max |FD − exact|/|exact| = {worst:.0e}",
        )
    for col, m in enumerate(ms):
        group = [d for d in runs if _num(d, "m") == m]
        rep = _representative(group)
        sign = math.copysign(1.0, 1.0 - m)
        ax = axes[1, col]
        eta = _arr(rep, "sv_step")
        fine = np.linspace(eta.min(), eta.max(), 101)
        for fam, (marker, colour, _) in _FAMILY_STYLE.items():
            lines = rep.get(f"sv_{fam}_line")
            if lines is None:
                continue
            line = np.asarray(lines)[0]
            scale = _arr(rep, f"sv_{fam}_step_scale")[0]
            first = _arr(rep, f"sv_{fam}_first")[0]
            full = _arr(rep, f"sv_{fam}_full")[0]
            unit = 0.5 * abs(_arr(rep, f"sv_{fam}_paper")[0]) * scale**2
            curve = (line - first * eta * scale) / unit
            ax.plot(eta, curve, marker=marker, ls="none", ms=3.5, mfc="none", color=colour)
            ax.plot(fine, 0.5 * full * (fine * scale) ** 2 / unit, color=colour, lw=1.0)
        ax.plot(fine, sign * fine**2, color="black", ls="--", lw=1.0)
        ax.axhline(0.0, color="#b0b0b0", lw=0.6)
        ax.set_xlabel(r"step $\eta=\varepsilon/\varepsilon_s$")
        ax.set_ylabel(
            r"$J_2[h+\varepsilon g]-J_2[h]-\varepsilon\,\delta J_2$"
            "\n"
            r"[$\frac{1}{2}|\delta^2J_2^{paper}|\,\varepsilon_s^2$]"
        )
        _panel_title(
            ax,
            next(letters),
            f"{_m_text(m)}: $J_2$ along $h+\\varepsilon g$, first $g$ of each family\n"
            f"{rep.get('name', '')}",
        )
    handles = [
        Line2D([], [], ls="none", marker=mk, mfc="none", color=c, label=lab)
        for mk, c, lab in _FAMILY_STYLE.values()
    ]
    handles += [
        Line2D([], [], color="black", lw=1.0, label=r"exact $\delta^2J_2$ (family colour below)"),
        Line2D([], [], color="black", ls="--", lw=1.0, label="paper, eq. 2nd_var_D0"),
    ]
    fig.legend(
        handles=handles,
        loc="upper center",
        ncol=3,
        frameon=False,
        fontsize=6,
        bbox_to_anchor=(0.5, 1.0),
    )
    fig.subplots_adjust(hspace=0.5, wspace=0.32)
    return fig


# --------------------------------------------------------------------------- S3


def _dual_groups(records: Sequence[Record]) -> dict[float, dict[str, list[Record]]]:
    from landvar.variational.claims import negligible_diffusion

    out: dict[float, dict[str, list[Record]]] = {}
    for d in records:
        if not _converged(d) or not _arr(d, "dual_delta").size:
            continue
        m = _num(d, "m")
        if m == 1.0:
            continue  # Σ A^0 counts nodes: every reroute is neutral
        if d.get("kind") == "lem":
            if not negligible_diffusion(d):
                continue
            label = "LEM, $D=0$" if _num(d, "D") == 0.0 else r"LEM, diffusion $\leq5\%$"
        elif d.get("kind") == "ocn":
            label = f"OCN, {'minimised' if d.get('sense') == 'min' else 'maximised'}"
        else:
            continue
        out.setdefault(m, {}).setdefault(label, []).append(d)
    return out


_GROUP_COLOURS = {
    "LEM, $D=0$": "#1f4e79",
    r"LEM, diffusion $\leq5\%$": "#56b4e9",
    "OCN, minimised": "#e69f00",
    "OCN, maximised": "#c0392b",
}


@_styled
def figure_dual_perturbations(records: Sequence[Record]) -> Figure:
    """S3: relative change ΔE/E of E = Σ A^(1−m) under single-link reroutes, per m.

    LEM: converged steady states with negligible diffusion (the claims' selection), their
    steepest-descent networks; OCN: the optimised networks, grouped by m = 1 − γ and by whether
    they were minimised or maximised. Runs of a group are pooled; each histogram is normalised
    to the fraction of its moves per bin (symmetric-log axis; neutral moves, ΔE = 0 exactly, are
    counted in the legend). The legend gives the fraction of non-neutral moves that increase E:
    ≈ 1 at a local minimum, ≈ 0 at a local maximum.
    """
    groups = _dual_groups(records)
    if not groups:
        raise ValueError("no converged run with m != 1 has dual-test deltas")
    ms = sorted(groups)
    fig = new_figure(3.0 * len(ms) + 0.4, 2.9)
    axes = fig.subplots(1, len(ms), squeeze=False)[0]
    for ax, m, letter in zip(axes, ms, "abcdefgh", strict=False):
        rel_all = []
        for runs in groups[m].values():
            rel_all.append(
                np.concatenate([_arr(d, "dual_delta") / _num(d, "dual_energy") for d in runs])
            )
        lo, hi = _symlog_range(np.concatenate(rel_all))
        pos = np.geomspace(lo, hi, 17)
        edges = np.concatenate([-pos[::-1], pos])
        for (label, runs), rel in zip(groups[m].items(), rel_all, strict=True):
            neutral = int(np.sum(rel == 0))
            moving = rel[rel != 0]
            up = float(np.mean(moving > 0)) if moving.size else math.nan
            # beyond the drawn range (round-off-sized moves): counted in the innermost bins
            shown = np.sign(moving) * np.clip(np.abs(moving), pos[0], pos[-1])
            counts, _ = np.histogram(shown, bins=edges)
            colour = _GROUP_COLOURS.get(label, "black")
            ax.stairs(counts / max(rel.size, 1), edges, color=colour, lw=1.2)
            text = f"{label}: {up:.0%} of moves increase E\n({len(runs)} run(s), {rel.size} moves"
            text += f", {neutral} neutral)" if neutral else ")"
            ax.plot([], [], color=colour, label=text)
        ax.set_xscale("symlog", linthresh=lo, linscale=1.0)
        _symlog_ticks(ax, lo, hi)
        ax.axvline(0.0, color="black", lw=0.8)
        ax.axvspan(0.0 if m < 1 else -10 * hi, 10 * hi if m < 1 else 0.0, color="#e8f1e4", zorder=0)
        ax.set_xlim(-hi * 1.5, hi * 1.5)
        expect = r"a minimum, $\Delta E>0$" if m < 1 else r"a maximum, $\Delta E<0$"
        _panel_title(
            ax, letter, f"{_m_text(m)} ($\\gamma={format_real(1 - m)}$)\npaper expects {expect}"
        )
        ax.set_xlabel(r"$\Delta E/E$ per reroute, $E=\Sigma A^{1-m}$")
        ax.set_ylabel("fraction of moves per bin")
        ax.legend(frameon=False, fontsize=5.5, loc="upper left")
        ax.set_ylim(0, ax.get_ylim()[1] * 1.6)
    fig.subplots_adjust(wspace=0.35)
    return fig


def _symlog_range(values: np.ndarray) -> tuple[float, float]:
    """Decade-rounded range of |values| ≠ 0 for a symmetric-log axis: from the 1st percentile
    (round-off-sized moves below it are drawn in the innermost bin) to the maximum."""
    a = np.abs(values[values != 0])
    if not a.size:
        return 1e-8, 1.0
    lo = 10.0 ** math.floor(math.log10(float(np.percentile(a, 1.0))))
    hi = 10.0 ** math.ceil(math.log10(float(a.max())))
    return lo, max(hi, 10 * lo)


def _symlog_ticks(ax: Axes, lo: float, hi: float) -> None:
    """At most two decades per side, labelled ±10^k, and 0 (more would crowd the labels)."""
    k0, k1 = round(math.log10(lo)), round(math.log10(hi))
    step = max(1, math.ceil((k1 - k0) / 2))
    ks = [k for k in range(k1, k0, -step)][::-1]  # not lo itself: its labels would touch 0
    ticks = [-(10.0**k) for k in ks[::-1]] + [0.0] + [10.0**k for k in ks]
    labels = [f"$-10^{{{k}}}$" for k in ks[::-1]] + ["0"] + [f"$10^{{{k}}}$" for k in ks]
    ax.set_xticks(ticks, labels)
    ax.xaxis.set_minor_locator(plt.NullLocator())


# --------------------------------------------------------------------------- S4


@_styled
def figure_k0_functional(records: Sequence[Record]) -> Figure:
    """S4: the K = 0 functionals along lines through h_ss, in units of ∫h_ss.

    The paper's ∫h + D/(2U)|∇h|² (eq. functional_K0) and the corrected ∫D/(2U)|∇h|² − h
    (notes §6.2), for every K = 0 steady state. (a) along (1 + ε) h_ss: the corrected functional
    has its minimum −½∫h_ss at ε = 0, the paper's the same value at ε = −2, i.e. at −h_ss.
    (b) along h_ss + εg with the seeded smooth g of the claims table (max|g| = max h_ss), as
    J − J[h_ss], around ε = 0. Stars mark each line's minimum ε*, circles ε = 0.
    """
    runs = [
        d
        for d in records
        if d.get("kind") == "lem" and _num(d, "K") == 0.0 and _arr(d, "k0_eps").size
    ]
    if not runs:
        raise ValueError("no K = 0 steady state with the K = 0 functionals")
    fig = new_figure(6.8, 2.9)
    axes = fig.subplots(1, 2)
    style = {"paper": ("#c0392b", "--"), "corrected": ("#1f4e79", "-")}
    names = {
        "paper": r"paper: $\int h+\frac{D}{2U}|\nabla h|^2$",
        "corrected": r"corrected: $\int\frac{D}{2U}|\nabla h|^2-h$",
    }
    zoom = 0.0
    for d in runs:
        norm = _num(d, "int_h")
        eps_self = _arr(d, "k0_self_eps")
        eps = _arr(d, "k0_eps")
        for tag, (colour, ls) in style.items():
            label = names[tag] if d is runs[0] else None
            ax = axes[0]
            if eps_self.size:
                ax.plot(
                    eps_self,
                    _arr(d, f"k0_self_J_{tag}") / norm,
                    color=colour,
                    ls=ls,
                    lw=1.2,
                    label=label,
                )
                star = _num(d, f"k0_self_argmin_{tag}")
                ax.plot(
                    star,
                    _num(d, f"k0_self_min_{tag}") / norm,
                    "*",
                    ms=10,
                    color=colour,
                    mec="black",
                    mew=0.5,
                    zorder=4,
                )
                ax.annotate(
                    rf"$\varepsilon^*={star:.2g}$",
                    (star, _num(d, f"k0_self_min_{tag}") / norm),
                    textcoords="offset points",
                    xytext=(-12, -14),
                    fontsize=6,
                    color=colour,
                )
            ax = axes[1]
            j0 = _num(d, f"k0_J0_{tag}")
            ax.plot(eps, (_arr(d, f"k0_J_{tag}") - j0) / norm, color=colour, ls=ls, lw=1.2)
            star = _num(d, f"k0_argmin_{tag}")
            low = (_num(d, f"k0_min_{tag}") - j0) / norm
            ax.plot(star, low, "*", ms=10, color=colour, mec="black", mew=0.5, zorder=4)
            ax.annotate(
                rf"$\varepsilon^*={star:.2g}$",
                (star, low),
                textcoords="offset points",
                xytext=(4, -12) if tag == "paper" else (-52, 8),
                fontsize=6,
                color=colour,
            )
            zoom = max(zoom, 3.0 * abs(star))
        axes[0].plot(
            0.0, _num(d, "k0_J0_paper") / norm, "o", ms=4, mfc="white", mec="black", zorder=5
        )
        axes[0].plot(
            0.0, _num(d, "k0_J0_corrected") / norm, "o", ms=4, mfc="white", mec="black", zorder=5
        )
        axes[1].plot(0.0, 0.0, "o", ms=4, mfc="white", mec="black", zorder=5)
    zoom = min(max(zoom, 0.05), float(np.max(np.abs(_arr(runs[0], "k0_eps")))))
    axes[1].set_xlim(-zoom, zoom)
    axes[1].xaxis.set_major_locator(MaxNLocator(5, symmetric=True))
    visible = [
        (_arr(d, f"k0_J_{tag}") - _num(d, f"k0_J0_{tag}")) / _num(d, "int_h")
        for d in runs
        for tag in style
    ]
    inside = np.concatenate(
        [
            v[np.abs(_arr(d, "k0_eps")) <= zoom]
            for v, d in zip(visible, [d for d in runs for _ in style], strict=True)
        ]
    )
    pad = 0.1 * (inside.max() - inside.min())
    axes[1].set_ylim(inside.min() - pad, inside.max() + pad)
    axes[0].axhline(-0.5, color="#7f7f7f", ls=":", lw=0.8)
    axes[0].text(
        0.02,
        -0.5,
        r"$-\frac{1}{2}\int h_{ss}$",
        transform=axes[0].get_yaxis_transform(),
        ha="left",
        va="bottom",
        fontsize=6,
        color="#7f7f7f",
    )
    axes[0].axvline(-2.0, color="#c0392b", ls=":", lw=0.6)
    axes[0].text(
        -2.0,
        0.3,
        r"$h=-h_{ss}$ ",
        transform=axes[0].get_xaxis_transform(),
        fontsize=6,
        color="#c0392b",
        ha="right",
    )
    _panel_title(axes[0], "a", r"along $(1+\varepsilon)\,h_{ss}$ ($g=h_{ss}$)")
    _panel_title(
        axes[1],
        "b",
        "along $h_{ss}+\\varepsilon g$, seeded smooth $g$ "
        "(claims' test)\n" + r"$\max|g|=\max h_{ss}$, relative to $\varepsilon=0$",
    )
    axes[0].set_ylabel(r"$J\ /\int h_{ss}$")
    axes[1].set_ylabel(r"$(J-J[h_{ss}])\ /\int h_{ss}$")
    for ax in axes:
        ax.axvline(0.0, color="#b0b0b0", ls=":", lw=0.8)
        ax.set_xlabel(r"$\varepsilon$")
    axes[0].plot([], [], "o", ms=4, mfc="white", mec="black", label=r"$h_{ss}$ ($\varepsilon=0$)")
    axes[0].plot([], [], "*", ms=9, color="#b0b0b0", mec="black", mew=0.5, label="line minimum")
    axes[0].legend(frameon=False, fontsize=6, loc="upper right")
    fig.subplots_adjust(wspace=0.35)
    return fig
