"""The ``vibroopt`` command: thin wrappers that parse, call, print and set the exit code.

Exit codes: 0 success; 1 an internal error (one line; ``--debug`` shows the traceback); 2 a
bad command line, an invalid config or output place (``error: <one line>`` on stderr,
nothing written); 130 interrupted (SIGINT or SIGTERM: one line saying what was kept and the
command that resumes, nothing half written).

A new subcommand is one more ``@app.command()`` function. Errors and interrupts need no
handling in it (``main`` turns them into the one-line message and the exit code); a command
that writes takes ``force: Force = False`` and calls ``_outputs(out, force=force,
inputs=[...])`` before computing, runs its long stages in ``results.stage(...)`` and writes
through ``results.run_folder`` / ``results.atomic_path``.
"""
from __future__ import annotations

import os
import shlex
import signal
import sys
import threading
import time
import traceback
from pathlib import Path
from typing import Annotated, Literal, Optional

import typer

from . import __version__
from .physics.metrics import METRIC_NAMES

EXIT_ERROR = 1
EXIT_USAGE = 2  # click's code for a bad command line; an invalid config is the same kind
EXIT_INTERRUPTED = 130  # 128 + SIGINT, what a shell reports for Ctrl-C

app = typer.Typer(
    name="vibroopt",
    help="Simulate and design a propeller-less vibrating boat drive (Muscia 2016).",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # plain help: rich markup would eat "[default: ...]"
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version(value: bool):
    if value:
        typer.echo(f"vibroopt {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                          help="Print the version and exit.")] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show the traceback of an unexpected error.")] = False,
):
    """Simulate and design a propeller-less vibrating boat drive (Muscia 2016)."""
    # --debug is read by main() before typer parses; it is declared here for --help


Method = Literal["reference", "fast"]
Engine = Literal["compiled", "dop853"]
#: the fast simulator's and the reference runs' processes (simulate.pool.workers)
Workers = Annotated[Optional[int], typer.Option("--workers", "-j", min=1,
                                                help="Worker processes [default: every core].")]


def _use_workers(workers):
    """--workers for this command and the processes it starts ($VIBROOPT_WORKERS)."""
    if workers is not None:
        os.environ["VIBROOPT_WORKERS"] = str(workers)


def _data_lines(path: Path) -> int:
    """Rows of a CSV, roughly (lines that are not blank or # comments, less the header);
    0 if it cannot be read (the reader reports that)."""
    try:
        with open(path, "rb") as f:
            return sum(1 for line in f if line.strip() and not line.startswith(b"#")) - 1
    except OSError:
        return 0


def _on_mounts(config: Path, designs: Path | None = None) -> bool:
    """Whether the command runs designs on isolators, from a look at the files' text (the
    config's top-level ``isolator:`` key, the designs table's ``isolator.`` columns), for the
    worker pool to preload the mounts' kernels: a guess before the files are read (a wrong
    one costs time, nothing else)."""
    import re

    try:
        if re.search(r"(?m)^isolator\s*:", Path(config).read_text(encoding="utf-8", errors="replace")):
            return True
        if designs is not None:
            with open(designs, "rb") as f:
                header = next((line for line in f if line.strip() and not line.startswith(b"#")), b"")
            return b"isolator." in header
    except OSError:
        pass
    return False


#: every command that writes has --force: an existing output is refused without it
Force = Annotated[bool, typer.Option("--force", help="Replace an existing output (an earlier run folder is kept "
                                     "until the new one is complete; an input is never replaced).")]


def _config_arg(help: str):
    """The positional config file of a command."""
    return typer.Argument(help=help, dir_okay=False, show_default=False)


def _out_option(default: str = "results/<config stem>/", what: str = "Run folder", **kw):
    """--out/-o with its default in the help (typer cannot show a computed default)."""
    return typer.Option("--out", "-o", help=f"{what} [default: {default}].", show_default=False, **kw)


