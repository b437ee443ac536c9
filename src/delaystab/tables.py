"""The paper's tables, computed."""

from __future__ import annotations

from .models import pendulum_pda
from .paper import TABLE1_KAB, TABLE1_MODES, TABLE1_SECTION_IIB, TABLE1_TAU
from .stability import rightmost

__all__ = ["table1"]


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
