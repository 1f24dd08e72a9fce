"""The design search workflow: a config with ``search:`` and ``algorithm:`` in, a run folder out
(the files are named in ``results.SEARCH_FILES``; docs/optimisation.md describes them)."""
from __future__ import annotations

import importlib
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple, Callable, Optional

import numpy as np
import pandas as pd

from ..config.search import constraint_text
from ..explorer import write_explorer
from ..results import (BATCH_SUMMARY, PROPULSION_FILES, SEARCH_FILES, atomic_path, default_run_folder,
                       warning_counts_of, warnings_line, warnings_text)

PARETO = SEARCH_FILES["pareto"]
HISTORY = SEARCH_FILES["history"]
CONVERGENCE = SEARCH_FILES["convergence"]
DECISIONS = SEARCH_FILES["decisions"]
VERIFIED = SEARCH_FILES["verified"]
PAPER_POINTS = SEARCH_FILES["paper_points"]
PICKED_DRAG = SEARCH_FILES["picked_drag"]
RUN_JSON = SEARCH_FILES["run"]


@dataclass
class Prepared:
    """A validated search config and what the search is built from."""

    path: Path
    config: object
    space: object
    problem: object
    digest: str


@dataclass
class OptimiseResult:
    out: Path
    front: pd.DataFrame
    picks: pd.DataFrame
    verified: pd.DataFrame
    convergence: pd.DataFrame
    summary: dict
    text: str = ""
    paper: Optional[pd.DataFrame] = None
    extra: dict = field(default_factory=dict)


def checkpoint_path(out) -> Path:
    """Where the run's checkpoint lives while it runs: beside the run folder."""
    out = Path(out)
    return out.with_name(f"{out.name}.checkpoint.pkl")


def prepare(config_path, chunk_size: int = 128) -> Prepared:
    """Load and check a search config; raise ``ConfigError`` (one line) if it is not one."""
    from ..config import ConfigError, load_config
    from ..search.problem import DesignProblem
    from ..search.run import config_digest
    from ..search.variables import design_space

    path = Path(config_path)
    cfg = load_config(path)
    if cfg.search is None:
        raise ConfigError(f"{path}: search: missing required key (optimise needs a search: and an algorithm: section)")
    space = design_space(cfg)
    problem = DesignProblem(space, cfg.search, chunk_size=chunk_size)
    return Prepared(path, cfg, space, problem, config_digest(cfg.to_dict()))


# ---------------------------------------------------------------------------------------
# progress


def _progress(label: str, total: Optional[int], enabled: bool, checkpoint=None):
    """(stage, on_generation callback) showing generation, evaluations, feasible share and
    the hypervolume on the summary's normalisation; stops the search at an interrupt and
    records the checkpoint as what an interrupt keeps."""
    from ..results import Stage, check_interrupted, note_kept

    st = Stage(label, total, "generations", enabled)
    session = {"elapsed_at_start": 0.0}

    def on_generation(row):
        if row.get("resumed"):
            st.set(row["generation"])
            session["elapsed_at_start"] = float(row.get("elapsed_s", 0.0))
        else:
            st.update(1)
        hv = row.get("hypervolume_live", float("nan"))
        st.note(f"gen {row['generation']}, evals {row['n_eval']}, feasible {100 * row['feasible_share']:.0f} %, "
                + (f"HV {hv:.3f}" if math.isfinite(hv) else "HV -"))
        if checkpoint is not None:
            note_kept(f"the checkpoint {checkpoint} (generation {row['generation']})", ["--resume"])
        check_interrupted()

    on_generation.session = session
    return st, on_generation


# ---------------------------------------------------------------------------------------
# the paper's Table 3 designs under this model


def paper_designs() -> list:
    """The designs (N = 1 each) of the paper's Table 3 cases, in table order."""
    from .paper import case_configs

    return [cfg.to_design() for cfg in case_configs()]


