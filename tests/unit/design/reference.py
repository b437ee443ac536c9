"""An independent extended-precision reference for root clusters (tests only).

At a multiple root the double-precision engines see the cluster only to
~(ε·scale)^(1/3) (1e-4 at a triple root). Here Δ of eq. 27 is written out again
in numpy longdouble (80-bit on x86) and Newton is run from a dense grid of
starts around σ: the largest real part of the converged roots is the truth at
those gains to ~1e-7.
"""

from __future__ import annotations

import numpy as np

from delaystab.model.models import assisted_model


def cluster_truth(kpb, kdb, tb, te, kpe, kde, sigma, width=2e-3) -> float:
    # the equation's own (double) coefficients, evaluated in extended precision:
    # at a triple root a relative change of 1e-16 in a coefficient moves the
    # roots by its cube root, ~5e-6
    dde = assisted_model(kpb, kdb, tb, kpe, kde, te)
    assert dde.delays == (tb, te)
    ld = np.longdouble
    E = ld(float(dde.c0))
    pb, pe = (ld(float(x)) for x in dde.P)
    db, de = (ld(float(x)) for x in dde.D)
    tb, te = ld(tb), ld(te)

    def f(z):
        eb, ee = np.exp(-z * tb), np.exp(-z * te)
        val = -(z**2) + E - (pb + db * z) * eb - (pe + de * z) * ee
        der = -2 * z - (db - tb * (pb + db * z)) * eb - (de - te * (pe + de * z)) * ee
        return val, der

    re = sigma + np.linspace(-width, width, 9)
    im = np.linspace(0.0, width, 9)
    z = (re[:, None] + 1j * im[None, :]).ravel().astype(np.clongdouble)
    with np.errstate(all="ignore"):
        for _ in range(300):  # damped: a start may not leave the neighbourhood
            v, d = f(z)
            step = v / d
            big = np.abs(step) > width
            step = np.where(big, step * (width / np.abs(step)), step)
            z = z - np.where(np.isfinite(step), step, 0)
        v, _ = f(z)
    ok = (np.abs(v) < 1e-12) & (np.abs(z - sigma) < 10 * width)
    assert ok.any(), "no root of the cluster converged"
    return float(z.real[ok].max())
