"""The generation loop: how the search proceeds and when it stops, apart from the problem.

pymoo's ask-and-tell interface: ``algorithm.setup(problem, termination=..., seed=...)``,
then per generation ``pop = algorithm.ask()``, the population evaluated in one call of the
vectorised simulator, its F and G handed back through pymoo's ``StaticProblem`` and
``algorithm.evaluator`` (so pymoo counts the evaluations), ``algorithm.tell(infills=pop)``.
Evaluating outside ``Problem._evaluate`` keeps every metric of every design (the history)
without storing tables on pymoo's individuals; ``DesignProblem._evaluate`` computes the
same F and G for anyone who calls ``minimize``.

Randomness: pymoo 0.6.2 draws everything from ``algorithm.random_state``, a numpy
``Generator`` seeded in ``setup``. The whole state (algorithm with its Generator,
population, termination, history of evaluated designs, hypervolume trace) is pickled
into the checkpoint after every generation, atomically; a run restarted from the
checkpoint continues exactly where it stopped, so it ends with the same front, bit for
bit, as one that was never interrupted. Checkpoints are pickles: load only your own.
"""
from __future__ import annotations

import hashlib
import importlib
import json
import os
import pickle
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Optional

import numpy as np
import pandas as pd

from . import front as fr
from .problem import DesignProblem
from ..config.search import ALGORITHMS, AlgorithmConfig

CHECKPOINT_VERSION = 2


class ResumeError(ValueError):
    """A checkpoint that cannot be resumed (other config, other version); one line."""


# ---------------------------------------------------------------------------------------
# the algorithm and its termination


def build_termination(cfg: AlgorithmConfig):
    """pymoo termination of the ``algorithm:`` section."""
    from pymoo.termination import get_termination
    from pymoo.termination.collection import TerminationCollection
    from pymoo.termination.default import DefaultMultiObjectiveTermination

    if cfg.generations is not None:
        return get_termination("n_gen", cfg.generations)
    t = cfg.termination
    if t.ftol is not None:
        return DefaultMultiObjectiveTermination(
            ftol=t.ftol, period=t.period, n_max_gen=t.n_gen or 10**9, n_max_evals=t.n_eval or 10**12)
    parts = []
    if t.n_gen is not None:
        parts.append(get_termination("n_gen", t.n_gen))
    if t.n_eval is not None:
        parts.append(get_termination("n_eval", t.n_eval))
    return parts[0] if len(parts) == 1 else TerminationCollection(*parts)


def _reference_directions(n_obj, population):
    """Das-Dennis directions, as many as fit in the population (NSGA-III, U-NSGA-III)."""
    from math import comb

    from pymoo.util.ref_dirs import get_reference_directions

    p = 1
    while comb(p + 1 + n_obj - 1, n_obj - 1) <= population:
        p += 1
    return get_reference_directions("das-dennis", n_obj, n_partitions=p)


def build_algorithm(cfg: AlgorithmConfig, n_obj: int):
    """The pymoo algorithm object of the ``algorithm:`` section (not yet set up)."""
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM

    module, name = ALGORITHMS[cfg.name]
    cls = getattr(importlib.import_module(module), name)
    op = cfg.operators
    mutation = PM(eta=op.mutation_eta) if op.mutation_prob is None else PM(eta=op.mutation_eta, prob=op.mutation_prob)
    kwargs = dict(pop_size=cfg.population, crossover=SBX(eta=op.crossover_eta, prob=op.crossover_prob),
                  mutation=mutation, eliminate_duplicates=op.eliminate_duplicates)
    if op.n_offsprings is not None:
        kwargs["n_offsprings"] = op.n_offsprings
    if cfg.name in ("nsga3", "unsga3"):
        kwargs["ref_dirs"] = _reference_directions(n_obj, cfg.population)
    return cls(**kwargs)


# ---------------------------------------------------------------------------------------
# state and checkpoints


