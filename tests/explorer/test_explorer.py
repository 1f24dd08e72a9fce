"""The front explorer: its periods against the fast simulator, and the page in a real browser.

The run folder is a real tiny search (the public ``optimise`` workflow), so a change of the
run folder's schema fails here. The browser is Debian's chromium driven by Playwright
(``.ci/install-browser.sh``); without them the browser test is skipped, except in CI
(``CI`` set), where it fails. ``VIBROOPT_SCREENSHOTS=1`` writes the screenshots of
docs/figures/explorer/; ``VIBROOPT_EXPLORER_RUN=DIR`` points the browser test at an
existing run folder instead of the tiny one.
"""
from __future__ import annotations

import copy
import json
import os
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from vibroopt import results
from vibroopt.explorer import write_explorer
from vibroopt.explorer.build import FILES, explorer_data
from vibroopt.explorer.period import steady_period

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
SHOTS = Path(__file__).resolve().parents[2] / "docs" / "figures" / "explorer"

#: the paper's 13 m design on a 2 s profile (as tests/conftest.py), searched over the mass
#: ratio, gear, crank phase and a two-knot backward branch, under a bearing limit that
#: leaves some designs infeasible
TINY_SEARCH = {
    "vessel": {"mass": 7000.0},
    "rotor": {"mass": 500.0, "radius": 0.1, "phase_delta": 0.0, "n_split": 20},
    "gear": {"eccentricity": 0.3, "phase": 180.0},
    "drive": {"speed_rpm": 3000.0, "ramp_up_s": 0.5, "steady_s": 1.0, "ramp_down_s": 0.5, "ramp_shape": "linear"},
    "window": {"start_s": 1.0, "end_s": 1.1},
    "drag": {"points": {"velocity_m_s": [-8.0, -4.0, 0.0, 4.0, 8.0],
                        "force_N": [-60000.0, -15000.0, 0.0, 8000.0, 32000.0]}},
    "search": {
        "variables": {
            "mass_ratio": {"low": 10.0, "high": 22.0},
            "gear.eccentricity": {"low": 0.0, "high": 0.6},
            "gear.phase": {"low": 120.0, "high": 240.0},
            "rotor.phase_delta": {"low": 0.0, "high": 90.0},
            "drag.backward_knots": {"speeds_m_s": [1.0, 4.0], "low": 1.0, "high": 6.0},
        },
        "objectives": [{"metric": "steady_eta_effective", "sense": "max"}, {"metric": "distance_m", "sense": "max"}],
        "constraints": {"bearing_static_safety_min": 0.2},
        "decision": {"verify": False},
    },
    "algorithm": {"population": 24, "generations": 5, "seed": 1},
}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    from vibroopt.workflows.optimise import optimise

    root = tmp_path_factory.mktemp("explorer")
    path = root / "tiny.yaml"
    path.write_text(yaml.safe_dump(copy.deepcopy(TINY_SEARCH), sort_keys=False), encoding="utf-8")
    out = root / "tiny-run"
    optimise(path, out, progress=False)
    return out


def test_period_agrees_with_the_fast_simulator(run_dir):
    """Two methods, one orbit: the shooting's turn means are the fast simulator's figures."""
    front = results.read_table(run_dir / FILES["pareto"])
    from vibroopt.explorer.build import _space

    space = _space(results.read_json(run_dir / FILES["run"])["config"])
    design, _ = space.decode(front[space.x_columns()].to_numpy(dtype=float))
    per = steady_period(design, front["steady_speed_mean_m_s"].to_numpy())
    assert per["converged"].all()
    np.testing.assert_allclose(per["speed_mean_m_s"], front["steady_speed_mean_m_s"], rtol=2e-3)
    np.testing.assert_allclose(per["power_mean_kW"], front["steady_power_mean_kW"], rtol=2e-3)
    # the extremes of the hull speed over the period are the fast simulator's too
    np.testing.assert_allclose(per["hull_speed_m_s"].max(axis=1), front["hull_speed_max_m_s"], rtol=5e-3)
    assert np.all(per["crank_speed_rpm"].max(axis=1) <= front["crank_speed_peak_rpm"] * (1 + 1e-9))


