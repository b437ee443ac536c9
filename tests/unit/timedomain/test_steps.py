"""The step grid and the Hermite midpoint."""

import numpy as np
import pytest

from delaystab.timedomain.steps import commensurate_step, hermite_mid


@pytest.mark.parametrize(
    ("values", "max_step", "expected"),
    [
        ((0.2, 0.1), 0.005, 0.005),
        ((0.2, 0.1, 0.01), 0.005, 0.005),
        ((0.2, 0.05), 0.005, 0.005),
        ((0.2, 0.067), 0.005, 0.001),
        ((0.2, 0.071), 0.005, 0.001),
        ((0.2, 0.0673), 0.005, 1e-4),
        ((0.2,), 0.003, 0.2 / 67),
        ((0.15, 0.1, 0.02), 0.02, 0.01),
    ],
)
def test_the_largest_common_step(values, max_step, expected):
    h = commensurate_step(values, max_step)
    assert h == pytest.approx(expected, rel=1e-12)
    assert h <= max_step * (1 + 1e-12)
    for v in values:
        assert abs(v / h - round(v / h)) < 1e-6


def test_incommensurate_delays_are_an_error_naming_them():
    with pytest.raises(ValueError, match="no common step"):
        commensurate_step((0.2, 0.2 / np.pi), 0.005)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
def test_bad_max_step(bad):
    with pytest.raises(ValueError, match="max_step"):
        commensurate_step((0.2,), bad)


def test_bad_durations():
    with pytest.raises(ValueError, match="positive"):
        commensurate_step((0.2, 0.0), 0.005)


def test_hermite_midpoint_is_exact_for_cubics(rng):
    a, b, c, d = rng.normal(size=4)
    t0, h = 0.3, 0.07

    def y(t):
        return a * t**3 + b * t**2 + c * t + d

    def dy(t):
        return 3 * a * t**2 + 2 * b * t + c

    mid = hermite_mid(y(t0), dy(t0), y(t0 + h), dy(t0 + h), h)
    assert mid == pytest.approx(y(t0 + h / 2), abs=1e-14)
    # and fourth order for a smooth function: error ~ h^4 / 384 max|y''''|
    errs = [
        abs(
            hermite_mid(np.sin(1), np.cos(1), np.sin(1 + k), np.cos(1 + k), k)
            - np.sin(1 + k / 2)
        )
        for k in (0.1, 0.05)
    ]
    assert 14 < errs[0] / errs[1] < 18


def _first_common_step(values, max_step, max_refine=1000):
    """Slow reference: try n = ceil(v0 / max_step), ... one at a time."""
    v0 = values[0]
    n = max(1, int(np.ceil(v0 / max_step - 1e-9)))
    while n <= np.ceil(v0 * max_refine / max_step):
        h = v0 / n
        if all(abs(v / h - round(v / h)) <= 1e-6 for v in values):
            return h
        n += 1
    return None


def test_a_common_step_beyond_the_first_block_of_candidates():
    # h = 1/5000 s is the 5000th candidate: past the first block of 4096
    values = (1.0, 1 / 5000)
    reference = _first_common_step(values, 1.0, 10**4)
    assert reference == pytest.approx(1 / 5000, rel=1e-12)
    assert commensurate_step(values, 1.0, max_refine=10**4) == reference


def test_a_tiny_max_step_needs_little_memory():
    """Once every candidate down to max_step / 1000 was held at once: 0.2 s at
    1e-7 s meant 2e9 candidates and a process past 23 GB."""
    import tracemalloc

    tracemalloc.start()
    try:
        h = commensurate_step((0.2, 0.1, 0.01), 1e-7)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert h == pytest.approx(1e-7, rel=1e-12)
    assert peak < 5e6
