"""The decision vector of the search and its mapping to a ``Design`` of N rows
(the encoding of the backward-drag knots is described in docs/design-notes.md)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np
import pandas as pd

from ..config.parameters import BY_FIELD, parameter
from ..config.search import CapConfig, SearchConfig
from ..physics.drag import DragCurve, backward_grid, backward_multiplier_branch, bluff_body_drag, mirrored_forward
from ..simulate.design import NUMERIC_FIELDS, Design


class Decoded(NamedTuple):
    """A decoded population: the N designs and what each is (config units, unit in the name)."""

    design: Design
    table: pd.DataFrame


class DecisionSpace(Protocol):
    """What ``DesignProblem`` and ``run_search`` need of a decision space."""

    template: Design
    xl: np.ndarray
    xu: np.ndarray

    @property
    def n_var(self) -> int: ...

    def decode(self, X) -> Decoded: ...

    def x_columns(self) -> list[str]: ...

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray: ...


def design_values(template: Design, n: int, free: dict) -> dict:
    """Numeric fields of N designs: the template's, with free parameters (Design field or
    "mass_ratio" -> config-unit values) set in SI; vessel.mass = ratio x rotor.mass."""
    values = {f: np.repeat(getattr(template, f), n).astype(float) for f in NUMERIC_FIELDS}
    ratio = None
    for field, x in free.items():
        if field == "mass_ratio":
            ratio = x
        else:
            values[field] = BY_FIELD[field].to_si(x)
    if ratio is not None:
        values["vessel_mass"] = ratio * values["rotor_mass"]
    return values


def bluff_body_cap(curve: DragCurve, velocity, cap: CapConfig) -> np.ndarray:
    """|F| the backward branch may reach at ``velocity`` [N]: 1/2 rho C_D A v^2, plus the
    hull's forward resistance at the same speed when ``cap.add_forward_resistance``."""
    limit = np.abs(bluff_body_drag(velocity, cap.area_m2, cap.drag_coefficient, cap.density_kg_m3))
    if cap.add_forward_resistance:
        limit = limit + np.abs(mirrored_forward(curve, velocity)[0])
    return limit


@dataclass(frozen=True)
class Variable:
    """One decision variable: its column name, bounds and role."""

    name: str         # column label (config key with unit)
    low: float
    high: float
    field: str        # Design field, "mass_ratio", "backward_multiplier" or "backward_knot"
    integer: bool = False
    knot: int = -1    # index of the knot speed for knot variables
    log: bool = False  # the decision variable is log10 of the value (low, high too)


def _fmt(speed):
    return f"{speed:g}"


