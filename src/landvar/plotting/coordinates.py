"""Fig. 4: the curvilinear (u, v) coordinates of the appendix drawn on a computed surface.

v runs along streamlines (the direction of -grad h), u along contour lines; the contour width
w of a short contour segment and the catchment area A draining through it define a = A / w.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from landvar.plotting.style import new_figure


def pick_segment(
    elevation: NDArray[np.float64], area: NDArray[np.float64], dx: float, width: float
) -> tuple[NDArray[np.bool_], tuple[int, int]]:
    """A contour segment of about ``width`` [m] on a hillslope, and its centre node.

    The centre is the interior node closest to half the maximum elevation among those whose
    contributing area lies between 20 and 60 cells (a hillslope, not a channel or a divide);
    the segment is the nodes nearest to the contour tangent through it (perpendicular to the
    gradient), ``width / 2`` to each side: a one-node-thick piece of the contour line.
    """
    h = np.asarray(elevation, dtype=float)
    ny, nx = h.shape
    cells = area / dx**2
    ok = (cells > 20) & (cells < 60)
    ok[[0, -1], :] = ok[:, [0, -1]] = False
    if not ok.any():
        ok = np.ones_like(ok)
        ok[[0, -1], :] = ok[:, [0, -1]] = False
    score = np.where(ok, np.abs(h - 0.5 * h.max()), np.inf)
    r0, c0 = np.unravel_index(np.argmin(score), h.shape)
    gy, gx = np.gradient(h, dx)
    # nodes nearest to the straight contour tangent through the centre, width/2 each side
    norm = np.hypot(gx[r0, c0], gy[r0, c0]) or 1.0
    tx, ty = -gy[r0, c0] / norm, gx[r0, c0] / norm
    band = np.zeros_like(h, dtype=bool)
    half = max(int(round(width / (2 * dx))), 1)
    for k in range(-half, half + 1):
        r = int(round(r0 + k * ty))
        c = int(round(c0 + k * tx))
        if 0 < r < ny - 1 and 0 < c < nx - 1:
            band[r, c] = True
    return band, (int(r0), int(c0))


def figure_coordinates(
    elevation: NDArray[np.float64],
    dx: float,
    catchment: NDArray[np.float64],
    segment: NDArray[np.bool_],
    centre: tuple[int, int],
    half_window: int = 18,
) -> Figure:
    """Contour lines (u), streamlines (v), a contour segment w and its catchment A.

    Parameters
    ----------
    elevation : (ny, nx) array [m]
    dx : float [m]
    catchment : (ny, nx) array in [0, 1]
        Fraction of each node's flow passing through the segment (D-infinity).
    segment : (ny, nx) bool array
        The contour segment's nodes.
    centre : (row, col)
        Node the window is centred on.
    half_window : int
        Half the window size in nodes.
    """
    h = np.asarray(elevation, dtype=float)
    ny, nx = h.shape
    r0, c0 = centre
    rs = slice(max(r0 - half_window, 0), min(r0 + half_window + 1, ny))
    cs = slice(max(c0 - half_window, 0), min(c0 + half_window + 1, nx))
    y = np.arange(ny)[rs] * dx
    x = np.arange(nx)[cs] * dx
    hw = h[rs, cs]
    fig = new_figure(4.2, 4.0)
    ax = fig.add_subplot()
    ax.contourf(x, y, catchment[rs, cs], levels=[0.5, 1.01], colors=["#f4c542"], alpha=0.55)
    levels = np.linspace(hw.min(), hw.max(), 16)[1:-1]
    ax.contour(x, y, hw, levels=levels, colors="#7a7a7a", linewidths=0.8)
    gy, gx = np.gradient(hw, dx)
    ax.streamplot(
        x,
        y,
        -gx,
        -gy,
        color="#1f4e79",
        density=0.7,
        linewidth=0.6,
        arrowsize=0.7,
        broken_streamlines=False,
    )
    seg_rows, seg_cols = np.nonzero(segment[rs, cs])
    ax.plot(x[seg_cols], y[seg_rows], "s", color="#c0392b", ms=3.5, label="contour segment $w$")
    ax.plot([], [], color="#1f4e79", lw=0.7, label="streamlines ($v$)")
    ax.plot([], [], color="#7a7a7a", lw=0.8, label="contour lines ($u$)")
    ax.fill([], [], color="#f4c542", alpha=0.55, label="catchment $A$ of $w$")
    ax.set_aspect("equal")
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(y[0], y[-1])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper right", fontsize=6, framealpha=0.85)
    area = float(catchment.sum() * dx * dx)
    w = float(segment.sum() * dx)
    ax.set_title(
        rf"$A\approx{area:.0f}$ m$^2$, $w\approx{w:.0f}$ m, $a=A/w\approx{area / w:.1f}$ m"
    )
    return fig
