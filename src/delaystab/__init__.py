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

from typing import Any

from ._version import __version__

#: Top-level name -> the subpackage that holds it; imported on first use, so that
#: ``import delaystab.figures`` (or a figure job) does not load the numerics.
_EXPORTS = {
    "BodyConstants": "model",
    "LinearDDE": "model",
    "PendulumParameters": "model",
    "assisted_model": "model",
    "pendulum_pda": "model",
    "reflex_model": "model",
    "RightmostResult": "spectrum",
    "galerkin_eigenvalues": "spectrum",
    "rightmost": "spectrum",
}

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


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})
