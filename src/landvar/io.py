"""netCDF input/output: the one place in landvar that touches files.

Every file landvar writes is an :class:`xarray.Dataset` with

- CF-style ``units`` and ``long_name`` on every variable and coordinate (from the table of its
  kind in :data:`landvar.fields.FIELDS`, or set by the caller for variables it does not list);
- global attributes ``Conventions``, ``landvar_kind`` (what the file holds, e.g. ``"lem"``),
  ``landvar_schema_version``, ``landvar_version``, ``landvar_git_commit``;
- the parameters that made it as ``param_<name>`` attributes and their hash ``params_sha256``
  (see :func:`attach_parameters`), and the pipeline's ``config_sha256`` when there is one.

No wall-clock timestamp is ever written, so the same inputs give identical files.
Writes are atomic: the file is written under a temporary name in the target folder, flushed and
renamed over the target, so an interrupted write never leaves a file that looks finished; the
temporaries a killed writer leaves are swept by the next write of the same target
(:func:`atomic_outputs`) and when a pipeline run starts (:func:`sweep_temporaries`).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import subprocess
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import xarray as xr

import landvar
from landvar import failpoints
from landvar.fields import COMMON, FIELDS, RESOLUTION_STATISTICS

#: Bump when the layout of landvar files changes incompatibly; readers refuse other versions.
SCHEMA_VERSION = 1

#: Prefix of the global attributes that record the parameters that made a file.
PARAM_PREFIX = "param_"


class LandvarFileError(ValueError):
    """A file is missing, unreadable, truncated, or not a landvar output of the expected kind."""


# --------------------------------------------------------------------------- provenance


@lru_cache(maxsize=1)
def git_commit() -> str:
    """Commit of the landvar source tree (``-dirty`` if modified), or ``"unknown"``."""
    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=10
        )
        if commit.returncode != 0:
            return "unknown"
        status = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no", "--", "."],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    dirty = "-dirty" if status.returncode == 0 and status.stdout.strip() else ""
    return commit.stdout.strip() + dirty


def _plain(value: object) -> object:
    """A JSON- and netCDF-attribute-friendly version of a parameter value."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool):
        return int(value)  # netCDF has no boolean attribute type
    if isinstance(value, int | float | str):
        return value
    if value is None:
        return "none"
    if isinstance(value, list | tuple | np.ndarray):
        return [_plain(v) for v in value]
    raise TypeError(f"parameter value {value!r} of type {type(value).__name__} cannot be stored")


