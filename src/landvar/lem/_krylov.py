"""Right-preconditioned flexible GMRES for the LEM's step systems.

Why not :func:`scipy.sparse.linalg.gmres`: it preconditions from the left, so its inner
iteration stops on the *preconditioned* residual and only then checks the true one. With an
LU of an earlier step as preconditioner the two disagree; measured on 700 x 100, m = 0.5,
CI = 1e3, seed 0, 143 of the run's 152 fresh LUs (~0.3 s each) followed a GMRES call that
had passed the inner test after 2-4 iterations and failed the outer one. It also spends one
triangular solve on ``M b`` for its stopping test (~10 ms each at 7e4 unknowns, a solve per
call). Preconditioned from the right, the Arnoldi residual *is* the true residual (to
round-off), so the iteration stops exactly when the step is good enough, and keeping the
preconditioned basis vectors (flexible GMRES, Saad 1993) saves the final solve.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Vector = NDArray[np.float64]


@dataclass(frozen=True)
class KrylovResult:
    """Outcome of :func:`fgmres`: the iterate, whether it met the tolerance, and the cost."""

    x: Vector
    converged: bool
    iterations: int  # Arnoldi steps (one preconditioner and one operator application each)
    residual: float  # ||b - A x|| / ||b|| of the returned x, recomputed, not estimated


def fgmres(
    apply_a: Callable[[Vector], Vector],
    b: Vector,
    precondition: Callable[[Vector], Vector],
    x0: Vector | None = None,
    rtol: float = 1e-6,
    restart: int = 30,
    cycles: int = 1,
) -> KrylovResult:
    """Solve ``A x = b`` by restarted, right-preconditioned flexible GMRES.

    Parameters
    ----------
    apply_a, precondition : callable
        ``v -> A v`` and ``v -> M v`` with ``M`` an approximate inverse of ``A``; ``M`` may
        change between calls (flexible GMRES).
    b : ndarray, shape (n,)
        Right-hand side.
    x0 : ndarray, optional
        Initial guess (default 0), e.g. ``M b``.
    rtol : float
        Stop when ``||b - A x|| <= rtol * ||b||`` (2-norms).
    restart, cycles : int
        Arnoldi steps per cycle and number of cycles.

    Returns
    -------
    KrylovResult
        ``converged`` is judged on the recomputed residual of the returned ``x``.
    """
    b = np.asarray(b, dtype=np.float64)
    n = b.size
    bnorm = float(np.linalg.norm(b))
    x = np.zeros(n) if x0 is None else np.array(x0, dtype=np.float64)
    if bnorm == 0.0:
        return KrylovResult(np.zeros(n), True, 0, 0.0)
    target = rtol * bnorm
    r = b - apply_a(x) if x0 is not None else b.copy()
    beta = float(np.linalg.norm(r))
    iterations = 0
    if beta <= target:
        return KrylovResult(x, True, 0, beta / bnorm)
    basis = np.empty((restart + 1, n))  # orthonormal Arnoldi vectors V
    pre = np.empty((restart, n))  # their preconditioned images Z = M V
    hess = np.zeros((restart + 1, restart))
    for _ in range(cycles):
        basis[0] = r / beta
        g = np.zeros(restart + 1)  # rotated right-hand side beta e1
        g[0] = beta
        rot = np.zeros((restart, 2))  # Givens rotations (c, s)
        hess[:] = 0.0
        k = 0
        while k < restart:
            pre[k] = precondition(basis[k])
            w = apply_a(pre[k])
            # classical Gram-Schmidt, twice: as stable as modified G-S, as two matrix products
            h = basis[: k + 1] @ w
            w -= h @ basis[: k + 1]
            h2 = basis[: k + 1] @ w
            w -= h2 @ basis[: k + 1]
            h += h2
            wnorm = float(np.linalg.norm(w))
            col = np.zeros(restart + 1)
            col[: k + 1] = h
            col[k + 1] = wnorm
            for j in range(k):  # earlier rotations
                c, s = rot[j]
                col[j], col[j + 1] = c * col[j] + s * col[j + 1], -s * col[j] + c * col[j + 1]
            denom = float(np.hypot(col[k], col[k + 1]))
            c, s = (1.0, 0.0) if denom == 0.0 else (col[k] / denom, col[k + 1] / denom)
            rot[k] = c, s
            col[k], col[k + 1] = denom, 0.0
            g[k], g[k + 1] = c * g[k], -s * g[k]
            hess[:, k] = col
            k += 1
            iterations += 1
            breakdown = wnorm <= 1e-14 * float(np.linalg.norm(h))  # Krylov space invariant
            if abs(g[k]) <= target or breakdown:
                break
            basis[k] = w / wnorm
        # least squares in the Krylov space: back substitution on the rotated Hessenberg
        y = np.zeros(k)
        for i in range(k - 1, -1, -1):
            y[i] = (g[i] - hess[i, i + 1 : k] @ y[i + 1 :]) / hess[i, i] if hess[i, i] else 0.0
        x += y @ pre[:k]
        r = b - apply_a(x)
        beta = float(np.linalg.norm(r))
        if beta <= target or beta == 0.0:
            return KrylovResult(x, True, iterations, beta / bnorm)
    return KrylovResult(x, False, iterations, beta / bnorm)
