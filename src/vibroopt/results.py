"""Run folders, atomic writes and run metadata.

Every file is written to a temporary file in its own folder and moved into place with
``os.replace``, so a reader never sees half a file. A run is written into
``OUT.partial-XXXX`` beside ``OUT`` and renamed to ``OUT`` only when everything is in it
(``run_folder``): a failed or interrupted run leaves no results behind, and an earlier run
in ``OUT`` is replaced only after the new one succeeded.

The names of the files in a run folder are defined here, once; ``plots`` reads them back.
"""
from __future__ import annotations

import json
import math
import os
import platform
import secrets
import shutil
import signal
import sys
import tempfile
import threading
import time
from contextlib import contextmanager
from datetime import datetime, timezone
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import TYPE_CHECKING, Iterator, Optional

from . import __version__
from .errors import ConfigError

if TYPE_CHECKING:
    import pandas as pd

METRICS_FILE = "metrics.json"  # {"metrics": ..., "info": ..., "metadata": ...}
RUN_FILE = "run.json"  # metadata of a search, calibration or reproduction run
#: a folder holding one of these is a vibroopt run folder (which a new run may replace)
RUN_MARKERS = (METRICS_FILE, RUN_FILE)
SERIES_FILE = "series.parquet"  # the whole run, uniform samples
WINDOW_FILE = "window.csv"  # dense samples over the window [t_a, t_b]
STEADY_FILE = "steady.csv"  # one period of the converged periodic state
DRAG_FILE = "drag.csv"  # the drag table the run used (DragCurve.to_csv / from_csv)
PLOTS_DIR = "plots"
#: figures of one simulation run (in PLOTS_DIR)
FIGURES = {
    "kinematics": "kinematics.png",
    "hull_motion": "hull_motion.png",
    "torque": "torque_window.png",
    "speed_drag": "speed_drag_window.png",
    "bearing_load": "bearing_load.png",
    "drag_curve": "drag_curve.png",
}

#: an optimise run folder
SEARCH_FILES = {
    "pareto": "pareto.csv",
    "history": "history.parquet",
    "convergence": "convergence.csv",
    "decisions": "decisions.csv",
    "verified": "verified.csv",
    "paper_points": "paper_points.csv",
    "picked_drag": "picked_drag.csv",
    "metrics": METRICS_FILE,
    "run": RUN_FILE,
}
SEARCH_FIGURES = {
    "pareto_png": "pareto.png",
    "pareto_svg": "pareto.svg",
    "convergence": "convergence.png",
    "picked_drag": "picked_drag.png",
}
#: the summary table of ``optimise --batch`` (beside the run folders)
BATCH_SUMMARY = "batch_summary.csv"

#: an ideal-drag run folder (``targets`` is a folder of exported curves and configs)
IDEAL_DRAG_FILES = {
    "history": "history.parquet",
    "pareto": "pareto.csv",
    "refined": "refined.csv",
    "eps_front": "eps_front.csv",
    "curves": "curves.csv",
    "verified": "verified.csv",
    "targets": "targets",
    "run": RUN_FILE,
}
IDEAL_DRAG_FIGURES = {"curves": "ideal_drag_curves.png", "fronts": "ideal_drag_fronts.png"}

#: a match-stern run folder
MATCH_STERN_FILES = {
    "candidates": "candidates.csv",
    "weights": "weights.csv",
    "curves": "curves.csv",
    "surrogate_loo": "surrogate_loo.csv",
    "propagation": "propagation.csv",
    "recommendation": "recommendation.json",
    "run": RUN_FILE,
}
MATCH_STERN_FIGURES = {"candidates": "stern_candidates.png", "surrogate": "stern_surrogate.png"}

#: a calibration run folder
CALIBRATION_FILES = {
    "residuals": "residuals.csv",
    "starts": "starts.csv",
    "parameters": "parameters.csv",
    "fit": "fit.json",
    "calibrated": "calibrated.yaml",
    "figure": "calibration.png",
    "run": RUN_FILE,
}

#: a Table 3 reproduction folder
TABLE3_FILES = {"table": "table3.csv", "markdown": "table3.md", "figure": "table3.png", "run": RUN_FILE}