def _run_folder(out, config: Path, *, suffix: str = "", force: bool = False) -> Path:
    """A command's run folder, results/<config stem><suffix>/ by default, checked before computing."""
    from .results import default_run_folder

    return _outputs(default_run_folder(config, suffix) if out is None else out, force=force, inputs=[config])


def _outputs(out, *, kind: str = "folder", force: bool = False, inputs=()) -> Path:
    """Where the command writes, checked before it computes (one line, exit 2, if it may
    not: see ``results.check_output``); also the replace policy for the whole command."""
    from .results import check_output, output_policy

    output_policy(force, inputs)
    return check_output(Path(out), kind)


def _metrics_table(metrics: dict) -> str:
    """Metric names (each carries its unit) and values, one a line."""
    width = max(map(len, metrics))
    return "\n".join(f"{name:<{width}}  {value:>14.6g}" for name, value in metrics.items())


@app.command()
def simulate(
    config: Annotated[Path, _config_arg("Design config (YAML; README, section Configs).")],
    out: Annotated[Optional[Path], _out_option()] = None,
    method: Annotated[Method, typer.Option("--method", help="reference: time-domain integrator (metrics, "
                                           "time series and plots); fast: vectorised steady-state "
                                           "simulator (metrics.json only).")] = "reference",
    engine: Annotated[Engine, typer.Option("--engine", help="The reference's integrator: compiled (numba, "
                                           "about a second for 40 s) or dop853 (scipy, the yardstick).")] = "compiled",
    force: Force = False,
):
    """Simulate one design; write metrics, tables and plots."""
    from .config import load_config
    from .plots import plot_run
    from .results import run_folder, run_metadata, stage, write_fast_run, write_reference_run
    from .simulate.reference import simulate_reference
    from .workflows.propulsion import add_comparison, forward_warning

    out = _run_folder(out, config, force=force)
    cfg = load_config(config)
    design = cfg.to_design()
    if method == "fast":
        from .simulate.steady import evaluate

        start = time.perf_counter()
        row = evaluate(design).iloc[0]
        wall = time.perf_counter() - start
        if row["status"] not in ("ok", "mount_ringing", "mount_fast_passage"):  # a mount: its warning says so
            raise _simulation_fault(config, cfg, row["status"])
        metrics = {name: float(row[name]) for name in METRIC_NAMES}
        with run_folder(out) as run_dir:
            write_fast_run(run_dir, metrics, {"method": "fast", "status": row["status"], "warnings": row["warnings"],
                                              "wall_time_s": wall},
                           design.drag, run_metadata(cfg.to_dict()))
            comparison = add_comparison(run_dir, cfg, metrics)
        typer.echo(_metrics_table(metrics))
        typer.echo(f"warnings: {row['warnings'] or 'none'}", err=True)
        for line in (forward_warning(cfg), comparison):
            if line:
                typer.echo(line)
        typer.echo(f"evaluated with the fast simulator in {wall:.3f} s; results in {out}/ "
                   "(metrics only: the time series and plots come from --method reference)", err=True)
        return
    duration = float(design.duration[0])
    with stage(f"simulate {config.name}", total=round(duration, 3), unit="s simulated") as st:
        result = simulate_reference(design, progress=lambda f: st.set(round(f * duration, 3)), engine=engine)
    if result.info.get("status", "ok") != "ok":
        raise _simulation_fault(config, cfg, result.info["status"])
    with run_folder(out) as run_dir:
        write_reference_run(run_dir, result, design.drag, run_metadata(cfg.to_dict()))
        comparison = add_comparison(run_dir, cfg, result.metrics)
        with stage("plots"):
            plot_run(run_dir, name=out.name)
    typer.echo(_metrics_table(result.metrics))
    typer.echo(f"warnings: {result.warnings or 'none'}", err=True)
    for line in (forward_warning(cfg), comparison):
        if line:
            typer.echo(line)
    info = result.info
    typer.echo(f"simulated {duration:g} s in {info['wall_time_s']:.1f} s "
               f"({info['n_rhs_calls']} right-hand-side calls); results in {out}/", err=True)