def paper_points(problem, designs=None, evaluated=None) -> pd.DataFrame:
    """The paper's Table 3 designs: published values beside this model's fast figures.

    Also, per case, whether the design meets the search's constraints and how close its
    backward branch comes to the search's physical cap (max over the table of
    |F(v)| / cap(v), v < 0; > 1 is a stern beyond the cap). ``designs`` (``paper_designs``)
    and ``evaluated`` (their fast metrics, one table each) when computed elsewhere.
    """
    from ..search.batch import evaluate_each
    from ..search.variables import bluff_body_cap
    from .paper import paper_table3

    table = paper_table3()
    designs = paper_designs() if designs is None else designs
    evaluated = evaluate_each(designs, True) if evaluated is None else evaluated
    rows = []
    cap_cfg = problem.search.backward_config.cap
    for (_, case), design, metrics_table in zip(table.iterrows(), designs, evaluated):
        m = metrics_table.iloc[0]
        row = {"case": case["case"], "curve": case["curve"], "vessel_mass_kg": case["vessel_mass_kg"],
               "mass_ratio": float(design.mass_ratio[0]), "gear.eccentricity": float(design.eccentricity[0]),
               "gear.phase_deg": float(np.degrees(design.gear_phase[0]))}
        for name in ("eta_paper", "distance_m", "speed_mean_m_s", "power_mean_kW"):
            row[f"paper:{name}"] = case[name]
        row.update({k: m[k] for k in m.index})
        curve = design.drag
        v = curve.velocity[curve.velocity < 0]
        cap = bluff_body_cap(curve, v, cap_cfg)
        row["backward_over_cap_max"] = float(np.max(np.abs(curve.force[0][curve.velocity < 0]) / cap))
        rows.append(row)
    out = pd.DataFrame(rows)
    metrics = out.reindex(columns=list(m.index))
    dummy = problem.space.template.take(np.zeros(len(out), dtype=int))
    _, G, reason = problem.objectives_and_constraints(metrics, dummy)
    out["feasible"] = (np.maximum(G, 0).sum(axis=1) <= 0)
    out["failure"] = reason
    return out


def picked_drag(space, picks, references=()) -> Optional[pd.DataFrame]:
    """Drag curves of the picked designs on the shared grid, with the base branch, the cap
    and shipped ``references`` (names such as "fid7", resampled on the grid); None when the
    backward branch is not searched."""
    if space.backward is None or picks.empty:
        return None
    from ..physics.drag import mirrored_forward, resample

    X = picks[space.x_columns()].to_numpy(dtype=float)
    curve, _, _ = space.drag(X)
    v = space.grid
    base = mirrored_forward(space.template.drag, v)[0] if space.mirror else resample(space.template.drag, v).force[0]
    table = pd.DataFrame({"velocity_m_s": v, "cap_N": np.where(v < 0, space.cap, np.nan), "base_N": base})
    from ..data import data_path
    from ..physics.drag import DragCurve

    for ref in references:
        table[f"reference:{ref}"] = resample(DragCurve.from_csv(data_path(ref)), v).force[0]
    for i, role in enumerate(picks["role"]):
        table[f"design:{role}"] = curve.force[i]
    return table


#: the propeller columns beside each design (workflows.propulsion.with_propeller)
PROPELLER_COLUMNS = ("propeller_speed_m_s", "propeller_eta_D", "propeller_power_delivered_kW", "propeller_valid")

ACTIVE_G = -0.02  # a front design with g > this is "at" the limit (g is normalised by it)


def constraint_stats(history: pd.DataFrame, front: pd.DataFrame, problem) -> dict:
    """Per constraint: its limit, the share of evaluated designs violating it, and the
    share of the front at the limit (g > ACTIVE_G), which says which limits bind."""
    out = {}
    for name, limit in problem.constraints:
        col = f"g:{name}"
        g = history[col].to_numpy(dtype=float)
        gf = front[col].to_numpy(dtype=float) if len(front) else np.array([])
        active = gf > ACTIVE_G
        if name == "time_outside_data_frac_max" and len(front):  # absolute form: at 0 means inside
            active &= front["time_outside_data_frac"].to_numpy(dtype=float) > 0
        out[name] = {"limit": limit, "violated_share": float((g > 0).mean()) if g.size else 0.0,
                     "active_on_front_share": float(active.mean()) if gf.size else 0.0}
    failed = history["g:simulation_ok"].to_numpy(dtype=float) > 0
    out["simulation_ok"] = {"limit": True, "violated_share": float(failed.mean()) if failed.size else 0.0,
                            "active_on_front_share": 0.0}
    return out


def plot_color(problem) -> str:
    """The quantity the front is coloured by: a third objective, else the mean power."""
    metrics = [m for m, _ in problem.objectives]
    if len(metrics) > 2:
        return metrics[2]
    return "power_mean_kW" if problem.transient else "steady_power_mean_kW"


# ---------------------------------------------------------------------------------------
# the workflow


def _checkpoint(out, resume: bool) -> Path:
    """The run's checkpoint: it must exist to resume; a fresh run removes an old one."""
    from ..search.run import ResumeError

    ckpt = checkpoint_path(out)
    if resume and not ckpt.exists():
        raise ResumeError(f"--resume: no checkpoint {ckpt} (the run never started, or it completed); "
                          "run without --resume")
    if ckpt.exists() and not resume:
        ckpt.unlink()  # a fresh run: an old checkpoint would only be confusing
    return ckpt


