"""delaystab: stability of delayed-feedback balance models.

Galerkin projection (shifted Legendre basis, boundary conditions by Lagrange
multipliers) of linear neutral/retarded DDEs, exact characteristic roots, and the
stability charts and areas of Sharafi & Uchida (2023).
"""

from importlib.metadata import PackageNotFoundError, version

from .dde import LinearDDE
from .models import (
    BodyConstants,
    PendulumParameters,
    assisted_model,
    pendulum_pda,
    reflex_model,
)
from .stability import RightmostResult, galerkin_eigenvalues, rightmost

try:
    __version__ = version("delaystab")
except PackageNotFoundError:  # pragma: no cover - running from a bare checkout
    __version__ = "0+unknown"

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
