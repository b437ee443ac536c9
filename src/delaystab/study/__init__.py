"""The products of the parameter study, computed: datasets and table rows.

* :mod:`.areamap`: one area-map combination (exact region, margin map, health) and
  a chunk of them; :mod:`.health`: the tolerances and their bit mask;
* :mod:`.aggregate`: all chunks into ``areas.nc`` and its tables;
* :mod:`.charts`: the stability charts of Figs. 2–5;
* :mod:`.boundaries`: a stable region as a CF dataset (the ``boundary`` command);
* :mod:`.tau_e_max`: τ_e* against τ_b;
* :mod:`.tables`: Table I and the convergence data.

Built on the numerics (:mod:`delaystab.geometry`, :mod:`delaystab.spectrum`) and
the file layer (:mod:`delaystab.store`); draws nothing and knows no workflow.
"""

import warnings

__all__: list[str] = []

_MOVED = {"open_margin_map", "open_boundary"}


def __getattr__(name: str):
    # ``delaystab.study.open_margin_map`` was the documented reader until 0.1.
    if name in _MOVED:
        warnings.warn(
            f"delaystab.study.{name} moved to delaystab.store.{name}; "
            "the old name will be removed",
            DeprecationWarning,
            stacklevel=2,
        )
        from ..store import readers

        return getattr(readers, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
