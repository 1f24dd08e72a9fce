"""The Design: every parameter of one or of N designs, as arrays, in SI units.

The reference simulator takes one row, the vectorised simulator N rows of the same type,
so that their outputs compare with a one-liner. Built from a validated config by
``vibroopt.config`` (whose parameter registry names each field's config key and unit);
inside the package the values are trusted.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from ..physics.drag import DragCurve
from ..physics.motion import hull_inertia, total_mass
from .isolated_design import Isolator, concat_isolators

#: where the simulators can evaluate a Design field (SI): (low, high, low_strict, high_strict),
#: None where open. The config's schema is at least as strict (its bounds are the validated
#: ranges; tests/test_config.py checks every registry entry against this table).
DOMAIN = {
    "vessel_mass": (0.0, None, False, False),
    "rotor_mass": (0.0, None, True, False),
    "radius": (0.0, None, False, False),
    "eccentricity": (0.0, 1.0, False, True),
    "speed": (0.0, None, True, False),
    "n_split": (0.0, None, True, False),
    "ramp_up": (0.0, None, True, False),
    "steady": (0.0, None, False, False),
    "ramp_down": (0.0, None, True, False),
    "window_start": (0.0, None, False, False),
}


def in_domain(name: str, values) -> np.ndarray:
    """Whether each value of Design field ``name`` lies in its ``DOMAIN`` (NaN: False)."""
    low, high, low_strict, high_strict = DOMAIN[name]
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(v)
    with np.errstate(invalid="ignore"):
        if low is not None:
            ok &= (v > low) if low_strict else (v >= low)
        if high is not None:
            ok &= (v < high) if high_strict else (v <= high)
    return ok


@dataclass(frozen=True)
class Design:
    """N designs. Numeric fields are float arrays of shape (N,), angles in rad, speeds in rad/s.

    ``ramp_shape`` is an array of "linear"/"cosine" of shape (N,); ``drag`` holds one curve
    shared by all designs or N curves on a shared grid; ``isolator`` the mounts of the drive
    (``isolated_design.Isolator``, N rows) or None for the rigid model.

    ``drag_from_mass``, when given, makes the drag follow each design's vessel mass:
    ``drag_from_mass(vessel_mass, drag) -> DragCurve`` (one curve when all masses are
    equal, else N rows) is applied on construction, so ``replace(vessel_mass=...)`` and
    ``take`` keep the curves right (``config.hull.ForwardByMass``: the forward branch of a
    resistance method whose displacement is the vessel mass). It must be idempotent.
    """

    vessel_mass: np.ndarray
    rotor_mass: np.ndarray
    radius: np.ndarray
    eccentricity: np.ndarray
    gear_phase: np.ndarray
    speed: np.ndarray
    drag: DragCurve
    added_mass_coeff: np.ndarray = field(default=0.0)
    phase_delta: np.ndarray = field(default=0.0)
    n_split: np.ndarray = field(default=20.0)
    ramp_up: np.ndarray = field(default=10.0)
    steady: np.ndarray = field(default=20.0)
    ramp_down: np.ndarray = field(default=10.0)
    ramp_shape: np.ndarray = field(default="linear")
    window_start: np.ndarray = field(default=np.nan)
    window_end: np.ndarray = field(default=np.nan)
    dynamic_load_rating: np.ndarray = field(default=540e3)
    static_load_rating: np.ndarray = field(default=600e3)
    limiting_speed: np.ndarray = field(default=3200.0 * 2.0 * np.pi / 60.0)
    bearing_life_exponent: np.ndarray = field(default=10.0 / 3.0)  # ISO 281 p: 10/3 roller, 3 ball
    isolator: Optional[Isolator] = None
    drag_from_mass: Optional[Callable] = field(default=None, compare=False)

    def __post_init__(self):
        n = max(np.size(getattr(self, f)) for f in NUMERIC_FIELDS + ("ramp_shape",))
        n = n if self.isolator is None else max(n, self.isolator.n)
        if self.drag_from_mass is not None:
            mass = np.broadcast_to(np.asarray(self.vessel_mass, dtype=float), (n,))
            object.__setattr__(self, "drag", self.drag_from_mass(mass, self.drag))
        if self.drag.n_curves not in (1, n):
            if n == 1:
                n = self.drag.n_curves
            else:
                raise ValueError(f"drag has {self.drag.n_curves} curves for {n} designs")
        for f in NUMERIC_FIELDS:
            a = np.broadcast_to(np.asarray(getattr(self, f), dtype=float), (n,)).copy()
            object.__setattr__(self, f, a)
        shape = np.broadcast_to(np.asarray(self.ramp_shape, dtype=object), (n,)).copy()
        object.__setattr__(self, "ramp_shape", shape)
        if self.isolator is not None:
            object.__setattr__(self, "isolator", self.isolator.broadcast(n))
        # default window: five whole periods from the middle of the hold (paper: 20.0-20.1 s)
        period = 2.0 * np.pi / self.speed
        mid = self.ramp_up + 0.5 * self.steady
        start = np.where(np.isnan(self.window_start), mid, self.window_start)
        end = np.where(np.isnan(self.window_end), start + 5.0 * period, self.window_end)
        object.__setattr__(self, "window_start", start)
        object.__setattr__(self, "window_end", end)

    # derived quantities ------------------------------------------------------------------
    @property
    def n(self):
        return self.vessel_mass.size

    def __len__(self):
        return self.n

    @property
    def total_mass(self):
        return total_mass(self.rotor_mass, self.vessel_mass)

    @property
    def hull_inertia(self):
        return hull_inertia(self.rotor_mass, self.vessel_mass, self.added_mass_coeff)

    @property
    def mass_ratio(self):
        """m_A / m [-]."""
        return self.vessel_mass / self.rotor_mass

    @property
    def period(self):
        """Steady crank period T = 2 pi / omega_m [s]."""
        return 2.0 * np.pi / self.speed

    @property
    def duration(self):
        return self.ramp_up + self.steady + self.ramp_down

    # selection ---------------------------------------------------------------------------
    def take(self, index):
        """Designs ``index`` (integer array or slice) as a new Design."""
        idx = np.arange(self.n)[index]
        kw = {f: getattr(self, f)[idx] for f in NUMERIC_FIELDS}
        kw["ramp_shape"] = self.ramp_shape[idx]
        kw["drag"] = self.drag if self.drag.n_curves == 1 else self.drag.take(idx)
        kw["isolator"] = None if self.isolator is None else self.isolator.take(idx)
        kw["drag_from_mass"] = self.drag_from_mass
        return Design(**kw)

    def row(self, i):
        """Design i alone (N = 1)."""
        return self.take([i])

    def replace(self, **changes):
        """A copy with some fields replaced (arrays broadcast to N); ``isolator.<field>`` keys
        replace fields of the isolator (``isolated_design.Isolator.replace``)."""
        mount = {k.split(".", 1)[1]: changes.pop(k) for k in list(changes) if k.startswith("isolator.")}
        if mount:
            if self.isolator is None:
                raise ValueError(f"{', '.join(mount)}: the design has no isolator")
            changes["isolator"] = changes.get("isolator", self.isolator).replace(**mount)
        return dataclasses.replace(self, **changes)

    def scalars(self):
        """Design 0's numeric fields as Python floats (for the reference integrator)."""
        out = {f: float(getattr(self, f)[0]) for f in NUMERIC_FIELDS}
        out["ramp_shape"] = str(self.ramp_shape[0])
        return out