def optimise(config_path, out=None, *, resume: bool = False, progress: bool = True,
             evaluate: Callable | None = None, executor=None, stop_after: int | None = None,
             prepared: Prepared | None = None) -> Optional[OptimiseResult]:
    """Run the search of a config and write its run folder. See the module docstring.

    Parameters
    ----------
    config_path : path of a YAML config with ``search:`` and ``algorithm:``
    out : run folder (default ``results/<config stem>``)
    resume : continue from ``OUT.checkpoint.pkl`` when it exists
    progress : show a progress bar on stderr
    evaluate : callable(design, transient) -> DataFrame, the simulator (default: the fast
        one in this process); ``batch`` passes a distributed one
    executor : where the side jobs run, the reference re-simulations, the paper's Table 3
        designs and the front's periods (default: this process's worker pool,
        ``verify.LocalPool``)
    stop_after : stop after this many generations in total without writing the run
        folder (the checkpoint stays; for tests of resume). Returns None then.
    """
    from ..results import check_replaceable
    from ..search.run import run_search
    from ..search.verify import LocalPool

    started = time.perf_counter()
    times = {}
    jobs = executor if executor is not None else LocalPool()
    if executor is None:  # the workers start (and load the kernels) while this process reads the config
        from ..simulate import pool

        pool.start()
    prep = prepared or prepare(config_path)
    cfg, space, problem = prep.config, prep.space, prep.problem
    out = Path(out) if out is not None else default_run_folder(config_path)
    check_replaceable(out)
    ckpt = _checkpoint(out, resume)

    algo = cfg.algorithm
    ahead = _start_ahead(prep, jobs)  # on the pool before (and between) the generations
    if evaluate is None and executor is None and jobs.n_workers > 1:
        # a generation in a block a worker; this process computes none (it needs no kernels,
        # and a block here would wait on this process's own share of a busy machine)
        from ..search.batch import ChunkedEvaluator

        evaluate = ChunkedEvaluator(jobs, problem.chunk_size, n_parts=jobs.n_workers)
    importlib.import_module("vibroopt.plots")  # ~1 s of matplotlib while the pool's server loads the kernels
    times["startup"] = time.perf_counter() - started
    bar, on_generation = _progress(f"optimise {Path(config_path).name}", algo.max_generations, progress,
                                   ckpt if progress else None)  # batch notes what it keeps itself
    with bar:
        state = run_search(problem, algo, digest=prep.digest, checkpoint=ckpt, resume=resume,
                           evaluate=evaluate, on_generation=on_generation, stop_after=stop_after,
                           atomic=atomic_path)
    if not state.finished:
        return None
    times["search"] = time.perf_counter() - started - times["startup"]

    decided = decide(prep, state, jobs, progress, ahead=ahead, verify=False, times=times)
    summary, decided = _write(out, prep, state, decided, started, progress, on_generation.session["elapsed_at_start"],
                              times)
    ckpt.unlink(missing_ok=True)
    result = OptimiseResult(out, decided.front, decided.picks, decided.verified, decided.convergence, summary,
                            paper=decided.paper)
    result.text = summary_text(result, space)
    return result


def _start_ahead(prep: Prepared, jobs) -> dict:
    """What does not need the search, started before it: ``paper``, a future of the paper's
    Table 3 designs and the future of their fast figures (built in a thread of this
    process, which mostly waits for the workers while the search runs; evaluated on the
    pool)."""
    from concurrent.futures import ThreadPoolExecutor

    from ..search.batch import evaluate_each, submit

    if not prep.config.search.compare_paper_table3:
        return {}

    def build():
        designs = paper_designs()
        return designs, submit(jobs, evaluate_each, designs, True)

    thread = ThreadPoolExecutor(1, thread_name_prefix="vibroopt-table3")
    future = thread.submit(build)
    thread.shutdown(wait=False)
    return {"paper": future}


def _result(future):
    """A future's result, or the exception it raised (a side result must not stop the run)."""
    try:
        return future.result()
    except Exception as exc:  # noqa: BLE001
        return exc


class Decided(NamedTuple):
    """What the finished search decided: its front, picks and their checks."""

    history: pd.DataFrame
    front: pd.DataFrame
    convergence: pd.DataFrame
    ideal: Optional[np.ndarray]    # the hypervolume's normalisation (minimised objectives)
    nadir: Optional[np.ndarray]
    picks: pd.DataFrame
    verified: pd.DataFrame         # the reference integrator on the picks (long format)
    paper: Optional[pd.DataFrame]  # the paper's Table 3 designs under this model
    comparison: dict               # propulsion.search_comparison: the propeller beside the picks
    knee: Optional[pd.Series]      # the first pick
    knee_verified: pd.DataFrame
    pending: dict                  # futures still running: "verify" (the picks), "periods" (explorer)


