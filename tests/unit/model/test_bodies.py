"""Built-in models: their determinants against closed forms, their parameters."""

from __future__ import annotations

import numpy as np
import pytest

from delaystab.model import assisted_model
from delaystab.model.bodies import (
    MODELS,
    build_model,
    double_pendulum_matrices,
    model_parameters,
    segments_from_body,
)
from delaystab.spectrum.characteristic import characteristic

LAMS = np.array([1 + 2j, -0.3 + 5j, 0.5j, 2.0, -4 + 0.1j, 0.2 + 30j])
S, J, EG = 313.6, 60.0, 9.81  # torque scale N m, inertia kg m^2, m g l / J (1/s^2)
KPB, KDB, TB, TE, KPE, KDE = 2.13, 0.69, 0.2, 0.1, 150.0, 40.0


def eq27(lam, inertia=J):
    e = 60 * 9.81 / inertia
    return (
        lam**2
        - e
        + S / inertia * (KPB + KDB * lam) * np.exp(-lam * TB)
        + (KPE + KDE * lam) / inertia * np.exp(-lam * TE)
    )


def test_paper_is_eq27_and_minus_todays_characteristic_function():
    sys = build_model("paper", tau_e=TE, gains=(KPE, KDE))
    np.testing.assert_allclose(sys.det(LAMS), eq27(LAMS), rtol=1e-13)
    dde = assisted_model(KPB, KDB, TB, KPE, KDE, TE)
    np.testing.assert_allclose(sys.det(LAMS), -characteristic(dde, LAMS), rtol=1e-13)


def test_paper_exoskeleton_inertia_adds_to_J():
    sys = build_model("paper", {"J_exo": 2.5}, tau_e=TE, gains=(KPE, KDE))
    np.testing.assert_allclose(sys.det(LAMS), eq27(LAMS, J + 2.5), rtol=1e-13)


def test_paper_torque_lag_closed_form():
    td = 0.03
    sys = build_model("paper", {"tau_d": td}, tau_e=TE, gains=(KPE, KDE))
    assert sys.n == 3
    reflex = LAMS**2 - EG + S / J * (KPB + KDB * LAMS) * np.exp(-LAMS * TB)
    want = (LAMS + 1 / td) * reflex + (KPE + KDE * LAMS) / (J * td) * np.exp(-LAMS * TE)
    np.testing.assert_allclose(sys.det(LAMS), want, rtol=1e-12)


def test_activation_closed_form_and_zero_lag_is_eq27():
    ta = 0.04
    sys = build_model("activation", {"tau_a": ta}, tau_e=TE, gains=(KPE, KDE))
    # (J l^2 - mgl)(1 + ta l) + S(..)e + (1 + ta l)(Kpe + Kde l)e, over J ta
    want = (
        (J * LAMS**2 - 60 * 9.81) * (1 + ta * LAMS)
        + S * (KPB + KDB * LAMS) * np.exp(-LAMS * TB)
        + (1 + ta * LAMS) * (KPE + KDE * LAMS) * np.exp(-LAMS * TE)
    ) / (J * ta)
    np.testing.assert_allclose(sys.det(LAMS), want, rtol=1e-12)
    zero = build_model("activation", {"tau_a": 0.0}, tau_e=TE, gains=(KPE, KDE))
    np.testing.assert_allclose(zero.det(LAMS), eq27(LAMS), rtol=1e-13)


def test_winter_segments_by_hand():
    s = segments_from_body(60.0, 1.75)
    H = 1.75
    Ls, Lt, Lh = 0.246 * H, 0.245 * H, 0.288 * H
    assert s["m1"] == pytest.approx(2 * (0.1 + 0.0465) * 60)
    assert s["m2"] == pytest.approx(0.678 * 60)
    assert s["L1"] == pytest.approx(0.491 * H)
    assert s["c2"] == pytest.approx(0.626 * Lh)
    hs, ht = 0.567 * Ls, Ls + 0.567 * Lt
    c1 = (0.093 * hs + 0.2 * ht) / 0.293
    assert s["c1"] == pytest.approx(c1)
    shanks = 0.093 * 60 * ((0.302 * Ls) ** 2 + (hs - c1) ** 2)
    thighs = 0.2 * 60 * ((0.323 * Lt) ** 2 + (ht - c1) ** 2)
    assert s["I1"] == pytest.approx(shanks + thighs)
    assert s["I2"] == pytest.approx(0.678 * 60 * (0.496 * Lh) ** 2)


