"""The D-subdivision curve of the gain plane of a vector delay system.

For a :class:`~delaystab.model.system.DelaySystem` with a gain plane,

.. math::

    \\det\\Delta(\\lambda) = R(\\lambda) + (g_1 q_1(\\lambda) + g_2 q_2(\\lambda))
        e^{-\\lambda\\tau_p}.

The plane is a *PD plane* when its second output is the rate of the first,
:math:`q_2(\\lambda) = \\lambda q_1(\\lambda)` (the exoskeleton of every built-in
model: :math:`c_2` picks the velocity whose position :math:`c_1` picks). Then
:math:`\\det\\Delta = 0` reads :math:`g_1 + \\lambda g_2 = F(\\lambda)` with

.. math:: F(\\lambda) = -\\frac{R(\\lambda)\\,e^{\\lambda\\tau_p}}{q_1(\\lambda)},

and the boundary is, as for the scalar equation
(:mod:`~delaystab.geometry.dsubdivision`), the line :math:`g_1 = F(0)` (a real
root at 0) and the curve :math:`g_1 = \\mathrm{Re}\\,F(i\\omega)`,
:math:`g_2 = \\mathrm{Im}\\,F(i\\omega)/\\omega` for :math:`\\omega > 0`, starting
at :math:`(F(0), F'(0))`. For the scalar equation in the form of
:meth:`~delaystab.model.system.DelaySystem.from_linear_dde`, :math:`F` equals the
scalar :math:`G = R(i\\omega)e^{i\\omega\\tau_j}` (to rounding). A plane that is
not a PD plane is refused.
"""

from __future__ import annotations

import numpy as np

from ..model.system import DelaySystem

__all__ = [
    "check_pd_plane",
    "limit_coupling",
    "plane_at_zero",
    "plane_branch_points",
    "plane_line_position",
    "plane_omega_bound",
    "plane_ratio",
]

#: Test points for :math:`q_2 = \\lambda q_1` (away from the axes).
_PROBES = np.array([0.37 + 1.3j, -0.8 + 4.1j, 2.2 + 0.6j, 0.1 + 17.0j])


def check_pd_plane(system: DelaySystem) -> DelaySystem:
    """The system with its plane gains set to 0, after checking it is one system
    with a PD plane (:math:`q_2 = \\lambda q_1`); a clear error otherwise."""
    if system.shape != ():
        raise ValueError(
            f"the boundary is computed for one system, got batch shape {system.shape}"
        )
    if system.plane is None:
        raise ValueError("plane: the system has no gain plane")
    base = system.with_gains(0.0, 0.0)
    _, q1, q2 = base.plane_functions(_PROBES)
    scale = np.abs(q2) + np.abs(_PROBES * q1)
    if np.any(np.abs(q2 - _PROBES * q1) > 1e-9 * scale) or not np.any(scale):
        raise ValueError(
            "plane: not a PD plane (q2(lambda) != lambda q1(lambda)): the closed-form "
            "boundary needs c2 to pick the rate of what c1 picks"
        )
    return base


def limit_coupling(system: DelaySystem) -> float:
    """:math:`\\kappa = c_1^\\mathsf{T}E^{-1}A_0E^{-1}b`, the leading coefficient of
    :math:`q_1/R \\approx \\kappa/\\lambda^2` at large :math:`\\lambda` when
    :math:`c_1^\\mathsf{T}E^{-1}b = 0` (for eq. 27, :math:`1/J`); 0.0 when the
    plane's output responds to its input at first order."""
    p = system.plane
    v = np.linalg.solve(system.E, p.b)
    if abs(p.c1 @ v) > 1e-12 * np.linalg.norm(p.c1) * np.linalg.norm(v):
        return 0.0
    return float(p.c1 @ np.linalg.solve(system.E, system.A0 @ v))


def plane_ratio(base: DelaySystem, lam) -> np.ndarray:
    """:math:`F(\\lambda) = -R(\\lambda)e^{\\lambda\\tau_p}/q_1(\\lambda)`."""
    R, q1, _ = base.plane_functions(np.asarray(lam, complex))
    with np.errstate(divide="ignore", invalid="ignore"):
        return -R * np.exp(np.asarray(lam, complex) * base.plane.tau) / q1


