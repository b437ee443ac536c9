"""The exact characteristic function: Newton polishing and root counting.

For the representation of :mod:`delaystab.dde`,

.. math::

    \\Delta(\\lambda) = -\\lambda^2 + c_1\\lambda + c_0
        - \\sum_k (P_k + D_k\\lambda + A_k\\lambda^2)\\,e^{-\\lambda\\tau_k}.

The roots of :math:`\\Delta` are the exact characteristic roots of the DDE; the
Galerkin eigenvalues approximate them. This module evaluates :math:`\\Delta` and
:math:`\\Delta'` and refines Galerkin eigenvalues by Newton's method on
:math:`\\Delta`; :mod:`~delaystab.spectrum.rootcount` counts its roots to the right of
a vertical line.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.dde import LinearDDE
from .deltakernels import newton_flat

__all__ = [
    "PolishResult",
    "characteristic",
    "characteristic_derivative",
    "deflated_newton",
    "kernel_arrays",
    "newton_polish",
    "newton_polish_flat",
    "term_scale",
]


def _expanded(dde: LinearDDE, extra: int):
    """Coefficients with ``extra`` singleton axes after the batch axes."""
    nb = len(dde.shape)

    def ex(a: np.ndarray, trailing: int) -> np.ndarray:
        s = a.shape
        return a.reshape(s[:nb] + (1,) * extra + s[nb : nb + trailing])

    return ex(dde.c0, 0), ex(dde.c1, 0), ex(dde.P, 1), ex(dde.D, 1), ex(dde.A, 1)


class Coeffs:
    """The coefficients of a flat batch without :class:`LinearDDE`'s validation.

    Cheap re-indexing inside loops (the refinement of
    :func:`~delaystab.spectrum.rootcount.count_roots_right_of`); :func:`characteristic`
    and :func:`term_scale` accept it in place of a :class:`LinearDDE`.
    """

    __slots__ = ("A", "D", "P", "c0", "c1", "delays", "shape")

    def __init__(self, c0, c1, P, D, A, delays) -> None:
        self.c0, self.c1, self.P, self.D, self.A = c0, c1, P, D, A
        self.delays = delays
        self.shape = c0.shape

    @classmethod
    def of(cls, dde: LinearDDE) -> Coeffs:
        return cls(dde.c0, dde.c1, dde.P, dde.D, dde.A, dde.delays)

    def take(self, idx: np.ndarray) -> Coeffs:
        return Coeffs(
            self.c0[idx],
            self.c1[idx],
            self.P[idx],
            self.D[idx],
            self.A[idx],
            self.delays,
        )


def _extra_axes(dde: LinearDDE, lam: np.ndarray) -> int:
    """How many evaluation axes ``lam`` has after the batch axes."""
    return max(lam.ndim - len(dde.shape), 0)


def characteristic(dde: LinearDDE, lam) -> np.ndarray:
    """:math:`\\Delta(\\lambda)` for ``lam`` of shape ``dde.shape + T`` (any T)."""
    lam = np.asarray(lam, dtype=complex)
    c0, c1, P, D, A = _expanded(dde, _extra_axes(dde, lam))
    taus = np.asarray(dde.delays)
    lk = lam[..., None]
    delayed = np.sum((P + (D + A * lk) * lk) * np.exp(-lk * taus), axis=-1)
    return -(lam**2) + c1 * lam + c0 - delayed


def characteristic_derivative(dde: LinearDDE, lam) -> np.ndarray:
    """:math:`\\Delta'(\\lambda)` for ``lam`` of shape ``dde.shape + T``."""
    lam = np.asarray(lam, dtype=complex)
    _, c1, P, D, A = _expanded(dde, _extra_axes(dde, lam))
    taus = np.asarray(dde.delays)
    lk = lam[..., None]
    poly = P + (D + A * lk) * lk
    dpoly = D + 2.0 * A * lk
    delayed = np.sum((dpoly - taus * poly) * np.exp(-lk * taus), axis=-1)
    return -2.0 * lam + c1 - delayed


def term_scale(dde: LinearDDE, lam: np.ndarray) -> np.ndarray:
    """A natural size of the terms of Δ at λ, for relative residuals."""
    c0, c1, P, D, A = _expanded(dde, _extra_axes(dde, lam))
    m = np.abs(lam)
    taus = np.asarray(dde.delays)
    dec = np.exp(-lam.real[..., None] * taus)
    terms = np.sum(
        (np.abs(P) + (np.abs(D) + np.abs(A) * m[..., None]) * m[..., None]) * dec,
        axis=-1,
    )
    return m**2 + np.abs(c1) * m + np.abs(c0) + terms


@dataclass(frozen=True, eq=False)
class PolishResult:
    """Newton-polished roots of :math:`\\Delta`.

    Attributes
    ----------
    root : complex ndarray
        The polished roots (same shape as the starting values).
    residual : float ndarray
        :math:`|\\Delta(\\lambda)|` at the polished roots.
    converged : bool ndarray
        Newton's step fell below the tolerance within ``maxiter`` iterations.
    iterations : int
        Iterations used (the largest over the batch).
    """

    root: np.ndarray
    residual: np.ndarray
    converged: np.ndarray
    iterations: int


#: |Δ| at or below this many units of rounding of its terms (ε · term_scale) is as
#: small as Δ can be evaluated: Newton stops there (see :func:`newton_polish`).
FLOOR_ULPS = 32.0


def _newton_step(dde: LinearDDE, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The (damped) Newton step :math:`\\Delta/\\Delta'` at ``lam``, and whether
    :math:`|\\Delta(\\lambda)|` is down to the rounding floor."""
    f = characteristic(dde, lam)
    fp = characteristic_derivative(dde, lam)
    floor = np.abs(f) <= FLOOR_ULPS * np.finfo(float).eps * term_scale(dde, lam)
    # (a step of subnormal size overflows limit / size in the unused branch)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        step = f / fp
        # Damp huge steps (a start far from any root) to keep iterates finite.
        size = np.abs(step)
        limit = 10.0 * (1.0 + np.abs(lam))
        return np.where(size > limit, step * (limit / size), step), floor


