"""Multi-objective design search (issue 4): pymoo problems over vectorised simulations.

Modules, in the order a run uses them:

- ``schema``    the ``search:`` and ``algorithm:`` config sections (pydantic)
- ``variables`` decision vector -> ``Design`` (incl. the N-row backward drag curves)
- ``problem``   the pymoo ``Problem``: objectives and constraints (g <= 0) of a population
- ``run``       the generation loop: ask/tell, checkpoints, resume, live hypervolume
- ``front``     fronts of result tables: non-dominated filter, normalised hypervolume
- ``decision``  knee and pseudo-weight designs of a front
- ``verify``    re-simulation of chosen designs with the reference integrator
- ``batch``     evaluation on local processes or a Dask cluster, chunks of designs per task

This package imports nothing heavy at import time: ``vibroopt.config`` imports ``schema``.
"""
