"""Imported once by the worker pool's fork server (``simulate.pool``): the fast path's compiled
kernels loaded there (compiled the first time on a machine), so that each worker forked from
it starts with them instead of loading them itself (numba's start-up, ~1 s a process)."""
import signal

# Ctrl-C reaches the whole process group: the command stops the server (SIGTERM), which
# must not print a traceback from the middle of a compilation meanwhile
signal.signal(signal.SIGINT, signal.SIG_IGN)
try:
    from .compiled import warm_up

    # the fast path's: a command's first batch waits for them; the reference's and the
    # mounts' load in the workers that run those (after a search: beside its figures)
    warm_up(reference=False, isolated=False)
except Exception:  # noqa: BLE001 - the workers then load (or fail on) the kernels themselves
    pass
