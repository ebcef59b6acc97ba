"""``landvar stability-critical``: CI_cr(m) by every method in one file.

Reads the continuum analysis (``landvar stability-lsa``) and the discrete thresholds (``landvar
stability-discrete``, one file per m and resolution) and writes, on the continuum's m, the
critical CI and wavelength of the continuum theory, of the continuum theory with D-infinity's
turning, and of the discrete model per resolution (NaN where an m was not run discretely), with
the discrete growth-rate curves.
"""

from __future__ import annotations

import argparse

from landvar.commands import _inputs as inputs

_NAN_NOTE = "NaN where this m or resolution was not run"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, help="netCDF file to write")
    parser.add_argument("--lsa", required=True, help="file of landvar stability-lsa")
    parser.add_argument(
        "--discrete", nargs="+", required=True, help="files of landvar stability-discrete"
    )
    inputs.add_config_hash_option(parser)


def run(args: argparse.Namespace) -> int:
    inputs.check_output(args.out, inputs=[args.lsa, *args.discrete])
    import numpy as np
    import xarray as xr

    from landvar import io

    lsa = inputs.read(args.lsa, "stability-lsa", "--lsa")
    discrete = [inputs.read(p, "stability-discrete", "--discrete") for p in args.discrete]
    ms = lsa["m"].values
    runs = {}
    for path, ds in zip(args.discrete, discrete, strict=True):
        m, cells = float(ds.attrs["param_m"]), int(ds.attrs["param_cells"])
        if not np.any(np.isclose(ms, m, rtol=0, atol=1e-12)):
            raise ValueError(f"--discrete {path}: m = {m:g} is not among --lsa's m")
        if (m, cells) in runs:
            raise ValueError(f"--discrete {path}: a second file for m = {m:g}, {cells} cells")
        widths = float(ds.attrs["param_width"]), float(lsa.attrs["param_length"])
        if not np.isclose(*widths, rtol=1e-12):
            raise ValueError(
                f"--discrete {path}: stripe width {widths[0]:g} m, --lsa's {widths[1]:g} m"
            )
        runs[m, cells] = ds
    cells = np.array(sorted({c for _, c in runs}), dtype=np.int64)
    ci_d = np.array(sorted({float(c) for ds in discrete for c in ds["ci"].values}))
    shape = (ms.size, cells.size)
    crit, wave, below, above = (np.full(shape, np.nan) for _ in range(4))
    sigma = np.full(shape + (ci_d.size,), np.nan)
    dx = np.full(cells.size, np.nan)
    for (m, c), ds in runs.items():
        i = int(np.flatnonzero(np.isclose(ms, m, rtol=0, atol=1e-12))[0])
        j = int(np.searchsorted(cells, c))
        crit[i, j] = float(ds["ci_critical_discrete"])
        wave[i, j] = float(ds["wavelength_discrete"])
        below[i, j] = float(ds["sigma_below"])
        above[i, j] = float(ds["sigma_above"])
        dx[j] = float(ds.attrs["dx"])
        for ci, rate in zip(ds["ci"].values, ds["sigma_discrete"].values, strict=True):
            sigma[i, j, int(np.searchsorted(ci_d, ci))] = rate
    mc = ("m", "cells")
    out = xr.Dataset(
        {
            "ci_critical_lsa": (("m",), lsa["ci_critical_lsa"].values),
            "ci_critical_lsa_coarse": (("m",), lsa["ci_critical_lsa_coarse"].values),
            "wavelength_lsa": (("m",), lsa["wavelength_lsa"].values),
            "parity_lsa": (("m",), lsa["parity_lsa"].values),
            "ci_critical_lsa_dinf": (("m",), lsa["ci_critical_lsa_dinf"].values),
            "wavelength_lsa_dinf": (("m",), lsa["wavelength_lsa_dinf"].values),
            "parity_lsa_dinf": (("m",), lsa["parity_lsa_dinf"].values),
            "ci_critical_discrete": (mc, crit),
            "wavelength_discrete": (mc, wave),
            "sigma_below_discrete": (mc, below),
            "sigma_above_discrete": (mc, above),
            "sigma_discrete": (mc + ("ci_discrete",), sigma),
        },
        coords={
            "m": ("m", ms),
            "cells": ("cells", cells),
            "dx": ("cells", dx),
            "ci_discrete": ("ci_discrete", ci_d),
        },
        attrs={"title": "critical channelization index of the unchannelled stripe"},
    )
    for name in ("ci_critical_discrete", "wavelength_discrete", "sigma_discrete"):
        out[name].attrs["comment"] = _NAN_NOTE
    params = {
        "lsa": str(lsa.attrs.get("params_sha256", "")),
        "discrete": [str(ds.attrs.get("params_sha256", "")) for ds in discrete],
    }
    out = io.attach_parameters(out, params, args.config_sha256)
    io.write_dataset(out, args.out, kind="stability-critical")
    return 0
