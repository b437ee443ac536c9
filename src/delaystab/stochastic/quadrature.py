"""Integrals of :math:`\\omega^{p}|H(i\\omega)|^2` over frequency, with error estimates.

Near the stability boundary :math:`|H|^2` has sharp peaks of width
:math:`|\\mathrm{Re}\\,\\lambda|` at :math:`\\omega = |\\mathrm{Im}\\,\\lambda|` of the
lightly damped roots. The frequency axis is therefore cut, per gain point, at

* fixed frequencies (a geometric ladder shared by every point, and the band edges),
* :math:`\\omega_j = |\\mathrm{Im}\\,\\lambda_j|` of each known rightmost root
  :math:`\\lambda_j` and :math:`\\omega_j \\pm 0.3 a_j`, :math:`\\omega_j \\pm d`
  for :math:`d` geometrically spaced from :math:`a_j = |\\mathrm{Re}\\,\\lambda_j|` to
  :math:`S_j = \\max(\\omega_j, 10 a_j, 1\\,\\mathrm{rad/s})` (:data:`ROOT_LEVELS`
  steps for the rightmost root, fewer for the next ones), so that a peak of
  width :math:`a_j` and its Lorentzian flanks get panels of bounded ratio whatever
  :math:`a_j` (cuts below 0 are mirrored),

and every panel gets the 15-point Gauss–Kronrod rule (Piessens et al. 1983,
QUADPACK ``qk15``), its nodes shared and scaled to the panel by broadcasting. The
tail :math:`[\\omega_c, \\infty)` is mapped to :math:`t = \\omega_c/\\omega \\in (0, 1]`
(:math:`d\\omega = \\omega_c\\,dt/t^2`) and integrated with the same rule on panels
of :math:`t`. The error estimate of every integral is the sum over panels of
:math:`|K_{15} - G_7|`, the difference of the Kronrod rule and its embedded
7-point Gauss rule; the returned value is the Kronrod one (a test checks that the
estimate bounds the actual error).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "GAUSS7_WEIGHTS",
    "KRONROD15_NODES",
    "KRONROD15_WEIGHTS",
    "ROOT_LEVELS",
    "Panels",
    "breakpoints",
    "panel_integrals",
    "quantile_in_band",
    "root_cuts",
    "tail_integrals",
]

_XGK = (
    0.991455371120812639206854697526329,
    0.949107912342758524526189684047851,
    0.864864423359769072789712788640926,
    0.741531185599394439863864773280788,
    0.586087235467691130294144845693013,
    0.405845151377397166906606412076961,
    0.207784955007898467600689403773245,
    0.0,
)
_WGK = (
    0.022935322010529224963732008058970,
    0.063092092629978553290700663189204,
    0.104790010322250183839876322541518,
    0.140653259715525918745189590510238,
    0.169004726639267902826583426598550,
    0.190350578064785409913256402421014,
    0.204432940075298892414161999234649,
    0.209482141084727828012999174891714,
)
_WG = (
    0.129484966168869693270611432679082,
    0.279705391489276667901467771423780,
    0.381830050505118944950369775488975,
    0.417959183673469387755102040816327,
)

#: Nodes of the 15-point Kronrod rule on [-1, 1] (ascending).
KRONROD15_NODES = np.concatenate([-np.asarray(_XGK[:-1]), np.asarray(_XGK[::-1])])
#: Its weights.
KRONROD15_WEIGHTS = np.concatenate([np.asarray(_WGK[:-1]), np.asarray(_WGK[::-1])])
#: Weights of the embedded 7-point Gauss rule on the same nodes (0 at the
#: Kronrod-only nodes).
GAUSS7_WEIGHTS = np.zeros(15)
GAUSS7_WEIGHTS[[1, 3, 5]] = _WG[:3]
GAUSS7_WEIGHTS[7] = _WG[3]
GAUSS7_WEIGHTS[[13, 11, 9]] = _WG[:3]

#: Geometric steps from a_j to S_j on each side of the j-th rightmost root.
ROOT_LEVELS = (6, 3, 3)
#: The fixed ladder of cuts in rad/s (shared by every gain point).
LADDER = np.array([0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0])
#: Cuts of the mapped tail t = ω_c/ω.
TAIL_CUTS = np.array([0.0, 1 / 16, 1 / 8, 1 / 4, 1 / 2, 1.0])


def tail_start(poles: np.ndarray, band_hi: float) -> np.ndarray:
    """:math:`\\omega_c` per point: past every cut, the band and the roots' peaks."""
    w = np.nan_to_num(np.abs(poles.imag) + 8 * np.abs(poles.real), nan=0.0)
    return np.maximum(max(200.0, 2.0 * band_hi), 2.0 * np.max(w, axis=-1))


