"""The tracking engine against the reference eigensolves.

Certified points must agree with the reference path (``method="eig"``) to 1e-8 in
the spectral abscissa, with the same flag; the certificates themselves are checked
against the eigenvalues of the reduced matrices on every combination of the
default study.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from delaystab.geometry.outline import padded_window
from delaystab.geometry.regions import exoskeleton_region
from delaystab.model.models import assisted_model
from delaystab.model.paper import REFLEX_POINTS
from delaystab.spectrum.charpoly import charpoly, poly_basis
from delaystab.spectrum.polykernels import track_sweep
from delaystab.spectrum.rightmost import rightmost
from delaystab.spectrum.track import (
    MIN_POINTS,
    TRACKED,
    _eig_top,
    _radius,
)
from delaystab.workflow.config import axis_values

from ...workflow.conftest import ROOT


def _grid(gains, tau_b, tau_e, n):
    region = exoskeleton_region(*gains, tau_b, tau_e)
    x0, x1, y0, y1 = padded_window(region.bbox)
    P, D = np.meshgrid(np.linspace(x0, x1, n), np.linspace(y0, y1, n), indexing="ij")
    return assisted_model(*gains, tau_b, P, D, tau_e)


def _same(fast, ref):
    np.testing.assert_allclose(
        fast.spectral_abscissa, ref.spectral_abscissa, rtol=0, atol=1e-8
    )
    np.testing.assert_array_equal(fast.flagged, ref.flagged)
    tie = np.abs(fast.root.real - ref.root.real) <= 1e-6
    same = (np.abs(fast.root - ref.root) <= 1e-8) | (
        np.abs(fast.root - np.conj(ref.root)) <= 1e-8
    )
    assert np.all(same | tie)


PANELS = [
    ("P0", 0.2, 0.1),
    ("P0", 0.2, 0.067),
    ("P0", 0.2, 0.05),
    ("P1", 0.2, 0.1),
    ("P2", 0.2, 0.071),
    ("P3", 0.2, 0.1),
    ("P0", 0.075, 0.055),
    ("P0", 0.256, 0.124),
]


@pytest.mark.parametrize(("name", "tau_b", "tau_e"), PANELS)
def test_charts_of_figs_4_to_6_equal_the_reference(name, tau_b, tau_e):
    dde = _grid(REFLEX_POINTS[name], tau_b, tau_e, 61)
    fast = rightmost(dde, method="fast")
    assert fast.certified.shape == dde.shape
    # the tracking path is used wherever the top candidate is not spurious (where
    # it is, the reference polishes candidates that only an eigensolve knows)
    assert fast.certified.sum() >= 0.98 * np.sum(~fast.flagged)
    _same(fast, rightmost(dde, method="eig"))


def test_a_root_entering_the_band_is_picked_up_by_a_reseed():
    """At P = (0.68, 0.1), tau_b = 0.2 s, tau_e = 0.1 s the second-rightmost root is
    not among the tracked ones after a few points (it comes from the left): the
    point fails its count, is reseeded from all roots of its polynomial and the
    tracking resumes. Before the reseed ~90 % of that map went to eigensolves."""
    dde = _grid((0.68, 0.1), 0.2, 0.1, 61)
    flat = dde.ravel()
    basis = poly_basis(flat.delays, 14)
    pc = charpoly(flat, basis)
    radius = _radius(basis.reduced, basis.reduced.eigenvalues(flat[:1]))
    seeds = np.full((flat.size, TRACKED), np.nan + 0j)
    anchor = np.zeros(flat.size, bool)
    seeds[0], anchor[0] = _eig_top(basis.reduced, flat[:1], TRACKED)[0], True
    _, ok, reseeded = track_sweep(pc, 61, seeds, anchor, 1e-2 * (1 + radius), radius)
    assert 0 < reseeded < 0.05 * flat.size
    assert ok.mean() >= 0.98
    fast = rightmost(dde, method="fast")
    assert fast.certified.sum() >= 0.98 * np.sum(~fast.flagged)
    _same(fast, rightmost(dde, method="eig"))


def test_a_path_through_the_plane_is_tracked_as_one_row():
    t = np.linspace(0.0, 1.0, 400)
    dde = assisted_model(2.13, 0.69, 0.2, 1500 * t, 300 * np.sin(3 * t), 0.1)
    fast = rightmost(dde, method="fast")
    assert fast.certified.sum() >= 0.95 * dde.size
    _same(fast, rightmost(dde, method="eig"))


def test_what_it_cannot_certify_goes_to_the_reduced_eigensolve():
    """Random points in random order: few are certified, every one is right."""
    rng = np.random.default_rng(3)
    dde = assisted_model(
        rng.uniform(1, 4, 300),
        rng.uniform(0.2, 1.8, 300),
        0.2,
        rng.uniform(0, 20000, 300),
        rng.uniform(0, 3000, 300),
        0.055,
    )
    fast = rightmost(dde, method="fast")
    assert fast.certified.sum() < dde.size
    _same(fast, rightmost(dde, method="eig"))
    small = dde[: MIN_POINTS - 1]
    _same(rightmost(small, method="fast"), rightmost(small, method="eig"))
    two = rightmost(dde, k=2, method="fast")
    assert two.roots.shape == (300, 2)


@pytest.mark.slow
def test_the_certificates_on_every_combination_of_the_default_study():
    """Every certified point of every default map (21 x 21 windows fitted to the
    exact regions): the tracked root is the rightmost eigenvalue of T and the
    Routh count right of the band equals the eigenvalues there."""
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    a = config["area_map"]
    tbs = axis_values("tau_b", a["tau_b"])
    tes = axis_values("tau_e", a["tau_e"])
    certified = total = 0
    for name in a["gains"]:
        for tb in tbs:
            for te in tes:
                dde = _grid(config["reflex_gains"][name], tb, te, 21)
                flat = dde.ravel()
                basis = poly_basis(flat.delays, 14)
                pc = charpoly(flat, basis)
                radius = _radius(basis.reduced, basis.reduced.eigenvalues(flat[:1]))
                width = 1e-2 * (1 + radius)
                seeds = np.full((flat.size, TRACKED), np.nan + 0j)
                anchor = np.zeros(flat.size, bool)
                seeds[0], anchor[0] = (
                    _eig_top(basis.reduced, flat[:1], TRACKED)[0],
                    True,
                )
                tracked, ok, _ = track_sweep(pc, 21, seeds, anchor, width, radius)
                ev = np.linalg.eigvals(basis.reduced.assemble(flat))
                top = ev[np.arange(flat.size), np.argmax(ev.real, axis=1)]
                assert np.all(np.abs(tracked[ok, 0].real - top[ok].real) <= 1e-8)
                assert np.all(np.abs(ev[ok]) < radius)
                band = tracked[ok, 0].real - width
                inside = np.sum(ev[ok].real > band[:, None], axis=1)
                t = tracked[ok]
                pair = np.abs(t.imag) > 1e-12 * (1 + np.abs(t))
                known = np.sum(
                    np.where(
                        np.isfinite(t.real) & (t.real > band[:, None]), 1 + pair, 0
                    ),
                    axis=1,
                )
                np.testing.assert_array_equal(inside, known)
                certified += int(ok.sum())
                total += ok.size
    assert certified >= 0.8 * total  # one sweep without restarts
