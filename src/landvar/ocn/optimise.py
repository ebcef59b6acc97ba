"""Driver of the OCN optimiser: state set-up, chunked kernel runs, stopping rules, result.

The work is done by :func:`landvar.ocn._kernels.run_chunk`; this module validates parameters,
draws the initial network and the move-generator seed from one ``numpy.random.Generator``
(so the same parameters always give the bit-identical network, whatever the chunk size), calls
the kernel in chunks so that a progress callback can report, and packages the result.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from landvar import graph, io
from landvar.ocn import _kernels, stats
from landvar.ocn.initial import initial_network, xoshiro_state
from landvar.ocn.params import OCNParams

#: Proposals per kernel call between progress reports (does not change results).
CHUNK = 1 << 20
#: Capacity of the energy-trace buffer (the trace keeps between half and all of it).
TRACE_CAPACITY = 4096
#: Lattice spacing used when an OCN is written as a field: the paper's 1 m grid.
DX = 1.0

STOP_REASONS = {_kernels.STOP_PATIENCE: "patience", _kernels.STOP_CAP: "max_proposals"}

ProgressCallback = Callable[..., None]


# --------------------------------------------------------------------------- result


@dataclass(frozen=True, eq=False)
class OCNResult:
    """Outcome of :func:`optimise`.

    Attributes
    ----------
    params : OCNParams
    receivers : int64 array (N,)
        Flat index of each node's receiver, -1 at outlets (the perimeter).
    area : int64 array (N,)
        Drainage area in nodes, own node included (outlets hold their basin's total).
    energy : float
        Final ``J``, recomputed from scratch (not the running sum).
    initial_energy : float
        ``J`` of the initial network.
    trace_proposals, trace_energy, trace_accepted : arrays
        Energy trace: the running (incremental) ``J`` and the accepted-move count after
        ``trace_proposals[k]`` proposals. Samples are evenly spaced in proposal count (stride
        doubling whenever 4096 samples are reached, so 2049-4096 samples span any run), plus
        the initial state (0 proposals) and the final state.
    proposals, accepted, evaluated, rejected_crossing, rejected_loop, improved : int
        Proposals made; moves accepted; valid proposals evaluated; proposals rejected for a
        crossing diagonal or a loop; accepted strict improvements (= accepted when greedy).
    stop_reason : str
        ``"patience"`` (``params.patience`` consecutive proposals without strict improvement)
        or ``"max_proposals"``.
    """

    params: OCNParams
    receivers: NDArray[np.int64]
    area: NDArray[np.int64]
    energy: float
    initial_energy: float
    trace_proposals: NDArray[np.int64]
    trace_energy: NDArray[np.float64]
    trace_accepted: NDArray[np.int64]
    proposals: int
    accepted: int
    evaluated: int
    rejected_crossing: int
    rejected_loop: int
    improved: int
    stop_reason: str
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``."""
        return (self.params.ny, self.params.nx)

    @property
    def specific_catchment_area(self) -> NDArray[np.float64]:
        """``a = A dx^2 / dx = A dx`` [m] with dx = 1 m, shape ``(ny, nx)``.

        Comparable with the LEM's D-infinity ``a`` on the paper's 1 m grid. Unlike the LEM,
        whose outlets have no cell area, every OCN node counts itself, outlets included.
        """
        return (self.area * DX).astype(np.float64).reshape(self.shape)

    @property
    def path_lengths(self) -> NDArray[np.int64]:
        """D8 links from each node to its outlet, flat."""
        if "path" not in self._cache:
            self._cache["path"] = stats.path_lengths(self.receivers)
        return self._cache["path"]

    def path_length_ratio(self) -> float:
        """Mean path length over mean distance to the perimeter (interior nodes; 1 = shortest)."""
        return stats.path_length_ratio(self.receivers, self.params.nx, self.params.ny)

    def exceedance_fit(self) -> stats.ExceedanceFit:
        """Exponent of ``P(a >= x)`` over interior nodes, by the fixed procedure of :mod:`stats`."""
        inner = stats.interior_mask(self.params.nx, self.params.ny)
        lo, hi = stats.default_fit_range(self.params.nx, self.params.ny, DX)
        return stats.fit_exceedance_exponent(self.area[inner] * DX, lo, hi, unit=DX)

    def to_dataset(self, config_sha256: str | None = None) -> xr.Dataset:
        """The result as an xarray Dataset with dims ``("y", "x")`` and parameters attached.

        Coordinates are node positions in metres on the paper's 1 m grid (``x = col``,
        ``y = row``); the flat index of node ``(row, col)`` is ``row * nx + col``.
        """
        ny, nx = self.shape
        shape = self.shape
        ds = xr.Dataset(
            {
                "ocn_receiver": (("y", "x"), self.receivers.reshape(shape)),
                "ocn_area": (("y", "x"), self.area.reshape(shape)),
                "ocn_specific_catchment_area": (("y", "x"), self.specific_catchment_area),
                "ocn_path_length": (("y", "x"), self.path_lengths.reshape(shape)),
                "ocn_energy": ((), np.float64(self.energy)),
                "ocn_initial_energy": ((), np.float64(self.initial_energy)),
                "ocn_proposals": ((), np.int64(self.proposals)),
                "ocn_accepted": ((), np.int64(self.accepted)),
                "ocn_evaluated": ((), np.int64(self.evaluated)),
                "ocn_rejected_crossing": ((), np.int64(self.rejected_crossing)),
                "ocn_rejected_loop": ((), np.int64(self.rejected_loop)),
                "ocn_improved": ((), np.int64(self.improved)),
                "ocn_trace_proposals": (("ocn_trace",), self.trace_proposals),
                "ocn_trace_energy": (("ocn_trace",), self.trace_energy),
                "ocn_trace_accepted": (("ocn_trace",), self.trace_accepted),
            },
            coords={"x": np.arange(nx) * DX, "y": np.arange(ny) * DX},
            attrs={
                "title": "optimal channel network",
                "stop_reason": self.stop_reason,
                "dx": DX,
                "energy_definition": (
                    "J = sum over all nodes of F_i * A_i^gamma, A in nodes with own node "
                    "included, outlets included; F_i = 1 (link_length off) or the outgoing "
                    "link length 1 / sqrt(2), 0 at outlets (link_length on)"
                ),
            },
        )
        ds = io.attach_parameters(ds, self.params.to_dict(), config_sha256=config_sha256)
        ds.attrs["landvar_kind"] = "ocn"
        return ds

    @classmethod
    def from_dataset(cls, ds: xr.Dataset) -> OCNResult:
        """Rebuild a result from :meth:`to_dataset` output (e.g. after a file round trip)."""
        params = OCNParams.from_mapping(io.read_parameters(ds))

        def scalar(name: str) -> int:
            return int(ds[name].values)

        return cls(
            params=params,
            receivers=np.asarray(ds["ocn_receiver"].values, dtype=np.int64).ravel(),
            area=np.asarray(ds["ocn_area"].values, dtype=np.int64).ravel(),
            energy=float(ds["ocn_energy"].values),
            initial_energy=float(ds["ocn_initial_energy"].values),
            trace_proposals=np.asarray(ds["ocn_trace_proposals"].values, dtype=np.int64),
            trace_energy=np.asarray(ds["ocn_trace_energy"].values, dtype=np.float64),
            trace_accepted=np.asarray(ds["ocn_trace_accepted"].values, dtype=np.int64),
            proposals=scalar("ocn_proposals"),
            accepted=scalar("ocn_accepted"),
            evaluated=scalar("ocn_evaluated"),
            rejected_crossing=scalar("ocn_rejected_crossing"),
            rejected_loop=scalar("ocn_rejected_loop"),
            improved=scalar("ocn_improved"),
            stop_reason=str(ds.attrs["stop_reason"]),
        )


# --------------------------------------------------------------------------- engine


class Engine:
    """Mutable optimiser state around the numba kernels (used by :func:`optimise` and tests).

    Parameters
    ----------
    params : OCNParams
    receivers : int64 array (N,), optional
        Start from this network instead of ``params.initial`` (tests); it is copied.
    mode : int, optional
        Kernel acceptance mode; defaults to greedy or Metropolis per ``params.schedule``.
        ``_kernels.MODE_ANY_VALID`` accepts every valid move (test hook).
    """

    def __init__(
        self,
        params: OCNParams,
        receivers: NDArray[np.int64] | None = None,
        mode: int | None = None,
    ) -> None:
        if not isinstance(params, OCNParams):
            raise ValueError(f"params must be an OCNParams, got {type(params).__name__}")
        self.params = params
        nx, ny, n = params.nx, params.ny, params.nx * params.ny
        rng = np.random.default_rng(params.seed)
        if receivers is None:
            rec = initial_network(params.initial, ny, nx, rng)
        else:
            rec = np.array(receivers, dtype=np.int64, copy=True).ravel()
            defects = stats.network_defects(rec, nx, ny)
            if any(defects.values()):
                raise ValueError(f"receivers is not a valid network: {defects}")
        self.rng_state = xoshiro_state(rng)
        self.receivers = rec
        self.area = stats.areas(rec)
        if params.link_length:
            self.weight = graph.link_weights(rec, nx)
        else:
            self.weight = np.ones(n)
        with np.errstate(divide="ignore"):
            self.powtab = np.arange(n + 1, dtype=np.float64) ** params.gamma
        self.powtab[0] = 0.0  # area 0 never occurs; keep the table finite for gamma < 0
        self.interior = np.flatnonzero(stats.interior_mask(nx, ny)).astype(np.int64)
        self.sign = 1.0 if params.sense == "min" else -1.0
        if mode is None:
            mode = _kernels.MODE_GREEDY if params.schedule == "none" else _kernels.MODE_METROPOLIS
        self.mode = int(mode)
        self.counters = np.zeros(_kernels.N_COUNTERS, dtype=np.int64)
        self.energy_box = np.array([self.full_energy()])
        self.initial_energy = float(self.energy_box[0])
        self.paths = np.zeros((3, n), dtype=np.int64)
        self.trace_p = np.zeros(TRACE_CAPACITY, dtype=np.int64)
        self.trace_e = np.zeros(TRACE_CAPACITY)
        self.trace_a = np.zeros(TRACE_CAPACITY, dtype=np.int64)
        self.trace_p[0], self.trace_e[0] = 0, self.initial_energy
        self.trace_state = np.array([1, 1], dtype=np.int64)  # one sample, stride 1
        self.last = np.zeros(5)
        self.code = _kernels.RUNNING

    @property
    def weighted(self) -> bool:
        return self.params.link_length

    def full_energy(self) -> float:
        """``J`` recomputed from the current areas."""
        return float(_kernels.total_energy(self.area, self.weight, self.powtab))

    @property
    def energy(self) -> float:
        """Running (incrementally updated) ``J``."""
        return float(self.energy_box[0])

    def counter(self, index: int) -> int:
        return int(self.counters[index])

    def run(self, chunk: int) -> int:
        """Up to ``chunk`` proposals; returns the kernel stop code (0 while not stopped)."""
        p = self.params
        self.code = int(
            _kernels.run_chunk(
                self.receivers,
                self.area,
                self.weight,
                self.powtab,
                self.interior,
                p.nx,
                self.sign,
                self.weighted,
                self.mode,
                p.t0,
                p.cooling,
                max(p.n_interior, 1),
                self.rng_state,
                self.counters,
                self.energy_box,
                p.patience,
                p.max_proposals,
                int(chunk),
                self.paths,
                self.trace_p,
                self.trace_e,
                self.trace_a,
                self.trace_state,
                self.last,
            )
        )
        return self.code

    def evaluate_move(self, i: int, j: int, apply: bool = False) -> tuple[int, float, float]:
        """Status, dJ and rounding tolerance of the move ``i -> j`` (applied if ``apply``)."""
        status, dj, tol = _kernels.evaluate_move(
            int(i),
            int(j),
            bool(apply),
            self.receivers,
            self.area,
            self.weight,
            self.powtab,
            self.params.nx,
            self.params.ny,
            self.weighted,
            self.counters,
            self.paths,
        )
        if status == _kernels.VALID and apply:
            self.energy_box[0] += dj
        return int(status), float(dj), float(tol)

    def trace(self) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.int64]]:
        """Trace samples so far plus the current state if it is not the last sample."""
        n = int(self.trace_state[0])
        tp, te, ta = self.trace_p[:n].copy(), self.trace_e[:n].copy(), self.trace_a[:n].copy()
        now = self.counter(_kernels.C_PROPOSALS)
        if tp[-1] != now:
            tp = np.append(tp, now)
            te = np.append(te, self.energy)
            ta = np.append(ta, self.counter(_kernels.C_ACCEPTED))
        return tp, te, ta

    def result(self) -> OCNResult:
        tp, te, ta = self.trace()
        c = self.counter
        return OCNResult(
            params=self.params,
            receivers=self.receivers.copy(),
            area=self.area.copy(),
            energy=self.full_energy(),
            initial_energy=self.initial_energy,
            trace_proposals=tp,
            trace_energy=te,
            trace_accepted=ta,
            proposals=c(_kernels.C_PROPOSALS),
            accepted=c(_kernels.C_ACCEPTED),
            evaluated=c(_kernels.C_EVALUATED),
            rejected_crossing=c(_kernels.C_CROSSING),
            rejected_loop=c(_kernels.C_LOOP),
            improved=c(_kernels.C_IMPROVED),
            stop_reason=STOP_REASONS.get(self.code, "running"),
        )


