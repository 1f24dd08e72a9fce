"""Calibration: infer unknown parameters from observed results.

The paper publishes neither its drag curves nor its gear eccentricity and phase; a user with
tank or sea trials has the same problem with their own measurements. Given observed cases
(each with its known parameters and some of the spec's metrics with an uncertainty), find the
one set of unknowns that makes the simulator reproduce all of them:

    minimise  sum_ij [(ln sim_ij(x) - ln obs_ij) / (sigma_ij / obs_ij)]^2,   x in bounds

Log space because the metrics span orders of magnitude (eta 0.004 ... 0.39, power 95 ...
430 kW) and their errors are multiplicative; sigma/obs is the relative uncertainty, the
first-order standard deviation of ln obs. A quasi-random multi-start (Sobol points) is the
global stage; each start is polished by scipy's trust-region reflective least squares.
Parameter uncertainty comes from the Jacobian at the optimum, identifiability from its
singular values (a direction the data cannot see has a tiny singular value).

Free parameters are dotted config keys of the design (``gear.eccentricity``,
``drag.forward_scale`` ...); every evaluation runs the fast simulator on all cases at once.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from scipy.stats import qmc

from ..physics.drag import scale_branches
from ..physics.metrics import METRIC_NAMES, STATE_METRICS
from ..simulate.design import CONFIG_NAMES, Design

#: free parameters that are not Design fields: factors on the case's drag table branches
DRAG_SCALES = ("drag.forward_scale", "drag.backward_scale")
_FIELD_OF = {dotted: (name, factor) for name, (dotted, factor) in CONFIG_NAMES.items()}
FREE_PARAMETERS = tuple(_FIELD_OF) + DRAG_SCALES
SIGMA_SUFFIX = "_sigma"
#: residual of a case the simulator cannot evaluate (in units of sigma)
FAILED_RESIDUAL = 1e3


class ObservationError(ValueError):
    """A bad observations table; the message is one line naming the row and column."""


def read_observations(path, metrics=None) -> pd.DataFrame:
    """Read and check an observations CSV (lines starting with # are comments).

    Columns: ``case`` (a label), known parameters under dotted config names
    (``vessel.mass``, ``drag.table``, ...), observed metrics under the spec's names, and for
    every observed metric ``<metric>_sigma``, its standard uncertainty in the metric's unit.
    ``metrics`` restricts the fit to some of the observed metrics.
    """
    try:
        df = pd.read_csv(path, comment="#")
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ObservationError(f"{path}: cannot be read as CSV ({' '.join(str(exc).split())})") from None
    return check_observations(df, source=str(path), metrics=metrics)


def check_observations(df: pd.DataFrame, source="observations", metrics=None) -> pd.DataFrame:
    """Validate an observations table (see ``read_observations``); returns it unchanged."""
    if "case" not in df.columns:
        raise ObservationError(f"{source}: needs a 'case' column naming each observed case")
    known = set(FREE_PARAMETERS) | {"drag.table", "drive.ramp_shape"}
    observed = []
    for col in df.columns:
        if col == "case" or col.endswith(SIGMA_SUFFIX):
            continue
        if col in METRIC_NAMES:
            observed.append(col)
        elif col not in known:
            raise ObservationError(f"{source}: column {col!r}: not a metric of the spec nor a config key")
    if metrics is not None:
        unknown = [m for m in metrics if m not in METRIC_NAMES]
        if unknown:
            raise ObservationError(f"{source}: fit.metrics: {unknown[0]!r} is not a metric of the spec")
        missing = [m for m in metrics if m not in observed]
        if missing:
            raise ObservationError(f"{source}: fit.metrics: {missing[0]!r} is not observed in the table")
        observed = list(metrics)
    if not observed:
        raise ObservationError(f"{source}: no observed metric column (names from the spec, e.g. distance_m)")
    for col in df.columns:
        if col.endswith(SIGMA_SUFFIX) and col[: -len(SIGMA_SUFFIX)] not in METRIC_NAMES:
            raise ObservationError(f"{source}: column {col!r}: {col[:-len(SIGMA_SUFFIX)]!r} is not a metric of the spec")
    for m in observed:
        s = m + SIGMA_SUFFIX
        if s not in df.columns:
            raise ObservationError(f"{source}: column {m!r} has no uncertainty column {s!r}")
        for col in (m, s):
            values = pd.to_numeric(df[col], errors="coerce")
            bad = np.flatnonzero(~np.isfinite(values.to_numpy(dtype=float)))
            if bad.size:
                raise ObservationError(f"{source}: row {bad[0] + 1}, column {col!r}: not a finite number ({df[col].iloc[bad[0]]!r})")
        if (df[s].astype(float) <= 0).any():
            i = int(np.flatnonzero(df[s].astype(float) <= 0)[0])
            raise ObservationError(f"{source}: row {i + 1}, column {s!r}: an uncertainty must be > 0")
        if (df[m].astype(float) <= 0).any():
            i = int(np.flatnonzero(df[m].astype(float) <= 0)[0])
            raise ObservationError(f"{source}: row {i + 1}, column {m!r}: the fit is in log space, observations must be > 0")
    for col in df.columns:
        if col in known and col not in ("drag.table", "drive.ramp_shape"):
            values = pd.to_numeric(df[col], errors="coerce").to_numpy(dtype=float)
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise ObservationError(f"{source}: row {bad[0] + 1}, column {col!r}: not a finite number ({df[col].iloc[bad[0]]!r})")
    df = df.copy()
    df.attrs["metrics"] = observed
    return df


@dataclass
class Cases:
    """The observed cases as one batch of designs, before the free parameters are applied."""

    designs: list            # one Design (N = 1) per case, known parameters set
    observed: np.ndarray     # (cases, metrics) observed values
    sigma_log: np.ndarray    # (cases, metrics) sigma/obs, NaN where not observed
    metrics: list
    labels: list


def build_cases(observations: pd.DataFrame, case_design) -> Cases:
    """Designs of the observed cases. ``case_design(row) -> Design`` applies a row's known
    parameters to the base config (the config layer does that, validated)."""
    metrics = observations.attrs.get("metrics") or [c for c in observations.columns if c in METRIC_NAMES]
    obs = observations[metrics].to_numpy(dtype=float)
    sig = observations[[m + SIGMA_SUFFIX for m in metrics]].to_numpy(dtype=float)
    designs = [case_design(row) for _, row in observations.iterrows()]
    return Cases(designs, obs, sig / obs, list(metrics), observations["case"].astype(str).tolist())


def apply_parameters(design: Design, names, values) -> Design:
    """A design with free parameters (dotted config names, config units) replaced."""
    changes, forward, backward = {}, 1.0, 1.0
    for name, value in zip(names, values):
        if name == "drag.forward_scale":
            forward = value
        elif name == "drag.backward_scale":
            backward = value
        else:
            field_name, factor = _FIELD_OF[name]
            changes[field_name] = value * factor
    if forward != 1.0 or backward != 1.0:
        changes["drag"] = scale_branches(design.drag, forward, backward)
    return design.replace(**changes) if changes else design


def simulate_cases(cases: Cases, names, values, evaluate) -> np.ndarray:
    """(cases, metrics) simulated values for one parameter vector; NaN where failed."""
    out = np.full(cases.observed.shape, np.nan)
    transient = any(m == "distance_m" or m in STATE_METRICS for m in cases.metrics)
    for i, d in enumerate(cases.designs):  # cases may differ in drag grid: one call each
        table = evaluate(apply_parameters(d, names, values), transient=transient)
        if table["status"].iloc[0] == "ok":
            out[i] = table[cases.metrics].iloc[0].to_numpy(dtype=float)
    return out


def log_residuals(simulated, cases: Cases) -> np.ndarray:
    """Weighted log residuals (flat); a failed or non-positive simulation costs FAILED_RESIDUAL."""
    with np.errstate(divide="ignore", invalid="ignore"):
        r = (np.log(simulated) - np.log(cases.observed)) / cases.sigma_log
    r = np.where(np.isfinite(r), r, FAILED_RESIDUAL)
    return r.ravel()


@dataclass
class CalibrationResult:
    names: list
    values: np.ndarray            # fitted, config units
    sigma: np.ndarray             # 1-sigma from the Jacobian (stated uncertainties)
    correlation: np.ndarray
    singular_values: np.ndarray   # of the weighted Jacobian in bound-normalised coordinates
    singular_vectors: np.ndarray  # rows: parameter directions, weakest last
    identifiable: list
    at_bound: list
    cost: float                   # 0.5 * sum of squared weighted residuals
    chi2_per_dof: float
    residuals: pd.DataFrame       # one row per (case, metric)
    starts: pd.DataFrame          # every start: its x0, end point and cost
    info: dict = field(default_factory=dict)

    def summary(self) -> pd.DataFrame:
        return pd.DataFrame({"parameter": self.names, "value": self.values, "sigma": self.sigma,
                             "identifiable": self.identifiable, "at_bound": self.at_bound})


def calibrate(cases: Cases, bounds: dict, evaluate, starts=8, seed=0, progress=None) -> CalibrationResult:
    """Fit the free parameters ``bounds = {dotted name: (low, high)}`` to the cases.

    ``evaluate`` is the simulator (``vibroopt.simulate.steady.evaluate``). ``starts`` Sobol
    points in the box are each polished by least squares; the best end point is reported.
    """
    names = list(bounds)
    lo = np.array([bounds[n][0] for n in names], dtype=float)
    hi = np.array([bounds[n][1] for n in names], dtype=float)
    width = hi - lo

    def to_x(z):  # fit in the unit box so that x_scale and singular values are comparable
        return lo + z * width

    def fun(z):
        return log_residuals(simulate_cases(cases, names, to_x(z), evaluate), cases)

    # Sobol points, the first ``starts`` of a power-of-two sequence (its balance holds there)
    sampler = qmc.Sobol(d=len(names), scramble=True, seed=seed)
    n = max(int(starts), 1)
    z0s = sampler.random_base2(int(np.ceil(np.log2(n))))[:n]
    rows, best = [], None
    for k, z0 in enumerate(z0s):
        sol = least_squares(fun, z0, bounds=(0.0, 1.0), method="trf", diff_step=1e-4,
                            x_scale=1.0, max_nfev=200 * len(names))
        rows.append({"start": k, **{f"{n}_start": v for n, v in zip(names, to_x(z0))},
                     **{n: v for n, v in zip(names, to_x(sol.x))}, "cost": sol.cost, "nfev": sol.nfev})
        if best is None or sol.cost < best.cost:
            best = sol
        if progress:
            progress(1)

    z, jac = best.x, best.jac
    resid = best.fun
    n_obs, n_par = resid.size, len(names)
    dof = max(n_obs - n_par, 1)
    u, s, vt = np.linalg.svd(jac, full_matrices=False)
    # pseudo-inverse: a direction the data cannot see (singular value ~ 0) makes every
    # parameter it involves unbounded; the others keep their finite uncertainty
    tol = s.max() * 1e-8 if s.size and s.max() > 0 else np.inf
    seen = s > tol
    cov_z = (vt[seen].T / s[seen] ** 2) @ vt[seen]
    blind = np.sum(vt[~seen] ** 2, axis=0) > 1e-12
    var_z = np.where(blind, np.inf, np.diag(cov_z))
    sigma = np.sqrt(var_z) * width
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov_z / np.sqrt(np.outer(np.diag(cov_z), np.diag(cov_z)))
    at_bound = [bool(zi < 1e-6 or zi > 1 - 1e-6) for zi in z]
    # identifiable: the data pin the parameter to better than a quarter of its range
    identifiable = [bool(np.isfinite(sz) and sz < 0.25) for sz in np.sqrt(var_z)]

    values = to_x(z)
    sim = simulate_cases(cases, names, values, evaluate)
    table = []
    for i, label in enumerate(cases.labels):
        for j, m in enumerate(cases.metrics):
            obs, fit = cases.observed[i, j], sim[i, j]
            table.append({"case": label, "metric": m, "observed": obs,
                          "sigma": cases.sigma_log[i, j] * obs, "fitted": fit,
                          "rel_diff": (fit - obs) / obs,
                          "residual_sigma": resid.reshape(cases.observed.shape)[i, j]})
    return CalibrationResult(
        names=names, values=values, sigma=sigma, correlation=corr, singular_values=s,
        singular_vectors=vt, identifiable=identifiable, at_bound=at_bound, cost=float(best.cost),
        chi2_per_dof=float(2 * best.cost / dof), residuals=pd.DataFrame(table),
        starts=pd.DataFrame(rows),
        info={"n_observations": n_obs, "n_parameters": n_par, "dof": dof, "starts": len(z0s),
              "seed": seed, "nfev_best": int(best.nfev)})
