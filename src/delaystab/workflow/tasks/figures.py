"""Task of the rules ``figure_*``: draw one figure in every format."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ...figures import draw_figure
from ..specs import FigureSpec, from_params

__all__ = ["run_figure"]


def run_figure(
    params: Mapping[str, Any], inputs: Mapping[str, Any], outputs: Sequence[str]
) -> None:
    """Rules ``figure_*``: draw one figure from its inputs in every format."""
    spec = from_params(FigureSpec, params)
    draw_figure(spec.name, list(outputs), spec.dpi, **dict(inputs), **spec.options)
