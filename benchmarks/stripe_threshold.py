"""Why the discrete stripe's threshold needs transients, and what sets it: a printed comparison.

For each CI, on the periodic stripe of ``--cells`` across (landvar.stability.discrete):

- ``frozen``: the largest eigenvalue of the base state's frozen-facet Jacobian (what
  ``landvar.lem.steady_state_spectrum`` linearises: at r = 0 the facet split has no derivative
  on the routed side, so the channelling feedback is absent);
- ``transient``: the growth rate of small perturbations (Richardson in dt), the discrete model's
  own answer;
- ``continuum`` and ``D∞ turning``: the fastest continuum rate, with c = 1 and c = 4/π.

All rates in units of D / l². Then, with ``--scan``, the rate of one-wavelength stripes against
their period at one CI (how flat σ(λ) is near its maximum, which sets how finely to scan).

    python benchmarks/stripe_threshold.py [--m 1] [--cells 99] [--ci 20 25 30 35 40]
    python benchmarks/stripe_threshold.py --scan 27.7
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from landvar.stability import fastest_mode  # noqa: E402
from landvar.stability.continuum import DINF_TURNING  # noqa: E402
from landvar.stability.discrete import (  # noqa: E402
    PeriodicStripe,
    extrapolated_rate,
    perturbation_growth,
)

WIDTH = 100.0


def frozen_rate(stripe: PeriodicStripe) -> float:
    """Largest eigenvalue of the frozen-facet Jacobian [D / l²]: the x-invariant (k = 0) block,
    the others only add the x-Laplacian's negative eigenvalues."""
    column = PeriodicStripe(stripe.ny, 1, stripe.width, stripe.m, stripe.ci, stripe.D, stripe.U)
    _, area = column.evaluate(column.base_state())
    jac = column.frozen_jacobian(area).toarray()[1:-1, 1:-1] * column.time_scale
    return float(np.max(np.linalg.eigvals(jac).real))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--m", type=float, default=1.0)
    parser.add_argument("--cells", type=int, default=99, help="odd: dx = 100 m / cells")
    parser.add_argument("--ci", type=float, nargs="+", default=[20.0, 25.0, 30.0, 35.0, 40.0])
    parser.add_argument("--scan", type=float, default=None, help="CI of a period scan instead")
    args = parser.parse_args()
    ny = args.cells + 1
    dx = WIDTH / args.cells
    if args.scan is not None:
        print(f"m = {args.m:g}, dx = {dx:.4g} m, CI = {args.scan:g}: one-wavelength stripes")
        print("| columns | wavelength m | rate |\n| ---: | ---: | ---: |")
        for nx in range(int(0.3 * args.cells), int(0.6 * args.cells) + 1):
            stripe = PeriodicStripe(ny, nx, WIDTH, args.m, args.scan)
            rate = perturbation_growth(stripe, t_end=1.0, dt=5e-3).rate
            print(f"| {nx} | {nx * dx:.2f} | {rate:.3f} |")
        return
    nx = int(round(2 * WIDTH / dx))
    print(f"m = {args.m:g}, stripe {ny} x {nx} (dx = {dx:.4g} m); rates in D / l^2")
    print("| CI | frozen | transient | continuum | D∞ turning | s |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: |")
    for ci in args.ci:
        start = time.perf_counter()
        stripe = PeriodicStripe(ny, nx, WIDTH, args.m, ci)
        frozen = frozen_rate(stripe)
        transient, _, _ = extrapolated_rate(stripe, dt=1e-3, t_end=0.3)
        continuum = fastest_mode(ci, args.m, 32).sigma
        dinf = fastest_mode(ci, args.m, 32, turning=DINF_TURNING).sigma
        took = time.perf_counter() - start
        rates = " | ".join(f"{r:.2f}" for r in (frozen, transient, continuum, dinf))
        print(f"| {ci:g} | {rates} | {took:.0f} |")


if __name__ == "__main__":
    main()
