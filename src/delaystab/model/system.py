"""The vector linear delay system: n states, delays, neutral terms, a gain plane.

Every linear model of the project can be written as

.. math::

    E\\,x'(t) = A_0 x(t) + \\sum_k A_k\\,x(t-\\tau_k) + \\sum_j B_j\\,x'(t-\\sigma_j)
        - b\\,(g_1 c_1 + g_2 c_2)^\\mathsf{T} x(t-\\tau_p),

with :math:`x \\in \\mathbb{R}^n`, distinct positive delays :math:`\\tau_k`, distinct
positive neutral delays :math:`\\sigma_j` and an optional *gain plane*: a delayed
output feedback with two gains :math:`(g_1, g_2)` through one input :math:`b` (the
exoskeleton). Its characteristic matrix is

.. math::

    \\Delta(\\lambda) = \\lambda E - A_0 - \\sum_k A_k e^{-\\lambda\\tau_k}
        - \\lambda\\sum_j B_j e^{-\\lambda\\sigma_j}
        + b\\,(g_1 c_1 + g_2 c_2)^\\mathsf{T} e^{-\\lambda\\tau_p},

and since the plane has rank one (matrix determinant lemma),

.. math::

    \\det\\Delta(\\lambda) = R(\\lambda) + (g_1 q_1(\\lambda) + g_2 q_2(\\lambda))
        e^{-\\lambda\\tau_p},\\quad R = \\det\\Delta_0,\\quad
        q_i = c_i^\\mathsf{T}\\operatorname{adj}(\\Delta_0)\\,b,

with :math:`\\Delta_0` the characteristic matrix without the plane.

A :class:`DelaySystem` holds a *batch* of such systems that share ``E``, the delays and
the plane's vectors: ``A0``, ``A``, ``B`` and the plane gains carry the batch axes in
front (one system per gain point). Nothing here computes a spectrum
(:mod:`delaystab.spectrum.system` does).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .dde import LinearDDE

__all__ = ["DelaySystem", "GainPlane"]


def _numbers(name: str, value: object) -> np.ndarray:
    """``value`` as a float array; a clear error naming ``name`` if it is not one."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be numbers, got {value!r}") from None
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return arr


def _delays(name: str, values: Sequence[float]) -> tuple[float, ...]:
    taus = []
    for i, t in enumerate(values):
        t = float(_numbers(f"{name}[{i}].tau", t))
        if not t > 0:
            raise ValueError(f"{name}[{i}].tau: got {t:g}; must be > 0 (s)")
        taus.append(t)
    if len(set(taus)) != len(taus):
        raise ValueError(f"{name}: the delays must be distinct, got {tuple(taus)}")
    return tuple(taus)


def _stack(name: str, field: str, mats, count: int, n: int) -> np.ndarray:
    """``count`` n×n matrices (each possibly batched) as (*batch, count, n, n)."""
    if count == 0:
        return np.zeros((0, n, n))
    if isinstance(mats, np.ndarray):
        arr = _numbers(f"{name}.{field}", mats)
        if arr.ndim < 3 or arr.shape[-3:] != (count, n, n):
            raise ValueError(
                f"{name}.{field}: shape {arr.shape}; must end in ({count}, {n}, {n})"
                f" ({count} delay(s), n = {n} states from A0)"
            )
        return arr
    if len(mats) != count:
        raise ValueError(f"{name}.{field}: {len(mats)} matrices for {count} delay(s)")
    arrs = []
    for i, m in enumerate(mats):
        a = _numbers(f"{name}[{i}].{field}", m)
        if a.ndim < 2 or a.shape[-2:] != (n, n):
            raise ValueError(
                f"{name}[{i}].{field}: shape {a.shape}; must be ({n}, {n})"
                f" (n x n, n = {n} states from A0)"
            )
        arrs.append(a)
    shape = np.broadcast_shapes(*(a.shape for a in arrs))
    return np.stack([np.broadcast_to(a, shape) for a in arrs], axis=-3)


def _vector(name: str, value: object, n: int) -> np.ndarray:
    v = _numbers(name, value)
    if v.shape != (n,):
        raise ValueError(
            f"{name}: shape {v.shape}; must be ({n},) (n = {n} states from A0)"
        )
    return v


