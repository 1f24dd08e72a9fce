"""Imported by the worker pool's fork server after ``_forkserver`` when the command runs
designs on isolators (``pool.start(isolated=True)``): the mounts' kernels loaded there too."""
try:
    from .compiled import warm_up

    warm_up(reference=False, isolated=True)
except Exception:  # noqa: BLE001 - the workers then load (or fail on) the kernels themselves
    pass
