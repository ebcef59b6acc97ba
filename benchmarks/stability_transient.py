"""Does a perturbation of a steady state grow or decay at the rate its spectrum says?

Solves a case on the paper's 100 m square (or loads a state from ``--state``, a ``.npy`` of
shape (n, n)), computes the leading eigenvalue sigma_max of the area-coupled Jacobian
(``landvar.lem.steady_state_spectrum``) and then integrates the model in physical time from
``h* + eps * mode`` (the leading eigenvector, both signs): linearly implicit Euler with the
frozen-area Jacobian and the areas re-routed every step, dt = ``--dt`` relaxation times. It
prints the growth rate of the perturbation's projection on the mode, which should approach
sigma_max as dt -> 0 while the perturbation stays small (the scheme's error is O(dt) and
largest for modes with grid-scale structure: halve ``--dt`` to see it).

Usage::

    python benchmarks/stability_transient.py --n 101 --m 0.5 --ci 1e3
    python benchmarks/stability_transient.py --n 201 --m 0.5 --ci 1e3 --dt 2e-4 --t-end 0.1

D = 0.005 m^2/yr, U = 0.01 m/yr, dx = 100/(n - 1) m, seed ``--seed`` of the random start.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # single-threaded, before numpy/numba load

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from landvar.lem import LEMParams, solve_steady_state, steady_state_spectrum  # noqa: E402
from landvar.lem._state import Operators, evaluate, factorize, system_matrix  # noqa: E402

D, U, SIDE = 0.005, 0.01, 100.0


def growth(h_star, mode, p, eps, dt, t_end, every):
    """(t / t_r, projection on the mode) along the transient from h* + eps mode."""
    ops = Operators.build(p.grid)
    state = evaluate(h_star.ravel() + eps * mode.ravel(), p, ops, strict=True)
    flat, norm = mode.ravel(), float(mode.ravel() @ mode.ravel())
    out, t, step = [], 0.0, 0
    while t < t_end:
        lu = factorize(system_matrix(state, p, ops, 1.0 / dt))
        h = state.h.copy()
        h[ops.interior] += lu.solve(state.f_signed[ops.interior])
        state = evaluate(h, p, ops, strict=True)
        t, step = t + dt, step + 1
        if step % every == 0:
            out.append((t, float((state.h - h_star.ravel()) @ flat) / norm))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=101, help="nodes per side")
    parser.add_argument("--m", type=float, default=0.5)
    parser.add_argument("--ci", type=float, default=1e3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--state", default=None, help=".npy steady state of shape (n, n)")
    parser.add_argument("--eps", type=float, default=1e-6, help="perturbation amplitude [m]")
    parser.add_argument("--dt", type=float, default=1e-3, help="time step [t_r]")
    parser.add_argument("--t-end", type=float, default=0.3, help="duration [t_r]")
    parser.add_argument("--every", type=int, default=20, help="steps between reports")
    args = parser.parse_args()
    p = LEMParams.from_ci(
        args.ci, nx=args.n, ny=args.n, dx=SIDE / (args.n - 1), m=args.m, D=D, U=U,
        seed=args.seed, max_steps=20000,
    )  # fmt: skip
    if args.state:
        h = np.load(args.state)
    else:
        r = solve_steady_state(p)
        if not r.converged:
            raise SystemExit(f"{args.n}^2 m = {args.m:g}, CI = {args.ci:g}: not converged")
        h = r.elevation
    start = time.perf_counter()
    spec = steady_state_spectrum(h, p)
    t_r = spec.relaxation_time
    print(
        f"{args.n}^2, m = {args.m:g}, CI = {args.ci:g}: sigma_max x t_r = "
        f"{spec.sigma_max * t_r:+.4f} ({time.perf_counter() - start:.1f} s); "
        f"transient with dt = {args.dt:g} t_r from h* +- {args.eps:g} m x mode"
    )
    for sign in (1.0, -1.0):
        track = growth(
            h, spec.mode, p, sign * args.eps, args.dt * t_r, args.t_end * t_r, args.every
        )
        for (t0, a0), (t1, a1) in zip(track, track[1:], strict=False):
            rate = np.log(abs(a1) / abs(a0)) / ((t1 - t0) / t_r)
            print(f"  sign {sign:+.0f}  t = {t1 / t_r:6.3f} t_r  projection {a1:+.3e} m  "
                  f"growth rate x t_r {rate:+.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