def test_reference_integrator_gives_the_same_period(run_dir):
    """The vectorised shooting (RK4) and the reference's (DOP853) find one orbit."""
    from vibroopt.explorer.build import _space
    from vibroopt.explorer.period import reference_period

    front = results.read_table(run_dir / FILES["pareto"])
    space = _space(results.read_json(run_dir / FILES["run"])["config"])
    design, _ = space.decode(front[space.x_columns()].to_numpy(dtype=float)[:1])
    fast = steady_period(design, front["steady_speed_mean_m_s"].to_numpy()[:1], samples=90)
    ref = reference_period(design, front["steady_speed_mean_m_s"].iloc[0], samples=90)
    for key in ("hull_speed_m_s", "drag_force_kN", "crank_speed_rpm"):
        scale = np.abs(ref[key]).max()
        np.testing.assert_allclose(fast[key][0], ref[key], atol=1e-5 * scale, err_msg=key)


def test_circular_gears_turn_the_crank_at_the_drive_speed(run_dir):
    front = results.read_table(run_dir / FILES["pareto"])
    from vibroopt.explorer.build import _space

    space = _space(results.read_json(run_dir / FILES["run"])["config"])
    design, _ = space.decode(front[space.x_columns()].to_numpy(dtype=float)[:2])
    design = design.replace(eccentricity=np.zeros(design.n))
    per = steady_period(design, np.zeros(design.n))  # a poor start still converges
    assert per["converged"].all()
    np.testing.assert_allclose(per["crank_speed_rpm"], 3000.0, rtol=1e-12)
    assert per["crank_angle_deg"][0] == 0.0 and per["crank_angle_deg"][-1] == pytest.approx(360.0)


def test_page_is_one_offline_file_with_every_design(run_dir, tmp_path):
    page = write_explorer(run_dir, tmp_path / "page.html", reference=False)
    text = page.read_text(encoding="utf-8")
    assert page.stat().st_size <= 10e6
    assert not re.search(r"<script[^>]+src=|<link[^>]+href=", text)  # everything inline
    data = json.loads(re.search(r'id="explorer-data">(.*?)</script>', text, re.S).group(1).replace("<\\/", "</"))
    history = results.read_table(run_dir / FILES["history"])
    front = results.read_table(run_dir / FILES["pareto"])
    assert len(data["history"]["eval_index"]) == len(history)
    assert sum(data["history"]["on_front"]) == len(front)
    assert set(map(int, data["period"]["series"])) == set(front["eval_index"])
    assert data["columns"]["steady_speed_mean_m_s"]["unit"] == "m/s"
    assert data["columns"]["motor_torque_peak_Nm"]["unit"] == "N m"


# ---------------------------------------------------------------------------------------
# the browser


def _browser_or_skip():
    try:
        import playwright.sync_api  # noqa: F401
        have = CHROMIUM.exists()
    except ImportError:
        have = False
    if not have:
        reason = "chromium (/usr/bin/chromium) or playwright missing: run bash .ci/install-browser.sh"
        if os.environ.get("CI"):
            pytest.fail(reason + " (CI must run the browser test)")
        pytest.skip(reason)


def _numbers(line):
    """The number in a hover line 'label = value unit'."""
    m = re.search(r"= ([-+0-9.e]+)", line.replace("−", "-"))
    return float(m.group(1)) if m else None


#: the front design farthest on screen from every other design shown (markers that overlap
#: the mouse tie in plotly's hover; a design evaluated twice is its own twin)
ISOLATED = """((onlyFront) => {
  const H = explorer.data.history, n = H.eval_index.length, P = [];
  for (let i = 0; i < n; i++) P.push(explorer.pointPosition(i));
  let best = -1, far = -1;
  for (let i = 0; i < n; i++) {
    if (!H.on_front[i] || !isFinite(P[i].x) || !isFinite(P[i].y)) continue;
    let near = Infinity;
    for (let j = 0; j < n; j++) {
      if (H.eval_index[j] === H.eval_index[i] || (onlyFront && !H.on_front[j]) || !isFinite(P[j].x) || !isFinite(P[j].y)) continue;
      near = Math.min(near, Math.hypot(P[i].x - P[j].x, P[i].y - P[j].y));
    }
    if (near > far) { far = near; best = i; }
  }
  return [best, far];
})"""