def _adjugate(M: np.ndarray) -> np.ndarray:
    """Adjugate of a small square matrix by its cofactors (exact, any rank)."""
    n = M.shape[0]
    out = np.empty_like(M)
    for i in range(n):
        for j in range(n):
            minor = np.delete(np.delete(M, j, axis=0), i, axis=1)
            out[i, j] = (-1) ** (i + j) * np.linalg.det(minor)
    return out


def _at_zero(base: DelaySystem) -> tuple[float, float]:
    """:math:`F(0)` and :math:`F'(0)` from Jacobi's formula
    :math:`(\\det A)' = \\operatorname{tr}(\\operatorname{adj}(A)A')`."""
    z = np.asarray(0j)
    M0 = base.matrix(z, plane=False)
    dM0 = base.matrix_derivative(z)  # the plane's gains are 0
    n = base.n
    p = base.plane
    R = np.linalg.det(M0)
    dR = np.trace(_adjugate(M0) @ dM0)
    big = np.zeros((n + 1, n + 1), complex)
    big[:n, :n] = M0
    big[:n, n] = p.b
    big[n, :n] = p.c1
    dbig = np.zeros_like(big)
    dbig[:n, :n] = dM0
    q1 = -np.linalg.det(big)
    dq1 = -np.trace(_adjugate(big) @ dbig)
    if q1 == 0:
        raise ValueError("plane: q1(0) = 0, the real-root line is not finite")
    tau = p.tau
    F0 = -R / q1
    dF0 = -((dR + tau * R) * q1 - R * dq1) / q1**2
    return float(F0.real), float(dF0.real)


def plane_at_zero(system: DelaySystem) -> tuple[float, float]:
    """:math:`F(0)` and :math:`F'(0)` of the system's PD plane (at its plane delay)."""
    return _at_zero(check_pd_plane(system))


def plane_line_position(system: DelaySystem) -> float:
    """:math:`g_1 = F(0)`: where a real root crosses :math:`\\lambda = 0`."""
    return _at_zero(check_pd_plane(system))[0]


def plane_branch_points(system: DelaySystem, omega) -> tuple[np.ndarray, np.ndarray]:
    """Boundary points :math:`(g_1(\\omega), g_2(\\omega))` of the plane.

    :math:`g_1 = \\mathrm{Re}\\,F(i\\omega)`, :math:`g_2 = \\mathrm{Im}\\,F(i\\omega)
    /\\omega`; at :math:`\\omega = 0` the limit :math:`(F(0), F'(0))`.
    """
    base = check_pd_plane(system)
    w = np.asarray(omega, float)
    if np.any(w < 0) or not np.all(np.isfinite(w)):
        raise ValueError("omega must be finite and >= 0")
    G = plane_ratio(base, 1j * w)
    x = G.real
    zero = w == 0
    with np.errstate(divide="ignore", invalid="ignore"):
        y = np.where(zero, 0.0, G.imag / np.where(zero, 1.0, w))
    if np.any(zero):
        F0, dF0 = _at_zero(base)
        x = np.where(zero, F0, x)
        y = np.where(zero, dF0, y)
    return x, y


def _norm(a: np.ndarray) -> float:
    return float(np.linalg.norm(a, 2))


def _balance(B: np.ndarray, sweeps: int = 30) -> np.ndarray:
    """Diagonal scaling d (powers of 2) with row and column sums of
    :math:`D^{-1}BD` balanced (Osborne 1960; as LAPACK's ``gebal``)."""
    n = B.shape[0]
    d = np.ones(n)
    for _ in range(sweeps):
        done = True
        for i in range(n):
            S = B * d[None, :] / d[:, None]
            col = np.sum(np.abs(S[:, i])) - abs(S[i, i])
            row = np.sum(np.abs(S[i, :])) - abs(S[i, i])
            if col == 0 or row == 0:
                continue
            f = 2.0 ** np.round(0.5 * np.log2(row / col))
            if f != 1.0:
                d[i] *= f
                done = False
        if done:
            break
    return d


