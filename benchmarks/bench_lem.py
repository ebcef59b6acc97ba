"""Benchmark of the LEM steady-state solver on the paper's domains (issue 3).

Runs, single-threaded, from the seeded random initial surface (no continuation):

- the 100 m x 100 m square (101 x 101 nodes, l = 100 m) for m in {0.5, 1, 1.5} and
  CI in {10, 1e2, 1e3, 1e4, 1e5};
- the 700 m x 100 m stripe (701 x 101 nodes, l = 100 m between the long edges) for m = 0.5
  and CI in {10, 1e2, 1e3};

with D = 0.005 m^2/yr, U = 0.01 m/yr, and prints per case the wall and CPU time, the steps
(accepted pseudo-time steps; of them area-coupled; LU factorisations; stall kicks), the final
max|R|/U, the trapezoid mean elevation and two measures of dissection:

- ``valleys``: valleys crossing the ring of nodes l/10 inside the outlet edges, i.e. peaks of
  ln a along that closed ring with a prominence of at least ln 2 (a at least twice the minima
  that separate the peak from its neighbours). An unchannelled dome gives one broad peak per
  side (4 on the square, where the flow off each flank converges on the side's midline);
  every valley that reaches the ring adds one.
- ``basins``: outlet (edge) nodes that collect at least 1 % of the domain area (0 on an
  unchannelled dome, whose flow spreads over the whole perimeter).
- ``heads``: channel heads at the threshold a_c = l: nodes with a >= a_c none of whose
  donors has a >= a_c. Unchannelled surfaces keep a below ~l/2 (the square dome's largest
  values sit on the sides' midlines, the stripe's at its long edges), so the count is 0 there;
  otherwise it counts the valleys that collect at least l x (contour width) of area.

Usage::

    python benchmarks/bench_lem.py [--only square|stripe] [--seeds 0 1 2] [--png /tmp/lem_grid.png]
    python benchmarks/bench_lem.py --scaling [--sizes 101 201 401 801] [--cases 0.5:1e3 ...]
        [--sequence] [--seeds 1] [--max-wall 3600]

``--scaling`` solves the same 100 m square at finer grids (dx = 100/(n - 1) m) and prints the
time against the number of nodes N, with the exponent p of wall ~ N^p fitted over the
converged sizes; ``--sequence`` starts each size from the previous one's steady state.

``--png`` renders the 15 square steady states of the first seed as hillshades (rows m,
columns CI). Every run may take up to 3000 steps (the pipeline's default limit).
``--hard`` runs the cases that shaped the solver (``HARD_CASES``, with the behaviour expected of
each; use ``--max-wall`` to bound the fine-grid ones).
``--policy FIELD=VALUE ...`` runs with a changed :class:`landvar.lem.SolverPolicy` (e.g.
``--policy coupled_residual=0`` never tries the in-loop coupled step): how a mechanism of the
solver is measured to matter.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # single-threaded, before numpy/numba load

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.signal import find_peaks  # noqa: E402

from landvar.lem import LEMParams, SolverPolicy, solve_steady_state  # noqa: E402

D, U = 0.005, 0.01
SQUARE_M = (0.5, 1.0, 1.5)
SQUARE_CI = (10.0, 1e2, 1e3, 1e4, 1e5)
STRIPE_CI = (10.0, 1e2, 1e3)

#: Cases that made the solver what it is (docs/solver.md, "Why each mechanism exists"), each with
#: the behaviour expected of it (whether it converges) and why it is on the list (the mechanism it
#: needed when it was found; paths are chaotic, so today's run may not need it any more).
#: ``--hard`` runs them and prints what they did.
HARD_CASES = [
    # (name, nx, ny, dx, m, CI, seed, converges, why listed)
    ("square-kicks", 101, 101, 1.0, 0.5, 1e3, 20201214, True, "sliding mode: kicks"),
    ("square-probe", 101, 101, 1.0, 0.5, 1e4, 2, True, "frozen-area map wanders: probes"),
    ("square-stall", 101, 101, 1.0, 0.5, 1e4, 1, True, "stall at 5e-5: restarts"),
    ("square-kicks-ci1e5", 101, 101, 1.0, 0.5, 1e5, 4, True, "sliding mode: kicks"),
    ("square-slow-m1.5", 101, 101, 1.0, 1.5, 1e4, 3, True, "2665 steps, 20 restarts"),
    ("stripe-wander", 701, 101, 1.0, 0.5, 1e2, 20201214, True, "wanders at 0.09: retry"),
    ("stripe-pipeline", 701, 101, 1.0, 0.5, 1e3, 20201214, True, "pipeline's slowest job"),
    ("square401-m1.5", 401, 401, 0.25, 1.5, 1e3, 1, True, "fine grid that converges"),
    ("square401-m0.5", 401, 401, 0.25, 0.5, 1e3, 1, False, "issue 14: wanders"),
]


def ring(array: np.ndarray, inset: int) -> np.ndarray:
    """Values on the closed rectangular ring ``inset`` nodes inside the edges, in order."""
    ny, nx = array.shape
    r0, r1, c0, c1 = inset, ny - 1 - inset, inset, nx - 1 - inset
    south = array[r0, c0:c1]
    east = array[r0:r1, c1]
    north = array[r1, c1:c0:-1]
    west = array[r1:r0:-1, c0]
    return np.concatenate([south, east, north, west])


def valleys(a: np.ndarray, length_nodes: int) -> int:
    """Prominent peaks of ln a on the ring l/10 inside the edges (see module docstring)."""
    values = np.log(ring(a, max(1, length_nodes // 10)))
    # the ring is closed: pad with a wrap so peaks at the seam are seen exactly once
    n = values.size
    wrapped = np.concatenate([values, values, values])
    peaks, _ = find_peaks(wrapped, prominence=np.log(2.0))
    return int(np.sum((peaks >= n) & (peaks < 2 * n)))


def basins(area: np.ndarray, edge: np.ndarray, domain_area: float) -> int:
    """Outlet nodes collecting at least 1 % of the domain area."""
    return int(np.sum(area[edge] >= 0.01 * domain_area))


def heads(a: np.ndarray, routing, threshold: float) -> int:
    """Nodes with a >= threshold whose donors all have a < threshold (see module docstring)."""
    flat = a.ravel()
    channel = flat >= threshold
    fed = np.zeros(flat.size, dtype=bool)  # has a donor in the channel set
    receivers = routing.receivers
    for k in range(receivers.shape[1]):
        rec = receivers[:, k]
        ok = (rec >= 0) & channel & (routing.proportions[:, k] > 0)
        fed[rec[ok]] = True
    interior = ~routing.grid.is_outlet.ravel()
    return int(np.sum(channel & ~fed & interior))


def run_case(
    nx: int,
    ny: int,
    m: float,
    ci: float,
    seed: int = 0,
    dx: float = 1.0,
    initial: tuple | None = None,
    max_steps: int = 3000,
    max_wall_time: float = 3600.0,
    policy: SolverPolicy | None = None,
):
    """One solve; ``initial`` = (elevation, grid) of a coarser steady state (grid sequencing)."""
    p = LEMParams.from_ci(
        ci, nx=nx, ny=ny, dx=dx, m=m, D=D, U=U, seed=seed, max_steps=max_steps,
        max_wall_time=max_wall_time,
    )  # fmt: skip
    start, start_grid = initial if initial is not None else (None, None)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    r = solve_steady_state(p, initial=start, initial_grid=start_grid, policy=policy)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    grid = p.grid
    row = dict(
        domain=f"{(nx - 1) * dx:g}x{(ny - 1) * dx:g}",
        nodes=nx * ny,
        dx=dx,
        restarts=r.restarts,
        retries=r.retries,
        transient=r.transient_steps,
        seed=seed,
        m=m,
        ci=ci,
        wall=wall,
        cpu=cpu,
        steps=r.steps,
        coupled=r.coupled_steps,
        lu=r.factorizations,
        kicks=r.kicks,
        probes=r.probes,
        residual=r.residual,
        converged=r.converged,
        mean=r.mean_elevation,
        valleys=valleys(r.specific_catchment_area, min(nx, ny) - 1),  # ring at l/10
        basins=basins(r.contributing_area, grid.is_outlet, grid.domain_area),
        heads=heads(r.specific_catchment_area, r.routing, p.length),
    )
    return row, r


def hard(args: argparse.Namespace, policy: SolverPolicy) -> None:
    """Run HARD_CASES; print each one's counters and whether it behaved as expected."""
    print(
        f"{'case':>20} {'wall s':>7} {'steps':>6} {'coupled':>7} {'probes':>6} {'restarts':>8} "
        f"{'kicks':>5} {'retries':>7} {'max|R|/U':>9} {'conv':>5} {'expected':>8} "
        f"{'as expected':>11}  why listed"
    )
    unexpected = []
    for name, nx, ny, dx, m, ci, seed, converges, why in HARD_CASES:
        row, r = run_case(
            nx, ny, m, ci, seed, dx=dx, max_steps=args.max_steps, max_wall_time=args.max_wall,
            policy=policy,
        )  # fmt: skip
        ok = r.converged == converges
        if not ok:
            unexpected.append(name)
        print(
            f"{name:>20} {row['wall']:>7.1f} {row['steps']:>6d} {row['coupled']:>7d} "
            f"{row['probes']:>6d} {row['restarts']:>8d} {row['kicks']:>5d} {row['retries']:>7d} "
            f"{row['residual']:>9.2e} {str(r.converged):>5} {str(converges):>8} {str(ok):>11}"
            f"  {why}",
            flush=True,
        )
    print(f"not as expected: {len(unexpected)}" + "".join(f"\n  {u}" for u in unexpected))


