"""Each default is defined once, in the package; the copies that cannot import it agree.

The package's dataclasses and function signatures hold the defaults of the numerics, a
command's options those that only the command defines (e.g. a stability run's length in
widths l). The schema (YAML, which cannot import them) repeats the ones a config may leave out;
this test proves every such copy equal to its source.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import inspect
from pathlib import Path

import pytest

from landvar.config import load_schema

REPO = Path(__file__).resolve().parents[2]
SCHEMA = load_schema(REPO / "workflow" / "schemas" / "config.schema.yaml")


def schema_default(path: str):
    node = SCHEMA
    for key in path.split("."):
        node = node["properties"][key]
    return node["default"]


def field_default(cls_path: str, name: str):
    module, cls = cls_path.rsplit(".", 1)
    fields = {f.name: f for f in dataclasses.fields(getattr(importlib.import_module(module), cls))}
    return fields[name].default


def option_default(command: str, dest: str):
    parser = argparse.ArgumentParser()
    importlib.import_module(f"landvar.commands.{command}").add_arguments(parser)
    return parser.get_default(dest)


def signature_default(func_path: str, name: str):
    module, func = func_path.rsplit(".", 1)
    return (
        inspect.signature(getattr(importlib.import_module(module), func)).parameters[name].default
    )


def same(a, b) -> bool:
    """Equal values of the same kind (a YAML list equals an option's tuple; 1 is not True)."""
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return list(a) == list(b)
    return isinstance(a, bool) == isinstance(b, bool) and a == b


LEM = "landvar.lem.params.LEMParams"
OCN = "landvar.ocn.params.OCNParams"
THRESHOLD = "landvar.stability.discrete.TransientSearch"
STATS = "landvar.resolution.statistics.StatisticsSettings"


def source_value(kind: str, where: str, name: str):
    if kind == "field":
        return field_default(where, name)
    if kind == "option":
        return option_default(where, name)
    if kind == "signature":
        return signature_default(where, name)
    return getattr(importlib.import_module(where), name)  # a module constant


# schema key -> (kind, where, name) of the value it copies
CASES = [
    ("lem.solver.tolerance", ("field", LEM, "tol")),
    ("lem.solver.max_steps", ("field", LEM, "max_steps")),
    ("lem.solver.max_wall_seconds", ("field", LEM, "max_wall_time")),
    ("lem.solver.perturbation", ("field", LEM, "perturbation")),
    ("ocn.patience", ("field", OCN, "patience")),
    ("ocn.initial", ("field", OCN, "initial")),
    ("ocn.link_length", ("field", OCN, "link_length")),
    ("stability.continuum.points", ("constant", "landvar.stability.continuum", "DEFAULT_POINTS")),
    ("stability.continuum.points", ("option", "stability_lsa", "points")),
    ("stability.discrete.rtol", ("field", THRESHOLD, "rtol")),
    ("stability.discrete.seed", ("field", THRESHOLD, "seed")),
    ("stability.discrete.period", ("option", "stability_discrete", "period")),
    ("stability.discrete.scan", ("option", "stability_discrete", "scan")),
    ("stability.discrete.dt", ("option", "stability_discrete", "dt")),
    ("stability.discrete.t_end", ("option", "stability_discrete", "t_end")),
    ("stability.discrete.dt_curve", ("option", "stability_discrete", "dt_curve")),
    ("stability.discrete.t_end_curve", ("option", "stability_discrete", "t_end_curve")),
    ("lem.D", ("option", "stability_discrete", "D")),
    ("lem.U", ("option", "stability_discrete", "U")),
    ("figures.formats", ("option", "figure", "formats")),
    ("figures.dpi", ("option", "figure", "dpi")),
    ("figures.fig6.x_range", ("option", "figure", "x_range")),
    ("figures.fig6.fields_ci", ("option", "figure", "fields_ci")),
    ("resolution.reference_dx", ("option", "resolution", "reference_dx")),
    ("resolution.ring_fraction", ("option", "resolution", "ring_fraction")),
    ("resolution.ring_fraction", ("field", STATS, "ring_fraction")),
]


@pytest.mark.parametrize(("key", "source"), CASES, ids=[f"{k}={s[-1]}" for k, s in CASES])
def test_schema_default_equals_its_source(key, source):
    expected = source_value(*source)
    assert same(schema_default(key), expected), (
        f"schema {key}: {schema_default(key)!r}, {'.'.join(source[1:])}: {expected!r}"
    )


def test_derived_options_equal_the_package():
    from landvar.stability.continuum import critical_ci
    from landvar.variational.diagnose import diagnose_network, diagnose_steady_state

    n_dual = option_default("diagnose", "n_dual")
    assert n_dual == signature_default(
        "landvar.variational.diagnose.diagnose_steady_state", "n_dual"
    )
    assert inspect.signature(diagnose_network).parameters["n_dual"].default == n_dual
    assert inspect.signature(diagnose_steady_state).parameters["n_dual"].default == n_dual
    assert (
        option_default("stability_lsa", "bracket")
        == inspect.signature(critical_ci).parameters["bracket"].default
    )
    assert option_default("stability_discrete", "margin") == field_default(THRESHOLD, "margin")
    # the stripe width l of both stability commands is the schema's default domain length
    length = SCHEMA["$defs"]["domain"]["properties"]["length"]["default"]
    assert option_default("stability_lsa", "length") == length
    assert option_default("stability_discrete", "width") == length
