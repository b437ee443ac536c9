"""Model files: the issue's example reads as eq. 27; every defect named once."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from delaystab.model.bodies import build_model
from delaystab.model.modelfile import parse_model, read_model_file

EXAMPLE = """\
# eq. 27 with P0 = (2.13, 0.69), tau_b = 0.2 s, tau_e = 0.1 s; x = (theta, omega)
A0: [[0, 1], [9.81, 0]]              # n x n
E: [[1, 0], [0, 1]]                  # optional, default identity
delays:  [{tau: 0.2, A: [[0, 0], [-11.13280, -3.60640]]}]   # -313.6 (Kpb, Kdb) / J
neutral: []
plane:   {tau: 0.1, b: [0, 0.0166667], c1: [1, 0], c2: [0, 1]}
noise:   {b: [0, 0.0166667]}
output:  {c: [1, 0]}
"""

LAMS = np.array([1 + 2j, -0.3 + 5j, 0.5j, 2.0])


def write(tmp_path, text: str):
    path = tmp_path / "model.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def test_the_example_is_eq27_at_p0(tmp_path):
    m = read_model_file(write(tmp_path, EXAMPLE))
    paper = build_model("paper", tau_e=0.1, gains=(150.0, 40.0))
    sys = m.system.with_gains(150.0, 40.0)
    # the file rounds 313.6/60 * (2.13, 0.69) and 1/60 to 6 digits
    np.testing.assert_allclose(sys.det(LAMS), paper.det(LAMS), rtol=1e-5)
    np.testing.assert_array_equal(m.output_c, [1.0, 0.0])
    np.testing.assert_array_equal(m.noise_b, [0.0, 0.0166667])


def test_defaults_identity_e_no_terms_first_state_output():
    m = parse_model({"A0": [[0, 1], [-1, 0]]})
    np.testing.assert_array_equal(m.system.E, np.eye(2))
    np.testing.assert_array_equal(m.output_c, [1.0, 0.0])
    assert m.noise_b is None and m.system.plane is None


def test_plane_as_gain_matrices(tmp_path):
    m = parse_model(
        {
            "A0": [[0, 1], [9.81, 0]],
            "plane": {"tau": 0.1, "K1": [[0, 0], [2, 0]], "K2": [[0, 0], [0, 2]]},
        }
    )
    K = m.system.with_gains(1.0, 3.0).plane_matrix()
    np.testing.assert_allclose(K, [[0, 0], [2, 6]], atol=1e-14)


def test_yaml_11_exponent_strings_are_numbers():
    m = parse_model({"A0": [["0", "1e0"], ["9.81", 0]]})
    assert m.system.A0[0, 1] == 1.0


BAD = [
    ("empty", "", "is empty"),
    ("not yaml", "A0: [[0, 1]", "not valid YAML"),
    ("unknown key", "A0: [[0]]\nB0: [[1]]\n", "B0: unknown key"),
    ("missing A0", "E: [[1]]\n", "A0: missing"),
    ("shape", "A0: [[0, 1], [9.81, 0]]\ndelays: [{tau: 0.2, A: [[1]]}]\n",
     "delays[0].A: shape (1, 1); must be (2, 2)"),
    ("non-finite", "A0: [[0, 1], [.nan, 0]]\n", "A0: must be finite"),
    ("a word", "A0: [[0, 1], [g, 0]]\n", "A0: got 'g'; must be numbers"),
    ("negative delay", "A0: [[0]]\ndelays: [{tau: -0.2, A: [[1]]}]\n",
     "delays[0].tau: got -0.2; must be > 0"),
    ("delay without matrix", "A0: [[0]]\ndelays: [{tau: 0.2}]\n",
     "delays[0].A: missing"),
    ("singular E", "A0: [[0, 1], [1, 0]]\nE: [[1, 2], [2, 4]]\n", "E: singular"),
    ("plane not rank one",
     "A0: [[0, 1], [1, 0]]\nplane: {tau: 0.1, K1: [[1, 0], [0, 0]], "
     "K2: [[0, 0], [0, 1]]}\n", "plane: not rank one"),
    ("plane vector shape", "A0: [[0, 1], [1, 0]]\nplane: {tau: 0.1, b: [0, 1], "
     "c1: [1, 0, 0], c2: [0, 1]}\n", "plane.c1: shape (3,); must be (2,)"),
    ("plane negative delay", "A0: [[0, 1], [1, 0]]\nplane: {tau: -1, b: [0, 1], "
     "c1: [1, 0], c2: [0, 1]}\n", "plane.tau: got -1; must be >= 0"),
    ("output shape", "A0: [[0, 1], [1, 0]]\noutput: {c: [1]}\n",
     "output.c: shape (1,); must be (2,)"),
    ("neutral bool", "A0: [[0]]\nneutral: [{tau: 0.1, B: [[true]]}]\n",
     "neutral[0].B: got True; must be numbers"),
]  # fmt: skip


@pytest.mark.parametrize(("what", "text", "named"), BAD, ids=[b[0] for b in BAD])
def test_a_bad_file_gets_one_message_naming_file_and_key(tmp_path, what, text, named):
    path = write(tmp_path, text)
    with pytest.raises(ValueError) as err:
        read_model_file(path)
    msg = str(err.value)
    assert msg.startswith(f"model file {str(path)!r}: "), msg
    assert named in msg, msg
    assert "\n" not in msg


def test_missing_file_is_named(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        read_model_file(tmp_path / "nope.yaml")