@dataclass
class SearchState:
    """Everything a run needs to continue; pickled as the checkpoint."""

    algorithm: object
    digest: str
    seed: int
    history: list = field(default_factory=list)  # one DataFrame per generation
    trace: list = field(default_factory=list)    # one dict per generation
    elapsed_s: float = 0.0
    live_bounds: Optional[tuple] = None           # (ideal, nadir) for the live hypervolume
    sessions: int = 0                             # how many times the run was started/resumed
    version: int = CHECKPOINT_VERSION

    @property
    def generation(self) -> int:
        return len(self.history)

    @property
    def n_eval(self) -> int:
        return int(sum(len(h) for h in self.history))

    @property
    def finished(self) -> bool:
        return not self.algorithm.has_next()

    def history_table(self) -> pd.DataFrame:
        return pd.concat(self.history, ignore_index=True) if self.history else pd.DataFrame()


def config_digest(config_dict: dict) -> str:
    """A stable hash of the resolved config (what a checkpoint belongs to)."""
    text = json.dumps(config_dict, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _frame_pickles(state: SearchState) -> list:
    """Each generation's table pickled once (kept on the state): a checkpoint rewrites the
    earlier ones as bytes instead of pickling the whole history again every generation."""
    cache = state.__dict__.setdefault("_frame_pickles", [])
    del cache[len(state.history):]
    cache.extend(pickle.dumps(frame, protocol=pickle.HIGHEST_PROTOCOL) for frame in state.history[len(cache):])
    return cache


def save_checkpoint(path, state: SearchState, atomic: Callable | None = None) -> None:
    """Pickle the state to ``path`` atomically (temporary file, fsync, rename): the state
    without its history, then the history's tables pickled one by one. ``atomic``: how a
    file is written atomically, ``atomic(path)`` a context yielding the temporary path (a
    command's ``results.atomic_path``, whose cleanup an interrupt waits for); default
    ``_atomic_path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    frames = _frame_pickles(state)
    with (atomic or _atomic_path)(path) as tmp:
        with open(tmp, "wb") as fh:
            pickle.dump((replace(state, history=[]), frames), fh, protocol=pickle.HIGHEST_PROTOCOL)
            fh.flush()
            os.fsync(fh.fileno())


@contextmanager
def _atomic_path(path: Path):
    """A temporary file beside ``path``, moved onto it if the block succeeds, else removed."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def load_checkpoint(path, digest: str | None = None) -> SearchState:
    """The state pickled at ``path``; with ``digest``, check it belongs to that config."""
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            state = pickle.load(fh)  # noqa: S301 - our own checkpoint (see module doc)
        if isinstance(state, tuple) and len(state) == 2 and isinstance(state[0], SearchState):
            state, frames = state
            state.history = [pickle.loads(b) for b in frames]  # noqa: S301
            state._frame_pickles = list(frames)
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError) as exc:
        raise ResumeError(f"checkpoint {path} cannot be read ({type(exc).__name__}: {exc}); remove it to start afresh") from None
    if not isinstance(state, SearchState) or getattr(state, "version", None) != CHECKPOINT_VERSION:
        raise ResumeError(f"checkpoint {path} is not a vibroopt search checkpoint of this version; remove it")
    if digest is not None and state.digest != digest:
        raise ResumeError(f"checkpoint {path} belongs to another config (or another version of it); "
                          "run without --resume to start afresh")
    return state


# ---------------------------------------------------------------------------------------
# the loop


def new_state(problem: DesignProblem, cfg: AlgorithmConfig, digest: str) -> SearchState:
    algorithm = build_algorithm(cfg, problem.n_obj)
    algorithm.setup(problem, termination=build_termination(cfg), seed=cfg.seed, verbose=False)
    return SearchState(algorithm=algorithm, digest=digest, seed=cfg.seed)


