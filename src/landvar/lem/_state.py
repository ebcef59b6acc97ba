"""Discrete state of the LEM: operators, routed states and their linearised systems.

Private helpers of :mod:`landvar.lem.solver`; everything here works on flat node arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse.linalg import LinearOperator, splu

from landvar.grid import RasterGrid
from landvar.lem import _kernels
from landvar.lem._krylov import fgmres
from landvar.lem.params import LEMParams
from landvar.routing import FlowRouting, accumulate, route_dinf
from landvar.routing.dinf import FACET_CARDINAL_OFFSET, FACET_DIAGONAL_OFFSET

#: Relative tolerance and length (one cycle) of GMRES for the area-coupled Newton system.
GMRES_RTOL = 1e-6
GMRES_RESTART = 30


@dataclass(frozen=True)
class Operators:
    """Grid-dependent tables shared by every step."""

    grid: RasterGrid
    off_c: NDArray[np.int64]  # facet k -> flat offset of its cardinal node
    off_d: NDArray[np.int64]  # facet k -> flat offset of its diagonal node
    slot_c: NDArray[np.int64]  # facet k -> 3x3 neighbour slot of its cardinal node
    slot_d: NDArray[np.int64]
    interior: NDArray[np.int64]  # flat indices of the unknowns
    indptr: NDArray[np.int64]
    indices: NDArray[np.int64]
    pos: NDArray[np.int64]

    @classmethod
    def build(cls, grid: RasterGrid) -> Operators:
        nx = grid.nx
        fc = FACET_CARDINAL_OFFSET.astype(np.int64)
        fd = FACET_DIAGONAL_OFFSET.astype(np.int64)
        rows, cols = np.nonzero(~grid.is_outlet)
        indptr, indices, pos = _kernels.csc_pattern(grid.ny, grid.nx)
        return cls(
            grid=grid,
            off_c=np.ascontiguousarray(fc[:, 0] * nx + fc[:, 1]),
            off_d=np.ascontiguousarray(fd[:, 0] * nx + fd[:, 1]),
            slot_c=np.ascontiguousarray(3 * (fc[:, 0] + 1) + (fc[:, 1] + 1)),
            slot_d=np.ascontiguousarray(3 * (fd[:, 0] + 1) + (fd[:, 1] + 1)),
            interior=(rows * nx + cols).astype(np.int64),
            indptr=indptr,
            indices=indices,
            pos=pos,
        )

    @property
    def n(self) -> int:
        return int(self.interior.size)


@dataclass
class State:
    """A surface with its routing, areas and residuals (flat arrays)."""

    h: NDArray[np.float64]
    routing: FlowRouting
    area: NDArray[np.float64]  # contributing area A [m^2]
    am: NDArray[np.float64]  # a^m
    f_signed: NDArray[np.float64]  # residual with the signed slope [m/yr]
    f: NDArray[np.float64]  # residual with the physical slope [m/yr]

    @property
    def max_residual(self) -> float:
        """max|R| [m/yr] with the physical slope."""
        return float(np.max(np.abs(self.f)))

    @property
    def rms_signed(self) -> float:
        """RMS of the signed residual [m/yr] (drives the pseudo-time step)."""
        return float(np.sqrt(np.mean(self.f_signed**2)))


def _finish(h, routing: FlowRouting, p: LEMParams, ops: Operators) -> State:
    grid = ops.grid
    cell = grid.cell_area.ravel()
    area = accumulate(routing, cell)
    am = (area / grid.dx) ** p.m
    args = (h, grid.ny, grid.nx, grid.dx, p.D, p.K, p.U, am, routing.facet, ops.off_c, ops.off_d)
    f = _kernels.residual(*args, False)
    f_signed = _kernels.residual(*args, True)
    return State(h=h, routing=routing, area=area, am=am, f_signed=f_signed, f=f)


def evaluate(
    h: NDArray[np.float64], p: LEMParams, ops: Operators, strict: bool = False
) -> State | None:
    """State of ``h`` routed on itself (``landvar.routing.route_dinf``).

    If the routing fails its own consistency checks, returns None, or with ``strict`` raises
    ValueError with the routing's message. (Seen: a depression below the h = 0 edges is
    filled to subnormal elevations ~5e-324 whose squared drops underflow, and route_dinf
    reports pits left after the fill. Only wild trial steps or such initial surfaces get
    there.)
    """
    grid = ops.grid
    try:
        routing = route_dinf(h.reshape(grid.shape), grid)
    except RuntimeError as exc:
        if strict:
            raise ValueError(f"the surface cannot be routed: {exc}") from exc
        return None
    return _finish(h, routing, p, ops)


def system_matrix(state: State, p: LEMParams, ops: Operators, inv_dt: float) -> sp.csc_matrix:
    """``I/dt - J`` on the unknowns, J the Jacobian of the signed residual, areas frozen."""
    grid = ops.grid
    data = _kernels.system_values(
        state.h, grid.ny, grid.nx, grid.dx, p.D, p.K, state.am, state.routing.facet,
        ops.off_c, ops.off_d, ops.slot_c, ops.slot_d, inv_dt, ops.pos, ops.indices.size,
    )  # fmt: skip
    return sp.csc_matrix((data, ops.indices, ops.indptr), shape=(ops.n, ops.n))


def factorize(mat: sp.csc_matrix):
    """Sparse LU of a system matrix.

    SuperLU's default COLAMD ordering took up to ~2 s per factorisation on these matrices;
    minimum degree on A^T + A (the pattern is symmetric) with the diagonal taken as pivot is
    ~40x faster. Not pivoting is safe for the frozen-area matrix: ``I/dt - J`` is a row-wise
    diagonally dominant M-matrix (the facet-slope derivatives satisfy g0 = -(g1 + g2), g1, g2
    <= 0, and the Laplacian is an M-matrix).
    """
    return splu(
        mat, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options=dict(SymmetricMode=True)
    )


class LinearSolver:
    """Solves the step systems, refactorising only when an older LU is not good enough.

    One step's matrix ``I/dt - J`` differs from the previous one through the change of dt, the
    drift of slopes and areas and a few facet changes, so the LU of an earlier step is a good
    preconditioner: right-preconditioned GMRES with it (:func:`~landvar.lem._krylov.fgmres`,
    at most ``max_iter`` iterations, to the caller's relative tolerance on the true residual,
    ``rtol`` by default) costs a few triangular solves instead of a factorisation. A fresh LU
    is made whenever there is none yet, the LU is ``max_age`` solves old, or GMRES misses the
    tolerance.
    """

    def __init__(self, rtol: float = 1e-6, max_iter: int = 10, max_age: int = 25) -> None:
        self.rtol = rtol
        self.max_iter = max_iter
        self.max_age = max_age
        self.lu = None
        self.age = 0
        self.factorizations = 0

    def _refresh(self, mat):
        self.lu = factorize(mat)
        self.age = 0
        self.factorizations += 1
        return self.lu

    def _usable(self) -> bool:
        return self.lu is not None and self.age < self.max_age

    def solve(self, mat, rhs: NDArray[np.float64], rtol: float | None = None):
        """``mat^-1 rhs``.

        ``rtol`` (default: the solver's own) is the relative residual ``||rhs - mat x|| /
        ||rhs||`` an old LU's GMRES solution must reach to be used; a fresh LU solves to
        round-off.
        """
        rtol = self.rtol if rtol is None else rtol
        if self._usable():
            self.age += 1
            lu = self.lu
            out = fgmres(mat.dot, rhs, lu.solve, x0=lu.solve(rhs), rtol=rtol, restart=self.max_iter)
            if out.converged:
                return out.x
        return self._refresh(mat).solve(rhs)

    def preconditioner(self, mat):
        """An LU of ``mat`` or, if usable, of a recent similar matrix."""
        if self._usable():
            return self.lu
        return self._refresh(mat)


def _area_coefficient(state: State, p: LEMParams, ops: Operators) -> NDArray[np.float64]:
    """``K m a^(m-1) s / dx`` on the unknowns: d(erosion)/dA at fixed slope [1/(m yr)]."""
    grid = ops.grid
    slope = _kernels.erosion_slope(
        state.h, grid.ny, grid.nx, grid.dx, state.routing.facet, ops.off_c, ops.off_d, True
    )
    a = state.area[ops.interior] / grid.dx
    return p.K * p.m * a ** (p.m - 1.0) * slope[ops.interior] / grid.dx


def coupled_operator(state: State, p: LEMParams, ops: Operators, mat) -> LinearOperator:
    """``mat - J_area`` as a linear operator on the unknowns.

    ``J_area v = -K m a^(m-1) s dA(v)/dx`` is the dependence of the erosion term on ``h``
    through the D-infinity split within each node's facet (``dA = accumulate(dP^T A)``, see
    ``_kernels.angle_source``); one product costs one accumulation. With ``mat = I/dt - J``
    (:func:`system_matrix`) this is ``I/dt`` minus the full Jacobian of the residual with the
    facet choices fixed.
    """
    grid = ops.grid
    net = state.routing
    inside = ops.interior
    coef = _area_coefficient(state, p, ops)
    full = np.zeros(grid.size)

    def matvec(v):
        full[inside] = np.ravel(v)
        src = _kernels.angle_source(
            state.h, grid.ny, grid.nx, net.receivers, net.proportions, net.facet,
            state.area, ops.off_c, ops.off_d, full,
        )  # fmt: skip
        d_area = accumulate(net, src)
        return mat @ np.ravel(v) + coef * d_area[inside]

    return LinearOperator((ops.n, ops.n), matvec=matvec, dtype=np.float64)


def coupled_solve(state: State, p: LEMParams, ops: Operators, mat, lu, rhs):
    """Solve ``(mat - J_area) x = rhs`` (:func:`coupled_operator`) by flexible GMRES.

    Preconditioned with ``lu``, an LU of ``mat`` or of a similar recent matrix, and started
    from ``lu``'s solution. Returns ``(x, info)``: ``info`` 0 if ``x`` meets GMRES_RTOL, else
    the number of iterations spent (the caller judges the step by the residual it gives).
    """
    out = fgmres(
        coupled_operator(state, p, ops, mat).matvec, rhs, lu.solve, x0=lu.solve(rhs),
        rtol=GMRES_RTOL, restart=GMRES_RESTART,
    )  # fmt: skip
    return out.x, 0 if out.converged else out.iterations


def coupled_matrix(state: State, p: LEMParams, ops: Operators, mat) -> sp.csc_matrix:
    """``mat - J_area`` (:func:`coupled_operator`) as a sparse augmented matrix that can be
    factorised.

    ``J_area v`` needs the change of the areas, ``dA = (I - P^T)^-1 S v``, with ``P`` the
    routing's proportions (``P[i, j]`` of node i's flow to j) and ``S v = dP^T A`` the
    D-infinity split's change (``_kernels.angle_source``, linear in v). The inverse is dense
    along flow paths, but with ``w = dA`` as extra unknowns the system is sparse::

        [ mat   C R     ] [v]   [b]
        [ -S E  I - P^T ] [w] = [0]

    (``E`` embeds the unknowns in the grid, ``R`` restricts to them, ``C`` =
    ``diag(K m a^(m-1) s / dx)``). Eliminating ``w`` gives ``(mat - J_area) v = b``, so the
    first ``ops.n`` components of the solution are the area-coupled (facet-fixed) Newton or
    PTC step. Order of the unknowns: the ``ops.n`` interior nodes, then all grid nodes.
    ``S`` is assembled here as the matrix of ``_kernels.angle_source`` (same facets, same
    skipped nodes: ties and clipped facets get no entries); tests check the two agree.
    """
    grid = ops.grid
    size = grid.size
    net = state.routing
    h = state.h
    inside = ops.interior
    coef = _area_coefficient(state, p, ops)
    couple = sp.csr_matrix((coef, (np.arange(ops.n), inside)), shape=(ops.n, size))
    # I - P^T: row j collects -P[i, j] from every donor i
    receivers, proportions = net.receivers, net.proportions
    donors = np.repeat(np.arange(size), receivers.shape[1])
    to, share = receivers.ravel(), proportions.ravel()
    flows = (to >= 0) & (share > 0.0)
    transfer = sp.csr_matrix(
        (
            np.concatenate([np.ones(size), -share[flows]]),
            (
                np.concatenate([np.arange(size), to[flows]]),
                np.concatenate([np.arange(size), donors[flows]]),
            ),
        ),
        shape=(size, size),
    )
    # S: node j on facet (c, d) moves (4/pi) A_j dr from c to d, dr linear in (v_j, v_c, v_d)
    k = net.facet.astype(np.int64)
    j = np.flatnonzero(k >= 0)
    c = j + ops.off_c[k[j]]
    d = j + ops.off_d[k[j]]
    other = np.zeros(j.size, dtype=bool)  # a third receiver with flow: a tie, no derivative
    for t in range(receivers.shape[1]):
        q = receivers[j, t]
        other |= (q >= 0) & (q != c) & (q != d) & (proportions[j, t] > 0.0)
    d1 = h[j] - h[c]
    d2 = h[c] - h[d]
    smooth = ~other & (d2 >= 0.0) & (d2 <= d1) & (d1 > 0.0)
    j, c, d, d1, d2 = j[smooth], c[smooth], d[smooth], d1[smooth], d2[smooth]
    scale = (4.0 / np.pi) * state.area[j] / (d1 * d1 + d2 * d2)
    rows, cols, vals = [], [], []
    for sign, row in ((-1.0, c), (1.0, d)):
        for col, weight in ((j, -d2), (c, d1 + d2), (d, -d1)):
            rows.append(row)
            cols.append(col)
            vals.append(sign * scale * weight)
    split = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(size, size)
    )
    return sp.bmat([[mat, couple], [-split[:, inside], transfer]], format="csc")
