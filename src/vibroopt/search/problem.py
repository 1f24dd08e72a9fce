"""The pymoo problem: what is evaluated (not how it is searched).

``DesignProblem`` hands a whole population to the vectorised simulator in one call
(``simulate.steady.evaluate``) and turns its metrics into objectives (minimised: a
maximised metric enters with its sign flipped) and inequality constraints in pymoo's
g <= 0 form, each normalised by its limit so that violations are comparable:

    bearing_static_safety_min      g = 1 - s_0 / limit
    bearing_life_min_h             g = log10(limit / L10h)
    crank_speed_within_bearing_limit  g = peak crank speed / bearing limiting speed - 1
    hull_accel_peak_max_g          g = peak |y''| / (limit g0) - 1
    engine_power_max_kW            g = steady_power_input_mean_kW / limit - 1
    motor_torque_peak_max_Nm       g = motor_torque_peak_Nm / limit - 1
    time_outside_data_frac_max     g = time_outside_data_frac - limit
    mount_force_peak_max_N         g = mount_force_peak_N / limit - 1    (isolator)
    stroke_amplitude_max_m         g = stroke_amplitude_m / limit - 1    (isolator)
    forbid_warnings                g = number of the listed warning codes the design has

plus always ``simulation_ok``: g = 0 for a design the simulator solved, ``FAIL_G`` for a
failed one. A failed design (status not "ok", or a NaN in a metric the search uses) gets
``FAIL_G`` in every constraint and ``FAIL_F`` in every objective: finite values that
pymoo's feasibility-first constraint handling ranks below every design that ran. No
exception leaves ``_evaluate`` for a bad design.
"""
from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np
import pandas as pd
from pymoo.core.problem import Problem

from ..config.search import G0, SearchConfig
from ..simulate.design import Design
from .variables import DecisionSpace

FAIL_F = 1e9   # objective value (minimisation form) of a failed design
FAIL_G = 1e3   # constraint value of a failed design (a feasible design has every g <= 0)
RPM = 60.0 / (2.0 * np.pi)

#: constraint name -> (metrics it reads, g(table, limit, design) in g <= 0 form)
CONSTRAINTS: dict[str, tuple[tuple[str, ...], Callable]] = {
    "bearing_static_safety_min": (
        ("bearing_static_safety",), lambda t, lim, d: 1.0 - t["bearing_static_safety"] / lim),
    "bearing_life_min_h": (
        # no rating life (an overloaded bearing: NaN) is not a failed simulation: violated, as if 1e-3 h
        (), lambda t, lim, d: np.log10(lim / np.nan_to_num(np.maximum(t["bearing_life_L10h"], 1e-300), nan=1e-3))),
    "crank_speed_within_bearing_limit": (
        ("crank_speed_peak_rpm",), lambda t, lim, d: t["crank_speed_peak_rpm"] / (d.limiting_speed * RPM) - 1.0),
    "hull_accel_peak_max_g": (
        ("hull_accel_peak_m_s2",), lambda t, lim, d: t["hull_accel_peak_m_s2"] / (lim * G0) - 1.0),
    "engine_power_max_kW": (
        # the exact input power: on isolators P_mav leaves out the mount's losses; rigid, the two are equal
        ("steady_power_input_mean_kW",), lambda t, lim, d: t["steady_power_input_mean_kW"] / lim - 1.0),
    "motor_torque_peak_max_Nm": (
        ("motor_torque_peak_Nm",), lambda t, lim, d: t["motor_torque_peak_Nm"] / lim - 1.0),
    "time_outside_data_frac_max": (
        ("time_outside_data_frac",), lambda t, lim, d: t["time_outside_data_frac"] - lim),
    "mount_force_peak_max_N": (
        ("mount_force_peak_N",), lambda t, lim, d: t["mount_force_peak_N"] / lim - 1.0),
    "stroke_amplitude_max_m": (
        ("stroke_amplitude_m",), lambda t, lim, d: t["stroke_amplitude_m"] / lim - 1.0),
    "forbid_warnings": (
        (), lambda t, lim, d: np.array([len(set(str(w).split(";")) & set(lim)) for w in t["warnings"]], dtype=float)),
}

SIMULATION_OK = "simulation_ok"


class Simulated(NamedTuple):
    """A simulated population: decoded parameters, metrics and status; the designs."""

    table: pd.DataFrame
    design: Design


class Judged(NamedTuple):
    """Objectives (N, n_obj) minimised, constraints (N, n_constr) g <= 0, failure reasons."""

    F: np.ndarray
    G: np.ndarray
    reason: np.ndarray


class Evaluated(NamedTuple):
    """A population's table (parameters, metrics, g columns, CV, feasibility), F and G."""

    table: pd.DataFrame
    F: np.ndarray
    G: np.ndarray


