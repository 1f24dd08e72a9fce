"""Phase 1 of the two-phase method (``vibroopt ideal-drag``): NSGA-II over the smooth drag
family, then an epsilon-constraint refinement with casadi + IPOPT; the ideal curves exported
(files in ``results.IDEAL_DRAG_FILES``; docs/design-workflow.md)."""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from ..results import INTERRUPTED, check_interrupted, warning_counts_of, warnings_line

from ..config.parameters import parameter
from ..explorer import write_explorer
from ..results import IDEAL_DRAG_FILES, PROPULSION_FILES, default_run_folder
from ..design_flow.space import IdealDragProblem, IdealDragSpace
from .optimise import format_number

RUN_FILES = IDEAL_DRAG_FILES
TOL_TARGET = 1e-9  # relative slack on the epsilon constraint when judging a result


# ---------------------------------------------------------------------------------------
# preparation


@dataclass
class Prepared:
    path: Path
    config: object
    space: IdealDragSpace
    problem: object
    digest: str


def prepare(config_path) -> Prepared:
    """Load and check an ideal-drag config; ``ConfigError`` (one line) if it is not one."""
    from ..config import ConfigError, load_config
    from ..search.run import config_digest

    path = Path(config_path)
    cfg = load_config(path)
    if cfg.ideal_drag is None:
        raise ConfigError(f"{path}: ideal_drag: missing required key (ideal-drag needs an ideal_drag: section)")
    try:
        space = IdealDragSpace(cfg.to_design(), cfg.ideal_drag)
    except ValueError as exc:
        raise ConfigError(f"{path}: ideal_drag.backward: {exc}") from None
    problem = IdealDragProblem(space, cfg.ideal_drag)
    return Prepared(path, cfg, space, problem, config_digest(cfg.to_dict()))


# ---------------------------------------------------------------------------------------
# refinement


def _objective_values(table, objectives):
    from ..search import front as fr

    return fr.minimised(table, objectives)


def _judge(row, objectives, target):
    """(feasible, first objective in maximisation form, violation) of one evaluated row
    against the machine constraints and the epsilon constraint at ``target``."""
    (m1, s1), (m2, s2) = objectives
    v1 = float(row[m1]) if s1 == "max" else -float(row[m1])
    val2 = float(row[m2])
    cv = float(row["constraint_violation"]) if np.isfinite(row["constraint_violation"]) else np.inf
    if target is not None and np.isfinite(target):
        gap = (target - val2) if s2 == "max" else (val2 - target)
        cv += max(gap - TOL_TARGET * max(abs(target), 1.0), 0.0) / max(abs(target), 1e-12)
    ok = bool(row.get("feasible", False)) and cv <= 0.0 and np.isfinite(v1)
    return ok, v1, cv


def better(result_row, start_row, objectives, target):
    """True if the result beats the start: feasible where the start is not, or both
    feasible and a higher first objective (at the same epsilon target)."""
    ok_r, v_r, cv_r = _judge(result_row, objectives, target)
    ok_s, v_s, cv_s = _judge(start_row, objectives, target)
    if not ok_r:
        return False
    if not ok_s:
        return True
    return v_r > v_s


@dataclass
class Refinement:
    """The epsilon-constraint sweep's outcome."""

    rows: pd.DataFrame          # one per target
    designs: pd.DataFrame       # the returned designs, evaluated (fast), one per target
    X: np.ndarray               # their decision vectors
    model: object = None
    wall_time_s: float = 0.0


_MODEL_INDEX = {"steady_speed_mean_m_s": 0, "steady_power_mean_kW": 1, "steady_eta_effective": 2}


def model_bias(model, space, x, row, metric):
    """The symbolic model's value of ``metric`` over the fast simulator's at design x (1 if
    either is unavailable)."""
    M, C = space.split(x)
    m_si = space.machine_si(M)[0]
    z, ok = model.orbit(C[0], m_si)
    if not ok:
        return 1.0
    val = model.metrics(z, C[0], m_si)[_MODEL_INDEX[metric]]
    if metric == "steady_power_mean_kW":
        val /= 1e3
    fast = float(row[metric])
    return val / fast if (np.isfinite(val) and np.isfinite(fast) and fast != 0) else 1.0


def choose_start(front, objectives, target):
    """Index (into ``front``) of the best first objective among designs meeting the target,
    else the design nearest the target in the second objective."""
    (m1, s1), (m2, s2) = objectives
    v2 = front[m2].to_numpy(dtype=float)
    meets = v2 >= target if s2 == "max" else v2 <= target
    v1 = front[m1].to_numpy(dtype=float) * (1.0 if s1 == "max" else -1.0)
    if meets.any():
        idx = np.flatnonzero(meets)
        return int(idx[np.argmax(v1[idx])])
    return int(np.argmax(v2) if s2 == "max" else np.argmin(v2))


