"""Gain points where several roots share the rightmost real part, solved exactly.

An optimum of the spectral abscissa α(K_pe, K_de) is typically a point where
several roots are rightmost together. Each such *active set* is a system of
equations in the common real part σ, the frequencies ω_j of the active pairs and
the free gains (both inside the window, one on an edge, none at a corner):
Δ^{(i)}(σ) = 0 for i < m (a real root of multiplicity m) and
Δ^{(i)}(σ + iω_j) = 0 for i < p_j (a pair of multiplicity p_j). It is square,
and its solutions isolated, when m + Σ_j (2 p_j − 1) = (free gains) + 1. The
candidates of the issue are such points: a triple real root (m = 3, interior),
a double real root on an edge (m = 2), a real root and a pair (m = 1, p = 1, on
an edge), a real root and two pairs (interior), etc.

:func:`triple_roots` and :func:`edge_double_roots` solve the real cases in closed
form from :math:`G` (:mod:`~delaystab.design.structure`); :func:`refine` solves
any square active set by Newton's method from a nearby point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import root as solve

from .structure import DesignPlane, scan_roots

__all__ = [
    "ActiveSet",
    "Candidate",
    "active_set",
    "edge_double_roots",
    "kind_name",
    "refine",
    "triple_roots",
]


@dataclass(frozen=True)
class ActiveSet:
    """Roots sharing the rightmost real part: a real root of multiplicity ``real``
    (0: none) and pairs of multiplicities ``pairs``; ``fixed`` names the gains held
    at 0 (an edge: ``("Kde",)``, a corner: both)."""

    real: int
    pairs: tuple[int, ...]
    fixed: tuple[str, ...] = ()

    @property
    def conditions(self) -> int:
        return self.real + sum(2 * p - 1 for p in self.pairs)

    @property
    def square(self) -> bool:
        return self.conditions == 3 - len(self.fixed)


@dataclass(frozen=True)
class Candidate:
    """A gain point from an exact solve: its gains, σ, active roots, residual."""

    Kpe: float
    Kde: float
    sigma: float
    roots: tuple[complex, ...]
    kind: str
    residual: float


_WORDS = {1: "", 2: "double ", 3: "triple ", 4: "quadruple "}


def kind_name(s: ActiveSet) -> str:
    """``"triple real root"``, ``"real root + 2 complex pairs, edge K_de = 0"``."""
    parts = []
    if s.real:
        parts.append(f"{_WORDS.get(s.real, f'{s.real}-fold ')}real root")
    simple = sum(1 for p in s.pairs if p == 1)
    if simple:
        parts.append("complex pair" if simple == 1 else f"{simple} complex pairs")
    for p in s.pairs:
        if p > 1:
            parts.append(f"{_WORDS.get(p, f'{p}-fold ')}complex pair")
    name = " + ".join(parts) or "none"
    if len(s.fixed) == 1:
        name += ", edge K_pe = 0" if s.fixed == ("Kpe",) else ", edge K_de = 0"
    elif len(s.fixed) == 2:
        name += ", corner K_pe = K_de = 0"
    return name


def triple_roots(
    plane: DesignPlane, lo: float, hi: float, n: int = 600
) -> list[Candidate]:
    """Every triple real root σ ∈ [lo, hi]: :math:`G''(\\sigma) = 0`,
    :math:`K_{de} = J G'(\\sigma)`, :math:`K_{pe} = J(G - \\sigma G')`."""
    out = []
    for s in scan_roots(lambda x: plane.G(x, 2)[2].real, lo, hi, n):
        kpe, kde = plane.line_through(s)
        out.append(_candidate(plane, kpe, kde, s, ActiveSet(3, ())))
    return [c for c in out if plane.accepts(c.residual)]


def edge_double_roots(
    plane: DesignPlane, lo: float, hi: float, n: int = 600
) -> list[Candidate]:
    """Double real roots σ ∈ [lo, hi] on the edges K_de = 0 and K_pe = 0.

    On K_de = 0 (:math:`y = o_y`) :math:`G'(\\sigma) = o_y`; on K_pe = 0
    (:math:`x = o_x`) :math:`G(\\sigma) - \\sigma G'(\\sigma) = o_x`.
    """
    ox, oy = plane.axes.to_model(0.0, 0.0)
    out = []
    for s in scan_roots(lambda x: plane.G(x, 1)[1].real - oy, lo, hi, n):
        g = plane.G(s, 1).real
        kpe, _ = plane.axes.to_user(g[0] - s * oy, oy)
        out.append(_candidate(plane, float(kpe), 0.0, s, ActiveSet(2, (), ("Kde",))))
    for s in scan_roots(lambda x: _tangent_offset(plane, x) - ox, lo, hi, n):
        _, kde = plane.axes.to_user(ox, plane.G(s, 1)[1].real)
        out.append(_candidate(plane, 0.0, float(kde), s, ActiveSet(2, (), ("Kpe",))))
    return [c for c in out if plane.accepts(c.residual)]


def _tangent_offset(plane: DesignPlane, x):
    g = plane.G(x, 1).real
    return g[0] - x * g[1]


def _candidate(plane, kpe, kde, sigma, s: ActiveSet) -> Candidate:
    res = float(np.max(np.abs(_equations(plane, kpe, kde, sigma, (), s))))
    return Candidate(kpe, kde, float(sigma), (complex(sigma),), kind_name(s), res)


def _equations(plane, kpe, kde, sigma, omegas, s: ActiveSet) -> np.ndarray:
    """The residuals of an active set at (σ, ω_j, gains) in 1/s² (real vector):
    Re Δ⁽ⁿ⁾(σ) for n < ``s.real``, then Re and Im Δ⁽ⁿ⁾(σ + iω_j) for n < p_j
    (:meth:`.structure.DesignPlane.equations`: for eq. 27
    :func:`.kernels.active_equations`, whose reference is
    :func:`delaystab.design.reference.equations`)."""
    return plane.equations(kpe, kde, sigma, omegas, s.real, s.pairs)


def active_set(
    roots: np.ndarray, alpha: float, tol: float, merge: float, fixed: tuple[str, ...]
) -> tuple[ActiveSet, float, tuple[float, ...]]:
    """The active set of roots (Im ≥ 0) with real part within ``tol`` of α.

    Pairs with |Im| < ``merge`` join the real root (a real double root split by
    rounding), pairs closer than ``merge`` in Im merge into a double pair. Returns
    the set, σ and the pairs' ω as starting values.
    """
    act = roots[np.isfinite(roots) & (roots.real >= alpha - tol)]
    tiny = np.abs(act.imag) <= 1e-9 * (1.0 + np.abs(act))
    small = ~tiny & (np.abs(act.imag) < merge)
    real = int(np.sum(tiny) + 2 * np.sum(small))
    ws = np.sort(act.imag[np.abs(act.imag) >= merge])
    pairs: list[int] = []
    omegas: list[float] = []
    for w in ws:
        if omegas and w - omegas[-1] < merge:
            pairs[-1] += 1
        else:
            pairs.append(1)
            omegas.append(float(w))
    sigma = float(np.mean(act.real)) if act.size else alpha
    return ActiveSet(real, tuple(pairs), fixed), sigma, tuple(omegas)


def refine(
    plane: DesignPlane,
    kpe: float,
    kde: float,
    s: ActiveSet,
    sigma: float,
    omegas,
    *,
    fix_sigma: bool = False,
) -> Candidate | None:
    """Solve the active set ``s`` by Newton's method from a nearby point.

    Square sets are solved in (σ, ω_j, free gains); with ``fix_sigma`` σ is held
    and a set one condition short of square is solved in the rest (a point of a
    one-parameter family, see :mod:`~delaystab.design.valley`). First by the
    compiled Newton iteration with the analytic Jacobian
    (:func:`.kernels.solve_active`, eq. 27 only); only where that does not
    converge (residual above 1e-9) or has no compiled form (a vector system), by
    MINPACK's hybrid method (:func:`_refine_hybrd`). ``None`` unless it
    converges with residuals ≤ 1e-10 and every ω_j > 0.
    """
    if s.conditions != 3 - len(s.fixed) - fix_sigma:
        return None
    free = tuple(g not in s.fixed for g in ("Kpe", "Kde"))
    start = [v for v, f in zip((kpe, kde), free, strict=True) if f]
    z0 = np.array([*([] if fix_sigma else [sigma]), *omegas, *start], dtype=float)
    z, res = plane.solve_active(
        z0,
        float(sigma) if fix_sigma else float("nan"),
        len(omegas),
        s.real,
        s.pairs,
        free,
        _NEWTON_ITERATIONS,
    )
    if np.isfinite(res) and res <= 1e-9:
        # converged: to an admissible solution or not (e.g. a pair collapsed to
        # ω ≤ 0, where hybrd from the same start lands too: on 300 combinations
        # of the default study, skipping it there changed no design output)
        return _accepted(plane, s, sigma, z, free, len(omegas), fix_sigma)
    return _refine_hybrd(plane, kpe, kde, s, sigma, omegas, fix_sigma=fix_sigma)


#: Iterations of the compiled Newton solve before the hybrid method takes over.
_NEWTON_ITERATIONS = 40


def _accepted(plane, s, sigma, z, free, nw: int, fix_sigma: bool):
    """The candidate at unknowns ``z`` (σ unless ``fix_sigma``, the ``nw`` ω_j,
    the gains flagged ``free``), of either solver, if its residuals
    (:func:`_equations`) are at most 1e-10 (times the plane's
    ``residual_scale``) and every ω_j > 0, else ``None``."""
    n_s = 0 if fix_sigma else 1
    sg = float(sigma) if fix_sigma else float(z[0])
    ws = np.asarray(z[n_s : n_s + nw], dtype=float)
    gains = iter(z[n_s + nw :])
    kpe, kde = (float(next(gains)) if f else 0.0 for f in free)
    with np.errstate(all="ignore"):
        res = float(np.max(np.abs(_equations(plane, kpe, kde, sg, ws, s))))
    limit = 1e-10 * plane.residual_scale
    if not (np.isfinite(res) and res <= limit and np.all(ws > 1e-9)):
        return None
    roots = (complex(sg),) * (s.real > 0) + tuple(complex(sg, w) for w in ws)
    return Candidate(kpe, kde, sg, roots, kind_name(s), res)


def _refine_hybrd(
    plane: DesignPlane,
    kpe: float,
    kde: float,
    s: ActiveSet,
    sigma: float,
    omegas,
    *,
    fix_sigma: bool = False,
) -> Candidate | None:
    """:func:`refine` by MINPACK hybrd (finite-difference Jacobian, scaled gains)."""
    free = [g for g in ("Kpe", "Kde") if g not in s.fixed]
    n_s = 0 if fix_sigma else 1
    scale = np.array(
        [1.0] * (n_s + len(omegas)) + [max(abs(kpe), abs(kde), 1.0)] * len(free)
    )
    start = {"Kpe": kpe, "Kde": kde}

    def unpack(u):
        u = u * scale
        sg = sigma if fix_sigma else u[0]
        ws = u[n_s : n_s + len(omegas)]
        g = {"Kpe": 0.0, "Kde": 0.0}  # a fixed gain is on its edge, 0
        for name, val in zip(free, u[n_s + len(omegas) :], strict=True):
            g[name] = val
        return sg, ws, g

    def fun(u):
        sg, ws, g = unpack(u)
        return _equations(plane, g["Kpe"], g["Kde"], sg, ws, s)

    u0 = np.array([*([sigma] * n_s), *omegas, *(start[n] for n in free)]) / scale
    with np.errstate(all="ignore"):
        sol = solve(fun, u0, method="hybr", options={"xtol": 1e-15})
    mask = tuple(g not in s.fixed for g in ("Kpe", "Kde"))
    return _accepted(plane, s, sigma, sol.x * scale, mask, len(omegas), fix_sigma)