_FAILURE_WORDS = {"nan": "its motion is not finite", "diverged": "no periodic motion was found (diverged)",
                  "invalid": "a value is outside its domain", "no_bracket": "the drag curve has no zero crossing"}


def _simulation_fault(config, cfg, status):
    """The one-line ``ConfigError`` for a design the physics cannot evaluate: names the key
    that most likely caused it (an absurd drag force, a drive speed far beyond the bearing's
    limit, an eccentricity near 1), else the keys to look at."""
    import numpy as np

    from .config import ConfigError

    why = _FAILURE_WORDS.get(str(status), str(status))
    drag_key = "drag.table" if getattr(cfg.drag, "table", None) else "drag.points"
    force = float(np.nanmax(np.abs(np.asarray(cfg.to_design().drag.force, dtype=float))))
    rpm, limit = float(cfg.drive.speed_rpm), float(cfg.bearing.limiting_speed_rpm)
    e = float(cfg.gear.eccentricity)
    if not np.isfinite(force) or force > 1e9:
        return ConfigError(f"{config}: {drag_key}: forces up to {force:.3g} N: the design cannot be simulated ({why})")
    if rpm > 10 * limit:
        return ConfigError(f"{config}: drive.speed_rpm: {rpm:g} rpm is {rpm / limit:.0f} times the bearing's limiting "
                           f"speed; the design cannot be simulated ({why})")
    if e > 0.95:
        return ConfigError(f"{config}: gear.eccentricity: {e:g} is too close to 1; the design cannot be simulated ({why})")
    return ConfigError(f"{config}: the design cannot be simulated ({why}); look at drive.speed_rpm, "
                       f"gear.eccentricity and {drag_key}")


@app.command("evaluate")
def evaluate_designs(
    designs: Annotated[Path, typer.Argument(help="CSV of designs: one per row, columns are dotted config keys "
                                            "(gear.eccentricity, vessel.mass, ...) overriding the base config.",
                                            dir_okay=False, show_default=False)],
    config: Annotated[Path, typer.Option("--config", "-c", help="Base design config (YAML).", dir_okay=False,
                                         show_default=False)],
    out: Annotated[Optional[Path], _out_option("results/<designs stem>-metrics.csv", "Metrics table (.csv)",
                                               dir_okay=False)] = None,
    steady_only: Annotated[bool, typer.Option("--steady-only", help="Only the steady_ metrics and loads "
                                              "(no window metrics, no distance): several times faster.")] = False,
    workers: Workers = None,
    force: Force = False,
):
    """Evaluate a table of designs with the vectorised simulator; write inputs, metrics and status."""
    from .results import default_metrics_table, stage

    _use_workers(workers)
    out = _outputs(default_metrics_table(designs) if out is None else out, kind="file", force=force,
                   inputs=[designs, config])
    from .simulate import pool

    # the workers load the kernels while the inputs are checked
    pool.start(_data_lines(designs), isolated=_on_mounts(config, designs))
    from .config import load_config
    from .workflows.evaluate import designs_from_table, read_designs, run_evaluate

    cfg = load_config(config)
    rows = read_designs(designs)  # every input checked before the stage starts: an error is one line
    checked = cfg, rows, designs_from_table(cfg, rows, source=str(designs))
    with stage("designs", total=len(rows), unit="designs") as st:
        table, path, wall = run_evaluate(designs, config, out, transient=not steady_only, progress=st.update,
                                         checked=checked)
    counts = table["status"].value_counts()
    typer.echo(f"{len(table)} designs in {wall:.2f} s ({len(table) / wall:,.0f} designs/s); "
               + ", ".join(f"{k}: {v}" for k, v in counts.items()) + f"; written {path}")
    from .physics.metrics import warning_counts

    warned = warning_counts(table["warnings"])
    typer.echo("warnings: " + (", ".join(f"{k}: {v}" for k, v in warned.items()) or "none"))


