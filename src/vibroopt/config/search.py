"""The ``search:`` and ``algorithm:`` sections: what is free, what is optimised, how.

The checks that need the design sections too run in ``check_against_design``, which
``Config`` calls once after both are validated.
"""
from __future__ import annotations

from typing import Annotated, Literal, Optional

from pydantic import Field, StrictBool, model_validator

from ..physics.metrics import METRIC_NAMES, STATE_METRICS, WARNINGS
from .base import Fraction, NonNegative, Number, Positive, PositiveInt, Section
from .base import fail as _base_fail
from .parameters import FREEABLE


def _isolator_metrics() -> tuple:
    """The isolated drive's own metrics (imported when a metric is not a rigid one: the
    isolated reference pulls in scipy's integrators)."""
    from ..simulate.isolated_reference import ISOLATOR_METRICS

    return ISOLATOR_METRICS

G0 = 9.80665  # m/s^2, standard gravity (hull acceleration limits are given in g)

#: metrics that need the transient run (the window of the full drive profile)
TRANSIENT_METRICS = frozenset(("distance_m",) + STATE_METRICS)


def _fail(key, problem, kind="search"):
    return _base_fail(key, problem, kind)


# ---------------------------------------------------------------------------------------
# variables


class Bounds(Section):
    """A free parameter between ``low`` and ``high`` (config units)."""

    low: Number
    high: Number

    @model_validator(mode="after")
    def _ordered(self):
        if not self.low < self.high:
            raise _fail("high", f"must be > low = {self.low:g}, got {self.high:g}")
        return self


class KnotBounds(Section):
    """A backward-drag multiplier m(|v|) through knots, non-increasing with |v|.

    One multiplier per knot speed, each in [low, high]; between knots m is linear in |v|,
    beyond the ends constant. The decision variables encode m monotone (see
    ``search.variables``), so every point of the box is a valid curve.
    """

    speeds_m_s: list[Positive] = Field(min_length=1, max_length=10)
    low: Positive
    high: Positive

    @model_validator(mode="after")
    def _check(self):
        s = self.speeds_m_s
        for i in range(1, len(s)):
            if not s[i] > s[i - 1]:
                raise _fail(f"speeds_m_s[{i}]", f"knot speeds must increase, got {s[i]:g} after {s[i - 1]:g}")
        if not self.low < self.high:
            raise _fail("high", f"must be > low = {self.low:g}, got {self.high:g}")
        return self


def _bounds(alias):
    return Field(default=None, alias=alias)


def check_bounds(key: str, b: Bounds, kind: str = "search") -> None:
    """Both ends of a parameter's search bounds inside the parameter's own range."""
    for end in ("low", "high"):
        problem = FREEABLE[key].problem(getattr(b, end))
        if problem:
            raise _fail(f"{key}.{end}", problem, kind=kind)


class Variables(Section):
    """Which parameters are free, and their bounds. Keys are the config's dotted names.

    ``mass_ratio`` is m_A/m: the vessel mass is the ratio times the rotor mass (give it
    or ``vessel.mass``, not both). ``rotor.n_split`` is rounded to the nearest integer.
    ``drag.backward_multiplier`` (one constant) or ``drag.backward_knots`` (a multiplier
    per knot speed) make the backward branch of the drag curve free, see
    ``search.backward_drag``.
    """

    mass_ratio: Optional[Bounds] = _bounds("mass_ratio")
    vessel_mass: Optional[Bounds] = _bounds("vessel.mass")
    added_mass_coeff: Optional[Bounds] = _bounds("vessel.added_mass_coeff")
    rotor_mass: Optional[Bounds] = _bounds("rotor.mass")
    radius: Optional[Bounds] = _bounds("rotor.radius")
    phase_delta: Optional[Bounds] = _bounds("rotor.phase_delta")
    n_split: Optional[Bounds] = _bounds("rotor.n_split")
    eccentricity: Optional[Bounds] = _bounds("gear.eccentricity")
    gear_phase: Optional[Bounds] = _bounds("gear.phase")
    speed: Optional[Bounds] = _bounds("drive.speed_rpm")
    isolator_stiffness: Optional[Bounds] = _bounds("isolator.stiffness_N_m")  # log scale
    isolator_damping: Optional[Bounds] = _bounds("isolator.damping_N_s_m")  # log scale
    isolator_device_mass: Optional[Bounds] = _bounds("isolator.device_mass_kg")
    backward_multiplier: Optional[Bounds] = _bounds("drag.backward_multiplier")
    backward_knots: Optional[KnotBounds] = Field(default=None, alias="drag.backward_knots")

    @model_validator(mode="after")
    def _check(self):
        free = self.free()
        if not free and self.backward_knots is None:
            raise _fail("", "no free variable: give at least one (e.g. gear.eccentricity: {low: 0, high: 0.6})",
                        kind="search_empty")
        if self.mass_ratio is not None and self.vessel_mass is not None:
            raise _fail("vessel.mass", "give mass_ratio or vessel.mass, not both")
        if self.backward_multiplier is not None and self.backward_knots is not None:
            raise _fail("drag.backward_knots", "give drag.backward_multiplier or drag.backward_knots, not both")
        for name, b in free.items():
            check_bounds(self.key(name), b)
            if FREEABLE[self.key(name)].log and not b.low > 0:
                raise _fail(f"{self.key(name)}.low", f"must be > 0 (searched on a log scale), got {b.low:g}")
        if self.n_split is not None and round(self.n_split.high) < max(1, round(self.n_split.low)):
            raise _fail("rotor.n_split", "the bounds contain no integer")
        return self

    def free(self) -> dict:
        """{field: Bounds} of the free scalar variables, in declaration order."""
        return {name: getattr(self, name) for name in _SCALAR_VARIABLES if getattr(self, name) is not None}

    @classmethod
    def key(cls, name: str) -> str:
        """The config key (registry key) of a variable field."""
        return cls.model_fields[name].alias

    @property
    def backward(self) -> Optional[str]:
        """``constant``, ``knots`` or None: how the backward branch is searched."""
        if self.backward_multiplier is not None:
            return "constant"
        if self.backward_knots is not None:
            return "knots"
        return None


