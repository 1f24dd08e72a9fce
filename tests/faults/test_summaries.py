"""Summaries that mean what they say: a tolerance with an absolute floor (noise at zero is
not a disagreement), one hypervolume normalisation (the live bar's and the summary's
numbers are the same quantity, named), and times that add up after a resume."""
from __future__ import annotations

import re
import signal

import pandas as pd
import pytest


def _verify_module():
    from vibroopt.search import verify

    return verify


def test_noise_at_zero_is_within_the_verification_tolerance(monkeypatch):
    """A metric of ~1e-7 kW (zero up to round-off) in both simulators agrees; a real 10 %
    difference on a large value does not."""
    verify = _verify_module()

    class Space:
        def x_columns(self):
            return ["x0"]

        def decode(self, X):
            class D:
                n = len(X)

                def row(self, i):
                    return i

            return D(), None

    reference = {"power_input_mean_kW": 2.1e-7, "distance_m": 100.0, "speed_mean_m_s": 1.0}
    monkeypatch.setattr(verify, "run_reference", lambda designs, executor=None, **kw: [
        dict(reference, status="ok", wall_time_s=1.0) for _ in designs])
    picks = pd.DataFrame({"role": ["knee"], "eval_index": [0], "x0": [0.0], "power_input_mean_kW": [1.0e-7],
                          "distance_m": [100.0 * (1 + 5e-4)], "speed_mean_m_s": [1.1]})
    table = verify.verify(Space(), picks, metrics=["power_input_mean_kW", "distance_m", "speed_mean_m_s"])
    ok = dict(zip(table["metric"], table["within_tolerance"]))
    assert ok == {"power_input_mean_kW": True, "distance_m": True, "speed_mean_m_s": False}


@pytest.fixture
def resumed(cwd, running):
    """mid.yaml (14 generations) interrupted late, then resumed on a terminal: the first
    session's search is longer than the second session's wall time."""
    first = running("optimise", "mid.yaml", "--out", "mid", cwd=cwd, terminal=True)
    assert first.wait_for(r"gen(eration)? 1[0-2]\b", 180), first.err
    first.send(signal.SIGINT)
    code, _ = first.finish()
    if code == 0:
        pytest.skip("the search finished before the interrupt")
    assert (cwd / "mid.checkpoint.pkl").is_file()
    second = running("optimise", "mid.yaml", "--out", "mid", "--resume", cwd=cwd, terminal=True)
    code, _ = second.finish(timeout=300)
    assert code == 0, second.err[-2000:]
    return first, second


def test_times_add_up_after_a_resume(resumed):
    first, second = resumed
    m = re.search(r"wall time ([\d.]+) s \(search ([\d.]+) s", second.out)
    assert m, second.out
    wall, search = map(float, m.groups())
    assert search <= wall + 0.05, f"search {search} s is longer than the wall time {wall} s it is part of"


def test_the_live_bar_and_the_summary_show_one_hypervolume(resumed):
    _, second = resumed
    live = re.findall(r"HV ([\d.]+)", second.err)
    assert live, second.err[-1000:]
    m = re.search(r"hypervolume ([\d.]+)", second.out)
    assert m, second.out
    assert float(live[-1]) == pytest.approx(float(m.group(1)), abs=1.5e-3), (live[-1], m.group(1))
    assert "normalis" in second.out  # the summary names its normalisation