@app.command()
def plot(run_dir: Annotated[Path, typer.Argument(help="A run folder written by any vibroopt command.",
                                                 file_okay=False, exists=True, show_default=False)],
         svg: Annotated[bool, typer.Option("--svg", help="A search's front as pareto.svg too.")] = False):
    """Redraw the plots of a run folder from its tables."""
    from .plots import plot_folder
    from .results import stage

    with stage(f"plots of {run_dir}"):
        paths = plot_folder(run_dir, svg=svg)
    for path in paths:
        typer.echo(path)


@app.command()
def explore(
    run_dir: Annotated[Path, typer.Argument(help="A search or ideal-drag run folder.", file_okay=False, exists=True,
                                            show_default=False)],
    open_page: Annotated[bool, typer.Option("--open", help="Open the page in the default browser.")] = False,
):
    """(Re)build RUN_DIR/explorer.html, the interactive front explorer, from the folder's tables."""
    from .explorer import open_in_browser, write_explorer

    path = write_explorer(run_dir, title=run_dir.resolve().name)
    typer.echo(f"{path} ({path.stat().st_size / 1e6:.1f} MB)")
    if open_page and not open_in_browser(path):
        typer.echo("no browser could be started: open the file by hand", err=True)


@app.command()
def optimise(
    config: Annotated[Path, _config_arg("Search config (YAML with search: and algorithm: sections).")],
    out: Annotated[Optional[Path], _out_option()] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Continue from the run's checkpoint "
                                         "(OUT.checkpoint.pkl, beside the run folder).")] = False,
    workers: Workers = None,
    force: Force = False,
):
    """Search designs (NSGA-II by default); write the front, plots and verified picks."""
    _use_workers(workers)
    out = _run_folder(out, config, force=force)
    from .simulate import pool

    pool.start(isolated=_on_mounts(config))  # before the imports: the workers load the kernels meanwhile
    from .workflows.optimise import optimise as run_optimise

    result = run_optimise(config, out, resume=resume)
    typer.echo(result.text)


@app.command()
def batch(
    configs: Annotated[list[Path], typer.Argument(help="Search configs (YAML).", dir_okay=False, show_default=False)],
    workers: Annotated[Optional[int], typer.Option("--workers", "-j", min=1,
                                                   help="Local worker processes [default: CPU count].")] = None,
    scheduler: Annotated[Optional[str], typer.Option("--scheduler", help="Dask scheduler address (tcp://host:port) "
                                                     "[default: local workers].")] = None,
    out: Annotated[Optional[Path], _out_option("results/", "Folder of the run folders")] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Continue each run from its checkpoint.")] = False,
    force: Force = False,
):
    """Run several searches at once on local workers or a Dask cluster; one summary table."""
    from .results import OutputError, check_output, output_policy
    from .workflows.optimise import batch_text, optimise_batch

    root = Path("results") if out is None else out
    output_policy(force, configs)
    if root.exists() and not root.is_dir():
        raise OutputError(f"--out {root}: is a file; batch writes a folder of run folders")
    for cfg_path in configs:
        check_output(root / Path(cfg_path).stem, "folder")
    summary, _ = optimise_batch(configs, root, workers=workers, scheduler=scheduler, resume=resume)
    typer.echo(batch_text(summary))
    typer.echo(f"{len(summary)} searches in {summary.attrs.get('wall_time_s', float('nan')):.1f} s; "
               f"summary in {root / 'batch_summary.csv'}", err=True)


@app.command()
def calibrate(
    config: Annotated[Path, _config_arg("Config with a calibration: section (observations, free parameters).")],
    out: Annotated[Optional[Path], _out_option()] = None,
    workers: Workers = None,
    force: Force = False,
):
    """Fit unknown parameters to observed results; report the fit, uncertainty and identifiability."""
    _use_workers(workers)
    from .config import load_config
    from .results import stage
    from .workflows.calibrate import run_calibration

    out = _run_folder(out, config, force=force)
    cal = load_config(config).calibration
    with stage("calibration starts", total=cal.starts if cal else None, unit="starts") as st:
        _, text = run_calibration(config, out, progress=st.update)
    typer.echo(text)