def policy_from(pairs: list[str]) -> SolverPolicy:
    """SolverPolicy() with the ``FIELD=VALUE`` changes of ``pairs`` (integral values as ints)."""
    defaults = SolverPolicy()
    changes = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep or not hasattr(defaults, name):
            raise SystemExit(f"--policy {pair!r}: expected FIELD=VALUE with a SolverPolicy field")
        number = float(value)
        changes[name] = int(number) if number.is_integer() else number
    try:
        return dataclasses.replace(defaults, **changes)
    except ValueError as exc:
        raise SystemExit(f"--policy: {exc}") from None


def header() -> str:
    return (
        f"{'domain':>8} {'seed':>8} {'m':>4} {'CI':>7} {'wall s':>7} {'CPU s':>7} {'steps':>6} "
        f"{'coupled':>7} {'LU':>5} {'probes':>6} {'restarts':>8} {'kicks':>5} {'retries':>7} "
        f"{'transient':>9} {'max|R|/U':>9} {'conv':>5} {'mean h m':>9} "
        f"{'valleys':>7} {'basins':>6} {'heads':>5}"
    )


def line(row: dict) -> str:
    return (
        f"{row['domain']:>8} {row['seed']:>8d} {row['m']:>4g} {row['ci']:>7g} {row['wall']:>7.1f} "
        f"{row['cpu']:>7.1f} {row['steps']:>6d} {row['coupled']:>7d} {row['lu']:>5d} "
        f"{row['probes']:>6d} {row['restarts']:>8d} {row['kicks']:>5d} {row['retries']:>7d} "
        f"{row['transient']:>9d} {row['residual']:>9.2e} {str(row['converged']):>5} "
        f"{row['mean']:>9.4g} "
        f"{row['valleys']:>7d} {row['basins']:>6d} {row['heads']:>5d}"
    )


