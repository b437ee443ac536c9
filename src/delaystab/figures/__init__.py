"""The figures: drawn from computed files only (charts, chunk files, tables).

Every maker returns a :class:`matplotlib.figure.Figure`; :func:`draw_figure` makes
one by name and saves it in every format asked. Nothing here computes a root or a
region: figures read what the workflow wrote.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from matplotlib.figure import Figure

from . import charts, design, studies, sway_stats, timedomain
from .common import save

__all__ = ["MAKERS", "draw_figure"]

#: Figure name -> maker; the maker's keyword arguments are the figure's inputs and
#: settings (see the workflow's figure table).
MAKERS: dict[str, Callable[..., Figure]] = {
    "fig2": charts.fig2,
    "fig3": charts.fig3,
    "fig4": charts.panels,
    "fig5": charts.panels,
    "fig6": studies.fig6,
    "fig7": studies.fig7,
    "tau_e_max": studies.tau_e_max,
    "sway4": timedomain.sway,
    "sway5": timedomain.sway,
    "recovery": timedomain.recovery,
    "design": design.design,
    "design_margin": design.design_margin,
    "sway_stats": sway_stats.sway_stats,
}


def draw_figure(name: str, outputs: Sequence[str], dpi: int, **kwargs: Any) -> None:
    """Make figure ``name`` from ``kwargs`` and save it to every output path."""
    try:
        maker = MAKERS[name]
    except KeyError:
        raise ValueError(
            f"unknown figure {name!r}; known: {', '.join(MAKERS)}"
        ) from None
    save(maker(**kwargs), outputs, dpi)