def newton_polish(
    dde: LinearDDE, lam0, *, tol: float = 1e-13, maxiter: int = 60
) -> PolishResult:
    """Refine approximate roots by Newton's method on :math:`\\Delta`, vectorized.

    Parameters
    ----------
    dde : LinearDDE
        Batch of equations.
    lam0 : array_like, complex
        Starting values, shape ``dde.shape + T``: several starts per equation allowed.
    tol : float
        Relative step size :math:`|\\delta| \\le tol\\,(1 + |\\lambda|)` that counts as
        converged.
    maxiter : int
        Iteration limit.

    Notes
    -----
    An iterate also stops (after its last step) once :math:`|\\Delta|` is at the
    rounding floor, :data:`FLOOR_ULPS` units of ε times the size of Δ's terms.
    Near a multiple or close pair of roots :math:`\\Delta'` is small and the
    steps there are rounding noise that can stay above ``tol`` for ever; without
    this rule such roots were reported as not converged (and the rightmost root
    near a real/complex transition could be missed).
    """
    lam = np.array(lam0, dtype=complex)
    active = np.ones(lam.shape, dtype=bool)
    failed = np.zeros(lam.shape, dtype=bool)
    iterations = 0
    for iterations in range(1, maxiter + 1):  # noqa: B007 - reported afterwards
        step, floor = _newton_step(dde, lam)
        failed |= active & ~np.isfinite(step)
        active &= ~failed
        step = np.where(active, step, 0.0)
        lam = lam - step
        small = floor | (np.abs(step) <= tol * (1.0 + np.abs(lam)))
        active &= ~small
        if not active.any():
            break
    res = np.abs(characteristic(dde, lam))
    converged = (
        ~active & ~failed & np.isfinite(lam) & (res <= 1e-8 * term_scale(dde, lam))
    )
    return PolishResult(lam, res, converged, iterations)


def kernel_arrays(dde: LinearDDE) -> tuple[np.ndarray, ...]:
    """``(c0, c1, P, D, A, delays)`` of a batch as the numba kernels of
    :mod:`~delaystab.spectrum.deltakernels` take them: contiguous float arrays,
    the batch flattened to its first axis."""
    m = dde.size

    def arr(a, *shape):
        return np.ascontiguousarray(a, dtype=float).reshape(m, *shape)

    return (
        arr(dde.c0),
        arr(dde.c1),
        arr(dde.P, -1),
        arr(dde.D, -1),
        arr(dde.A, -1),
        np.ascontiguousarray(dde.delays, dtype=float),
    )


