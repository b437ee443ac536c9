"""Table I and the convergence data, as rows."""

from __future__ import annotations

from delaystab.model.models import reflex_model
from delaystab.model.paper import TABLE1_SECTION_IIB
from delaystab.study.tables import (
    CONVERGENCE_HEADER,
    TABLE1_HEADER,
    convergence_rows,
    table1_rows,
)


def test_table1_rows_beside_the_printed_values():
    rows = table1_rows()
    assert len(rows) == 12 and all(len(r) == len(TABLE1_HEADER) for r in rows)
    for kpb, kdb, modes, re, im, pre, pim in rows:
        printed = TABLE1_SECTION_IIB[(kpb, kdb)][(modes - 3) // 2]
        assert (pre, pim) == printed
        assert abs(re - pre) < 0.015 and abs(im - pim) < 0.015


def test_convergence_rows_fall_below_1e_8_from_ten_modes():
    rows = convergence_rows(reflex_model(2.13, 0.69, 0.2), [4, 10, 14])
    assert [r[0] for r in rows] == [4, 10, 14]
    assert len(CONVERGENCE_HEADER) == 2
    assert float(rows[0][1]) > 1e-4 and float(rows[1][1]) < 1e-8
