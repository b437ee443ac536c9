"""Exoskeleton design: optimal gains, delay margins and gain margins, verified.

* :mod:`.structure`: Δ affine in the exoskeleton gains (:math:`G`, Δ⁽ⁿ⁾), for
  eq. 27 and for any vector system with a PD gain plane (the ``*_system`` entry
  points);
* :mod:`.multiple`: gain points where several roots are rightmost, solved exactly;
* :mod:`.valley`: following a tie of two root branches to its end;
* :mod:`.optimum`: the gains of smallest spectral abscissa (fastest decay);
* :mod:`.margins`: τ_e, τ_b and gain margins from crossing frequencies;
* :mod:`.tolerant`: the witness of τ_e* (most delay-tolerant gains);
* :mod:`.verify`: the verified α and the argument-principle certificate;
* :mod:`.results`: the frozen results.

Built on :mod:`delaystab.geometry` and :mod:`delaystab.spectrum`; reads and writes
no files.
"""

from .margins import margins, margins_system
from .optimum import optimal_gains, optimal_gains_system
from .results import Interval, Margins, Optimum, TolerantGains, Verification
from .tolerant import most_tolerant_gains

__all__ = [
    "Interval",
    "Margins",
    "Optimum",
    "TolerantGains",
    "Verification",
    "margins",
    "margins_system",
    "most_tolerant_gains",
    "optimal_gains",
    "optimal_gains_system",
]
