"""Is a steady state an attracting fixed point of the solver's large-dt iteration, and is it stable?

At large dt a PTC step solves for h with the areas of the previous state, a fixed-point map over
the routing. Linearised at a steady state with the facets fixed it is
``T = -J_h^-1 J_area = I - J_h^-1 J``, with ``J_h`` the Jacobian with the areas frozen and ``J``
the area-coupled one (``landvar.lem._state.system_matrix`` at 1/dt = 0 and
``coupled_operator``). If its spectral radius is above 1 the frozen-area iteration cannot
converge to that state from anywhere near it: only the area-coupled Newton steps (probes) can.
The script solves the case (or loads a state from ``--state``, a ``.npy`` of shape (n, n)),
checks its residual and prints the ``--k`` eigenvalues of T of largest modulus (ARPACK, each
product one LU solve and one area accumulation).

``--shifts s1 s2 ...`` also prints the eigenvalues of the area-coupled Jacobian ``J`` nearest
each shift s / t_r (t_r = ``LEMParams.relaxation_time``), times t_r, and the radius around each
shift within which all are listed (``landvar.lem.steady_state_spectrum``, shift-invert Arnoldi).
An eigenvalue with positive real part means a linearly unstable steady state (the facets held
fixed, as in the solver's Newton steps).

Usage::

    python benchmarks/contraction_lem.py --n 101 201 --m 0.5 --ci 1e3 --seed 1
    python benchmarks/contraction_lem.py --n 201 --m 0.5 --ci 1e3 --shifts 0 10 300

The domain is the paper's 100 m square (dx = 100/(n - 1) m), D = 0.005 m^2/yr, U = 0.01 m/yr.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # single-threaded, before numpy/numba load

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.sparse.linalg import LinearOperator, eigs  # noqa: E402

from landvar.lem import LEMParams, solve_steady_state, steady_state_spectrum  # noqa: E402
from landvar.lem._state import (  # noqa: E402
    Operators,
    State,
    coupled_operator,
    evaluate,
    factorize,
    system_matrix,
)

D, U, SIDE = 0.005, 0.01, 100.0


def frozen_area_map_eigenvalues(state: State, p: LEMParams, ops: Operators, k: int) -> np.ndarray:
    """The ``k`` eigenvalues of largest modulus of T = I - J_h^-1 J at ``state``."""
    mat = system_matrix(state, p, ops, 0.0)  # -J_h
    lu = factorize(mat)
    coupled = coupled_operator(state, p, ops, mat)  # -J
    # T v = v - (-J_h)^-1 (-J) v
    op = LinearOperator(
        mat.shape, matvec=lambda v: v - lu.solve(coupled.matvec(v)), dtype=np.float64
    )
    vals = eigs(op, k=k, which="LM", return_eigenvectors=False, maxiter=5000, tol=1e-8)
    return vals[np.argsort(-np.abs(vals))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, nargs="+", default=[101, 201], help="nodes per side")
    parser.add_argument("--m", type=float, default=0.5)
    parser.add_argument("--ci", type=float, default=1e3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--k", type=int, default=4, help="eigenvalues to print")
    parser.add_argument("--state", default=None, help=".npy steady state (one --n only)")
    parser.add_argument(
        "--shifts", type=float, nargs="*", default=[],
        help="also eigenvalues of J nearest these shifts [1/relaxation time]",
    )  # fmt: skip
    args = parser.parse_args()
    if args.state and len(args.n) != 1:
        parser.error("--state needs exactly one --n")
    print(f"{'n':>5} {'dx m':>6} {'m':>4} {'CI':>7} {'steps':>6} {'max|R|/U':>9}  |mu| of T")
    for n in args.n:
        p = LEMParams.from_ci(
            args.ci, nx=n, ny=n, dx=SIDE / (n - 1), m=args.m, D=D, U=U, seed=args.seed,
            max_steps=20000,
        )  # fmt: skip
        if args.state:
            h, steps = np.load(args.state), 0
        else:
            start = time.perf_counter()
            r = solve_steady_state(p)
            h, steps = r.elevation, r.steps
            if not r.converged:
                print(f"{n:>5} not converged after {time.perf_counter() - start:.0f} s")
                continue
        ops = Operators.build(p.grid)
        state = evaluate(h.ravel().copy(), p, ops, strict=True)
        mu = frozen_area_map_eigenvalues(state, p, ops, args.k)
        print(
            f"{n:>5} {p.grid.dx:>6.3g} {args.m:>4g} {args.ci:>7g} {steps:>6d} "
            f"{state.max_residual / U:>9.2e}  " + " ".join(f"{abs(v):.4f}" for v in mu),
            flush=True,
        )
        if args.shifts:
            spec = steady_state_spectrum(
                h, p, shifts=tuple(args.shifts), k=args.k, method="arnoldi"
            )
            t_r = spec.relaxation_time
            print(
                "      eigenvalues of J x t_r: "
                + " ".join(f"{v.real:+.3f}{v.imag:+.3f}j" for v in spec.eigenvalues * t_r)
                + "  (all within "
                + ", ".join(
                    f"{r * t_r:.3g} of {s * t_r:g}"
                    for s, r in zip(spec.shifts, spec.radii, strict=True)
                )
                + ")",
                flush=True,
            )


if __name__ == "__main__":
    main()