@dataclass(frozen=True, eq=False)
class GainPlane:
    """The rank-one delayed output feedback :math:`b\\,(g_1c_1 + g_2c_2)^\\mathsf{T}
    x(t-\\tau_p)` of a :class:`DelaySystem` (without its gains).

    Parameters
    ----------
    tau : float
        The plane delay :math:`\\tau_p` in s (``>= 0``).
    b : array_like, (n,)
        Input vector.
    c1, c2 : array_like, (n,)
        Output vectors of the two gains.
    """

    tau: float
    b: np.ndarray
    c1: np.ndarray
    c2: np.ndarray

    def __init__(self, tau: float, b, c1, c2) -> None:
        t = float(_numbers("plane.tau", tau))
        if not t >= 0:
            raise ValueError(f"plane.tau: got {t:g}; must be >= 0 (s)")
        b = _numbers("plane.b", b)
        if b.ndim != 1 or b.size == 0:
            raise ValueError(f"plane.b: shape {b.shape}; must be a vector (n,)")
        n = b.size
        object.__setattr__(self, "tau", t)
        for name, v in (("b", b), ("c1", c1), ("c2", c2)):
            arr = _vector(f"plane.{name}", v, n).copy()
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        if not np.any(self.b):
            raise ValueError("plane.b: is zero; the plane would have no input")

    @classmethod
    def from_matrices(cls, tau: float, K1, K2) -> GainPlane:
        """The plane whose gain matrices are :math:`K_i = b c_i^\\mathsf{T}`.

        Refuses (``ValueError`` naming ``plane``) a pair that is not of this form,
        i.e. whose stacked matrix :math:`[K_1\\;K_2]` does not have rank one.
        """
        K1 = _numbers("plane.K1", K1)
        K2 = _numbers("plane.K2", K2)
        if K1.ndim != 2 or K1.shape[0] != K1.shape[1] or K2.shape != K1.shape:
            raise ValueError(
                f"plane: K1, K2 must be square matrices of one shape, got "
                f"{K1.shape} and {K2.shape}"
            )
        stacked = np.hstack([K1, K2])
        s = np.linalg.svd(stacked, compute_uv=False)
        if s[0] == 0 or (s.size > 1 and s[1] > 1e-12 * s[0]):
            ratio = s[1] / s[0] if s[0] else float("nan")
            raise ValueError(
                "plane: not rank one (the matrices [K1 K2] have singular values "
                f"{s[0]:.3g}, {s[1]:.3g}, ratio {ratio:.2e} > 1e-12); a gain plane "
                "must be b (g1 c1 + g2 c2)^T with one input vector b"
            )
        u, sv, vt = np.linalg.svd(stacked)
        b = u[:, 0] * sv[0]
        n = K1.shape[0]
        return cls(tau, b, vt[0, :n], vt[0, n:])


