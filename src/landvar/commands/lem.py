"""``landvar lem``: steady state of the landscape evolution model (netCDF out).

Parameters come from a file (``--params P.nc``, written by ``landvar lem-params`` or any earlier
``lem`` output) or from options (``--nx 101 --ny 101 --m 0.5 --ci 1e3 --D 0.005 --U 0.01``);
options given together with ``--params`` override the file's values. ``--initial E.nc``
starts from the elevation of an earlier output (continuation along a CI sweep).

Exit status: 0 when the run converged; 1 for bad input; 3 when it did not converge (the file
is written anyway, with ``converged = 0`` and the reason in ``stop_reason``) unless
``--allow-unconverged`` is given.
"""

from __future__ import annotations

import argparse
import logging

#: option -> (LEMParams field, type, help)
MODEL_OPTIONS: dict[str, tuple[str, type, str]] = {
    "--nx": ("nx", int, "nodes along x (columns), edges included"),
    "--ny": ("ny", int, "nodes along y (rows), edges included"),
    "--dx": ("dx", float, "node spacing [m] (default 1 without --params)"),
    "--m": ("m", float, "area exponent m > 0"),
    "--K": ("K", float, "erosion coefficient [m^(1-m)/yr]; or give --ci"),
    "--D": ("D", float, "diffusivity [m^2/yr]"),
    "--U": ("U", float, "uplift rate [m/yr]"),
    "--seed": ("seed", int, "seed of the initial perturbation"),
    "--perturbation": ("perturbation", float, "initial perturbation amplitude [m]"),
    "--tol": ("tol", float, "convergence tolerance on max|R|/U (default 1e-6)"),
    "--max-steps": ("max_steps", int, "step limit"),
    "--max-wall-time": ("max_wall_time", float, "wall-time limit [s]"),
    "--dt-initial": ("dt_initial", float, "first pseudo-time step [yr] (0: automatic)"),
    "--dt-growth": ("dt_growth", float, "largest growth factor of dt per step"),
    "--dt-max": ("dt_max", float, "largest pseudo-time step [yr]"),
}

log = logging.getLogger("landvar.lem")


def add_model_arguments(parser: argparse.ArgumentParser) -> None:
    """The LEMParams options shared by ``lem`` and ``lem-params``."""
    group = parser.add_argument_group("model parameters")
    for flag, (field, kind, text) in MODEL_OPTIONS.items():
        group.add_argument(flag, dest=field, type=kind, default=None, help=text)
    group.add_argument(
        "--ci", type=float, default=None, help="channelization index; sets K = CI D / l^(m+1)"
    )
    group.add_argument(
        "--length",
        type=float,
        default=None,
        help="l [m] for --ci (default: distance between the closer pair of edges)",
    )
    group.add_argument(
        "--params", default=None, metavar="P.nc", help="read the parameters from a file"
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_model_arguments(parser)
    parser.add_argument("--out", required=True, metavar="OUT.nc", help="output netCDF file")
    parser.add_argument(
        "--initial", default=None, metavar="E.nc", help="start from this earlier output"
    )
    parser.add_argument(
        "--allow-unconverged",
        action="store_true",
        help="exit 0 even if the tolerance was not reached",
    )


def params_from_args(args: argparse.Namespace):
    """The LEMParams described by ``args`` (file, then option overrides, then --ci)."""
    from landvar import io
    from landvar.lem import LEMParams

    values: dict[str, object] = {}
    if args.params:
        ds = io.read_dataset(args.params)
        if ds.attrs.get("landvar_kind") not in ("lem_params", "lem"):
            raise ValueError(f"{args.params}: holds {ds.attrs.get('landvar_kind')!r} data, "
                             "expected LEM parameters ('lem_params' or 'lem')")  # fmt: skip
        values = io.read_parameters(ds)
    for field, _, _ in MODEL_OPTIONS.values():
        given = getattr(args, field)
        if given is not None:
            values[field] = given
    if args.ci is not None:
        if args.K is not None:
            raise ValueError("give either --K or --ci, not both")
        values.pop("K", None)
        if not args.params:
            values.setdefault("dx", 1.0)
        missing = [f"--{n}" for n in ("nx", "ny", "m", "D", "U") if n not in values]
        if missing:
            raise ValueError(f"missing option(s): {', '.join(missing)}")
        return LEMParams.from_ci(args.ci, length=args.length, **values)
    if args.length is not None:
        raise ValueError("--length only applies with --ci")
    if not args.params:
        values.setdefault("dx", 1.0)
        missing = [f"--{n}" for n in ("nx", "ny", "m", "D", "U") if n not in values]
        if "K" not in values:
            missing.append("--K or --ci")
        if missing:
            raise ValueError(f"missing option(s): {', '.join(missing)}")
    return LEMParams.from_dict(values)


def run(args: argparse.Namespace) -> int:
    from landvar import io
    from landvar.lem import solve_steady_state
    from landvar.progress import Progress

    params = params_from_args(args)
    initial = None
    if args.initial:
        earlier = io.read_dataset(args.initial, kind="lem")
        initial = earlier["elevation"].values
        if initial.shape != params.grid.shape:
            raise ValueError(f"{args.initial}: elevation has shape {initial.shape}, the grid "
                             f"(ny, nx) is {params.grid.shape}")  # fmt: skip
    log.info(
        "LEM %d x %d, dx=%g m, m=%g, K=%.6g, D=%g, U=%g, CI=%.6g, seed=%d", params.ny,
        params.nx, params.dx, params.m, params.K, params.D, params.U, params.ci(), params.seed,
    )  # fmt: skip
    progress = Progress("lem", log)
    result = solve_steady_state(params, initial=initial, progress=progress.update)
    ds = result.to_dataset()
    if args.initial:
        ds.attrs["initial_file"] = str(args.initial)
    io.write_dataset(ds, args.out, kind="lem")
    log.info(
        "%s after %d steps (%.1f s): max|R|/U = %.3g; %s", "converged" if result.converged
        else "NOT converged", result.steps, result.wall_time, result.residual, result.stop_reason,
    )  # fmt: skip
    if not result.converged and not args.allow_unconverged:
        print(
            f"landvar lem: did not converge ({result.stop_reason}; max|R|/U = "
            f"{result.residual:.3g}); {args.out} written with converged = 0"
        )
        return 3
    return 0
