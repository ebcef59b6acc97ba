"""Flexible GMRES of the LEM (``landvar.lem._krylov``) against direct sparse solves."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import splu, spsolve

from landvar.lem._krylov import fgmres


def _matrix(n: int, seed: int, dominance: float = 1.2) -> sp.csc_matrix:
    """A nonsymmetric sparse matrix, row-wise diagonally dominant by ``dominance`` (so its
    condition number is modest and direct solves are exact to ~1e-14)."""
    rng = np.random.default_rng(seed)
    off = sp.random(n, n, density=5.0 / n, random_state=rng, format="csr")
    off.data = -off.data
    off.setdiag(0.0)
    diag = dominance * np.asarray(abs(off).sum(axis=1)).ravel() + 1e-3
    return (off + sp.diags(diag)).tocsc()


def _true_residual(a, x, b) -> float:
    return float(np.linalg.norm(b - a @ x) / np.linalg.norm(b))


@pytest.mark.parametrize("seed", range(4))
def test_unpreconditioned_gmres_reaches_its_tolerance_and_the_direct_solution(seed: int) -> None:
    a = _matrix(300, seed)
    b = np.random.default_rng(100 + seed).standard_normal(300)
    out = fgmres(a.dot, b, lambda v: v, rtol=1e-10, restart=40, cycles=50)
    assert out.converged
    # the reported residual is recomputed from x: equal to round-off
    assert out.residual == pytest.approx(_true_residual(a, out.x, b), rel=1e-12, abs=1e-16)
    assert out.residual <= 1e-10
    exact = spsolve(a, b)
    # forward error <= cond * backward error; cond of these matrices is < 1e2 (dominance 1.2)
    np.testing.assert_allclose(out.x, exact, rtol=0, atol=1e-8 * np.abs(exact).max())


def test_an_exact_preconditioner_converges_in_one_iteration() -> None:
    a = _matrix(400, 7)
    lu = splu(a)
    b = np.random.default_rng(8).standard_normal(400)
    out = fgmres(a.dot, b, lu.solve, rtol=1e-12, restart=10)
    assert out.converged and out.iterations == 1
    # x is the LU solution times the one Arnoldi coefficient (1 to round-off): its backward
    # error is that of the direct solve itself, up to a factor 2 for the extra roundings
    direct = _true_residual(a, lu.solve(b), b)
    assert direct < 1e-12
    assert out.residual <= 2.0 * direct + 1e-16


def test_an_old_lu_as_preconditioner_needs_a_few_iterations() -> None:
    # the LEM's use: the LU of a nearby matrix (another dt, drifted coefficients)
    a = _matrix(500, 9)
    rng = np.random.default_rng(10)
    old = (a + sp.diags(0.3 * rng.random(500) * a.diagonal())).tocsc()
    lu = splu(old)
    b = rng.standard_normal(500)
    out = fgmres(a.dot, b, lu.solve, x0=lu.solve(b), rtol=1e-8, restart=20)
    assert out.converged and 1 <= out.iterations <= 20
    assert out.residual <= 1e-8
    assert out.residual == pytest.approx(_true_residual(a, out.x, b), rel=1e-12, abs=1e-16)


def test_a_budget_too_small_reports_failure_with_the_true_residual() -> None:
    # weak dominance and no preconditioner: two Arnoldi steps cannot reach 1e-10
    a = _matrix(300, 11, dominance=1.01)
    b = np.random.default_rng(12).standard_normal(300)
    out = fgmres(a.dot, b, lambda v: v, rtol=1e-10, restart=2, cycles=1)
    assert not out.converged and out.iterations == 2
    assert out.residual > 1e-10
    assert out.residual == pytest.approx(_true_residual(a, out.x, b), rel=1e-12)
    # GMRES minimises the residual over its space: never worse than the start (x = 0)
    assert out.residual < 1.0


def test_zero_right_hand_side_and_exact_start() -> None:
    a = _matrix(50, 13)
    out = fgmres(a.dot, np.zeros(50), lambda v: v)
    assert out.converged and out.iterations == 0 and not out.x.any()
    b = np.random.default_rng(14).standard_normal(50)
    exact = spsolve(a, b)
    out = fgmres(a.dot, b, lambda v: v, x0=exact, rtol=1e-8)
    assert out.converged and out.iterations == 0
    np.testing.assert_array_equal(out.x, exact)
