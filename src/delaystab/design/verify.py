"""The spectral abscissa as the design search sees it, and its certificate.

:func:`verified_abscissa` is the objective of every search: the rightmost root of
the fast engine (which reports the rightmost member of a root cluster or flags
it), where a flagged point is accepted only if the argument-principle count finds
no root to its right (:func:`~delaystab.spectrum.missed_roots`; otherwise +inf).
:func:`certify` is the check of a reported optimum: α from both Galerkin paths
(the larger), then the count of roots right of α + 1e-6.
"""

from __future__ import annotations

import numpy as np

from ..model.dde import LinearDDE
from ..spectrum.rightmost import missed_roots, rightmost
from ..spectrum.rootcount import count_roots_right_of
from .results import Verification

__all__ = ["MARGINS", "certify", "verified_abscissa"]

#: The margins δ of the count "no root right of α + δ", smallest first: 1e-6 is the
#: certificate; the others say how far the count could decide when it could not.
MARGINS = (1e-6, 1e-5, 1e-4, 1e-3, 1e-2)


def verified_abscissa(dde: LinearDDE, modes: int) -> np.ndarray:
    """Spectral abscissa of a batch, +inf where a flagged point is not confirmed."""
    r = rightmost(dde, modes)
    alpha = np.array(r.spectral_abscissa, dtype=float)
    if np.any(r.flagged):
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
    found = [
        float(rightmost(dde, modes, method=m).spectral_abscissa)
        for m in ("fast", "eig")
    ]
    a = max(float(alpha), *found)
    counts = [int(count_roots_right_of(dde.shifted(a + d))) for d in MARGINS[:1]]
    if counts[0] == 0:
        return a, Verification(True, MARGINS[0])
    for d in MARGINS[1:]:
        c = int(count_roots_right_of(dde.shifted(a + d)))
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
    return a, Verification(False, margin, why)
