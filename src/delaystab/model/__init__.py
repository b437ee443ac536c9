"""The models: one linear delay-equation representation and the paper's instances.

:class:`LinearDDE` is the representation every other layer works on; the
constructors of :mod:`~delaystab.model.models` build the paper's pendulum (Sec.
II-A), reflex (eq. 23) and exoskeleton-assisted (eq. 27) models from physical
parameters, and :mod:`~delaystab.model.paper` holds the numbers the paper prints.
Nothing here computes a spectrum.
"""

from .dde import LinearDDE
from .models import (
    BodyConstants,
    PendulumParameters,
    assisted_model,
    pendulum_pda,
    reflex_model,
)

__all__ = [
    "BodyConstants",
    "LinearDDE",
    "PendulumParameters",
    "assisted_model",
    "pendulum_pda",
    "reflex_model",
]