#: IPOPT's return status when a callback raised or the user stopped it
INTERRUPTED_STATUSES = ("NonIpopt_Exception_Thrown", "User_Requested_Stop")


def _while_interruptible(fn, abandoned: threading.Event):
    """``fn()`` in a worker thread while this thread waits and handles the signals.

    casadi releases the GIL while it builds or solves, so the main thread's SIGINT/SIGTERM
    handler runs within the wait's 0.05 s; run in the main thread, it would wait for the
    solve to end, and a handler run inside casadi's own Python calls has its exception
    swallowed (the command went on for a whole solve). On an interrupt ``abandoned`` is
    set: the model's IPOPT ``stop`` hook ends that solve at its next iteration.
    """
    out = {}

    def run():
        try:
            out["value"] = fn()
        except BaseException as exc:  # noqa: BLE001 - handed to the waiting thread
            out["error"] = exc

    worker = threading.Thread(target=run, name="ideal-drag IPOPT", daemon=True)
    worker.start()
    try:
        while worker.is_alive():
            worker.join(0.05)
            check_interrupted()
    except BaseException:
        abandoned.set()
        raise
    if "error" in out:
        raise out["error"]
    return out["value"]


class RefineJob(NamedTuple):
    x: np.ndarray              # the decision vector kept: the refined one if better, else the start
    returned: pd.Series        # its fast-simulator row
    row: dict                  # refined.csv's row


def _refine_job(prep: Prepared, model, front: pd.DataFrame, i: int, target, metric: str, runner) -> RefineJob:
    """Job ``i`` of the sweep: IPOPT from the front's start(s) for ``target`` (None: the
    second objective's own optimum), the results judged by the fast simulator."""
    space, problem, rc = prep.space, prep.problem, prep.config.ideal_drag.refine
    objectives = problem.objectives
    (m1, s1), (m2, s2) = objectives
    free, xcols = space.fields, space.x_columns()
    if target is None:
        k = int(np.argmax(front[m2].to_numpy(dtype=float)) if s2 == "max"
                else np.argmin(front[m2].to_numpy(dtype=float)))
    else:
        k = choose_start(front, objectives, target)
    start = front.iloc[k]
    x0 = start[xcols].to_numpy(dtype=float)
    # a second start for a target: the front's fastest design below it (it does not meet
    # the target, but IPOPT may move it there and find another local optimum)
    starts = [k]
    if target is not None:
        below = np.flatnonzero(front[m2].to_numpy(dtype=float) < target)
        if below.size:
            k2 = int(below[np.argmax(front[m2].to_numpy(dtype=float)[below])])
            if k2 != k:
                starts.append(k2)
    candidates = []
    for kk in starts:
        xs = front.iloc[kk][xcols].to_numpy(dtype=float)
        Ms, Cs = space.split(xs)
        goal = -np.inf
        if target is not None:
            # the model's figure for "second objective = target": the fast simulator's
            # target scaled by the model-to-fast ratio at this start, plus a small margin
            bias = model_bias(model, space, xs, front.iloc[kk], m2)
            goal = target * bias * (1.0 + rc.margin if target >= 0 else 1.0 - rc.margin)
        res = runner(Cs[0], space.machine_si(Ms)[0], target=goal, objective=metric, max_iter=rc.max_iter,
                     tol=rc.tol, speed0=None)
        # IPOPT turns a Ctrl-C into a return status: an interrupted solve is never a result
        check_interrupted()
        if str(getattr(res, "status", "")) in INTERRUPTED_STATUSES:
            raise RuntimeError(f"IPOPT stopped at target {target} ({res.status}): not a result")
        M1 = np.array([parameter(f).to_config(v) for f, v in zip(free, res.machine)])
        x1 = np.clip(np.concatenate([M1, res.c]), space.xl, space.xu)
        candidates.append((kk, res, x1))
    table, _, _ = problem.evaluate_table(np.vstack([x0] + [x1 for _, _, x1 in candidates]))
    objs = [(m2, s2), (m1, s1)] if target is None else objectives
    best = 1
    for j in range(2, len(candidates) + 1):
        if better(table.iloc[j], table.iloc[best], objs, target):
            best = j
    k_used, res, x1 = candidates[best - 1]
    table = table.iloc[[0, best]].reset_index(drop=True)
    keep = better(table.iloc[1], table.iloc[0], objs, target)
    ret = table.iloc[1] if keep else table.iloc[0]
    row = {"job": i + 1, "kind": "epsilon" if target is not None else f"max {m2}",
           "target": target if target is not None else np.nan, "start_index": k,
           "ipopt_start_index": k_used, "ipopt_starts": len(candidates),
           "start_" + m1: float(table.iloc[0][m1]), "start_" + m2: float(table.iloc[0][m2]),
           "start_feasible": bool(table.iloc[0]["feasible"]),
           "model_" + m1: res.eta if m1 == "steady_eta_effective" else np.nan,
           "model_steady_speed_mean_m_s": res.speed, "model_steady_eta_effective": res.eta,
           "model_steady_power_mean_kW": res.power_kW,
           "model_start_steady_speed_mean_m_s": res.start_speed,
           "model_start_steady_eta_effective": res.start_eta,
           "result_" + m1: float(table.iloc[1][m1]), "result_" + m2: float(table.iloc[1][m2]),
           "result_steady_power_mean_kW": float(table.iloc[1]["steady_power_mean_kW"]),
           "result_feasible": bool(table.iloc[1]["feasible"]),
           "result_status": str(table.iloc[1]["status"]),
           "accepted": bool(keep), "returned_" + m1: float(ret[m1]), "returned_" + m2: float(ret[m2]),
           "gain_" + m1: float(ret[m1]) - float(table.iloc[0][m1]),
           "ipopt_status": res.status, "ipopt_success": res.success, "ipopt_iterations": res.iterations,
           "ipopt_wall_time_s": res.wall_time_s}
    for name in ("steady_speed_mean_m_s", "steady_eta_effective", "steady_power_mean_kW"):
        fast = float(table.iloc[1][name])
        mod = {"steady_speed_mean_m_s": res.speed, "steady_eta_effective": res.eta,
               "steady_power_mean_kW": res.power_kW}[name]
        row[f"model_vs_fast_rel:{name}"] = (mod - fast) / abs(fast) if fast else np.nan
    for j, name in enumerate(space.names):
        row[f"result:{name}"] = x1[j]
    return RefineJob(x1 if keep else x0, ret, row)