#: the scalar variable fields, in declaration order
_SCALAR_VARIABLES = tuple(name for name, f in Variables.model_fields.items() if f.annotation == Optional[Bounds])


# ---------------------------------------------------------------------------------------
# backward drag


class CapConfig(Section):
    """The physical cap on the backward drag: |F(v)| <= 1/2 rho C_D A v^2 (+ hull resistance).

    Defaults (docs/optimisation.md gives the reasoning): A = the hull's immersed midship
    area A_X = 1.364 m^2 of the shipped tables (data/README.md); C_D = 1.42, a hollow
    hemisphere open to the flow, the largest drag coefficient of a three-dimensional bluff
    body in Hoerner (1965), i.e. the most a stern of any shape can make; sea water at
    15 degC, rho = 1025.9 kg/m^3 (ITTC 2011, as the tables). ``add_forward_resistance``
    adds the hull's resistance at the same speed ahead (friction and waves, from the
    forward branch), which a stern-first hull has on top of its stern's pressure drag.
    """

    drag_coefficient: Positive = 1.42
    area_m2: Positive = 1.364
    density_kg_m3: Positive = 1025.9
    add_forward_resistance: StrictBool = True


class BackwardDragConfig(Section):
    """How the searched backward branch is built.

    ``base``: what the multiplier multiplies: ``mirrored_forward`` (the forward branch of
    ``drag:`` mirrored, F(v) = -F(|v|)) or ``table_backward`` (the table's own backward
    branch). The curves are tabulated on a shared grid: the table's forward points and its
    backward range every ``grid_step_m_s`` (plus the knot speeds).
    """

    base: Literal["mirrored_forward", "table_backward"] = "mirrored_forward"
    grid_step_m_s: Annotated[float, Field(strict=True, gt=0, le=2)] = 0.25
    cap: CapConfig = CapConfig()


# ---------------------------------------------------------------------------------------
# objectives, constraints, decision


class Objective(Section):
    """A metric of docs/model.md (window or ``steady_``), or of docs/isolator.md with an
    ``isolator:`` section (e.g. ``steady_eta_input``), and whether to maximise it."""

    metric: str
    sense: Literal["max", "min"]

    @model_validator(mode="after")
    def _known(self):
        if self.metric not in METRIC_NAMES and self.metric not in _isolator_metrics():
            raise _fail("metric", f"unknown metric {self.metric!r} (e.g. eta_paper, "
                                  f"steady_eta_effective, distance_m, power_mean_kW)")
        return self

    @property
    def needs_transient(self) -> bool:
        return self.metric in TRANSIENT_METRICS

    @property
    def needs_isolator(self) -> bool:
        return self.metric not in METRIC_NAMES and self.metric in _isolator_metrics()