def decide(prep: Prepared, state, executor=None, progress: bool = True, ahead: dict | None = None,
           verify: bool = True, times: dict | None = None) -> Decided:
    """The front of a finished search and its picks; the knee's astern sensitivity, their
    reference re-simulations and the front's periods (for the explorer) submitted to
    ``executor``; meanwhile the paper's Table 3 designs (``ahead["paper"]``: designs and
    their figures, from ``_start_ahead``) and the propeller beside the picks;
    then (``verify``) the picks verified, else their futures stay in ``pending`` (``_write``
    collects them after the figures, as the periods)."""
    from ..results import stage
    from ..search import decision
    from ..search import front as fr
    from ..search.batch import evaluate_chunk, submit
    from ..search.verify import LocalPool, picked_designs, submit_reference
    from .propulsion import astern_designs, knee_design, search_comparison

    cfg, space, problem = prep.config, prep.space, prep.problem
    jobs = executor if executor is not None else LocalPool()
    objectives = problem.objectives
    history = state.history_table()
    front = fr.pareto_front(history, objectives, space.x_columns())
    conv, ideal, nadir = fr.convergence(history, objectives)
    search = cfg.search
    picks = decision.pick(front, objectives, search.decision.pseudo_weights, search.decision.verify_extremes)
    pending = {"verify": None, "periods": None}
    astern = None
    if len(picks):  # first: needed first, and short
        astern = submit(jobs, evaluate_chunk, astern_designs(knee_design(space, picks))[1], True, problem.chunk_size)
    if len(picks) and search.decision.verify:  # then the longest jobs
        pending["verify"] = submit_reference(picked_designs(space, picks), jobs)
    pending["periods"] = _submit_periods(space, front, picks, jobs)
    paper = None
    ahead = ahead if ahead is not None else _start_ahead(prep, jobs)
    busy = " (the picks' reference runs on the workers meanwhile: verification)" if pending["verify"] else ""
    clock = time.perf_counter()
    if "paper" in ahead:
        with stage("the paper's Table 3 designs under this model" + busy, enabled=progress):
            designs, future = ahead["paper"].result()
            paper = paper_points(problem, designs, future.result())
    with stage("the propeller beside the picks, the knee's astern sensitivity" + busy, enabled=progress):
        comparison = search_comparison(cfg, space, front, picks, pd.DataFrame(),
                                       sensitivity=_result(astern) if astern is not None else None)
    if times is not None:
        times["table3_propeller"] = time.perf_counter() - clock
    picks = comparison["picks"]
    knee = picks.iloc[0] if len(picks) else None
    decided = Decided(history, comparison["front"], conv, ideal, nadir, picks, pd.DataFrame(), paper, comparison,
                      knee, pd.DataFrame(), pending)
    return verify_picks(prep, decided, progress) if verify else decided


def _submit_periods(space, front: pd.DataFrame, picks: pd.DataFrame, jobs) -> Optional[dict]:
    """The explorer's periods of the front (fast, in a block per worker) and of the picks
    (reference integrator), submitted to ``jobs``; None when the front is empty."""
    from ..explorer.build import PERIOD_SAMPLES, period_jobs
    from ..search.batch import submit

    cols = space.x_columns()
    if front.empty or not set(cols) <= set(front.columns):
        return None
    design, _ = space.decode(front[cols].to_numpy(dtype=float))
    guess = front["steady_speed_mean_m_s"].to_numpy(dtype=float)
    parts = max(getattr(jobs, "n_workers", 2), 1)
    fast = [submit(jobs, fn, *args) for fn, args in period_jobs(design, guess, PERIOD_SAMPLES, parts)]
    ref = {}
    rows = {int(k): i for i, k in enumerate(front["eval_index"].astype(int))}
    for idx in picks["eval_index"].astype(int) if len(picks) else ():
        i = rows.get(int(idx))
        if i is not None and int(idx) not in ref and np.isfinite(guess[i]):
            ref[int(idx)] = submit(jobs, _reference_period_job, design.row(i), float(guess[i]), PERIOD_SAMPLES)
    return {"fast": fast, "reference": ref}


def _reference_period_job(design, guess, samples):
    """``explorer.period.reference_period``, its failure returned rather than raised."""
    from ..explorer.period import reference_period

    try:
        return reference_period(design, guess, samples=samples)
    except (FloatingPointError, ValueError, RuntimeError, AttributeError) as exc:
        return exc


def verify_picks(prep: Prepared, decided: Decided, progress: bool = True) -> Decided:
    """The reference re-simulations of the picks collected (progress while waiting) and
    compared with the fast figures, the propeller beside them."""
    from ..results import stage
    from ..search.verify import collect, compare
    from .propulsion import verified_with_propeller

    futures = decided.pending.get("verify")
    if not futures:
        return decided
    simulated = float(np.max(prep.space.template.duration))
    with stage(f"verify {len(futures)} picks with the reference integrator ({simulated:g} s simulated each)",
               total=len(futures), unit="designs", enabled=progress) as st:
        results = collect(futures, tick=st.tick, done=lambda: st.update(1))
    picks = decided.picks
    verified = compare(picks, results)
    baseline = decided.comparison["baseline"]
    if baseline is not None:
        verified = verified_with_propeller(verified, picks, baseline)
    knee_ver = verified[verified["role"] == picks.iloc[0]["role"]] if len(verified) else pd.DataFrame()
    return decided._replace(verified=verified, knee_verified=knee_ver)


