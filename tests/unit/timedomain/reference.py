"""An independent reference integrator of the nonlinear model (tests only).

Written from the equations of ``docs/nonlinear.md``, sharing no code with
:mod:`delaystab.timedomain`: scipy's ``solve_ivp`` (DOP853, tight tolerances) with
the method of steps. Time is cut at every breaking point
:math:`i\\tau_b + j\\tau_e` (where the discontinuity of the initial history
propagates) and into pieces no longer than the shortest delay, so each piece's
delayed arguments lie in pieces already solved; they are read from those pieces'
dense output (or the initial history). Inside a piece the adaptive step control
resolves the kinks of the clip and of the torque saturation.
"""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np
from scipy.integrate import solve_ivp

M, L, J, G = 60.0, 1.0, 60.0, 9.81
TP = (-1100.60, 28.25, 404.72)
TD = (-191.30, -107.97, 91.12)


def _omega_factors(w: float, ashby: bool) -> tuple[float, float]:
    if not ashby:
        return 1.0 + 0.095 * w, 1.0 - 0.095 * w

    def fp(x):
        if x > 16.0:
            return 0.0
        if x < -5.7:
            return 1.5
        return 1.0 + 0.095 * x

    return fp(w), fp(-w)


def reference_solution(
    kpb: float,
    kdb: float,
    tau_b: float,
    kpe: float = 0.0,
    kde: float = 0.0,
    tau_e: float | None = None,
    *,
    theta0: float,
    omega0: float = 0.0,
    t_end: float,
    limit: float = math.inf,
    sin_gravity: bool = False,
    ashby: bool = False,
    linear: bool = False,
    rtol: float = 1e-12,
    atol: float = 1e-14,
):
    """θ(t), ω(t) as callables on [0, t_end] (vectorized over t)."""
    taus = [tau_b] + ([tau_e] if tau_e is not None else [])
    breaks = {0.0, t_end}
    for i in range(int(t_end / tau_b) + 2):
        for j in range(int(t_end / tau_e) + 2 if tau_e else 1):
            t = i * tau_b + j * (tau_e or 0.0)
            if 0 < t < t_end:
                breaks.add(round(t, 12))
    pts = sorted(breaks)
    dmin = min(taus)
    edges = [pts[0]]
    for a, b in pairwise(pts):
        k = max(1, math.ceil((b - a) / dmin - 1e-12))
        edges += list(np.linspace(a, b, k + 1)[1:])
    pieces: list = []  # (t0, t1, dense)

    def past(t: float) -> tuple[float, float]:
        for t0, t1, sol in reversed(pieces):
            if t0 - 1e-9 <= t <= t1 + 1e-9:  # float round-off at piece ends
                th, om = sol(t)
                return th, om
        raise AssertionError(f"no piece holds t = {t}")

    def rhs(t, y):
        th, om = y
        thb, omb = past_left(t - tau_b, tau_b)
        s = kpb * thb + kdb * omb
        if linear:
            muscle = 313.60 * s
        else:
            u = min(1.0, max(-1.0, s))
            wp, wd = _omega_factors(om, ashby)
            tp = TP[0] * th**2 + TP[1] * th + TP[2]
            td = TD[0] * th**2 + TD[1] * th + TD[2]
            muscle = u * (tp * wp - td * wd)
        te = 0.0
        if tau_e is not None:
            the, ome = past_left(t - tau_e, tau_e)
            te = kpe * the + kde * ome
            if not linear:
                te = min(limit, max(-limit, te))
        grav = M * G * L * (math.sin(th) if sin_gravity else th)
        return [om, (grav - muscle - te) / J]

    current = {"t0": 0.0}

    def past_left(t: float, tau: float):
        # the delayed time t - tau is at most 0 inside every piece that starts
        # before tau: there the history (the left limit at 0) applies
        if t < 1e-12 and current["t0"] < tau - 1e-12:
            return theta0, 0.0
        return past(max(t, 0.0))

    y = [theta0, omega0]
    for a, b in pairwise(edges):
        current["t0"] = a
        sol = solve_ivp(
            rhs, (a, b), y, method="DOP853", rtol=rtol, atol=atol, dense_output=True
        )
        assert sol.success, sol.message
        pieces.append((a, b, sol.sol))
        y = sol.y[:, -1]

    def evaluate(t):
        t = np.atleast_1d(np.asarray(t, float))
        out = np.empty((2, t.size))
        for i, ti in enumerate(t):
            for t0, t1, s in pieces:
                if t0 <= ti <= t1:
                    out[:, i] = s(ti)
                    break
        return out

    return evaluate
