"""The balanced root bound of the argument-principle count on det Δ.

References: the rightmost roots of :func:`rightmost_system` (collocation polished
by Newton on det Δ) must lie inside it, and the counts on its contour must equal
the counts on the larger contour of the unbalanced :func:`root_bound`.
"""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.model.bodies import build_model
from delaystab.spectrum import system as spectrum_system
from delaystab.spectrum.system import (
    balanced_root_bound,
    count_roots_right_of,
    rightmost_system,
    root_bound,
)

GAINS = (np.array([0.0, 40.0, 300.0, 1000.0]), np.array([0.0, 30.0, 100.0, 300.0]))


@pytest.mark.parametrize("name", ["paper", "activation", "double-pendulum"])
def test_balanced_bound_holds_the_roots_right_of_sigma(name):
    system = build_model(name, tau_e=0.1).with_gains(*GAINS)
    roots = rightmost_system(system).roots
    for sigma in (-3.0, 0.0):
        r = balanced_root_bound(system, sigma)
        assert np.all(np.isfinite(r))
        right = roots.real >= sigma
        assert np.all(np.where(right, np.abs(roots), 0.0) <= r[:, None])


def test_balancing_shrinks_the_activation_contour():
    system = build_model("activation", {"tau_a": 0.04}, tau_e=0.1).with_gains(*GAINS)
    assert np.all(balanced_root_bound(system, 0.0) < 0.01 * root_bound(system, 0.0))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["activation", "double-pendulum"])
def test_counts_equal_those_on_the_unbalanced_contour(name, monkeypatch):
    system = build_model(name, {"tau_b": 0.14} if name == "double-pendulum" else {},
                         tau_e=0.1).with_gains(*GAINS)  # fmt: skip
    fast = count_roots_right_of(system, 0.0)
    monkeypatch.setattr(spectrum_system, "balanced_root_bound", root_bound)
    slow = count_roots_right_of(system, 0.0)
    assert np.all(fast >= 0)
    np.testing.assert_array_equal(fast, slow)
