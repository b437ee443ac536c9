r"""Crossing delays of one delay term: where a root sits on the imaginary axis.

Write the characteristic function as
:math:`\Delta(\lambda) = R(\lambda) - (P + D\lambda)e^{-\lambda\tau}` for the term
whose delay :math:`\tau` changes (the other terms, and this term's :math:`A`, are
in :math:`R`). A root is at :math:`\pm i\omega` exactly where
:math:`R(i\omega) = (P + iD\omega)e^{-i\omega\tau}`: the moduli give the crossing
frequencies, roots of

.. math::

    h(\omega) = |R(i\omega)|^2 - (P^2 + D^2\omega^2), \qquad \omega > 0,

independent of :math:`\tau`, and the phase every crossing delay,
:math:`\tau_k = (\theta + 2\pi k)/\omega` with
:math:`\theta = \arg[(P + iD\omega)/R(i\omega)] \in [0, 2\pi)`. Since
:math:`|R(i\omega)| \ge (1 - \sum|A|)\omega^2 - b_1\omega - b_0` every crossing
frequency lies below a computable bound; :math:`h` is sampled finely enough for
the phases of the other delays there and each sign change refined by safeguarded
Newton steps, for many gain points at once (:math:`R` does not depend on the gains
of the term, so one :class:`CrossingSampler` serves every point).

The direction of a crossing (Cooke and van den Driessche, 1986): with
:math:`\lambda(\tau)` the root through :math:`i\omega`,

.. math::

    \operatorname{sign}\operatorname{Re}\frac{d\lambda}{d\tau}
    = \operatorname{sign} h'(\omega),

so a crossing at a frequency where :math:`h` increases moves a pair to the right
(the unstable count grows by 2 as τ grows) and one where it decreases moves a pair
to the left. From one count, every point's count is then known for every delay:
:meth:`CrossingSampler.stable_intervals` gives the delays at which a gain point
is stable without any further root count.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.dde import LinearDDE
from ..model.system import DelaySystem
from ..spectrum.characteristic import characteristic, characteristic_derivative
from .planecurve import check_pd_plane, plane_omega_bound

__all__ = [
    "SEPARATION",
    "CrossingSampler",
    "Crossings",
    "PlaneCrossingSampler",
    "crossing_delays",
    "next_crossing",
]

#: Relative distance of a delay from a point's crossing delays below which the
#: point's root count there is not trusted to anchor its intervals.
SEPARATION = 1e-9


@dataclass(frozen=True, eq=False)
class Crossings:
    """Crossing delays of a batch of gain points.

    Attributes
    ----------
    point : int ndarray (m,)
        Which gain point each crossing belongs to.
    delay : float ndarray (m,)
        The crossing delays (s), sorted by point and then delay.
    direction : int ndarray (m,)
        +1 where the pair moves right as τ grows, -1 where it moves left, 0 where
        :math:`h'(\\omega) = 0` (a tangency: the direction is not determined).
    n_points : int
    """

    point: np.ndarray
    delay: np.ndarray
    direction: np.ndarray
    n_points: int

    def of(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """The delays and directions of point ``j``."""
        sel = self.point == j
        return self.delay[sel], self.direction[sel]


class CrossingSampler:
    """The crossing frequencies and delays of one term, for any gains.

    Parameters
    ----------
    dde : LinearDDE
        One equation; the term's own delay and gains are ignored (they define
        :math:`R`).
    term : int
        The delay term whose delay changes.
    tau_max : float
        Largest delay of interest (s).

    Notes
    -----
    :math:`|R(i\\omega)|^2` is sampled once on a grid that grows when a batch of
    gains needs a larger frequency bound; per batch only the comparison with
    :math:`P^2 + D^2\\omega^2` and the Newton refinement of the brackets remain.
    """

    def __init__(self, dde: LinearDDE, term: int, tau_max: float) -> None:
        if dde.shape != ():
            raise ValueError("CrossingSampler takes one equation")
        self.term = dde.check_term(term)
        self.base = dde.with_term(self.term, 0.0, 0.0)
        self.tau_max = float(tau_max)
        others = [t for k, t in enumerate(dde.delays) if k != self.term]
        self._tau_other = max(others or [1e-3])
        a = float(np.sum(np.abs(dde.A)))
        idx = [k for k in range(dde.n_delays) if k != self.term]
        self._b0 = abs(float(dde.c0)) + float(np.sum(np.abs(dde.P[..., idx])))
        self._b1 = abs(float(dde.c1)) + float(np.sum(np.abs(dde.D[..., idx])))
        self._q = max(1.0 - a, 1e-3)
        self._wmax = 0.0
        self._w = self._R2 = np.zeros(0)

    def omega_bound(self, P: np.ndarray, D: np.ndarray) -> float:
        """A frequency above which no crossing of these gains can lie."""
        b0 = self._b0 + float(np.max(np.abs(P), initial=0.0))
        b1 = self._b1 + float(np.max(np.abs(D), initial=0.0))
        q = self._q
        return 1.05 * (b1 + math.sqrt(b1 * b1 + 4.0 * q * b0)) / (2.0 * q) + 1.0

    def _grid(self, wmax: float) -> tuple[np.ndarray, np.ndarray]:
        """Samples up to ``wmax`` at one fixed step (a fine fraction of the
        phase period of the other delays), extended when a batch needs more."""
        if self._w.size == 0:
            self._step = min(0.05 / self._tau_other, wmax / 2000.0)
        if wmax > self._wmax:
            wmax = max(wmax, 1.5 * self._wmax)
            n = math.ceil(wmax / self._step)
            # from ω = 0 on: a pair can cross close to the origin (near the line
            # of a real root at 0), between 0 and the first step
            w = self._step * np.arange(self._w.size, n + 1)
            R2 = np.abs(self._response(w)) ** 2
            self._w = np.concatenate([self._w, w])
            self._R2 = np.concatenate([self._R2, R2])
            self._wmax = float(self._w[-1])
        return self._w, self._R2

    def _response(self, w) -> np.ndarray:
        """:math:`R(i\\omega)`, the side of the crossing equation without the gains."""
        return characteristic(self.base, 1j * w)

    def _response_pair(self, w) -> tuple[np.ndarray, np.ndarray]:
        """:math:`R(i\\omega)` and :math:`\\tfrac{d}{d\\omega}R(i\\omega)`."""
        R = characteristic(self.base, 1j * w)
        return R, 1j * characteristic_derivative(self.base, 1j * w)

    def _h(self, w, P, D):
        R, dR = self._response_pair(w)  # dR = d/dω R(iω)
        h = (R * R.conjugate()).real - (P * P + (D * w) ** 2)
        dh = 2.0 * (R.conjugate() * dR).real - 2.0 * D * D * w
        return h, dh, R

    def crossings(self, P, D) -> Crossings:
        """Every crossing delay in (0, ``tau_max``] of the gain points ``(P_j,
        D_j)`` (model units), with its direction."""
        P = np.atleast_1d(np.asarray(P, float))
        D = np.atleast_1d(np.asarray(D, float))
        wlim = self.omega_bound(P, D)
        w, R2 = self._grid(wlim)
        n_used = min(int(np.searchsorted(w, wlim)) + 1, w.size)
        w, R2 = w[:n_used], R2[:n_used]
        h = R2[None, :] - (P[:, None] ** 2 + (D[:, None] * w) ** 2)
        pos = h > 0
        jj, idx = np.nonzero(pos[:, 1:] != pos[:, :-1])
        lo, hi = w[idx], w[idx + 1]
        # (a root at ω = 0 itself is the line of a real root, not a crossing)
        pos_lo = pos[jj, idx]
        dj, dlo, dhi, dpos = self._dips(P, D, w, h)
        jj = np.concatenate([jj, dj])
        lo, hi = np.concatenate([lo, dlo]), np.concatenate([hi, dhi])
        pos_lo = np.concatenate([pos_lo, dpos])
        Pj, Dj = P[jj], D[jj]
        wc, R, dh = self._refine(Pj, Dj, lo, hi, pos_lo)
        theta = np.angle((Pj + 1j * Dj * wc) / R) % (2.0 * np.pi)
        direction = np.sign(dh).astype(np.int8)
        counts = np.floor((self.tau_max * wc - theta) / (2.0 * np.pi)).astype(int) + 1
        counts = np.maximum(counts, 0)
        rep = np.repeat(np.arange(wc.size), counts)
        k = np.arange(rep.size) - np.repeat(np.cumsum(counts) - counts, counts)
        delay = (theta[rep] + 2.0 * np.pi * k) / wc[rep]
        point = jj[rep]
        keep = (delay > 0.0) & (delay <= self.tau_max)
        point, delay, direction = point[keep], delay[keep], direction[rep][keep]
        order = np.lexsort((delay, point))
        return Crossings(point[order], delay[order], direction[order], P.size)

    def _dips(self, P, D, w, h):
        """Brackets of the pairs of roots that fall between two samples: at a
        sampled extremum of h (a minimum above 0 or a maximum below 0) close
        enough to 0 for the true extremum to cross it, the extremum is located
        (bisection on the sign of h') and, where h there has the other sign,
        both sides are bracketed."""
        hm, h0, hp = h[:, :-2], h[:, 1:-1], h[:, 2:]
        sgn = np.sign(h0)
        extremum = (sgn * (hm - h0) >= 0) & (sgn * (hp - h0) >= 0) & (sgn != 0)
        spread = np.maximum(np.abs(hm - h0), np.abs(hp - h0))
        jj, idx = np.nonzero(extremum & (np.abs(h0) <= 4.0 * spread))
        empty = np.zeros(0)
        if jj.size == 0:
            return jj, empty, empty, np.zeros(0, bool)
        a, b = w[idx], w[idx + 2]
        Pj, Dj, s0 = P[jj], D[jj], sgn[jj, idx]
        # at a minimum (s0 > 0) h' goes from - to +; at a maximum from + to -
        for _ in range(60):
            m = 0.5 * (a + b)
            _, dh, _ = self._h(m, Pj, Dj)
            left = s0 * dh > 0  # past the extremum
            b = np.where(left, m, b)
            a = np.where(left, a, m)
            if np.all(b - a <= 4e-16 * b):
                break
        m = 0.5 * (a + b)
        hx, _, _ = self._h(m, Pj, Dj)
        cross = np.sign(hx) == -s0
        jj, idx, m, s0 = jj[cross], idx[cross], m[cross], s0[cross]
        dj = np.concatenate([jj, jj])
        dlo = np.concatenate([w[idx], m])
        dhi = np.concatenate([m, w[idx + 2]])
        dpos = np.concatenate([s0 > 0, s0 < 0])
        # the sampled sign changes already hold any root outside these cells
        return dj, dlo, dhi, dpos

    def _refine(self, P, D, lo, hi, pos_lo, steps: int = 40):
        """Roots of h in the brackets [lo, hi] (``pos_lo``: h(lo) > 0), all at
        once: Newton from the midpoint, a bisection step wherever Newton leaves
        the bracket, until the step is 1e-14 of ω (h is a difference of squares:
        its rounding keeps smaller steps from meaning anything)."""
        lo, hi = lo.copy(), hi.copy()
        x = 0.5 * (lo + hi)
        for _ in range(steps):
            h, dh, _ = self._h(x, P, D)
            right = (h > 0) == pos_lo  # the root lies above x
            lo = np.where(right, x, lo)
            hi = np.where(right, hi, x)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = h / dh
            done = (np.abs(step) <= 1e-14 * x) | (hi - lo <= 1e-14 * hi)
            new = x - step
            bad = ~np.isfinite(new) | (new < lo) | (new > hi)
            x = np.where(done, x, np.where(bad, 0.5 * (lo + hi), new))
            if np.all(done):
                break
        h, dh, R = self._h(x, P, D)
        return x, R, dh

    def stable_intervals(
        self, P, D, tau: float, stable: np.ndarray | None = None
    ) -> list[list[tuple[float, float]]]:
        """Per gain point stable at ``tau``, the delays at which it is stable.

        Parameters
        ----------
        P, D : array_like (n,)
            Gains (model units) of points known to be stable at ``tau`` (a root
            count found none to the right).
        tau : float
            The delay at which they are stable (s).
        stable : bool array_like (n,), optional
            Which of the points are stable at ``tau`` (default: all); the others
            get no interval.

        Returns
        -------
        list of list of (float, float)
            Per point, the open intervals of (0, ``tau_max``] between crossings
            on which its unstable count, propagated from 0 at ``tau`` by the
            crossing directions, is 0 (ends are crossing delays, or 0 and
            ``tau_max``). A tangential crossing (direction 0) stops the
            propagation there: the intervals stop short of it. A point with a
            crossing within :data:`SEPARATION` of ``tau``, or whose propagated
            count would go negative (so it was not stable at ``tau``), gets none.
        """
        P = np.atleast_1d(np.asarray(P, float))
        D = np.atleast_1d(np.asarray(D, float))
        ok = np.ones(P.size, bool) if stable is None else np.asarray(stable, bool)
        cr = self.crossings(P, D)
        out: list[list[tuple[float, float]]] = []
        starts = np.searchsorted(cr.point, np.arange(P.size + 1))
        for j in range(P.size):
            if not ok[j]:
                out.append([])
                continue
            d = cr.delay[starts[j] : starts[j + 1]]
            s = cr.direction[starts[j] : starts[j + 1]]
            near = d.size and np.min(np.abs(d - tau)) <= SEPARATION * max(tau, 1.0)
            out.append([] if near else _zero_count_gaps(d, s, tau, self.tau_max))
        return out


class PlaneCrossingSampler(CrossingSampler):
    r"""The crossing delays of the PD gain plane of a vector system, for any gains.

    With :math:`\det\Delta = R + (g_1 + \lambda g_2)q_1 e^{-\lambda\tau_p}`
    (:mod:`~delaystab.geometry.planecurve`), a root is at :math:`i\omega` exactly
    where

    .. math::

        \tilde F(i\omega) = (g_1 + i\omega g_2)e^{-i\omega\tau_p},\qquad
        \tilde F = -R/q_1,

    the scalar crossing equation with :math:`R` replaced by :math:`\tilde F` and
    :math:`(P, D)` by :math:`(g_1, g_2)`; :math:`\tilde F` does not depend on
    :math:`\tau_p`. The direction rule holds unchanged: with
    :math:`S = (g_1 + \lambda g_2)q_1`, :math:`\operatorname{sign}
    \operatorname{Re}\,d\lambda/d\tau = \operatorname{sign}\,
    d(|R|^2 - |S|^2)/d\omega` for any analytic :math:`R, S` that do not depend on
    :math:`\tau` (the argument of Cooke and van den Driessche), and
    :math:`|R|^2 - |S|^2 = |q_1|^2 h` has the sign changes of :math:`h`. The
    frequency bound is :func:`~delaystab.geometry.planecurve.plane_omega_bound`.

    Parameters
    ----------
    system : DelaySystem
        One retarded system with a PD plane (its plane gains and delay are ignored)
        and :math:`c_1^\mathsf{T}E^{-1}b = 0`.
    tau_max : float
        Largest plane delay of interest (s).
    """

    def __init__(self, system: DelaySystem, tau_max: float) -> None:
        self.base = check_pd_plane(system)
        self.term = None
        self.tau_max = float(tau_max)
        self._tau_other = max(system.delays or (1e-3,))
        self._wmax = 0.0
        self._w = self._R2 = np.zeros(0)

    def omega_bound(self, P: np.ndarray, D: np.ndarray) -> float:
        """A frequency above which no crossing of these gains can lie."""
        X = float(np.max(np.abs(P), initial=0.0))
        Y = float(np.max(np.abs(D), initial=0.0))
        return 1.05 * plane_omega_bound(self.base, (-X, X, -Y, Y)) + 1.0

    def _parts(self, w):
        """:math:`R, q_1` at :math:`i\\omega` and their λ-derivatives over
        themselves (Jacobi: :math:`(\\det M)'/\\det M =
        \\operatorname{tr}(M^{-1}M')`, on the bordered matrix for :math:`q_1`)."""
        lam = 1j * np.asarray(w, float)
        base, n, p = self.base, self.base.n, self.base.plane
        M0 = base.matrix(lam, plane=False)
        dM0 = np.broadcast_to(base.matrix_derivative(lam), M0.shape)
        big = np.zeros((*M0.shape[:-2], n + 1, n + 1), dtype=complex)
        big[..., :n, :n] = M0
        big[..., :n, n] = p.b
        big[..., n, :n] = p.c1
        dbig = np.zeros_like(big)
        dbig[..., :n, :n] = dM0
        with np.errstate(all="ignore"):
            R = np.linalg.det(M0)
            q1 = -np.linalg.det(big)
            lr = np.trace(np.linalg.solve(M0, dM0), axis1=-2, axis2=-1)
            lq = np.trace(np.linalg.solve(big, dbig), axis1=-2, axis2=-1)
        return R, q1, lr, lq

    def _response(self, w) -> np.ndarray:
        R, q1, _, _ = self._parts(w)
        with np.errstate(divide="ignore", invalid="ignore"):
            return -R / q1

    def _response_pair(self, w) -> tuple[np.ndarray, np.ndarray]:
        R, q1, lr, lq = self._parts(w)
        with np.errstate(divide="ignore", invalid="ignore"):
            F = -R / q1
        return F, 1j * F * (lr - lq)


def _zero_count_gaps(d, s, tau, tau_max) -> list[tuple[float, float]]:
    """The gaps between the crossing delays ``d`` (directions ``s``) on which the
    count, 0 in the gap holding ``tau``, is 0."""
    edges = np.concatenate([[0.0], d, [tau_max]])
    k0 = int(np.searchsorted(d, tau, side="right"))  # gap k0 holds tau
    counts = np.zeros(d.size + 1)
    # forward: crossing i (between gap i and gap i + 1) adds 2 s_i
    c, valid = 0.0, True
    for i in range(k0, d.size):
        valid = valid and s[i] != 0
        c = c + 2 * s[i] if valid else np.nan
        counts[i + 1] = c
    c, valid = 0.0, True
    for i in range(k0 - 1, -1, -1):
        valid = valid and s[i] != 0
        c = c - 2 * s[i] if valid else np.nan
        counts[i] = c
    if np.nanmin(counts) < 0:  # inconsistent: the point was not stable at tau
        return []
    gaps = []
    for g in range(d.size + 1):
        if counts[g] == 0:
            a, b = float(edges[g]), float(edges[g + 1])
            if gaps and gaps[-1][1] == a:  # a crossing that changes nothing
                gaps[-1] = (gaps[-1][0], b)
            elif b > a:
                gaps.append((a, b))
    return gaps


def crossing_delays(
    dde: LinearDDE, term: int, P, D, tau_max: float
) -> list[np.ndarray]:
    """Every delay in (0, ``tau_max``] at which the term's gains ``(P_j, D_j)``
    put a root on the imaginary axis, for each gain point.

    Parameters
    ----------
    dde : LinearDDE
        One equation; the term's own delay and gains are ignored.
    term : int
        The delay term whose delay changes.
    P, D : array_like (n,)
        The term's coefficients :math:`(P_j, D_j)` at ``n`` gain points.
    tau_max : float
        Largest delay of interest (s).

    Returns
    -------
    list of ndarray
        Per gain point, the sorted crossing delays.
    """
    cr = CrossingSampler(dde, term, tau_max).crossings(P, D)
    return [cr.of(j)[0] for j in range(cr.n_points)]


def next_crossing(
    delays: np.ndarray, current: float
) -> tuple[float | None, float | None]:
    """The crossing delays just below and just above ``current`` (None: none)."""
    below = delays[delays < current]
    above = delays[delays > current]
    return (
        float(below.max()) if below.size else None,
        float(above.min()) if above.size else None,
    )
