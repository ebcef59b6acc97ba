"""Does a landscape settle? Evolve it in physical time and measure how it repeats.

Runs :func:`landvar.lem.evolve` from a given surface at each time step of ``--dt`` (in
relaxation times, each run starting where the previous one ended), drops a burn-in, and prints
per dt:

- the recurrence of the trajectory (:class:`landvar.lem.TrajectorySketch`): the fundamental lag
  as a period [relaxation times, kyr] and its misfit (0: exactly periodic; of order 1: a
  monotone approach or irregular motion);
- the oscillation: the largest range of h at a node over the span [m], the nodes whose range
  exceeds 1 cm, and where the largest range sits;
- max|R|/U over the span (a steady state has it below the solver's tolerance).

Then the period against dt: the Richardson estimate of its dt -> 0 limit
(:func:`landvar.resolution.richardson.richardson`; the step is first order, so a period that
belongs to the model and not to the step converges like dt). This is how
``docs/solver.md`` shows that the 401² square at m = 0.5, CI = 1e3 ends on an oscillation.

Usage::

    python benchmarks/orbit_lem.py --init state.npy --m 0.5 --ci 1e3 \\
        [--dt 0.05 0.0125 0.003125] [--span 12] [--burn 4] [--length 100]

``state.npy`` holds an (n, n) surface on the ``--length`` m square (dx = length / (n - 1));
``--init`` may also be a LEM netCDF (its ``elevation``). D = 0.005 m²/yr, U = 0.01 m/yr, the
pipeline's. Single-threaded.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # single-threaded, before numpy/numba load

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from landvar.lem import LEMParams, TrajectorySketch, evolve  # noqa: E402
from landvar.resolution.richardson import richardson  # noqa: E402


def load_surface(path: str) -> np.ndarray:
    if path.endswith(".nc"):
        from landvar.io import read_dataset

        with read_dataset(path, "lem") as ds:
            return np.asarray(ds["elevation"].values, dtype=float)
    return np.asarray(np.load(path), dtype=float)


def run_dt(
    h0, p: LEMParams, fraction: float, span: float, burn: float, window, save: str | None = None
) -> tuple[dict, np.ndarray]:
    """Evolve ``burn + span`` relaxation times at dt = ``fraction`` relaxation times; sketch
    the whole surface and, if ``window`` (a boolean mask) is given, the nodes inside it."""
    burn_steps = int(round(burn / fraction))
    span_steps = int(round(span / fraction))
    inside = None if window is None else window.ravel()
    sketches = {"all": TrajectorySketch(h0.size, seed=0)}
    if inside is not None:
        sketches["window"] = TrajectorySketch(int(inside.sum()), seed=0)
    low = np.full(h0.size, np.inf)
    high = np.full(h0.size, -np.inf)
    residuals: list[float] = []
    count = [0]

    def observe(h):
        count[0] += 1
        if count[0] > burn_steps:
            sketches["all"].add(h)
            if inside is not None:
                sketches["window"].add(h[inside])
            np.minimum(low, h, out=low)
            np.maximum(high, h, out=high)

    def progress(step, t, dt, residual, final=False):
        if step > burn_steps and not final:
            residuals.append(residual)

    start = time.perf_counter()
    run = p.replace(max_steps=burn_steps + span_steps, max_wall_time=1e9)
    result = evolve(run, h0, fraction * p.relaxation_time(), progress=progress, observe=observe)
    wall = time.perf_counter() - start
    if save:
        arrays = {f"sketches_{k}": v.sketches for k, v in sketches.items()}
        np.savez(f"{save}_dt{fraction:g}.npz", residuals=residuals, **arrays)
    row = {"dt": fraction, "steps": result.steps, "wall": wall, "converged": result.converged}
    min_lag = max(2, int(round(0.2 / fraction)))
    if result.converged or len(sketches["all"]) < 3 * min_lag:
        return row, result.elevation
    amplitude = (high - low).reshape(p.grid.shape)
    worst = np.unravel_index(int(np.argmax(amplitude)), amplitude.shape)
    row.update(
        amplitude=float(amplitude.max()),
        where=(worst[0] * p.dx, worst[1] * p.dx),
        moving=int((amplitude > 0.01).sum()),
        r_min=min(residuals),
        r_max=max(residuals),
    )
    for name, sketch in sketches.items():
        best = sketch.recurrence(min_lag=min_lag)
        row[name] = (best.lag * fraction, best.misfit)
    return row, result.elevation


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--init", required=True, help=".npy surface or LEM netCDF")
    parser.add_argument("--m", type=float, default=0.5)
    parser.add_argument("--ci", type=float, default=1e3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--length", type=float, default=100.0, help="side of the square [m]")
    parser.add_argument(
        "--dt", type=float, nargs="+", default=[0.05, 0.0125, 0.003125],
        help="time steps [relaxation times], each run starting where the previous ended",
    )  # fmt: skip
    parser.add_argument("--span", type=float, default=12.0, help="measured span [relax. times]")
    parser.add_argument("--burn", type=float, default=4.0, help="dropped first [relax. times]")
    parser.add_argument(
        "--window", type=float, nargs=4, metavar=("Y0", "Y1", "X0", "X1"), default=None,
        help="also sketch the nodes with Y0 <= y <= Y1, X0 <= x <= X1 [m] on their own",
    )  # fmt: skip
    parser.add_argument("--save", default=None, help="save sketches, residuals: PREFIX_dt*.npz")
    args = parser.parse_args()

    h = load_surface(args.init)
    n = h.shape[0]
    p = LEMParams.from_ci(
        args.ci, nx=n, ny=n, dx=args.length / (n - 1), m=args.m, D=0.005, U=0.01, seed=args.seed
    )
    tr = p.relaxation_time()
    window = None
    if args.window:
        y0, y1, x0, x1 = args.window
        y, x = np.mgrid[0:n, 0:n] * p.dx
        window = (y >= y0) & (y <= y1) & (x >= x0) & (x <= x1)
    print(
        f"{n}² square, dx = {p.dx:g} m, m = {args.m:g}, CI = {args.ci:g}; relaxation time "
        f"{tr:.0f} yr; burn-in {args.burn:g}, span {args.span:g} relaxation times"
        + ("" if window is None else f"; window {args.window} m: {int(window.sum())} nodes")
    )
    print(
        "periods [relaxation times] and misfits (0: repeats exactly) of the whole surface and"
        " of the window; range: largest max - min of h at a node over the span"
    )
    print(
        f"{'dt t_r':>9} {'steps':>6} {'wall s':>7} {'period':>7} {'misfit':>7} {'window':>7} "
        f"{'misfit':>7} {'range m':>8} {'at (y, x) m':>14} {'>1 cm':>6} {'max|R|/U':>13}"
    )
    rows = []
    for fraction in args.dt:
        row, h = run_dt(h, p, fraction, args.span, args.burn, window, args.save)
        rows.append(row)
        if "all" not in row:
            state = "converged" if row["converged"] else "too short to judge"
            print(f"{fraction:>9.4g} {row['steps']:>6d} {row['wall']:>7.0f}  {state}", flush=True)
            continue
        period, misfit = row["all"]
        wperiod, wmisfit = row.get("window", (np.nan, np.nan))
        where = "({:.1f}, {:.1f})".format(*row["where"])
        print(
            f"{fraction:>9.4g} {row['steps']:>6d} {row['wall']:>7.0f} {period:>7.3f} "
            f"{misfit:>7.3f} {wperiod:>7.3f} {wmisfit:>7.3f} {row['amplitude']:>8.3f} "
            f"{where:>14} {row['moving']:>6d} {row['r_min']:>6.2g}-{row['r_max']:<6.2g}",
            flush=True,
        )
    key = "window" if window is not None else "all"
    periodic = [r for r in rows if key in r]
    if len(periodic) >= 3:
        fit = richardson([r["dt"] for r in periodic], [r[key][0] for r in periodic])
        verdict = "asymptotic" if fit.asymptotic else f"not asymptotic ({fit.reason})"
        print(
            f"{key} period as dt -> 0: {fit.limit:.3f} relaxation times "
            f"({fit.limit * tr / 1e3:.2f} kyr), observed order {fit.order:.2f}, {verdict}"
        )


if __name__ == "__main__":
    main()
