"""Diagnostics dicts ↔ xarray Datasets (what ``landvar diagnose`` writes through landvar.io).

Numbers and arrays become variables with the dims, units and long names of
:data:`landvar.fields.DIAGNOSTICS`; strings (``kind``, ``sense``) become global
attributes ``diag_<name>``. The round trip is exact.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import xarray as xr

from landvar.fields import DIAGNOSTICS

STRING_PREFIX = "diag_"


def diagnostics_to_dataset(diag: Mapping[str, object]) -> xr.Dataset:
    """Dataset of one diagnostics dict; ValueError for a key the table does not know."""
    data_vars, attrs = {}, {}
    for key, value in diag.items():
        if isinstance(value, str):
            attrs[STRING_PREFIX + key] = value
            continue
        if key not in DIAGNOSTICS:
            raise ValueError(f"diagnostic {key!r} has no entry in landvar.fields.DIAGNOSTICS")
        spec = DIAGNOSTICS[key]
        arr = np.asarray(value)
        if arr.ndim != len(spec.dims):
            raise ValueError(
                f"diagnostic {key!r} has {arr.ndim} dims, landvar.fields.DIAGNOSTICS says"
                f" {spec.dims}"
            )
        data_vars[key] = xr.Variable(
            spec.dims, arr, {"units": spec.units, "long_name": spec.long_name}
        )
    return xr.Dataset(data_vars, attrs=attrs)


def dataset_to_diagnostics(ds: xr.Dataset) -> dict[str, object]:
    """Inverse of :func:`diagnostics_to_dataset` (0-d variables as Python numbers)."""
    out: dict[str, object] = {}
    for key, value in ds.attrs.items():
        if key.startswith(STRING_PREFIX):
            out[key[len(STRING_PREFIX) :]] = str(value)
    for key, var in ds.variables.items():  # a variable named like its dim is a coordinate
        if str(key) not in DIAGNOSTICS:
            continue
        arr = var.values
        out[str(key)] = arr.item() if arr.ndim == 0 else np.asarray(arr)
    return out
