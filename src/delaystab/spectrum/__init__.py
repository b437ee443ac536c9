"""Spectra of a :class:`~delaystab.model.LinearDDE`: from Galerkin to exact roots.

* :mod:`.galerkin`: the Galerkin matrix :math:`L` of eq. 16 and its eigenvalues;
* :mod:`.reduced`: the same spectrum from :math:`(N+1)`-matrices (the fast engine);
* :mod:`.characteristic`: the exact characteristic function and Newton's method;
* :mod:`.rootcount`: the argument-principle count of roots right of a line;
* :mod:`.roots`, :mod:`.rightmost`: the rightmost root, verified and flagged;
* :mod:`.convergence`: the Galerkin error against N (Fig. 3a).

Nothing here knows about gain planes, files or workflows.
"""

from .characteristic import characteristic, characteristic_derivative, newton_polish
from .galerkin import DEFAULT_MODES, galerkin_eigenvalues, galerkin_operator
from .rightmost import METHODS, missed_roots, rightmost, rightmost_loop
from .rootcount import count_roots_right_of
from .roots import RightmostResult

__all__ = [
    "DEFAULT_MODES",
    "METHODS",
    "RightmostResult",
    "characteristic",
    "characteristic_derivative",
    "count_roots_right_of",
    "galerkin_eigenvalues",
    "galerkin_operator",
    "missed_roots",
    "newton_polish",
    "rightmost",
    "rightmost_loop",
]
