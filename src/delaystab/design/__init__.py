"""Exoskeleton design: optimal gains, delay margins and gain margins, verified.

* :mod:`.structure`: Δ affine in the exoskeleton gains (:math:`G`, Δ⁽ⁿ⁾);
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

from .margins import margins
from .optimum import optimal_gains
from .results import Interval, Margins, Optimum, TolerantGains, Verification
from .tolerant import most_tolerant_gains

__all__ = [
    "Interval",
    "Margins",
    "Optimum",
    "TolerantGains",
    "Verification",
    "margins",
    "most_tolerant_gains",
    "optimal_gains",
]