reproduce_app = typer.Typer(help="Reproduce the paper's results.", no_args_is_help=True, rich_markup_mode=None)
app.add_typer(reproduce_app, name="reproduce")


@reproduce_app.command("table3")
def reproduce_table3(
    out: Annotated[Optional[Path], _out_option("results/table3/")] = None,
    method: Annotated[Method, typer.Option("--method", help="reference: time-domain integrator; "
                                           "fast: vectorised steady-state simulator.")] = "reference",
    workers: Annotated[int, typer.Option("--workers", "-j", min=1, help="Processes for the reference runs.")] = 2,
    # the choices are drag.forward's (propulsion.METHODS; tests/workflows/test_paper.py keeps them equal)
    forward: Annotated[Optional[Literal["holtrop_mennen_1982", "holtrop_1984", "van_oortmerssen_1971",
                                        "savitsky_1964"]],
                       typer.Option("--forward", help="The cases' forward branch by this resistance method on "
                                    "the hull (hull-13m.yaml), as the search configs' drag.forward; the backward "
                                    "branch stays each case's table [default: the cases' own tables].")] = None,
    force: Force = False,
):
    """Run the paper's Table 3 cases; print and write the side-by-side table and plots."""
    from .results import stage
    from .workflows.paper import reproduce_table3 as run

    out = _outputs(Path("results") / "table3" if out is None else out, force=force)
    with stage("Table 3 cases", total=14, unit="cases") as st:
        text = run(out, method=method, workers=workers, progress=st.update, forward=forward)
    typer.echo(text)


def _speeds(text: Optional[str]):
    """--speeds: "START:STOP:STEP" (STOP included) or "V1,V2,..." [m/s]; None: the config's grid."""
    if text is None:
        return None
    import numpy as np

    try:
        if ":" in text:
            a, b, step = (float(x) for x in text.split(":"))
            if not step > 0:
                raise ValueError
            return np.round(np.arange(a, b + 0.5 * step, step), 9)
        return np.array([float(x) for x in text.split(",")])
    except ValueError:
        raise typer.BadParameter(f"give START:STOP:STEP or V1,V2,... in m/s, got {text!r}",
                                 param_hint="--speeds") from None


@app.command()
def resistance(
    config: Annotated[Path, _config_arg("Config with a hull: section (hull: and water: are enough; "
                                           "planing: adds Savitsky 1964).")],
    speeds: Annotated[Optional[str], typer.Option("--speeds", help="Speeds [m/s]: START:STOP:STEP or V1,V2,... "
                                                  "[default: propeller.speeds_m_s, else 0.1-0.4 and 0.5:10.75:0.25].",
                                                  show_default=False)] = None,
    out: Annotated[Optional[Path], _out_option("results/<config stem>-resistance/")] = None,
    force: Force = False,
):
    """The hull's resistance by every cited method, the astern band, drag tables and the figure."""
    from .results import stage
    from .workflows.propulsion import run_resistance

    v = _speeds(speeds)
    out = _run_folder(out, config, suffix="-resistance", force=force)
    with stage("resistance", total=3, unit="stages") as st:
        _, text = run_resistance(config, v, out, progress=st.update)
    typer.echo(text)


@app.command()
def propeller(
    config: Annotated[Path, _config_arg("Config with a hull: section (propeller: sets the screws).")],
    out: Annotated[Optional[Path], _out_option("results/<config stem>-propeller/")] = None,
    force: Force = False,
):
    """The twin-screw B-series baseline: propeller.csv, the open-water chart, eta_D(V) and P_D(V)."""
    from .results import stage
    from .workflows.propulsion import run_propeller

    out = _run_folder(out, config, suffix="-propeller", force=force)
    with stage("propeller", total=2, unit="stages") as st:
        _, text = run_propeller(config, out, progress=st.update)
    typer.echo(text)