def _explorer_periods(decided: Decided) -> Optional[dict]:
    """The periods submitted by ``_submit_periods``, collected (None: none submitted)."""
    from ..explorer.build import join_periods
    from ..search.verify import collect

    pending = decided.pending.get("periods")
    if pending is None:
        return None
    refs = pending["reference"]
    values = collect(list(refs.values()))
    return {"fast": join_periods(collect(pending["fast"])), "reference": dict(zip(refs, values))}


def _summary(prep: Prepared, state, decided: Decided, session_start: float) -> dict:
    """run.json's summary (its wall time is added when the folder is written);
    ``session_start``: the search time before this session (a resumed run)."""
    from ..search import front as fr
    from ..search.verify import TOLERANCE
    from .propulsion import forward_warning

    cfg, problem = prep.config, prep.problem
    algo, objectives = cfg.algorithm, problem.objectives
    history, front, conv, ideal, nadir, picks, verified, _, comparison, _, knee_ver, _ = decided
    n_eval = len(history)
    n_feas = int(history["feasible"].sum())
    hv = float(conv["hypervolume"].iloc[-1]) if len(conv) else 0.0
    ref = fr.reference_point(ideal, nadir) if ideal is not None else None
    ref_metric = dict(zip([m for m, _ in objectives], fr.to_metric(ref, objectives)[0].tolist())) if ref is not None else None
    summary = {
        "config": str(prep.path), "algorithm": algo.name, "population": algo.population,
        "generations": state.generation, "n_eval": n_eval, "n_feasible": n_feas,
        "feasible_share": n_feas / n_eval if n_eval else 0.0, "front_size": len(front),
        "hypervolume": hv, "hypervolume_reference_point": ref_metric,
        "hypervolume_normalisation": {"ideal": fr.to_metric(ideal, objectives)[0].tolist() if ideal is not None else None,
                                      "nadir": fr.to_metric(nadir, objectives)[0].tolist() if nadir is not None else None},
        "objectives": [{"metric": m, "sense": s} for m, s in objectives],
        "constraints": dict(problem.constraints), "transient": problem.transient,
        "plot_color": plot_color(problem),
        "search_time_s": state.elapsed_s,  # all sessions of a resumed run
        "search_time_session_s": state.elapsed_s - session_start,
        "sessions": state.sessions,  # > 1: the run was resumed from its checkpoint
        "verification_tolerance": TOLERANCE,
        **_verification_summary(knee_ver),
    }
    summary["constraint_stats"] = constraint_stats(history, front, problem)
    summary["warning_counts"] = warning_counts_of(history=history, front=front)
    summary["propeller"] = ({"installation": comparison["installation"], "picks": comparison["records"]}
                            if comparison["baseline"] is not None else None)
    summary["comparison_lines"] = comparison["lines"]
    summary["astern_sensitivity"] = comparison["sensitivity_line"]
    summary["drag_forward"] = forward_warning(cfg)
    summary["drag_forward_validity"] = cfg.drag.forward_validity  # per speed; None: the table's branch
    return summary


def _verification_summary(knee_ver: pd.DataFrame) -> dict:
    return {"knee_within_tolerance": bool(knee_ver["within_tolerance"].all()) if len(knee_ver) else None,
            "knee_max_rel_error": float(knee_ver["rel_error"].max()) if len(knee_ver) else None}


#: run.json's ``stage_times_s``: where the wall time went, in order
STAGES = {"startup": "imports, config, worker pool", "search": "the generations",
          "table3_propeller": "Table 3 designs, propeller and astern sensitivity",
          "tables": "front, picks and tables written", "plots": "figures",
          "verify_wait": "waiting for the picks' reference runs (on the workers since the search ended)",
          "explorer": "explorer page (with the front's periods)"}


#: the stages as the printed summary names them
STAGE_LABELS = {"startup": "startup", "search": "search", "table3_propeller": "Table 3 and propeller",
                "tables": "tables", "plots": "figures", "verify_wait": "waiting for the reference runs",
                "explorer": "explorer page"}


