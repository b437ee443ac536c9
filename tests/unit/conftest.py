"""Fixtures shared by the unit tests: small, real area-map chunk files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from delaystab.model.dde import LinearDDE
from delaystab.model.models import BodyConstants
from delaystab.store.atomic import write_netcdf
from delaystab.store.chunks import write_chunk
from delaystab.store.layout import chunk_file
from delaystab.study.aggregate import aggregate
from delaystab.study.areamap import chunk_attrs, chunk_fields, compute_chunk
from delaystab.study.health import HealthTolerances


def neutral_three_delay_batch(m: int, seed: int = 13) -> LinearDDE:
    """``m`` seeded random neutral equations with three delays (0.1, 0.25, 0.4 s):
    the engines' cases beyond the paper's two-delay retarded models."""
    rng = np.random.default_rng(seed)
    return LinearDDE(
        c0=rng.uniform(-5, 5, m),
        c1=rng.uniform(-2, 2, m),
        delays=(0.1, 0.25, 0.4),
        P=rng.uniform(-3, 3, (m, 3)),
        D=rng.uniform(-1, 1, (m, 3)),
        A=rng.uniform(-0.3, 0.3, (m, 3)),
    )


#: (tau_b, tau_e) of the small study: P0 stable and unstable-unassisted P2.
SMALL_COMBOS = ((0.15, 0.06), (0.15, 0.1), (0.2, 0.06), (0.2, 0.1))
SMALL_GAINS = {"P0": (2.13, 0.69), "P2": (3.5, 1.6)}
SMALL_RESOLUTION = 11


def write_small_chunks(results: Path, gains: str, chunks) -> list[Path]:
    """Compute and write the chunk files of ``gains`` for the given chunks."""
    paths = []
    pair = SMALL_GAINS[gains]
    for k, combos in enumerate(chunks):
        res = compute_chunk(
            *pair,
            combos,
            modes=14,
            resolution=SMALL_RESOLUTION,
            window="first-quadrant",
            constants=BodyConstants(),
            health_modes_offset=4,
        )
        attrs = chunk_attrs(
            gains,
            pair,
            k,
            modes=14,
            resolution=SMALL_RESOLUTION,
            window="first-quadrant",
            config={"test": True},
        )
        path = results / chunk_file(gains, k)
        write_chunk(path, *chunk_fields(res), attrs)
        paths.append(path)
    return paths


@pytest.fixture(scope="session")
def small_results(tmp_path_factory) -> Path:
    """A results folder with the area-map chunks of P0 and P2 (2 chunks each) and
    their aggregate ``areas.nc``, written as the workflow writes them."""
    results = tmp_path_factory.mktemp("small") / "results"
    files = {
        gains: write_small_chunks(results, gains, [SMALL_COMBOS[:3], SMALL_COMBOS[3:]])
        for gains in SMALL_GAINS
    }
    ds = aggregate(
        files,
        SMALL_GAINS,
        np.array([0.15, 0.2]),
        np.array([0.06, 0.1]),
        tolerances=HealthTolerances(1e-6, 1e-6, 0.0, 0.02),
        resolution=SMALL_RESOLUTION,
        modes=14,
        results_dir=results,
    )
    write_netcdf(ds, results / "areas.nc")
    return results
