"""Array namespaces: one formula, evaluated on numpy arrays or on Python floats.

Every physics function takes ``xp=np`` by default. The reference integrator calls the
same functions with ``xp=SCALAR`` inside its right-hand side, where numpy's per-call
overhead on 0-d inputs (about 1 us a ufunc) would dominate two million calls. Keeping a
single source for each formula is the point: there is no separate "fast scalar" copy.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

SCALAR = SimpleNamespace(
    sin=math.sin,
    cos=math.cos,
    arctan2=math.atan2,
    sqrt=math.sqrt,
    abs=abs,
    minimum=min,
    maximum=max,
    where=lambda cond, a, b: a if cond else b,
    pi=math.pi,
)

NUMPY = SimpleNamespace(
    sin=np.sin,
    cos=np.cos,
    arctan2=np.arctan2,
    sqrt=np.sqrt,
    abs=np.abs,
    minimum=np.minimum,
    maximum=np.maximum,
    where=np.where,
    pi=np.pi,
)
