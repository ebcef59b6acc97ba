"""Eigenvalues of the linearised LEM (landvar.lem.spectrum) against the discrete Laplacian's
closed form, a finite-difference Jacobian of the true residual, and the dense solve."""

import math

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from landvar.lem import LEMParams, solve_steady_state, spectrum, steady_state_residual
from landvar.lem.spectrum import steady_state_spectrum
from landvar.routing import route_dinf

D, U = 0.005, 0.01


def test_pure_diffusion_has_the_discrete_laplacians_spectrum():
    # K = 0: J = D lap_h with h = 0 on the edges, whose eigenvalues are
    # -(4 D / dx^2) (sin^2(p pi / 2(N-1)) + sin^2(q pi / 2(N-1))), p, q = 1 .. N-2, with
    # eigenvectors sin(p pi i/(N-1)) sin(q pi j/(N-1)). 31^2 nodes = 841 unknowns: the
    # shift-invert path. The operator is symmetric, so an eigenvalue is as accurate as ARPACK's
    # relative residual tol = 1e-10; 1e-9 leaves a factor 10. The eigenvector's error is the
    # residual over the gap to the next eigenvalue (~1.5 |lambda_11|): 1e-7 is ample.
    n, dx = 31, 2.0
    p = LEMParams(nx=n, ny=n, dx=dx, m=0.5, K=0.0, D=D, U=U)
    h = solve_steady_state(p).elevation
    spec = steady_state_spectrum(h, p, tol=1e-10, method="arnoldi")
    s = np.sin(np.arange(1, n - 1) * math.pi / (2 * (n - 1))) ** 2
    exact = np.sort((-(4 * D / dx**2) * (s[:, None] + s[None, :])).ravel())[::-1]
    found = np.sort(spec.eigenvalues.real)[::-1]
    assert np.abs(spec.eigenvalues.imag).max() <= 1e-9 * abs(exact[0])
    np.testing.assert_allclose(found, exact[: found.size], rtol=1e-9)
    assert found.size == 6  # repeated roots (p, q) and (q, p) are both kept
    i = np.arange(n) * math.pi / (n - 1)
    mode = np.outer(np.sin(i), np.sin(i))
    np.testing.assert_allclose(spec.mode, mode, atol=1e-7)
    assert spec.stable and spec.sigma_max == pytest.approx(exact[0], rel=1e-9)


@pytest.fixture(scope="module")
def channelled():
    """A channelled steady state small enough for dense checks (15^2 nodes, 169 unknowns)."""
    p = LEMParams.from_ci(1e3, nx=15, ny=15, dx=2.0, m=0.5, D=D, U=U, seed=3)
    r = solve_steady_state(p)
    assert r.converged
    return p, r.elevation


def test_dense_jacobian_matches_finite_differences_of_the_true_residual(channelled):
    # Central differences of steady_state_residual (its own routing and areas: independent of
    # the assembled coupled matrix) with eps = 1e-7 m. No facet may change at +-eps (checked),
    # so the FD derivative is that of the same smooth branch; its truncation error is
    # O(eps^2 R''') and its round-off ~1e-16 |R| / eps ~ 1e-11 yr^-1, both far below the
    # 1e-6 / t_r asked of each leading eigenvalue.
    p, h = channelled
    base = route_dinf(h, p.grid).facet
    eps = 1e-7
    interior = np.flatnonzero(~p.grid.is_outlet.ravel())
    jac = np.empty((interior.size, interior.size))
    for col, node in enumerate(interior):
        plus, minus = h.copy().ravel(), h.copy().ravel()
        plus[node] += eps
        minus[node] -= eps
        for trial in (plus, minus):
            assert np.array_equal(route_dinf(trial.reshape(h.shape), p.grid).facet, base)
        rp = steady_state_residual(plus.reshape(h.shape), p).ravel()[interior]
        rm = steady_state_residual(minus.reshape(h.shape), p).ravel()[interior]
        jac[:, col] = (rp - rm) / (2 * eps)
    fd = np.linalg.eigvals(jac)
    fd = fd[np.argsort(-fd.real)]
    spec = steady_state_spectrum(h, p, method="dense")
    t_r = spec.relaxation_time
    assert spec.eigenvalues.size == interior.size
    for lam in spec.eigenvalues[:5]:
        assert np.min(np.abs(fd - lam)) * t_r <= 1e-6
    assert spec.sigma_max == pytest.approx(fd[0].real, abs=1e-6 / t_r)


