"""Parameters of an optimal-channel-network run, validated on construction."""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Mapping
from dataclasses import dataclass

from landvar.grid import check_integer, check_real

#: Largest lattice accepted: node indices and areas must fit the 32-bit random draws.
MAX_NODES = 2**31 - 1
#: Default proposal cap: effectively none (a greedy run always stops by patience).
DEFAULT_MAX_PROPOSALS = 10**12

SENSES = ("min", "max")
INITIALS = ("pyramid", "random")
SCHEDULES = ("none", "geometric")


def _integer(name: str, value: object, minimum: int) -> int:
    out = check_integer(value, name)
    if out < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return out


def _choice(name: str, value: object, allowed: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}; got {value!r}")
    return value


@dataclass(frozen=True)
class OCNParams:
    """Parameters of :func:`landvar.ocn.optimise`.

    Parameters
    ----------
    nx, ny : int
        Lattice size in nodes (>= 3 each). Perimeter nodes are outlets; the ``(nx-2)(ny-2)``
        interior nodes are movable.
    gamma : float
        Exponent of ``J = sum_i A_i**gamma`` (``gamma = 1 - m`` of the LEM).
    sense : {"min", "max"}
        Minimise or maximise ``J``. Explicit on purpose: the paper's point is that ``gamma < 0``
        should be *maximised* (Fig. 5b), while Fig. 3c *minimises* with ``gamma < 0``.
    seed : int
        Seed (>= 0) of the numpy Generator that draws the initial network and seeds the move
        generator; the same parameters give the bit-identical network.
    patience : int
        Stop after this many consecutive proposals without a strict improvement of ``J``
        (default 1000, the paper's rule). Every proposal counts, including those rejected for
        crossing or looping, as in the authors' code.
    initial : {"pyramid", "random"}
        ``"pyramid"``: D8 steepest descent on a pyramid (height = D8 distance to the perimeter)
        plus Gaussian noise of 0.5 ring steps, depressions filled (Priority-Flood + epsilon);
        ``"random"``: a random spanning forest grown from the perimeter.
    link_length : bool
        Off (default, the paper): ``J = sum over all nodes A**gamma``, outlets included.
        On: ``J = sum_i F_i A_i**gamma`` with ``F_i`` the length of node i's outgoing link in
        lattice units (1 cardinal, sqrt 2 diagonal, 0 at outlets, which have no link) -- the
        D = 0 grid analogue of the mean elevation (science notes §4).
    schedule : {"none", "geometric"}
        ``"none"`` (default): greedy, accept strict improvements only. ``"geometric"``:
        simulated annealing with Metropolis acceptance at temperature
        ``T = t0 * cooling**k`` during the k-th sweep (one sweep = one proposal per interior
        node on average, i.e. ``(nx-2)(ny-2)`` proposals).
    t0 : float
        Initial temperature in units of J (> 0 with ``schedule="geometric"``; ignored otherwise).
    cooling : float
        Temperature factor per sweep, in (0, 1) with ``schedule="geometric"``; ignored otherwise.
    max_proposals : int
        Hard cap on the number of proposals (default 1e12, i.e. none in practice).
    """

    nx: int
    ny: int
    gamma: float
    sense: str
    seed: int = 0
    patience: int = 1000
    initial: str = "pyramid"
    link_length: bool = False
    schedule: str = "none"
    t0: float = 0.0
    cooling: float = 1.0
    max_proposals: int = DEFAULT_MAX_PROPOSALS

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "nx", _integer("nx", self.nx, 3))
        put(self, "ny", _integer("ny", self.ny, 3))
        if self.nx * self.ny > MAX_NODES:
            raise ValueError(f"nx * ny must be at most {MAX_NODES} nodes, got {self.nx * self.ny}")
        put(self, "gamma", check_real(self.gamma, "gamma"))
        put(self, "sense", _choice("sense", self.sense, SENSES))
        put(self, "seed", _integer("seed", self.seed, 0))
        put(self, "patience", _integer("patience", self.patience, 1))
        put(self, "initial", _choice("initial", self.initial, INITIALS))
        link = self.link_length
        if isinstance(link, numbers.Integral) and not isinstance(link, bool) and link in (0, 1):
            link = bool(link)  # netCDF stores booleans as 0/1
        if not isinstance(link, bool):
            raise ValueError(f"link_length must be True or False, got {self.link_length!r}")
        put(self, "link_length", link)
        schedule = "none" if self.schedule is None else self.schedule
        put(self, "schedule", _choice("schedule", schedule, SCHEDULES))
        put(self, "t0", check_real(self.t0, "t0"))
        put(self, "cooling", check_real(self.cooling, "cooling"))
        if self.schedule == "geometric":
            if self.t0 <= 0.0:
                raise ValueError(f"t0 must be > 0 with schedule='geometric', got {self.t0}")
            if not 0.0 < self.cooling < 1.0:
                raise ValueError(
                    f"cooling must be in (0, 1) with schedule='geometric', got {self.cooling}"
                )
        elif self.t0 < 0.0:
            raise ValueError(f"t0 must be >= 0, got {self.t0}")
        put(self, "max_proposals", _integer("max_proposals", self.max_proposals, 1))

    def to_dict(self) -> dict[str, object]:
        """Plain dict of the fields (what :func:`landvar.io.attach_parameters` stores)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> OCNParams:
        """Build from a mapping such as :func:`landvar.io.read_parameters` returns.

        Unknown keys are an error (a misspelt option must not be silently ignored); missing
        optional keys take their defaults.
        """
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise ValueError(f"unknown OCN parameter(s): {', '.join(unknown)}")
        missing = [n for n in ("nx", "ny", "gamma", "sense") if n not in values]
        if missing:
            raise ValueError(f"missing OCN parameter(s): {', '.join(missing)}")
        return cls(**dict(values))  # type: ignore[arg-type]

    @property
    def n_interior(self) -> int:
        """Number of movable (interior) nodes."""
        return (self.nx - 2) * (self.ny - 2)
