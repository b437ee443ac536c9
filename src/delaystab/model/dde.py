"""The one linear delay-differential-equation representation used everywhere.

Every model of the project is an instance of

.. math::

    \\ddot\\theta(t) = c_0\\,\\theta(t) + c_1\\,\\dot\\theta(t)
        - \\sum_{k=1}^{K} \\bigl[P_k\\,\\theta(t-\\tau_k)
        + D_k\\,\\dot\\theta(t-\\tau_k) + A_k\\,\\ddot\\theta(t-\\tau_k)\\bigr],

with distinct positive delays :math:`\\tau_k`. Any :math:`A_k \\ne 0` makes the
equation neutral. The Galerkin projection (:mod:`delaystab.spectrum.galerkin`), the
exact characteristic function (:mod:`delaystab.spectrum.characteristic`) and the
closed-form stability boundaries (:mod:`delaystab.geometry.dsubdivision`) all work on
this class.

The coefficients may be arrays: a :class:`LinearDDE` then holds a whole *batch* of
equations that share their delays (the shape of ``c0`` is the batch shape, and ``P``,
``D``, ``A`` carry one extra trailing axis of length ``K``). This is how a chunk of a
parameter grid is evaluated in one vectorized call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["LinearDDE"]


def _read_only(arr: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """A read-only view of ``arr`` broadcast to ``shape`` (a plain view where the
    shape already matches: ``numpy.broadcast_to`` costs ~3 µs per call)."""
    if arr.shape != shape:
        return np.broadcast_to(arr, shape)
    view = arr.view()
    view.flags.writeable = False
    return view


def _as_float_array(name: str, value: object) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be numeric, got {value!r}") from exc
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite, got {value!r}")
    return arr


@dataclass(frozen=True, eq=False)
class LinearDDE:
    """A batch of linear second-order (possibly neutral) DDEs with shared delays.

    Parameters
    ----------
    c0, c1 : array_like
        Undelayed stiffness-like and damping-like coefficients (1/s² and 1/s). Their
        broadcast shape, together with the leading axes of ``P``, ``D`` and ``A``, is
        the batch shape.
    delays : sequence of float
        The distinct positive delays :math:`\\tau_k` in seconds.
    P, D, A : array_like, optional
        Delayed position, velocity and acceleration coefficients, each with a trailing
        axis of length ``len(delays)`` (1/s², 1/s, dimensionless). Missing ones are 0.

    Notes
    -----
    The characteristic function of the equation is

    .. math::

        \\Delta(\\lambda) = -\\lambda^2 + c_1\\lambda + c_0
            - \\sum_k (P_k + D_k\\lambda + A_k\\lambda^2)\\,e^{-\\lambda\\tau_k}.
    """

    c0: np.ndarray
    c1: np.ndarray
    delays: tuple[float, ...]
    P: np.ndarray
    D: np.ndarray
    A: np.ndarray

    def __init__(self, c0, c1, delays, P=None, D=None, A=None) -> None:
        try:
            taus = tuple(float(t) for t in np.atleast_1d(np.asarray(delays, float)))
        except (TypeError, ValueError) as exc:
            raise TypeError(f"delays must be numbers, got {delays!r}") from exc
        if not taus:
            raise ValueError("delays must hold at least one delay")
        for t in taus:
            if not (np.isfinite(t) and t > 0):
                raise ValueError(f"delays must be positive and finite, got {t!r}")
        if len(set(taus)) != len(taus):
            raise ValueError(f"delays must be distinct, got {taus!r}")
        k = len(taus)
        c0a = _as_float_array("c0", c0)
        c1a = _as_float_array("c1", c1)
        terms = {}
        for name, val in (("P", P), ("D", D), ("A", A)):
            arr = _as_float_array(name, 0.0 if val is None else val)
            if arr.ndim == 0:
                arr = np.broadcast_to(arr, (k,))
            if arr.shape[-1] != k:
                raise ValueError(
                    f"{name} must have a trailing axis of length {k} (one per delay), "
                    f"got shape {arr.shape}"
                )
            terms[name] = arr
        shape = np.broadcast_shapes(
            c0a.shape, c1a.shape, *(a.shape[:-1] for a in terms.values())
        )
        object.__setattr__(self, "delays", taus)
        object.__setattr__(self, "c0", np.broadcast_to(c0a, shape))
        object.__setattr__(self, "c1", np.broadcast_to(c1a, shape))
        for name, arr in terms.items():
            object.__setattr__(self, name, np.broadcast_to(arr, (*shape, k)))

    @classmethod
    def _derived(cls, c0, c1, delays, P, D, A) -> LinearDDE:
        """A batch made from an already validated one (same delays, finite data).

        Skips the validation of :meth:`__init__` (which dominates the cost of the
        many small batches that indexing, reshaping and shifting create); only
        broadcasting to the common batch shape is done.
        """
        self = object.__new__(cls)
        c0, c1 = np.asarray(c0), np.asarray(c1)
        shape = c0.shape
        if not (c1.shape == shape == P.shape[:-1] == D.shape[:-1] == A.shape[:-1]):
            shape = np.broadcast_shapes(
                shape, c1.shape, P.shape[:-1], D.shape[:-1], A.shape[:-1]
            )
        k = len(delays)
        object.__setattr__(self, "delays", delays)
        object.__setattr__(self, "c0", _read_only(c0, shape))
        object.__setattr__(self, "c1", _read_only(c1, shape))
        for name, arr in (("P", P), ("D", D), ("A", A)):
            object.__setattr__(self, name, _read_only(arr, (*shape, k)))
        return self

    # ------------------------------------------------------------------ shape
    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape."""
        return self.c0.shape

    @property
    def size(self) -> int:
        """Number of equations in the batch."""
        return math.prod(self.shape)

    @property
    def n_delays(self) -> int:
        return len(self.delays)

    @property
    def tau_max(self) -> float:
        """The largest delay: the Galerkin domain is :math:`[-\\tau_{max}, 0]`."""
        return max(self.delays)

    def __getitem__(self, index) -> LinearDDE:
        """Index the batch (numpy basic or advanced indexing on the batch axes)."""
        if not isinstance(index, tuple):
            index = (index,)
        tail = (*index, slice(None))
        return LinearDDE._derived(
            self.c0[index],
            self.c1[index],
            self.delays,
            self.P[tail],
            self.D[tail],
            self.A[tail],
        )

    def with_term(self, term: int, P, D) -> LinearDDE:
        """A batch: these equations with the gains :math:`(P_j, D_j)` of one term set.

        Parameters
        ----------
        term : int
            Index :math:`j` of the delay term (into :attr:`delays`).
        P, D : array_like
            The new :math:`P_j` and :math:`D_j`; broadcast with the batch shape, which
            gives the shape of the result (``A_j`` and every other term are kept).
        """
        term = self.check_term(term)
        x = _as_float_array("P", P)
        y = _as_float_array("D", D)
        if x.shape == y.shape and self.shape in ((), x.shape):
            shape = x.shape  # the common case, without numpy.broadcast_shapes
        else:
            shape = np.broadcast_shapes(self.shape, x.shape, y.shape)
        full = (*shape, self.n_delays)
        # the searches build many small batches: every array is filled in place
        # (numpy.broadcast_to and copies cost more than the data there); only
        # the new gains needed checking
        arrays = []
        for old, size in (
            (self.c0, shape),
            (self.c1, shape),
            (self.P, full),
            (self.D, full),
            (self.A, full),
        ):
            new = np.empty(size)
            new[...] = old
            arrays.append(new)
        c0, c1, newP, newD, A = arrays
        newP[..., term] = x
        newD[..., term] = y
        return LinearDDE._derived(c0, c1, self.delays, newP, newD, A)

    def check_term(self, term: int) -> int:
        """``term`` as an index of a delay term; a clear error if it is not one."""
        if isinstance(term, bool) or not isinstance(term, (int, np.integer)):
            raise TypeError(f"term must be an integer index, got {term!r}")
        if not 0 <= term < self.n_delays:
            raise ValueError(
                f"term must be in 0..{self.n_delays - 1} (one per delay), got {term}"
            )
        return int(term)

    def reshape(self, *shape: int) -> LinearDDE:
        """The same equations with a new batch shape."""
        if len(shape) == 1 and isinstance(shape[0], tuple):
            shape = shape[0]
        if shape == self.shape:
            return self  # immutable: the same equations already
        k = self.n_delays
        return LinearDDE._derived(
            self.c0.reshape(shape),
            self.c1.reshape(shape),
            self.delays,
            self.P.reshape((*shape, k)),
            self.D.reshape((*shape, k)),
            self.A.reshape((*shape, k)),
        )

    def ravel(self) -> LinearDDE:
        """The batch flattened to one axis."""
        return self.reshape(self.size)

    # ------------------------------------------------------------ spectrum
    def shifted(self, sigma) -> LinearDDE:
        r"""The equation whose characteristic roots are this one's minus ``sigma``.

        With :math:`\lambda = \mu + \sigma`,

        .. math::

            \Delta(\mu + \sigma) = -\mu^2 + (c_1 - 2\sigma)\mu
                + (c_0 + c_1\sigma - \sigma^2)
                - \sum_k \bigl[(P_k + D_k\sigma + A_k\sigma^2)
                + (D_k + 2A_k\sigma)\mu + A_k\mu^2\bigr]
                e^{-\sigma\tau_k} e^{-\mu\tau_k},

        again of this form; so counting the roots of the shifted equation in the right
        half plane counts the roots of this one right of Re λ = σ. ``sigma``
        broadcasts against the batch shape (one shift per equation allowed).
        """
        s = np.asarray(sigma, dtype=float)
        if not np.all(np.isfinite(s)):
            raise ValueError("sigma must be finite")
        sk = s[..., None]
        e = np.exp(-sk * np.asarray(self.delays))
        return LinearDDE._derived(
            self.c0 + self.c1 * s - s**2,
            self.c1 - 2.0 * s,
            self.delays,
            P=(self.P + (self.D + self.A * sk) * sk) * e,
            D=(self.D + 2.0 * self.A * sk) * e,
            A=self.A * e,
        )

    def essential_abscissa(self) -> np.ndarray:
        """Upper bound of the real parts of the neutral (essential) root chains.

        For a neutral equation the roots of large modulus accumulate along the roots
        of the difference equation :math:`1 + \\sum_k A_k e^{-\\lambda\\tau_k} = 0`.
        With one neutral term this is exactly :math:`\\ln|A|/\\tau`; with several, the
        returned value is the unique :math:`c` solving
        :math:`\\sum_k |A_k| e^{-c\\tau_k} = 1`, an upper bound of the chains' real
        parts (so "stable" is never claimed wrongly). Retarded equations give ``-inf``.
        """
        out = np.full(self.shape, -np.inf)
        if not self.A.any():
            return out  # retarded
        absA = np.abs(self.A)
        taus = np.asarray(self.delays)
        active = np.any(absA > 0, axis=-1)
        one = np.sum(absA > 0, axis=-1) == 1
        with np.errstate(divide="ignore"):
            per_term = np.log(absA) / taus  # -inf where A_k = 0
        out = np.where(active & one, np.max(per_term, axis=-1), out)
        multi = active & ~one
        if np.any(multi):
            # Monotone decreasing g(c) = sum |A| e^{-c tau} - 1: bisection.
            a = absA[multi]
            lo = np.full(a.shape[0], -1e3)
            hi = np.full(a.shape[0], 1e3)
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                g = np.sum(a * np.exp(-mid[:, None] * taus), axis=-1) - 1.0
                lo = np.where(g > 0, mid, lo)
                hi = np.where(g > 0, hi, mid)
            out[multi] = hi
        return out
