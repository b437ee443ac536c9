"""The linear model of a study: from the config's ``model`` section to a system.

A study runs on one model: the paper's eq. 27 (``paper``, its scalar path, the
default), a built-in model of :mod:`delaystab.model.bodies` with named parameters,
or a model file (:mod:`delaystab.model.modelfile`). A *combination* of the study
is a reflex gain set, a reflex delay :math:`\\tau_b` and a plane (exoskeleton)
delay :math:`\\tau_e`; :func:`combination_system` turns (model, gain set,
:math:`\\tau_b`, :math:`\\tau_e`) into the
:class:`~delaystab.model.system.DelaySystem`

.. math:: E x'(t) = A_0 x(t) + A_1 x(t - \\tau_b) + \\sum_j B_j x'(t - \\sigma_j)
          - b\\,(K_{pe} c_1 + K_{de} c_2)^\\mathsf{T} x(t - \\tau_e)

whose plane gains are the exoskeleton gains :math:`(K_{pe}, K_{de})`. Every job
of a model study builds its systems here.

Gain sets by model:

* ``paper``, ``activation``: two numbers :math:`(\\bar K_{pb}, \\bar K_{db})`
  (1/rad, s/rad), the parameters ``Kpb``, ``Kdb``;
* ``double-pendulum``: ``{K_P: 2x2, K_D: 2x2}`` (N·m/rad, N·m·s/rad; joint order
  ankle, hip);
* a model file: its reflex terms are its own; the study has one implicit gain set,
  named after the file's stem, and the :math:`\\tau_b` axis replaces the file's
  single delay (a file with several non-plane delays is refused).
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..geometry.axes import GainAxes, exoskeleton_scale
from ..model.bodies import build_model
from ..model.modelfile import read_model_file
from ..model.system import DelaySystem
from .modelspec import FILE_MODEL, ModelSpec, model_attrs, reflex_pair

__all__ = [
    "FILE_MODEL",
    "ModelSpec",
    "combination_system",
    "file_sha256",
    "model_attrs",
    "plane_axes",
    "reflex_pair",
]


def plane_axes() -> GainAxes:
    """The plane gains of every model as (K_pe, K_de), unscaled (the plane
    vectors of the built-in models carry the units)."""
    base = exoskeleton_scale()
    return GainAxes((1.0, 1.0), names=base.names, units=base.units)


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _file_system(model: ModelSpec, tau_b: float) -> DelaySystem:
    path = Path(model.file)
    if file_sha256(path) != model.file_sha256:
        raise ValueError(
            f"model.file {model.file!r}: changed since the run was planned; run "
            "the workflow again"
        )
    system = read_model_file(path).system
    if len(system.delays) != 1:
        raise ValueError(
            f"model.file {model.file!r}: has {len(system.delays)} non-plane delays; "
            "the tau_b axis replaces exactly one"
        )
    return DelaySystem(
        system.A0,
        (float(tau_b),),
        system.A,
        E=system.E,
        neutral=system.neutral,
        B=system.B,
        plane=system.plane,
    )


def combination_system(
    model: ModelSpec,
    reflex: Mapping[str, Any],
    tau_b: float,
    tau_e: float,
) -> DelaySystem:
    """The system of one combination, plane gains 0 (module doc).

    Parameters
    ----------
    model : ModelSpec
        The study's model.
    reflex : mapping
        The gain set as model parameters: ``{"Kpb", "Kdb"}`` (``paper``,
        ``activation``), ``{"K_P", "K_D"}`` (``double-pendulum``), ``{}`` (a
        file).
    tau_b, tau_e : float
        Reflex and plane delays (s).

    Returns
    -------
    DelaySystem
        One system with its gain plane :math:`(K_{pe}, K_{de})` at delay
        :math:`\\tau_e`.
    """
    if model.name == FILE_MODEL:
        if reflex:
            raise ValueError("reflex: a model file's reflex terms are its own")
        return _file_system(model, tau_b).with_plane_tau(float(tau_e))
    params = {**model.params, **dict(reflex), "tau_b": float(tau_b)}
    return build_model(model.name, params, tau_e=float(tau_e))
