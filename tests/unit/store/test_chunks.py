"""The chunk layout is extended additively: the design datasets are extra."""

import h5py
import numpy as np

from delaystab.store.chunks import ARRAYS, DESIGN, SCALARS, read_chunk, write_chunk


def _fields(n=2, with_design=False):
    f = {name: np.arange(n, dtype=float) for name in SCALARS}
    f.update({name: np.ones((n, 3)) for name in ARRAYS})
    f["spectral_abscissa"] = np.ones((n, 3, 3))
    if with_design:
        f.update({name: np.full(n, 0.5) for name in DESIGN})
        f["kind"] = np.array(["triple real root", "real root + complex pair"])
    return f


def test_design_fields_are_added_and_read_back(tmp_path):
    lines = {"boundary": [np.zeros((2, 2))] * 2, "outline": [np.zeros((2, 2))] * 2}
    old, new = tmp_path / "old.h5", tmp_path / "new.h5"
    write_chunk(old, _fields(), lines, {"gains": "P0"})
    write_chunk(new, _fields(with_design=True), lines, {"gains": "P0"})
    with h5py.File(old) as a, h5py.File(new) as b:
        assert set(b) - set(a) == set(DESIGN)
        for name in a:
            if isinstance(a[name], h5py.Dataset):
                assert a[name][()].tobytes() == b[name][()].tobytes(), name
        assert b["alpha_opt"].attrs["units"] == "s-1"
    back = read_chunk(new)
    assert list(back["kind"]) == ["triple real root", "real root + complex pair"]
    assert "kind" not in read_chunk(old)
