"""Atomic writes, run metadata and run folders that leave nothing behind on failure."""
from __future__ import annotations

import json
import math
import time
from datetime import datetime

import numpy as np
import pandas as pd
import pytest

import vibroopt
from vibroopt import results


def leftovers(folder):
    """Names in ``folder`` that a write or a run left behind besides its results."""
    return sorted(p.name for p in folder.iterdir() if ".tmp" in p.name or ".partial-" in p.name or ".old-" in p.name)


# ---------------------------------------------------------------------------------------
# atomic files


def test_write_json_is_strict_json(tmp_path):
    path = results.write_json(tmp_path / "m.json", {
        "a": np.float64(1.5), "b": np.int64(3), "c": math.nan, "d": -math.inf, "e": np.arange(3),
        "nested": {"f": [np.float32(0.25), None]},
    })
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {"a": 1.5, "b": 3, "c": None, "d": None, "e": [0, 1, 2],
                                "nested": {"f": [0.25, None]}}
    assert leftovers(tmp_path) == []


def test_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = results.write_json(tmp_path / "m.json", {"old": 1})
    with pytest.raises(TypeError):
        results.write_json(path, {"new": object()})  # not serialisable: fails before writing
    with pytest.raises(RuntimeError):
        with results.atomic_path(path) as tmp:
            tmp.write_text("half a file")
            raise RuntimeError("crash while writing")
    assert json.loads(path.read_text()) == {"old": 1}
    assert leftovers(tmp_path) == []


def test_atomic_path_replaces_on_success(tmp_path):
    path = tmp_path / "x.txt"
    path.write_text("old")
    with results.atomic_path(path) as tmp:
        assert tmp.parent == path.parent and tmp != path
        tmp.write_text("new")
        assert path.read_text() == "old"  # nothing visible until the block ends
    assert path.read_text() == "new"
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("name", ["t.csv", "t.parquet"])
def test_write_table_round_trips_by_suffix(tmp_path, name):
    df = pd.DataFrame({"time_s": np.linspace(0, 1, 11), "hull_speed_m_s": np.sin(np.arange(11.0))})
    path = results.write_table(tmp_path / name, df)
    back = results.read_table(path)
    pd.testing.assert_frame_equal(back, df)
    if name.endswith(".parquet"):
        assert path.read_bytes()[:4] == b"PAR1"
    assert leftovers(tmp_path) == []


def test_write_table_refuses_other_suffixes(tmp_path):
    with pytest.raises(ValueError, match=r"\.csv or \.parquet"):
        results.write_table(tmp_path / "t.xlsx", pd.DataFrame({"a": [1]}))
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------------------
# metadata


def test_run_metadata_keys():
    config = {"vessel": {"mass": 7000.0}}
    meta = results.run_metadata(config, seed=7)
    assert set(meta) == {"vibroopt_version", "versions", "python", "platform", "created_utc", "config", "seed",
                         "versions_against_constraints"}
    assert meta["vibroopt_version"] == vibroopt.__version__
    assert set(meta["versions"]) == {"numpy", "scipy", "pymoo", "casadi", "pandas", "pydantic"}
    assert meta["versions"]["numpy"] == np.__version__
    assert meta["config"] == config and meta["seed"] == 7
    assert datetime.fromisoformat(meta["created_utc"]).utcoffset().total_seconds() == 0
    json.dumps(meta, allow_nan=False)  # JSON-ready as it is
    assert results.run_metadata(None)["seed"] is None


# ---------------------------------------------------------------------------------------
# run folders


def test_run_folder_appears_only_when_complete(tmp_path):
    out = tmp_path / "runs" / "r1"
    with results.run_folder(out) as run:
        assert run.parent == out.parent and run.name.startswith("r1.partial-")
        results.write_json(run / results.METRICS_FILE, {"metrics": {}})
        assert not out.exists()
    assert json.loads((out / results.METRICS_FILE).read_text()) == {"metrics": {}}
    assert leftovers(out.parent) == []


