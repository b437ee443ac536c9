"""Benchmarks: timings of the package's public functions, outside its numerics.

* :mod:`.timings`: the functions behind ``bench``, ``bench-area``, ``bench-sim``
  and ``bench-design`` (one dict of numbers each);
* :mod:`.models`, :mod:`.sway`: ``bench-models`` (the vector-model spectrum) and
  ``bench-sway`` (one sway map);
* :mod:`.report`: ``bench --markdown``, one table of the main figures, headed by
  the machine, version and commit (a line per function of
  :data:`~delaystab.bench.report.LINES`).

A layer beside :mod:`delaystab.workflow`: nothing below imports it.
"""

from .timings import (
    benchmark_area,
    benchmark_chart,
    benchmark_design,
    benchmark_simulation,
    benchmark_tau_e_max,
)

__all__ = [
    "benchmark_area",
    "benchmark_chart",
    "benchmark_design",
    "benchmark_simulation",
    "benchmark_tau_e_max",
]