def _write(out: Path, prep: Prepared, state, decided: Decided, started: float, progress: bool,
           session_start: float = 0.0, times: dict | None = None):
    """The run folder: the tables and run.json, the figures (while the picks' reference runs
    and the front's periods finish on the workers), then the picks verified (verified.csv,
    metrics.json), the explorer page. Returns the run's summary and ``decided`` with its
    verification."""
    from .. import plots
    from ..physics.metrics import METRIC_NAMES
    from ..results import finish_run, run_folder, run_metadata, stage, write_json, write_table

    cfg, space, search = prep.config, prep.space, prep.config.search
    times = {} if times is None else times
    clock = time.perf_counter()
    history, front, conv, _, _, picks, verified, paper, comparison, knee, knee_ver, _ = decided
    summary = _summary(prep, state, decided, session_start)
    summary["stage_times_s"] = times
    meta = run_metadata(cfg.to_dict(), cfg.algorithm.seed)
    with run_folder(out) as run_dir:
        write_table(run_dir / HISTORY, history)
        write_table(run_dir / PARETO, front)
        write_table(run_dir / CONVERGENCE, conv)
        write_table(run_dir / DECISIONS, picks)
        if paper is not None:
            write_table(run_dir / PAPER_POINTS, paper)
        drag_table = picked_drag(space, picks, ("fid4", "fid7") if search.compare_paper_table3 else ())
        if drag_table is not None:
            write_table(run_dir / PICKED_DRAG, drag_table)
        if comparison["propeller"] is not None:
            write_table(run_dir / PROPULSION_FILES["propeller"], comparison["propeller"])
        if comparison["sensitivity"] is not None:
            write_table(run_dir / PROPULSION_FILES["astern_sensitivity"], comparison["sensitivity"])
        times["tables"] = time.perf_counter() - clock

        def figures():
            nonlocal decided
            clock = time.perf_counter()
            busy = " (the picks' reference runs on the workers meanwhile: verification)" if decided.pending.get("verify") else ""
            with stage("plots" + busy, enabled=progress):
                plots.plot_search(run_dir, name=out.name)
            times["plots"] = time.perf_counter() - clock
            clock = time.perf_counter()
            decided = verify_picks(prep, decided, progress)
            times["verify_wait"] = time.perf_counter() - clock
            knee_ver = decided.knee_verified
            summary.update(_verification_summary(knee_ver))
            if len(decided.verified):
                write_table(run_dir / VERIFIED, decided.verified)
            knee_metrics = {m: float(knee[m]) for m in METRIC_NAMES} if knee is not None else {}
            knee_ref = {r["metric"]: r["reference"] for _, r in knee_ver.iterrows()}
            summary["wall_time_s"] = time.perf_counter() - started
            knee_comparison = comparison["records"].get(knee["role"]) if knee is not None else None
            write_json(run_dir / SEARCH_FILES["metrics"], {"metrics": knee_metrics, "reference_metrics": knee_ref,
                                                           "comparison": knee_comparison, "info": summary,
                                                           "metadata": meta})
            clock = time.perf_counter()
            with stage("explorer page", enabled=progress):
                write_explorer(run_dir, title=out.name, periods=_explorer_periods(decided))
            times["explorer"] = time.perf_counter() - clock

        finish_run(run_dir, meta, summary, started, figures)
    return summary, decided


def format_number(value):
    """A number for a printed summary: 4 significant digits, '-' for None or non-finite."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    a = abs(value)
    return f"{value:.4g}" if (a == 0 or 1e-3 <= a < 1e6) else f"{value:.4e}"


def summary_text(result: OptimiseResult, space) -> str:
    """The printed summary: the run's figures, the picks, fast against reference."""
    s = result.summary
    lines = [
        f"{Path(s['config']).name}: {s['algorithm']}, population {s['population']}, {s['generations']} generations: "
        f"{s['n_eval']} designs evaluated, {s['n_feasible']} feasible ({100 * s['feasible_share']:.1f} %)",
        f"Pareto front: {s['front_size']} designs; hypervolume {s['hypervolume']:.4f} (normalised by the front's ideal "
        f"and nadir, as the live HV; reference point "
        + (", ".join(f"{k} = {format_number(v)}" for k, v in s["hypervolume_reference_point"].items())
           if s["hypervolume_reference_point"] else "none: no feasible design") + ")",
    ]
    stats = s.get("constraint_stats") or {}
    if stats:
        parts = [f"{constraint_text(name, v['limit'])} "
                 f"({100 * v['violated_share']:.1f} % / {100 * v['active_on_front_share']:.0f} %)"
                 for name, v in stats.items()]
        lines.append("constraints (designs violating / front at the limit): " + "; ".join(parts))
    lines.append(warnings_line(s.get("warning_counts") or {"history": {}, "front": {}}, labels=("evaluated", "front")))
    if result.front.empty:
        lines.append("no feasible design: nothing to pick or verify")
        return "\n".join(lines)
    params = [c for c in result.picks.columns if c not in space.x_columns() and (
        c in ("mass_ratio", "vessel.mass_kg") or c.startswith(("rotor.", "gear.", "drive.", "vessel.", "drag.")))]
    ver = result.verified
    obj = [o["metric"] for o in s["objectives"]]
    for _, pick in result.picks.iterrows():
        lines.append("")
        lines.append(f"{pick['role']} design (eval {int(pick['eval_index'])}): "
                     + ", ".join(f"{p} = {format_number(float(pick[p]))}" for p in params))
        if (s.get("comparison_lines") or {}).get(pick["role"]):
            lines.append(s["comparison_lines"][pick["role"]])
        rows = ver[ver["role"] == pick["role"]] if len(ver) else None
        cons = [m for m in ("bearing_static_safety", "bearing_life_L10h", "crank_speed_peak_rpm",
                            "hull_accel_peak_m_s2", "steady_power_mean_kW", "motor_torque_peak_Nm",
                            "time_outside_data_frac")]
        show = [m for m in dict.fromkeys(obj + ["speed_mean_m_s", "power_mean_kW", "steady_speed_mean_m_s",
                                                "steady_eta_effective"] + cons)
                if m in pick and np.isfinite(float(pick[m]))]
        width = max(len(m) for m in show)
        if rows is None or rows.empty:
            lines.append(f"  {'metric':<{width}}  {'fast':>12}   (not re-simulated: search.decision.verify is false)")
            lines += [f"  {m:<{width}}  {format_number(float(pick[m])):>12}" for m in show]
            continue
        lines.append(f"  {'metric':<{width}}  {'fast':>12}  {'reference':>12}  {'rel. error':>10}")
        for m in show:
            r = rows[rows["metric"] == m]
            if r.empty:
                continue
            r = r.iloc[0]
            lines.append(f"  {m:<{width}}  {format_number(r['fast']):>12}  {format_number(r['reference']):>12}  {r['rel_error']:>10.2e}")
        worst = rows.loc[rows["rel_error"].idxmax()]
        ok = bool(rows["within_tolerance"].all())
        lines.append(f"  all {len(rows)} metrics {'agree' if ok else 'DO NOT all agree'} within the fast simulator's "
                     f"tolerance (relative {s['verification_tolerance']:g}, absolute floor near zero; largest "
                     f"relative error {worst['rel_error']:.2e}, {worst['metric']})")
    lines.append("")
    for extra in (s.get("astern_sensitivity"), s.get("drag_forward")):
        if extra:
            lines.append(extra)
    stages = s.get("stage_times_s") or {}
    if stages:
        lines.append("where the time went: " + ", ".join(f"{STAGE_LABELS.get(k, k)} {v:.1f} s" for k, v in stages.items())
                     + " (run.json: summary.stage_times_s)")
    session = s.get("search_time_session_s", s["search_time_s"])
    resumed = (f"; {s['search_time_s']:.1f} s of search over {s['sessions']} sessions" if s.get("sessions", 1) > 1 else "")
    lines.append(f"wall time {s['wall_time_s']:.1f} s (search {session:.1f} s{resumed}); results in {result.out}/")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------
