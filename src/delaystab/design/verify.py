"""The spectral abscissa as the design search sees it, and its certificate.

:func:`verified_abscissa` is the objective of every search: the rightmost root of
the fast engine (which reports the rightmost member of a root cluster or flags
it), where a flagged point is accepted only if the argument-principle count finds
no root to its right (:func:`~delaystab.spectrum.missed_roots`; otherwise +inf).
:func:`certify` is the check of a reported optimum: α from both Galerkin paths
(the larger), then the count of roots right of α + 1e-6. :func:`verified_system`
and :func:`certify_system` are the same for a vector
:class:`~delaystab.model.system.DelaySystem` (collocation and Newton on det Δ,
:func:`~delaystab.spectrum.system.rightmost_system`; the count on det Δ,
:func:`~delaystab.spectrum.system.count_roots_right_of`).
"""

from __future__ import annotations

import numpy as np

from ..model.dde import LinearDDE
from ..model.system import DelaySystem
from ..spectrum import system as vector
from ..spectrum.characteristic import term_scale
from ..spectrum.rightmost import missed_roots, rightmost
from ..spectrum.rootcount import count_roots_right_of
from .results import Verification

__all__ = [
    "MARGINS",
    "certify",
    "certify_system",
    "cluster_abscissa",
    "verified_abscissa",
    "verified_system",
]

#: The margins δ of the count "no root right of α + δ", smallest first: 1e-6 is the
#: certificate; the others say how far the count could decide when it could not.
MARGINS = (1e-6, 1e-5, 1e-4, 1e-3, 1e-2)


def verified_abscissa(dde: LinearDDE, modes: int) -> np.ndarray:
    """Spectral abscissa of a batch, +inf where a flagged point is not confirmed."""
    r = rightmost(dde, modes)
    alpha = np.array(r.spectral_abscissa, dtype=float)
    if r.flagged.any():
        alpha = np.where(missed_roots(dde, r) == 0, alpha, np.inf)
    return alpha


def certify(dde: LinearDDE, alpha: float, modes: int) -> tuple[float, Verification]:
    """α at one point (never below what either Galerkin path finds) and its check.

    Returns the α to report, ``max(alpha, α_fast, α_eig)``, and the
    :class:`Verification`: verified where no root of the exact Δ lies right of
    α + 1e-6; otherwise the smallest margin of :data:`MARGINS` that the count
    could decide, and why the certificate failed (a root cluster at α puts Δ below
    its rounding on the line; a positive count means a root the engines missed).
    """
    runs = [rightmost(dde, modes, method=m, k=6, candidates=8) for m in ("fast", "eig")]
    a = max(float(alpha), *(float(r.spectral_abscissa) for r in runs))
    if a > alpha + 1e-7 * (1.0 + abs(alpha)):
        # the engines see a root cluster at a multiple root σ = alpha only to
        # ~(ε·scale)^(1/3); its members, polished in extended precision, are the
        # truth at the reported gains to ~(ε_ld·scale)^(1/3) < 1e-6·(1 + |α|),
        # which is added so that the reported α is not below the truth
        starts = np.concatenate([np.asarray(r.roots).ravel() for r in runs])
        ld = cluster_abscissa(dde, float(alpha), starts)
        if ld is not None:
            a = max(float(alpha), ld + 1e-6 * (1.0 + abs(ld)))
    return a, _verdict(lambda line: int(count_roots_right_of(dde.shifted(line))), a)


def _verdict(count, a: float) -> Verification:
    """The :class:`Verification` of α = ``a`` from ``count(line)``, the number of
    roots right of Re λ = line (-1: undetermined), tried at α + δ for the
    margins δ of :data:`MARGINS` in turn until one is 0."""
    counts = [count(a + d) for d in MARGINS[:1]]
    if counts[0] == 0:
        return Verification(True, MARGINS[0])
    for d in MARGINS[1:]:
        c = count(a + d)
        counts.append(c)
        if c == 0:
            break
    margin = next((d for d, c in zip(MARGINS, counts, strict=False) if c == 0), None)
    if counts[0] > 0:
        why = (
            f"the argument principle counts {counts[0]} root(s) right of α + 1e-6 "
            "that no Galerkin path found"
        )
    else:
        why = (
            "the argument-principle count cannot decide on the line Re λ = α + 1e-6 "
            "(|Δ| there is below its rounding: a multiple root or root cluster at α)"
        )
    if margin is not None:
        why += f"; no root right of α + {margin:g}"
    return Verification(False, margin, why)


