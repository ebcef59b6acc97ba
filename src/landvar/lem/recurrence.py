"""Does a trajectory of surfaces repeat itself? The lag at which it comes back, from sketches.

A landscape evolved in physical time (:func:`landvar.lem.evolve`) may settle on a steady state
or keep moving. To tell a periodic orbit from a slow approach or from irregular motion
without storing every surface, each surface ``h`` is reduced to a sketch ``s = Q h`` by a
fixed Gaussian projection ``Q`` (``rows`` x ``size``, entries N(0, 1/rows)): differences
of sketches estimate the Euclidean distances between surfaces (Johnson-Lindenstrauss; 8 rows
keep them within a factor ~2), and a part of ``h`` that does not move cancels in every
difference.

For a lag ``L`` (in steps) the *misfit* compares the last ``repeats`` periods with the ones
before::

    misfit(L) = max_j |s_j - s_(j-L)| / max_j |s_j - mean(s)|

over the last ``(repeats + 1) L`` sketches. It is 0 for an exactly L-periodic trajectory,
small for one whose period is near a whole number of steps, and of order 1 for a monotone
approach (every lag then spans a share of the whole excursion) or for irregular motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class Recurrence:
    """The best-fitting lag of a trajectory.

    Attributes
    ----------
    lag : int
        Steps after which the trajectory comes closest to repeating itself.
    misfit : float
        ``misfit(lag)`` (module docstring), dimensionless, >= 0.
    excursion : float
        ``max_j |s_j - mean(s)|`` over the compared span [m, Euclidean over nodes, estimated].
    """

    lag: int
    misfit: float
    excursion: float


class TrajectorySketch:
    """Sketches of the surfaces of one trajectory, in the order they were added.

    Parameters
    ----------
    size : int
        Nodes of each surface (flattened).
    rows : int
        Rows of the projection (the sketch's length), >= 1.
    seed : int
        Seed of the projection (numpy ``default_rng``): the same seed gives the same misfits.
    """

    def __init__(self, size: int, rows: int = 8, seed: int = 0) -> None:
        if int(size) < 1 or int(rows) < 1:
            raise ValueError(f"size and rows must be >= 1, got {size!r} and {rows!r}")
        rng = np.random.default_rng(seed)
        self._projection = rng.standard_normal((int(rows), int(size))) / math.sqrt(rows)
        self._sketches: list[NDArray[np.float64]] = []

    def __len__(self) -> int:
        return len(self._sketches)

    @property
    def sketches(self) -> NDArray[np.float64]:
        """The sketches so far, one row per surface (a copy)."""
        return np.array(self._sketches)

    def add(self, h: ArrayLike) -> None:
        """Append the sketch of surface ``h`` (any shape with ``size`` values)."""
        flat = np.asarray(h, dtype=np.float64).ravel()
        if flat.size != self._projection.shape[1]:
            raise ValueError(
                f"surface has {flat.size} values, the sketch expects {self._projection.shape[1]}"
            )
        self._sketches.append(self._projection @ flat)

    def misfit(self, lag: int, repeats: int = 2) -> Recurrence:
        """``misfit(lag)`` over the last ``(repeats + 1) * lag`` sketches."""
        return _misfit(self.sketches, int(lag), int(repeats))

    def recurrence(self, min_lag: int = 2, repeats: int = 2) -> Recurrence | None:
        """The fundamental lag in ``[min_lag, len / (repeats + 1)]``, or None if the trajectory
        is too short for ``min_lag``.

        Every multiple of a period fits as well as the period itself, so the answer is the
        smallest lag whose misfit is within twice the least misfit found (plus 1e-9 for the
        round-off of an exact repetition), not the lag of least misfit.
        """
        longest = len(self) // (int(repeats) + 1)
        lags = range(max(int(min_lag), 1), longest + 1)
        if not lags:
            return None
        sketches = self.sketches
        candidates = [_misfit(sketches, lag, int(repeats)) for lag in lags]
        least = min(c.misfit for c in candidates)
        return next(c for c in candidates if c.misfit <= 2.0 * least + 1e-9)


def _misfit(sketches: NDArray[np.float64], lag: int, repeats: int) -> Recurrence:
    span_length = (repeats + 1) * lag
    if lag < 1 or repeats < 1 or span_length > len(sketches):
        raise ValueError(
            f"lag {lag} with {repeats} repeats needs {span_length} sketches, have {len(sketches)}"
        )
    span = sketches[-span_length:]
    difference = float(np.linalg.norm(span[lag:] - span[:-lag], axis=1).max())
    excursion = float(np.linalg.norm(span - span.mean(axis=0), axis=1).max())
    misfit = difference / excursion if excursion > 0 else math.inf
    return Recurrence(lag=lag, misfit=misfit, excursion=excursion)