class Constraints(Section):
    """Limits of the machine; each is off when absent or null (``false`` for the switch).

    - ``bearing_static_safety_min``: s_0 = C_0 / peak F_r >= this
    - ``bearing_life_min_h``: L10h >= this many hours
    - ``crank_speed_within_bearing_limit``: peak crank speed <= bearing.limiting_speed_rpm
    - ``hull_accel_peak_max_g``: peak |y''| in the steady state <= this many g
    - ``engine_power_max_kW``: the exact input power of the converged state, the mean of
      M_v theta' (steady_power_input_mean_kW) <= this; on isolators it carries the mount's
      losses, which P_mav leaves out; in the rigid model it is P_mav (equal over a period)
    - ``motor_torque_peak_max_Nm``: peak |M_m| on the driving gear <= this
    - ``time_outside_data_frac_max``: share of a steady period outside the drag table <= this
    - ``mount_force_peak_max_N``, ``stroke_amplitude_max_m``: the isolator's transmitted force
      and stroke in the steady state (needs an ``isolator:`` section)
    - ``forbid_warnings``: none of these codes of ``metrics.WARNINGS`` (e.g. static_overload)
    """

    bearing_static_safety_min: Optional[Positive] = None
    bearing_life_min_h: Optional[Positive] = None
    crank_speed_within_bearing_limit: StrictBool = False
    hull_accel_peak_max_g: Optional[Positive] = None
    engine_power_max_kW: Optional[Positive] = None
    motor_torque_peak_max_Nm: Optional[Positive] = None
    time_outside_data_frac_max: Optional[Fraction] = None
    mount_force_peak_max_N: Optional[Positive] = None  # isolator: peak |k x + c x'| <= this
    stroke_amplitude_max_m: Optional[Positive] = None  # isolator: half the peak-to-peak stroke <= this
    forbid_warnings: Optional[list[Literal[WARNINGS]]] = None

    def active(self) -> dict:
        """{name: limit} of the constraints that are on (the switch's limit is True)."""
        out = {}
        for name in type(self).model_fields:
            value = getattr(self, name)
            if value is not None and value is not False:
                out[name] = value
        return out


def constraint_text(name: str, limit) -> str:
    """A constraint as the summaries and figures state it: a switch (``True``, or the
    search's own ``simulation_ok``) by its name, a list of warning codes after a colon, a
    limit as ``name = value`` (4 significant digits)."""
    if isinstance(limit, bool) or name == "simulation_ok":
        return name
    if isinstance(limit, (list, tuple)):
        return f"{name}: {', '.join(map(str, limit)) or 'none'}"
    return f"{name} = {float(limit):.4g}"


class Decision(Section):
    """Which designs of the front are picked and re-simulated with the reference integrator.

    The knee (pymoo ``HighTradeoffPoints``) always; the ``PseudoWeights`` design when
    ``pseudo_weights`` (one weight >= 0 per objective, in the objectives' order) is
    given; the front's extreme of each objective when ``verify_extremes``. With
    ``verify: false`` the picks are reported with fast figures only (no reference runs).
    """

    pseudo_weights: Optional[list[NonNegative]] = None
    verify_extremes: StrictBool = True
    verify: StrictBool = True

    @model_validator(mode="after")
    def _weights(self):
        if self.pseudo_weights is not None and not sum(self.pseudo_weights) > 0:
            raise _fail("pseudo_weights", "at least one weight must be > 0")
        return self


class SearchConfig(Section):
    """The ``search:`` section: what is free, what is optimised, under which limits."""

    variables: Variables
    backward_drag: Optional[BackwardDragConfig] = None
    objectives: list[Objective] = Field(min_length=2)
    constraints: Constraints = Constraints()
    decision: Decision = Decision()
    compare_paper_table3: StrictBool = False

    @model_validator(mode="after")
    def _check(self):
        seen = {}
        for i, obj in enumerate(self.objectives):
            if obj.metric in seen:
                raise _fail(f"objectives[{i}].metric", f"{obj.metric!r} is already objective {seen[obj.metric]}")
            seen[obj.metric] = i
        w = self.decision.pseudo_weights
        if w is not None and len(w) != len(self.objectives):
            raise _fail("decision.pseudo_weights",
                        f"needs one weight per objective ({len(self.objectives)}), got {len(w)}")
        if self.backward_drag is not None and self.variables.backward is None:
            raise _fail("backward_drag", "given, but neither drag.backward_multiplier nor drag.backward_knots "
                                         "is a free variable in search.variables")
        return self

    @property
    def needs_transient(self) -> bool:
        """True when a metric of the full run is optimised (window metrics, distance_m)."""
        return any(o.needs_transient for o in self.objectives)

    @property
    def backward_config(self) -> BackwardDragConfig:
        return self.backward_drag if self.backward_drag is not None else BackwardDragConfig()


# ---------------------------------------------------------------------------------------
# algorithm