def _screenshot(page, name, **options):
    """A screenshot for the docs, in 256 colours (a quarter of the size)."""
    from PIL import Image

    path = SHOTS / name
    page.screenshot(path=str(path), **options)
    Image.open(path).convert("RGB").quantize(256).save(path, optimize=True)


def test_explorer_in_a_browser(run_dir, tmp_path):
    _browser_or_skip()
    from playwright.sync_api import sync_playwright

    folder = Path(os.environ.get("VIBROOPT_EXPLORER_RUN") or run_dir)
    work = tmp_path / folder.name
    shutil.copytree(folder, work)
    # a propeller baseline beside the front (another workflow writes it; here a small one)
    pd.DataFrame({"speed_m_s": [1.0, 2.0, 3.0], "eta_D": [0.55, 0.6, 0.62],
                  "power_delivered_kW": [5.0, 30.0, 95.0]}).to_csv(work / FILES["propeller"], index=False)
    page_path = write_explorer(work)
    front = results.read_table(work / FILES["pareto"])
    shots = os.environ.get("VIBROOPT_SCREENSHOTS") == "1"
    if shots:
        SHOTS.mkdir(parents=True, exist_ok=True)

    with sync_playwright() as pw:
        ctx = pw.chromium.launch_persistent_context(tempfile.mkdtemp(dir=tmp_path), executable_path=str(CHROMIUM),
                                                    headless=True, args=FLAGS, viewport={"width": 1500, "height": 1350})
        try:
            page = ctx.new_page()
            page.set_default_timeout(120_000)  # a loaded 2-core CI machine parses 8 MB slowly
            errors, requests = [], []
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on("request", lambda r: requests.append(r.url) if not r.url.startswith(("file:", "data:", "blob:")) else None)
            page.goto(page_path.as_uri())
            page.wait_for_function("document.body.dataset.ready === '1'")
            assert errors == [] and requests == []
            if shots:
                _screenshot(page, "explorer-load.png", full_page=True)

            # hover: the label shows that design's variables and metrics as in its table row
            x, y = page.evaluate("[explorer.state.x, explorer.state.y]")
            # the front alone (the dominated and infeasible designs hidden by their check box)
            page.uncheck("#show-all")
            page.wait_for_function("!explorer.state.showAll")
            i, far = page.evaluate(ISOLATED, True)
            assert far > 6  # pixels: nothing else under the mouse
            evaluated = page.evaluate(f"explorer.data.history.eval_index[{i}]")
            row = front[front["eval_index"] == evaluated].iloc[0]
            pos = page.evaluate(f"explorer.pointPosition({i})")
            page.mouse.move(pos["x"] + 0.5, pos["y"] + 0.5)
            page.wait_for_selector("#front .hoverlayer .hovertext")
            lines = page.evaluate("Array.from(document.querySelectorAll('#front .hoverlayer .hovertext text tspan.line'))"
                                  ".map(t => t.textContent)")
            assert f"design {int(row['eval_index'])}" in lines[0]
            labels = page.evaluate("explorer.data.columns")
            checked = 0
            for col in page.evaluate("explorer.data.variables") + [x, y]:
                line = next(l for l in lines if l.startswith(labels[col]["label"] + " = "))
                assert _numbers(line) == pytest.approx(float(row[col]), rel=1e-3), line
                checked += 1
            assert checked >= 6
            if shots:
                _screenshot(page, "explorer-hover.png", clip={"x": 0, "y": 0, "width": 1500, "height": 700})

            # click: that design's steady period is drawn (four series over the crank angle)
            page.mouse.click(pos["x"] + 0.5, pos["y"] + 0.5)
            page.wait_for_function(f"document.querySelector('#period .gtitle') && "
                                   f"document.querySelector('#period .gtitle').textContent.startsWith('design {int(row['eval_index'])}:')")
            series = page.evaluate("document.getElementById('period').data.map(t => t.y.length)")
            assert len(series) in (4, 8) and min(series) > 100  # 8: a pick, the reference's dashed too
            title = page.evaluate("document.querySelector('#period .gtitle').textContent")
            mean_speed = float(re.search(r"mean ẏ = ([-0-9.e+]+)", title).group(1))
            assert mean_speed == pytest.approx(float(row["steady_speed_mean_m_s"]), rel=2e-3)
            assert page.evaluate("document.getElementById('drag').data.length") == 1
            assert f"design {int(row['eval_index'])}" in page.inner_text("#card")
            page.check("#show-all")
            page.wait_for_function("explorer.state.showAll")
            if shots:
                _screenshot(page, "explorer-click.png", full_page=True)

            # brush: dragging along a parallel-coordinates axis leaves fewer front designs
            n_front = page.evaluate("explorer.visibleFront()")
            assert n_front == len(front)
            box = page.evaluate("""(() => { const r = document.querySelectorAll('#parcoords .axis-brush rect.background')[0]
                                   .getBoundingClientRect(); return {x: r.x + r.width / 2, y: r.y, h: r.height}; })()""")
            page.mouse.move(box["x"], box["y"] + 0.3 * box["h"])
            page.mouse.down()
            page.mouse.move(box["x"], box["y"] + 0.5 * box["h"], steps=8)
            page.mouse.move(box["x"], box["y"] + 0.7 * box["h"], steps=8)
            page.mouse.up()
            page.wait_for_function(f"explorer.visibleFront() < {n_front}")
            shown = page.evaluate("explorer.visibleFront()")
            drawn = page.evaluate("document.getElementById('front').data.find(t => t.name.startsWith('Pareto front')).x.length")
            assert 0 <= shown < n_front and drawn == shown
            if shots:
                _screenshot(page, "explorer-brush.png", full_page=True)

            # the propeller baseline is drawn where its columns match the axes
            page.select_option("#sel-x", "steady_speed_mean_m_s")
            page.select_option("#sel-y", "steady_eta_effective")
            page.wait_for_function("document.getElementById('front').data.some(t => t.name === 'propeller baseline')")
            prop = page.evaluate("document.getElementById('front').data.find(t => t.name === 'propeller baseline')")
            assert prop["x"] == [1.0, 2.0, 3.0] and prop["y"] == [0.55, 0.6, 0.62]
            assert errors == [] and requests == []
        finally:
            ctx.close()


