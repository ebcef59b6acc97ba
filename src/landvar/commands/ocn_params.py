"""``landvar ocn-params``: write an OCN parameter file for ``landvar ocn --params``."""

from __future__ import annotations

import argparse

from landvar.commands import _inputs as inputs
from landvar.commands.ocn import add_param_options, params_from_args


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, help="netCDF file to write (attributes only)")
    inputs.add_config_hash_option(parser)
    add_param_options(parser)


def run(args: argparse.Namespace) -> int:
    inputs.check_output(args.out)
    params = params_from_args(args)  # validates: a bad value fails here, not in a later run

    import xarray as xr

    from landvar import io

    ds = io.attach_parameters(
        xr.Dataset(attrs={"title": "OCN parameters"}), params.to_dict(), args.config_sha256
    )
    io.write_dataset(ds, args.out, kind="ocn-params")
    return 0