class DesignSpace:
    """Decision vectors <-> Designs for one search config.

    Parameters
    ----------
    template : Design
        The config's design (N = 1); every parameter that is not free keeps its value.
    search : SearchConfig
    window_given : (float or None, float or None)
        The config's own window.start_s / end_s (None where the config left it to the
        Design's default): a default window follows each design's speed.
    """

    def __init__(self, template: Design, search: SearchConfig, window_given=(None, None)):
        if template.n != 1:
            raise ValueError("the template is one design")
        self.template = template
        self.search = search
        self.window_given = window_given
        var = search.variables
        self.variables: list[Variable] = []
        for field, bounds in var.free().items():
            if field == "backward_multiplier":
                continue
            p = parameter(var.key(field))
            lo, hi = (np.log10(bounds.low), np.log10(bounds.high)) if p.log else (bounds.low, bounds.high)
            role = p.field if p.path.startswith("isolator.") else field  # "isolator.<Isolator field>"
            self.variables.append(Variable(p.label, lo, hi, role, p.integer, log=p.log))
        self.backward = var.backward
        self.knot_speeds = None
        if self.backward == "constant":
            b = var.backward_multiplier
            self.variables.append(Variable("drag.backward_multiplier", b.low, b.high, "backward_multiplier"))
        elif self.backward == "knots":
            k = var.backward_knots
            self.knot_speeds = np.asarray(k.speeds_m_s, dtype=float)
            j = self.knot_speeds.size
            self.variables.append(Variable(f"drag.backward_knots.m_{_fmt(self.knot_speeds[-1])}_m_s",
                                           k.low, k.high, "backward_knot", knot=j - 1))
            for i in range(j - 2, -1, -1):
                self.variables.append(Variable(f"drag.backward_knots.rise_{_fmt(self.knot_speeds[i])}_m_s",
                                               0.0, 1.0, "backward_knot", knot=i))
        self.xl = np.array([v.low for v in self.variables], dtype=float)
        self.xu = np.array([v.high for v in self.variables], dtype=float)
        self._prepare_drag()

    # ------------------------------------------------------------------------------------
    @property
    def n_var(self):
        return len(self.variables)

    @property
    def names(self):
        return [v.name for v in self.variables]

    def _prepare_drag(self):
        """The shared grid, the base branch and the cap of the parametric backward branch."""
        if self.backward is None:
            self.grid = self.cap = None
            return
        opts = self.search.backward_config
        curve = self.template.drag
        extra = self.knot_speeds if self.knot_speeds is not None else ()
        self.grid = backward_grid(curve, opts.grid_step_m_s, extra)
        self.cap = np.where(self.grid < 0, bluff_body_cap(curve, self.grid, opts.cap), np.inf)
        self.mirror = opts.base == "mirrored_forward"

    def knot_multipliers(self, X) -> np.ndarray:
        """(N, J) multipliers at the knot speeds, from the monotone encoding."""
        X = np.atleast_2d(X)
        cols = {v.knot: i for i, v in enumerate(self.variables) if v.field == "backward_knot"}
        j = self.knot_speeds.size
        k = self.search.variables.backward_knots
        m = np.empty((X.shape[0], j))
        m[:, j - 1] = X[:, cols[j - 1]]
        for i in range(j - 2, -1, -1):
            m[:, i] = m[:, i + 1] + X[:, cols[i]] * (k.high - m[:, i + 1])
        return m

    def drag(self, X):
        """(DragCurve of N rows or the template's curve, (N,) share of backward grid points
        where the cap is active, multipliers (N,) or (N, J) or None)."""
        n = X.shape[0]
        if self.backward is None:
            return self.template.drag, np.zeros(n), None
        if self.backward == "constant":
            col = self.names.index("drag.backward_multiplier")
            mult, knots = X[:, col], None
        else:
            mult, knots = self.knot_multipliers(X), self.knot_speeds
        curve, active = backward_multiplier_branch(self.template.drag, self.grid, mult, knots,
                                                   cap_force=self.cap, mirror=self.mirror)
        back = self.grid < 0
        return curve, active[:, back].mean(axis=1), mult

    # ------------------------------------------------------------------------------------
    def decode(self, X) -> Decoded:
        """The N designs of a population X (N, n_var) and a table of what each is."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        n = X.shape[0]
        t = self.template
        table = {}
        free = {}
        mount = {}
        for i, v in enumerate(self.variables):
            if v.field in ("backward_multiplier", "backward_knot"):
                continue
            x = 10.0 ** X[:, i] if v.log else X[:, i]
            if v.field.startswith("isolator."):
                mount[v.field] = parameter(v.name).to_si(x)
                table[v.name] = x
                continue
            free[v.field] = np.maximum(np.rint(x), 1.0) if v.integer else x
        values = design_values(t, n, free)
        start, end = self.window_given
        values["window_start"] = np.full(n, np.nan if start is None else float(start))
        values["window_end"] = np.full(n, np.nan if end is None else float(end))
        curve, cap_share, mult = self.drag(X)
        design = Design(drag=curve, ramp_shape=np.repeat(t.ramp_shape, n), isolator=t.isolator,
                        drag_from_mass=t.drag_from_mass, **values)
        if mount:
            design = design.replace(**mount)

        # what each design is, in config units (unit in the column name)
        table["mass_ratio"] = design.mass_ratio
        table["vessel.mass_kg"] = design.vessel_mass
        for v in self.variables:
            if v.field not in ("mass_ratio", "vessel_mass", "backward_multiplier", "backward_knot") \
                    and not v.field.startswith("isolator."):
                table[v.name] = BY_FIELD[v.field].to_config(getattr(design, v.field))
        if self.backward == "constant":
            table["drag.backward_multiplier"] = mult
        elif self.backward == "knots":
            for i, s in enumerate(self.knot_speeds):
                table[f"drag.backward_multiplier_at_{_fmt(s)}_m_s"] = mult[:, i]
        if self.backward is not None:
            table["drag.backward_cap_active_frac"] = cap_share
        frame = pd.DataFrame(table)
        for i, name in enumerate(self.names):
            frame[f"x{i}:{name}"] = X[:, i]
        return Decoded(design, frame)

    def x_columns(self):
        """Names of the raw decision-vector columns in decoded tables."""
        return [f"x{i}:{name}" for i, name in enumerate(self.names)]

    def sample(self, n, rng: np.random.Generator):
        """n uniform random decision vectors in the box (for random-search baselines)."""
        return self.xl + rng.random((n, self.n_var)) * (self.xu - self.xl)


def design_space(config) -> DesignSpace:
    """The ``DesignSpace`` of a validated ``vibroopt.config.Config`` with a search section."""
    if config.search is None:
        raise ValueError("the config has no search: section")
    window = config.window
    given = (None, None) if window is None else (window.start_s, window.end_s)
    return DesignSpace(config.to_design(), config.search, given)


__all__ = ["Variable", "Decoded", "DecisionSpace", "DesignSpace", "design_space", "design_values", "bluff_body_cap"]