@app.command()
def resonance(
    config: Annotated[Path, _config_arg("Config with an isolator: section (its device_mass_kg; its stiffness "
                                           "and damping are marked).")],
    out: Annotated[Optional[Path], _out_option("results/<config stem>-resonance/")] = None,
    force: Force = False,
):
    """The mount swept through the drive's resonances: resonance.csv and resonance.png (steady state)."""
    from .results import stage
    from .workflows.resonance import run_resonance

    out = _run_folder(out, config, suffix="-resonance", force=force)
    with stage("resonance", total=2, unit="stages") as st:
        _, text = run_resonance(config, out, progress=st.update)
    typer.echo(text)


@app.command("ideal-drag")
def ideal_drag(
    config: Annotated[Path, _config_arg("Config with an ideal_drag: section (phase 1 of the two-phase method).")],
    out: Annotated[Optional[Path], _out_option()] = None,
    workers: Workers = None,
    force: Force = False,
):
    """Phase 1: the Pareto set of ideal drag curves (NSGA-II), refined by IPOPT; export the target curves."""
    _use_workers(workers)
    from .workflows.ideal_drag import ideal_drag as run

    out = _run_folder(out, config, force=force)
    typer.echo(run(config, out).text)


@app.command("match-stern")
def match_stern(
    config: Annotated[Path, _config_arg("Config with a match_stern: section; its drag: table is the target.")],
    out: Annotated[Optional[Path], _out_option()] = None,
    force: Force = False,
):
    """Phase 2: rank candidate sterns against the target curve; fit a surrogate and recommend a geometry."""
    from .results import stage
    from .workflows.match_stern import match_stern as run

    out = _run_folder(out, config, force=force)
    with stage(f"match-stern {config.name}"):
        text = run(config, out).text
    typer.echo(text)


# ---------------------------------------------------------------------------------------
# the entry point: errors and interrupts become one line and an exit code

_MAIN_PID = [None]
_SIGNAL = [None]


