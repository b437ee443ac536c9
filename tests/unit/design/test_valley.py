"""The lowest point of a valley of α (a real root tied with a pair), solved exactly."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.design.kernels import real_pair_trace
from delaystab.design.reference import real_pair_point
from delaystab.design.structure import exo_plane
from delaystab.design.valley import real_pair_minimum
from delaystab.model.paper import REFLEX_POINTS
from delaystab.spectrum.characteristic import kernel_arrays
from delaystab.spectrum.rightmost import rightmost

TAU_B = np.linspace(0.075, 0.256, 15)  # the default study's axes
TAU_E = np.linspace(0.055, 0.124, 15)


@pytest.mark.parametrize(
    ("gains", "i", "j", "sigma", "omega"),
    # default-study combinations whose optimum is such a point (before it was
    # solved, the pipeline reported the valley's bracketed end, up to 1.4e-5 1/s
    # higher); a tie above the minimum, on the valley, is the start
    [("P1", 12, 4, -1.02, 13.3), ("P2", 10, 2, -1.445, 22.4)],
)
def test_valley_minimum_is_a_fold_and_a_local_minimum_of_alpha(
    gains, i, j, sigma, omega
):
    plane = exo_plane(*REFLEX_POINTS[gains], float(TAU_B[i]), float(TAU_E[j]))
    good = (sigma, omega)
    c0, c1, P, D, A, taus = kernel_arrays(plane.rest)
    for h in (1e-4, 1e-7):  # down the valley until the continuation fails
        sigmas = good[0] - h * np.arange(1, 2001)
        n, w, _, _ = real_pair_trace(
            c0[0], c1[0], P[0], D[0], A[0], taus, plane.tau, sigmas, good[1], 30
        )
        assert 0 < n < sigmas.size
        good = (float(sigmas[n - 1]), float(w[n - 1]))
    sg, w, kpe, kde, res = real_pair_minimum(plane, *good)
    # the continuation breaks down short of the fold (F is flat in ω there)
    assert good[0] - 1e-3 <= sg <= good[0] and res <= 1e-10
    # both roots solve Δ, and the tie curve's tangent is vertical in σ there
    lam = np.array([sg, complex(sg, w)])
    assert np.all(np.abs(plane.derivatives(kpe, kde, lam, 0)[0]) <= 1e-10)
    assert abs(plane.G(complex(sg, w), 1)[1].imag) <= 1e-8 * abs(plane.G(sg)[0])
    # no tie below it on the valley: the continuation from above fails there
    assert real_pair_point(plane, sg - 1e-4, w) is None
    # the reference path: α = σ at the point, and no lower α around it
    ref = rightmost(plane.model(kpe, kde), 14, method="eig")
    assert abs(float(ref.spectral_abscissa) - sg) <= 1e-9
    t = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)
    for r in (1e-3, 1e-1, 3.0):  # gains in N·m/rad and N·m·s/rad
        u, v = kpe + r * np.cos(t), kde + r * np.sin(t)
        a = np.asarray(rightmost(plane.model(u, v), 14, method="eig").spectral_abscissa)
        assert np.all(a >= sg - 1e-9), (r, a.min() - sg)