def step(state: SearchState, problem: DesignProblem, evaluate: Callable | None = None) -> dict:
    """One generation: ask, evaluate the population in one call, tell. Returns its trace row."""
    from pymoo.problems.static import StaticProblem

    algorithm = state.algorithm
    started = time.perf_counter()
    pop = algorithm.ask()
    X = pop.get("X")
    table, F, G = problem.evaluate_table(X, evaluate)
    algorithm.evaluator.eval(StaticProblem(problem, F=F, G=G), pop)
    algorithm.tell(infills=pop)

    gen = state.generation + 1
    table.insert(0, "generation", gen)
    table.insert(1, "eval_index", np.arange(state.n_eval, state.n_eval + len(table)))
    state.history.append(table)
    state.elapsed_s += time.perf_counter() - started

    # live hypervolume: bounds fixed at the first generation with a feasible design
    Ff = _feasible_objectives(state, problem)
    hv = float("nan")
    if len(Ff):
        # the summary's normalisation (the front so far): the last generation's is the run's
        state.live_bounds = fr.bounds(Ff[fr.nondominated_mask(Ff)])
        hv = fr.hypervolume(Ff, *state.live_bounds)
    row = {"generation": gen, "n_eval": state.n_eval, "n_feasible": len(Ff),
           "feasible_share": len(Ff) / state.n_eval, "hypervolume_live": hv,
           "generation_feasible_share": float(table["feasible"].mean()), "elapsed_s": state.elapsed_s}
    state.trace.append(row)
    return row


def _feasible_objectives(state: SearchState, problem: DesignProblem) -> np.ndarray:
    """The minimised objectives of every feasible design so far, in history order (each
    generation's kept on the state, not the whole history concatenated every generation)."""
    cache = state.__dict__.setdefault("_feasible_F", [])
    del cache[len(state.history):]
    for frame in state.history[len(cache):]:
        cache.append(fr.minimised(frame[frame["feasible"].to_numpy(dtype=bool)], problem.objectives))
    return np.vstack(cache) if cache else np.empty((0, len(problem.objectives)))


def run_search(problem: DesignProblem, cfg: AlgorithmConfig, *, digest: str,
               checkpoint: str | Path | None = None, resume: bool = False,
               evaluate: Callable | None = None,
               on_generation: Callable[[dict], None] | None = None,
               stop_after: int | None = None, atomic: Callable | None = None) -> SearchState:
    """Run (or resume) a search to its termination; checkpoint after every generation.

    Parameters
    ----------
    problem : DesignProblem
    cfg : AlgorithmConfig
    digest : str
        ``config_digest`` of the resolved config (stored in and checked against the
        checkpoint).
    checkpoint : path, optional
        Where the state is pickled after each generation.
    resume : bool
        Continue from ``checkpoint`` if it exists (else start afresh).
    evaluate : callable(design, transient) -> DataFrame, optional
        The simulator (default: the fast one, in this process, in ``problem.chunk_size``
        blocks).
    on_generation : callable(dict), optional
        Called after each generation (and once on resume) with the trace row.
    stop_after : int, optional
        Return after this many generations in total, leaving the run unfinished (tests).
    atomic : callable(path) -> context of the temporary path, optional
        How the checkpoint is written atomically (``save_checkpoint``).
    """
    state = None
    if resume and checkpoint is not None and Path(checkpoint).exists():
        state = load_checkpoint(checkpoint, digest)
        if on_generation is not None and state.trace:
            on_generation(dict(state.trace[-1], resumed=True))
    if state is None:
        state = new_state(problem, cfg, digest)
    state.sessions += 1
    while not state.finished:
        if stop_after is not None and state.generation >= stop_after:
            break
        row = step(state, problem, evaluate)
        if checkpoint is not None:
            save_checkpoint(checkpoint, state, atomic)
        if on_generation is not None:
            on_generation(row)
    return state


def random_search(problem: DesignProblem, n: int, seed: int, evaluate: Callable | None = None) -> pd.DataFrame:
    """``n`` designs drawn uniformly in the box (numpy Generator seeded with ``seed``),
    evaluated like a generation: the baseline a search must beat."""
    rng = np.random.default_rng(seed)
    X = problem.space.sample(n, rng)
    table, _, _ = problem.evaluate_table(X, evaluate)
    table.insert(0, "generation", 1)
    return table


__all__ = ["ResumeError", "SearchState", "build_algorithm", "build_termination", "config_digest",
           "save_checkpoint", "load_checkpoint", "new_state", "step", "run_search", "random_search"]
