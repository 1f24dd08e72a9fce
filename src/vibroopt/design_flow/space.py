"""The ideal-drag decision space: free machine parameters and one cap fraction per knot
speed, decoded into designs with ``SmoothDrag`` curves; its pymoo problem."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd

from ..config.parameters import parameter
from ..physics.drag import bluff_body_drag
from ..search.problem import FAIL_G, DesignProblem
from ..search.variables import Decoded, design_values
from ..simulate.design import Design
from .smooth_drag import MIN_SLOPE, SmoothDrag


class IdealDragSpace:
    """Decision vectors <-> Designs: the free machine parameters (config units), then the
    cap fractions c_1..c_J in [0, 1] at the knot speeds.

    A ``search.variables.DecisionSpace`` for ``DesignProblem`` and ``run_search``.
    """

    def __init__(self, template, cfg, window=None):
        self.template = template
        self.cfg = cfg
        b = cfg.backward
        cap = b.cap
        k = bluff_body_drag(1.0, cap.area_m2, cap.drag_coefficient, cap.density_kg_m3)  # the cap's 1/2 rho C_D A
        self.drag = SmoothDrag(template.drag, b.knot_speeds_m_s, k, cap.add_forward_resistance, b.lower,
                               b.extend_to_m_s)
        vm = b.extend_to_m_s
        step = b.table_step_m_s
        pos = np.unique(np.round(np.concatenate([np.arange(0.0, vm + 1e-9, step), [vm]]), 10))
        self.grid = np.concatenate([-pos[:0:-1], pos])
        self.free = cfg.free  # [(field, key, Bounds)]
        self.machine_names = [key for _, key, _ in self.free]
        self.fields = [f for f, _, _ in self.free]
        self.knot_names = [f"drag.cap_fraction_{s:g}_m_s" for s in b.knot_speeds_m_s]
        self.names = self.machine_names + self.knot_names
        self.xl = np.array([bd.low for _, _, bd in self.free] + [0.0] * self.drag.J)
        self.xu = np.array([bd.high for _, _, bd in self.free] + [1.0] * self.drag.J)
        self.budget = b.cap_fraction_mean_max

    @property
    def n_var(self):
        return len(self.names)

    @property
    def n_machine(self):
        return len(self.free)

    def x_columns(self):
        return [f"x{i}:{name}" for i, name in enumerate(self.names)]

    def split(self, X):
        """(machine values in config units (N, nf), cap fractions (N, J))."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        return X[:, : self.n_machine], X[:, self.n_machine:]

    def machine_si(self, M):
        """(N, nf) config units -> SI (the TurnModel's free variables)."""
        M = np.atleast_2d(M)
        return np.column_stack([parameter(f).to_si(M[:, i]) for i, f in enumerate(self.fields)]) if self.fields \
            else np.zeros((M.shape[0], 0))

    def bounds_si(self):
        lo = self.machine_si(self.xl[None, : self.n_machine])[0]
        hi = self.machine_si(self.xu[None, : self.n_machine])[0]
        return list(zip(np.minimum(lo, hi), np.maximum(lo, hi)))

    def curve(self, C, source="ideal drag"):
        return self.drag.curve(C, self.grid, source=source)

    def decode(self, X) -> Decoded:
        """The N designs and what each design is (config units)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        n = X.shape[0]
        M, C = self.split(X)
        t = self.template
        values = design_values(t, n, {f: M[:, i] for i, f in enumerate(self.fields)})
        design = Design(drag=self.curve(C), ramp_shape=np.repeat(t.ramp_shape, n), drag_from_mass=t.drag_from_mass,
                        **values)
        table = {"mass_ratio": design.mass_ratio, "vessel.mass_kg": design.vessel_mass}
        for i, key in enumerate(self.machine_names):
            if key not in ("mass_ratio", "vessel.mass"):
                table[key] = M[:, i]
        for j, name in enumerate(self.knot_names):
            table[name] = C[:, j]
        table["drag.cap_fraction_mean"] = C.mean(axis=1)
        table["drag.min_backward_slope"] = self.drag.min_slope(C)
        frame = pd.DataFrame(table)
        for i, name in enumerate(self.x_columns()):
            frame[name] = X[:, i]
        return Decoded(design, frame)

    def sample(self, n, rng):
        return self.xl + rng.random((n, self.n_var)) * (self.xu - self.xl)


class IdealDragProblem(DesignProblem):
    """``DesignProblem`` plus the constraints of the curve family: a monotone backward
    branch, hull speeds inside the curve's range and, if set, the stern budget."""

    def __init__(self, space, cfg, chunk_size=128):
        search = SimpleNamespace(objectives=cfg.objectives, constraints=cfg.constraints, needs_transient=False)
        super().__init__(space, search, chunk_size=chunk_size)

    def extra_constraint_names(self):
        budget = ["cap_fraction_budget"] if self.space.budget is not None else []
        return ["drag_monotone", "hull_speed_in_curve_range"] + budget

    def extra_constraints(self, table, design, reason):
        slope = table["drag.min_backward_slope"].to_numpy(dtype=float)
        g_slope = (MIN_SLOPE - slope) / MIN_SLOPE * 1e-3
        failed = reason != ""
        g_slope = np.where(failed, np.maximum(g_slope, 0.0), g_slope)  # failed: keep the graded slope, >= 0
        with np.errstate(invalid="ignore"):
            reach = np.maximum(np.abs(table["hull_speed_min_m_s"].to_numpy(dtype=float)),
                               np.abs(table["hull_speed_max_m_s"].to_numpy(dtype=float)))
        extra = [g_slope, np.where(np.isfinite(reach), reach / self.space.drag.v_max - 1.0, FAIL_G)]
        if self.space.budget is not None:
            extra.append(table["drag.cap_fraction_mean"].to_numpy(dtype=float) - self.space.budget)
        return extra


__all__ = ["IdealDragSpace", "IdealDragProblem"]
