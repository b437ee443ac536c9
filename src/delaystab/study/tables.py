"""The paper's tables, computed: Table I and the convergence data of Fig. 3(a)."""

from __future__ import annotations

from collections.abc import Sequence

from ..model.dde import LinearDDE
from ..model.models import pendulum_pda
from ..model.paper import TABLE1_KAB, TABLE1_MODES, TABLE1_SECTION_IIB, TABLE1_TAU
from ..spectrum.convergence import galerkin_error
from ..spectrum.rightmost import rightmost

__all__ = [
    "CONVERGENCE_HEADER",
    "TABLE1_HEADER",
    "convergence_rows",
    "table1",
    "table1_rows",
]


def table1() -> list[dict[str, float]]:
    """Table I: rightmost Galerkin eigenvalue of the PDA pendulum.

    For each printed gain pair and N = 3, 5, 7, 9: the rightmost eigenvalue of the
    Galerkin matrix of eq. 16 (not polished: the point of Table I is the scheme's
    own value at low N), beside the paper's "Section II-B" value.

    Returns
    -------
    list of dict
        Keys ``Kpb``, ``Kdb``, ``modes``, ``real``, ``imag`` (|Im|), ``paper_real``,
        ``paper_imag``.
    """
    rows = []
    for (kpb, kdb), printed in TABLE1_SECTION_IIB.items():
        dde = pendulum_pda(kpb, kdb, TABLE1_KAB, TABLE1_TAU)
        for n, (pre, pim) in zip(TABLE1_MODES, printed, strict=True):
            lam = complex(rightmost(dde, n, polish=False).root)
            rows.append(
                {
                    "Kpb": kpb,
                    "Kdb": kdb,
                    "modes": n,
                    "real": lam.real,
                    "imag": abs(lam.imag),
                    "paper_real": pre,
                    "paper_imag": pim,
                }
            )
    return rows


#: Header of ``results/tables/table1.csv``.
TABLE1_HEADER = (
    "Kpb_Nm_per_rad",
    "Kdb_Nms_per_rad",
    "modes",
    "real_per_s",
    "imag_rad_per_s",
    "paper_real_per_s",
    "paper_imag_rad_per_s",
)
_TABLE1_KEYS = ("Kpb", "Kdb", "modes", "real", "imag", "paper_real", "paper_imag")


def table1_rows() -> list[list[float]]:
    """:func:`table1` as rows of :data:`TABLE1_HEADER`."""
    return [[r[k] for k in _TABLE1_KEYS] for r in table1()]


#: Header of ``results/tables/convergence.csv``.
CONVERGENCE_HEADER = ("modes", "abs_D_lambda_N")


def convergence_rows(dde: LinearDDE, modes: Sequence[int]) -> list[list]:
    """Fig. 3(a): |Δ(λ_N)| of the rightmost Galerkin eigenvalue for each N."""
    err = galerkin_error(dde, modes)
    return [[n, repr(float(e))] for n, e in zip(modes, err, strict=True)]
