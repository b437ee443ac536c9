import numpy as np
import pytest

from delaystab.model.dde import LinearDDE


def test_batch_broadcasting_and_indexing():
    dde = LinearDDE(1.0, 0.0, (0.1, 0.2), P=np.ones((3, 4, 2)), D=[0.5, 0.25])
    assert dde.shape == (3, 4)
    assert dde.D.shape == (3, 4, 2)
    assert dde[1, 2].shape == ()
    assert dde.ravel().shape == (12,)
    assert dde.reshape(4, 3).P.shape == (4, 3, 2)
    np.testing.assert_array_equal(dde[0].D[..., 1], 0.25)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"delays": ()}, "at least one delay"),
        ({"delays": (-0.1,)}, "positive"),
        ({"delays": (0.1, 0.1)}, "distinct"),
        ({"delays": (0.1,), "P": [np.nan]}, "finite"),
        ({"delays": (0.1,), "P": [1.0, 2.0]}, "trailing axis"),
    ],
)
def test_invalid_equations_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LinearDDE(1.0, 0.0, **kwargs)


def test_essential_abscissa_single_and_multiple_neutral_terms():
    one = LinearDDE(0.0, 0.0, (0.2,), A=[0.9])
    assert one.essential_abscissa() == pytest.approx(np.log(0.9) / 0.2)
    retarded = LinearDDE(0.0, 0.0, (0.2,), P=[1.0])
    assert retarded.essential_abscissa() == -np.inf
    two = LinearDDE(0.0, 0.0, (0.1, 0.3), A=[0.5, 0.4])
    c = float(two.essential_abscissa())
    # sum |A_k| e^{-c tau_k} = 1 defines the bound
    assert 0.5 * np.exp(-0.1 * c) + 0.4 * np.exp(-0.3 * c) == pytest.approx(1.0)
    # and no root of the difference equation lies to its right: scan a vertical line
    w = np.linspace(-200, 200, 20001)
    lam = c + 1e-6 + 1j * w
    assert np.min(np.abs(1 + 0.5 * np.exp(-0.1 * lam) + 0.4 * np.exp(-0.3 * lam))) > 0


def test_with_term_replaces_one_terms_gains_and_broadcasts():
    base = LinearDDE(2.0, -0.5, (0.1, 0.3), P=[1.0, 2.0], D=[3.0, 4.0], A=[0.1, 0.2])
    x = np.array([[5.0, 6.0, 7.0]])
    y = np.array([[8.0], [9.0]])
    out = base.with_term(1, x, y)
    assert out.shape == (2, 3)
    for i in range(2):
        for j in range(3):
            one = out[i, j]
            assert list(one.P) == [1.0, x[0, j]]
            assert list(one.D) == [3.0, y[i, 0]]
            assert list(one.A) == [0.1, 0.2]
            assert float(one.c0) == 2.0 and float(one.c1) == -0.5
    # the original is untouched
    assert list(base.P) == [1.0, 2.0]


@pytest.mark.parametrize(
    ("term", "error"),
    [(2, ValueError), (-1, ValueError), (True, TypeError), (0.5, TypeError)],
)
def test_with_term_rejects_a_term_that_does_not_exist(term, error):
    base = LinearDDE(0.0, 0.0, (0.1, 0.3))
    with pytest.raises(error, match="term"):
        base.with_term(term, 1.0, 1.0)
    with pytest.raises(ValueError, match="finite"):
        base.with_term(0, np.nan, 1.0)