def params_hash(params: Mapping[str, object]) -> str:
    """SHA-256 of the canonical JSON of ``params`` (sorted keys, exact float repr)."""
    plain = {str(k): _plain(v) for k, v in params.items()}
    for key, value in plain.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"parameter {key!r} is not finite: {value}")
    text = json.dumps(plain, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def attach_parameters(
    ds: xr.Dataset, params: Mapping[str, object], config_sha256: str | None = None
) -> xr.Dataset:
    """Record ``params`` as ``param_<name>`` attributes plus ``params_sha256`` (and config hash)."""
    out = ds.copy()
    for key, value in params.items():
        plain = _plain(value)
        out.attrs[PARAM_PREFIX + key] = np.asarray(plain) if isinstance(plain, list) else plain
    out.attrs["params_sha256"] = params_hash(params)
    if config_sha256 is not None:
        out.attrs["config_sha256"] = config_sha256
    return out


def read_parameters(ds: xr.Dataset) -> dict[str, object]:
    """The ``param_<name>`` attributes of ``ds`` as a plain dict (inverse of attach_parameters)."""
    out: dict[str, object] = {}
    for key, value in ds.attrs.items():
        if key.startswith(PARAM_PREFIX):
            if isinstance(value, np.ndarray):
                value = value.tolist()
            elif isinstance(value, np.generic):
                value = value.item()
            out[key[len(PARAM_PREFIX) :]] = value
    return out


# --------------------------------------------------------------------------- writing


def annotate(ds: xr.Dataset, kind: str) -> xr.Dataset:
    """Return ``ds`` with registry metadata, ``Conventions`` and landvar provenance attributes.

    Raises
    ------
    ValueError
        If a variable is neither in the kind's table (:data:`landvar.fields.FIELDS`; kinds it
        does not list use ``fields.COMMON``) nor carries its own ``units`` and ``long_name``,
        or its dimensions disagree with the table.
    """
    out = ds.copy()
    table = FIELDS.get(kind, COMMON)
    for name in list(out.variables):
        var = out[name].variable
        spec = table.get(str(name))
        if spec is not None:
            if tuple(var.dims) != spec.dims:
                raise ValueError(
                    f"{kind} variable {name!r} has dims {var.dims}, landvar.fields says {spec.dims}"
                )
            var.attrs.setdefault("units", spec.units)
            var.attrs.setdefault("long_name", spec.long_name)
        missing = [k for k in ("units", "long_name") if k not in var.attrs]
        if missing:
            raise ValueError(
                f"{kind} variable {name!r} has no {' or '.join(missing)}: add it to"
                " landvar.fields or set the attributes"
            )
    out.attrs.update(
        {
            "Conventions": "CF-1.10",
            "landvar_kind": kind,
            "landvar_schema_version": SCHEMA_VERSION,
            "landvar_version": landvar.__version__,
            "landvar_git_commit": git_commit(),
        }
    )
    return out


def _encoding(ds: xr.Dataset) -> dict[str, dict[str, object]]:
    """Deterministic per-variable encoding: lossless zlib level 4, no fill value on floats."""
    enc: dict[str, dict[str, object]] = {}
    for name, var in ds.variables.items():
        e: dict[str, object] = {}
        if var.ndim > 0 and var.dtype.kind in "fiub":
            e.update(zlib=True, complevel=4, shuffle=True)
        if var.dtype.kind == "f":
            e["_FillValue"] = None
        enc[str(name)] = e
    return enc


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# mkstemp's random part: 8 characters of [a-z0-9_]
_TEMP_RANDOM = r"[a-z0-9_]{8}"
#: any temporary name :func:`atomic_outputs` makes: ``.<stem>.<random>.tmp<suffix>``
TEMPORARY_NAME = re.compile(rf"^\..+\.{_TEMP_RANDOM}\.tmp(\.[^./]+)?$")


def _temporaries_of(target: Path) -> list[Path]:
    """Leftover temporaries of ``target`` (from a writer that was killed before its rename)."""
    pattern = re.compile(
        rf"^\.{re.escape(target.stem)}\.{_TEMP_RANDOM}\.tmp{re.escape(target.suffix)}$"
    )
    if not target.parent.is_dir():
        return []
    return [p for p in target.parent.iterdir() if pattern.match(p.name)]


def sweep_temporaries(*roots: str | os.PathLike[str]) -> list[Path]:
    """Delete every leftover temporary of :func:`atomic_outputs` under ``roots``; return them.

    Only safe while no landvar process writes under ``roots`` (the pipeline calls it when a run
    starts, holding Snakemake's lock, before any job).
    """
    removed = []
    for root in map(Path, roots):
        if not root.is_dir():
            continue
        for path in root.rglob(".*.tmp*"):
            if TEMPORARY_NAME.match(path.name) and path.is_file():
                path.unlink(missing_ok=True)
                removed.append(path)
    return sorted(removed)


@contextmanager
def atomic_outputs(paths: Sequence[str | os.PathLike[str]]) -> Iterator[list[Path]]:
    """Yield temporary paths beside ``paths``; on success all replace their targets, else vanish.

    The outputs of one step appear together: none is renamed before every one is written and
    synced, so an interrupted step leaves either its previous outputs or its new ones (a crash
    between two renames leaves some new ones, which Snakemake's incomplete-job record redoes).
    Temporaries that a killed writer of the same targets left behind are deleted first (one
    writer per target). Temporary names keep the target's suffix (``.fig.x1y2ab_z.tmp.png``)
    so format-sniffing writers (matplotlib) work, and finished files get ordinary permissions
    (``0666 & ~umask``, not ``mkstemp``'s private 0600) so that collaborators and cluster
    jobs of other users can read them.
    """
    targets = [Path(p) for p in paths]
    if len(set(targets)) != len(targets):
        raise ValueError(f"atomic_outputs: a target is listed twice in {targets}")
    temps: list[Path] = []
    try:
        for target in targets:
            target.parent.mkdir(parents=True, exist_ok=True)
            for stale in _temporaries_of(target):
                stale.unlink(missing_ok=True)
            fd, tmp_name = tempfile.mkstemp(
                prefix=f".{target.stem}.", suffix=f".tmp{target.suffix}", dir=target.parent
            )
            os.close(fd)
            temps.append(Path(tmp_name))
        yield list(temps)
        for tmp in temps:
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
            os.chmod(tmp, 0o666 & ~_umask())
        for target in targets:
            failpoints.reached("write", target)
        for tmp, target in zip(temps, targets, strict=True):
            os.replace(tmp, target)
    except BaseException:
        for tmp in temps:
            tmp.unlink(missing_ok=True)
        raise


@contextmanager
def atomic_output(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path``, else vanishes.

    :func:`atomic_outputs` for one file.
    """
    with atomic_outputs([path]) as (tmp,):
        yield tmp


def write_dataset(ds: xr.Dataset, path: str | os.PathLike[str], kind: str | None = None) -> Path:
    """Write ``ds`` to netCDF-4 at ``path`` atomically and return the path.

    Parameters
    ----------
    ds : xarray.Dataset
        Data to write; see the module docstring for the metadata it must carry.
    path : path-like
        Target file; its folder is created if missing.
    kind : str, optional
        Value of ``landvar_kind``; defaults to ``ds.attrs["landvar_kind"]``.
    """
    target = Path(path)
    with atomic_output(target) as tmp:
        write_netcdf(ds, tmp, kind)
    return target


def write_netcdf(ds: xr.Dataset, path: str | os.PathLike[str], kind: str | None = None) -> None:
    """Write ``ds`` (annotated as :func:`write_dataset` does) to ``path``, *not* atomically.

    For a temporary path of :func:`atomic_outputs`, when a netCDF file and other outputs of the
    same step must appear together; everywhere else use :func:`write_dataset`.
    """
    kind = kind or ds.attrs.get("landvar_kind")
    if not kind:
        raise ValueError("write_dataset needs kind= (e.g. 'lem') or a landvar_kind attribute")
    ds = annotate(ds, str(kind))
    ds.to_netcdf(path, engine="netcdf4", format="NETCDF4", encoding=_encoding(ds))


# --------------------------------------------------------------------------- reading


@dataclass(frozen=True)
class FileLayout:
    """What a reader may rely on in a landvar file of one kind.

    Attributes
    ----------
    writer : str
        The command that writes the kind (named in the advice of read errors).
    variables : mapping of str to tuple of str
        Required variables (coordinates included) and their dimensions.
    attributes : tuple of str
        Required global attributes (``param_<name>`` for a recorded parameter).
    """

    writer: str
    variables: Mapping[str, tuple[str, ...]]
    attributes: tuple[str, ...]


def _params(*names: str) -> tuple[str, ...]:
    return tuple(PARAM_PREFIX + n for n in names) + ("params_sha256",)


def _required(kind: str, *names: str) -> dict[str, tuple[str, ...]]:
    """The named variables of ``kind`` with their dims from :data:`landvar.fields.FIELDS`."""
    return {name: FIELDS[kind][name].dims for name in names}


#: The required content of every kind landvar writes, declared once: reading a file as one of
#: these kinds checks it (:func:`read_dataset`). Optional content (``config_sha256``, ``ci``,
#: ``ci_length``, the diagnostics of one family of runs only, ...) is not listed.
LAYOUTS: dict[str, FileLayout] = {
    # landvar lem-params: attributes only
    "lem-params": FileLayout(
        "landvar lem-params",
        {},
        _params("nx", "ny", "dx", "m", "K", "D", "U", "seed"),
    ),
    # landvar lem: LEMResult.to_dataset (landvar.lem.result)
    "lem": FileLayout(
        "landvar lem",
        _required(
            "lem",
            "x",
            "y",
            "step",
            "elevation",
            "contributing_area",
            "specific_catchment_area",
            "facet_slope",
            "facet_angle",
            "steady_state_residual",
            "residual_history",
            "dt_history",
            "max_residual",
            "converged",
            "steps",
            "pseudo_time",
            "mean_elevation",
        ),
        ("stop_reason", "solver_method", "channelization_index")
        + _params("nx", "ny", "dx", "m", "K", "D", "U", "seed"),
    ),
    # landvar ocn-params: attributes only
    "ocn-params": FileLayout(
        "landvar ocn-params",
        {},
        _params("nx", "ny", "gamma", "sense", "seed"),
    ),
    # landvar ocn: OCNResult.to_dataset (landvar.ocn.optimise)
    "ocn": FileLayout(
        "landvar ocn",
        _required(
            "ocn",
            "x",
            "y",
            "ocn_receiver",
            "ocn_area",
            "ocn_specific_catchment_area",
            "ocn_path_length",
            "ocn_energy",
            "ocn_initial_energy",
            "ocn_proposals",
            "ocn_accepted",
            "ocn_evaluated",
            "ocn_rejected_crossing",
            "ocn_rejected_loop",
            "ocn_improved",
            "ocn_trace_proposals",
            "ocn_trace_energy",
            "ocn_trace_accepted",
        ),
        ("stop_reason", "dx") + _params("nx", "ny", "gamma", "sense", "seed"),
    ),
    # landvar diagnose: the entries of both families (LEM steady states and OCNs)
    "diagnostics": FileLayout(
        "landvar diagnose",
        _required(
            "diagnostics",
            "m",
            "nx",
            "ny",
            "seed",
            "area_cells",
            "exceedance_x",
            "exceedance_p",
            "beta",
            "beta_r_squared",
            "beta_x_min",
            "beta_x_max",
        ),
        ("diag_kind", "source_converged", "source_max_residual") + (),
    ),
    # landvar claims: one row per claim
    "claims": FileLayout(
        "landvar claims",
        _required(
            "claims",
            "id",
            "where",
            "statement",
            "paper_value",
            "method",
            "tolerance",
            "tolerance_text",
            "corrected_statement",
            "measured_value",
            "measured_spread",
            "n_runs",
            "measured",
            "note",
            "verdict",
        ),
        ("excluded_unconverged",) + _params("diagnostics"),
    ),
    # landvar stability-lsa: per m, and per (m, tabulated CI)
    "stability-lsa": FileLayout(
        "landvar stability-lsa",
        _required(
            "stability-lsa",
            "m",
            "ci",
            "ci_critical_lsa",
            "ci_critical_lsa_coarse",
            "wavenumber_lsa",
            "wavelength_lsa",
            "parity_lsa",
            "sigma_max_lsa",
            "ci_critical_lsa_dinf",
            "wavelength_lsa_dinf",
            "sigma_max_lsa_dinf",
        ),
        _params("m", "ci_curve", "points", "length"),
    ),
    # landvar stability-discrete: one (m, resolution); rates per tabulated CI
    "stability-discrete": FileLayout(
        "landvar stability-discrete",
        _required(
            "stability-discrete",
            "ci",
            "ci_critical_discrete",
            "wavelength_discrete",
            "sigma_below",
            "sigma_above",
            "sigma_discrete",
        ),
        ("m", "dx") + _params("m", "cells", "width", "period", "dt", "t_end", "seed"),
    ),
    # landvar stability-critical: CI_cr by every method, per m (and resolution)
    "stability-critical": FileLayout(
        "landvar stability-critical",
        _required(
            "stability-critical",
            "m",
            "cells",
            "dx",
            "ci_critical_lsa",
            "ci_critical_lsa_coarse",
            "wavelength_lsa",
            "parity_lsa",
            "ci_critical_lsa_dinf",
            "wavelength_lsa_dinf",
            "ci_critical_discrete",
            "wavelength_discrete",
        ),
        _params("lsa", "discrete"),
    ),
    # landvar route
    # landvar resolution: one case's statistics on every grid, their order and limit
    "resolution": FileLayout(
        "landvar resolution",
        _required(
            "resolution",
            "dx",
            "converged",
            "all_converged",
            "reference_dx",
            *(
                f"{name}{suffix}"
                for name in RESOLUTION_STATISTICS
                for suffix in ("", "_order", "_limit", "_asymptotic", "_reference_error")
            ),
        ),
        ("case",) + _params("m", "ci", "D", "U", "K", "length", "dx"),
    ),
    "routing": FileLayout(
        "landvar route",
        _required(
            "routing",
            "x",
            "y",
            "contributing_area",
            "specific_catchment_area",
            "facet_slope",
            "facet_angle",
        ),
        ("n_pits_resolved",) + _params("source", "variable", "dx"),
    ),
}

# first bytes of a netCDF-3 (classic, 64-bit offset, 64-bit data) or netCDF-4 (HDF5) file
_SIGNATURES = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF\r\n\x1a\n")


def _first_line(exc: BaseException) -> str:
    """The first non-empty line of an exception's message (HDF5's can run to many lines)."""
    for line in str(exc).splitlines():
        if line.strip():
            return line.strip()
    return type(exc).__name__


def _rebuild_advice(writer: str | None = None) -> str:
    step = f"the step that wrote it (`{writer}`)" if writer else "the step that wrote it"
    return f"delete it and rerun {step}; Snakemake rebuilds a missing intermediate"


def open_netcdf(path: str | os.PathLike[str], writer: str | None = None) -> xr.Dataset:
    """Read any netCDF file fully into memory and close it (no landvar checks).

    ``writer``, the command that writes the file when known, is named in the advice of the
    truncated-file message.

    Raises
    ------
    LandvarFileError
        In one line naming the file, if it is missing, not a file, unreadable, empty, not
        netCDF, or truncated or corrupt (then saying to delete it and rebuild it).
    """
    source = Path(path)
    if source.is_dir():
        raise LandvarFileError(f"{source}: is a directory, not a netCDF file")
    if not source.is_file():
        raise LandvarFileError(f"{source}: no such file")
    try:
        with open(source, "rb") as fh:
            head = fh.read(8)
    except OSError as exc:
        raise LandvarFileError(f"{source}: cannot be read: {exc.strerror or exc}") from exc
    if not head:
        raise LandvarFileError(
            f"{source}: is empty (an interrupted write?): {_rebuild_advice(writer)}"
        )
    try:
        with xr.open_dataset(source, engine="netcdf4") as handle:
            return handle.load()
    except Exception as exc:  # netCDF4/HDF5 raise OSError, RuntimeError, KeyError...
        if not head.startswith(_SIGNATURES):
            raise LandvarFileError(
                f"{source}: not a netCDF file (no netCDF or HDF5 signature at its start)"
            ) from exc
        raise LandvarFileError(
            f"{source}: cannot be read as netCDF (truncated or corrupt?: {_first_line(exc)}): "
            f"{_rebuild_advice(writer)}"
        ) from exc


def _kinds(kind: str | Sequence[str] | None) -> tuple[str, ...]:
    if kind is None:
        return ()
    kinds = (kind,) if isinstance(kind, str) else tuple(kind)
    unknown = [k for k in kinds if not isinstance(k, str) or not k]
    if unknown or not kinds:
        raise ValueError(f"read_dataset: kind must be a kind name or names, got {kind!r}")
    return kinds


def check_layout(ds: xr.Dataset, kind: str, source: str | os.PathLike[str] = "<dataset>") -> None:
    """Raise :class:`LandvarFileError` unless ``ds`` has what :data:`LAYOUTS` requires of ``kind``.

    Kinds that :data:`LAYOUTS` does not list require nothing.
    """
    layout = LAYOUTS.get(kind)
    if layout is None:
        return
    advice = f"(incomplete or written by another version?): {_rebuild_advice(layout.writer)}"
    missing = [name for name in layout.variables if name not in ds.variables]
    if missing:
        names = ", ".join(map(repr, missing))
        noun = "variable" if len(missing) == 1 else "variables"
        raise LandvarFileError(f"{source}: {kind} file lacks {noun} {names} {advice}")
    for name, dims in layout.variables.items():
        have = tuple(str(d) for d in ds[name].dims)
        if have != dims:
            raise LandvarFileError(
                f"{source}: {kind} file has variable {name!r} with dims {have}, expected {dims} "
                f"{advice}"
            )
    missing = [name for name in layout.attributes if name not in ds.attrs]
    if missing:
        names = ", ".join(map(repr, missing))
        noun = "attribute" if len(missing) == 1 else "attributes"
        raise LandvarFileError(f"{source}: {kind} file lacks {noun} {names} {advice}")


def read_dataset(
    path: str | os.PathLike[str], kind: str | Sequence[str] | None = None
) -> xr.Dataset:
    """Read a landvar netCDF file fully into memory and close it.

    Parameters
    ----------
    path : path-like
        File written by :func:`write_dataset`.
    kind : str or sequence of str, optional
        If given, the file's ``landvar_kind`` must equal it (or one of them), and the file must
        hold what :data:`LAYOUTS` requires of its kind. Without it any landvar file is
        accepted and nothing about its content is promised.

    Raises
    ------
    LandvarFileError
        In one line naming the file, if it is missing, unreadable or truncated, is not a
        landvar output, has another schema version, is of another kind, or lacks a variable or
        attribute its kind requires.
    """
    kinds = _kinds(kind)
    source = Path(path)
    writers = {LAYOUTS[k].writer for k in kinds if k in LAYOUTS}
    ds = open_netcdf(source, writers.pop() if len(writers) == 1 else None)
    if "landvar_schema_version" not in ds.attrs:
        raise LandvarFileError(f"{source}: not a landvar output (no landvar_schema_version)")
    try:
        version = int(ds.attrs["landvar_schema_version"])
    except (TypeError, ValueError):
        version = None
    if version != SCHEMA_VERSION:
        raise LandvarFileError(
            f"{source}: landvar schema version {ds.attrs['landvar_schema_version']}, this "
            f"landvar reads {SCHEMA_VERSION}; regenerate the file"
        )
    if kinds:
        actual = ds.attrs.get("landvar_kind")
        if actual not in kinds:
            expected = " or ".join(map(repr, kinds))
            held = f"holds {actual!r} data" if actual is not None else "has no landvar_kind"
            raise LandvarFileError(f"{source}: {held}, expected {expected}")
        check_layout(ds, str(actual), source)
    return ds
