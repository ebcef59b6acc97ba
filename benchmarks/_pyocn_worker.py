"""PyOCN side of benchmarks/bench_ocn.py; runs under PyOCN's own interpreter, never landvar's.

Reads a receiver array (flat, -1 at outlets) from a .npy file, builds the same network in
PyOCN (``OCN.from_digraph``), and times its greedy mode: ``fit_custom_cooling`` with a zero
temperature for a fixed number of iterations, in one C loop (``max_iterations_per_loop`` =
all iterations, the least Python overhead PyOCN allows), best of ``--repeats`` runs from the
same start. Prints one JSON line.
"""

import argparse
import json
import time

import networkx as nx
import numpy as np
import PyOCN


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--receivers", required=True)
    parser.add_argument("--nx", type=int, required=True)
    parser.add_argument("--ny", type=int, required=True)
    parser.add_argument("--gamma", type=float, required=True)
    parser.add_argument("--iterations", type=int, required=True)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    rec = np.load(args.receivers)
    dag = nx.DiGraph()
    for i in range(rec.size):
        dag.add_node(i, pos=(i // args.nx, i % args.nx))
    for i, r in enumerate(rec):
        if r >= 0:
            dag.add_edge(i, int(r))
    best = float("inf")
    for _ in range(args.repeats):  # each repeat from the same start; best time kept
        ocn = PyOCN.OCN.from_digraph(dag, gamma=args.gamma, random_state=args.seed)
        e0 = float(ocn.energy)
        t = time.perf_counter()
        ocn.fit_custom_cooling(
            lambda it: np.zeros(len(it)),
            n_iterations=args.iterations,
            max_iterations_per_loop=args.iterations,
        )
        best = min(best, time.perf_counter() - t)
    seconds = best
    print(
        json.dumps(
            {
                "version": getattr(PyOCN, "__version__", "unknown"),
                "initial_energy": e0,
                "final_energy": float(ocn.energy),
                "iterations": args.iterations,
                "seconds": seconds,
            }
        )
    )


if __name__ == "__main__":
    main()
