"""``TurnModel``: the turn-averaged steady state of one machine with a ``SmoothDrag`` curve in
casadi, and its IPOPT refinement (max one objective s.t. the other >= a target and the limits).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..config.design_flow import SMOOTH_METRICS
from ..config.search import G0
from ..physics import loads
from ..physics.gears import gear_k
from ..simulate.design import Design
from .smooth_drag import MIN_SLOPE, SmoothDrag
from .turn import casadi_namespace, machine_params, solve_orbit, turn_geometry, turn_state


# ----------------------------------------------------------------------------------------
# casadi: the symbolic model and the refinement NLP


#: constraints of ``config.search.Constraints`` the NLP expresses smoothly (peaks on the nodes)
NLP_CONSTRAINTS = ("bearing_static_safety_min", "bearing_life_min_h", "crank_speed_within_bearing_limit",
                   "hull_accel_peak_max_g", "engine_power_max_kW", "motor_torque_peak_max_Nm",
                   "time_outside_data_frac_max")

class TurnSolution(NamedTuple):
    """The model's unknowns at a solved turn and whether Newton converged."""

    z: np.ndarray              # (n + 1,): mean speed V [m/s], then the ripple on the nodes [m/s]
    converged: bool


class TurnMetrics(NamedTuple):
    speed: float               # mean hull speed y'_m [m/s]
    power: float               # mean drive power P_mav [W]
    eta: float                 # eta_E


@dataclass
class RefineResult:
    """One IPOPT solve: parameters, the model's metrics, IPOPT's status."""

    c: np.ndarray
    machine: np.ndarray
    speed: float
    eta: float
    power_kW: float
    success: bool
    status: str
    iterations: int
    wall_time_s: float
    start_speed: float = float("nan")
    start_eta: float = float("nan")


