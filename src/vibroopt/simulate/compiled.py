"""The reference simulator's compiled integration engine (numba DOP853).

``reference.simulate_reference(..., engine="compiled")`` runs on it: the right-hand side is
the physics functions themselves, compiled by numba together with an 8th-order DOP853 with
scipy's step control and dense output (``compiled_kernels``); the procedure and the metrics
are reference.py's own. numba is imported on first use.

The kernels are generated once into a module file under the cache directory
(``$VIBROOPT_CACHE_DIR``, default ``~/.cache/vibroopt``), named by a hash of every source
it copies, so numba's on-disk cache is never stale when a physics formula changes.
"""
from __future__ import annotations

import ast
import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
import textwrap
import types
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..physics import drag as _drag, loads
from ..physics.drive import drive_motion
from ..physics.gears import crank_kinematics
from ..physics.motion import (hull_acceleration, hull_velocity, relative_momentum,
                              relative_momentum_rate)
from . import _quadrature as _quad
from . import compiled_kernels as kernels
from . import transient_kernels

if TYPE_CHECKING:
    from .reference import _Model

#: physics functions the right-hand side calls (their callees are copied too)
_PHYSICS = (drive_motion, crank_kinematics, relative_momentum, relative_momentum_rate,
            hull_velocity, hull_acceleration, loads.crank_torque, loads.input_power, _drag._hermite)
#: small kernels inlined into their callers (numba does not inline across functions otherwise)
_INLINED = ("drag_force", "rate", "put", "extra_stages", "interpolant")
_ENTRY = ("rate_call", "dop853", "dense_eval")
#: the same for the fast path's transient
_TRANSIENT_PHYSICS = (drive_motion, _drag._hermite, _quad.hermite_value, _quad.hermite_slope,
                      _quad.hermite_curvature, _quad._bernoulli2, _quad._bernoulli3, _quad._bernoulli4)
_TRANSIENT_ENTRY = ("bisect", "scalar_hermite_root", "drive_rate", "turn_kink_error", "transient_run")
#: kernels any kernel module may call (copied in where it does not define them), inlined
_SHARED = (transient_kernels.rk4_pieces,)

_XP_SOURCE = '''
import math
import types as _types
import numpy as np
from numba import njit

NUMPY = None  # the physics functions' default namespace, never used here


@njit(cache=True, inline="always")
def _where(cond, a, b):
    return a if cond else b


@njit(cache=True, inline="always")
def _minimum(a, b):
    return min(a, b)


@njit(cache=True, inline="always")
def _maximum(a, b):
    return max(a, b)


@njit(cache=True, inline="always")
def _abs(a):
    return abs(a)


# the physics._xp namespace for numba: a module, which nopython code can take as an argument
XP = _types.ModuleType("XP")
XP.sin, XP.cos, XP.arctan2, XP.sqrt, XP.pi = math.sin, math.cos, math.atan2, math.sqrt, math.pi
XP.abs, XP.minimum, XP.maximum, XP.where = _abs, _minimum, _maximum, _where
'''

#: the reference engine's module only: scipy's DOP853 tableau (importing scipy.integrate
#: takes half a second, which the fast path's kernels, loaded by every worker pool, skip)
_DOP853_SOURCE = '''
from scipy.integrate._ivp import dop853_coefficients as _c

A, B, C, D = _c.A, _c.B, _c.C, _c.D
E3, E5 = _c.E3, _c.E5
'''

_modules = {}  # tag -> the generated module loaded in this process


class _LiteralMessages(ast.NodeTransformer):
    """f-strings (error messages) become their literal text: numba does not format."""

    def visit_JoinedStr(self, node):
        text = "".join(v.value for v in node.values if isinstance(v, ast.Constant))
        return ast.copy_location(ast.Constant(text), node)


def _function_sources(roots):
    """Source of the functions ``roots`` and the physics functions they call, callees first, f-strings literal."""
    seen, order = set(), []

    def visit(fn):
        if fn in seen:
            return
        seen.add(fn)
        for name in fn.__code__.co_names:
            obj = fn.__globals__.get(name)
            if isinstance(obj, types.FunctionType) and obj.__module__.startswith("vibroopt.physics"):
                visit(obj)
        order.append(fn)

    for fn in roots:
        visit(fn)
    names = [fn.__name__ for fn in order]
    if len(set(names)) != len(names):
        raise RuntimeError(f"physics functions with the same name cannot share one kernel module: {names}")
    out = []
    for fn in order:
        tree = _LiteralMessages().visit(ast.parse(textwrap.dedent(inspect.getsource(fn))))
        out.append(ast.unparse(ast.fix_missing_locations(tree)))
    return names, out


def _cache_dir():
    return Path(os.environ.get("VIBROOPT_CACHE_DIR") or Path.home() / ".cache" / "vibroopt")