def plane_omega_bound(
    system: DelaySystem, window_model: tuple[float, float, float, float]
) -> float:
    """A frequency beyond which the curve never enters the window.

    With :math:`\\Delta_0(i\\omega) = i\\omega E(I - M)`,
    :math:`M = E^{-1}N(\\omega)/(i\\omega)`, :math:`N = A_0 + \\sum_k A_k
    e^{-i\\omega\\tau_k}` and :math:`\\|M\\| \\le m/\\omega`,
    :math:`m = \\sum\\|E^{-1}A\\|` over :math:`A_0, A_k` (after a diagonal
    balancing of the state, which leaves :math:`q_1/R` unchanged), the Neumann
    series to order r = n + 2 gives, when :math:`c_1^\\mathsf{T}E^{-1}b = 0`,

    .. math::

        \\Bigl|\\frac{q_1}{R}\\Bigr| = |c_1^\\mathsf{T}\\Delta_0^{-1}b|
        \\le \\beta(\\omega) = \\frac{1}{\\omega}\\Bigl[\\sum_{k=1}^{r-1}
        \\frac{P_k}{\\omega^k} + \\frac{\\|c_1\\|\\,\\|E^{-1}b\\|\\,m^r}
        {\\omega^{r-1}(\\omega - m)}\\Bigr],

    :math:`P_k` the sum of :math:`|c_1^\\mathsf{T}E^{-1}A_{a_1}\\cdots
    E^{-1}A_{a_k}E^{-1}b|` over all products of k of the matrices, for
    :math:`\\omega > m`. A point inside :math:`|g_1| \\le X, |g_2| \\le Y` has
    :math:`|F(i\\omega)| = |R/q_1| \\le X + \\omega Y`, impossible once
    :math:`\\beta(\\omega)(X + \\omega Y) < 1`; that product decreases on
    :math:`(m, \\infty)`, so its crossing of 1 (bisection) is returned.

    Raises
    ------
    ValueError
        For neutral systems or :math:`c_1^\\mathsf{T}E^{-1}b \\ne 0` (no such bound:
        give ``omega_max``).
    """
    base = check_pd_plane(system)
    if base.is_neutral:
        raise ValueError(
            "neutral system: no frequency bound for the boundary; give omega_max"
        )
    E = base.E
    p_ = base.plane
    c = p_.c1
    v = np.linalg.solve(E, p_.b)
    if abs(c @ v) > 1e-12 * np.linalg.norm(c) * np.linalg.norm(v):
        raise ValueError(
            "plane: c1^T E^-1 b != 0, no frequency bound for the boundary; give "
            "omega_max"
        )
    mats = [np.linalg.solve(E, a) for a in (base.A0, *base.A)]
    # q1/R is invariant under a diagonal change of state x = T x'; balance the
    # matrices (Osborne's iteration) so that m is not inflated by badly scaled
    # states (e.g. a torque state of 1e4 N m next to angles)
    d = _balance(sum(np.abs(a) for a in mats))
    mats = [a * d[None, :] / d[:, None] for a in mats]
    cs, vs = c * d, v / d
    m = sum(_norm(a) for a in mats)
    order = base.n + 2
    # P_k = sum over products of k matrices |c^T A_a1 ... A_ak v| (invariant)
    P = []
    vecs = [vs]
    for _ in range(1, order):
        vecs = [a @ w for a in mats for w in vecs]
        P.append(sum(abs(cs @ w) for w in vecs))
    K = np.linalg.norm(cs) * np.linalg.norm(vs) * m**order
    x0, x1, y0, y1 = window_model
    X = max(abs(x0), abs(x1))
    Y = max(abs(y0), abs(y1))

    def h(w: float) -> float:
        series = sum(Pk / w ** (k + 1) for k, Pk in enumerate(P))
        return (X + w * Y) * (series + K / (w ** (order - 1) * (w - m))) / w

    lo = m * (1 + 1e-9) + 1e-12
    hi = max(2 * lo, 1.0)
    while h(hi) >= 1:
        hi *= 2
        if hi > 1e12:
            raise ValueError("no frequency bound below 1e12 rad/s; give omega_max")
    if h(lo) < 1:
        return lo
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if h(mid) >= 1 else (lo, mid)
    return hi