def refine_front(prep: Prepared, front: pd.DataFrame, targets=None, progress=None,
                 solve=None) -> Refinement:
    """The epsilon-constraint sweep over the NSGA-II front (module docstring, step 2).

    ``targets``: values of the second objective (default from the config); ``solve``
    replaces ``TurnModel.refine`` (tests: a solver that returns a worse point).
    """
    from ..design_flow.turn_model import TurnModel

    started = time.perf_counter()
    cfg = prep.config.ideal_drag
    space, problem = prep.space, prep.problem
    objectives = problem.objectives
    (m1, s1), (m2, s2) = objectives
    rc = cfg.refine
    if targets is None:
        if rc.target_values is not None:
            targets = list(rc.target_values)
        else:
            v2 = front[m2].to_numpy(dtype=float)
            targets = list(np.linspace(v2.min(), v2.max(), rc.targets))
    free = space.fields
    abandoned = threading.Event()
    model = _while_interruptible(lambda: TurnModel(
        space.template, space.drag, free=free, bounds=space.bounds_si(), n=rc.nodes,
        constraints=cfg.constraints.active(), margin=rc.margin,
        stop=lambda: INTERRUPTED.is_set() or abandoned.is_set()), abandoned)
    extra_budget = space.budget
    if extra_budget is not None:
        model.add_linear_constraint(np.full(space.drag.J, 1.0 / space.drag.J), -np.inf, extra_budget)
    rows, chosen = [], []
    # the sweep, and one solve for the second objective's own optimum (the front's end)
    jobs = [(float(t), m1, s1) for t in targets] + [(None, m2, s2)]
    for i, (target, metric, _) in enumerate(jobs):
        job = _while_interruptible(lambda: _refine_job(prep, model, front, i, target, metric, solve or model.refine),
                                   abandoned)
        chosen.append((job.x, job.returned))
        rows.append(job.row)
        if progress is not None:
            progress(1)
    X = np.vstack([x for x, _ in chosen])
    designs = pd.DataFrame([r for _, r in chosen]).reset_index(drop=True)
    designs.insert(0, "job", np.arange(1, len(designs) + 1))
    return Refinement(pd.DataFrame(rows), designs, X, model, time.perf_counter() - started)


# ---------------------------------------------------------------------------------------
# exports


