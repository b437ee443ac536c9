"""The nonlinear model of eqs. 17–22 in the time domain: sway, recovery, basins.

* :mod:`.model`: the model (eqs. 17–22 with an exoskeleton) and a batch of gains;
* :mod:`.steps`: the step grid and the Hermite interpolation of the history;
* :mod:`.simulate`: the batched fixed-step integrator;
* :mod:`.linear`: the same integrator for any retarded linear
  :class:`~delaystab.model.system.DelaySystem`, and the held lean of each model;
* :mod:`.recovery`: outcomes of a trajectory (recovers, falls, bounded) and
  limit cycles;
* :mod:`.basin`: the recovery basin (largest recovering lean), vectorized over
  gain points.

Built on :mod:`delaystab.model` (constants, eq. 27); knows no files or workflows.
"""

from .basin import BASIN_STATUS, BasinResult, recovery_basin, scan_leans
from .linear import simulate_linear
from .model import GRAVITY_MODELS, VELOCITY_MODELS, Gains, NonlinearModel
from .recovery import OUTCOMES, Criteria, LimitCycle, classify, limit_cycle
from .simulate import Simulation, simulate
from .steps import commensurate_step

__all__ = [
    "BASIN_STATUS",
    "GRAVITY_MODELS",
    "OUTCOMES",
    "VELOCITY_MODELS",
    "BasinResult",
    "Criteria",
    "Gains",
    "LimitCycle",
    "NonlinearModel",
    "Simulation",
    "classify",
    "commensurate_step",
    "limit_cycle",
    "recovery_basin",
    "scan_leans",
    "simulate",
    "simulate_linear",
]