def test_periods_in_blocks_are_the_periods_of_the_whole_front(run_dir):
    """A workflow computes the front's periods in a block per worker: each design's period
    does not depend on the others in its block (bit for bit)."""
    from vibroopt.explorer.build import _space, join_periods, period_jobs

    front = results.read_table(run_dir / FILES["pareto"])
    space = _space(results.read_json(run_dir / FILES["run"])["config"])
    design, _ = space.decode(front[space.x_columns()].to_numpy(dtype=float))
    guess = front["steady_speed_mean_m_s"].to_numpy()
    whole = steady_period(design, guess, samples=90)
    jobs = period_jobs(design, guess, samples=90, parts=3)
    assert len(jobs) == min(3, design.n)
    blocks = join_periods([fn(*args) for fn, args in jobs])
    for key, value in whole.items():
        np.testing.assert_array_equal(blocks[key], value, err_msg=key)


def test_precomputed_periods_are_the_page_periods(run_dir):
    """explorer_data with the periods a workflow computed equals the one computing them."""
    from vibroopt.explorer.build import _space

    front = results.read_table(run_dir / FILES["pareto"])
    space = _space(results.read_json(run_dir / FILES["run"])["config"])
    design, _ = space.decode(front[space.x_columns()].to_numpy(dtype=float))
    fast = steady_period(design, front["steady_speed_mean_m_s"].to_numpy())
    fast_180 = steady_period(design, front["steady_speed_mean_m_s"].to_numpy(), samples=180)
    own = explorer_data(run_dir, reference=False)["period"]
    given = explorer_data(run_dir, reference=False, periods={"fast": fast_180})["period"]
    assert given == own
    # periods of another sampling are not taken for the page's
    assert explorer_data(run_dir, reference=False, periods={"fast": fast})["period"] == own