# many configs




class BatchResult(NamedTuple):
    summary: pd.DataFrame      # batch_summary.csv: one row per config
    runs: list                 # the OptimiseResult of each config, in order


def optimise_batch(config_paths, out_root=None, *, workers: int | None = None, scheduler: str | None = None,
                   resume: bool = False, progress: bool = True) -> BatchResult:
    """Run the searches of several configs at once, their evaluations on shared workers.

    Every config is validated before anything runs (the first invalid one raises
    ``ConfigError``). Each search runs in a thread of this process; its populations are
    evaluated on ``workers`` local processes, or on the Dask cluster at ``scheduler``, a
    chunk of designs per task; the reference re-simulations go to the same workers. Each
    config's run folder is ``OUT_ROOT/<config stem>``; the summary of all fronts is
    written to ``OUT_ROOT/batch_summary.csv`` and returned with the results.
    """
    from concurrent.futures import ThreadPoolExecutor

    from ..config import ConfigError
    from ..results import check_replaceable, write_table
    from ..search.batch import ChunkedEvaluator, executor

    paths = [Path(p) for p in config_paths]
    root = Path(out_root) if out_root is not None else Path("results")
    stems = [p.stem for p in paths]
    for i, stem in enumerate(stems):
        if stem in stems[:i]:
            raise ConfigError(f"{paths[i]}: two configs named {stem!r} would share the run folder {root / stem}")
    prepared = [prepare(p) for p in paths]
    outs = [root / stem for stem in stems]
    for out in outs:
        check_replaceable(out)
    started = time.perf_counter()
    with executor(workers, scheduler) as ex:
        chunks = {prep.problem.chunk_size for prep in prepared}
        evaluators = {cs: ChunkedEvaluator(ex, cs) for cs in chunks}
        from ..results import stage, wait_all

        from ..results import note_kept

        note_kept("the checkpoints beside the run folders (every finished generation)", ["--resume"])
        threads = ThreadPoolExecutor(max_workers=len(paths))
        try:
            with stage("batch", total=len(paths), unit="searches", enabled=progress) as bar:
                # --resume continues the runs that have a checkpoint and starts the others
                futures = [threads.submit(optimise, prep.path, out, resume=resume and checkpoint_path(out).exists(),
                                          progress=False,
                                          evaluate=evaluators[prep.problem.chunk_size], executor=ex, prepared=prep)
                           for prep, out in zip(prepared, outs)]
                results = wait_all(futures, bar, lambda i, r: bar.update(1))
        except BaseException:
            threads.shutdown(wait=False, cancel_futures=True)  # interrupted: the searches stop at their next generation
            raise
        threads.shutdown()
    rows = []
    for prep, res in zip(prepared, results):
        s = res.summary
        row = {"config": str(prep.path), "run_folder": str(res.out), "algorithm": s["algorithm"],
               "population": s["population"], "generations": s["generations"], "n_eval": s["n_eval"],
               "feasible_share": s["feasible_share"], "front_size": s["front_size"], "hypervolume": s["hypervolume"]}
        knee = res.verified[res.verified["role"].str.startswith("knee")] if len(res.verified) else pd.DataFrame()
        for j, o in enumerate(s["objectives"]):
            r = knee[knee["metric"] == o["metric"]] if len(knee) else pd.DataFrame()
            row[f"objective_{j + 1}"] = f"{o['sense']} {o['metric']}"
            row[f"knee_objective_{j + 1}_fast"] = float(r["fast"].iloc[0]) if len(r) else float("nan")
            row[f"knee_objective_{j + 1}_reference"] = float(r["reference"].iloc[0]) if len(r) else float("nan")
        row["knee_max_rel_error"] = s["knee_max_rel_error"]
        # the twin propellers at the knee's mean speed (configs with hull:)
        knee_pick = res.picks.iloc[0] if len(res.picks) else None
        for col in PROPELLER_COLUMNS:
            if knee_pick is not None and col in knee_pick:
                row[f"knee_{col}"] = knee_pick[col]
        row["warnings"] = warnings_text(s.get("warning_counts"))
        row["wall_time_s"] = s["wall_time_s"]
        rows.append(row)
    summary = pd.DataFrame(rows)
    root.mkdir(parents=True, exist_ok=True)
    write_table(root / BATCH_SUMMARY, summary)
    summary.attrs["wall_time_s"] = time.perf_counter() - started
    return BatchResult(summary, results)


