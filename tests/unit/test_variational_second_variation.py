"""Second variation of J2: FD curvature vs the analytic discrete formula vs the continuum.

Closed form: the D = 0 radial steady state on the unit disc (a = r/2, |h'| = (U/K)(r/2)^(−m)),
sampled on a square lattice around it. Variations g = b(r) cos(kθ) with b = sin⁴ on the
annulus 0.3 ≤ r ≤ 0.8: k = 0 is along the flow (∇g ∥ ∇h), k = 8 mostly across it.
"""

import numpy as np
import pytest

from landvar.variational import closed_forms as cf
from landvar.variational import second_variation as sv

U, K = 0.01, 1e-3


def disc(n, m, k):
    return cf.disc_d0_variation_case(n, m, k, U, K)


def continuum(m, k, paper=False):
    """∫∫ over the annulus of the full (or the paper's) second variation, by quadrature."""
    return cf.disc_d0_second_variation(m, k, U, K, paper=paper)


@pytest.mark.parametrize("m", [0.5, 1.5, 2.0])
def test_disc_along_flow(m):
    h, g, dx = disc(201, m, 0)
    a = sv.second_variation(h, g, dx, m, K, U)
    fd = sv.second_variation_fd(h, g, dx, m, K, U)
    # The bar is 1e-4; Richardson-extrapolated increments reach ~2e-12 here (measured), so
    # 1e-9 leaves three orders of margin for platform round-off.
    assert fd["value"] == pytest.approx(a["full"], rel=1e-9)
    # plain central difference: O(η²) = 1e-6 truncation (measured 7e-7)
    assert fd["central"] == pytest.approx(a["full"], rel=5e-6)
    # along-flow: the discrete cross-flow part is O(dx²)-small (measured 2.5e-7) and the
    # paper's formula agrees with the full one to the same order (measured 4e-7)
    assert a["cross_fraction"] < 1e-5
    assert a["paper"] == pytest.approx(a["full"], rel=1e-5)
    assert np.sign(a["full"]) == np.sign(1 - m)
    # discrete vs continuum at dx = 0.01: O(dx²), measured 3.1e-3 (checked for order below)
    assert a["full"] == pytest.approx(continuum(m, 0), rel=5e-3)


@pytest.mark.parametrize("m", [0.5, 1.5])
def test_disc_cross_flow_flips_sign(m):
    h, g, dx = disc(201, m, 8)
    a = sv.second_variation(h, g, dx, m, K, U)
    fd = sv.second_variation_fd(h, g, dx, m, K, U)
    assert fd["value"] == pytest.approx(a["full"], rel=1e-9)  # measured 6e-12 (bar 1e-4)
    assert a["cross_fraction"] > 0.6  # measured 0.69 (m=0.5), 0.68 (m=1.5)
    # the full second variation has the sign opposite to (1 − m); the paper's formula keeps
    # the sign of (1 − m): it is wrong for this variation
    assert np.sign(a["full"]) == -np.sign(1 - m)
    assert np.sign(a["paper"]) == np.sign(1 - m)
    assert np.sign(continuum(m, 8)) == -np.sign(1 - m)
    # discrete vs continuum: measured 1.3e-2 (m=0.5: small total from cancelling parts), 3e-3
    assert a["full"] == pytest.approx(continuum(m, 8), rel=2e-2)
    assert a["paper"] == pytest.approx(continuum(m, 8, paper=True), rel=5e-3)


@pytest.mark.parametrize("k", [0, 8])
def test_disc_discrete_converges_to_continuum_second_order(k):
    # cell-centred gradients and one-point-per-cell quadrature are second order: halving dx
    # divides the error by ~4 (measured 3.97-3.99); asserted > 3.5.
    m = 0.5
    ref = continuum(m, k)
    errs = []
    for n in (101, 201):
        h, g, dx = disc(n, m, k)
        errs.append(abs(sv.second_variation(h, g, dx, m, K, U)["full"] / ref - 1))
    assert errs[0] / errs[1] > 3.5


