"""Which sway outputs a study's model defines (light: no numerics).

``theta`` is every model's output :math:`c_y^\\mathsf{T}x` (the ankle angle of
the built-in models, ``output.c`` of a model file). ``com`` (centre of mass) is
defined for ``paper``, ``activation`` and ``double-pendulum``; ``cop`` (centre of
pressure, :math:`\\ell\\theta - (J/(mg))\\ddot\\theta`) for the single-segment
bodies ``paper`` and ``activation`` only (the double pendulum's needs both
segments' accelerations). A model file defines ``theta`` only.
"""

from __future__ import annotations

from .modelspec import FILE_MODEL, ModelSpec

__all__ = ["sway_outputs"]

#: Outputs by built-in model (a model file: ``theta`` only).
_OUTPUTS = {
    "paper": ("theta", "com", "cop"),
    "activation": ("theta", "com", "cop"),
    "double-pendulum": ("theta", "com"),
}


def sway_outputs(model: ModelSpec) -> tuple[str, ...]:
    """The ``sway_stats.output`` values the model defines (module doc)."""
    if model.name == FILE_MODEL:
        return ("theta",)
    return _OUTPUTS.get(model.name, ("theta",))