def verified_system(system: DelaySystem, nodes: int) -> np.ndarray:
    """:func:`verified_abscissa` of a batch of vector systems: the rightmost root
    of :func:`~delaystab.spectrum.system.rightmost_system` (``nodes`` collocation
    intervals), +inf where it is flagged and the count of roots of det Δ right of
    α + 1e-6 (1 + |α|) is not 0."""
    r = vector.rightmost_system(system, nodes)
    alpha = np.array(r.spectral_abscissa, dtype=float)
    flagged = np.asarray(r.flagged, bool)
    if flagged.any():
        flat = alpha.reshape(-1).copy()
        mask = flagged.reshape(-1) & np.isfinite(flat)
        flat[flagged.reshape(-1) & ~np.isfinite(flat)] = np.inf
        if mask.any():
            a = flat[mask]
            line = a + 1e-6 * (1.0 + np.abs(a))
            n = vector.count_roots_right_of(system.ravel()[mask], line)
            flat[np.flatnonzero(mask)[n != 0]] = np.inf
        alpha = flat.reshape(alpha.shape)
    return alpha


def certify_system(
    system: DelaySystem, alpha: float, nodes: int
) -> tuple[float, Verification]:
    """:func:`certify` for one vector system: α to report is
    ``max(alpha, α_N)`` with α_N of
    :func:`~delaystab.spectrum.system.rightmost_system` (6 roots of 8 candidates,
    Newton-polished on det Δ), checked by the count of roots of det Δ right of
    α + δ (:data:`MARGINS`). No extended-precision polish: at a multiple root σ the
    engine's cluster (~(ε·scale)^(1/m) wide) is reported as it is, above σ."""
    r = vector.rightmost_system(system, nodes, k=6, candidates=8)
    a = max(float(alpha), float(r.spectral_abscissa))
    return a, _verdict(lambda line: int(vector.count_roots_right_of(system, line)), a)


def _ld_terms(dde: LinearDDE) -> tuple:
    """The coefficients of one equation in extended precision (numpy longdouble):
    ``c0, c1`` and per delay ``(P, D, A, τ)``."""
    ld = np.longdouble
    terms = tuple(
        (*(ld(float(np.asarray(x)[..., k])) for x in (dde.P, dde.D, dde.A)), ld(tau))
        for k, tau in enumerate(dde.delays)
    )
    return ld(float(dde.c0)), ld(float(dde.c1)), terms


def _delta_ld(coefficients: tuple, lam):
    """Δ and Δ' in extended precision for one equation (:func:`_ld_terms`)."""
    c0, c1, terms = coefficients
    out, der = -(lam**2) + c1 * lam + c0, -2 * lam + c1
    for P, D, A, tau in terms:
        e = np.exp(-lam * tau)
        q = P + (D + A * lam) * lam
        out = out - q * e
        der = der - (D + 2 * A * lam - tau * q) * e
    return out, der


def cluster_abscissa(dde: LinearDDE, sigma: float, starts) -> float | None:
    """Largest real part of the roots of Δ within 1e-2·(1 + |σ|) of σ, by Newton
    in extended precision (numpy longdouble, 80-bit on x86) from ``starts`` (the
    engines' roots) and a small grid of points around σ (real offsets up to
    1e-3, imaginary up to 1e-3, relative to 1 + |σ|); ``None`` if none converges
    there. Converged: |Δ| at most 1e-15 times the size of its terms."""
    r = 1e-2 * (1.0 + abs(sigma))
    z = np.asarray(starts, dtype=complex).ravel()
    z = z[np.isfinite(z) & (np.abs(z - sigma) <= r)]
    u = 1.0 + abs(sigma)
    grid = [
        sigma + a * u + 1j * b * u
        for a in (-3e-4, 0.0, 3e-4, 1e-3)
        for b in (0.0, 1e-5, 1e-4, 1e-3)
    ]
    lam = np.concatenate([z, grid]).astype(np.clongdouble)
    coefficients = _ld_terms(dde)
    for _ in range(100):
        f, fp = _delta_ld(coefficients, lam)
        with np.errstate(all="ignore"):
            step = np.where(fp != 0, f / np.where(fp != 0, fp, 1), 0)
        lam = lam - step
        if np.all(np.abs(step) <= 1e-17 * (1 + np.abs(lam))):
            break
    f, _ = _delta_ld(coefficients, lam)
    z = lam.astype(complex)
    ok = np.abs(f.astype(complex)) <= 1e-15 * term_scale(dde, z)
    near = ok & (np.abs(z - sigma) <= r)
    if not near.any():
        return None
    return float(np.max(lam.real[near]))