#: the interactive front explorer of a search or ideal-drag run folder
EXPLORER_FILE = "explorer.html"
#: the propeller baseline beside a run's results (speed_m_s, eta_D, power_delivered_kW, ...)
PROPELLER_FILE = "propeller.csv"
#: a ``vibroopt resistance`` / ``vibroopt propeller`` folder; ``astern_sensitivity`` goes into an optimise run
PROPULSION_FILES = {"resistance": "resistance.csv", "astern": "astern.csv", "drag_table": "drag_{method}.csv",
                    "propeller": PROPELLER_FILE, "astern_sensitivity": "astern_sensitivity.csv", "run": RUN_FILE}
PROPULSION_FIGURES = {"resistance": "resistance.png", "open_water": "open_water.png", "propeller": "propeller.png"}
#: a ``vibroopt resonance`` folder (the sweep of mount stiffness and damping)
RESONANCE_FILES = {"table": "resonance.csv", "run": RUN_FILE, "figure": "resonance.png"}

#: the exact versions the documented figures were made with (repository root)
CONSTRAINTS_FILE = "constraints.txt"
#: distributions whose versions every run records
VERSIONED = ("numpy", "scipy", "pymoo", "casadi", "pandas", "pydantic")


# ---------------------------------------------------------------------------------------
# atomic files


@contextmanager
def atomic_path(path: Path | str) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success move it onto ``path``.

    The caller writes the temporary file; if the block raises, the file is removed and
    ``path`` is left as it was.
    """
    path = Path(path)
    with _WRITES:
        # after an interrupt no new file is begun: a search thread's checkpoint would
        # otherwise outlive the command's cleanup (``abandon``)
        if INTERRUPTED.is_set():
            raise Interrupted(signal.SIGINT)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
        tmp = Path(tmp)
        _LIVE.add(tmp)
        _WRITING[0] += 1
    try:
        yield tmp
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; results are meant to be read
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
        with _WRITES:
            _LIVE.discard(tmp)
            _WRITING[0] -= 1
            _WRITES.notify_all()


def _plain(obj):
    """JSON-ready copy: numpy scalars/arrays to Python, non-finite floats to null."""
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None  # strict JSON has no NaN/Infinity
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path: Path | str, obj) -> Path:
    """Write ``obj`` as indented, strict JSON (NaN and inf become null), atomically."""
    text = json.dumps(_plain(obj), indent=2, allow_nan=False) + "\n"
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def read_json(path: Path | str):
    return json.loads(Path(path).read_text(encoding="utf-8"))


def write_table(path: Path | str, df: pd.DataFrame) -> Path:
    """Write a table as CSV or Parquet, chosen by the suffix (.csv, .parquet), atomically."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".parquet"):
        raise ValueError(f"{path}: a table is written as .csv or .parquet, not {suffix or 'no suffix'}")
    with atomic_path(path) as tmp:
        if suffix == ".csv":
            _write_csv(df, tmp)
        else:
            df.to_parquet(tmp, index=False, engine="pyarrow")
    return path


def _write_csv(df: pd.DataFrame, path: Path) -> None:
    """CSV as pandas reads it back (NaN empty, floats round-trip, booleans true/false), by
    pyarrow's writer (~15x faster than pandas' on 20,000 rows); pandas' own where a value or a
    name would need quotes or a column is not plain."""
    import pyarrow as pa
    import pyarrow.csv as pacsv

    try:
        table = pa.Table.from_pandas(df, preserve_index=False)
        pacsv.write_csv(table, path, write_options=pacsv.WriteOptions(quoting_style="none", quoting_header="none"))
    except (pa.ArrowInvalid, pa.ArrowTypeError, pa.ArrowNotImplementedError, TypeError, ValueError):
        df.to_csv(path, index=False)


def read_table(path: Path | str) -> pd.DataFrame:
    """Read a table written by ``write_table``."""
    import pandas as pd

    path = Path(path)
    return pd.read_parquet(path) if path.suffix.lower() == ".parquet" else pd.read_csv(path)


# ---------------------------------------------------------------------------------------
# metadata


def _dist_version(name):
    try:
        return version(name)  # read from the installed metadata: no import of the package
    except PackageNotFoundError:
        return None


