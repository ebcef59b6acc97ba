"""Shape statistics of steady states for the channelization and Fig. 6 claims.

- **Channelization** is measured by how far a steady state is from the symmetry of its domain:
  the unchannelled steady state of a square (rectangle) is invariant under the 8 (4) symmetries
  of the domain, since the equations, the D∞ routing and the boundary conditions are; channels
  (valleys and ridges at particular places) break it. ``symmetry_defect`` =
  ``‖h − P h‖₂ / ‖h‖₂`` with ``P h`` the average of h over the symmetry group. It needs no
  threshold on slopes or areas and no notion of a channel head; its value on a converged
  unchannelled state is at the solver's tolerance, on a channelled one O(0.1).
- **Mean profile** (Fig. 6): ``h̄(y)`` = mean of h over the columns in an x-window, and its
  *fullness* = (trapezoid mean of h̄ across the domain) / max h̄ — 1 for a flat plateau,
  2/3 for a parabola, smaller for a peaked profile. "Flatter" in the paper's Fig. 6 is read as
  a larger fullness (a more uniform normalised profile h̄ / max h̄).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from landvar.grid import check_real, check_spacing
from landvar.variational.lattice import as_field


def symmetry_images(h: NDArray) -> list[NDArray]:
    """Images of h under the symmetries of its rectangle (8 if square, else 4)."""
    imgs = [h, h[::-1, :], h[:, ::-1], h[::-1, ::-1]]
    if h.shape[0] == h.shape[1]:
        t = h.T
        imgs += [t, t[::-1, :], t[:, ::-1], t[::-1, ::-1]]
    return imgs


def symmetry_defect(elevation: ArrayLike) -> float:
    """``‖h − P h‖₂ / ‖h‖₂`` with P the average over the domain's symmetry group (≥ 0)."""
    h = as_field(elevation, "elevation")
    if h.ndim != 2:
        raise ValueError("elevation must be a 2-D array")
    norm = float(np.linalg.norm(h))
    if norm == 0.0:
        raise ValueError("elevation is identically zero")
    sym = np.mean(symmetry_images(h), axis=0)
    return float(np.linalg.norm(h - sym)) / norm


def mean_profile(
    elevation: ArrayLike, dx: float, x_window: tuple[float, float] | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Mean elevation profile across the domain, ``h̄(y)`` averaged over columns in x_window.

    Parameters
    ----------
    elevation : array_like (ny, nx)
        Elevation [m].
    dx : float
        Spacing [m].
    x_window : (x0, x1), optional
        Columns with x0 ≤ x ≤ x1 [m] (x = col · dx) are averaged; default all interior columns.
        The paper uses 100 < x < 600 m on the 700 m x 100 m domain.

    Returns
    -------
    y, hbar : arrays (ny,)
        Node y coordinates [m] and the mean profile [m].
    """
    h = as_field(elevation, "elevation")
    if h.ndim != 2:
        raise ValueError("elevation must be a 2-D array")
    dx = check_spacing(dx)
    x = np.arange(h.shape[1]) * dx
    if x_window is None:
        cols = np.arange(1, h.shape[1] - 1)
    else:
        x0 = check_real(x_window[0], "x_window[0]")
        x1 = check_real(x_window[1], "x_window[1]")
        cols = np.nonzero((x >= x0) & (x <= x1))[0]
        if cols.size == 0:
            raise ValueError(f"x_window {x_window} contains no column")
    return np.arange(h.shape[0]) * dx, h[:, cols].mean(axis=1)


def profile_fullness(profile: ArrayLike) -> float:
    """(Trapezoid mean of the profile over its nodes) / max — 1 flat, 2/3 parabola."""
    p = np.asarray(profile, dtype=float)
    if p.ndim != 1 or p.size < 3 or not np.all(np.isfinite(p)):
        raise ValueError("profile must be a finite 1-D array of at least 3 nodes")
    top = float(np.max(p))
    if top <= 0.0:
        raise ValueError("profile must have a positive maximum")
    w = np.ones(p.size)
    w[0] = w[-1] = 0.5
    return float(np.sum(w * p) / np.sum(w)) / top
