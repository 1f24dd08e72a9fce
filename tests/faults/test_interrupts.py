"""Interrupts: Ctrl-C (SIGINT to the job's process group) and SIGTERM (to the main process)
while a command works. Each must end within 2 s with exit 130, print one line saying what
was kept and the exact command that resumes, no traceback, nothing half written, no worker
left running; an interrupted solve is never saved as a result."""
from __future__ import annotations

import re
import shlex
import signal
import time

import pytest

from conftest import EXIT_INTERRUPTED, EXIT_WITHIN_S, TRACEBACK, cli, partial_leftovers

#: a progress line of any stage, on a terminal (a bar) or on a pipe (a plain line)
WORKING = r"(\d+%\||\d+/\d+|\bgen(eration)? \d+)"


def interrupted(run, cwd, sig, *, command_prefix):
    """Common assertions; returns the closing line."""
    code, took = run.finish()
    err = run.err
    assert code == EXIT_INTERRUPTED, f"exit {code} after the signal; stderr:\n{err[-2000:]}"
    assert took < EXIT_WITHIN_S, f"took {took:.1f} s to stop"
    assert not TRACEBACK.search(err), err[-3000:]
    lines = [ln.strip() for ln in re.split(r"[\r\n]+", err) if ln.strip()]
    last = lines[-1]
    assert "interrupt" in last.lower() or "stopped" in last.lower(), last
    assert command_prefix in last, f"no resume command {command_prefix!r} in: {last}"
    assert not partial_leftovers(cwd), partial_leftovers(cwd)
    time.sleep(0.3)
    assert not run.group_alive(), "a worker process outlived the command"
    return last


def resume_command(line):
    """The command in the closing line (after 'vibroopt'), split like a shell."""
    m = re.search(r"(vibroopt .*?)(?:[`'\"]?\s*$)", line)
    assert m, line
    return shlex.split(m.group(1).strip("`'\""))[1:]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_simulate_stops_and_keeps_nothing(cwd, running, sig):
    run = running("simulate", "long.yaml", "--out", "sim", cwd=cwd, terminal=sig == signal.SIGINT)
    assert run.wait_for(WORKING, 90), run.err
    time.sleep(0.5)
    run.send(sig)
    last = interrupted(run, cwd, sig, command_prefix="vibroopt simulate long.yaml")
    assert not (cwd / "sim").exists()
    assert "--out sim" in last


def test_a_forced_replacement_keeps_the_old_run_until_the_new_one_is_complete(cwd, running):
    old = cwd / "sim"
    r = cli("simulate", "tiny.yaml", "--method", "fast", "--out", "sim", cwd=cwd)
    assert r.code == 0, r.err
    before = {p.name: p.read_bytes() for p in old.iterdir()}
    run = running("simulate", "long.yaml", "--out", "sim", "--force", cwd=cwd)
    assert run.wait_for(WORKING, 90), run.err
    run.send(signal.SIGTERM)
    code, _ = run.finish()
    assert code == EXIT_INTERRUPTED, run.err
    assert {p.name: p.read_bytes() for p in old.iterdir()} == before
    assert not partial_leftovers(cwd)


def test_optimise_stops_within_2_s_and_says_how_to_resume(cwd, running):
    run = running("optimise", "bigsearch.yaml", "--out", "big", cwd=cwd, terminal=True)
    assert run.wait_for(r"gen(eration)? [2-9]", 120), run.err
    run.send(signal.SIGINT)
    last = interrupted(run, cwd, signal.SIGINT, command_prefix="vibroopt optimise bigsearch.yaml")
    assert "--resume" in last and "--out big" in last, last
    assert not (cwd / "big").exists()
    assert (cwd / "big.checkpoint.pkl").is_file(), "the checkpoint is what was kept"


def test_optimise_stops_within_2_s_during_the_verification(cwd, running):
    run = running("optimise", "longsearch.yaml", "--out", "opt", cwd=cwd)
    # the verification's own progress line: interrupt when the search is over and the
    # reference runs (seconds each on the 220 s profile) have started
    if not run.wait_for(r"(?i)verif", 150):
        pytest.fail("no progress line for the verification stage:\n" + run.err[-1000:])
    time.sleep(1.0)
    run.send(signal.SIGINT)
    last = interrupted(run, cwd, signal.SIGINT, command_prefix="vibroopt optimise longsearch.yaml")
    assert "--resume" in last
    assert not (cwd / "opt").exists()


def test_batch_workers_stop_without_tracebacks(cwd, running):
    run = running("batch", "bigsearch.yaml", "--workers", "2", "--out", "many", cwd=cwd, terminal=True)
    assert run.wait_for(WORKING, 120) or run.wait_for(r"batch", 1), run.err
    time.sleep(3.0)  # the spawned workers are busy
    run.send(signal.SIGINT)
    last = interrupted(run, cwd, signal.SIGINT, command_prefix="vibroopt batch bigsearch.yaml")
    assert "--resume" in last
    assert not (cwd / "many" / "bigsearch").exists()


def test_resume_without_a_checkpoint_is_one_line_exit_2(cwd):
    r = cli("optimise", "search.yaml", "--out", "none", "--resume", cwd=cwd)
    assert r.code == 2, (r.code, r.err[-500:])
    line = [ln for ln in r.err.splitlines() if ln.strip()][-1]
    assert line.startswith("error:") and "checkpoint" in line, line
    assert not (cwd / "none").exists()


def test_an_interrupted_ipopt_solve_is_never_saved(cwd, running):
    run = running("ideal-drag", "ideal.yaml", "--out", "ideal", cwd=cwd, terminal=True)
    assert run.wait_for(r"IPOPT", 180), run.err
    time.sleep(0.3)
    run.send(signal.SIGINT)
    interrupted(run, cwd, signal.SIGINT, command_prefix="vibroopt ideal-drag ideal.yaml")
    assert not (cwd / "ideal").exists(), "an interrupted refinement was written as a result"


@pytest.mark.parametrize("args, prefix", [
    (["calibrate", "calib.yaml", "--out", "cal"], "vibroopt calibrate calib.yaml"),
    (["reproduce", "table3", "--out", "t3", "--method", "reference", "--workers", "1"], "vibroopt reproduce table3"),
], ids=["calibrate", "reproduce"])
def test_every_long_command_stops_on_sigint(cwd, running, args, prefix):
    run = running(*args, cwd=cwd, terminal=True)
    assert run.wait_for(WORKING, 120), run.err
    time.sleep(0.5)
    run.send(signal.SIGINT)
    interrupted(run, cwd, signal.SIGINT, command_prefix=prefix)
    assert not (cwd / args[args.index("--out") + 1]).exists()