def _read_only(arr: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    view = np.broadcast_to(arr, shape)
    return view


@dataclass(frozen=True, eq=False)
class DelaySystem:
    """A batch of vector linear (possibly neutral) delay systems with a gain plane.

    Parameters
    ----------
    A0 : array_like, (*batch, n, n)
        Undelayed matrix.
    delays : sequence of float
        Distinct positive delays :math:`\\tau_k` (s).
    A : array_like, (*batch, K, n, n) or a sequence of K (*batch, n, n)
        Delayed matrices, one per delay.
    E : array_like, (n, n), optional
        Nonsingular mass matrix (default the identity).
    neutral : sequence of float
        Distinct positive neutral delays :math:`\\sigma_j` (s).
    B : array_like, (*batch, J, n, n) or a sequence
        Neutral matrices, one per neutral delay.
    plane : GainPlane, optional
        The rank-one gain plane.
    gains : pair of array_like
        Plane gains :math:`(g_1, g_2)`, broadcast with the batch (default 0).

    Notes
    -----
    The batch shape is the broadcast shape of the leading axes of ``A0``, ``A``,
    ``B`` and the gains. Bad input raises ``ValueError`` naming the argument with
    the keys of a model file (``A0``, ``E``, ``delays[k].tau``, ``plane.b``, ...).
    """

    A0: np.ndarray
    delays: tuple[float, ...]
    A: np.ndarray
    E: np.ndarray
    neutral: tuple[float, ...]
    B: np.ndarray
    plane: GainPlane | None
    g1: np.ndarray
    g2: np.ndarray

    def __init__(
        self,
        A0,
        delays: Sequence[float] = (),
        A=(),
        *,
        E=None,
        neutral: Sequence[float] = (),
        B=(),
        plane: GainPlane | None = None,
        gains=(0.0, 0.0),
    ) -> None:
        a0 = _numbers("A0", A0)
        if a0.ndim < 2 or a0.shape[-1] != a0.shape[-2] or a0.shape[-1] == 0:
            raise ValueError(f"A0: shape {a0.shape}; must be square (n, n)")
        n = a0.shape[-1]
        taus = _delays("delays", np.atleast_1d(np.asarray(delays, dtype=object)))
        sigmas = _delays("neutral", np.atleast_1d(np.asarray(neutral, dtype=object)))
        Ak = _stack("delays", "A", A, len(taus), n)
        Bj = _stack("neutral", "B", B, len(sigmas), n)
        if E is None:
            e = np.eye(n)
        else:
            e = _numbers("E", E)
            if e.shape != (n, n):
                raise ValueError(
                    f"E: shape {e.shape}; must be ({n}, {n}) (n = {n} states from A0)"
                )
            s = np.linalg.svd(e, compute_uv=False)
            if s[-1] <= 1e-12 * s[0]:
                raise ValueError(
                    f"E: singular (condition number {s[0] / max(s[-1], 1e-300):.2e});"
                    " it must be invertible"
                )
        if plane is not None:
            if not isinstance(plane, GainPlane):
                raise TypeError(f"plane: must be a GainPlane, got {plane!r}")
            if plane.b.size != n:
                raise ValueError(
                    f"plane.b: shape {plane.b.shape}; must be ({n},) "
                    f"(n = {n} states from A0)"
                )
        g1 = _numbers("gains[0]", gains[0])
        g2 = _numbers("gains[1]", gains[1])
        if plane is None and (np.any(g1) or np.any(g2)):
            raise ValueError("gains: nonzero plane gains given without a plane")
        shape = np.broadcast_shapes(
            a0.shape[:-2], Ak.shape[:-3], Bj.shape[:-3], g1.shape, g2.shape
        )
        e = e.copy()
        e.flags.writeable = False
        object.__setattr__(self, "A0", _read_only(a0, (*shape, n, n)))
        object.__setattr__(self, "delays", taus)
        object.__setattr__(self, "A", _read_only(Ak, (*shape, len(taus), n, n)))
        object.__setattr__(self, "E", e)
        object.__setattr__(self, "neutral", sigmas)
        object.__setattr__(self, "B", _read_only(Bj, (*shape, len(sigmas), n, n)))
        object.__setattr__(self, "plane", plane)
        object.__setattr__(self, "g1", _read_only(g1, shape))
        object.__setattr__(self, "g2", _read_only(g2, shape))

    # ------------------------------------------------------------------ shape
    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape."""
        return self.g1.shape

    @property
    def size(self) -> int:
        """Number of systems in the batch."""
        return math.prod(self.shape)

    @property
    def n(self) -> int:
        """Number of states."""
        return self.A0.shape[-1]

    @property
    def is_neutral(self) -> bool:
        return bool(self.neutral) and bool(np.any(self.B))

    @property
    def tau_max(self) -> float:
        """The largest delay of any term (0 for an ODE)."""
        taus = [*self.delays, *self.neutral]
        if self.plane is not None:
            taus.append(self.plane.tau)
        return max(taus, default=0.0)

    def _replace(self, A0, A, B, g1, g2) -> DelaySystem:
        new = object.__new__(DelaySystem)
        for name, val in (
            ("A0", A0),
            ("delays", self.delays),
            ("A", A),
            ("E", self.E),
            ("neutral", self.neutral),
            ("B", B),
            ("plane", self.plane),
            ("g1", g1),
            ("g2", g2),
        ):
            object.__setattr__(new, name, val)
        return new

    def __getitem__(self, index) -> DelaySystem:
        """Index the batch (numpy indexing on the batch axes)."""
        if not isinstance(index, tuple):
            index = (index,)
        tail = (*index, Ellipsis)
        return self._replace(
            self.A0[tail], self.A[tail], self.B[tail], self.g1[index], self.g2[index]
        )

    def reshape(self, *shape: int) -> DelaySystem:
        """The same systems with a new batch shape."""
        if len(shape) == 1 and isinstance(shape[0], tuple):
            shape = shape[0]
        n = self.n
        return self._replace(
            self.A0.reshape((*shape, n, n)),
            self.A.reshape((*shape, *self.A.shape[-3:])),
            self.B.reshape((*shape, *self.B.shape[-3:])),
            self.g1.reshape(shape),
            self.g2.reshape(shape),
        )

    def ravel(self) -> DelaySystem:
        """The batch flattened to one axis."""
        return self.reshape(self.size)

    def with_gains(self, g1, g2) -> DelaySystem:
        """These systems with the plane gains ``(g1, g2)`` (broadcast with batch)."""
        if self.plane is None:
            raise ValueError("gains: this system has no plane")
        g1 = _numbers("gains[0]", g1)
        g2 = _numbers("gains[1]", g2)
        shape = np.broadcast_shapes(self.shape, g1.shape, g2.shape)
        n = self.n
        return self._replace(
            np.broadcast_to(self.A0, (*shape, n, n)),
            np.broadcast_to(self.A, (*shape, *self.A.shape[-3:])),
            np.broadcast_to(self.B, (*shape, *self.B.shape[-3:])),
            np.broadcast_to(g1, shape),
            np.broadcast_to(g2, shape),
        )

    def with_plane_tau(self, tau: float) -> DelaySystem:
        """These systems with the plane delay :math:`\\tau_p` = ``tau`` (s, >= 0)."""
        if self.plane is None:
            raise ValueError("plane.tau: this system has no plane")
        p = self.plane
        new = self._replace(self.A0, self.A, self.B, self.g1, self.g2)
        object.__setattr__(new, "plane", GainPlane(tau, p.b, p.c1, p.c2))
        return new

    # ------------------------------------------------------ characteristic
    def plane_matrix(self) -> np.ndarray:
        """:math:`b\\,(g_1c_1 + g_2c_2)^\\mathsf{T}`, shape ``(*batch, n, n)``."""
        if self.plane is None:
            return np.zeros((*self.shape, self.n, self.n))
        p = self.plane
        g = self.g1[..., None] * p.c1 + self.g2[..., None] * p.c2
        return p.b[:, None] * g[..., None, :]

    def _expand(self, lam: np.ndarray):
        """Coefficients with singleton axes for the evaluation axes of ``lam``."""
        nb = len(self.shape)
        extra = max(lam.ndim - nb, 0)

        def ex(a: np.ndarray, trailing: int) -> np.ndarray:
            s = a.shape
            return a.reshape(s[:nb] + (1,) * extra + s[nb : nb + trailing])

        return (
            ex(self.A0, 2),
            ex(self.A, 3),
            ex(self.B, 3),
            ex(self.plane_matrix(), 2),
        )

    def matrix(self, lam, *, plane: bool = True) -> np.ndarray:
        """:math:`\\Delta(\\lambda)` for ``lam`` of shape ``batch + T`` (any T).

        Returns shape ``broadcast(batch, lam) + (n, n)``; ``plane=False`` gives
        :math:`\\Delta_0` (without the gain plane).
        """
        lam = np.asarray(lam, dtype=complex)
        A0, A, B, K = self._expand(lam)
        l2 = lam[..., None, None]
        out = l2 * self.E - A0
        if self.delays:
            e = np.exp(-lam[..., None] * np.asarray(self.delays))
            out = out - np.sum(e[..., None, None] * A, axis=-3)
        if self.neutral:
            e = np.exp(-lam[..., None] * np.asarray(self.neutral))
            out = out - l2 * np.sum(e[..., None, None] * B, axis=-3)
        if plane and self.plane is not None:
            out = out + K * np.exp(-l2 * self.plane.tau)
        return out

    def matrix_derivative(self, lam) -> np.ndarray:
        """:math:`\\Delta'(\\lambda)` for ``lam`` of shape ``batch + T``."""
        lam = np.asarray(lam, dtype=complex)
        A0, A, B, K = self._expand(lam)
        l2 = lam[..., None, None]
        out = np.broadcast_to(self.E + 0j, np.broadcast_shapes(l2.shape, A0.shape))
        if self.delays:
            t = np.asarray(self.delays)
            e = t * np.exp(-lam[..., None] * t)
            out = out + np.sum(e[..., None, None] * A, axis=-3)
        if self.neutral:
            s = np.asarray(self.neutral)
            e = (1.0 - lam[..., None] * s) * np.exp(-lam[..., None] * s)
            out = out - np.sum(e[..., None, None] * B, axis=-3)
        if self.plane is not None:
            out = out - self.plane.tau * K * np.exp(-l2 * self.plane.tau)
        return out

    def det(self, lam) -> np.ndarray:
        """:math:`\\det\\Delta(\\lambda)` for ``lam`` of shape ``batch + T``."""
        return np.linalg.det(self.matrix(lam))

    def newton_step(self, lam) -> tuple[np.ndarray, np.ndarray]:
        """The Newton step on :math:`\\det\\Delta` and :math:`|\\det\\Delta(\\lambda)|`.

        .. math:: \\delta = -\\frac{\\det\\Delta}{(\\det\\Delta)'}
                  = -\\frac{1}{\\operatorname{tr}(\\Delta^{-1}\\Delta')}
        """
        lam = np.asarray(lam, dtype=complex)
        M = self.matrix(lam)
        dM = np.broadcast_to(self.matrix_derivative(lam), M.shape)
        with np.errstate(all="ignore"):
            try:
                tr = np.trace(np.linalg.solve(M, dM), axis1=-2, axis2=-1)
            except np.linalg.LinAlgError:
                # some Δ(λ) exactly singular: those λ are roots (step 0)
                sing = np.linalg.det(M) == 0
                tr = np.full(M.shape[:-2], np.inf + 0j)
                ok = ~sing
                tr[ok] = np.trace(np.linalg.solve(M[ok], dM[ok]), axis1=-2, axis2=-1)
            step = -1.0 / tr
        return step, np.abs(np.linalg.det(M))

    # ------------------------------------------------------------ the plane
    def plane_functions(self, lam) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:math:`(R, q_1, q_2)` at ``lam``: :math:`\\det\\Delta = R + (g_1q_1 +
        g_2q_2)e^{-\\lambda\\tau_p}`.

        :math:`q_i = c_i^\\mathsf{T}\\operatorname{adj}(\\Delta_0)\\,b` is computed as
        the bordered determinant :math:`-\\det\\begin{pmatrix}\\Delta_0 & b\\\\
        c_i^\\mathsf{T} & 0\\end{pmatrix}` (exact, and without the cancellation of
        :math:`\\det(\\Delta_0 + bc_i^\\mathsf{T}) - \\det\\Delta_0`).
        """
        if self.plane is None:
            raise ValueError("plane: this system has no gain plane")
        M0 = self.matrix(lam, plane=False)
        R = np.linalg.det(M0)
        p = self.plane
        n = self.n
        big = np.zeros((*M0.shape[:-2], n + 1, n + 1), dtype=complex)
        big[..., :n, :n] = M0
        big[..., :n, n] = p.b
        qs = []
        for c in (p.c1, p.c2):
            big[..., n, :n] = c
            qs.append(-np.linalg.det(big))
        return R, qs[0], qs[1]

    # ------------------------------------------------------------ neutral
    def essential_abscissa(self) -> np.ndarray:
        """Upper bound of the real parts of the essential (neutral) spectrum.

        The roots of large modulus accumulate at the roots of
        :math:`\\det(E - \\sum_j B_j e^{-\\lambda\\sigma_j}) = 0`. With one neutral
        delay they lie exactly on :math:`\\mathrm{Re}\\,\\lambda =
        \\ln\\rho(E^{-1}B)/\\sigma`; with several, the returned value is the root
        :math:`c` of :math:`\\sum_j \\|E^{-1}B_j\\|_2 e^{-c\\sigma_j} = 1`, an upper
        bound (right of it the difference operator is invertible). ``-inf`` for a
        retarded system.
        """
        out = np.full(self.shape, -np.inf)
        if not self.is_neutral:
            return out
        EB = np.linalg.solve(self.E, self.B)  # (*batch, J, n, n)
        sig = np.asarray(self.neutral)
        if len(sig) == 1:
            rho = np.max(np.abs(np.linalg.eigvals(EB[..., 0, :, :])), axis=-1)
            with np.errstate(divide="ignore"):
                return np.where(rho > 0, np.log(rho) / sig[0], -np.inf)
        norms = np.linalg.norm(EB, ord=2, axis=(-2, -1))  # (*batch, J)
        active = np.any(norms > 0, axis=-1)
        lo = np.full(self.shape, -1e3)
        hi = np.full(self.shape, 1e3)
        for _ in range(200):  # bisection of a decreasing function, vectorized
            mid = 0.5 * (lo + hi)
            g = np.sum(norms * np.exp(-mid[..., None] * sig), axis=-1) - 1.0
            lo = np.where(g > 0, mid, lo)
            hi = np.where(g > 0, hi, mid)
        return np.where(active, hi, out)

    # ---------------------------------------------------------- conversion
    @classmethod
    def from_linear_dde(
        cls, dde: LinearDDE, plane_term: int | None = None
    ) -> DelaySystem:
        """The scalar second-order equation as a vector system, x = (θ, θ̇).

        .. math::

            A_0 = \\begin{pmatrix}0 & 1\\\\ c_0 & c_1\\end{pmatrix},\\quad
            A_k = -\\begin{pmatrix}0 & 0\\\\ P_k & D_k\\end{pmatrix},\\quad
            B_k = -\\begin{pmatrix}0 & 0\\\\ 0 & A_k\\end{pmatrix}

        (a neutral term for every delay whose acceleration coefficient is nonzero
        somewhere in the batch). Then :math:`\\det\\Delta_{vec}(\\lambda) =
        -\\Delta(\\lambda)` of :class:`~delaystab.model.LinearDDE`. With
        ``plane_term = j`` the term j becomes the gain plane: :math:`\\tau_p =
        \\tau_j`, :math:`b = (0, 1)`, :math:`c_1 = (1, 0)`, :math:`c_2 = (0, 1)`,
        :math:`(g_1, g_2) = (P_j, D_j)`; it must have no acceleration coefficient.
        """
        shape = dde.shape
        if plane_term is not None:
            plane_term = dde.check_term(plane_term)
            if np.any(dde.A[..., plane_term]):
                raise ValueError(
                    "plane_term: the term has an acceleration coefficient; a gain "
                    "plane feeds back position and velocity only"
                )
        A0 = np.zeros((*shape, 2, 2))
        A0[..., 0, 1] = 1.0
        A0[..., 1, 0] = dde.c0
        A0[..., 1, 1] = dde.c1
        keep = [k for k in range(dde.n_delays) if k != plane_term]
        Ak = np.zeros((*shape, len(keep), 2, 2))
        Ak[..., 1, 0] = -dde.P[..., keep]
        Ak[..., 1, 1] = -dde.D[..., keep]
        neut = [k for k in keep if np.any(dde.A[..., k])]
        Bj = np.zeros((*shape, len(neut), 2, 2))
        Bj[..., 1, 1] = -dde.A[..., neut]
        if plane_term is None:
            plane, gains = None, (0.0, 0.0)
        else:
            plane = GainPlane(dde.delays[plane_term], (0, 1), (1, 0), (0, 1))
            gains = (dde.P[..., plane_term], dde.D[..., plane_term])
        return cls(
            A0,
            [dde.delays[k] for k in keep],
            Ak,
            neutral=[dde.delays[k] for k in neut],
            B=Bj,
            plane=plane,
            gains=gains,
        )
