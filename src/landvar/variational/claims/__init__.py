"""The claims registry: every checked statement of the paper, how it is measured, and a verdict.

Each :class:`Claim` names the paper's section/equation, states the claim in the paper's terms,
gives the paper's value where there is one, says how it is measured and with which tolerance,
and holds a ``measure`` function that reads a list of diagnostics dicts (from
:func:`landvar.variational.diagnose.diagnose_steady_state` / ``diagnose_network``, or read
back from their netCDF files) and returns a :class:`Measurement`. No measured value is written
here: every number in a table comes from the diagnostics passed in.

Verdicts (:func:`verdict`):

- ``reproduced`` — the paper's statement holds within the tolerance;
- ``corrected`` — it fails, but the corrected statement (notes §6) holds;
- ``contradicted`` — it fails and no corrected form holds (or none is offered);
- ``inconclusive`` — the measurement cannot separate the claim from its null, from the spread
  over seeds or from discretisation (the measure says which);
- ``not measured`` — the diagnostics contain no run the claim applies to.

Modules: :mod:`.model` (Claim, Measurement, Row, verdicts), :mod:`.select` (which runs a claim
reads), one module of measures per family (:mod:`.identities`, :mod:`.variations`,
:mod:`.networks`, :mod:`.profiles`, :mod:`.stability`, :mod:`.channels`, :mod:`.resolution`
with one row per case of the grid convergence study), :mod:`.registry` (the claims and
:func:`evaluate`) and :mod:`.render` (Markdown and records).

"""

from landvar.variational.claims.model import (
    CONTRADICTED,
    CORRECTED,
    INCONCLUSIVE,
    NOT_MEASURED,
    REPRODUCED,
    Claim,
    Diagnostics,
    Measurement,
    Row,
    verdict,
)
from landvar.variational.claims.networks import fit_range_betas
from landvar.variational.claims.profiles import unchannelled_fullness, unchannelled_profile
from landvar.variational.claims.registry import PER_CASE, REGISTRY, evaluate
from landvar.variational.claims.render import render_markdown, rows_to_records
from landvar.variational.claims.resolution import RESOLVED_ERROR
from landvar.variational.claims.select import (
    FIT_RANGE_VARIANTS,
    MIN_FIT_DECADES,
    NEGLIGIBLE_DIFFUSION_SHARE,
    negligible_diffusion,
)

__all__ = [
    "CONTRADICTED",
    "CORRECTED",
    "FIT_RANGE_VARIANTS",
    "INCONCLUSIVE",
    "MIN_FIT_DECADES",
    "NEGLIGIBLE_DIFFUSION_SHARE",
    "NOT_MEASURED",
    "PER_CASE",
    "REGISTRY",
    "REPRODUCED",
    "RESOLVED_ERROR",
    "Claim",
    "Diagnostics",
    "Measurement",
    "Row",
    "evaluate",
    "fit_range_betas",
    "negligible_diffusion",
    "render_markdown",
    "rows_to_records",
    "unchannelled_fullness",
    "unchannelled_profile",
    "verdict",
]
