"""The one home of number formatting in file names, so that ``1000`` and ``1e3`` are one file.

Case names glue each field name to its value and separate fields with ``_``:
``square_m0.5_ci1e3`` (LEM; ``long_m0.5_ci1e3_seed2`` a replicate with another seed,
``square_m0.5_ci1e3_dx0.25`` a run of the grid convergence study),
``square_m1_d0_seed2`` (LEM without diffusion), ``square_k0``
(LEM without erosion),
``lattice30_gamma-0.5_max_seed1`` (OCN). Two formats exist:

- :func:`format_ci` -- the channelization index, always as mantissa-e-exponent: ``1e1``,
  ``1e3``, ``3.7e1``, ``2.5e4``;
- :func:`format_real` -- every other number (``m``, ``gamma``, ...): the shortest decimal that
  reads back as the same float, without a trailing ``.0``: ``0.5``, ``1``, ``-0.5``, ``1.5``.

Both are inverted by :func:`parse_number`, and :func:`lem_case` / :func:`ocn_case` build the
case names the workflow uses for its paths.
"""

from __future__ import annotations

import math
import re

_FIELD = re.compile(r"^[A-Za-z][A-Za-z0-9]*$")


def _finite(value: float, what: str) -> float:
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return number


def format_real(value: float) -> str:
    """Shortest round-tripping decimal of ``value`` (``1.0`` -> ``"1"``, ``0.5`` -> ``"0.5"``)."""
    number = _finite(value, "value")
    if number == 0.0:
        return "0"
    if number.is_integer() and abs(number) < 1e15:
        return str(int(number))
    text = repr(number)
    if "e" in text:  # e.g. 1e-05 -> 1e-5, keep the mantissa short
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def format_ci(value: float) -> str:
    """Channelization index as ``<mantissa>e<exponent>`` with 1 <= mantissa < 10 (``1e3``)."""
    number = _finite(value, "ci")
    if number <= 0.0:
        raise ValueError(f"ci must be > 0, got {value!r}")
    exponent = math.floor(math.log10(number))
    mantissa = number / 10.0**exponent
    # log10 can land one below for exact powers of ten (e.g. 1e3 -> 2.9999999999999996)
    if round(mantissa, 12) >= 10.0:
        exponent += 1
        mantissa = number / 10.0**exponent
    text = f"{round(mantissa, 12):.12g}e{exponent}"
    if parse_number(text) != number:
        raise ValueError(f"ci {value!r} has no short exact mantissa-exponent form")
    return text


def parse_number(text: str) -> float:
    """Inverse of :func:`format_real` and :func:`format_ci`."""
    try:
        return float(text)
    except ValueError as exc:
        raise ValueError(f"not a number in a case name: {text!r}") from exc


def lem_case(
    domain: str, m: float, ci: float, seed: int | None = None, dx: float | None = None
) -> str:
    """Case name of one LEM steady state, e.g. ``square_m0.5_ci1e3``; a replicate with another
    seed of the same sweep carries it, e.g. ``long_m0.5_ci1e3_seed2``; a run of the grid
    convergence study carries its node spacing [m], e.g. ``square_m0.5_ci1e3_dx0.25``
    (:func:`parse_lem_case` reads every field back)."""
    if not _FIELD.match(domain):
        raise ValueError(f"domain name must be alphanumeric, got {domain!r}")
    name = f"{domain}_m{format_real(m)}_ci{format_ci(ci)}"
    if seed is not None:
        if isinstance(seed, bool) or int(seed) != seed or seed < 1:
            raise ValueError(f"a replicate's seed must be a positive integer, got {seed!r}")
        name += f"_seed{int(seed)}"
    if dx is not None:
        spacing = _finite(dx, "dx")
        if isinstance(dx, bool) or spacing <= 0.0:
            raise ValueError(f"dx must be a positive number of metres, got {dx!r}")
        name += f"_dx{format_real(spacing)}"
    return name