def test_arnoldi_lists_every_eigenvalue_within_its_radius(channelled):
    # The contract of the shift-invert result: each value found is an eigenvalue of the dense
    # Jacobian, and every dense eigenvalue within radius of a shift was found. The margin
    # 1e-8 (relative) keeps eigenvalues on a disk's rim out of the count.
    p, h = channelled
    dense = steady_state_spectrum(h, p, method="dense").eigenvalues
    spec = steady_state_spectrum(h, p, shifts=(0.0, 10.0), k=6, tol=1e-10, method="arnoldi")
    scale = np.maximum(np.abs(dense), 1.0 / spec.relaxation_time)
    for lam in spec.eigenvalues:
        assert np.min(np.abs(dense - lam) / scale) <= 1e-8
    for shift, radius in zip(spec.shifts, spec.radii, strict=True):
        inside = dense[np.abs(dense - shift) < radius * (1 - 1e-8)]
        assert inside.size >= 5  # k = 6 nearest, the farthest on the rim: not vacuous
        for lam in inside:
            assert np.min(np.abs(spec.eigenvalues - lam)) <= 1e-8 * max(abs(lam), 1.0)
    assert spec.sigma_max == pytest.approx(dense.real.max(), rel=1e-8)


@pytest.mark.parametrize("probe_rtol", [spectrum.PROBE_RTOL, -1.0])
def test_both_factorisations_give_the_dense_leading_eigenvalues(
    channelled, monkeypatch, probe_rtol
):
    # PROBE_RTOL = -1 rejects every diagonally pivoted LU, so the COLAMD fallback is used; both
    # paths must reproduce the dense leading eigenvalues to ARPACK's tolerance (1e-10, here
    # relative to max(|lambda|, 1 / t_r)).
    p, h = channelled
    monkeypatch.setattr(spectrum, "PROBE_RTOL", probe_rtol)
    dense = steady_state_spectrum(h, p, method="dense").eigenvalues
    spec = steady_state_spectrum(h, p, shifts=(0.0,), k=4, tol=1e-10, method="arnoldi")
    scale = np.maximum(np.abs(spec.eigenvalues), 1.0 / spec.relaxation_time)
    assert np.all(np.abs(dense[: spec.eigenvalues.size] - spec.eigenvalues) <= 1e-8 * scale)


def test_the_diagonally_pivoted_lu_passes_its_probe(channelled, monkeypatch):
    # On a channelled steady state the cheap factorisation is the one used (one splu call, its
    # residual at round-off), so the fallback is a guard, not the common path.
    from landvar.lem._state import Operators, coupled_matrix, evaluate, system_matrix

    p, h = channelled
    ops = Operators.build(p.grid)
    state = evaluate(h.ravel().copy(), p, ops, strict=True)
    big = sp.csc_matrix(coupled_matrix(state, p, ops, system_matrix(state, p, ops, 0.0)))
    orderings = []

    def recording_splu(matrix, permc_spec, **kwargs):
        orderings.append(permc_spec)
        return splu(matrix, permc_spec=permc_spec, **kwargs)

    monkeypatch.setattr(spectrum, "splu", recording_splu)
    lu = spectrum._factorize(big)
    assert orderings == ["MMD_AT_PLUS_A"]
    b = np.random.default_rng(3).standard_normal(big.shape[0])
    x = lu.solve(b)
    assert np.linalg.norm(big @ x - b) / np.linalg.norm(b) <= spectrum.PROBE_RTOL


def test_bad_arguments_are_refused(channelled):
    p, h = channelled
    with pytest.raises(ValueError, match="shape"):
        steady_state_spectrum(h[1:], p)
    with pytest.raises(ValueError, match="method"):
        steady_state_spectrum(h, p, method="lanczos")
    with pytest.raises(ValueError, match="k must be"):
        steady_state_spectrum(h, p, k=0)
    with pytest.raises(ValueError, match="k = 500"):
        steady_state_spectrum(h, p, k=500, method="arnoldi")
