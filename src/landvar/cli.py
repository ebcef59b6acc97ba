"""``landvar`` command-line interface.

Each subcommand lives in its own module under :mod:`landvar.commands` with two functions,
``add_arguments(parser)`` and ``run(args) -> int``. Modules are imported only when their
subcommand runs, so ``landvar --help`` and Snakemake's DAG building compile no numba code.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
from collections.abc import Sequence

from landvar import failpoints

#: subcommand -> (module under landvar.commands, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "route": ("route", "D-infinity routing and catchment area of an elevation field"),
    "lem": ("lem", "steady state of dh/dt = D lap h - K a^m |grad h| + U (D-infinity a)"),
    "lem-params": ("lem_params", "write a LEM parameter file for `landvar lem --params`"),
    "ocn": ("ocn", "optimal channel network: greedy/annealed min or max of sum A^gamma"),
    "ocn-params": ("ocn_params", "write an OCN parameter file for `landvar ocn --params`"),
    "diagnose": ("diagnose", "variational diagnostics of one steady state or network"),
    "claims": ("claims", "the claims table from the diagnostics of every run"),
    "stability-lsa": (
        "stability_lsa",
        "continuum linear stability of the unchannelled stripe: CI_cr(m)",
    ),
    "stability-discrete": (
        "stability_discrete",
        "CI_cr of the discrete unchannelled stripe (the LEM's scheme), by transients",
    ),
    "stability-critical": (
        "stability_critical",
        "CI_cr(m) from the continuum and the discrete model, in one file",
    ),
    "resolution": (
        "resolution",
        "grid convergence of one case: statistics at every dx, order and dx -> 0 limit",
    ),
    "figure": ("figure", "render one of the paper's figures from landvar netCDF files"),
}


def _prepare_environment() -> None:
    # Non-interactive plotting everywhere; a per-user numba cache when the user set none
    # (shared caches on clusters collide between users).
    os.environ.setdefault("MPLBACKEND", "Agg")
    if "NUMBA_CACHE_DIR" not in os.environ:
        base = os.environ.get("XDG_CACHE_HOME", os.path.join(os.path.expanduser("~"), ".cache"))
        os.environ["NUMBA_CACHE_DIR"] = os.path.join(base, "landvar", "numba")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, like every other landvar error."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {_one_line(message)} (see {self.prog} --help)\n")


def _one_line(message: object) -> str:
    """``message`` on one line (a multi-line library message joined with spaces)."""
    lines = [line.strip() for line in str(message).splitlines() if line.strip()]
    return " ".join(lines)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The top-level parser; only ``command``'s module is imported to add its arguments.

    Usage errors (a missing or unknown option, a value of the wrong type) exit with status 2
    after one line ``landvar <command>: error: ...``.
    """
    from landvar import __version__

    parser = _Parser(
        prog="landvar",
        description="Landscape evolution steady states, optimal channel networks and "
        "variational diagnostics (netCDF in, netCDF out).",
    )
    parser.add_argument("--version", action="version", version=f"landvar {__version__}")
    parser.add_argument(
        "-v", "--verbose", action="count", default=0, help="more log output (repeatable)"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == command:
            importlib.import_module(f"landvar.commands.{module}").add_arguments(p)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the process exit status."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    command = next((a for a in args_list if a in COMMANDS), None)
    parser = build_parser(command)
    args = parser.parse_args(args_list)
    if args.command is None:
        parser.print_help()
        return 2
    logging.basicConfig(
        level=logging.DEBUG if args.verbose > 1 else logging.INFO,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        stream=sys.stderr,
    )
    _prepare_environment()
    module = importlib.import_module(f"landvar.commands.{COMMANDS[args.command][0]}")
    try:
        status = int(module.run(args) or 0)
        failpoints.reached("done", getattr(args, "out", ""))
        return status
    except (ValueError, OSError) as exc:
        # Bad input is reported in one line naming the problem; tracebacks only with -vv.
        logging.getLogger("landvar").debug("traceback", exc_info=True)
        print(f"landvar {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 1
    except MemoryError:
        # Last resort: the memory estimates (--max-mem-mb) refuse too large grids up front.
        logging.getLogger("landvar").debug("traceback", exc_info=True)
        target = getattr(args, "out", None)
        print(
            f"landvar {args.command}: error: out of memory"
            + (f" while making {target}" if target else "")
            + ": use a smaller grid or a machine with more memory",
            file=sys.stderr,
        )
        return 1