def run_metadata(config_dict: dict | None, seed: int | None = None) -> dict:
    """What is needed to reproduce a run: versions, platform, time, config and seed."""
    return {
        "vibroopt_version": __version__,
        "versions": {name: _dist_version(name) for name in VERSIONED},
        "python": platform.python_version(),
        "platform": platform.platform(),
        "created_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "config": config_dict,
        "seed": seed,
        "versions_against_constraints": versions_against_constraints(),
    }


# ---------------------------------------------------------------------------------------
# run folders


@contextmanager
def run_folder(out: Path | str) -> Iterator[Path]:
    """Yield a fresh ``OUT.partial-XXXX`` folder; on success it becomes ``OUT``.

    If the block raises (or is interrupted), the partial folder is deleted and ``OUT`` is
    untouched. An existing ``OUT`` is replaced only after success, and only if it is empty
    or an earlier run folder (it holds ``metrics.json``).
    """
    out = Path(out).absolute()
    check_replaceable(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = Path(tempfile.mkdtemp(prefix=f"{out.name}.partial-", dir=out.parent))
    _LIVE.add(partial)
    try:
        os.chmod(partial, 0o755)  # mkdtemp makes 0700
        yield partial
        check_replaceable(out)
        if out.exists():
            old = out.with_name(f".{out.name}.old-{secrets.token_hex(4)}")
            os.replace(out, old)
            try:
                os.replace(partial, out)
            except BaseException:
                os.replace(old, out)
                raise
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(partial, out)
    finally:
        if partial.exists():
            shutil.rmtree(partial, ignore_errors=True)
        _LIVE.discard(partial)


def write_fast_run(run_dir: Path | str, metrics: dict, info: dict, drag, metadata: dict) -> None:
    """Write a fast-simulator result: the same metrics.json as the reference path, and drag.csv."""
    run_dir = Path(run_dir)
    write_json(run_dir / METRICS_FILE, {"metrics": metrics, "info": info, "metadata": metadata})
    drag.to_csv(run_dir / DRAG_FILE, header=f"drag curve of this run; source: {drag.source}")


def write_reference_run(run_dir: Path | str, result, drag, metadata: dict) -> None:
    """Write a ``ReferenceResult`` into ``run_dir``: metrics.json, the tables, drag.csv.

    ``drag`` is the ``DragCurve`` the run used (one curve); writing it makes the folder
    self-contained, so the plots need nothing but the folder.
    """
    run_dir = Path(run_dir)
    write_json(run_dir / METRICS_FILE, {"metrics": result.metrics, "info": result.info, "metadata": metadata})
    write_table(run_dir / SERIES_FILE, result.series)
    write_table(run_dir / WINDOW_FILE, result.window)
    write_table(run_dir / STEADY_FILE, result.steady)
    drag.to_csv(run_dir / DRAG_FILE, header=f"drag curve of this run; source: {drag.source}")


def _write_run_json(run_dir: Path, meta: dict, summary: dict, started: float) -> None:
    summary["wall_time_s"] = time.perf_counter() - started
    write_json(run_dir / RUN_FILE, dict(meta, summary=summary))


def default_run_folder(config_path, suffix: str = "") -> Path:
    """``results/<config stem><suffix>/``: a command's run folder when no ``--out`` is given."""
    return Path("results") / f"{Path(config_path).stem}{suffix}"


def default_metrics_table(designs_csv) -> Path:
    """``results/<designs stem>-metrics.csv``: ``vibroopt evaluate``'s table when no ``--out``
    is given (never beside the input: a config folder)."""
    return Path("results") / f"{Path(designs_csv).stem}-metrics.csv"


def finish_run(run_dir: Path | str, meta: dict, summary: dict, started: float, figures) -> None:
    """The last steps of a run folder: run.json (the figures read it), ``figures()``, and
    run.json again so that its ``wall_time_s`` (from ``started``, ``time.perf_counter``)
    includes them."""
    run_dir = Path(run_dir)
    _write_run_json(run_dir, meta, summary, started)
    figures()
    _write_run_json(run_dir, meta, summary, started)


# ---------------------------------------------------------------------------------------
# the warnings line of a summary


def warning_counts_of(**tables: pd.DataFrame) -> dict:
    """{label: {code: designs}} of each table's ``warnings`` column ({} without one);
    run.json's ``warning_counts``."""
    from .physics.metrics import warning_counts

    return {label: warning_counts(t["warnings"]) if t is not None and "warnings" in t else {}
            for label, t in tables.items()}


def warnings_text(counts: dict | None) -> str:
    """``code: n / m; ...``: the designs of each group of ``warning_counts_of`` that carry each
    code, or ``none``."""
    groups = list((counts or {}).values())
    codes = dict.fromkeys(c for group in groups for c in group)
    return "; ".join(f"{c}: " + " / ".join(str(g.get(c, 0)) for g in groups) for c in codes) or "none"


def warnings_line(counts: dict, labels=None) -> str:
    """A summary's warnings line from ``warning_counts_of``: ``warnings (a / b): code: n / m;
    ...``; ``labels`` name the groups (default: their keys)."""
    return f"warnings ({' / '.join(labels or counts)}): {warnings_text(counts)}"


# ---------------------------------------------------------------------------------------
# where a command writes: checked before it computes


class OutputError(ConfigError, FileExistsError):
    """An output place that cannot or may not be written; one line, exit status 2 (also a
    ``FileExistsError``, what callers of ``run_folder`` caught before)."""


#: library calls replace an earlier run folder as they always did; the command line sets
#: the policy from --force (``output_policy``) and restores this default when it ends
_POLICY = {"force": True, "inputs": ()}


def output_policy(force: bool | None = None, inputs=()) -> None:
    """Set, for this process, whether existing outputs may be replaced (``--force``; None:
    the library default) and which files are the command's inputs (never written)."""
    _POLICY["force"] = True if force is None else bool(force)
    _POLICY["inputs"] = tuple(Path(p) for p in inputs if p is not None)


def _same(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def _is_run_folder(path: Path) -> bool:
    return any((path / m).is_file() for m in RUN_MARKERS)


def _creatable(path: Path, label: str) -> None:
    """Raise ``OutputError`` unless ``path`` (absent) can be created: its nearest existing
    ancestor is a folder in which a file can really be made (read-only file systems too)."""
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"{label}: cannot be created: {parent} is a file, not a folder")
    try:
        probe = Path(tempfile.mkdtemp(prefix=f".{path.name}.probe-", dir=parent))
        probe.rmdir()
    except OSError as exc:
        raise OutputError(f"{label}: cannot be written ({exc.strerror or exc} in {parent})") from None


def check_output(out: Path | str, kind: str = "folder", force: bool | None = None, inputs=(),
                 label: str | None = None) -> Path:
    """Check, before any computing, that a command may write ``out`` (a run ``folder`` or a
    ``file``); raise ``OutputError`` (one line) if not.

    Refused: an input of the command (always); an existing file or run folder unless
    ``force`` (default: the process's ``output_policy``); a folder that is not a vibroopt
    run folder and not empty (always); a place that cannot be created or written.
    """
    out = Path(out)
    label = label or f"--out {out}"
    force = _POLICY["force"] if force is None else force
    for src in tuple(inputs) + _POLICY["inputs"]:
        if _same(out, Path(src)) or out.absolute() == Path(src).absolute():
            raise OutputError(f"{label}: is an input of this command; choose another --out")
    if out.exists():
        if kind == "file":
            if out.is_dir():
                raise OutputError(f"{label}: is a folder; the output is a file")
            if not force:
                raise OutputError(f"{label}: exists; add --force to replace it")
            if not os.access(out.parent, os.W_OK):
                raise OutputError(f"{label}: cannot be replaced (its folder is not writable)")
            return out
        if not out.is_dir():
            raise OutputError(f"{label}: exists and is not a folder")
        if any(out.iterdir()):
            if not _is_run_folder(out):
                raise OutputError(f"{label}: exists and is not a vibroopt run folder (no {' or '.join(RUN_MARKERS)}); "
                                  "choose another --out")
            if not force:
                raise OutputError(f"{label}: holds an earlier run; add --force to replace it "
                                  "(it is kept until the new run is complete)")
        _creatable(out.with_name(f".{out.name}.new"), label)
        return out
    _creatable(out, label)
    return out


def check_replaceable(out: Path | str):
    """``check_output`` of a run folder under the process's policy (kept for callers)."""
    check_output(out, "folder")


# ---------------------------------------------------------------------------------------
# interrupts: nothing half written, one closing line


class Interrupted(BaseException):
    """SIGINT or SIGTERM: unwinds the command like KeyboardInterrupt, but no ``except
    Exception`` and not click's own Ctrl-C handling catch it."""


#: set by the command's SIGINT/SIGTERM handler; long loops call ``check_interrupted``
INTERRUPTED = threading.Event()
_LIVE: set = set()  # partial run folders and temporary files being written
_WRITES = threading.Condition()  # guards _LIVE's files and the count of writes under way
_WRITING = [0]
_KEPT = {"what": None, "resume": None}


def check_interrupted() -> None:
    """Raise ``Interrupted`` if the command was interrupted (a solver may have
    swallowed the signal's exception)."""
    if INTERRUPTED.is_set():
        raise Interrupted(signal.SIGINT)


def note_kept(what: str | None, resume: list[str] | None = None) -> None:
    """What an interruption now would leave behind, and the arguments that resume it
    (``None``: run the same command again)."""
    _KEPT["what"], _KEPT["resume"] = what, resume


def kept() -> tuple[str | None, list[str] | None]:
    return _KEPT["what"], _KEPT["resume"]


def abandon(wait_s: float = 2.0) -> None:
    """Remove every partial run folder and temporary file this process is writing, after
    the files other threads are writing now are done (up to ``wait_s``: a search thread's
    checkpoint takes milliseconds; an interrupt set before keeps them from beginning new
    ones)."""
    with _WRITES:
        _WRITES.wait_for(lambda: _WRITING[0] <= 0, timeout=wait_s)
    for p in list(_LIVE):
        p = Path(p)
        if p.is_dir():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink(missing_ok=True)
        _LIVE.discard(p)


# ---------------------------------------------------------------------------------------
# versions against the documented ones


def _constraints_file() -> Path | None:
    for base in (Path(__file__).resolve().parents[2], Path.cwd()):
        path = base / CONSTRAINTS_FILE
        if path.is_file():
            return path
    return None


def versions_against_constraints() -> dict:
    """Installed versions of ``VERSIONED`` that differ from the pins in constraints.txt
    (the versions the documented figures were made with)."""
    path = _constraints_file()
    if path is None:
        return {"file": None, "differ": None}
    pins = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        name, _, ver = line.split("#", 1)[0].strip().partition("==")
        if ver:
            pins[name.strip().lower().replace("_", "-")] = ver.strip()
    differ = {}
    for name in VERSIONED:
        have, pinned = _dist_version(name), pins.get(name)
        if pinned is not None and have != pinned:
            differ[name] = {"installed": have, "constraints": pinned}
    return {"file": str(path), "differ": differ}


# ---------------------------------------------------------------------------------------
# progress of a command's stages on stderr: a live bar on a terminal, plain lines otherwise
#
# Every stage that may take a second or more runs inside ``stage(label, total, unit)``: on
# a terminal a tqdm bar (its clock redrawn at least every half second while the stage
# calls ``tick``), on a file or a pipe one line when it starts and one when it ends.

def shown_path(path: Path | str) -> str:
    """``path`` as a user reads it in a summary: relative to the working folder when inside it."""
    path = Path(path)
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


_QUIET = [False]


def on_terminal() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


@contextmanager
def quiet(flag: bool = True) -> Iterator[None]:
    """No progress output inside the block."""
    old, _QUIET[0] = _QUIET[0], flag or _QUIET[0]
    try:
        yield
    finally:
        _QUIET[0] = old


def _amount(value, unit):
    return f"{value:g} {unit}".rstrip()


class Stage:
    """One stage: ``update(n)``/``set(value)`` advance it, ``note(text)`` shows a detail,
    ``tick()`` redraws the clock (call it while waiting)."""

    REDRAW_S = 0.5
    START_LINE_S = 1.0

    def __init__(self, label: str, total: Optional[float] = None, unit: str = "", enabled: bool = True):
        self.label, self.total, self.unit = label, total, unit
        self.enabled = enabled and not _QUIET[0]
        self.started = time.perf_counter()
        self.value = 0.0
        self._bar = None
        self._start_line = None
        self._drawn = 0.0
        if not self.enabled:
            return
        if on_terminal():
            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=label, unit=unit or "it", file=sys.stderr, leave=False,
                             dynamic_ncols=True, mininterval=0.2,
                             bar_format=("{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} " + (unit or "")
                                         + " [{elapsed}<{remaining}]{postfix}") if total else None)
        else:  # the start line only once the stage has run a second: a quick failure stays one line
            amount = f": 0/{_amount(total, unit)}" if total else ""
            self._start_line = threading.Timer(self.START_LINE_S, print, (f"{label}{amount} ...",),
                                               {"file": sys.stderr, "flush": True})
            self._start_line.daemon = True
            self._start_line.start()

    def update(self, n: float = 1) -> None:
        self.set(self.value + n)

    def set(self, value: float) -> None:
        step = value - self.value
        self.value = value
        if self._bar is not None and step:
            self._bar.update(step)
            self._drawn = time.perf_counter()

    def note(self, text: str) -> None:
        if self._bar is not None:
            self._bar.set_postfix_str(text, refresh=True)
            self._drawn = time.perf_counter()

    def tick(self) -> None:
        if self._bar is not None and time.perf_counter() - self._drawn >= self.REDRAW_S:
            self._bar.refresh()
            self._drawn = time.perf_counter()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close(exc_type is None)

    def close(self, ok: bool = True) -> None:
        if not self.enabled:
            return
        if self._start_line is not None:
            self._start_line.cancel()
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        elif ok:
            done = f" ({_amount(self.value, self.unit)})" if self.total else ""
            print(f"{self.label}: done in {time.perf_counter() - self.started:.1f} s{done}", file=sys.stderr, flush=True)
        self.enabled = False


