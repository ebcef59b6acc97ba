"""Benchmark: greedy OCN optimisation to the stopping rule, optionally beside PyOCN.

For each lattice (default 30^2, 100^2, 256^2) and each case gamma = 0.5 minimised and
gamma = -0.5 maximised (pyramid start, seed 0, patience 1000: the paper's rule), prints the
proposals, accepted moves, valid proposals (those that passed the crossing and loop checks and
had their energy change computed), set-up and optimisation wall times, proposals per second,
initial and final J, and the exceedance exponent beta of interior-node areas with its fit
range and r^2 (the fixed procedure of ``landvar.ocn.stats``). Timings are the best of
``--repeats`` identical runs (the runs are deterministic; only the clock varies). numba runs
single-threaded (``NUMBA_NUM_THREADS=1``; the OCN kernels are serial anyway); compile time
(first calls, empty cache) is printed separately and excluded.

With ``--pyocn PYTHON`` (an interpreter that has PyOCN, e.g. /work/bench-venv-pyocn/bin/python)
PyOCN's greedy mode (``fit_custom_cooling`` at zero temperature) is timed in a subprocess on the
same 100 x 100 lattice, from the same initial network (landvar's pyramid start, handed over as a
receiver array), for a fixed number of iterations; landvar is timed on the same start for the
same number of proposals (patience disabled). One PyOCN iteration is one *valid* proposal (it
retries invalid ones internally), so the ratio is printed both per proposal and per valid
proposal; the latter is the like-for-like one. Both sides report the best of ``--repeats``.

With ``--regimes`` it also prints the statistics the tests use for the four gamma/sense cases
(path-length ratio R = mean path length / mean distance to the perimeter, beta and r^2 of the
exceedance fit, longest path) over seeds 0-4, both initial networks, 30^2, 50^2 and 100^2.

Usage: python benchmarks/bench_ocn.py [--sizes 30 100 256] [--repeats 3] [--regimes]
                                      [--pyocn /work/bench-venv-pyocn/bin/python]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CASES = [(0.5, "min"), (-0.5, "max")]


def timed_run(params, repeats: int):
    """Best set-up and optimisation times over ``repeats`` identical runs, and the result."""
    from landvar.ocn import _kernels
    from landvar.ocn.optimise import Engine

    best_setup = best_run = float("inf")
    result = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        engine = Engine(params)
        t1 = time.perf_counter()
        while engine.run(1 << 22) == _kernels.RUNNING:
            pass
        t2 = time.perf_counter()
        best_setup, best_run = min(best_setup, t1 - t0), min(best_run, t2 - t1)
        result = engine.result()
    return best_setup, best_run, result


def regimes(seeds) -> None:
    """Min-max over seeds of the regime statistics for the four gamma/sense cases."""
    from landvar.ocn import OCNParams, optimise

    print()
    print(f"regime statistics over seeds {list(seeds)} (min-max)")
    head = (
        f"{'lattice':>9} {'initial':>8} {'gamma':>5} {'sense':>5} {'R':>13} {'beta':>13} "
        f"{'r2 min':>6} {'longest':>9}"
    )
    print(head)
    print("-" * len(head))
    for n in (30, 50, 100):
        for initial in ("pyramid", "random"):
            for gamma, sense in [(0.5, "min"), (1.5, "min"), (-0.5, "min"), (-0.5, "max")]:
                rs, bs, r2s, longest = [], [], [], []
                for seed in seeds:
                    p = OCNParams(nx=n, ny=n, gamma=gamma, sense=sense, seed=seed, initial=initial)
                    r = optimise(p)
                    fit = r.exceedance_fit()
                    rs.append(r.path_length_ratio())
                    bs.append(fit.beta)
                    r2s.append(fit.r_squared)
                    longest.append(int(r.path_lengths.max()))
                print(
                    f"{n:>4}x{n:<4} {initial:>8} {gamma:>5} {sense:>5} "
                    f"{min(rs):>6.3f}-{max(rs):<6.3f} {min(bs):>6.3f}-{max(bs):<6.3f} "
                    f"{min(r2s):>6.3f} {min(longest):>4}-{max(longest):<4}"
                )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[30, 100, 256])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--regimes", action="store_true", help="print regime statistics")
    parser.add_argument("--pyocn", help="python interpreter with PyOCN installed")
    parser.add_argument("--pyocn-size", type=int, default=100)
    parser.add_argument("--pyocn-iterations", type=int, default=300_000)
    args = parser.parse_args()

    os.environ["NUMBA_NUM_THREADS"] = "1"
    os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="landvar-bench-numba-")
    import numba
    import numpy as np

    from landvar.ocn import OCNParams, optimise

    t0 = time.perf_counter()
    optimise(OCNParams(nx=8, ny=8, gamma=0.5, sense="min"))
    optimise(OCNParams(nx=8, ny=8, gamma=-0.5, sense="max", initial="random"))
    print(f"numba compile (first calls, empty cache): {time.perf_counter() - t0:.2f} s")
    print(
        f"numba {numba.__version__}, threads {numba.config.NUMBA_NUM_THREADS}, "
        f"{os.cpu_count()} CPUs; best of {args.repeats}; seed {args.seed}, pyramid start, "
        "patience 1000"
    )
    print()
    head = (
        f"{'lattice':>9} {'gamma':>5} {'sense':>5} {'proposals':>10} {'accepted':>9} "
        f"{'valid':>9} {'setup s':>8} {'run s':>7} {'prop/s':>9} {'J0':>11} {'J':>11} "
        f"{'beta':>6} {'fit range':>10} {'r2':>6} {'stop':>8}"
    )
    print(head)
    print("-" * len(head))
    rates = {}
    for n in args.sizes:
        for gamma, sense in CASES:
            params = OCNParams(nx=n, ny=n, gamma=gamma, sense=sense, seed=args.seed)
            setup, run, r = timed_run(params, args.repeats)
            fit = r.exceedance_fit()
            rates[(n, gamma, sense)] = (r.proposals / run, r.evaluated / run)
            print(
                f"{n:>4}x{n:<4} {gamma:>5} {sense:>5} {r.proposals:>10} {r.accepted:>9} "
                f"{r.evaluated:>9} {setup:>8.3f} {run:>7.3f} {r.proposals / run:>9.3g} "
                f"{r.initial_energy:>11.6g} {r.energy:>11.6g} {fit.beta:>6.3f} "
                f"{f'{fit.x_min:g}-{fit.x_max:g}':>10} {fit.r_squared:>6.3f} {r.stop_reason:>8}"
            )
    if args.regimes:
        regimes(seeds=range(5))
    if not args.pyocn:
        return

    # ---------------------------------------------------------------- PyOCN side by side
    from landvar.ocn.optimise import Engine

    n, iters = args.pyocn_size, args.pyocn_iterations
    print()
    print(f"PyOCN vs landvar, greedy gamma = 0.5 minimised, {n}x{n}, same initial network")
    start = Engine(OCNParams(nx=n, ny=n, gamma=0.5, sense="min", seed=args.seed))
    with tempfile.TemporaryDirectory() as tmp:
        rec_file = Path(tmp) / "receivers.npy"
        np.save(rec_file, start.receivers)
        worker = Path(__file__).with_name("_pyocn_worker.py")
        cmd = [args.pyocn, str(worker), "--receivers", str(rec_file), "--nx", str(n)]
        cmd += ["--ny", str(n), "--gamma", "0.5", "--iterations", str(iters)]
        cmd += ["--seed", str(args.seed), "--repeats", str(args.repeats)]
        proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ})
    if proc.returncode != 0:
        print(f"PyOCN run failed: {proc.stderr.strip().splitlines()[-1:]}")
        return
    py = json.loads(proc.stdout.strip().splitlines()[-1])
    py_rate = py["iterations"] / py["seconds"]
    rel = abs(py["initial_energy"] - start.initial_energy) / start.initial_energy
    print(
        f"initial J: PyOCN {py['initial_energy']:.10g}, landvar {start.initial_energy:.10g} "
        f"(relative difference {rel:.1e})"
    )
    # landvar on the same start for the same number of proposals (patience off)
    same = OCNParams(
        nx=n,
        ny=n,
        gamma=0.5,
        sense="min",
        seed=args.seed,
        patience=iters + 1,
        max_proposals=iters,
    )
    _, lv_run, lv = timed_run(same, args.repeats)
    lv_rate, lv_valid = lv.proposals / lv_run, lv.evaluated / lv_run
    print(
        f"{'':>22} {'proposals':>10} {'valid':>9} {'seconds':>8} {'prop/s':>9} "
        f"{'valid/s':>9} {'final J':>11}"
    )
    print(
        f"{'PyOCN ' + py['version']:>22} {'-':>10} {py['iterations']:>9} {py['seconds']:>8.3f} "
        f"{'-':>9} {py_rate:>9.3g} {py['final_energy']:>11.6g}"
    )
    print(
        f"{'landvar, same work':>22} {lv.proposals:>10} {lv.evaluated:>9} {lv_run:>8.3f} "
        f"{lv_rate:>9.3g} {lv_valid:>9.3g} {lv.energy:>11.6g}"
    )
    if (n, 0.5, "min") in rates:
        stop_rate, stop_valid = rates[(n, 0.5, "min")]
        print(
            f"{'landvar, to stop rule':>22} {'':>10} {'':>9} {'':>8} {stop_rate:>9.3g} "
            f"{stop_valid:>9.3g}"
        )
    print(
        f"speed-up, same work: {lv_valid / py_rate:.1f}x per valid proposal "
        f"(like for like), {lv_rate / py_rate:.1f}x per proposal"
    )


if __name__ == "__main__":
    sys.exit(main())
