"""landvar.config: strict YAML, finite numbers and one-line schema messages.

The workflow tests (tests/workflow/test_config_validation.py) run every malformed config of
their table through ``snakemake -n``; these tests pin the messages of the building blocks.
"""

from __future__ import annotations

import copy
import re
from pathlib import Path

import pytest

from landvar.config import (
    ConfigError,
    check_finite,
    check_schema,
    check_yaml_file,
    check_yaml_files,
    key_path,
    load_schema,
)

REPO = Path(__file__).resolve().parents[2]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"


@pytest.fixture(scope="module")
def schema() -> dict:
    return load_schema(SCHEMA)


@pytest.fixture(scope="module")
def default_config() -> dict:
    return check_yaml_file(REPO / "config" / "config.yaml")


def test_key_paths() -> None:
    assert key_path(["ocn", "runs", 2, "gamma"]) == "ocn.runs[2].gamma"
    assert key_path(["lem", "sweeps", "fig2", "m", 0]) == "lem.sweeps.fig2.m[0]"
    assert key_path([]) == "<top level>"


def test_duplicate_key_names_both_lines(tmp_path: Path) -> None:
    path = tmp_path / "c.yaml"
    path.write_text("domains:\n  square:\n    nx: 25\n    nx: 31\n")
    with pytest.raises(ConfigError) as err:
        check_yaml_file(path)
    message = str(err.value)
    assert message.startswith(f"{path}:4:5: key 'nx' is given twice")
    assert "first at line 3" in message and "\n" not in message


def test_duplicate_keys_in_different_mappings_are_fine(tmp_path: Path) -> None:
    path = tmp_path / "c.yaml"
    path.write_text("a:\n  nx: 1\nb:\n  nx: 2\n")
    assert check_yaml_file(path) == {"a": {"nx": 1}, "b": {"nx": 2}}


@pytest.mark.parametrize(
    ("text", "line"),
    [("a: [1, 2\nb: 3\n", 2), ("a: 1\n\tb: 2\n", 2), ("a: 1\nb: 'open\n", 3)],
)
def test_syntax_error_names_file_and_line(tmp_path: Path, text: str, line: int) -> None:
    path = tmp_path / "c.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        check_yaml_file(path)
    message = str(err.value)
    assert message.startswith(f"{path}:{line}:") and "YAML syntax error" in message
    assert "\n" not in message


@pytest.mark.parametrize("text", ["", "- a\n- b\n", "just a string\n"])
def test_config_files_must_be_mappings(tmp_path: Path, text: str) -> None:
    path = tmp_path / "c.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match="must be a mapping"):
        check_yaml_files([path])
    check_yaml_files([tmp_path / "missing.yaml"])  # left to Snakemake


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_numbers_are_named(bad: float) -> None:
    config = {"lem": {"D": 0.005, "sweeps": {"fig2": {"ci": [10.0, bad]}}}}
    with pytest.raises(ConfigError) as err:
        check_finite(config)
    assert str(err.value) == f"lem.sweeps.fig2.ci[1] = {bad!r}: must be a finite number"


def test_the_default_config_passes(schema: dict, default_config: dict) -> None:
    check_finite(default_config)
    check_schema(default_config, schema)


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (("lem", "D"), -0.005, "lem.D = -0.005: must be > 0"),
        (("lem", "solver", "tolerance"), 2.0, "lem.solver.tolerance = 2.0: must be < 1"),
        (
            ("domains", "square", "nx"),
            "many",
            "domains.square.nx = 'many': must be of type integer",
        ),
        (("domains", "square", "nx"), True, "domains.square.nx = True: must be of type integer"),
        (("domains", "square", "nx"), 2, "domains.square.nx = 2: must be >= 3"),
        (
            ("ocn", "runs", 0, "sense"),
            "up",
            "ocn.runs[0].sense = 'up': must be one of 'min', 'max'",
        ),
        (("lem", "sweeps", "fig2", "m"), [], "lem.sweeps.fig2.m = []: must have at least 1 item"),
        (("lem", "sweeps", "fig2", "m"), [1, 1], "lem.sweeps.fig2.m = [1, 1]: items must be"),
        (("lem", "ci_values"), [1], "lem.ci_values: unknown key (allowed in lem: D, U,"),
    ],
)
def test_schema_errors_are_one_line_with_key_and_value(
    schema: dict, default_config: dict, path: tuple, value: object, message: str
) -> None:
    config = copy.deepcopy(default_config)
    target = config
    for part in path[:-1]:
        target = target[part]
    target[path[-1]] = value
    with pytest.raises(ConfigError) as err:
        check_schema(config, schema)
    assert str(err.value).startswith(message), str(err.value)
    assert "\n" not in str(err.value)


def test_missing_and_misnamed_keys(schema: dict, default_config: dict) -> None:
    config = copy.deepcopy(default_config)
    del config["lem"]["sweeps"]["fig6"]
    with pytest.raises(ConfigError, match=r"^lem\.sweeps: missing key 'fig6'$"):
        check_schema(config, schema)
    config = copy.deepcopy(default_config)
    config["domains"]["my square"] = config["domains"].pop("square")
    with pytest.raises(ConfigError, match=r"^domains: name 'my square' must match"):
        check_schema(config, schema)


def test_the_figure_list_has_one_home(schema):
    """landvar.naming.FIGURES is the list; the schema, the CLI and the captions follow it."""
    from landvar.commands.figure import FIGURES as CLI_FIGURES
    from landvar.naming import FIGURES, is_supplementary

    supplementary = [s for k, s in FIGURES.items() if is_supplementary(k)]
    entry = schema["properties"]["figures"]["properties"]["supplementary"]
    assert entry["items"]["enum"] == supplementary
    assert entry["default"] == supplementary  # the default target builds every one
    assert CLI_FIGURES == tuple(FIGURES)
    report = REPO / "workflow" / "report"
    for key in FIGURES:
        assert (report / f"{key}.rst").is_file(), key
    assert len(set(FIGURES.values())) == len(FIGURES)
    # figures/README.md's table names every figure, and only those
    listed = re.findall(
        r"^\| `(fig[\w]+)\.\{pdf,png\}`", (REPO / "figures" / "README.md").read_text(), re.M
    )
    assert listed == list(FIGURES.values())
    # and so does the README's figure table (figure | rule | inputs)
    readme = (REPO / "README.md").read_text()
    rows = re.findall(r"^\| `(fig\w+)` \| `(fig\w+)` \|", readme, re.M)
    assert [a for a, _ in rows] == list(FIGURES.values()) and all(a == b for a, b in rows)