@contextmanager
def stage(label: str, total: Optional[float] = None, unit: str = "", enabled: bool = True) -> Iterator[Stage]:
    """A ``Stage`` for the block; closed (and, off a terminal, reported) when it ends."""
    st = Stage(label, total, unit, enabled)
    ok = False
    try:
        yield st
        ok = True
    finally:
        st.close(ok)


def wait_all(futures, st: Optional[Stage] = None, per_result=None):
    """Results of ``futures`` (concurrent.futures or Dask) in order, redrawing ``st`` while
    waiting; ``per_result(i, result)`` is called as each one arrives."""
    futures = list(futures)
    results = [None] * len(futures)
    pending = list(range(len(futures)))
    while pending:
        ready = [i for i in pending if futures[i].done()]
        for i in ready:
            results[i] = futures[i].result()
            pending.remove(i)
            if per_result is not None:
                per_result(i, results[i])
        if st is not None:
            st.tick()
        if pending and not ready:
            time.sleep(0.05)
    return results


__all__ = ["default_run_folder", "warnings_text", 
    "METRICS_FILE", "RUN_FILE", "RUN_MARKERS", "SERIES_FILE", "WINDOW_FILE", "STEADY_FILE", "DRAG_FILE", "PLOTS_DIR",
    "FIGURES", "SEARCH_FILES", "SEARCH_FIGURES", "BATCH_SUMMARY", "IDEAL_DRAG_FILES", "IDEAL_DRAG_FIGURES",
    "MATCH_STERN_FILES", "MATCH_STERN_FIGURES", "CALIBRATION_FILES", "TABLE3_FILES",
    "EXPLORER_FILE", "PROPELLER_FILE", "shown_path", "PROPULSION_FILES", "PROPULSION_FIGURES",
    "atomic_path", "write_json", "read_json", "write_table", "read_table", "run_metadata",
    "check_replaceable", "check_output", "output_policy", "OutputError", "run_folder",
    "Interrupted", "INTERRUPTED", "check_interrupted", "note_kept", "kept", "abandon",
    "versions_against_constraints", "Stage", "stage", "quiet", "on_terminal", "wait_all", "write_reference_run", "write_fast_run",
    "finish_run", "warning_counts_of", "warnings_line",
]
