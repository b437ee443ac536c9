"""Numbers printed in Sharafi & Uchida (2023), kept as reference data.

These are the paper's own values, used by the ``table1`` command to print the
comparison and by the tests as the independent reference they are.
"""

from __future__ import annotations

#: Reflex activation gains (K̄pb, K̄db) of the points marked in Fig. 3(b).
REFLEX_POINTS: dict[str, tuple[float, float]] = {
    "P0": (2.13, 0.69),
    "P1": (1.8, 1.0),
    "P2": (3.5, 1.6),
    "P3": (3.5, 0.4),
}

#: Table I: pendulum delay (s), acceleration gain (N·m·s²/rad), modes, and the
#: "Section II-B" rightmost eigenvalues (real, |imag|) per (K_pb, K_db) in N·m units.
TABLE1_TAU = 0.2
TABLE1_KAB = 54.0
TABLE1_MODES: tuple[int, ...] = (3, 5, 7, 9)
TABLE1_SECTION_IIB: dict[tuple[float, float], tuple[tuple[float, float], ...]] = {
    (1764.0, 600.0): ((-1.42, 11.49), (0.72, 11.17), (0.69, 11.21), (0.69, 11.21)),
    (2940.0, 600.0): ((-1.22, 9.09), (0.68, 9.98), (0.64, 10.00), (0.64, 10.00)),
    (3528.0, 600.0): ((-0.03, 8.62), (1.04, 9.32), (1.02, 9.33), (1.02, 9.33)),
}

#: Delay ranges of the Fig. 7 study (s).
TAU_B_RANGE = (0.075, 0.256)
TAU_E_RANGE = (0.055, 0.124)
