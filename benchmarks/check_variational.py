"""Agreement numbers and timings of landvar.variational on closed forms (prints tables).

Run: ``PYTHONPATH=src python benchmarks/check_variational.py`` (about half a minute).
Nothing here is asserted; the unit tests assert the bounds, this script shows the numbers.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import simpson

from landvar.variational import closed_forms as cf
from landvar.variational import second_variation as sv
from landvar.variational.diagnose import diagnose_steady_state
from landvar.variational.identities import continuum_identities
from landvar.variational.k0 import k0_functionals, solve_poisson
from landvar.variational.lattice import trapezoid

U, K = 0.01, 1e-3


def disc(n, m, k):
    return cf.disc_d0_variation_case(n, m, k, U, K)


def continuum(m, k, paper=False):
    return cf.disc_d0_second_variation(m, k, U, K, paper=paper)


def table_second_variation():
    print("Second variation on the D = 0 disc, g = b(r) cos(kθ) (k = 0 along the flow)")
    print(
        f"{'m':>4} {'k':>2} {'n':>4} {'full':>12} {'FD-Rich rel':>12} {'FD-central':>11} "
        f"{'vs contin.':>11} {'paper':>12} {'paper contin.':>13} {'cross frac':>10}"
    )
    for m in (0.5, 1.5, 2.0):
        for k in (0, 8):
            ref, refp = continuum(m, k), continuum(m, k, paper=True)
            for n in (101, 201, 401):
                h, g, dx = disc(n, m, k)
                a = sv.second_variation(h, g, dx, m, K, U)
                fd = sv.second_variation_fd(h, g, dx, m, K, U)
                print(
                    f"{m:4.1f} {k:2d} {n:4d} {a['full']:12.5g} "
                    f"{fd['value'] / a['full'] - 1:12.1e} {fd['central'] / a['full'] - 1:11.1e} "
                    f"{a['full'] / ref - 1:11.1e} {a['paper']:12.5g} {refp:13.5g} "
                    f"{a['cross_fraction']:10.2e}"
                )
    print()
    print("FD step: relative error of the curvature vs eta (m = 0.5, k = 8, n = 201)")
    h, g, dx = disc(201, 0.5, 8)
    exact = sv.second_variation(h, g, dx, 0.5, K, U)["full"]
    print(f"{'eta':>8} {'central':>10} {'Richardson':>11}")
    for eta in (1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6):
        fd = sv.second_variation_fd(h, g, dx, 0.5, K, U, eta=eta)
        print(f"{eta:8.0e} {fd['central'] / exact - 1:10.1e} {fd['value'] / exact - 1:11.1e}")
    print()


def table_stripe():
    print("Unchannelled stripe (m = 0.5, analytic a): continuum identities")
    l, D = 100.0, 0.005
    print(f"{'CI':>6} {'nodes':>6} {'res dh':>10} {'res boundary':>13} {'analytic gap':>13}")
    for ci in (10.0, 100.0, 1000.0):
        m = 0.5
        Kc = ci * D / l ** (m + 1)
        xi = np.linspace(0.0, 0.5, 200001)
        _, S, _ = cf.stripe_profile(xi, ci, m)
        int_h = 2 * l * (U * l**2 / D) * simpson(xi * S, x=xi)
        uplift = 2 * (U / Kc) * (l / 2) ** (2 - m) / (2 - m)
        boundary = -2 * (U * l / Kc) * (l / 2) ** (1 - m) * S[-1]
        gap = (int_h - uplift - boundary) / int_h
        for n in (100, 200, 400, 800):
            y = np.linspace(0.0, l, n)
            s = np.abs(y - l / 2)
            H, _, _ = cf.stripe_profile(s / l, ci, m)
            h = U * l**2 / D * H
            h[0] = h[-1] = 0.0
            out = continuum_identities(h, s, y[1] - y[0], m, Kc, D, U)
            print(
                f"{ci:6g} {n:6d} {out['residual_dh']:10.2e} {out['residual_boundary']:13.4f} "
                f"{gap:13.4f}"
            )
    print()


def table_k0():
    print("K = 0 square (l = 100 m, D = 0.005, U = 0.01)")
    D, l = 0.005, 100.0
    exact = cf.poisson_square_mean() * U * l**2 / D
    print(
        f"{'n':>4} {'mean rel err':>12} {'eps* paper':>11} {'eps* corr':>10} {'min corr rel':>12}"
    )
    for n in (51, 101, 201):
        dx = l / (n - 1)
        h = solve_poisson((n, n), dx, D, U)
        g = sv.random_smooth_variations(h.shape, 1, seed=0)[0]
        r = k0_functionals(h, g, dx, D, U)
        print(
            f"{n:4d} {trapezoid(h, dx) / l**2 / exact - 1:12.2e} {r['argmin_paper']:11.4f} "
            f"{r['argmin_corrected']:10.1e} {r['rel_min_corrected']:12.1e}"
        )
    print()


def table_timing():
    print("diagnose_steady_state wall time on pit-free random surfaces (second call, warm)")
    for ny, nx in ((101, 101), (101, 701)):
        rng = np.random.default_rng(0)
        i, j = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
        d = np.minimum.reduce([i, j, ny - 1 - i, nx - 1 - j]).astype(float)
        h = d + 0.9 * rng.random((ny, nx)) * (d > 0)
        diagnose_steady_state(h, 1.0, 0.5, 1e-3, 0.0, 0.01, n_dual=100)  # compile / warm up
        for label, kw in (("all blocks", {}), ("no 2nd var.", {"second_variation": False})):
            t = time.perf_counter()
            diagnose_steady_state(h, 1.0, 0.5, 1e-3, 0.0, 0.01, **kw)
            print(f"  {ny} x {nx:4d} {label:12s} {time.perf_counter() - t:6.2f} s")
    print()


if __name__ == "__main__":
    table_second_variation()
    table_stripe()
    table_k0()
    table_timing()