def render(results: dict, path: str) -> None:
    """Hillshades (grey, each panel's own relief) and, next to ``path`` as ``*_area.png``,
    maps of log10 a, which show the drainage networks best."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LightSource

    light = LightSource(azdeg=315, altdeg=45)
    root, ext = os.path.splitext(path)
    for kind, out in (("shade", path), ("area", f"{root}_area{ext or '.png'}")):
        fig, axes = plt.subplots(len(SQUARE_M), len(SQUARE_CI), figsize=(3 * len(SQUARE_CI), 9.3))
        for i, m in enumerate(SQUARE_M):
            for j, ci in enumerate(SQUARE_CI):
                ax = axes[i, j]
                r = results[(m, ci)]
                h = r.elevation
                if kind == "shade":
                    # normalised by the panel's relief: form, not height, is compared
                    ax.imshow(light.hillshade(h / h.max(), vert_exag=30.0), cmap="gray",
                              origin="lower")  # fmt: skip
                else:
                    ax.imshow(np.log10(r.specific_catchment_area[1:-1, 1:-1]), cmap="Blues",
                              origin="lower", vmin=0, vmax=3.5)  # fmt: skip
                ax.set_xticks([])
                ax.set_yticks([])
                ax.set_title(f"m={m:g}, CI={ci:g}, max h={h.max():.3g} m", fontsize=9)
        fig.tight_layout()
        fig.savefig(out, dpi=110)
        plt.close(fig)
        print(f"wrote {out}")


def fitted_exponent(nodes: list[int], walls: list[float]) -> float:
    """Least-squares slope of log(wall) against log(nodes): wall ~ N^p."""
    return float(np.polyfit(np.log(nodes), np.log(walls), 1)[0])


def scaling(args: argparse.Namespace, policy: SolverPolicy) -> list[str]:
    """Time against N on the 100 m square at each size of ``args.sizes`` (dx = 100/(n-1)):
    every (m, CI) of ``args.cases``, from the seeded random surface or, with ``--sequence``,
    from the steady state of the next smaller size (interpolated bilinearly). Prints a row per
    run and per case the exponent p of wall ~ N^p over the converged runs."""
    cases = [tuple(float(v) for v in c.split(":")) for c in args.cases]
    print(
        f"{'nodes':>8} {'dx m':>6} {'m':>4} {'CI':>7} {'start':>8} {'wall s':>8} {'steps':>6} "
        f"{'LU':>5} {'restart':>7} {'retry':>5} {'kicks':>5} {'transient':>9} {'max|R|/U':>9} "
        f"{'conv':>5} "
        f"{'mean h m':>9}"
    )
    failed = []
    for m, ci in cases:
        previous = None
        nodes, walls = [], []
        for n in args.sizes:
            dx = 100.0 / (n - 1)
            start = previous if args.sequence else None
            row, r = run_case(
                n, n, m, ci, args.seeds[0], dx=dx, initial=start, max_steps=args.max_steps,
                max_wall_time=args.max_wall, policy=policy,
            )  # fmt: skip
            label = "random" if start is None else f"{start[1].nx}^2"
            print(
                f"{n * n:>8d} {dx:>6.4g} {m:>4g} {ci:>7g} {label:>8} {row['wall']:>8.1f} "
                f"{row['steps']:>6d} {row['lu']:>5d} {row['restarts']:>7d} {row['retries']:>5d} "
                f"{row['kicks']:>5d} {row['transient']:>9d} {row['residual']:>9.2e} "
                f"{str(row['converged']):>5} "
                f"{row['mean']:>9.4g}",
                flush=True,
            )
            if r.converged:
                nodes.append(n * n)
                walls.append(row["wall"])
                previous = (r.elevation, r.params.grid)
            else:
                failed.append(f"{n}^2 m={m:g} CI={ci:g}: {r.stop_reason}")
                previous = None  # the next size starts from the random surface
        if len(nodes) >= 2:
            p = fitted_exponent(nodes, walls)
            print(f"m={m:g} CI={ci:g}: wall ~ N^{p:.2f} over {len(nodes)} converged sizes")
        else:
            print(f"m={m:g} CI={ci:g}: fewer than 2 converged sizes, no exponent")
    return failed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=["square", "stripe"], default=None)
    parser.add_argument("--png", default=None, help="render the square steady states here")
    parser.add_argument(
        "--seeds", type=int, nargs="+", default=[0],
        help="seeds of the initial surfaces; every case runs once per seed (default: 0)",
    )  # fmt: skip
    parser.add_argument(
        "--scaling", action="store_true",
        help="time against grid size on the 100 m square instead (--sizes, --cases)",
    )  # fmt: skip
    parser.add_argument(
        "--sizes", type=int, nargs="+", default=[101, 201, 401, 801],
        help="--scaling: nodes per side (default: 101 201 401 801, dx = 1 to 0.125 m)",
    )  # fmt: skip
    parser.add_argument(
        "--cases", nargs="+", default=["0.5:1e3", "1:1e3", "1.5:1e3", "1.5:1e4"],
        help="--scaling: m:CI pairs (default: 0.5:1e3 1:1e3 1.5:1e3 1.5:1e4)",
    )  # fmt: skip
    parser.add_argument(
        "--sequence", action="store_true",
        help="--scaling: start each size from the previous size's steady state",
    )  # fmt: skip
    parser.add_argument(
        "--max-wall", type=float, default=3600.0, help="--scaling: wall limit per run [s]"
    )
    parser.add_argument(
        "--max-steps", type=int, default=20000, help="--scaling: step limit per run"
    )
    parser.add_argument(
        "--policy", nargs="+", default=[], metavar="FIELD=VALUE",
        help="solver policy fields to change (landvar.lem.SolverPolicy), e.g. kick_after=2",
    )  # fmt: skip
    parser.add_argument(
        "--hard", action="store_true",
        help="run the solver's hard cases (HARD_CASES) and compare with their expected behaviour",
    )  # fmt: skip
    args = parser.parse_args()
    policy = policy_from(args.policy)
    if policy != SolverPolicy():
        print(f"policy: {policy}")

    solve_steady_state(LEMParams.from_ci(100.0, nx=15, ny=15, dx=1.0, m=0.5, D=D, U=U))  # JIT
    print(f"load average at start: {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} cores")
    if args.hard:
        hard(args, policy)
        return
    if args.scaling:
        failed = scaling(args, policy)
        print(f"not converged: {len(failed)}" + "".join(f"\n  {f}" for f in failed))
        print(f"load average at end: {os.getloadavg()[0]:.2f} (1 min)")
        return
    print(header())
    results = {}
    totals = {}
    cases = []
    if args.only in (None, "square"):
        cases += [("square", 101, 101, m, ci) for m in SQUARE_M for ci in SQUARE_CI]
    if args.only in (None, "stripe"):
        cases += [("stripe", 701, 101, 0.5, ci) for ci in STRIPE_CI]
    failed = []
    for seed in args.seeds:
        for kind, nx, ny, m, ci in cases:
            row, r = run_case(nx, ny, m, ci, seed, policy=policy)
            print(line(row), flush=True)
            if not r.converged:
                failed.append(f"{kind} seed={seed} m={m:g} CI={ci:g}: {r.stop_reason}")
            if kind == "square" and seed == args.seeds[0]:
                results[(m, ci)] = r
            wall, cpu, slowest = totals.get((kind, seed), (0.0, 0.0, 0.0))
            totals[(kind, seed)] = (wall + row["wall"], cpu + row["cpu"], max(slowest, row["wall"]))
    for (kind, seed), (wall, cpu, slowest) in totals.items():
        print(
            f"total {kind} seed {seed}: wall {wall:.1f} s, CPU {cpu:.1f} s, slowest {slowest:.1f} s"
        )
    print(f"not converged: {len(failed)}" + "".join(f"\n  {f}" for f in failed))
    print(f"load average at end: {os.getloadavg()[0]:.2f} (1 min)")
    if args.png and results:
        render(results, args.png)


if __name__ == "__main__":
    main()
