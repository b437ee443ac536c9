"""The sway study on any linear model (study.sway_model) against references:
the gate and measures called directly on systems built here, a brute-force
quadrature of the variance, and the paper's scalar path through a model file."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from scipy.integrate import quad

from delaystab.model.bodies import build_model
from delaystab.model.models import BodyConstants
from delaystab.stochastic.sway import stationary_sway_system
from delaystab.stochastic.transfer import model_channels
from delaystab.study.models import ModelSpec, combination_system, file_sha256
from delaystab.study.sway_model import (
    model_sway_stats_dataset,
    study_channels,
    system_panel_maps,
)
from delaystab.study.sway_stats import (
    SwayStatsPanel,
    SwayStatsSettings,
    sway_rows,
    sway_stats_dataset,
)

from ...workflow.conftest import ROOT

EQ27 = ROOT / "config" / "models" / "eq27.yaml"
COUPLED = {
    "K_P": [[834.4, 154.3], [160.0, 137.8]],
    "K_D": [[140.0, 31.0], [42.0, 26.0]],
}
BODY = {"body_mass": 60, "height": 1.75}
DP = ModelSpec("double-pendulum", json.dumps(BODY, sort_keys=True))
NAN2 = (math.nan, math.nan)


def _settings(resolution=5, modes=10, output="theta"):
    return SwayStatsSettings(
        BodyConstants(), modes, resolution, 1.0, 0.0, output, (0.15, 5.0), 4, 2
    )


@pytest.fixture(scope="module")
def dp():
    """A 5 x 5 map of the double pendulum, coupled gains, tau_b = tau_e = 0.1 s."""
    panel = SwayStatsPanel("fig4a", "coupled", NAN2, 0.1, 0.1)
    return model_sway_stats_dataset(DP, {"coupled": COUPLED}, [panel], _settings())


def _system(kpe, kde):
    params = {**COUPLED, **BODY, "tau_b": 0.1}
    return build_model("double-pendulum", params, tau_e=0.1, gains=(kpe, kde))


def _brute_variance(system, b, c):
    """sigma_y^2 / sigma^2 = (1/pi) int_0^inf |c^T Delta(iw)^-1 b|^2 dw, Delta
    from the matrices and the plane, E s - A0 - A1 e^{-s tau_b}
    + b_p (g1 c1 + g2 c2)^T e^{-s tau_e}, inverted by numpy.linalg.inv."""
    A0, A1, E = system.A0, system.A[0], system.E
    p = system.plane
    K = np.outer(p.b, float(system.g1) * p.c1 + float(system.g2) * p.c2)

    def h2(w):
        s = 1j * w
        d = s * E - A0 - A1 * np.exp(-s * system.delays[0]) + K * np.exp(-s * p.tau)
        return abs(c @ np.linalg.inv(d) @ b) ** 2

    total = 0.0
    edges = [0.0, 1.0, 3.0, 10.0, 30.0, 100.0]
    for lo, hi in itertools.pairwise(edges):
        total += quad(h2, lo, hi, limit=500, epsabs=0, epsrel=1e-12)[0]
    total += quad(h2, 100.0, np.inf, limit=500, epsabs=0, epsrel=1e-10)[0]
    return total / math.pi


def test_map_points_equal_the_gate_called_directly_on_the_system(dp):
    ch = model_channels("double-pendulum", BODY, "theta")
    stable = np.argwhere(dp.status.values[0] == 0)
    assert len(stable) >= 3
    for i, j in stable[[0, len(stable) // 2, -1]]:
        kpe, kde = float(dp.Kpe[0, i]), float(dp.Kde[0, j])
        r = stationary_sway_system(_system(kpe, kde), ch.noise_b, ch.output_c)
        assert int(r.status) == 0
        for name in ("rms", "mean_velocity"):
            got = float(dp[name].values[0, i, j])
            assert got == pytest.approx(float(r.measures.values[name]), rel=1e-12)
    # NaN exactly where not verified stable; unstable points have a root right
    assert np.array_equal(np.isnan(dp.rms.values), dp.status.values != 0)
    assert np.all(dp.spectral_abscissa.values[dp.status.values == 1] > 0)


def test_map_and_reference_variances_against_brute_force_quadrature(dp):
    ch = model_channels("double-pendulum", BODY, "theta")
    stable = np.argwhere(dp.status.values[0] == 0)
    i, j = stable[len(stable) // 2]
    kpe, kde = float(dp.Kpe[0, i]), float(dp.Kde[0, j])
    ref = _brute_variance(_system(kpe, kde), ch.noise_b, ch.output_c)
    assert float(dp.rms.values[0, i, j]) ** 2 == pytest.approx(ref, rel=1e-7)
    ref0 = _brute_variance(_system(0.0, 0.0), ch.noise_b, ch.output_c)
    assert float(dp.unassisted_rms[0]) ** 2 == pytest.approx(ref0, rel=1e-7)


def test_least_rms_is_no_worse_than_the_map_and_the_table_row(dp):
    least = float(dp.least_rms[0])
    assert least <= np.nanmin(dp.rms.values) * (1 + 1e-12)
    ch = model_channels("double-pendulum", BODY, "theta")
    at = _system(float(dp.least_rms_Kpe[0]), float(dp.least_rms_Kde[0]))
    r = stationary_sway_system(at, ch.noise_b, ch.output_c, full_check=True)
    assert float(r.measures.values["rms"]) == pytest.approx(least, rel=1e-9)
    assert float(dp.alpha_at_least_rms[0]) == pytest.approx(
        float(r.spectral_abscissa), rel=1e-6
    )
    # the fastest decay is no slower than any verified point of the map
    alpha = dp.spectral_abscissa.values[dp.status.values == 0]
    assert float(dp.fastest_decay_alpha[0]) <= alpha.min() + 1e-9
    (row,) = sway_rows(dp)
    assert row[0] == "fig4a" and row[1] == "coupled" and row[8] == least
    assert dp.attrs["model"] == "double-pendulum"
    assert json.loads(dp.attrs["reflex_gains"]) == {"coupled": COUPLED}
    assert dp.rms.attrs["units"] == "rad" and dp.rms.attrs["long_name"]


def test_paper_model_through_a_model_file_equals_the_scalar_map():
    """eq. 27 as a model file (config/models/eq27.yaml, P0): the system path
    gives the scalar path's map on the same window, the displacement measures
    within 1e-8; the rate measures within 1e-4 (the two engines' poles place
    the quadrature nodes differently: gaps of about 1e-5 here, of the order of
    both paths' error estimates)."""
    s = _settings(resolution=7, modes=14)
    scalar = sway_stats_dataset([SwayStatsPanel("a", "P0", (2.13, 0.69), 0.2, 0.1)], s)
    window = (
        float(scalar.Kpe[0, 0]),
        float(scalar.Kpe[0, -1]),
        float(scalar.Kde[0, 0]),
        float(scalar.Kde[0, -1]),
    )
    model = ModelSpec("file", "{}", str(EQ27), file_sha256(EQ27))
    system = combination_system(model, {}, 0.2, 0.1)
    got = system_panel_maps(system, study_channels(model, "theta"), s, window)
    assert np.array_equal(got["status"], scalar.status.values[0])
    assert (got["status"] == 0).sum() >= 10
    for name in ("rms", "mean_distance"):
        np.testing.assert_allclose(got[name], scalar[name].values[0], rtol=1e-8)
    # the rate measures: |iw H|^2 decays like w^-2, a slower quadrature
    ok = got["status"] == 0
    for name in ("velocity_rms", "mean_velocity"):
        gap = np.abs(got[name] - scalar[name].values[0])[ok]
        assert np.all(gap <= 1e-4 * scalar[name].values[0][ok])
    assert got["unassisted_rms"] == pytest.approx(
        float(scalar.unassisted_rms[0]), rel=1e-8
    )
    assert got["least"][2] == pytest.approx(float(scalar.least_rms[0]), rel=1e-8)


@pytest.mark.parametrize(
    ("model", "output"),
    [(DP, "cop"), (ModelSpec("file", "{}", str(EQ27)), "com")],
    ids=["double-pendulum cop", "file com"],
)
def test_an_output_the_model_does_not_define_is_refused(model, output):
    with pytest.raises(ValueError, match=r"^sway_stats\.output: .*defines theta"):
        study_channels(model, output)
