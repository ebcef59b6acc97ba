"""Variational diagnostics of steady states and networks, and the claims registry.

Arrays in, numbers out; nothing here reads or writes files. Modules, one job each:

- :mod:`.lattice` — quadrature and difference operators on the node lattice;
- :mod:`.closed_forms` — stripe, disc and Poisson reference solutions (notes §5);
- :mod:`.identities` — ∫h = (U/K)∫a^(1−m) [+ (D/K)∫a^(1−m)Δh], boundary form, exact grid forms;
- :mod:`.second_variation` — δ²J2: finite differences, full and paper formulas, spectrum; δJ2 and
  J2 along lines h + εg;
- :mod:`.dual` — single-link reroutes of a network and the change of Σ a^(1−m);
- :mod:`.k0` — the K = 0 functionals along h_ss + εg;
- :mod:`.invariance` — m = 1 mean elevation over several steady states;
- :mod:`.exceedance`, :mod:`.similarity` — P(a ≥ x), its exponent, OCN ↔ LEM comparison;
- :mod:`.morphology` — symmetry defect (channelization) and mean profiles (Fig. 6);
- :mod:`.diagnose` — everything for one steady state or network, as a flat dict;
- :mod:`.claims` — the registry of the paper's claims and their verdicts;
- :mod:`.dataset` — diagnostics dicts ↔ xarray Datasets.

The functions ``exceedance.exceedance`` and ``second_variation.second_variation`` are not
re-exported here: they share their module's name and would shadow it.
"""

from typing import TYPE_CHECKING

from landvar._lazy import attach

# A lazy face (landvar._lazy): importing any module of the package runs this file, so eager
# imports here would put the whole package (the claims registry among it) in the import
# closure, and the rerun trigger, of every command that uses one of its modules. The block
# never runs; attach reads it.
if TYPE_CHECKING:
    from landvar.exceedance import fit_exceedance_exponent
    from landvar.variational.claims import REGISTRY, evaluate, render_markdown
    from landvar.variational.diagnose import diagnose_network, diagnose_steady_state
    from landvar.variational.dual import d8_receivers, dual_test, network_energy
    from landvar.variational.identities import continuum_identities, grid_identities
    from landvar.variational.invariance import invariance_statistics, mean_elevation_statistics
    from landvar.variational.k0 import k0_functionals, solve_poisson
    from landvar.variational.second_variation import second_variation_fd, smooth_mode_spectrum
    from landvar.variational.similarity import compare_area_distributions

__getattr__, __dir__, __all__ = attach(__name__, __file__)
