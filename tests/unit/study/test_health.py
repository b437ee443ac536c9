"""The health bit mask: each tolerance sets its own bit."""

from __future__ import annotations

import numpy as np

from delaystab.study.health import (
    HEALTH_MEANINGS,
    HealthTolerances,
    exceeded,
    health_flags,
)

TOL = HealthTolerances(
    max_residual=1e-6,
    max_mode_disagreement=1e-6,
    max_unverified_fraction=0.0,
    max_area_disagreement=0.02,
)


def test_each_tolerance_sets_its_bit():
    n = 5
    fields = {
        "area": np.array([1.0, 1.0, 1.0, 1.0, 0.0]),
        "area_grid": np.array([1.0, 1.0, 1.0, 1.05, 0.3]),
        "max_residual": np.array([0.0, 1e-5, 0.0, 0.0, 0.0]),
        "mode_disagreement": np.array([0.0, 0.0, 1e-5, 0.0, 0.0]),
        "unverified_points": np.array([0, 0, 1, 0, 0]),
    }
    flags = health_flags(fields, TOL, resolution=10)
    assert flags.shape == (n,)
    assert list(flags) == [0, 1, 2 | 4, 8, 0]  # an empty set has no area check
    assert exceeded(6) == ["mode_disagreement", "unverified_points"]
    assert exceeded(0) == []
    assert " ".join(exceeded(15)) == HEALTH_MEANINGS
