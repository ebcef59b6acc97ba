"""Linear stability of a steady state: eigenvalues of the area-coupled Jacobian.

Near a steady state ``h*`` the model ``dh/dt = R(h)`` evolves a small perturbation ``v`` as
``dv/dt = J v`` with ``J = dR/dh`` at ``h*``, including the dependence of the D-infinity areas
on ``h`` (``J = J_h + J_area``: ``_state.coupled_matrix``). ``h*`` is linearly stable if every
eigenvalue of ``J`` has a negative real part; ``sigma_max`` [1/yr], the largest real part, is
the growth rate of the fastest-growing perturbation.

Method: shift-invert Arnoldi (ARPACK through ``scipy.sparse.linalg.eigs``) on
``(sigma I - J)^-1`` for each shift ``sigma``, applied through one sparse LU of the augmented
system ``[[sigma I - J_h, C R], [-S E, I - P^T]]`` (areas as extra unknowns, so the factor
stays sparse). The ``k`` eigenvalues nearest each shift are found; every eigenvalue within
``radius`` of a shift (the distance to the k-th nearest) is therefore in the list. An
eigenvalue far from every shift is not seen: the result proves stability only within the
searched disks, which is why several shifts along the positive real axis are used. Small
systems (``n <= DENSE_LIMIT`` unknowns) are solved densely instead, all eigenvalues.

Facet choices are frozen at the routed ones (the Jacobian of the smooth branch the steady
state sits on). A node whose flow is split over a third receiver (an exact tie) or whose flow
direction is clipped to a facet edge contributes no change of the split: its one-sided
derivative along the clipped branch, which is zero.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray
from scipy.sparse.linalg import LinearOperator, eigs, splu

from landvar.lem._state import Operators, coupled_matrix, evaluate, system_matrix
from landvar.lem.params import LEMParams

#: below this many unknowns every eigenvalue is computed from the dense Jacobian
DENSE_LIMIT = 400

#: default shifts [1 / relaxation time]: the slowest modes (0) and growth rates of ~10 per t_r
#: (a far shift converges slowly: its nearest eigenvalues are all at nearly the same distance)
DEFAULT_SHIFTS = (0.0, 10.0)

#: largest relative residual of the diagonally pivoted LU's probe solve (round-off is ~1e-12)
PROBE_RTOL = 1e-9

#: Arnoldi basis size: more than ARPACK's 2k + 1 because the leading eigenvalues cluster
ARNOLDI_BASIS = 20


@dataclass(frozen=True)
class Spectrum:
    """Eigenvalues of the area-coupled Jacobian at a steady state.

    Attributes
    ----------
    eigenvalues : complex array
        Distinct eigenvalues found [1/yr], largest real part first.
    shifts, radii : float arrays
        Shifts [1/yr] and, for each, the radius [1/yr] within which every eigenvalue is listed
        (``inf`` for the dense solve).
    mode : float array (ny, nx)
        Real part of the eigenvector of ``eigenvalues[0]``, scaled to max |mode| = 1 with a
        positive largest entry; 0 on the edge nodes.
    relaxation_time : float
        :meth:`LEMParams.relaxation_time` [yr], the unit of the shifts as given.
    """

    eigenvalues: NDArray[np.complex128]
    shifts: NDArray[np.float64]
    radii: NDArray[np.float64]
    mode: NDArray[np.float64]
    relaxation_time: float

    @property
    def sigma_max(self) -> float:
        """Largest real part of the eigenvalues found [1/yr]."""
        return float(self.eigenvalues[0].real)

    @property
    def stable(self) -> bool:
        """Every eigenvalue found has a negative real part."""
        return self.sigma_max < 0.0


def _dense(state, p, ops) -> tuple[NDArray, NDArray]:
    """All eigenvalues and eigenvectors of J (small systems)."""
    mat = system_matrix(state, p, ops, 0.0)  # -J_h
    big = coupled_matrix(state, p, ops, mat).toarray()  # augmented -J
    n = ops.n
    # eliminate the area unknowns: -J = A - B D^-1 C
    a, b, c, d = big[:n, :n], big[:n, n:], big[n:, :n], big[n:, n:]
    jac = -(a - b @ np.linalg.solve(d, c))
    return np.linalg.eig(jac)


def _factorize(big: sp.csc_matrix):
    """Sparse LU of the augmented shift-invert matrix, checked on a probe solve.

    Minimum degree on A^T + A with diagonal pivots keeps the factor sparser than COLAMD with
    partial pivoting on these matrices, and each of ARPACK's solves costs in proportion to the
    factor's fill. Diagonal pivoting is not proven stable here
    (the coupling blocks are not diagonally dominant), hence the probe: if the relative
    residual of one solve is not finite or exceeds :data:`PROBE_RTOL`, the matrix is
    refactorised with COLAMD and partial pivoting.
    """
    lu = splu(
        big, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options=dict(SymmetricMode=True)
    )
    # a fixed probe: reruns make the same choice, so their results stay bit-identical
    probe = np.random.default_rng(1).standard_normal(big.shape[0])
    residual = np.linalg.norm(big @ lu.solve(probe) - probe) / np.linalg.norm(probe)
    if np.isfinite(residual) and residual <= PROBE_RTOL:
        return lu
    return splu(big, permc_spec="COLAMD")


def _near(state, p, ops, sigma: float, k: int, tol: float) -> tuple[NDArray, NDArray, float]:
    """The k eigenvalues of J nearest ``sigma`` [1/yr], their eigenvectors and the radius."""
    mat = system_matrix(state, p, ops, sigma)  # sigma I - J_h
    lu = _factorize(sp.csc_matrix(coupled_matrix(state, p, ops, mat)))
    n = ops.n
    pad = np.zeros(ops.grid.size)  # right-hand side of the area unknowns

    def inverse(x):
        return lu.solve(np.concatenate([np.ravel(x), pad]))[:n]

    op = LinearOperator((n, n), matvec=inverse, dtype=np.float64)
    start = np.random.default_rng(0).standard_normal(n)  # fixed: reruns are bit-identical
    ncv = min(n - 1, max(2 * k + 1, ARNOLDI_BASIS))
    theta, vectors = eigs(op, k=k, which="LM", v0=start, ncv=ncv, tol=tol, maxiter=100 * n)
    lam = sigma - 1.0 / theta  # theta = 1 / (sigma - lambda)
    return lam, vectors, float(np.max(np.abs(lam - sigma)))


def steady_state_spectrum(
    elevation: ArrayLike,
    params: LEMParams,
    shifts: tuple[float, ...] = DEFAULT_SHIFTS,
    k: int = 6,
    tol: float = 1e-8,
    method: str = "auto",
) -> Spectrum:
    """Leading eigenvalues of the linearised model at a steady state.

    Parameters
    ----------
    elevation : array_like (ny, nx)
        The steady state [m] (0 on the edges) on ``params.grid``.
    params : LEMParams
        The run's parameters (K, D, m, U, grid).
    shifts : tuple of float
        Shifts in units of 1 / ``params.relaxation_time()``; the eigenvalues nearest each are
        found (``k`` per shift).
    k : int
        Eigenvalues per shift (at most the number of unknowns minus 2).
    tol : float
        Relative accuracy of the Ritz values (ARPACK's ``tol``).
    method : {"auto", "dense", "arnoldi"}
        ``dense``: every eigenvalue of the dense Jacobian; ``arnoldi``: shift-invert;
        ``auto``: dense for at most :data:`DENSE_LIMIT` unknowns.

    Returns
    -------
    Spectrum
        Raises ValueError if the surface cannot be routed or has the wrong shape.
    """
    h = np.asarray(elevation, dtype=np.float64)
    if h.shape != params.grid.shape:
        raise ValueError(f"elevation has shape {h.shape}, the grid {params.grid.shape}")
    if k < 1:
        raise ValueError(f"k must be at least 1, got {k}")
    if method not in ("auto", "dense", "arnoldi"):
        raise ValueError(f"method must be 'auto', 'dense' or 'arnoldi', got {method!r}")
    ops = Operators.build(params.grid)
    state = evaluate(h.ravel().copy(), params, ops, strict=True)
    t_r = params.relaxation_time()
    n = ops.n
    if k >= n - 1 and method == "arnoldi":
        raise ValueError(f"k = {k}: Arnoldi needs k < n - 1 = {n - 1} unknowns")
    if method == "dense" or (method == "auto" and (n <= DENSE_LIMIT or k >= n - 1)):
        lam, vectors = _dense(state, params, ops)
        found = [(lam, vectors)]
        used, radii = np.array([0.0]), np.array([np.inf])
    else:
        found, radii = [], []
        used = np.asarray(shifts, dtype=np.float64) / t_r
        for sigma in used:
            lam, vectors, radius = _near(state, params, ops, float(sigma), k, tol)
            found.append((lam, vectors))
            radii.append(radius)
        radii = np.asarray(radii)
    values, columns = [], []
    for lam, vectors in found:  # merge: the shifts' disks overlap (repeated roots stay)
        earlier = np.asarray(values, dtype=np.complex128)
        for i in np.argsort(-lam.real, kind="stable"):
            scale = max(abs(lam[i]), 1.0 / t_r)
            if not np.any(np.abs(earlier - lam[i]) <= 1e-6 * scale):
                values.append(lam[i])
                columns.append(vectors[:, i])
    order = np.argsort(-np.real(values), kind="stable")
    eigenvalues = np.asarray(values, dtype=np.complex128)[order]
    vector = columns[order[0]]
    vector = vector * np.exp(-1j * np.angle(vector[np.argmax(np.abs(vector))]))  # phase 0
    lead = np.real(vector)
    lead = lead / lead[np.argmax(np.abs(lead))]
    mode = np.zeros(params.grid.size)
    mode[ops.interior] = lead
    return Spectrum(
        eigenvalues=eigenvalues,
        shifts=used,
        radii=radii,
        mode=mode.reshape(params.grid.shape),
        relaxation_time=t_r,
    )