class TurnModel:
    """The turn-averaged steady state of one machine with a ``SmoothDrag`` curve, in casadi.

    Parameters
    ----------
    template : Design
        One design: every machine parameter not in ``free`` keeps its value.
    drag : SmoothDrag
    free : sequence of str
        Free machine parameters (fields of ``config.design_flow.MACHINE_KEYS``; "mass_ratio" = vessel mass / rotor mass),
        in SI units (angles rad, speed rad/s).
    bounds : sequence of (low, high)
        Their bounds (SI).
    n : int
        Phase nodes per turn (``simulate.steady.N_STEADY`` = 96).
    constraints : dict
        Active machine limits, ``search.schema.Constraints.active()`` (config units).
    margin : float
        Relative margin on the node-peak limits (the fast simulator refines peaks between
        nodes).
    stop : callable, optional
        ``stop() -> bool``, asked at the end of every IPOPT iteration: True stops the solve
        there (status ``User_Requested_Stop``; e.g. a command that was interrupted).
    """

    def __init__(self, template: Design, drag: SmoothDrag, free=(), bounds=(), n=96, constraints=None,
                 margin=0.005, stop=None):
        import casadi as ca

        self.ca = ca
        self.stop = stop
        self.template = template
        self.drag = drag
        self.free = tuple(free)
        self.bounds = np.array(bounds, dtype=float).reshape(-1, 2)
        self.n = int(n)
        self.constraints = dict(constraints or {})
        self.margin = float(margin)
        xp = casadi_namespace()
        self.xp = xp
        J, nf = drag.J, len(self.free)
        # the drag of one node in SX (a small expression), mapped over the nodes in MX: the
        # NLP's graph stays compact and its exact Hessian is cheap to build
        ys, cs_ = ca.SX.sym("y"), ca.SX.sym("c", J)
        node_drag = ca.Function("node_drag", [ys, cs_], [drag.force(ys, cs_, xp)])
        mapped = node_drag.map(self.n)
        self.node_drag = node_drag
        self.V = ca.MX.sym("V")
        self.r = ca.MX.sym("r", self.n)
        self.c = ca.MX.sym("c", J)
        self.m = ca.MX.sym("m", nf)
        p = machine_params(template, self.free, [self.m[i] for i in range(nf)])
        self.p = p
        geo = turn_geometry(p, self.n, xp)
        self.geo = geo
        st = turn_state(p, geo, self.V, self.r, lambda y: mapped(y.T, self.c).T, xp)
        self.fscale = max(float(np.max(np.abs(drag.cap(drag.knot_speeds)))), 1.0) / 10.0
        res = ca.vertcat(st["residual"][0] / self.fscale, st["residual"][1])
        speed = st["speed"]
        power = st["power"]
        eta = node_drag(speed, self.c) * speed / power
        self.z = ca.vertcat(self.V, self.r)
        self.res = res
        self.st = st
        self.speed, self.power, self.eta = speed, power, eta
        self._res_fn = ca.Function("residual", [self.z, self.c, self.m], [res])
        self._jac_fn = ca.Function("res_jacobian", [self.z, self.c, self.m], [ca.jacobian(res, self.z)])
        self._metrics_fn = ca.Function("metrics", [self.z, self.c, self.m], [speed, power, eta])
        self._solvers = {}
        self._linear = []  # (row over c, low, high): extra linear constraints on c

    def add_linear_constraint(self, row, low, high):
        """low <= row . c <= high (e.g. a stern budget on the mean cap fraction)."""
        self._linear.append((np.asarray(row, float), float(low), float(high)))
        self._solvers = {}

    # numeric solve of the equations at fixed parameters (the start point) ----------------
    def orbit(self, c, machine=(), speed0=None, tol=1e-12, max_iter=50) -> TurnSolution:
        """The orbit at fixed (c, machine) by damped Newton on the equations."""
        c = np.asarray(c, float)
        m = np.asarray(machine, float)
        if speed0 is None or not np.isfinite(speed0):
            # a start from the numpy orbit (bracketed, robust)
            d = self._design_of(m)
            o = solve_orbit(d, lambda y: self.drag.force(y, c), self.n)
            z = np.concatenate([[o.speed - 0.0], o.ripple])
            # V is the mean of y minus the mean of (r - omega q1/M_h)
            z[0] = self._mean_offset(z, c, m, o.speed)
        else:
            z = np.zeros(self.n + 1)
            z[0] = speed0
        for _ in range(max_iter):
            f = np.asarray(self._res_fn(z, c, m)).ravel()
            if not np.all(np.isfinite(f)):
                return TurnSolution(z, False)
            if np.max(np.abs(f)) < tol:
                return TurnSolution(z, True)
            Jm = np.asarray(self._jac_fn(z, c, m))
            try:
                dz = np.linalg.solve(Jm, -f)
            except np.linalg.LinAlgError:
                return TurnSolution(z, False)
            step = 1.0
            norm = np.linalg.norm(f)
            for _ in range(30):
                trial = z + step * dz
                ft = np.asarray(self._res_fn(trial, c, m)).ravel()
                if np.all(np.isfinite(ft)) and np.linalg.norm(ft) < (1 - 1e-4 * step) * norm:
                    break
                step *= 0.5
            z = trial
        f = np.asarray(self._res_fn(z, c, m)).ravel()
        return TurnSolution(z, bool(np.all(np.isfinite(f)) and np.max(np.abs(f)) < 1e-8))

    def _mean_offset(self, z, c, m, speed):
        # V such that the model's mean speed is ``speed`` at ripple z[1:]
        zz = z.copy()
        zz[0] = 0.0
        s0 = float(self._metrics_fn(zz, c, m)[0])
        return speed - s0

    def metrics(self, z, c, machine=()) -> TurnMetrics:
        """Speed, power and eta_E of the model at z."""
        s, pw, e = self._metrics_fn(z, np.asarray(c, float), np.asarray(machine, float))
        return TurnMetrics(float(s), float(pw), float(e))

    def _design_of(self, m):
        """The template with free machine values m (SI) set: a one-row Design."""
        kw = {}
        ratio = None
        for name, value in zip(self.free, m):
            if name == "mass_ratio":
                ratio = value
            else:
                kw[name] = np.array([value])
        d = self.template.replace(**kw) if kw else self.template
        if ratio is not None:
            d = d.replace(vessel_mass=np.array([ratio * d.rotor_mass[0]]))
        return d

    # the NLP ---------------------------------------------------------------------------
    def _solver(self, objective, max_iter, tol):
        key = (objective, max_iter, tol)
        if key in self._solvers:
            return self._solvers[key]
        ca = self.ca
        x = ca.vertcat(self.z, self.c, self.m)
        target = ca.MX.sym("target")
        vscale = 1.0
        if objective == "steady_eta_effective":
            f = -self.eta
        elif objective == "steady_speed_mean_m_s":
            f = -self.speed / vscale
        else:
            raise ValueError(f"objective {objective!r} not in {SMOOTH_METRICS}")
        g, lbg, ubg = [self.res], [0.0] * (self.n + 1), [0.0] * (self.n + 1)
        # epsilon constraint on the mean speed (the target is a parameter)
        g.append(self.speed - target)
        lbg.append(0.0)
        ubg.append(ca.inf)
        # monotone backward branch: linear in c
        a, G = self.drag.slope_rows(self.drag.check_speeds())
        g.append(ca.mtimes(ca.DM(G), self.c))
        lbg += list(2.0 * MIN_SLOPE - a)  # inside the fast check's MIN_SLOPE: IPOPT's tolerances
        ubg += [ca.inf] * a.size
        # hull speeds inside the representation
        vm = self.drag.v_max * (1.0 - self.margin)
        g.append(self.st["y"])
        lbg += [-vm] * self.n
        ubg += [vm] * self.n
        for row, lo, hi in self._linear:  # kept 1e-6 inside, for IPOPT's tolerances
            g.append(ca.mtimes(ca.DM(row).T, self.c))
            lbg.append(lo + 1e-6 if np.isfinite(lo) else -ca.inf)
            ubg.append(hi - 1e-6 if np.isfinite(hi) else ca.inf)
        g_extra, lb_extra, ub_extra = self._machine_constraints()
        g += g_extra
        lbg += lb_extra
        ubg += ub_extra
        nlp = {"x": x, "f": f, "g": ca.vertcat(*g), "p": target}
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                "ipopt.max_iter": int(max_iter), "ipopt.tol": float(tol),
                "ipopt.acceptable_tol": float(tol) * 100, "ipopt.mu_strategy": "adaptive",
                "ipopt.bound_relax_factor": 0.0}
        callback = None
        if self.stop is not None:
            callback = _stop_callback(ca, x.size1(), sum(gi.size1() for gi in g), self.stop)
            opts["iteration_callback"] = callback
        solver = ca.nlpsol("refine", "ipopt", nlp, opts)
        self._solvers[key] = (solver, lbg, ubg, callback)  # casadi holds no reference to the callback
        return self._solvers[key]

    def _machine_constraints(self):
        """Smooth forms of the active machine limits: node peaks as one constraint a node."""
        ca, st, p = self.ca, self.st, self.p
        g, lb, ub = [], [], []
        mg = 1.0 - self.margin
        for name, limit in self.constraints.items():
            if name == "engine_power_max_kW":
                g.append(self.power / 1e3 / float(limit))
                lb.append(-ca.inf)
                ub.append(mg)
            elif name == "bearing_static_safety_min":
                g.append(st["bearing"] * float(limit) / p["static_load_rating"])
                lb += [-ca.inf] * self.n
                ub += [mg] * self.n
            elif name == "bearing_life_min_h":
                fm = (ca.sum1(st["weight"] * st["bearing"] ** 3)) ** (1.0 / 3.0)
                life = loads.rating_life_hours(p["dynamic_load_rating"], fm, p["speed"] * 60.0 / (2 * np.pi))
                g.append(ca.log10(float(limit) / life))
                lb.append(-ca.inf)
                ub.append(math.log10(mg))
            elif name == "crank_speed_within_bearing_limit" and limit:
                g.append(p["speed"] / gear_k(p["eccentricity"]) / p["limiting_speed"])
                lb.append(-ca.inf)
                ub.append(mg)
            elif name == "hull_accel_peak_max_g":
                g.append(st["accel"] / (float(limit) * G0))
                lb += [-mg] * self.n
                ub += [mg] * self.n
            elif name == "motor_torque_peak_max_Nm":
                g.append(st["motor_torque"] / float(limit))
                lb += [-mg] * self.n
                ub += [mg] * self.n
            elif name == "time_outside_data_frac_max":
                pass  # the hull speed is kept inside the curve's range (always on)
        return g, lb, ub

    def refine(self, c0, machine0=(), target=-np.inf, objective="steady_eta_effective",
               max_iter=300, tol=1e-8, speed0=None) -> RefineResult:
        """Maximise ``objective`` subject to the equations, y'_m >= ``target`` and the limits,
        from the start (c0, machine0). The start's orbit is solved first (warm start)."""
        import time

        started = time.perf_counter()
        c0 = np.clip(np.asarray(c0, float), 0.0, 1.0)
        m0 = np.asarray(machine0, float)
        z0, ok = self.orbit(c0, m0, speed0)
        s0, p0, e0 = self.metrics(z0, c0, m0) if ok else (np.nan, np.nan, np.nan)
        solver, lbg, ubg, _ = self._solver(objective, max_iter, tol)
        ca = self.ca
        big = ca.inf
        lbx = [-big] * (self.n + 1) + [0.0] * self.drag.J + list(self.bounds[:, 0])
        ubx = [big] * (self.n + 1) + [1.0] * self.drag.J + list(self.bounds[:, 1])
        x0 = np.concatenate([z0, c0, m0])
        try:
            sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg,
                         p=float(target) if np.isfinite(target) else -1e6)
            stats = solver.stats()
            x = np.asarray(sol["x"]).ravel()
            status = str(stats.get("return_status", ""))
            success = bool(stats.get("success", False))
            iters = int(stats.get("iter_count", -1))
        except RuntimeError as exc:  # an evaluation error inside IPOPT: keep the start
            x, status, success, iters = x0, f"error: {exc}", False, -1
        z = x[: self.n + 1]
        c = np.clip(x[self.n + 1: self.n + 1 + self.drag.J], 0.0, 1.0)
        m = x[self.n + 1 + self.drag.J:]
        speed, power, eta = self.metrics(z, c, m)
        return RefineResult(c=c, machine=m, speed=speed, eta=eta, power_kW=power / 1e3, success=success,
                            status=status, iterations=iters, wall_time_s=time.perf_counter() - started,
                            start_speed=s0, start_eta=e0)


def _stop_callback(ca, nx, ng, stop):
    """An IPOPT iteration callback (a ``casadi.Callback`` over the solver's outputs) that
    returns 1, which ends the solve, once ``stop()`` is true."""

    class StopCallback(ca.Callback):
        def __init__(self):
            ca.Callback.__init__(self)
            self.construct("stop_requested", {})

        def get_n_in(self):
            return ca.nlpsol_n_out()

        def get_n_out(self):
            return 1

        def get_name_in(self, i):
            return ca.nlpsol_out(i)

        def get_name_out(self, i):
            return "stop"

        def get_sparsity_in(self, i):
            name = ca.nlpsol_out(i)
            if name == "f":
                return ca.Sparsity.scalar()
            if name in ("x", "lam_x"):
                return ca.Sparsity.dense(nx)
            if name in ("g", "lam_g"):
                return ca.Sparsity.dense(ng)
            return ca.Sparsity(0, 0)

        def eval(self, arg):
            return [1.0 if stop() else 0.0]

    return StopCallback()


__all__ = ["TurnModel", "RefineResult", "TurnSolution", "TurnMetrics", "NLP_CONSTRAINTS"]