def export_targets(run_dir, space, designs, X, config_dict, objectives):
    """Write targets/target_NN.csv (drag table) and target_NN.yaml (its design) per design."""
    import copy

    import yaml

    out = Path(run_dir) / RUN_FILES["targets"]
    out.mkdir(parents=True, exist_ok=True)
    M, C = space.split(X)
    curves = space.curve(C)
    base = {k: v for k, v in config_dict.items()
            if k not in ("ideal_drag", "match_stern", "search", "algorithm", "calibration")}
    files = []
    (m1, _), (m2, _) = objectives
    for i in range(len(designs)):
        name = f"target_{i + 1:02d}"
        row = designs.iloc[i]
        cfg = copy.deepcopy(base)
        for j, (f, key, _) in enumerate(space.free):
            section, sub = (key.split(".") if "." in key else ("vessel", "mass"))
            value = float(M[i, j])
            if key == "mass_ratio":
                value = value * float(cfg["rotor"]["mass"])
            value = float(f"{value:.8g}")
            cfg.setdefault(section, {})[sub] = int(round(value)) if sub == "n_split" else value
        cfg["drag"] = {"table": f"{name}.csv"}
        header = (f"vibroopt ideal-drag target curve {name} ({space.drag.describe()})\n"
                  f"parameters c = {', '.join(f'{c:.6g}' for c in C[i])}\n"
                  f"{m1} = {float(row[m1]):.6g}, {m2} = {float(row[m2]):.6g} (fast steady-state simulator)\n"
                  f"machine: " + ", ".join(f"{key} = {M[i, j]:.6g}" for j, key in enumerate(space.machine_names))
                  + ("" if space.machine_names else "the config's, fixed") + "\n"
                  "a design target, not measured data: tabulated from the C2 curve every "
                  f"{space.cfg.backward.table_step_m_s:g} m/s over the hull's whole speed range")
        curves.row(i).to_csv(out / f"{name}.csv", header=header)
        text = (f"# vibroopt ideal-drag target {name}: the machine of this ideal-drag design and its\n"
                f"# target curve; simulate it with `vibroopt simulate`, match sterns to it with match-stern.\n"
                + yaml.safe_dump(cfg, sort_keys=False))
        from ..results import atomic_path

        with atomic_path(out / f"{name}.yaml") as tmp:
            tmp.write_text(text, encoding="utf-8")
        files.append(name)
    return files


def curves_table(space, pareto, designs, X_front, X_eps):
    """Velocity grid, the forward table, lower bound and cap, and every front curve."""
    v = space.grid
    s = np.abs(v)
    table = {"velocity_m_s": v}
    tmpl = space.template.drag
    inside = (v >= tmpl.velocity[0]) & (v <= tmpl.velocity[-1])
    table["table_N"] = np.where(inside, tmpl(v), np.nan)
    table["forward_fit_N"] = np.where(v >= 0, space.drag.forward(v), -space.drag.forward(s))
    table["lower_N"] = np.where(v < 0, -space.drag.lower(s), np.nan)
    table["cap_N"] = np.where(v < 0, -space.drag.cap(s), np.nan)
    Cf = space.split(X_front)[1]
    Ce = space.split(X_eps)[1]
    ff = space.drag.tabulate(Cf, v)
    fe = space.drag.tabulate(Ce, v)
    for i in range(ff.shape[0]):
        table[f"nsga2:{i + 1}"] = ff[i]
    for i in range(fe.shape[0]):
        table[f"eps:{i + 1}"] = fe[i]
    return pd.DataFrame(table)


# ---------------------------------------------------------------------------------------
# the workflow


@dataclass
class IdealDragResult:
    out: Path
    front: pd.DataFrame
    refinement: Refinement
    verified: pd.DataFrame
    summary: dict
    text: str = ""
    extra: dict = field(default_factory=dict)


class NsgaFront(NamedTuple):
    """NSGA-II over the decision space: its state, every evaluation, the front and its picks."""

    state: object              # search.run.SearchState
    history: pd.DataFrame
    front: pd.DataFrame
    picks: pd.DataFrame


class EpsilonFront(NamedTuple):
    """The non-dominated distinct designs the refinement returned, by the second objective."""

    table: pd.DataFrame        # eps_front.csv (target_id first)
    X: np.ndarray              # their decision vectors