def breakpoints(poles: np.ndarray, cuts: np.ndarray, omega_c: np.ndarray) -> np.ndarray:
    """Sorted cuts of :math:`[0, \\omega_c]` per point, shape ``(n, m)``.

    Parameters
    ----------
    poles : complex ndarray, ``(n, k)``
        Rightmost roots per point (NaN entries are ignored).
    cuts : float ndarray
        Shared cuts in rad/s (the ladder, band edges).
    omega_c : float ndarray, ``(n,)``
        Start of the tail per point.
    """
    w = root_cuts(poles)
    shared = np.broadcast_to(np.asarray(cuts, float), (poles.shape[0], len(cuts)))
    allcuts = np.concatenate(
        [np.zeros((poles.shape[0], 1)), shared, w, omega_c[:, None]], axis=1
    )
    return np.sort(np.clip(allcuts, 0.0, omega_c[:, None]), axis=1)


def root_cuts(poles: np.ndarray) -> np.ndarray:
    """The cuts around the peaks of the roots ``poles`` ``(n, k)``: ``(n, m)``.

    Unknown (NaN) roots give cuts at 0 (empty panels).
    """
    n = poles.shape[0]
    out = []
    for j, levels in enumerate(ROOT_LEVELS[: poles.shape[1]]):
        lam = poles[:, j]
        known = np.isfinite(lam)
        w = np.where(known, np.abs(lam.imag), 0.0)
        a = np.where(known, np.maximum(np.abs(lam.real), 1e-9), 1e-9)
        span = np.maximum.reduce([w, 10 * a, np.ones(n)])
        d = a[:, None] * (span / a)[:, None] ** (np.arange(levels + 1) / levels)
        d = np.concatenate([0.3 * a[:, None], d], axis=1)
        cuts = np.concatenate([w[:, None], w[:, None] - d, w[:, None] + d], axis=1)
        out.append(np.where(known[:, None], np.abs(cuts), 0.0))
    return np.concatenate(out, axis=1) if out else np.zeros((n, 0))


@dataclass(frozen=True, eq=False)
class Panels:
    """Kronrod and Gauss integrals of :math:`\\omega^{p}|H|^2` on each panel.

    Attributes
    ----------
    lo, hi : float ndarray, ``(n, m)``
        Panel ends in rad/s.
    kronrod, gauss : float ndarray, ``(n, m, len(powers))``
        The two rules' integrals per panel and power p.
    """

    lo: np.ndarray
    hi: np.ndarray
    kronrod: np.ndarray
    gauss: np.ndarray

    @property
    def error(self) -> np.ndarray:
        """|K15 − G7| per panel and power."""
        return np.abs(self.kronrod - self.gauss)


