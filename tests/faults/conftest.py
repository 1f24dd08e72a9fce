"""Fault injection: the ``vibroopt`` command in subprocesses, on tiny configs.

``cli(...)`` runs a command to its end; ``Running`` starts one (stderr on a pipe or on a
pseudo-terminal, in its own process group as a shell job is), waits until it really works
(a progress line on stderr) and sends a signal the way a terminal (Ctrl-C: the whole
group) or a supervisor (SIGTERM: the main process) does. The workspace holds tiny
configs: a 2 s and a 12 s drive profile, a search of 3 generations of 8 designs with its
picks verified by the reference integrator, phase 1 and 2 of the design workflow, and a
calibration against two made-up observations.
"""
from __future__ import annotations

import copy
import fcntl
import os
import pty
import re
import resource
import select
import signal
import struct
import subprocess
import sys
import termios
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

#: the promise of issue 15: a signal ends any command within this many seconds
EXIT_WITHIN_S = 2.0
#: the exit status of a run ended by SIGINT or SIGTERM
EXIT_INTERRUPTED = 130

DRAG = {"velocity_m_s": [-8.0, -4.0, 0.0, 4.0, 8.0], "force_N": [-60000.0, -15000.0, 0.0, 8000.0, 32000.0]}
TINY = {
    "vessel": {"mass": 7000.0},
    "rotor": {"mass": 500.0, "radius": 0.1, "phase_delta": 0.0, "n_split": 20},
    "gear": {"eccentricity": 0.3, "phase": 180.0},
    "drive": {"speed_rpm": 3000.0, "ramp_up_s": 0.5, "steady_s": 1.0, "ramp_down_s": 0.5, "ramp_shape": "linear"},
    "window": {"start_s": 1.0, "end_s": 1.1},
    "drag": {"points": DRAG},
}
SEARCH = {
    "variables": {"gear.eccentricity": {"low": 0.1, "high": 0.5}, "gear.phase": {"low": 150.0, "high": 210.0}},
    "objectives": [{"metric": "steady_speed_mean_m_s", "sense": "max"},
                   {"metric": "bearing_load_peak_N", "sense": "min"}],
    "decision": {"verify": True},
}
IDEAL = {
    "objectives": [{"metric": "steady_eta_effective", "sense": "max"},
                   {"metric": "steady_speed_mean_m_s", "sense": "max"}],
    "machine": {"drive.speed_rpm": {"low": 1500.0, "high": 3000.0}},
    "backward": {"knot_speeds_m_s": [0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0], "extend_to_m_s": 20.0,
                 "table_step_m_s": 0.25, "cap_fraction_mean_max": 0.6},
    "nsga2": {"population": 8, "generations": 2, "seed": 3},
    "refine": {"targets": 6, "nodes": 48, "max_iter": 400},
    "verify": "none",
}
MATCH = {
    "candidates": "sterns/candidates.csv", "id_column": "stern", "table_column": "table",
    "geometry": ["transom_immersion", "cavity_depth_m", "cavity_pitch_m"],
    "velocity_range_m_s": [-8, 8], "grid_step_m_s": 0.5, "grid_policy": "resample",
    "weighting": "dissipated_power", "starts": 2, "nodes": 48, "transient": False,
}


def tiny(**sections) -> dict:
    """The tiny 2 s design with some sections replaced or added."""
    data = copy.deepcopy(TINY)
    data.update(copy.deepcopy(sections))
    return data