#: config name -> (module, class) of the pymoo algorithm
ALGORITHMS = {
    "nsga2": ("pymoo.algorithms.moo.nsga2", "NSGA2"),
    "nsga3": ("pymoo.algorithms.moo.nsga3", "NSGA3"),
    "unsga3": ("pymoo.algorithms.moo.unsga3", "UNSGA3"),
    "spea2": ("pymoo.algorithms.moo.spea2", "SPEA2"),
    "smsemoa": ("pymoo.algorithms.moo.sms", "SMSEMOA"),
}  # (AGE-MOEA needs numba, which is not a dependency)


class Termination(Section):
    """When to stop: at most ``n_gen`` generations and/or ``n_eval`` evaluations; with
    ``ftol`` also when the front moved less than ftol over ``period`` generations
    (pymoo's ``DefaultMultiObjectiveTermination``). Wall-clock limits are not offered:
    they would make a run depend on the machine."""

    n_gen: Optional[PositiveInt] = None
    n_eval: Optional[PositiveInt] = None
    ftol: Optional[Positive] = None
    period: PositiveInt = 10

    @model_validator(mode="after")
    def _bounded(self):
        if self.n_gen is None and self.n_eval is None:
            raise _fail("n_gen", "give n_gen or n_eval (or both): a run must be bounded")
        return self


class Operators(Section):
    """Variation operators of the genetic algorithms (pymoo SBX crossover, PM mutation)."""

    crossover_prob: Annotated[float, Field(strict=True, gt=0, le=1)] = 0.9
    crossover_eta: Positive = 15.0
    mutation_eta: Positive = 20.0
    mutation_prob: Optional[Annotated[float, Field(strict=True, gt=0, le=1)]] = None  # default 1/n_var
    n_offsprings: Optional[PositiveInt] = None  # default: the population size
    eliminate_duplicates: StrictBool = True


class AlgorithmConfig(Section):
    """The ``algorithm:`` section: which pymoo algorithm, its size, termination, seed."""

    name: Literal[tuple(ALGORITHMS)] = "nsga2"
    population: Annotated[int, Field(strict=True, ge=4)] = 40
    generations: Optional[PositiveInt] = None
    termination: Optional[Termination] = None
    seed: Annotated[int, Field(strict=True, ge=0)] = 1
    operators: Operators = Operators()

    @model_validator(mode="after")
    def _one_rule(self):
        if (self.generations is None) == (self.termination is None):
            got = "both" if self.generations is not None else "neither"
            raise _fail("generations", f"give exactly one of generations or termination, got {got}")
        return self

    @property
    def max_generations(self) -> Optional[int]:
        """The generation budget if there is one (for progress bars)."""
        return self.generations if self.generations is not None else self.termination.n_gen


# ---------------------------------------------------------------------------------------
# checks against the design sections


def check_against_design(search: SearchConfig | None, algorithm: AlgorithmConfig | None, design_cfg) -> None:
    """Checks that need the design sections too; ``design_cfg`` is the validated config.

    Raises ``PydanticCustomError`` with the full key path in its context.
    """
    if search is None:
        if algorithm is not None:
            raise _fail("search", "missing: an algorithm: section needs a search: section")
        return
    if algorithm is None:
        raise _fail("algorithm", "missing: a search: section needs an algorithm: section "
                                 "(population, generations or termination, seed)")
    var = search.variables
    if var.speed is not None and design_cfg.window is not None and (
            design_cfg.window.start_s is not None or design_cfg.window.end_s is not None) and any(
            o.needs_transient and o.metric != "distance_m" for o in search.objectives):
        raise _fail("window", "drive.speed_rpm is free and a window metric is an objective: leave window: out, "
                              "so that each design's window is five of its own periods from mid-hold")
    mount = [var.key(n) for n in var.free() if var.key(n).startswith("isolator.")]
    mount += [f"constraints.{n}" for n in search.constraints.active() if n.startswith(("mount_", "stroke_"))]
    for i, o in enumerate(search.objectives):
        if o.needs_isolator and design_cfg.isolator is None:
            raise _fail(f"objectives.{i}.metric",
                        f"{o.metric} is a metric of the isolated model: needs an isolator: section")
    if mount and design_cfg.isolator is None:
        raise _fail(mount[0], "needs an isolator: section (the mount's other values)")
    if algorithm.name in ("nsga3", "unsga3") and len(search.objectives) > 6:
        raise _fail("algorithm.name", f"{algorithm.name} is set up for at most 6 objectives here")


__all__ = [
    "Bounds", "KnotBounds", "Variables", "check_bounds", "CapConfig", "BackwardDragConfig",
    "Objective", "Constraints", "Decision", "SearchConfig", "Termination", "Operators",
    "AlgorithmConfig", "ALGORITHMS", "TRANSIENT_METRICS", "G0", "check_against_design", "constraint_text",
]