#: the numeric (per-design array) fields of a Design
NUMERIC_FIELDS = tuple(f.name for f in dataclasses.fields(Design)
                       if f.name not in ("drag", "ramp_shape", "isolator", "drag_from_mass"))


def concat_designs(designs):
    """One Design holding the rows of several, in order.

    Their drag curves must share one velocity grid (a single curve is repeated for each of
    its design's rows); group designs by grid first where they do not.
    """
    designs = list(designs)
    kw = {f: np.concatenate([getattr(d, f) for d in designs]) for f in NUMERIC_FIELDS}
    kw["ramp_shape"] = np.concatenate([d.ramp_shape for d in designs])
    grid = designs[0].drag.velocity
    forces = []
    for d in designs:
        if not np.array_equal(d.drag.velocity, grid):
            raise ValueError("designs with drag curves on different velocity grids cannot be concatenated")
        forces.append(np.broadcast_to(d.drag.force, (d.n, grid.size)))
    sources = "; ".join(dict.fromkeys(d.drag.source for d in designs))
    kw["drag"] = DragCurve(grid, np.vstack(forces), source=sources, validate=False)
    kw["isolator"] = concat_isolators([d.isolator for d in designs])
    hooks = {id(d.drag_from_mass): d.drag_from_mass for d in designs}
    kw["drag_from_mass"] = next(iter(hooks.values())) if len(hooks) == 1 else None  # rows already follow
    return Design(**kw)