def batch_text(summary: pd.DataFrame) -> str:
    """One line per config: the front, the knee's objectives fast and reference."""
    lines = []
    n_obj = len([c for c in summary.columns if c.startswith("objective_")])
    head = f"{'config':<32} {'evals':>6} {'feasible':>8} {'front':>5} {'HV':>6}"
    for j in range(n_obj):
        head += f"  {'knee obj ' + str(j + 1) + ' fast/ref':>26}"
    lines.append(head + f"  {'max rel err':>11} {'time [s]':>8}")
    for _, r in summary.iterrows():
        line = (f"{Path(r['config']).name:<32} {int(r['n_eval']):>6} {100 * r['feasible_share']:>7.1f}% "
                f"{int(r['front_size']):>5} {r['hypervolume']:>6.3f}")
        for j in range(n_obj):
            pair = f"{format_number(r[f'knee_objective_{j + 1}_fast'])}/{format_number(r[f'knee_objective_{j + 1}_reference'])}"
            line += f"  {pair:>26}"
        err = r["knee_max_rel_error"]
        line += f"  {err:>11.2e} {r['wall_time_s']:>8.1f}" if err == err and err is not None else f"  {'-':>11} {r['wall_time_s']:>8.1f}"
        lines.append(line)
    if "knee_propeller_eta_D" in summary:
        for _, r in summary.iterrows():
            if r.get("knee_propeller_eta_D") == r.get("knee_propeller_eta_D"):  # not NaN: the config has hull:
                valid = "" if bool(r.get("knee_propeller_valid", True)) else " (resistance method outside its validity)"
                lines.append(f"{Path(r['config']).name}: twin propellers at the knee's mean speed "
                             f"{format_number(r['knee_propeller_speed_m_s'])} m/s: eta_D "
                             f"{format_number(r['knee_propeller_eta_D'])}, P_D "
                             f"{format_number(r['knee_propeller_power_delivered_kW'])} kW{valid}")
    if "warnings" in summary:
        for _, r in summary.iterrows():
            lines.append(f"{Path(r['config']).name}: warnings (evaluated / front): {r['warnings']}")
    if len(summary) and all(summary[f"objective_{j + 1}"].nunique() == 1 for j in range(n_obj)):
        lines.append("; ".join(f"objective {j + 1}: {summary[f'objective_{j + 1}'].iloc[0]}" for j in range(n_obj)))
    else:
        for _, r in summary.iterrows():
            lines.append(f"{Path(r['config']).name}: " + "; ".join(
                f"objective {j + 1}: {r[f'objective_{j + 1}']}" for j in range(n_obj) if isinstance(r[f"objective_{j + 1}"], str)))
    return "\n".join(lines)


__all__ = ["optimise_batch", "BatchResult", "batch_text", "BATCH_SUMMARY", "optimise", "prepare", "paper_points", "checkpoint_path", "summary_text",
           "OptimiseResult", "Prepared", "PARETO", "HISTORY", "CONVERGENCE", "DECISIONS", "VERIFIED",
           "PAPER_POINTS", "RUN_JSON"]
