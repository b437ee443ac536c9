"""delaystab: stability of delayed-feedback balance models.

Galerkin projection (shifted Legendre basis, boundary conditions by Lagrange
multipliers) of linear neutral/retarded DDEs, exact characteristic roots, and the
stability charts and areas of Sharafi & Uchida (2023).

The layers, lowest first: :mod:`~delaystab.model` (the one linear-DDE
representation and the paper's models) and :mod:`~delaystab.store` (metadata
registry, files); :mod:`~delaystab.spectrum` (Galerkin, exact roots, root counts);
:mod:`~delaystab.geometry` (gain planes, exact stable sets, τ_e*);
:mod:`~delaystab.study` (the study's products) and :mod:`~delaystab.figures`;
:mod:`~delaystab.workflow` (the Snakemake side) and :mod:`~delaystab.bench`;
:mod:`~delaystab.cli` on top. ``make lint`` enforces that lower layers never
import upper ones.
"""

from . import _legacy
from ._version import __version__
from .model import (
    BodyConstants,
    LinearDDE,
    PendulumParameters,
    assisted_model,
    pendulum_pda,
    reflex_model,
)
from .spectrum import RightmostResult, galerkin_eigenvalues, rightmost

_legacy.install()

__all__ = [
    "BodyConstants",
    "LinearDDE",
    "PendulumParameters",
    "RightmostResult",
    "__version__",
    "assisted_model",
    "galerkin_eigenvalues",
    "pendulum_pda",
    "reflex_model",
    "rightmost",
]