def optimise(
    params: OCNParams, progress: ProgressCallback | None = None, chunk: int = CHUNK
) -> OCNResult:
    """Optimise an OCN: greedy (or annealed) minimisation or maximisation of ``J``.

    Parameters
    ----------
    params : OCNParams
        Lattice, exponent, sense, seed, stopping rule, initial network, schedule.
    progress : callable, optional
        Called after every ``chunk`` proposals and once at the end as
        ``progress(proposals=..., accepted=..., energy=..., stall=..., final=bool)``;
        :meth:`landvar.progress.Progress.update` fits.
    chunk : int
        Proposals per kernel call (only affects how often ``progress`` is called).

    Returns
    -------
    OCNResult

    Raises
    ------
    ValueError
        If ``params`` is not an :class:`OCNParams` or ``chunk`` is not a positive integer.
    """
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise ValueError(f"chunk must be a positive integer, got {chunk!r}")
    engine = Engine(params)
    while engine.run(chunk) == _kernels.RUNNING:
        if progress is not None:
            _report(progress, engine, final=False)
    if progress is not None:
        _report(progress, engine, final=True)
    result = engine.result()
    drift = abs(result.energy - engine.energy)
    if not drift <= 1e-6 * max(abs(result.energy), 1.0) or not math.isfinite(result.energy):
        # the tests bound the drift far more tightly; this only guards against a corrupt state
        raise RuntimeError(f"incremental energy drifted by {drift}; please report this")
    return result


def _report(progress: ProgressCallback, engine: Engine, final: bool) -> None:
    progress(
        proposals=engine.counter(_kernels.C_PROPOSALS),
        accepted=engine.counter(_kernels.C_ACCEPTED),
        energy=engine.energy,
        stall=engine.counter(_kernels.C_STALL),
        final=final,
    )
