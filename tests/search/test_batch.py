"""``search.batch``: a search evaluated on local worker processes, a chunk of designs per
task, gives the history (and so the front) of the same search in one process."""
from __future__ import annotations

import importlib.util
from concurrent.futures import Future

import pandas as pd
import pytest

from vibroopt.search import batch
from vibroopt.search.run import run_search
from vibroopt.workflows.optimise import prepare

CHUNK = 5  # smaller than the population: every generation is several tasks


class Inline:
    """A synchronous executor that records the size of each task's chunk."""

    def __init__(self):
        self.sizes = []

    def submit(self, fn, design, *args):
        self.sizes.append(design.n)
        f = Future()
        f.set_result(fn(design, *args))
        return f


@pytest.fixture
def tiny(delta_config, write_config):
    delta_config["algorithm"].update(population=12, generations=2)
    return prepare(write_config(delta_config, "delta.yaml"), chunk_size=CHUNK)


def test_local_workers_give_the_in_process_search(tiny):
    alone = run_search(tiny.problem, tiny.config.algorithm, digest=tiny.digest)
    pool = batch.spawn_pool(1)  # one spawned worker: the chunks still leave this process
    try:
        spread = run_search(tiny.problem, tiny.config.algorithm, digest=tiny.digest,
                            evaluate=batch.ChunkedEvaluator(pool, CHUNK))
    finally:
        pool.shutdown()
    assert spread.n_eval == alone.n_eval == 24
    pd.testing.assert_frame_equal(spread.history_table(), alone.history_table(), check_exact=True)


def test_a_population_is_cut_into_the_problems_chunks(tiny):
    design, _ = tiny.space.decode(tiny.space.sample(12, __import__("numpy").random.default_rng(0)))
    ex = Inline()
    table = batch.ChunkedEvaluator(ex, CHUNK)(design, False)
    assert ex.sizes == [5, 5, 2]
    pd.testing.assert_frame_equal(table, tiny.problem.chunked_local(design, False), check_exact=True)


@pytest.mark.parametrize("transient", [False, True])
def test_a_design_s_row_does_not_depend_on_its_block(tiny, transient):
    """optimise cuts a generation into one block per worker (``ChunkedEvaluator`` with
    ``n_parts``): each row must be the one the problem's own chunks give, bit for bit,
    whatever its neighbours."""
    design, _ = tiny.space.decode(tiny.space.sample(12, __import__("numpy").random.default_rng(1)))
    ex = Inline()
    table = batch.ChunkedEvaluator(ex, 128, n_parts=2)(design, transient)
    assert ex.sizes == [6, 6]
    pd.testing.assert_frame_equal(table, tiny.problem.chunked_local(design, transient), check_exact=True)
    ex = Inline()
    batch.ChunkedEvaluator(ex, CHUNK, n_parts=4)(design, transient)
    assert ex.sizes == [3, 3, 3, 3]


@pytest.mark.skipif(importlib.util.find_spec("distributed") is not None, reason="the cluster extra is installed")
def test_a_scheduler_without_the_cluster_extra_names_it():
    with pytest.raises(ImportError, match=r"pip install -e \"\.\[cluster\]\""):
        with batch.executor(scheduler="tcp://127.0.0.1:8786"):
            pass