def _generated_module(tag, roots, kernel_source, inlined, entries, inline_roots=True, header=""):
    """A generated, jitted kernel module (built and imported once per process).

    The functions ``roots`` (and their physics callees), the ``_SHARED`` kernels it calls
    and the module ``kernel_source`` are copied into one file named by a hash of its text
    (jitted with the options ``kernel_source.JIT_OPTIONS`` if it has them), after ``_XP_SOURCE``
    and ``header`` (source text: imports and constants the kernels need);
    ``inlined`` (with the shared kernels, and the roots if ``inline_roots``) are jitted for inlining in numba's IR, ``entries`` (and else the
    roots) as functions of their own (numba caches each on disk; LLVM may still inline
    them, at a fraction of the compile time).
    """
    if tag in _modules:
        return _modules[tag]
    try:
        import numba
    except ImportError:
        raise ImportError("the compiled kernels need numba: pip install numba "
                          "(or use the DOP853 path, simulate_reference)") from None
    names, sources = _function_sources(roots)
    calls = {name for fn in vars(kernel_source).values()
             if isinstance(fn, types.FunctionType) and fn.__module__ == kernel_source.__name__
             for name in fn.__code__.co_names}
    shared = [fn for fn in _SHARED if fn.__name__ in calls]
    sources += [inspect.getsource(fn) for fn in shared if getattr(kernel_source, fn.__name__, None) is not fn]
    inlined = (names if inline_roots else []) + list(inlined) + [fn.__name__ for fn in shared]
    entries = ([] if inline_roots else names) + list(entries)
    options = "".join(f", {key}={value!r}" for key, value in getattr(kernel_source, "JIT_OPTIONS", {}).items())
    text = "\n\n".join([_XP_SOURCE + header, *sources, inspect.getsource(kernel_source),
                        f"for _name in {inlined!r}:\n    globals()[_name] = njit(cache=True, inline='always'{options})(globals()[_name])\n"
                        f"for _name in {tuple(entries)!r}:\n    globals()[_name] = njit(cache=True{options})(globals()[_name])\n"])
    import scipy

    # scipy's coefficients and numba's code generation are frozen into the cache too
    versions = f"numba {numba.__version__} numpy {np.__version__} scipy {scipy.__version__}"
    digest = hashlib.sha256((text + versions).encode()).hexdigest()[:16]
    folder = _cache_dir() / "kernels"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:  # a read-only home: a per-user temporary folder
        folder = Path(tempfile.gettempdir()) / f"vibroopt-kernels-{os.getuid()}"
        folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"vibroopt_{tag}_{digest}.py"
    if not path.exists():
        tmp = path.with_name(f".{path.name}.{os.getpid()}")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    name = f"_vibroopt_{tag}_{digest}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _modules[tag] = module
    return module


def _kernel_module():
    """The reference engine's kernels: right-hand side, DOP853, dense output."""
    return _generated_module("kernels", _PHYSICS, kernels, _INLINED, _ENTRY, header=_DOP853_SOURCE)


def transient_module():
    """The fast path's transient kernel (``transient_kernels``): a few seconds to compile, once."""
    return _generated_module("transient", _TRANSIENT_PHYSICS, transient_kernels,
                             ("table_drag", "turn_mean_drag", "power_form"), _TRANSIENT_ENTRY, inline_roots=False)


# ------------------------------------------------------------------------------------------
# the engine: the same calls as reference.py's scipy DOP853, compiled

#: The run's steps (``CompiledEngine.grid``): RUN_STEP_CAP times the reference's step cap at a
#: tolerance RUN_TIGHTEN times the reference's, so that the error control rather than the cap
#: sets them. On the 40 s paper run: 3.14 M right-hand-side calls (3.15 M before the steps across
#: the drag table's nodes were bounded, at 0.1), the distance within 5e-8 of a run at 1e-2 x the
#: tolerance; the window's and the periodic orbit's own integrations set the other metrics' error.
RUN_STEP_CAP = 4.0
RUN_TIGHTEN = 0.3


def _rtol():
    from .reference import RTOL  # imported by then: the engine runs for reference.py

    return RTOL


class _DenseSolution:
    """Dense output on [t0, t1], called like scipy's ``OdeSolution``: sol(t) -> (n,) or (n, M)."""

    def __init__(self, module, t_old, h, y_old, F, count):
        self._eval = module.dense_eval
        self._data = (t_old[:count].copy(), h[:count].copy(), y_old[:count].copy(), F[:count].copy(), count)

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        out = self._eval(np.atleast_1d(t).ravel(), *self._data)
        return out[:, 0] if t.ndim == 0 else out.reshape((out.shape[0],) + t.shape)


