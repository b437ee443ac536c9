"""The right-hand side of the nonlinear model, evaluated in place on a batch.

The integrator calls it four times per step on thousands of trajectories, so it
works on preallocated buffers; :meth:`NonlinearModel.acceleration
<delaystab.timedomain.model.NonlinearModel.acceleration>` is the readable form it
must equal (tested).
"""

from __future__ import annotations

import numpy as np

from .model import DORSI_FIT, PLANTAR_FIT, VELOCITY_SLOPE, NonlinearModel

__all__ = ["RightHandSide"]


class RightHandSide:
    """The acceleration of the nonlinear model on a batch, in place.

    .. math:: \\dot\\omega = E\\,G(\\theta) - u\\,\\tilde M(\\theta, \\omega)
              - \\tilde T_e,

    :math:`E = mg\\ell/J`, :math:`G(\\theta) = \\theta` or :math:`\\sin\\theta`,
    :math:`\\tilde M` the muscle bracket of eq. 19 over :math:`J`, and
    :math:`\\tilde T_e = T_e/J`. With the velocity factors of eq. 22 the bracket is
    :math:`p(\\theta) + \\omega\\,q(\\theta)` with the quadratics
    :math:`p = T_\\theta^P - T_\\theta^D` and :math:`q = 0.095\\,(T_\\theta^P +
    T_\\theta^D)`; eq. 21 goes through :meth:`NonlinearModel.bracket`; the linear
    flag makes it the constant torque scale.

    Parameters
    ----------
    model : NonlinearModel
    size : int
        Batch size of the buffers (:meth:`resize` changes it).
    """

    def __init__(self, model: NonlinearModel, size: int) -> None:
        J = model.constants.inertia
        self.model = model
        self.inv_J = 1.0 / J
        self.E = model.mgl / J
        self.sin = model.gravity == "sin"
        self.generic = model.velocity_model != "linear" and not model.linear
        if model.linear:
            self.p = (0.0, 0.0, model.constants.torque_scale / J)
            self.q = (0.0, 0.0, 0.0)
        else:
            pairs = tuple(zip(PLANTAR_FIT, DORSI_FIT, strict=True))
            self.p = tuple((a - d) / J for a, d in pairs)
            self.q = tuple(VELOCITY_SLOPE * (a + d) / J for a, d in pairs)
        self.resize(size)

    def resize(self, size: int) -> None:
        self.t1, self.t2 = np.empty((2, size))

    def __call__(self, th, om, u, te, out) -> np.ndarray:
        """``out`` = ω̇ (rad/s²) at state (``th``, ``om``), activation ``u`` and
        :math:`T_e/J` ``te``."""
        t1, t2 = self.t1, self.t2
        if self.generic:
            np.multiply(self.model.bracket(th, om), self.inv_J, out=t1)
        else:
            p2, p1, p0 = self.p
            np.multiply(th, p2, out=t1)
            t1 += p1
            t1 *= th
            t1 += p0
            if not self.model.linear:
                q2, q1, q0 = self.q
                np.multiply(th, q2, out=t2)
                t2 += q1
                t2 *= th
                t2 += q0
                t2 *= om
                t1 += t2
        t1 *= u
        if self.sin:
            np.sin(th, out=out)
            out *= self.E
        else:
            np.multiply(th, self.E, out=out)
        out -= t1
        out -= te
        return out
