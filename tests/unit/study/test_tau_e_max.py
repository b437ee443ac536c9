"""tau_e* against tau_b as a dataset and table rows."""

from __future__ import annotations

import numpy as np

from delaystab.geometry.tau_e_max import tau_e_max
from delaystab.model.models import BodyConstants, assisted_model
from delaystab.spectrum.rootcount import count_roots_right_of
from delaystab.study.tau_e_max import (
    TAU_E_MAX_HEADER,
    tau_e_max_dataset,
    tau_e_max_rows,
)


def test_dataset_and_rows_hold_the_package_result():
    seen = []
    ds = tau_e_max_dataset(
        "P2",
        (3.5, 1.6),
        [0.2],
        scan_points=40,
        constants=BodyConstants(),
        log=lambda tb, r: seen.append((tb, r)),
    )
    ref = tau_e_max(3.5, 1.6, 0.2, scan_points=40)
    assert float(ds.tau_e_max[0]) == ref.tau_e_max
    assert int(ds.unbounded[0]) == 0
    assert ds.intervals.values[0].startswith("0.000000-0.0718")
    assert seen[0][0] == 0.2 and seen[0][1].tau_e_max == ref.tau_e_max
    (row,) = tau_e_max_rows(ds)
    assert len(row) == len(TAU_E_MAX_HEADER)
    assert row[0] == "P2" and float(row[4]) == ref.tau_e_max
    # the certificate and the witness travel with the numbers: the witness gains
    # are stable just below tau_e* (an independent root count says so)
    assert int(ds.certified[0]) == 1 and row[-1] == 1
    kpe, kde = float(ds.witness_Kpe[0]), float(ds.witness_Kde[0])
    assert (kpe, kde) == ref.witness and kpe >= 0 and kde >= 0
    below = assisted_model(3.5, 1.6, 0.2, kpe, kde, ref.tau_e_max - 1e-6)
    assert count_roots_right_of(below) == 0
    assert ds.witness_Kpe.attrs["units"] == "N m rad-1"


def test_unbounded_rows_have_an_empty_tau_e_max():
    ds = tau_e_max_dataset(
        "P0", (2.13, 0.69), [0.2], scan_points=12, constants=BodyConstants()
    )
    assert np.isnan(float(ds.tau_e_max[0])) and int(ds.unbounded[0]) == 1
    (row,) = tau_e_max_rows(ds)
    assert row[4] == "" and row[5] == 1