def ideal_drag(config_path, out=None, *, progress: bool = True, executor=None) -> IdealDragResult:
    """Run phase 1 on a config with an ``ideal_drag:`` section; write its run folder."""
    from ..results import check_replaceable, stage

    started = time.perf_counter()
    prep = prepare(config_path)
    cfg = prep.config.ideal_drag
    out = Path(out) if out is not None else default_run_folder(config_path)
    check_replaceable(out)
    nsga = search_front(prep, progress)
    n_jobs = (len(cfg.refine.target_values) if cfg.refine.target_values else cfg.refine.targets) + 1
    with stage("ideal-drag IPOPT", total=n_jobs, unit="solves", enabled=progress) as bar:
        ref = refine_front(prep, nsga.front, progress=bar.update)
    eps = epsilon_front(ref, prep.problem.objectives)
    hv = hypervolumes(nsga.front, eps.table, prep.problem.objectives)
    verified = verify_targets(prep, eps, ref.model, executor, progress)
    summary = _summary(prep, nsga, ref, eps, hv, verified)
    propeller = propeller_comparison(prep, nsga, eps)
    summary.update(propeller.summary)
    _write(out, prep, nsga, ref, eps, verified, summary, started, progress, propeller.table)
    result = IdealDragResult(out, nsga.front, ref, verified, summary)
    result.text = summary_text(result, eps.table)
    return result


def search_front(prep: Prepared, progress: bool) -> NsgaFront:
    """NSGA-II over the machine and cap fractions; its feasible front and picks."""
    from ..results import stage
    from ..search import decision
    from ..search import front as fr
    from ..search.run import run_search

    algo, objectives = prep.config.ideal_drag.nsga2, prep.problem.objectives

    def generation(row, st):
        st.update(1)
        check_interrupted()

    with stage("ideal-drag NSGA-II", total=algo.max_generations, unit="generations", enabled=progress) as bar:
        state = run_search(prep.problem, algo, digest=prep.digest, on_generation=lambda row: generation(row, bar))
    history = state.history_table()
    front = fr.pareto_front(history, objectives, prep.space.x_columns())
    if front.empty:
        raise RuntimeError("NSGA-II found no feasible design: widen the machine bounds or the constraints")
    front = front.reset_index(drop=True)
    return NsgaFront(state, history, front, decision.pick(front, objectives, None, True))


def epsilon_front(ref: Refinement, objectives) -> EpsilonFront:
    """The feasible non-dominated returned designs, one row per distinct design."""
    from ..search import front as fr

    Fe = fr.minimised(ref.designs, objectives)
    feas = ref.designs["feasible"].to_numpy(dtype=bool)
    nd = np.zeros(len(Fe), dtype=bool)
    if feas.any():
        idx = np.flatnonzero(feas)
        nd[idx[fr.nondominated_mask(Fe[idx])]] = True
    eps = ref.designs[nd].copy()
    X_eps = ref.X[nd]
    dup = pd.DataFrame(np.round(fr.minimised(eps, objectives), 12)).duplicated().to_numpy()
    eps, X_eps = eps[~dup], X_eps[~dup]
    order = np.argsort(eps[objectives[1][0]].to_numpy(dtype=float))
    eps, X_eps = eps.iloc[order].reset_index(drop=True), X_eps[order]
    eps.insert(0, "target_id", [f"target_{i + 1:02d}" for i in range(len(eps))])
    return EpsilonFront(eps, X_eps)


def hypervolumes(front: pd.DataFrame, eps: pd.DataFrame, objectives) -> dict:
    """The NSGA-II, epsilon-constraint and union hypervolumes on one normalisation (the
    union's non-dominated bounds); run.json's ``hypervolume``."""
    from ..search import front as fr

    Fn = fr.minimised(front, objectives)
    Fe = fr.minimised(eps, objectives)
    union = np.vstack([Fn, Fe])
    ideal, nadir = fr.bounds(union[fr.nondominated_mask(union)])
    return {"nsga2": fr.hypervolume(Fn, ideal, nadir), "epsilon_constraint": fr.hypervolume(Fe, ideal, nadir),
            "union": fr.hypervolume(union, ideal, nadir),
            "ideal": fr.to_metric(ideal, objectives)[0].tolist(),
            "nadir": fr.to_metric(nadir, objectives)[0].tolist(),
            "reference_point": fr.to_metric(fr.reference_point(ideal, nadir), objectives)[0].tolist()}