def _descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (pool workers, a forkserver's children), from /proc."""
    children = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
        except (OSError, ValueError, IndexError):
            continue
    out, todo = [], [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def _stop_workers():
    """Terminate this process's workers: multiprocessing's children and, on Linux, every
    descendant (a forkserver's workers are not our children)."""
    import multiprocessing

    pool = sys.modules.get("vibroopt.simulate.pool")
    if pool is not None:
        pool.terminate_on_interrupt()
    for p in multiprocessing.active_children():
        try:
            p.terminate()
        except Exception:  # noqa: BLE001 - already gone
            pass
    for pid in _descendants(os.getpid()):
        try:
            os.kill(pid, signal.SIGTERM)
        except OSError:
            pass


def _on_signal(signum, frame):
    """SIGINT/SIGTERM: stop the workers, then unwind the command as a KeyboardInterrupt
    (``results.Interrupted``, which no ``except Exception`` and not click catches; ``finally``
    blocks remove partial outputs). A forked worker ends quietly."""
    if os.getpid() != _MAIN_PID[0]:
        os._exit(EXIT_INTERRUPTED)
    from .results import INTERRUPTED, Interrupted

    if INTERRUPTED.is_set():
        return  # a second signal while stopping: the first one is being handled
    INTERRUPTED.set()
    _SIGNAL[0] = signum
    threading.excepthook = _quiet_while_stopping  # a pool's manager thread sees its workers go
    _stop_workers()
    raise Interrupted(signum)


def _quiet_while_stopping(args):
    """Background threads' errors after an interrupt (a broken pool) are the interrupt's echo."""


def _interrupted_line(args) -> str:
    """What was kept and the exact command that resumes (or repeats) the run."""
    from .results import kept

    what, extra = kept()
    cmd = list(args) + [a for a in (extra or []) if a not in args]
    name = signal.Signals(_SIGNAL[0]).name if _SIGNAL[0] else "SIGINT"
    verb = "resume with" if extra else "run it again with"
    return f"interrupted ({name}): {what or 'nothing was written'}; {verb}: vibroopt {shlex.join(cmd)}"


def main(argv: list[str] | None = None) -> int:
    """Console entry point: run the app, turn any error into one line and an exit code.

    Typer (standalone mode) reports a bad command line itself (exit 2) and raises
    ``SystemExit``; every other exception ends here; SIGINT and SIGTERM end the command
    with exit status 130 and one line. The console command (``argv`` None) then exits
    without the interpreter's teardown (``_exit_now``).
    """
    code = _main(argv)
    if argv is None:
        _exit_now(code)
    return code


def _exit_now(code: int) -> None:
    """Exit as the interpreter would, without its teardown: the threads joined and the exit
    handlers run (the worker pool stopped, partial folders removed), then no freeing of
    every module's objects, which takes a second or more after a run."""
    import atexit

    if not (hasattr(threading, "_shutdown") and hasattr(atexit, "_run_exitfuncs")):
        return  # another interpreter: its own exit
    for sig in (signal.SIGINT, signal.SIGTERM):  # the command is over: an interrupt now has nothing to stop
        signal.signal(sig, signal.SIG_IGN)
    sys.stdout.flush()
    sys.stderr.flush()
    threading._shutdown()
    atexit._run_exitfuncs()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def _usage_errors() -> tuple:
    """The errors that are the user's (one line, exit 2): a bad input, a checkpoint that cannot
    be resumed (searched only if the search was imported: nothing else raises it)."""
    from .errors import ConfigError

    run = sys.modules.get(f"{__package__}.search.run")
    return (ConfigError,) + ((run.ResumeError,) if run is not None else ())


def _main(argv: list[str] | None) -> int:
    # light imports only: a command starts its worker pool before its heavy ones
    from .results import INTERRUPTED, Interrupted, abandon, note_kept

    args = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args  # honoured anywhere on the line, not only before the subcommand
    args = [a for a in args if a != "--debug"]
    _MAIN_PID[0] = os.getpid()
    # the resource tracker (a process of its own, started with these flags) would warn of the
    # semaphores of workers stopped by an interrupt, after the command's last line
    if "ignore::UserWarning:multiprocessing.resource_tracker" not in sys.warnoptions:
        sys.warnoptions.append("ignore::UserWarning:multiprocessing.resource_tracker")
    INTERRUPTED.clear()
    note_kept(None)
    handlers = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            handlers[sig] = signal.signal(sig, _on_signal)
    def stopped():
        _stop_workers()
        abandon()
        typer.echo(_interrupted_line(args), err=True)
        if argv is None:  # the console command: do not wait for threads or the interpreter's teardown
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(EXIT_INTERRUPTED)
        return EXIT_INTERRUPTED

    try:
        app(args=args, prog_name="vibroopt")
    except SystemExit as exc:  # success, --help, --version, typer.Exit, bad command line
        if INTERRUPTED.is_set():  # a KeyboardInterrupt that click turned into "Aborted!"
            return stopped()
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else EXIT_ERROR)
    except (Interrupted, KeyboardInterrupt):
        return stopped()
    except Exception as exc:  # noqa: BLE001 - the one place errors become exit codes
        # raised while an interrupt unwound the command (or one a simulation swallowed and
        # reported as its failure): its consequence
        if INTERRUPTED.is_set():
            return stopped()
        if debug:
            traceback.print_exc()
        if isinstance(exc, _usage_errors()):
            typer.echo(f"error: {' '.join(str(exc).split())}", err=True)
            return EXIT_USAGE
        text = " ".join(str(exc).split())
        typer.echo(f"error: internal error ({type(exc).__name__}{': ' + text if text else ''}); "
                   "please report it with the output of --debug", err=True)
        return EXIT_ERROR
    finally:
        from .results import output_policy

        output_policy(None)  # back to the library's default
        for sig, old in handlers.items():
            signal.signal(sig, old)
    return 0


if __name__ == "__main__":
    sys.exit(main())
