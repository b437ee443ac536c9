r"""The characteristic polynomial of the reduced Galerkin matrix, affine in the gains.

With the reduced matrix :math:`T` of :mod:`~delaystab.spectrum.reduced`
(state :math:`[x, \dot x, z]`), a Schur complement on its lower right block gives

.. math::

    p(\lambda) = \det(\lambda I - T)
        = q(\lambda)\,(\lambda^2 - \alpha_1\lambda - \alpha_0) + c\,s(\lambda),
    \qquad q = \det(\lambda I - \tilde B), \quad
    s = \mathrm{adj}(\lambda I - \tilde B)\,\tilde b,

a real monic polynomial of degree :math:`N + 1` whose roots are the :math:`N + 1`
eigenvalues of :math:`T`. :math:`q` (degree :math:`N - 1`) and the :math:`N - 1`
polynomials :math:`s_j` (degree :math:`\le N - 2`) depend on the delays and
:math:`N` only; :math:`\alpha_0, \alpha_1, c` are affine in the equation's
coefficients. So the coefficients of :math:`p` for a whole batch are one small
matrix product.

:math:`q` and :math:`s` come from the Faddeev–LeVerrier recursion,

.. math::

    C_0 = I, \quad a_k = -\mathrm{tr}(\tilde B C_{k-1})/k, \quad
    C_k = \tilde B C_{k-1} + a_k I, \qquad
    q = \sum_k a_k \lambda^{n-k}, \quad
    \mathrm{adj}(\lambda I - \tilde B) = \sum_k C_k \lambda^{n-1-k},

carried out in extended precision (``numpy.longdouble``): for :math:`N = 14` every
coefficient agrees with an exact rational computation to about 1e-14 relative
(tested), where a fit of values on a circle loses up to 1e-6 in the low-order
coefficients that decide the rightmost roots.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..model.dde import LinearDDE
from .polykernels import counts_right
from .reduced import ReducedOperator, reduced_operator

__all__ = [
    "PolyBasis",
    "charpoly",
    "count_galerkin_right",
    "faddeev_leverrier",
    "poly_basis",
]


@dataclass(frozen=True, eq=False)
class PolyBasis:
    """The parameter-free parts of :math:`p` for given delays and N.

    Attributes
    ----------
    reduced : ReducedOperator
    q : ndarray, shape (N,)
        Coefficients of :math:`q`, ascending.
    S : ndarray, shape (N-1, N-1)
        Row :math:`j`: coefficients of :math:`s_j`, ascending.
    """

    reduced: ReducedOperator
    q: np.ndarray
    S: np.ndarray

    @property
    def degree(self) -> int:
        """:math:`N + 1`."""
        return self.reduced.size


def faddeev_leverrier(Bt: np.ndarray, bt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ascending coefficients of :math:`q = \\det(\\lambda I - \\tilde B)` and of the
    polynomials of :math:`\\mathrm{adj}(\\lambda I - \\tilde B)\\tilde b`."""
    n = Bt.shape[0]
    B = Bt.astype(np.longdouble)
    b = bt.astype(np.longdouble)
    eye = np.eye(n, dtype=np.longdouble)
    C = eye
    a = [np.longdouble(1.0)]
    columns = [C @ b]
    for k in range(1, n + 1):
        BC = B @ C
        ak = -np.trace(BC) / k
        a.append(ak)
        if k < n:
            C = BC + ak * eye
            columns.append(C @ b)
    q = np.array(a[::-1], dtype=float)
    S = np.zeros((n, n))
    for k, col in enumerate(columns):
        S[:, n - 1 - k] = col.astype(float)
    return q, S


@lru_cache(maxsize=64)
def _basis(delays: tuple[float, ...], modes: int) -> PolyBasis:
    red = reduced_operator(delays, modes)
    q, S = faddeev_leverrier(red.Bt, red.bt)
    for arr in (q, S):
        arr.setflags(write=False)
    return PolyBasis(red, q, S)


def poly_basis(delays, modes: int) -> PolyBasis:
    """The cached :class:`PolyBasis` for ``delays`` and ``modes``."""
    red = reduced_operator(delays, modes)
    return _basis(red.delays, red.modes)


def charpoly(dde: LinearDDE, basis: PolyBasis) -> np.ndarray:
    """Coefficients of :math:`p = \\det(\\lambda I - T)`, ascending: (batch, N + 2).

    Parameters
    ----------
    dde : LinearDDE
        A flat batch of equations with the basis's delays.
    basis : PolyBasis
    """
    a0, a1, minus_c = basis.reduced.second_row(dde)
    q = basis.q
    n = q.size  # = N - 1 + 1
    out = np.zeros((dde.size, n + 2))
    # q (l^2 - a1 l - a0)
    out[:, 2:] += q
    out[:, 1:-1] -= a1[:, None] * q
    out[:, :-2] -= a0[:, None] * q
    # + c s = - (minus_c) s
    out[:, : basis.S.shape[1]] -= minus_c @ basis.S
    return out


def count_galerkin_right(dde: LinearDDE, modes: int, sigma) -> np.ndarray:
    r"""Galerkin eigenvalues right of ``sigma`` per equation, without an eigensolve.

    The Routh–Hurwitz count of the roots of :math:`p(\sigma + \mu)`
    (:func:`~delaystab.spectrum.polykernels.count_right`; O(N²) per equation):
    the eigenvalues of the reduced matrix :math:`T` with
    :math:`\mathrm{Re}\,\lambda > \sigma`; the other :math:`N - 1` eigenvalues
    of :math:`L` (those of :math:`\tilde B`) are not counted. Spurious Galerkin
    eigenvalues count like any other.

    Parameters
    ----------
    dde : LinearDDE
        A batch of equations sharing their delays.
    modes : int
        Galerkin order N.
    sigma : array_like
        The line per equation (broadcast to the batch).

    Returns
    -------
    ndarray of int, the batch's shape
        The counts; -1 where undetermined (an eigenvalue within rounding of the
        line) or ``sigma`` is not finite.
    """
    flat = dde.ravel()
    pc = charpoly(flat, poly_basis(dde.delays, modes))
    s = np.ascontiguousarray(np.broadcast_to(sigma, dde.shape), dtype=float)
    return counts_right(pc, s.reshape(-1)).reshape(dde.shape)