def verify_targets(prep: Prepared, eps: EpsilonFront, model, executor, progress: bool) -> pd.DataFrame:
    """The reference integrator on the epsilon front's knee (and extremes, or all, per
    ``ideal_drag.verify``) against the fast simulator and the casadi model (long format)."""
    from ..results import stage
    from ..search import decision
    from ..search import front as fr
    from ..search.verify import run_reference

    mode, space = prep.config.ideal_drag.verify, prep.space
    (m1, _), (m2, _) = objectives = prep.problem.objectives
    table, X_eps = eps
    if mode == "none" or not len(table):
        return pd.DataFrame()
    Fk = fr.minimised(table, objectives)
    sel = [decision.knee_index(Fk)]
    if mode in ("knee_and_extremes", "all"):
        sel += [int(np.argmin(Fk[:, 0])), int(np.argmin(Fk[:, 1]))]
    if mode == "all":
        sel = list(range(len(table)))
    sel = list(dict.fromkeys(sel))
    design, _ = space.decode(X_eps[sel])
    with stage(f"reference re-check of {design.n} targets", total=design.n, unit="designs", enabled=progress) as st:
        refs = run_reference([design.row(i) for i in range(design.n)], executor, tick=st.tick,
                             done=lambda: st.update(1))
    vrows = []
    for k, i in enumerate(sel):
        M, C = space.split(X_eps[i])
        z, ok = model.orbit(C[0], space.machine_si(M)[0])
        ms, mp, me = model.metrics(z, C[0], space.machine_si(M)[0]) if ok else (np.nan,) * 3
        mod = {"steady_speed_mean_m_s": ms, "steady_power_mean_kW": mp / 1e3, "steady_eta_effective": me}
        roles = []
        if i == sel[0]:
            roles.append("knee")
        if i == int(np.argmin(Fk[:, 0])):
            roles.append(f"best {m1}")
        if i == int(np.argmin(Fk[:, 1])):
            roles.append(f"best {m2}")
        for name in ("steady_speed_mean_m_s", "steady_eta_effective", "steady_power_mean_kW",
                     "hull_speed_min_m_s", "hull_speed_max_m_s", "distance_m", "eta_paper"):
            r = float(refs[k].get(name, np.nan))
            f = float(table.iloc[i][name]) if name in table and np.isfinite(table.iloc[i][name]) else np.nan
            mval = mod.get(name, np.nan)
            vrows.append({"target_id": table.iloc[i]["target_id"], "role": "; ".join(roles) or "-",
                          "metric": name, "reference": r, "fast": f, "casadi": mval,
                          "fast_rel_error": (f - r) / abs(r) if np.isfinite(f) and r else np.nan,
                          "casadi_rel_error": (mval - r) / abs(r) if np.isfinite(mval) and r else np.nan,
                          "reference_status": refs[k]["status"],
                          "reference_wall_time_s": refs[k]["wall_time_s"]})
    return pd.DataFrame(vrows)


def _summary(prep: Prepared, nsga: NsgaFront, ref: Refinement, eps: EpsilonFront, hv: dict,
             verified: pd.DataFrame) -> dict:
    """run.json's summary (targets and wall time are added when the folder is written)."""
    cfg, space, problem = prep.config.ideal_drag, prep.space, prep.problem
    objectives, algo, history = problem.objectives, cfg.nsga2, nsga.history
    m1 = objectives[0][0]
    acc = ref.rows["accepted"].to_numpy(dtype=bool)
    gains = ref.rows.loc[acc, "gain_" + m1].to_numpy(dtype=float)
    summary = {
        "config": str(prep.path), "objectives": [{"metric": m, "sense": s} for m, s in objectives],
        "free_machine": space.machine_names, "knot_speeds_m_s": list(cfg.backward.knot_speeds_m_s),
        "curve_family": space.drag.describe(),
        "forward_fit_error": space.drag.forward_fit_error,
        "constraints": dict(problem.constraints), "extra_constraints": problem.extra_constraint_names(),
        "cap_fraction_mean_max": space.budget,
        "nsga2": {"population": algo.population, "generations": nsga.state.generation, "n_eval": len(history),
                  "feasible_share": float(history["feasible"].mean()), "front_size": len(nsga.front),
                  "wall_time_s": nsga.state.elapsed_s},
        "refine": {"jobs": len(ref.rows), "accepted": int(acc.sum()),
                   "ipopt_success": int(ref.rows["ipopt_success"].sum()),
                   "mean_gain": float(gains.mean()) if gains.size else 0.0,
                   "max_gain": float(gains.max()) if gains.size else 0.0,
                   "max_abs_model_vs_fast_rel": {c.split(":", 1)[1]: float(np.nanmax(np.abs(ref.rows[c])))
                                                 for c in ref.rows.columns if c.startswith("model_vs_fast_rel:")},
                   "nodes": cfg.refine.nodes, "wall_time_s": ref.wall_time_s},
        "eps_front_size": len(eps.table),
        "warning_counts": warning_counts_of(evaluated=history, front=nsga.front, eps_front=eps.table),
        "hypervolume": hv,
        "verified": len(verified) > 0,
    }
    if len(verified):
        summary["reference"] = {
            "max_abs_casadi_rel_error": float(np.nanmax(np.abs(verified["casadi_rel_error"]))),
            "max_abs_fast_rel_error": float(np.nanmax(np.abs(verified["fast_rel_error"]))),
            "wall_time_s": float(verified.drop_duplicates("target_id")["reference_wall_time_s"].sum())}
    return summary


