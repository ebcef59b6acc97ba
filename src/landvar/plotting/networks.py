"""Drawing single-receiver drainage networks (OCNs) with link widths proportional to sqrt(A)."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from numpy.typing import NDArray


def network_segments(
    receivers: NDArray[np.integer], nx: int, dx: float = 1.0
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Line segments (donor -> receiver) of a single-receiver network and their donor nodes.

    Parameters
    ----------
    receivers : int array, shape (N,)
        Flat receiver index of each node, -1 for outlets (flat index = row * nx + col).
    nx : int
        Number of columns.
    dx : float
        Node spacing [m].

    Returns
    -------
    segments : float array, shape (L, 2, 2)
        ``[[x0, y0], [x1, y1]]`` per link [m].
    donors : int array, shape (L,)
        Donor node of each link.
    """
    rec = np.asarray(receivers).ravel()
    donors = np.nonzero(rec >= 0)[0]
    targets = rec[donors]
    y0, x0 = np.divmod(donors, nx)
    y1, x1 = np.divmod(targets, nx)
    segments = np.stack([np.stack([x0, y0], 1), np.stack([x1, y1], 1)], 1) * dx
    return segments.astype(float), donors


def draw_network(
    ax: Axes,
    receivers: NDArray[np.integer],
    area: NDArray[np.floating],
    nx: int,
    ny: int,
    dx: float = 1.0,
    max_width: float = 4.0,
    color: str = "#1f4e79",
) -> LineCollection:
    """Draw a network on ``ax`` with line widths proportional to sqrt(A) of the donor node.

    ``area`` is the drainage area of each node (node counts for OCNs); the widest link gets
    ``max_width`` points.
    """
    segments, donors = network_segments(receivers, nx, dx)
    flat_area = np.asarray(area, dtype=float).ravel()
    widths = np.sqrt(flat_area[donors])
    widths = max_width * widths / widths.max() if widths.size else widths
    lines = LineCollection(segments, linewidths=widths, colors=color, capstyle="round")
    ax.add_collection(lines)
    ax.set_xlim(-0.5 * dx, (nx - 0.5) * dx)
    ax.set_ylim(-0.5 * dx, (ny - 0.5) * dx)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return lines


def figure_networks(networks) -> Figure:
    """Fig. 3: OCNs side by side, link widths proportional to sqrt(A).

    Parameters
    ----------
    networks : sequence of (receivers, area, params)
        ``receivers`` and ``area`` as (ny, nx) arrays (flat receiver indices, -1 at outlets;
        areas in nodes), ``params`` the run's parameters (``gamma``, ``sense``, ``nx``, ``ny``).
    """
    from landvar.plotting.style import new_figure

    fig = new_figure(2.4 * len(networks), 2.6)
    for k, (receivers, area, params) in enumerate(networks):
        ax = fig.add_subplot(1, len(networks), k + 1)
        nx, ny = int(params["nx"]), int(params["ny"])
        draw_network(ax, receivers, area, nx, ny)
        ax.set_title(f"({'abcdefgh'[k]}) $\\gamma={float(params['gamma']):g}$, {params['sense']}")
        for side in ("top", "right", "bottom", "left"):
            ax.spines[side].set_visible(True)
    return fig
