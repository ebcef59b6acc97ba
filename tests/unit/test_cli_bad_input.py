"""Every bad input to the ``landvar`` command line: one line naming it, exit != 0, no output.

Each case runs ``python -m landvar ...`` as a subprocess, as a user would, and checks that
stderr is exactly one line ``landvar <command>: error: ...`` without a traceback, that it
names the input at fault (the file or the option) and says what is wrong, and that neither
the output (every figure format included) nor a temporary ``.*.tmp*`` file is left behind.

The inputs are made once per module with the real writers (a 9 x 9 LEM steady state, a 9 x 9
OCN, their diagnostics, parameter files) and broken copies of them; every case fails in its
checks, before any solver or numba compilation, so the table runs in about a second a case.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from landvar import io
from landvar.cli import main

LEM = ["--nx", "9", "--ny", "9", "--dx", "1", "--m", "0.5", "--ci", "10", "--D", "0.005"]
LEM += ["--U", "0.01"]
OCN = ["--nx", "9", "--ny", "9", "--gamma", "0.5", "--sense", "min"]
LSA = ["stability-lsa", "--m", "1", "--ci-curve", "10"]
STRIPE = ["stability-discrete", "--m", "1", "--cells", "19", "--bracket", "15", "45"]


def _write(ds, path: Path) -> str:
    ds.to_netcdf(path, engine="netcdf4")  # as is: a broken copy keeps the landvar attributes
    return str(path)


@pytest.fixture(scope="module")
def paths(tmp_path_factory) -> dict[str, str]:
    root = tmp_path_factory.mktemp("inputs")
    f = {k: str(root / f"{k}.nc") for k in ("s", "o", "d", "p", "q")}
    for argv in (
        ["lem-params", *LEM, "--out", f["p"]],
        ["lem", "--params", f["p"], "--out", f["s"]],
        ["ocn-params", *OCN, "--patience", "100", "--out", f["q"]],
        ["ocn", "--params", f["q"], "--out", f["o"]],
        ["diagnose", "--lem", f["s"], "--out", f["d"], "--n-dual", "50"],
    ):
        assert main(argv) == 0, argv
    s = io.read_dataset(f["s"], kind="lem")
    f["one"] = _write(s.isel(x=slice(0, 1), y=slice(0, 1)), root / "one.nc")
    f["two"] = _write(s.isel(x=slice(0, 2), y=slice(0, 2)), root / "two.nc")
    f["negdx"] = _write(s.assign_coords(x=-s["x"].values), root / "negdx.nc")
    uneven = s["x"].values.copy()
    uneven[4:] += 0.5
    f["uneven"] = _write(s.assign_coords(x=uneven), root / "uneven.nc")
    f["scaled"] = _write(
        s.assign_coords(x=2 * s["x"].values, y=2 * s["y"].values), root / "scaled.nc"
    )
    nan = s.copy(deep=True)
    nan["elevation"].values[4, 4] = np.nan
    f["nan"] = _write(nan, root / "nan.nc")
    half = s[["elevation", "max_residual"]]  # a half-written file: 2 of 16 variables
    half.attrs = dict(s.attrs)
    f["half"] = _write(half, root / "half.nc")
    good = Path(f["s"]).read_bytes()
    (root / "trunc.nc").write_bytes(good[: len(good) // 2])
    f["trunc"] = str(root / "trunc.nc")
    (root / "empty.nc").write_bytes(b"")
    f["empty"] = str(root / "empty.nc")
    (root / "notes.txt").write_text("elevation 1 2 3\nnot netCDF\n")
    f["text"] = str(root / "notes.txt")
    p = io.read_dataset(f["p"], kind="lem-params")
    p.attrs["param_dx"] = float("nan")
    f["pnan"] = _write(p, root / "pnan.nc")
    d = io.read_dataset(f["d"], kind="diagnostics")
    noconv = d.copy()
    del noconv.attrs["source_converged"]
    f["noconv"] = _write(noconv, root / "noconv.nc")
    flag = d.copy()
    flag.attrs["source_converged"] = 7
    f["badflag"] = _write(flag, root / "badflag.nc")
    o = io.read_dataset(f["o"], kind="ocn")
    loop = o.copy(deep=True)
    loop["ocn_receiver"].values[4, 4] = 81
    f["badnet"] = _write(loop, root / "badnet.nc")
    f["root"] = str(root)
    f["missing"] = str(root / "missing.nc")
    return f


FIG = ["--formats", "png", "pdf", "--dpi", "30"]

# (id, argv, words the one line must contain); {name} is a path of the fixture, {out} the
# output (a file name, or for figures the stem of every format's file)
CASES = [
    # grids in files (diagnose / figure / lem --initial)
    (
        "diagnose-1x1",
        ["diagnose", "--lem", "{one}", "--out", "{out}"],
        ["--lem {one}", "1 x 1", "at least 3 x 3"],
    ),
    (
        "fig1-1x1",
        ["figure", "fig1", "{one}", "--out", "{out}", *FIG],
        ["{one}", "1 x 1", "at least 3 x 3"],
    ),
    (
        "fig1-2x2",
        ["figure", "fig1", "{two}", "--out", "{out}", *FIG],
        ["{two}", "2 x 2", "at least 3 x 3"],
    ),
    (
        "fig1-negative-dx",
        ["figure", "fig1", "{negdx}", "--out", "{out}", *FIG],
        ["{negdx}", "x spacing is -1 m", "> 0"],
    ),
    (
        "diagnose-uneven-x",
        ["diagnose", "--lem", "{uneven}", "--out", "{out}"],
        ["--lem {uneven}", "x coordinates are not evenly spaced"],
    ),
    (
        "fig2-nan-elevation",
        ["figure", "fig2", "{s}", "{nan}", "--out", "{out}", *FIG],
        ["{nan}", "elevation has 1 NaN"],
    ),
    (
        "fig4-grid-not-its-params",
        ["figure", "fig4", "{scaled}", "--out", "{out}", *FIG],
        ["{scaled}", "dx 2 m", "not the one its parameters record"],
    ),
    (
        "lem-initial-ocn-file",
        ["lem", *LEM, "--initial", "{o}", "--out", "{out}"],
        ["--initial {o}", "holds 'ocn' data", "expected 'lem'"],
    ),
    (
        "lem-initial-other-grid",
        ["lem", *LEM[4:], "--nx", "11", "--ny", "11", "--initial", "{s}", "--out", "{out}"],
        ["--initial {s}", "9 x 9", "11 x 11"],
    ),
    # options of lem / lem-params / ocn / ocn-params
    (
        "lem-huge-grid",
        ["lem", *LEM[4:], "--nx", "1000000", "--ny", "1000000", "--out", "{out}"],
        ["--nx 1000000 --ny 1000000", "MiB", "more than", "--max-mem-mb"],
    ),
    (
        "lem-max-mem",
        ["lem", *LEM[4:], "--nx", "201", "--ny", "201", "--max-mem-mb", "1000", "--out", "{out}"],
        ["--nx 201 --ny 201", "1269 MiB", "1000 MiB", "--max-mem-mb"],
    ),
    (
        "ocn-max-mem",
        ["ocn", *OCN[4:], "--nx", "2000", "--ny", "2000", "--max-mem-mb", "1000", "--out", "{out}"],
        ["--nx 2000 --ny 2000", "4500 MiB", "1000 MiB"],
    ),
    (
        "lem-nx-1",
        ["lem", *LEM[4:], "--nx", "1", "--ny", "1", "--out", "{out}"],
        ["--nx 1: must be at least 3 nodes"],
    ),
    (
        "lem-dx-negative",
        ["lem", *LEM[:4], "--dx", "-1", *LEM[6:], "--out", "{out}"],
        ["--dx -1: must be finite and > 0 m"],
    ),
    (
        "lem-params-dx-nan",
        ["lem-params", *LEM[:4], "--dx", "nan", *LEM[6:], "--out", "{out}"],
        ["--dx nan: must be finite and > 0 m"],
    ),
    ("lem-tol", ["lem", *LEM, "--tol", "2", "--out", "{out}"], ["--tol 2: must be in (0, 1)"]),
    (
        "lem-K-and-D-zero",
        ["lem", *LEM[:8], "--K", "0", "--D", "0", "--U", "1", "--out", "{out}"],
        ["--K 0", "--D 0", "nothing balances"],
    ),
    (
        "lem-length-without-ci",
        ["lem", *LEM[:8], "--K", "1", "--D", "1", "--U", "1", "--length", "10", "--out", "{out}"],
        ["--length 10", "--ci"],
    ),
    ("lem-missing-U", ["lem", *LEM[:-2], "--out", "{out}"], ["missing LEM parameter(s) --U"]),
    (
        "lem-params-file-nan",
        ["lem", "--params", "{pnan}", "--out", "{out}"],
        ["--params {pnan}", "dx is NaN"],
    ),
    (
        "lem-params-is-an-ocn",
        ["lem", "--params", "{o}", "--out", "{out}"],
        ["--params {o}", "expected 'lem-params' or 'lem'"],
    ),
    (
        "lem-nx-not-a-number",
        ["lem", *LEM[2:], "--nx", "abc", "--out", "{out}"],
        ["--nx", "invalid int value: 'abc'"],
    ),
    (
        "ocn-sense",
        ["ocn", *OCN[:6], "--sense", "mini", "--out", "{out}"],
        ["--sense mini: must be min or max"],
    ),
    (
        "ocn-nx-2",
        ["ocn", *OCN[2:], "--nx", "2", "--out", "{out}"],
        ["--nx 2: must be at least 3 nodes"],
    ),
    (
        "ocn-params-geometric-t0",
        ["ocn-params", *OCN, "--schedule", "geometric", "--out", "{out}"],
        ["--schedule geometric", "--t0 > 0"],
    ),
    (
        "ocn-params-file-is-lem",
        ["ocn", "--params", "{p}", "--out", "{out}"],
        ["--params {p}", "holds 'lem-params' data", "expected 'ocn-params' or 'ocn'"],
    ),
    # figure options and inputs
    (
        "figure-unknown-format",
        ["figure", "fig1", "{s}", "--out", "{out}", "--formats", "png", "xyz"],
        ["--formats xyz", "matplotlib cannot write"],
    ),
    (
        "figure-out-with-suffix",
        ["figure", "fig1", "{s}", "--out", "{out}.png", *FIG],
        ["--out {out}.png", "without suffix"],
    ),
    ("figure-dpi", ["figure", "fig1", "{s}", "--out", "{out}", "--dpi", "0"], ["--dpi 0"]),
    (
        "fig1-two-inputs",
        ["figure", "fig1", "{s}", "{s}", "--out", "{out}", *FIG],
        ["fig1 takes one input", "got 2"],
    ),
    (
        "fig3-lem-for-ocn",
        ["figure", "fig3", "{s}", "--out", "{out}", *FIG],
        ["{s}", "holds 'lem' data", "expected 'ocn'"],
    ),
    (
        "fig3-broken-network",
        ["figure", "fig3", "{badnet}", "--out", "{out}", *FIG],
        ["{badnet}", "ocn_receiver is not a network"],
    ),
    (
        "fig5-odd-inputs",
        ["figure", "fig5", "{s}", "{o}", "{s}", "--out", "{out}", *FIG],
        ["fig5 takes pairs", "3 inputs"],
    ),
    (
        "fig6-x-range",
        ["figure", "fig6", "{s}", "--out", "{out}", *FIG],
        ["--x-range 100 600", "selects no column of {s}"],
    ),
    (
        "fig6-fields-ci",
        [
            "figure",
            "fig6",
            "{s}",
            "--x-range",
            "0",
            "8",
            "--fields-ci",
            "7",
            "--out",
            "{out}",
            *FIG,
        ],
        ["--fields-ci 7", "no input has CI = 7", "10"],
    ),
    (
        "figS1-lem-for-diagnostics",
        ["figure", "figS1", "{s}", "--out", "{out}", *FIG],
        ["{s}", "expected 'diagnostics'"],
    ),
    # unreadable, incomplete, foreign files
    (
        "route-text-file",
        ["route", "--elevation", "{text}", "--out", "{out}"],
        ["{text}", "not a netCDF file"],
    ),
    (
        "route-no-such-variable",
        ["route", "--elevation", "{s}", "--var", "h", "--out", "{out}"],
        ["{s}", "no variable 'h'"],
    ),
    (
        "diagnose-half-written",
        ["diagnose", "--lem", "{half}", "--out", "{out}"],
        ["--lem {half}", "lacks variables", "'converged'", "delete it", "`landvar lem`"],
    ),
    (
        "diagnose-truncated",
        ["diagnose", "--lem", "{trunc}", "--out", "{out}"],
        ["--lem {trunc}", "truncated or corrupt", "delete it", "`landvar lem`"],
    ),
    (
        "diagnose-empty",
        ["diagnose", "--lem", "{empty}", "--out", "{out}"],
        ["--lem {empty}", "is empty", "delete it"],
    ),
    (
        "diagnose-missing",
        ["diagnose", "--lem", "{missing}", "--out", "{out}"],
        ["--lem {missing}", "no such file"],
    ),
    (
        "diagnose-diagnostics-as-ocn",
        ["diagnose", "--ocn", "{d}", "--out", "{out}"],
        ["--ocn {d}", "holds 'diagnostics' data", "expected 'ocn'"],
    ),
    (
        "diagnose-x-window",
        ["diagnose", "--lem", "{s}", "--x-window", "50", "60", "--out", "{out}"],
        ["--x-window 50 60", "selects no column of {s}"],
    ),
    (
        "diagnose-n-dual",
        ["diagnose", "--lem", "{s}", "--n-dual", "0", "--out", "{out}"],
        ["--n-dual 0: must be at least 1"],
    ),
    # claims
    ("claims-no-files", ["claims", "--out", "{out}"], ["required: diagnostics"]),
    ("claims-file-twice", ["claims", "{d}", "{d}", "--out", "{out}"], ["{d}", "given twice"]),
    (
        "claims-no-converged",
        ["claims", "{noconv}", "--out", "{out}"],
        ["{noconv}", "lacks attribute 'source_converged'"],
    ),
    (
        "claims-bad-flag",
        ["claims", "{badflag}", "--out", "{out}"],
        ["{badflag}", "source_converged is 7", "0 or 1"],
    ),
    (
        "claims-markdown-is-out",
        ["claims", "{d}", "--out", "{out}", "--markdown", "{out}"],
        ["--markdown {out}", "--out"],
    ),
    (
        "claims-stability-wrong-kind",
        ["claims", "{d}", "--stability", "{d}", "--out", "{out}"],
        ["--stability {d}", "'stability-lsa'", "'stability-critical'"],
    ),
    # stability-lsa
    (
        "lsa-m-zero",
        ["stability-lsa", "--m", "0", "--ci-curve", "10", "--out", "{out}"],
        ["--m 0: must be finite and > 0"],
    ),
    (
        "lsa-m-repeated",
        ["stability-lsa", "--m", "1", "1", "--ci-curve", "10", "--out", "{out}"],
        ["--m 1 1: values must be unique"],
    ),
    (
        "lsa-ci-nan",
        ["stability-lsa", "--m", "1", "--ci-curve", "nan", "--out", "{out}"],
        ["--ci-curve nan: must be finite and > 0"],
    ),
    (
        "lsa-few-points",
        [*LSA, "--points", "8", "--out", "{out}"],
        ["--points 8: must be at least 16"],
    ),
    (
        "lsa-bracket-reversed",
        [*LSA, "--bracket", "100", "1", "--out", "{out}"],
        ["--bracket 100 1: need 0 < low < high"],
    ),
    (
        "lsa-no-sign-change",
        [*LSA, "--bracket", "1", "5", "--points", "16", "--out", "{out}"],
        ["m = 1", "does not change sign", "[1, 5]"],
    ),
    (
        "lsa-under-resolved",
        ["stability-lsa", "--m", "1", "--ci-curve", "100", "--points", "16", "--out", "{out}"],
        ["CI = 100", "largest scanned wavenumber", "--points 16", "use more"],
    ),
    # stability-discrete and stability-critical
    (
        "stripe-cells-even",
        [
            "stability-discrete",
            "--m",
            "1",
            "--cells",
            "20",
            "--bracket",
            "15",
            "45",
            "--out",
            "{out}",
        ],
        ["--cells 20: must be odd"],
    ),  # fmt: skip
    (
        "stripe-bracket-reversed",
        [
            "stability-discrete",
            "--m",
            "1",
            "--cells",
            "19",
            "--bracket",
            "45",
            "15",
            "--out",
            "{out}",
        ],
        ["--bracket 45 15: need 0 < low < high"],
    ),  # fmt: skip
    (
        "stripe-scan-reversed",
        [*STRIPE, "--scan", "0.6", "0.3", "0.01", "--out", "{out}"],
        ["--scan 0.6 0.3 0.01", "FROM < TO"],
    ),
    (
        "stripe-dt-too-long",
        [*STRIPE, "--dt", "0.1", "--t-end", "1", "--out", "{out}"],
        ["--dt 0.1", "1/20 of the run"],
    ),
    (
        "stripe-margin-one",
        [*STRIPE, "--margin", "1", "--out", "{out}"],
        ["--margin 1: must be in (0, 1)"],
    ),
    (
        "critical-wrong-kind",
        ["stability-critical", "--lsa", "{d}", "--discrete", "{d}", "--out", "{out}"],
        ["--lsa {d}", "expected 'stability-lsa'"],
    ),
    (
        "critical-out-is-input",
        ["stability-critical", "--lsa", "{d}", "--discrete", "{d}", "--out", "{d}"],
        ["--out {d}", "is also an input"],
    ),
    # output paths
    (
        "out-folder-cannot-be-created",
        ["lem-params", *LEM, "--out", "{s}/sub/x.nc"],
        ["--out {s}/sub/x.nc", "cannot be created", "{s} is not a directory"],
    ),
    (
        "out-is-a-directory",
        ["ocn-params", *OCN, "--out", "{root}"],
        ["--out {root}", "is a directory"],
    ),
    (
        "out-is-the-input",
        ["diagnose", "--lem", "{s}", "--out", "{s}"],
        ["--out {s}", "is also an input"],
    ),
]


@pytest.mark.parametrize(("argv", "words"), [pytest.param(a, w, id=i) for i, a, w in CASES])
def test_bad_input_is_one_line_and_leaves_nothing(paths, tmp_path, argv, words) -> None:
    names = {**paths, "out": str(tmp_path / "result")}
    if argv[0] != "figure":
        names["out"] += ".nc"
    args = [a.format(**names) for a in argv]
    before = {p: os.stat(p).st_mtime_ns for p in Path(paths["root"]).iterdir()}
    env = {**os.environ, "PYTHONWARNINGS": "default"}
    done = subprocess.run(
        [sys.executable, "-m", "landvar", *args], capture_output=True, text=True, env=env
    )
    assert done.returncode != 0
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].strip(), done.stderr
    line = lines[0]
    assert "Traceback" not in done.stderr
    assert line.startswith(f"landvar {argv[0]}: error: "), line
    for word in words:
        assert word.format(**names) in line, (word.format(**names), line)
    # nothing written: no output in any format, no temporaries, inputs untouched
    out = Path(names["out"])
    for target in [out, *(out.with_name(f"{out.name}.{s}") for s in ("png", "pdf", "xyz"))]:
        assert not target.exists(), target
    assert sorted(tmp_path.iterdir()) == []
    assert {p: os.stat(p).st_mtime_ns for p in Path(paths["root"]).iterdir()} == before
    assert not list(Path(paths["root"]).glob(".*.tmp*"))


def test_the_table_covers_the_issue() -> None:
    ids = {case[0] for case in CASES}
    assert len(ids) == len(CASES) >= 25
    for needed in (
        "diagnose-1x1",
        "fig1-1x1",
        "lem-initial-ocn-file",
        "lem-huge-grid",
        "lem-nx-1",
        "lem-dx-negative",
        "fig1-2x2",
        "fig1-negative-dx",
        "figure-unknown-format",
        "route-text-file",
        "diagnose-half-written",
        "diagnose-truncated",
    ):
        assert needed in ids


def test_ocn_node_limit_matches_the_library() -> None:
    from landvar.commands import ocn
    from landvar.ocn.params import MAX_NODES

    assert ocn.MAX_NODES == MAX_NODES


def test_memory_error_is_a_last_resort_one_liner(monkeypatch, capsys, tmp_path) -> None:
    from landvar.commands import lem_params

    def exhausted(args):
        raise MemoryError

    monkeypatch.setattr(lem_params, "run", exhausted)
    out = tmp_path / "p.nc"
    assert main(["lem-params", *LEM, "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"landvar lem-params: error: out of memory while making {out}")


def test_multi_line_library_messages_are_joined(monkeypatch, capsys, tmp_path) -> None:
    from landvar.commands import lem_params

    def noisy(args):
        raise ValueError("first part\n  second part\n")

    monkeypatch.setattr(lem_params, "run", noisy)
    assert main(["lem-params", *LEM, "--out", str(tmp_path / "p.nc")]) == 1
    assert capsys.readouterr().err == "landvar lem-params: error: first part second part\n"


def test_figure_formats_twice(capsys, tmp_path) -> None:
    out = tmp_path / "f"
    args = ["figure", "fig1", "s.nc", "--out", str(out), "--formats", "png", "PNG"]
    assert main(args) == 1
    assert "--formats PNG: given twice" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