class PropellerSide(NamedTuple):
    """The twin propellers beside the fronts (a config with ``hull:``)."""

    table: pd.DataFrame | None  # propeller.csv (None without hull:)
    summary: dict               # run.json summary keys: propeller, comparison_lines, drag_forward


def propeller_comparison(prep: Prepared, nsga: NsgaFront, eps: EpsilonFront) -> PropellerSide:
    """The propeller baseline's eta_D and P_D at the mean speeds of the NSGA-II knee and of
    every refined target (``workflows.propulsion``), and a line on which forward branch the
    fronts' eta_E rests: the config's table or a resistance method."""
    from ..search import decision
    from ..search import front as fr
    from .propulsion import (comparison_baseline, comparison_line, comparison_record, forward_warning,
                             propeller_table)

    cfg = prep.config
    b, inst = comparison_baseline(cfg, prep.path)
    if b is None:
        return PropellerSide(None, {"propeller": None, "comparison_lines": [], "drag_forward": forward_warning(cfg)})
    method = inst["resistance_method"]
    knee = nsga.picks[nsga.picks["role"].str.contains("knee")].iloc[0]
    designs = [("NSGA-II knee", knee)]
    eps_knee = decision.knee_index(fr.minimised(eps.table, prep.problem.objectives)) if len(eps.table) else None
    for i, (_, row) in enumerate(eps.table.iterrows()):
        designs.append((str(row["target_id"]) + (" (knee)" if i == eps_knee else ""), row))
    records = {label: comparison_record(b, inst, row) for label, row in designs}
    lines = [comparison_line(b, row, "  " + label, method) for label, row in designs]
    note, at_knee = forward_warning(cfg), None
    if cfg.drag.forward_validity is None:  # the search's forward branch is the drag table's
        from .. import propulsion as pr
        from ..config.hull import hull_objects

        row = eps.table.iloc[eps_knee] if eps_knee is not None else knee
        v = float(row["steady_speed_mean_m_s"])
        hull, water, planing = hull_objects(cfg)
        at_knee = {"speed_m_s": v, "table_N": float(prep.space.template.drag(np.array([v]))[0]),
                   "method_N": float(pr.resistance(method, hull, water, np.array([v]), planing)["total_N"][0])}
        note = (f"forward branch: the config's drag table ({Path(cfg.drag.table).name}), not {method}: the fronts' "
                f"eta_E rests on it, the propellers' eta_D on {method} of the hull (R at the refined knee's "
                f"{v:.3g} m/s: {at_knee['table_N'] / 1e3:.3g} kN against {at_knee['method_N'] / 1e3:.3g} kN)")
    return PropellerSide(propeller_table(b), {"propeller": {"installation": inst, "designs": records,
                                                            "forward_resistance_at_knee": at_knee},
                                              "comparison_lines": lines, "drag_forward": note})


def _write(out: Path, prep: Prepared, nsga: NsgaFront, ref: Refinement, eps: EpsilonFront,
           verified: pd.DataFrame, summary: dict, started: float, progress: bool, propeller=None):
    """The run folder: tables, targets, run.json, propeller.csv (``propeller``: a config with
    ``hull:``), the figures and the explorer page."""
    from .. import plots
    from ..results import finish_run, run_folder, run_metadata, stage, write_table

    space, objectives, front = prep.space, prep.problem.objectives, nsga.front
    meta = run_metadata(prep.config.to_dict(), prep.config.ideal_drag.nsga2.seed)
    with run_folder(out) as run_dir:
        write_table(run_dir / RUN_FILES["history"], nsga.history)
        write_table(run_dir / RUN_FILES["pareto"], front.assign(pick=_pick_roles(front, nsga.picks)))
        write_table(run_dir / RUN_FILES["refined"], ref.rows)
        write_table(run_dir / RUN_FILES["eps_front"], eps.table)
        write_table(run_dir / RUN_FILES["curves"], curves_table(space, front, eps.table,
                                                                front[space.x_columns()].to_numpy(float), eps.X))
        if len(verified):
            write_table(run_dir / RUN_FILES["verified"], verified)
        if propeller is not None:
            write_table(run_dir / PROPULSION_FILES["propeller"], propeller)
        summary["targets"] = export_targets(run_dir, space, eps.table, eps.X, prep.config.to_dict(), objectives)

        def figures():
            with stage("plots", enabled=progress):
                plots.plot_ideal_drag(run_dir, name=out.name)
            write_explorer(run_dir, title=out.name)

        finish_run(run_dir, meta, summary, started, figures)
        check_interrupted()  # a signal whose exception a library swallowed: the folder is not kept


