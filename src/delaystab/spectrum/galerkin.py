"""Galerkin projection of a :class:`~delaystab.model.LinearDDE` onto an ODE system.

This is the scheme of Sec. II-B of the paper, generalized to several delays on one
domain :math:`s \\in [-\\tau_{max}, 0]`. With :math:`z_1 = \\theta`,
:math:`z_2 = \\dot\\theta` and :math:`y_i(s, t) = z_i(t + s) = \\phi(s)^T a_i(t)`
(shifted Legendre polynomials :math:`\\phi_j(s) = P_{j-1}(1 + 2s/\\tau_{max})`,
:math:`j = 1..N`), the transport equation :math:`\\partial_t y = \\partial_s y` with a
Lagrange multiplier enforcing the boundary condition at :math:`s = 0` gives (eqs. 8–10)

.. math::

    M\\dot a_i = K a_i + \\phi(0)\\gamma_i, \\qquad
    \\gamma_i = \\frac{f_i - c_2 a_i}{c_3}, \\qquad
    c_2 = \\phi(0)^T M^{-1} K, \\; c_3 = \\phi(0)^T M^{-1}\\phi(0),

with :math:`f_1 = \\phi(0)^T a_2` and :math:`f_2 = r_1 a_1 + r_2 a_2` where

.. math::

    r_1 = c_0\\phi(0)^T - \\sum_k P_k\\phi(-\\tau_k)^T, \\qquad
    r_2 = c_1\\phi(0)^T - \\sum_k \\bigl[D_k\\phi(-\\tau_k)^T
          + A_k\\phi'(-\\tau_k)^T\\bigr].

Writing :math:`B = M^{-1}(K - \\phi(0)c_2/c_3)` and :math:`g = M^{-1}\\phi(0)/c_3`,
the matrix of eq. 16 is

.. math::

    L = \\begin{bmatrix} B & g\\,\\phi(0)^T \\\\ g\\,r_1 & B + g\\,r_2 \\end{bmatrix}.

Only :math:`r_1, r_2` depend on the equation's coefficients, and affinely, so the
parameter-free parts are assembled once per (delays, N) and a whole batch of
equations is built by broadcasting.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre

from ..model.dde import LinearDDE

__all__ = [
    "CHUNK",
    "DEFAULT_MODES",
    "GalerkinOperator",
    "assemble",
    "galerkin_eigenvalues",
    "galerkin_operator",
]

DEFAULT_MODES = 14

#: Equations per stacked eigenvalue call; bounds memory to a few tens of MB.
CHUNK = 2048


def _check_modes(modes: int) -> int:
    if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)):
        raise TypeError(f"modes must be an integer >= 2, got {modes!r}")
    if modes < 2:
        raise ValueError(f"modes must be an integer >= 2, got {modes!r}")
    return int(modes)


def legendre_values(x: np.ndarray, modes: int, derivative: int = 0) -> np.ndarray:
    """Values (or derivatives in x) of :math:`P_0..P_{N-1}` at ``x``: shape x + (N,)."""
    x = np.asarray(x, float)
    out = np.empty((*x.shape, modes))
    for j in range(modes):
        c = np.zeros(j + 1)
        c[j] = 1.0
        if derivative:
            c = legendre.legder(c, derivative)
        out[..., j] = legendre.legval(x, c)
    return out


@dataclass(frozen=True, eq=False)
class GalerkinOperator:
    """Parameter-independent parts of the Galerkin matrix for given delays and N.

    Attributes
    ----------
    modes : int
        Number of basis functions per state, :math:`N`.
    delays : tuple of float
        The delays :math:`\\tau_k`; the domain is :math:`[-\\tau_{max}, 0]`.
    M, K : ndarray, shape (N, N)
        Mass and stiffness matrices of eq. 9 (exact: Legendre orthogonality).
    phi0 : ndarray, shape (N,)
        :math:`\\phi(0)`.
    phi_tau, dphi_tau : ndarray, shape (n_delays, N)
        :math:`\\phi(-\\tau_k)` and :math:`\\phi'(-\\tau_k)`.
    B : ndarray, shape (N, N)
        :math:`M^{-1}(K - \\phi(0) c_2 / c_3)`.
    g : ndarray, shape (N,)
        :math:`M^{-1}\\phi(0)/c_3`.
    """

    modes: int
    delays: tuple[float, ...]
    M: np.ndarray
    K: np.ndarray
    phi0: np.ndarray
    phi_tau: np.ndarray
    dphi_tau: np.ndarray
    B: np.ndarray
    g: np.ndarray

    @property
    def tau_max(self) -> float:
        return max(self.delays)

    @property
    def size(self) -> int:
        """Order of the ODE system, :math:`2N`."""
        return 2 * self.modes

    def rows(self, dde: LinearDDE) -> tuple[np.ndarray, np.ndarray]:
        """The coefficient-dependent rows :math:`r_1, r_2` (batch + (N,))."""
        if tuple(dde.delays) != self.delays:
            raise ValueError(
                f"operator built for delays {self.delays}, equation has {dde.delays}"
            )
        r1 = dde.c0[..., None] * self.phi0 - np.einsum(
            "...k,kn->...n", dde.P, self.phi_tau
        )
        r2 = (
            dde.c1[..., None] * self.phi0
            - np.einsum("...k,kn->...n", dde.D, self.phi_tau)
            - np.einsum("...k,kn->...n", dde.A, self.dphi_tau)
        )
        return r1, r2

    def assemble(self, dde: LinearDDE, out: np.ndarray | None = None) -> np.ndarray:
        """The matrices :math:`L` of eq. 16 for every equation of the batch.

        Returns an array of shape ``dde.shape + (2N, 2N)``.
        """
        n = self.modes
        r1, r2 = self.rows(dde)
        shape = (*dde.shape, 2 * n, 2 * n)
        L = np.empty(shape) if out is None else out
        L[..., :n, :n] = self.B
        L[..., :n, n:] = np.outer(self.g, self.phi0)
        L[..., n:, :n] = self.g[:, None] * r1[..., None, :]
        L[..., n:, n:] = self.B + self.g[:, None] * r2[..., None, :]
        return L


@lru_cache(maxsize=64)
def _operator(delays: tuple[float, ...], modes: int) -> GalerkinOperator:
    tau = max(delays)
    j = np.arange(modes)
    M = np.diag(tau / (2 * j + 1))
    # int_{-1}^{1} P_i P_j' dx = 2 when j > i and i + j odd; the tau factors cancel.
    K = np.where(
        (j[None, :] > j[:, None]) & ((j[:, None] + j[None, :]) % 2 == 1), 2.0, 0.0
    )
    x = 1.0 - 2.0 * np.asarray(delays) / tau
    phi0 = np.ones(modes)
    phi_tau = legendre_values(x, modes)
    dphi_tau = legendre_values(x, modes, derivative=1) * (2.0 / tau)
    Minv = np.diag(1.0 / np.diag(M))
    c2 = phi0 @ Minv @ K
    c3 = phi0 @ Minv @ phi0
    B = Minv @ (K - np.outer(phi0, c2) / c3)
    g = Minv @ phi0 / c3
    for arr in (M, K, phi0, phi_tau, dphi_tau, B, g):
        arr.setflags(write=False)
    return GalerkinOperator(modes, delays, M, K, phi0, phi_tau, dphi_tau, B, g)


def galerkin_operator(delays, modes: int = DEFAULT_MODES) -> GalerkinOperator:
    """The cached parameter-independent Galerkin parts for ``delays``, ``modes``."""
    modes = _check_modes(modes)
    return _operator(tuple(float(t) for t in delays), modes)


def assemble(dde: LinearDDE, modes: int = DEFAULT_MODES) -> np.ndarray:
    """Galerkin matrices :math:`L` (eq. 16) for a batch: shape batch + (2N, 2N)."""
    return galerkin_operator(dde.delays, modes).assemble(dde)


def galerkin_eigenvalues(dde: LinearDDE, modes: int = DEFAULT_MODES) -> np.ndarray:
    """All eigenvalues of the Galerkin matrices, sorted by decreasing real part.

    Returns shape ``dde.shape + (2N,)``. The batch is processed in chunks of
    :data:`CHUNK` equations with one stacked :func:`numpy.linalg.eigvals` each.
    """
    op = galerkin_operator(dde.delays, modes)
    flat = dde.ravel()
    out = np.empty((flat.size, op.size), dtype=complex)
    buf = None
    for start in range(0, flat.size, CHUNK):
        part = flat[start : start + CHUNK]
        if buf is None or buf.shape[0] != part.size:
            buf = np.empty((part.size, op.size, op.size))
        ev = np.linalg.eigvals(op.assemble(part, out=buf))
        order = np.argsort(-ev.real, axis=-1, kind="stable")
        out[start : start + part.size] = np.take_along_axis(ev, order, axis=-1)
    return out.reshape((*dde.shape, op.size))
