"""``landvar lem-params``: write a LEM parameter file for ``landvar lem --params``.

Either ``--K`` is given, or ``--ci`` (with ``--length``, default the distance between the closer
pair of h = 0 edges) and K follows from ``K = CI D / length^(m+1)``.
"""

from __future__ import annotations

import argparse

from landvar.commands import _inputs as inputs
from landvar.commands.lem import add_param_options, params_from_args


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, help="netCDF file to write (attributes only)")
    inputs.add_config_hash_option(parser)
    add_param_options(parser)


def run(args: argparse.Namespace) -> int:
    inputs.check_output(args.out)
    params, extra = params_from_args(args)  # validates: a bad value fails here, not later

    import xarray as xr

    from landvar import io

    ds = xr.Dataset(attrs={"title": "LEM parameters", **extra})
    ds = io.attach_parameters(ds, params.to_dict(), args.config_sha256)
    io.write_dataset(ds, args.out, kind="lem-params")
    return 0