def test_double_pendulum_det_against_the_second_order_form():
    KP = np.array([[834.4, 154.3], [160.0, 137.8]])
    KD = np.array([[200.0, 30.0], [30.0, 20.0]])
    sys = build_model(
        "double-pendulum",
        {"K_P": KP, "K_D": KD, "tau_b": TB},
        tau_e=TE,
        gains=(KPE, KDE),
    )
    M, G, C = double_pendulum_matrices(segments_from_body(60.0, 1.75))
    # M l^2 - G + C^T (K_P + l K_D) C e^{-l tau_b} + (Kpe + Kde l) C^T e1 e1^T C e
    e1 = np.array([1.0, 0.0])
    for lam in LAMS:
        Q = (
            M * lam**2
            - G
            + C.T @ (KP + lam * KD) @ C * np.exp(-lam * TB)
            + (KPE + KDE * lam) * np.outer(C.T @ e1, e1 @ C) * np.exp(-lam * TE)
        )
        assert sys.det(lam) * np.linalg.det(M) == pytest.approx(np.linalg.det(Q))


def test_double_pendulum_segments_given_directly_override_the_table():
    seg = {"m1": 20.0, "c1": 0.5, "I1": 1.2, "L1": 0.9, "m2": 40.0, "c2": 0.3}
    sys = build_model("double-pendulum", seg)
    ref = build_model("double-pendulum", {**seg, "I2": 2.5421745704140792})
    M, G, _ = double_pendulum_matrices({**seg, "I2": 2.5421745704140792})
    np.testing.assert_allclose(sys.A0[2:, :2], np.linalg.solve(M, G), rtol=1e-13)
    np.testing.assert_allclose(sys.A0, ref.A0, rtol=1e-12)


@pytest.mark.parametrize(
    ("name", "params", "named"),
    [
        ("activation", {"tau_a": -1}, "model parameter 'tau_a': got -1; must be >= 0"),
        ("paper", {"J_exo": float("nan")}, "model parameter 'J_exo': got nan; must be"),
        ("paper", {"tau_a": 0.1}, "model parameter 'tau_a': not a parameter of model"),
        ("double-pendulum", {"K_P": [1, 2]}, "model parameter 'K_P': got shape (2,)"),
        ("double-pendulum", {"height": 10}, "model parameter 'height': got 10; must"),
        ("double-pendulum", {"Kpb": 1}, "model parameter 'Kpb': not a parameter"),
        ("walker", {}, "model: got 'walker'; must be one of"),
    ],
)
def test_bad_parameters_name_the_parameter_and_range(name, params, named):
    with pytest.raises(ValueError) as err:
        build_model(name, params)
    assert named in str(err.value)


def test_every_parameter_has_a_unit_and_its_default_passes_its_range():
    for name, table in MODELS.items():
        params = model_parameters(name)
        assert set(params) == {p.name for p in table}
        for p in table:
            assert p.unit and p.doc


def test_gains_without_plane_delay_are_refused():
    with pytest.raises(ValueError, match="gains: exoskeleton gains given without"):
        build_model("paper", gains=(1.0, 0.0))


def test_double_pendulum_defaults_are_stable_at_tau_b_01_and_not_at_02():
    from delaystab.spectrum.system import count_roots_right_of

    # the argument principle on det Delta, independent of any discretization
    assert count_roots_right_of(build_model("double-pendulum")) == 0
    slow = build_model("double-pendulum", {"tau_b": 0.2})
    assert count_roots_right_of(slow) > 0