class CompiledEngine:
    """Integration of one design's momentum-form states in compiled code."""

    name = "compiled"

    def __init__(self, model: _Model):
        self.module = _kernel_module()
        self.model = model
        d, c = model.d, model.curve
        p = np.zeros(kernels.N_PARAMS)
        p[kernels.P_ROTOR_MASS], p[kernels.P_RADIUS], p[kernels.P_DELTA] = model.m, model.r, model.delta
        p[kernels.P_ECC], p[kernels.P_PSI], p[kernels.P_OMEGA] = model.e, model.psi, model.omega
        p[kernels.P_INERTIA] = model.inertia
        p[kernels.P_UP], p[kernels.P_HOLD], p[kernels.P_DOWN] = d["ramp_up"], d["steady"], d["ramp_down"]
        if model.profile[3] not in ("linear", "cosine"):
            raise ValueError(f"ramp shape must be linear or cosine, got {model.profile[3]!r}")
        p[kernels.P_COSINE] = 1.0 if model.profile[3] == "cosine" else 0.0
        self.args = (p, np.ascontiguousarray(c.velocity), np.ascontiguousarray(c.force[0]),
                     np.ascontiguousarray(c._slope[0]), np.ascontiguousarray(c._h))

    def _call(self, t0, s0, t_stops, steady, work, tighten=1.0, h_abs=0.0, dense=False, sample=False, cap=1.0):
        m = self.model
        capacity = int((t_stops[-1] - t0) / m.max_step() * 1.5) + 64
        out = self.module.dop853(*self.args, steady, work, float(t0), np.asarray(s0, dtype=float),
                                 np.asarray(t_stops, dtype=float), _rtol() * tighten, m.atol() * tighten,
                                 m.max_step() * cap, h_abs, dense, capacity, sample)
        states, h_abs, nfev, status = out[:4]
        m.nfev += int(nfev)
        if status != 0 or not np.all(np.isfinite(states)):
            why = "step size too small" if status == 1 else "state not finite"
            raise FloatingPointError(f"integration failed on [{t0:.4f}, {t_stops[-1]:.4f}] s: {why}")
        return states, h_abs, out[4:]

    def grid(self, t_grid, s0, progress=None, chunks=200):
        """States at every time of t_grid (t_grid[0] is the start) on the ramped profile.

        The steps end at the ends of ``chunks`` pieces and at the profile's corners (the end
        of the start-up ramp and of the hold: kinks of theta_m', which a step must not
        straddle); the other times are dense-output samples.
        """
        states = np.zeros((len(t_grid), 3))
        states[0] = s0
        up, hold = self.model.profile[:2]
        kinks = [c for c in (up, up + hold) if t_grid[0] < c < t_grid[-1]]
        t, s, h_abs = t_grid[0], states[0], 0.0
        edges = np.unique(np.linspace(1, len(t_grid), chunks + 1).astype(int))
        for a, b in zip(edges[:-1], edges[1:]):
            k = a
            while k < b:
                stops = t_grid[k:b]
                kink = next((c for c in kinks if t < c < stops[-1]), None)
                i = len(stops) if kink is None else int(np.searchsorted(stops, kink))
                piece = stops if kink is None else np.append(stops[:i], kink)
                out, h_abs, _ = self._call(t, s, piece, False, False, RUN_TIGHTEN, h_abs, sample=True,
                                           cap=RUN_STEP_CAP)
                states[k:k + i] = out[:i]
                t, s, k = piece[-1], out[-1], k + i
            if progress is not None:
                progress((b - 1) / (len(t_grid) - 1))
        return states

    def state(self, t0, s0, t1, steady=False, tighten=1.0):
        """State at t1 from (t0, s0)."""
        return self._call(t0, s0, np.array([t1]), steady, False, tighten)[0][0]

    def dense(self, t0, t1, s0, steady):
        """Work-state integration with dense output on [t0, t1] (``reference._dense``)."""
        _, _, (t_old, h, y_old, F, count) = self._call(t0, list(s0) + [0.0, 0.0], np.array([t1]),
                                                       steady, True, dense=True)
        return _DenseSolution(self.module, t_old, h, y_old, F, count)


def warm_up(reference: bool = True, isolated: bool = True):
    """Compile (once per machine: minutes of CPU, cached) and load every kernel into this process.

    numba compiles a kernel at its first call: the fast path on one design with its run,
    (``reference``) a short reference run (the rhs, DOP853 and dense output, with and
    without the work states) and (``isolated``) the same design on a mount make those
    calls with the argument types of the real ones.
    """
    from ..data import data_path
    from ..physics.drag import DragCurve
    from . import steady
    from .design import Design

    omega = 600 * np.pi / 30
    design = Design(vessel_mass=7000.0, rotor_mass=500.0, radius=0.1, eccentricity=0.3, gear_phase=np.pi,
                    phase_delta=0.0, speed=omega, drag=DragCurve.from_csv(data_path("fid4.csv")),
                    ramp_up=0.1, steady=0.1, ramp_down=0.1, window_start=0.1, window_end=0.1 + 2 * np.pi / omega)
    steady.evaluate(design, transient=True)
    if reference:
        from .reference import simulate_reference

        simulate_reference(design, engine="compiled")
    if isolated:  # a stiff mount on which this design runs "ok": its transient kernel too
        from . import isolated as _isolated
        from .isolated_design import Isolator

        _isolated.evaluate(design, Isolator(1e10, 1e5, 500.0), transient=True)