def write_yaml(path: Path, data) -> Path:
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def work(tmp_path_factory) -> Path:
    """A folder with every tiny config; commands run in a copy-free cwd below it."""
    root = tmp_path_factory.mktemp("faults")
    write_yaml(root / "tiny.yaml", tiny())
    long = tiny()
    # long enough that the reference (~1 s for 40 s simulated, quiet) is still running when a
    # test's signal comes after its first progress line, on a busy machine too
    long["drive"].update(ramp_up_s=10.0, steady_s=200.0, ramp_down_s=10.0)
    long["window"] = {"start_s": 15.0, "end_s": 15.1}
    write_yaml(root / "long.yaml", long)
    # a search whose picks' reference runs take seconds (the 220 s profile): still verifying
    # a second after the verification's progress line
    write_yaml(root / "longsearch.yaml", dict(long, search=SEARCH,
                                              algorithm={"population": 8, "generations": 3, "seed": 1}))
    write_yaml(root / "search.yaml", tiny(search=SEARCH, algorithm={"population": 8, "generations": 3, "seed": 1}))
    write_yaml(root / "bigsearch.yaml", tiny(search=dict(SEARCH, decision={"verify": False}),
                                             algorithm={"population": 400, "generations": 60, "seed": 1}))
    write_yaml(root / "mid.yaml", tiny(search=dict(SEARCH, decision={"verify": False}),
                                       algorithm={"population": 40, "generations": 14, "seed": 2}))
    write_yaml(root / "ideal.yaml", tiny(drag={"table": "fid4.csv"}, ideal_drag=IDEAL))
    stern = tiny(drag={"table": "sterns/ideal_target_13m.csv"}, match_stern=MATCH)
    write_yaml(root / "stern.yaml", stern)
    (root / "obs.csv").write_text(
        "case,vessel.mass,eta_paper,eta_paper_sigma,speed_mean_m_s,speed_mean_m_s_sigma\n"
        "a,7000,0.5,0.05,0.3,0.03\nb,8000,0.45,0.05,0.25,0.03\n", encoding="utf-8")
    write_yaml(root / "calib.yaml", tiny(calibration={
        "observations": "obs.csv", "parameters": {"gear.eccentricity": [0.1, 0.6]},
        "metrics": ["eta_paper", "speed_mean_m_s"], "starts": 2, "seed": 1}))
    (root / "designs.csv").write_text("gear.eccentricity,drive.speed_rpm\n0.3,3000\n0.4,2500\n", encoding="utf-8")
    return root


@pytest.fixture
def cwd(work, tmp_path) -> Path:
    """A fresh working directory for one test, with the tiny configs linked in."""
    for p in work.iterdir():
        (tmp_path / p.name).symlink_to(p)
    return tmp_path


def _env(extra=None):
    env = dict(os.environ, PYTHONUNBUFFERED="1", COLUMNS="200", NO_COLOR="1", TERM="dumb")
    env.pop("FORCE_COLOR", None)
    env.update(extra or {})
    return env


@dataclass
class Done:
    code: int
    out: str
    err: str
    elapsed_s: float
    cpu_s: float  # CPU time of the command and its workers: what it computed, whatever the load


