"""``landvar lem-params``: write a LEM parameter file for ``landvar lem --params``.

Takes the same model options as ``landvar lem`` (and ``--params`` to start from another file),
validates them, and writes a netCDF file with no variables whose ``param_*`` attributes hold
the :class:`landvar.lem.LEMParams` fields (``landvar_kind = "lem_params"``).
"""

from __future__ import annotations

import argparse

from landvar.commands.lem import add_model_arguments, params_from_args


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_model_arguments(parser)
    parser.add_argument("--out", required=True, metavar="P.nc", help="parameter file to write")


def run(args: argparse.Namespace) -> int:
    import xarray as xr

    from landvar import io

    params = params_from_args(args)
    ds = io.attach_parameters(xr.Dataset(), params.to_dict())
    ds.attrs["channelization_index"] = float(params.ci())
    io.write_dataset(ds, args.out, kind="lem_params")
    return 0
