"""The design of one area-map combination, as the pipeline computes it."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.model.models import BodyConstants
from delaystab.model.paper import REFLEX_POINTS
from delaystab.study.areamap import compute_combination
from delaystab.study.settings import DesignSettings
from delaystab.workflow.schema import default

from ..design.test_optimum import slow_optimum

TAU_B = np.linspace(0.075, 0.256, 15)  # the default study's axes
TAU_E = np.linspace(0.055, 0.124, 15)


def _settings() -> DesignSettings:
    keys = ("starts", "rounds", "tau_max", "gain_max")
    return DesignSettings(True, *(default(f"design.{k}") for k in keys))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("gains", "i", "j"),
    [
        # combinations of the default study where one local search from the map's
        # best point ended in another basin (0.02-0.10 1/s above the optimum) or
        # where the tie of a real root and a pair was left before its end on an
        # edge (the continuation broke down there)
        ("P0", 9, 8),
        ("P3", 13, 6),
        ("P1", 2, 11),
        ("P1", 13, 7),
    ],
)
def test_pipeline_optimum_is_the_global_one(gains, i, j):
    pair = REFLEX_POINTS[gains]
    r = compute_combination(
        *pair,
        float(TAU_B[i]),
        float(TAU_E[j]),
        modes=14,
        resolution=default("area_map.resolution"),
        window="first-quadrant",
        constants=BodyConstants(),
        health_modes_offset=4,
        design=_settings(),
    )
    ref = slow_optimum(pair, float(TAU_B[i]), float(TAU_E[j]), "first-quadrant")
    assert r.design.alpha_opt <= ref + 1e-4, (r.design, ref)
    assert r.design.verified == 1