def test_failing_run_leaves_no_folder(tmp_path):
    out = tmp_path / "r1"
    with pytest.raises(RuntimeError, match="simulation blew up"):
        with results.run_folder(out) as run:
            results.write_json(run / results.METRICS_FILE, {"metrics": {}})
            raise RuntimeError("simulation blew up")
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_failing_run_keeps_the_previous_run(tmp_path):
    out = tmp_path / "r1"
    with results.run_folder(out) as run:
        results.write_json(run / results.METRICS_FILE, {"run": 1})
    with pytest.raises(KeyboardInterrupt):
        with results.run_folder(out) as run:
            results.write_json(run / results.METRICS_FILE, {"run": 2})
            raise KeyboardInterrupt
    assert json.loads((out / results.METRICS_FILE).read_text()) == {"run": 1}
    with results.run_folder(out) as run:
        results.write_json(run / results.METRICS_FILE, {"run": 3})
    assert json.loads((out / results.METRICS_FILE).read_text()) == {"run": 3}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r1"]


def test_finish_run_writes_run_json_for_the_figures_and_again_with_their_time(tmp_path):
    seen = {}

    def figures():  # the figures read run.json: it must be there already
        seen.update(results.read_json(tmp_path / results.RUN_FILE))
        time.sleep(0.05)

    started = time.perf_counter()
    results.finish_run(tmp_path, {"seed": 7}, {"front_size": 3}, started, figures)
    final = results.read_json(tmp_path / results.RUN_FILE)
    assert seen["seed"] == 7 and seen["summary"]["front_size"] == 3
    assert final["summary"]["wall_time_s"] >= seen["summary"]["wall_time_s"] + 0.05
    assert final["summary"]["wall_time_s"] <= time.perf_counter() - started
    assert leftovers(tmp_path) == []


def test_warnings_line_counts_each_code_in_each_table():
    evaluated = pd.DataFrame({"warnings": ["", "outside_drag_data;static_overload", "static_overload", ""]})
    front = evaluated.iloc[[0, 2]]
    counts = results.warning_counts_of(evaluated=evaluated, front=front, other=pd.DataFrame({"x": [1]}))
    assert counts == {"evaluated": {"outside_drag_data": 1, "static_overload": 2},
                      "front": {"static_overload": 1}, "other": {}}
    assert results.warnings_line(counts) == ("warnings (evaluated / front / other): "
                                             "outside_drag_data: 1 / 0 / 0; static_overload: 2 / 1 / 0")
    clean = results.warning_counts_of(evaluated=evaluated.iloc[[0, 3]])
    assert results.warnings_line(clean) == "warnings (evaluated): none"


def test_run_folder_refuses_to_replace_other_folders(tmp_path):
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.tex").write_text("years of work")
    with pytest.raises(FileExistsError, match="not a vibroopt run folder"):
        with results.run_folder(precious):
            pytest.fail("the block must not run")
    assert (precious / "thesis.tex").read_text() == "years of work"
    file = tmp_path / "a_file"
    file.write_text("x")
    with pytest.raises(FileExistsError, match="not a folder"):
        results.check_replaceable(file)
    (tmp_path / "empty").mkdir()
    results.check_replaceable(tmp_path / "empty")  # an empty folder may be filled


@pytest.mark.parametrize("text", ["ok", 'failed: a, "quoted" reason'])
def test_csv_reads_back_as_pandas_wrote_it(tmp_path, text):
    # pyarrow writes it; a value that needs quotes goes through pandas' writer
    df = pd.DataFrame({"gear.eccentricity": [0.1, 1 / 3, np.nan], "n": [1, 2, 3], "feasible": [True, False, True],
                       "status": ["ok", text, "diverged"]})
    results.write_table(tmp_path / "t.csv", df)
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "t.csv"), df)
    assert not list(tmp_path.glob(".*"))  # no temporary left