@pytest.mark.parametrize("m", [0.5, 1.5])
def test_random_smooth_modes_fd_and_direct_difference(m):
    h, _, dx = disc(101, m, 0)
    gs = sv.random_smooth_variations(h.shape, 6, seed=11)
    for g in gs:
        a = sv.second_variation(h, g, dx, m, K, U)["full"]
        assert sv.second_variation_fd(h, g, dx, m, K, U)["value"] == pytest.approx(a, rel=1e-9)
    # independent path: naive second difference of the whole functional J2 at ε = 3e-3
    # (truncation O(ε²) ~ 3e-6 relative, measured 3.3e-6 / 3.2e-7); asserted 2e-5
    g = gs[0]
    a = sv.second_variation(h, g, dx, m, K, U)["full"]
    eps = 3e-3
    d2 = (
        sv.j2_value(h + eps * g, dx, m, K, U)
        - 2 * sv.j2_value(h, dx, m, K, U)
        + sv.j2_value(h - eps * g, dx, m, K, U)
    ) / eps**2
    assert d2 == pytest.approx(a, rel=2e-5)
    # same seed, same variations; different seed, different ones
    again = sv.random_smooth_variations(h.shape, 6, seed=11)
    assert all(np.array_equal(x, y) for x, y in zip(gs, again, strict=True))
    assert not np.array_equal(gs[0], sv.random_smooth_variations(h.shape, 1, seed=12)[0])


@pytest.mark.parametrize("m", [0.5, 1.5])
def test_smooth_spectrum_indefinite_in_2d(m):
    # On the disc, the second variation restricted to the 36 smoothest sine modes has both
    # signs (measured λ from −2.3 to 24 for m = 0.5, −0.27 to 0.59 for m = 1.5); the extreme
    # mode of the wrong sign is cross-flow dominated.
    h, _, dx = disc(101, m, 0)
    spec = sv.smooth_mode_spectrum(h, dx, m, K, U, n_modes=6)
    lam = spec["eigenvalues"]
    assert lam[0] < 0 < lam[-1]
    wrong = "min" if m < 1 else "max"
    assert spec[f"cross_fraction_{wrong}"] > 0.5
    # the eigenvector's Rayleigh quotient is its second variation (consistency of Q and M)
    g = spec[f"mode_{wrong}"]
    q = sv.second_variation(h, g, dx, m, K, U)["full"] / (dx**2 * np.sum(g**2))
    assert q == pytest.approx(lam[0] if m < 1 else lam[-1], rel=1e-9)


@pytest.mark.parametrize("m", [0.5, 1.5])
def test_1d_second_variation_definite_with_sign_of_1_minus_m(m):
    # In 1-D every variation is along the flow, so the paper's sign claim holds: all smooth
    # eigenvalues have the sign of (1 − m). D = 0 half-stripe h(s) on s ∈ [5, 50] m (away from
    # the divide singularity).
    s = np.linspace(5.0, 50.0, 181)
    h = cf.stripe_d0_elevation(s, 50.0, m, U, K)
    spec = sv.smooth_mode_spectrum(h, s[1] - s[0], m, K, U, n_modes=20)
    assert np.all(np.sign(spec["eigenvalues"]) == np.sign(1 - m))
    g = sv.random_smooth_variations(h.shape, 1, seed=3, n_modes=20)[0]
    a = sv.second_variation(h, g, s[1] - s[0], m, K, U)
    assert a["paper"] == pytest.approx(a["full"], rel=1e-12)  # 1-D: the paper is exact
    # round-off of |γ|² − (Ĝ·γ)²: in 1-D (Gγ)²/G² and γ² differ by <= 6u (u = 2^-53) per cell,
    # so the fraction is <= 6u whatever the weights |G|^(p−2) (numpy's power) are
    assert a["cross_fraction"] < 1e-15


def test_along_flow_variations_are_parallel_on_disc():
    # g = φ(h) has ∇g ∥ ∇h in the continuum; on the lattice the cell gradients are parallel up
    # to O(dx²) (measured cross fractions 2e-9 to 3e-6 at dx = 0.01; asserted < 1e-4). Their
    # second variation has the sign of 1 − m.
    for m in (0.5, 1.5):
        h, _, dx = disc(201, m, 0)
        for g in sv.along_flow_variations(h, 3):
            a = sv.second_variation(h, g, dx, m, K, U)
            assert a["cross_fraction"] < 1e-4
            assert np.sign(a["full"]) == np.sign(1 - m)


def test_validation():
    h, g, dx = disc(21, 0.5, 0)
    bad = g.copy()
    bad[0, 5] = 1.0
    with pytest.raises(ValueError, match="boundary"):
        sv.second_variation(h, bad, dx, 0.5, K, U)
    with pytest.raises(ValueError, match="eta"):
        sv.second_variation_fd(h, g, dx, 0.5, K, U, eta=0.5)
    with pytest.raises(ValueError, match="zero gradient"):
        sv.second_variation(h, np.zeros_like(h), dx, 0.5, K, U)
    with pytest.raises(ValueError, match="m"):
        sv.second_variation(h, g, dx, -1.0, K, U)