def children_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def cli(*args, cwd, env=None, timeout=300) -> Done:
    """Run ``python -m vibroopt.cli ARGS`` to its end (stdout and stderr on pipes)."""
    started, cpu = time.monotonic(), children_cpu_s()
    proc = subprocess.run([sys.executable, "-m", "vibroopt.cli", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout, env=_env(env))
    return Done(proc.returncode, proc.stdout, proc.stderr, time.monotonic() - started, children_cpu_s() - cpu)


class Running:
    """A command started in its own process group, its stdout and stderr collected live."""

    def __init__(self, *args, cwd, terminal=False, env=None):
        self.terminal = terminal
        self._out, self._err = [], []
        if terminal:  # stderr on a pseudo-terminal: progress bars as a user sees them
            master, slave = pty.openpty()
            # a real terminal's size (a fresh pty has 0 columns: bars would draw nothing)
            fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 50, 160, 0, 0))
            stderr = slave
        else:
            stderr = subprocess.PIPE
        self.proc = subprocess.Popen([sys.executable, "-m", "vibroopt.cli", *map(str, args)], cwd=cwd,
                                     stdout=subprocess.PIPE, stderr=stderr, env=_env(env), start_new_session=True)
        self.started = time.monotonic()
        self.signalled = None
        if terminal:
            os.close(slave)
            self._threads = [threading.Thread(target=self._read_fd, args=(master, self._err), daemon=True)]
        else:
            self._threads = [threading.Thread(target=self._read_fd, args=(self.proc.stderr.fileno(), self._err),
                                              daemon=True)]
        self._threads.append(threading.Thread(target=self._read_fd, args=(self.proc.stdout.fileno(), self._out),
                                              daemon=True))
        for t in self._threads:
            t.start()

    @staticmethod
    def _read_fd(fd, sink):
        while True:
            try:
                r, _, _ = select.select([fd], [], [], 0.2)
                if not r:
                    continue
                data = os.read(fd, 65536)
            except OSError:
                break
            if not data:
                break
            sink.append(data.decode("utf-8", "replace"))

    @property
    def err(self) -> str:
        return "".join(self._err)

    @property
    def out(self) -> str:
        return "".join(self._out)

    def wait_for(self, pattern, timeout=60.0) -> bool:
        """Wait until stderr matches ``pattern`` (regex); False if the command ended or timed out."""
        rx = re.compile(pattern)
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if rx.search(self.err):
                return True
            if self.proc.poll() is not None:
                return bool(rx.search(self.err))
            time.sleep(0.05)
        return False

    def send(self, sig=signal.SIGINT, group=None):
        """Ctrl-C reaches the whole foreground group; SIGTERM (default) the main process only."""
        group = (sig == signal.SIGINT) if group is None else group
        self.signalled = time.monotonic()
        if group:
            os.killpg(self.proc.pid, sig)
        else:
            self.proc.send_signal(sig)

    def finish(self, timeout=120.0):
        """Wait for the end; returns (exit code, seconds from the signal to the exit)."""
        try:
            code = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            code = self.proc.wait()
        ended = time.monotonic()
        for t in self._threads:
            t.join(timeout=5)
        return code, ended - (self.signalled or self.started)

    def group_alive(self, grace_s: float = 1.0) -> bool:
        """Whether any process of the command's group (a worker) outlives it by ``grace_s``
        (multiprocessing's resource tracker ends when it sees its parent gone)."""
        end = time.monotonic() + grace_s
        while True:
            if not self._group_members():
                return False
            if time.monotonic() > end:
                return True
            time.sleep(0.05)

    def _group_members(self) -> list[int]:
        """Live processes of the group (zombies do not count: a container's init may never
        reap an orphan that has ended)."""
        alive = []
        for stat in Path("/proc").glob("[0-9]*/stat"):
            try:
                fields = stat.read_text().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue
            if int(fields[2]) == self.proc.pid and fields[0] != "Z":
                alive.append(int(stat.parent.name))
        return alive

    def kill(self):
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


@pytest.fixture
def running():
    """``running(*args, cwd=..., terminal=False)``: start a command; killed at teardown."""
    started = []

    def start(*args, **kw):
        r = Running(*args, **kw)
        started.append(r)
        return r

    yield start
    for r in started:
        if r.proc.poll() is None:
            r.kill()
            r.proc.wait()
        else:
            time.sleep(0.2)
            if r.group_alive():  # leftover workers: a failure of the test, but do not leak them
                r.kill()


def partial_leftovers(folder: Path) -> list[str]:
    """Half-written things anywhere below ``folder``: partial run folders, temporary files."""
    bad = []
    for p in folder.rglob("*"):
        if ".partial-" in p.name or (p.name.startswith(".") and p.name.endswith(".tmp")) or ".old-" in p.name:
            bad.append(str(p.relative_to(folder)))
    return bad


TRACEBACK = re.compile(r"Traceback \(most recent call last\)|^\s*File \".*\", line \d+", re.M)


def one_line_error(err: str) -> str:
    """The last non-empty stderr line, after progress output; asserts there is no traceback."""
    assert not TRACEBACK.search(err), err
    lines = [ln for ln in re.split(r"[\r\n]+", err) if ln.strip()]
    assert lines, "nothing on stderr"
    return lines[-1]
