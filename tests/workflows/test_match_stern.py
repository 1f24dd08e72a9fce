"""Phase 2 of the two-phase method: the surrogate recovers a held-out stern's geometry from
its own curve within its error; candidate indexes and tables are checked at the edge
(grids resampled or rejected, missing columns, NaNs); the command end to end."""
from __future__ import annotations

import copy
import importlib.util
import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from vibroopt.cli import main
from vibroopt.data import DATA_DIR
from vibroopt.physics.drag import DragCurve, resample
from vibroopt.physics.metrics import warning_counts
from vibroopt.design_flow.surrogate import (CurveSurrogate, geometry_sigma, holdout_recovery, leave_one_out, match,
                                       weighted_rms)
from vibroopt.workflows.match_stern import CandidateError, comparison_grid, read_candidates

ROOT = Path(__file__).resolve().parents[2]
STERNS = DATA_DIR / "sterns"
CONFIG = ROOT / "configs" / "match-stern-13m.yaml"
GEOMETRY = ["transom_immersion", "cavity_depth_m", "cavity_pitch_m"]


@pytest.fixture(scope="module")
def family():
    """The example set's generator (scripts/make_example_sterns.py)."""
    spec = importlib.util.spec_from_file_location("make_example_sterns", ROOT / "scripts" / "make_example_sterns.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def example(family):
    grid = comparison_grid((-8.0, 8.0), 0.25)
    cands = family.make_candidates()
    G = np.array([[c[3][g] for g in GEOMETRY] for c in cands])
    Y = np.array([resample(DragCurve(c[2], c[4]), grid).force[0] for c in cands])
    return grid, G, Y


def test_shipped_set_is_what_the_script_makes(family, tmp_path):
    family.write_set(tmp_path)
    for f in ["candidates.csv"] + [f"tables/S{i:02d}.csv" for i in (1, 17, 30)]:
        assert (tmp_path / f).read_text() == (STERNS / f).read_text(), f


def test_recovers_a_held_out_geometry_from_its_own_curve_within_the_surrogate_error(example, family):
    grid, G, Y = example
    W = np.ones(grid.size)
    lo, hi = G.min(axis=0), G.max(axis=0)
    # an interior candidate, held out: the surrogate never sees it
    i = int(np.argmin(np.max(np.abs((G - (lo + hi) / 2) / (hi - lo)), axis=1)))
    keep = np.arange(len(G)) != i
    sur = CurveSurrogate.fit(G[keep], Y[keep], lo=lo, hi=hi)
    loo_err = weighted_rms(sur.predict(G[i:i + 1])[0] - Y[i], W)
    order = np.argsort(weighted_rms(Y[keep] - Y[i], W))
    res = match(sur, Y[i], W, np.vstack([sur.scale(G[keep][order[:5]]), np.full((1, 3), 0.5)]))
    sigma = geometry_sigma(sur, res.scaled, W, loo_err)
    z = (res.scaled - sur.scale(G[i])[0]) / sigma
    assert np.all(np.abs(z) <= 2.0), (z, res.geometry, G[i])
    assert np.all(np.abs(res.scaled - sur.scale(G[i])[0]) <= 0.15)
    # the stern the recovered geometry really is (the generator, no scatter) matches the
    # held-out curve within twice the surrogate's own error there
    true = family.stern_drag(grid, *res.geometry)
    assert weighted_rms(true - Y[i], W) <= 2.0 * loo_err + 1e-9


def test_holdout_recovery_over_the_whole_set(example):
    grid, G, Y = example
    _, rel, z, loo = holdout_recovery(G, Y, np.ones(grid.size), starts=3)
    assert np.max(np.abs(z)) <= 3.0
    assert np.median(np.abs(rel[:, 0])) <= 0.05  # transom immersion: the best-identified parameter
    assert np.allclose(loo, weighted_rms(leave_one_out(G, Y) - Y, np.ones(grid.size)))


# ---------------------------------------------------------------------------------------
# input at the edge


def _index(tmp_path, rows, header="stern,table,transom_immersion,cavity_depth_m,cavity_pitch_m"):
    path = tmp_path / "cands.csv"
    path.write_text(header + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return path


def _table(tmp_path, name, grid, sid="S"):
    v = np.asarray(grid, dtype=float)
    f = np.where(v > 0, 300 * v**2, np.where(v < 0, -1200 * v**2, 0.0))
    DragCurve(v, f).to_csv(tmp_path / name, header=f"test stern {sid}")
    return name


@pytest.fixture
def five_tables(tmp_path):
    names = [_table(tmp_path, f"t{i}.csv", np.linspace(-8, 8, 17)) for i in range(5)]
    rows = [f"S{i},{n},{0.3 + 0.1 * i},{0.05 * (i + 1)},{0.5 + 0.3 * (i % 3)}" for i, n in enumerate(names)]
    return names, rows


def test_tables_on_other_grids_are_resampled_or_rejected(tmp_path, five_tables):
    names, rows = five_tables
    rows[2] = rows[2].replace(names[2], _table(tmp_path, "fine.csv", np.linspace(-8, 8, 33)))
    grid = comparison_grid((-8, 8), 1.0)
    c = read_candidates(_index(tmp_path, rows), GEOMETRY, grid=grid, policy="resample")
    assert list(c.resampled) == [False, False, True, False, False]
    assert c.on_grid.shape == (5, 17)
    with pytest.raises(CandidateError) as err:
        read_candidates(_index(tmp_path, rows), GEOMETRY, grid=grid, policy="reject")
    msg = str(err.value)
    assert "line 4 (stern 'S2')" in msg and "another speed grid" in msg and "grid_policy: resample" in msg
    # a table that does not cover the comparison range: always rejected
    rows[1] = rows[1].replace(names[1], _table(tmp_path, "short.csv", np.linspace(-6, 6, 13)))
    with pytest.raises(CandidateError, match=r"line 3 \(stern 'S1'\): table short.csv spans -6 .. 6 m/s"):
        read_candidates(_index(tmp_path, rows), GEOMETRY, grid=grid)


def test_missing_geometry_columns_and_nans_are_clear_errors(tmp_path, five_tables):
    names, rows = five_tables
    grid = comparison_grid((-8, 8), 1.0)
    path = _index(tmp_path, [",".join(r.split(",")[:-1]) for r in rows],
                  header="stern,table,transom_immersion,cavity_depth_m")
    with pytest.raises(CandidateError) as err:
        read_candidates(path, GEOMETRY, grid=grid)
    assert "missing geometry column cavity_pitch_m" in str(err.value) and str(path) in str(err.value)
    bad = list(rows)
    bad[3] = bad[3].rsplit(",", 1)[0] + ",nan"
    with pytest.raises(CandidateError, match=r"line 5 \(stern 'S3'\): cavity_pitch_m: must be a finite number, got 'nan'"):
        read_candidates(_index(tmp_path, bad), GEOMETRY, grid=grid)
    bad = list(rows)
    bad[0] = bad[0].replace("0.3,", "abc,", 1)
    with pytest.raises(CandidateError, match=r"line 2 \(stern 'S0'\): transom_immersion: not a number \('abc'\)"):
        read_candidates(_index(tmp_path, bad), GEOMETRY, grid=grid)
    bad = list(rows)
    bad[4] = bad[4].replace(names[4], "nowhere.csv")
    with pytest.raises(CandidateError, match="table: file 'nowhere.csv' not found"):
        read_candidates(_index(tmp_path, bad), GEOMETRY, grid=grid)
    (tmp_path / "broken.csv").write_text("velocity_m_s,force_N\n-1,-5\n0,0\n1,-2\n", encoding="utf-8")
    bad = list(rows)
    bad[1] = bad[1].replace(names[1], "broken.csv")
    with pytest.raises(CandidateError, match=r"line 3 \(stern 'S1'\): drag table .*broken.csv: line 4:"):
        read_candidates(_index(tmp_path, bad), GEOMETRY, grid=grid)
    with pytest.raises(CandidateError, match="appears twice"):
        read_candidates(_index(tmp_path, rows + [rows[0]]), GEOMETRY, grid=grid)


# ---------------------------------------------------------------------------------------
# the command


def test_match_stern_command_on_the_shipped_config(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["match-stern", str(CONFIG), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "recommended geometry" in text and "leave-one-out" in text
    for name in ("run.json", "candidates.csv", "curves.csv", "weights.csv", "surrogate_loo.csv", "propagation.csv",
                 "recommendation.json", "stern_candidates.png", "stern_surrogate.png"):
        assert (out / name).is_file(), name
    # the warnings line: the target, every candidate and the recommended stern
    [line] = [row for row in text.splitlines() if row.startswith("warnings (")]
    candidates = warning_counts(pd.read_csv(out / "candidates.csv", keep_default_na=False)["warnings"])
    recommended = warning_counts([json.loads((out / "recommendation.json").read_text())["warnings"]])
    assert line.startswith("warnings (target / candidates / recommended): ")
    assert line.endswith("none") == (not candidates and not recommended)
    shown = {} if line.endswith("none") else dict(p.split(": ") for p in line.split("): ", 1)[1].split("; "))
    for code in {**candidates, **recommended}:
        assert shown[code].split(" / ")[1:] == [str(candidates.get(code, 0)), str(recommended.get(code, 0))]


def test_match_stern_command_reports_a_bad_index_in_one_line(tmp_path, capsys):
    data = yaml.safe_load(CONFIG.read_text())
    shutil.copytree(STERNS, tmp_path / "sterns")
    index = tmp_path / "sterns" / "candidates.csv"
    index.write_text(index.read_text().replace("S07,tables/S07.csv,0.7395", "S07,tables/S07.csv,"), encoding="utf-8")
    data = copy.deepcopy(data)
    data["match_stern"]["candidates"] = str(index)
    data["drag"]["table"] = str(STERNS / "ideal_target_13m.csv")
    path = tmp_path / "cfg.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    assert main(["match-stern", str(path), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "stern 'S07'" in err and "transom_immersion: not a number" in err
    assert "\n" not in err and not (tmp_path / "run").exists()