def _pick_roles(front, picks):
    roles = [""] * len(front)
    for _, p in picks.iterrows():
        match = np.flatnonzero((front["eval_index"] == p["eval_index"]).to_numpy())
        for i in match:
            roles[i] = p["role"]
    return roles


def summary_text(result: IdealDragResult, eps: pd.DataFrame) -> str:
    s = result.summary
    (m1, _), (m2, _) = [(o["metric"], o["sense"]) for o in s["objectives"]]
    n = s["nsga2"]
    r = s["refine"]
    hv = s["hypervolume"]
    lines = [
        f"{Path(s['config']).name}: ideal drag curve, objectives {m1} and {m2} (steady state, fast path)",
        f"curve family: {s['curve_family']}",
        f"free machine: {', '.join(s['free_machine']) or 'none (fixed)'}; "
        f"stern budget (mean cap fraction): {format_number(s['cap_fraction_mean_max']) if s['cap_fraction_mean_max'] is not None else 'none'}",
        f"NSGA-II: {n['n_eval']} designs ({n['generations']} generations of {n['population']}), "
        f"{100 * n['feasible_share']:.0f} % feasible, front of {n['front_size']}, {n['wall_time_s']:.1f} s",
        f"IPOPT epsilon-constraint sweep: {r['jobs']} targets ({r['ipopt_success']} converged): "
        f"{r['accepted']} results better than their start and kept, {r['jobs'] - r['accepted']} returned their start; "
        f"mean gain in {m1} {format_number(r['mean_gain'])}, largest {format_number(r['max_gain'])}; {r['wall_time_s']:.1f} s",
        "casadi model against the fast simulator on the refined designs (largest relative difference): "
        + ", ".join(f"{k} {v:.1e}" for k, v in r["max_abs_model_vs_fast_rel"].items()),
        f"hypervolume (same normalisation): NSGA-II {hv['nsga2']:.4f}, epsilon-constraint {hv['epsilon_constraint']:.4f}, "
        f"union {hv['union']:.4f}",
        warnings_line(s["warning_counts"]),
        "",
        f"{'target':<10} {m1:>22} {m2:>22} {'P_mav [kW]':>11}  machine",
    ]
    for _, row in eps.iterrows():
        mach = ", ".join(f"{k} = {format_number(float(row[k]))}" for k in s["free_machine"] if k in row)
        lines.append(f"{row['target_id']:<10} {format_number(float(row[m1])):>22} {format_number(float(row[m2])):>22} "
                     f"{format_number(float(row['steady_power_mean_kW'])):>11}  {mach or '-'}")
    v = result.verified
    if len(v):
        lines.append("")
        lines.append("reference integrator re-check (relative errors of casadi and of the fast simulator):")
        for tid, grp in v.groupby("target_id", sort=False):
            parts = []
            for _, g in grp.iterrows():
                if g["metric"] in ("steady_speed_mean_m_s", "steady_eta_effective", "steady_power_mean_kW"):
                    parts.append(f"{g['metric']} {format_number(g['reference'])} (casadi {g['casadi_rel_error']:+.1e}, "
                                 f"fast {g['fast_rel_error']:+.1e})")
            lines.append(f"  {tid} [{grp['role'].iloc[0]}]: " + "; ".join(parts))
    if s.get("comparison_lines"):
        lines.append("")
        lines.append("twin propellers (propeller.csv) at each design's mean speed:")
        lines += s["comparison_lines"]
    if s.get("drag_forward"):
        lines.append(s["drag_forward"])
    lines.append("")
    lines.append(f"wall time {s['wall_time_s']:.1f} s; target curves in {result.out}/targets/")
    return "\n".join(lines)


__all__ = ["IdealDragSpace", "prepare", "refine_front", "better", "choose_start", "ideal_drag",
           "export_targets", "curves_table", "IdealDragResult", "Refinement", "RUN_FILES", "summary_text",
           "search_front", "NsgaFront", "epsilon_front", "EpsilonFront", "hypervolumes", "verify_targets",
           "propeller_comparison", "PropellerSide"]