def _rule(f_values: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Kronrod, Gauss) sums of values ``(..., 15, p)`` on panels of half-width
    ``half`` ``(...)``."""
    k = np.einsum("...jp,j->...p", f_values, KRONROD15_WEIGHTS) * half[..., None]
    g = np.einsum("...jp,j->...p", f_values, GAUSS7_WEIGHTS) * half[..., None]
    return k, g


def _weighted(h2: np.ndarray, omega: np.ndarray, powers) -> np.ndarray:
    out = np.empty((*h2.shape, len(powers)))
    for i, p in enumerate(powers):
        out[..., i] = h2 if p == 0 else h2 * omega**p
    return out


def panel_integrals(tf, bp: np.ndarray, powers=(0, 1, 2)) -> Panels:
    """:math:`\\int \\omega^p |H(i\\omega)|^2 d\\omega` on every panel of ``bp``.

    ``tf`` is a 1-d batch (:class:`~delaystab.stochastic.transfer.TransferFunction`)
    and ``bp`` its cuts ``(n, m + 1)``.
    """
    lo, hi = bp[:, :-1], bp[:, 1:]
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    omega = mid[..., None] + half[..., None] * KRONROD15_NODES
    h2 = tf.power(omega.reshape(bp.shape[0], -1))
    vals = _weighted(h2.reshape(omega.shape), omega, powers)
    k, g = _rule(vals, half)
    return Panels(lo, hi, k, g)


def tail_integrals(
    tf, omega_c: np.ndarray, powers=(0, 1, 2)
) -> tuple[np.ndarray, np.ndarray]:
    """:math:`\\int_{\\omega_c}^\\infty \\omega^p |H|^2 d\\omega` (Kronrod) and its
    error estimate, each ``(n, len(powers))``.

    Only the powers with :math:`2r - p > 1` (``tf.decay`` = r) converge; the
    others are returned as ``inf``.
    """
    lo, hi = TAIL_CUTS[:-1], TAIL_CUTS[1:]
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    t = mid[:, None] + half[:, None] * KRONROD15_NODES  # (cuts, 15)
    omega = omega_c[:, None, None] / t
    jac = omega_c[:, None, None] / t**2
    h2 = tf.power(omega.reshape(omega.shape[0], -1))
    vals = _weighted(h2.reshape(omega.shape) * jac, omega, powers)
    k, g = _rule(vals, np.broadcast_to(half, omega.shape[:2]))
    value, error = k.sum(axis=1), np.abs(k - g).sum(axis=1)
    finite = np.array([2 * tf.decay - p > 1 for p in powers])
    return np.where(finite, value, np.inf), np.where(finite, error, np.inf)


def _partial(tf, a: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:math:`\\int_a^x |H|^2 d\\omega` (Kronrod) and :math:`|H(ix)|^2`, per point."""
    mid, half = 0.5 * (a + x), 0.5 * (x - a)
    omega = np.concatenate(
        [mid[:, None] + half[:, None] * KRONROD15_NODES, x[:, None]], axis=1
    )
    h2 = tf.power(omega)
    return h2[:, :15] @ KRONROD15_WEIGHTS * half, h2[:, 15]


def quantile_in_band(
    tf, panels: Panels, in_band: np.ndarray, q: float, iterations: int = 6
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:math:`\\omega_q`: a fraction ``q`` of the band's power lies below it.

    The panel where the cumulative integral crosses ``q`` times the band's total
    is found from the panel integrals; inside it, :math:`\\int_a^{x} |H|^2 = `
    the rest is solved by Newton steps kept inside a bisection bracket.

    Returns :math:`\\omega_q` (rad/s), :math:`|H(i\\omega_q)|^2` and the final
    residual of the equation (for the error estimate: an error :math:`\\epsilon`
    in the cumulative integral moves :math:`\\omega_q` by about
    :math:`\\epsilon/|H|^2`).
    """
    power = np.where(in_band, panels.kronrod[..., 0], 0.0)
    cum = np.cumsum(power, axis=1)
    target = q * cum[:, -1]
    j = np.argmax(cum >= target[:, None], axis=1)
    rows = np.arange(power.shape[0])
    before = cum[rows, j] - power[rows, j]
    rest = target - before
    a, b = panels.lo[rows, j], panels.hi[rows, j]
    lo, hi = a.copy(), b.copy()
    frac = np.where(
        power[rows, j] > 0,
        rest / np.where(power[rows, j] > 0, power[rows, j], 1.0),
        0.5,
    )
    x = a + np.clip(frac, 0.0, 1.0) * (b - a)
    h2x, g = np.zeros_like(x), np.zeros_like(x)
    for _ in range(iterations):
        F, h2x = _partial(tf, a, x)
        g = F - rest
        lo = np.where(g < 0, x, lo)
        hi = np.where(g < 0, hi, x)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = x - g / h2x
        bisect = 0.5 * (lo + hi)
        x = np.where(np.isfinite(step) & (step >= lo) & (step <= hi), step, bisect)
    return x, h2x, np.abs(g)