_LEM_CASE = re.compile(
    r"^(?P<domain>[A-Za-z][A-Za-z0-9]*)_m(?P<m>[^_]+)_ci(?P<ci>[^_]+)"
    r"(?:_seed(?P<seed>[0-9]+))?(?:_dx(?P<dx>[^_]+))?$"
)


def parse_lem_case(name: str) -> dict[str, object]:
    """The fields of a :func:`lem_case` name: ``domain``, ``m``, ``ci``, ``seed`` and ``dx``
    (None when the name has none); ``lem_case(**parse_lem_case(n)) == n``.

    Raises ValueError for a name :func:`lem_case` does not make.
    """
    found = _LEM_CASE.match(name)
    if found is None:
        raise ValueError(f"not a LEM case name: {name!r}")
    fields = {
        "domain": found["domain"],
        "m": parse_number(found["m"]),
        "ci": parse_number(found["ci"]),
        "seed": int(found["seed"]) if found["seed"] is not None else None,
        "dx": parse_number(found["dx"]) if found["dx"] is not None else None,
    }
    if lem_case(**fields) != name:  # e.g. ci1000 for ci1e3: not the canonical spelling
        raise ValueError(f"not a canonical LEM case name: {name!r} ({lem_case(**fields)!r})")
    return fields


def lem_d0_case(domain: str, m: float, seed: int) -> str:
    """Case name of one D = 0 steady state (CI infinite), e.g. ``square_m1_d0_seed2``."""
    if not _FIELD.match(domain):
        raise ValueError(f"domain name must be alphanumeric, got {domain!r}")
    return f"{domain}_m{format_real(m)}_d0_seed{int(seed)}"


def lem_k0_case(domain: str) -> str:
    """Case name of the K = 0 (pure diffusion, Poisson) steady state, e.g. ``square_k0``."""
    if not _FIELD.match(domain):
        raise ValueError(f"domain name must be alphanumeric, got {domain!r}")
    return f"{domain}_k0"


def ocn_case(lattice: str, gamma: float, sense: str, seed: int) -> str:
    """Case name of one OCN, e.g. ``lattice30_gamma-0.5_max_seed1``."""
    if not _FIELD.match(lattice):
        raise ValueError(f"lattice name must be alphanumeric, got {lattice!r}")
    if sense not in ("min", "max"):
        raise ValueError(f"sense must be 'min' or 'max', got {sense!r}")
    return f"{lattice}_gamma{format_real(gamma)}_{sense}_seed{int(seed)}"


def stripe_case(m: float, cells: int) -> str:
    """Case name of one discrete stripe threshold, e.g. ``stripe_m1_n99`` (99 cells across)."""
    if isinstance(cells, bool) or int(cells) != cells or cells < 1:
        raise ValueError(f"cells must be a positive integer, got {cells!r}")
    return f"stripe_m{format_real(m)}_n{int(cells)}"


#: Every figure the pipeline draws: the ``landvar figure`` key -> the file stem under figures/
#: (also the name of its Snakemake rule; its caption is workflow/report/<key>.rst). Keys
#: ``figS*`` are the supplementary figures, which ``figures.supplementary`` selects.
FIGURES = {
    "fig1": "fig1_surface_3d",
    "fig2": "fig2_lem_ci_sweep",
    "fig3": "fig3_ocn_gamma",
    "fig4": "fig4_coordinates",
    "fig5": "fig5_area_distribution",
    "fig6": "fig6_long_profiles",
    "figS1": "figS1_identity_residuals",
    "figS2": "figS2_second_variation",
    "figS3": "figS3_dual_perturbations",
    "figS4": "figS4_k0_functional",
    "figS5": "figS5_grid_convergence",
    "figS6": "figS6_channelization_threshold",
}


def is_supplementary(key: str) -> bool:
    """True for the keys of supplementary figures (``figS1``, ...)."""
    return key.startswith("figS")
