"""The explorer page: the data of ``build.explorer_data`` and plotly.js in one HTML file."""
from __future__ import annotations

import html
import json
import time
import webbrowser
from pathlib import Path

from .. import results
from .build import FILES, explorer_data

_HEAD = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title} — vibroopt front explorer</title>
<style>
 body {{ font-family: system-ui, "DejaVu Sans", sans-serif; margin: 0 14px 14px; color: #222; font-size: 13px; }}
 header h1 {{ font-size: 18px; margin: 10px 0 2px; }}
 header p {{ margin: 0 0 6px; color: #555; }}
 .controls {{ display: flex; flex-wrap: wrap; gap: 14px; align-items: center; margin: 6px 0; }}
 .controls select {{ max-width: 330px; }}
 .grid {{ display: grid; grid-template-columns: minmax(0, 3fr) minmax(0, 2fr); gap: 10px; }}
 .panel {{ border: 1px solid #ddd; border-radius: 4px; background: #fff; }}
 #front {{ height: 540px; }} #period {{ height: 520px; }} #drag {{ height: 400px; }} #parcoords {{ height: 330px; }}
 #card {{ height: 540px; overflow-y: auto; padding: 4px 10px; box-sizing: border-box; }}
 #card h3 {{ margin: 6px 0 2px; font-size: 15px; }} #card .state {{ margin: 0 0 6px; color: #555; }}
 #card table {{ border-collapse: collapse; width: 100%; margin-bottom: 6px; }}
 #card th {{ text-align: left; background: #f3f3f3; padding: 2px 4px; }}
 #card td {{ padding: 1px 4px; border-bottom: 1px solid #f0f0f0; }} #card td.num {{ text-align: right; font-variant-numeric: tabular-nums; }}
 .ok {{ color: #2a7d2a; }} .bad {{ color: #c62828; font-weight: bold; }} .warn {{ color: #8a5a00; }}
 .side {{ display: flex; flex-direction: column; gap: 10px; }}
 .bar {{ display: flex; gap: 12px; align-items: center; padding: 4px 8px; }}
 footer {{ color: #777; margin-top: 8px; font-size: 11px; }}
</style>
<script>{plotly}</script>
</head><body>
<header><h1>{title}: front explorer</h1><p id="subtitle"></p></header>
<div class="controls">
 <label>x axis <select id="sel-x"></select></label> <label><input type="checkbox" id="log-x"> log</label>
 <label>y axis <select id="sel-y"></select></label> <label><input type="checkbox" id="log-y"> log</label>
 <label>colour <select id="sel-color"></select></label>
 <label><input type="checkbox" id="show-all"> every evaluated design</label>
</div>
<div class="grid">
 <div class="panel" id="front"></div>
 <div class="panel" id="card"></div>
 <div class="panel" id="period"></div>
 <div class="side"><div class="panel" id="drag"></div>
  <div class="panel" style="padding:6px 10px">Hover a point for its design; click one for its steady period, drag curve,
  constraints and warnings. Brush the axes of the parallel coordinates below (drag along an axis) to filter the front;
  click an axis outside its range to clear it.</div></div>
</div>
<div class="panel" style="margin-top:10px">
 <div class="bar"><b>decision variables of the front</b><span id="brush-status"></span><button id="reset">clear the brushes</button></div>
 <div id="parcoords"></div>
</div>
<footer>{footer}</footer>
<script type="application/json" id="explorer-data">{data}</script>
<script>{page}</script>
</body></html>
"""


def _plotly_js() -> str:
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def render(run_dir, reference: bool = True, title: str | None = None, periods: dict | None = None) -> str:
    """The page of a run folder as one HTML string (plotly.js and the data inlined)."""
    started = time.perf_counter()
    data = explorer_data(run_dir, reference=reference, periods=periods)
    if title:
        data["title"] = str(title)
    text = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    import plotly

    footer = (f"vibroopt {html.escape(str(data.get('vibroopt_version')))}, run created {html.escape(str(data.get('created_utc')))}; "
              f"plotly.js {html.escape(plotly.__version__)} (Python package version) embedded; "
              f"periods: {html.escape(data['period']['source'] if data.get('period') else 'none')}; "
              f"page built in {time.perf_counter() - started:.1f} s")
    js = Path(__file__).with_name("page.js").read_text(encoding="utf-8")
    return _HEAD.format(title=html.escape(data["title"]), plotly=_plotly_js(), data=text, page=js, footer=footer)


def write_explorer(run_dir, out=None, *, reference: bool = True, title: str | None = None,
                   periods: dict | None = None) -> Path:
    """Write the explorer page of a search or ideal-drag run folder, atomically.

    Parameters
    ----------
    run_dir : a run folder (``run.json``, ``history.parquet``, ``pareto.csv``, ...)
    out : where to write it (default ``RUN_DIR/explorer.html``)
    reference : also draw the picked designs' periods by the reference integrator (about a
        second each); False: the fast periods only
    title : the run's name on the page (default the folder's name; a workflow writing into
        ``OUT.partial-*`` passes ``OUT``'s)
    periods : the front's periods a workflow already computed (``build.periods_of``'s
        ``computed``); default: computed here

    Returns the path written. Reads only the folder; raises ``FileNotFoundError`` when it
    is not a search run folder.
    """
    run_dir = Path(run_dir)
    out = Path(out) if out is not None else run_dir / FILES["explorer"]
    page = render(run_dir, reference=reference, title=title, periods=periods)
    with results.atomic_path(out) as tmp:
        tmp.write_text(page, encoding="utf-8")
    return out


def open_in_browser(path) -> bool:
    """Open a page in the default web browser; False when none could be started."""
    return webbrowser.open(Path(path).absolute().as_uri())


__all__ = ["write_explorer", "open_in_browser", "render"]