class DesignProblem(Problem):
    """Objectives and constraints of a population of designs (vectorised).

    Parameters
    ----------
    space : DecisionSpace
        Decision vector -> designs.
    search : SearchConfig
        Objectives, constraints (anything with ``objectives``, ``constraints`` and
        ``needs_transient``).
    chunk_size : int
        Designs per vectorised block (and per distributed task, ``batch``); fixed per
        config so that a row's numbers do not depend on where it was computed.
    """

    def __init__(self, space: DecisionSpace, search: SearchConfig, chunk_size: int = 128):
        self.space = space
        self.search = search
        self.objectives = [(o.metric, o.sense) for o in search.objectives]
        self.constraints = list(search.constraints.active().items())
        self.constraint_names = [name for name, _ in self.constraints] + [SIMULATION_OK] \
            + list(self.extra_constraint_names())
        self.transient = search.needs_transient
        self.chunk_size = int(chunk_size)
        needed = {m for m, _ in self.objectives}
        for name, _ in self.constraints:
            needed.update(CONSTRAINTS[name][0])
        self.needed_metrics = sorted(needed)
        super().__init__(n_var=space.n_var, n_obj=len(self.objectives),
                         n_ieq_constr=len(self.constraint_names), xl=space.xl, xu=space.xu)

    # ------------------------------------------------------------------------------------
    def simulate(self, X, evaluate: Callable | None = None) -> Simulated:
        """Decoded parameters, every metric and ``status`` of a population, one call.

        ``evaluate(design, transient) -> DataFrame`` is the simulator (default: the fast
        one in this process; ``batch`` passes a chunked, distributed one).
        """
        design, params = self.space.decode(X)
        fn = evaluate or self.chunked_local
        metrics = fn(design, self.transient).reset_index(drop=True)
        return Simulated(pd.concat([params, metrics], axis=1), design)

    def chunked_local(self, design, transient):
        from ..simulate.steady import evaluate

        return evaluate(design, transient=transient, chunk_size=self.chunk_size)

    def extra_constraint_names(self) -> list[str]:
        """Hook: names of constraints a subclass adds after the machine limits."""
        return []

    def extra_constraints(self, table: pd.DataFrame, design, reason) -> list[np.ndarray]:
        """Hook: the g <= 0 columns of ``extra_constraint_names`` (``reason`` != "" marks
        the failed designs, whose machine constraints are ``FAIL_G`` already)."""
        return []

    def objectives_and_constraints(self, table: pd.DataFrame, design) -> Judged:
        """Objectives, constraints and the failure reason per design."""
        n = len(table)
        status = table["status"].astype(str).to_numpy()
        reason = np.where(status == "ok", "", status).astype(object)
        for name in self.needed_metrics:
            bad = (reason == "") & ~np.isfinite(table[name].to_numpy(dtype=float))
            reason[bad] = f"nan:{name}"
        failed = reason != ""
        F = np.empty((n, self.n_obj))
        for j, (metric, sense) in enumerate(self.objectives):
            v = table[metric].to_numpy(dtype=float)
            F[:, j] = -v if sense == "max" else v
        G = np.empty((n, len(self.constraints) + 1))
        with np.errstate(all="ignore"):
            for j, (name, limit) in enumerate(self.constraints):
                G[:, j] = np.asarray(CONSTRAINTS[name][1](table, limit if isinstance(limit, list) else float(limit), design), dtype=float)
        G[:, -1] = 0.0
        bad = failed[:, None] | ~np.isfinite(F).all(axis=1, keepdims=True) | ~np.isfinite(G).all(axis=1, keepdims=True)
        bad = bad[:, 0]
        reason[bad & (reason == "")] = "nan"
        F[bad] = FAIL_F
        G[bad] = FAIL_G
        extra = self.extra_constraints(table, design, reason)
        if extra:
            G = np.column_stack([G] + list(extra))
        return Judged(F, G, reason)

    def _evaluate(self, x, out, *args, **kwargs):
        table, design = self.simulate(x)
        out["F"], out["G"], _ = self.objectives_and_constraints(table, design)

    # ------------------------------------------------------------------------------------
    def evaluate_table(self, X, evaluate: Callable | None = None) -> Evaluated:
        """The table of parameters, metrics, g columns, CV and feasibility; F; G."""
        table, design = self.simulate(X, evaluate)
        F, G, reason = self.objectives_and_constraints(table, design)
        judged = {f"g:{name}": G[:, j] for j, name in enumerate(self.constraint_names)}
        violation = np.maximum(G, 0.0).sum(axis=1)
        judged.update(constraint_violation=violation, feasible=violation <= 0.0, failure=reason)
        # one concat, not a column at a time (each insertion copies the frame's blocks)
        table = pd.concat([table, pd.DataFrame(judged, index=table.index)], axis=1)
        return Evaluated(table, F, G)


def metric_sense_label(metric, sense):
    return f"{'maximise' if sense == 'max' else 'minimise'} {metric}"


__all__ = ["DesignProblem", "Simulated", "Judged", "Evaluated", "CONSTRAINTS", "FAIL_F", "FAIL_G", "SIMULATION_OK", "metric_sense_label"]