def newton_polish_flat(
    dde: LinearDDE,
    lam0,
    *,
    tol: float = 1e-13,
    maxiter: int = 60,
) -> PolishResult:
    """:func:`newton_polish` for one start per equation, iterating only the active.

    ``dde`` has a 1-D batch and ``lam0`` its shape. Element by element this is the
    same iteration, stopping rule and convergence test as :func:`newton_polish`
    (same results to rounding), but each start iterates on its own in the loop of
    :func:`~delaystab.spectrum.deltakernels.newton_flat` (no per-step array
    overhead, which dominates for the small batches of the design search), so the
    cost follows the number of iterations each start needs, not the slowest
    one's. :func:`delaystab.spectrum.reference.newton_polish_flat` is the numpy
    form (a shrinking working set).
    """
    lam = np.array(lam0, dtype=complex)
    if dde.shape != lam.shape or lam.ndim != 1:
        raise ValueError(
            f"need a 1-D batch and one start per equation, got {dde.shape} and "
            f"{lam.shape}"
        )
    root, res, conv, its = newton_flat(
        *kernel_arrays(dde),
        lam,
        float(tol),
        int(maxiter),
        FLOOR_ULPS,
    )
    return PolishResult(root, res, conv, int(its))


def deflated_newton(
    dde: LinearDDE, lam0, known, *, tol: float = 1e-13, maxiter: int = 60
) -> PolishResult:
    r"""Newton's method on :math:`\Delta` deflated by roots already found.

    Iterates on :math:`f(\lambda) = \Delta(\lambda) / \prod_j (\lambda - \rho_j)`,

    .. math::

        \lambda \leftarrow \lambda - \Bigl[\frac{\Delta'(\lambda)}
            {\Delta(\lambda)} - \sum_j \frac{1}{\lambda - \rho_j}\Bigr]^{-1},

    so that starts inside a cluster of roots are pushed away from the members
    :math:`\rho_j` already known and converge to one that is missing. Same
    stopping rules and convergence test (on :math:`\Delta` itself) as
    :func:`newton_polish`.

    Parameters
    ----------
    dde : LinearDDE
        A 1-D batch of equations.
    lam0 : complex array, shape ``dde.shape + (s,)``
        Starts (NaN: none).
    known : complex array, shape ``dde.shape + (f,)``
        Roots to deflate per equation (NaN entries are ignored).
    """
    lam = np.array(lam0, dtype=complex)
    rho = np.asarray(known, dtype=complex)[..., None, :]
    active = np.isfinite(lam)
    failed = ~active
    lam0 = lam.copy()
    with np.errstate(all="ignore"):  # iterates that run away are failures
        for _ in range(maxiter):
            f = characteristic(dde, lam)
            fp = characteristic_derivative(dde, lam)
            scale = FLOOR_ULPS * np.finfo(float).eps * term_scale(dde, lam)
            floor = np.abs(f) <= scale
            poles = np.where(np.isfinite(rho), 1.0 / (lam[..., None] - rho), 0.0)
            step = 1.0 / (fp / f - poles.sum(axis=-1))
            size = np.abs(step)
            limit = 10.0 * (1.0 + np.abs(lam))
            step = np.where(size > limit, step * (limit / size), step)
            failed |= active & ~np.isfinite(step) & ~floor
            # a start of a cluster that leaves its neighbourhood found no member
            failed |= active & (np.abs(lam - lam0) > 1.0 + np.abs(lam0))
            active &= ~failed
            step = np.where(active & np.isfinite(step), step, 0.0)
            lam = lam - step
            active &= ~(floor | (np.abs(step) <= tol * (1.0 + np.abs(lam))))
            if not active.any():
                break
        res = np.abs(characteristic(dde, lam))
        converged = (
            ~active & ~failed & np.isfinite(lam) & (res <= 1e-8 * term_scale(dde, lam))
        )
    return PolishResult(lam, res, converged, maxiter)
