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
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..model.bodies import build_model
from ..model.modelfile import read_model_file
from ..model.system import DelaySystem

__all__ = [
    "FILE_MODEL",
    "ModelSpec",
    "combination_system",
    "file_sha256",
    "model_attrs",
    "reflex_pair",
]

#: ``ModelSpec.name`` of a model read from a file.
FILE_MODEL = "file"


@dataclass(frozen=True)
class ModelSpec:
    """The model of a study, as plain data (a job spec field).

    Attributes
    ----------
    name : str
        ``paper``, ``activation``, ``double-pendulum`` or ``file``.
    parameters : str
        The named parameters given (JSON, keys sorted); ``"{}"`` for a file.
    file : str
        The model file's path as given (relative to the working directory);
        ``""`` for a built-in model.
    file_sha256 : str
        SHA-256 of the file's bytes when the run was planned (``""`` without a
        file); a job refuses a file that changed since.
    """

    name: str
    parameters: str = "{}"
    file: str = ""
    file_sha256: str = ""

    @property
    def params(self) -> dict[str, Any]:
        """The named parameters as a dict."""
        return json.loads(self.parameters)


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def reflex_pair(reflex: Mapping[str, Any]) -> tuple[float, float]:
    """(K̄pb, K̄db) of a gain set, NaN for a gain set without them (the double
    pendulum's matrices, a model file's own terms)."""
    if "Kpb" in reflex:
        return float(reflex["Kpb"]), float(reflex["Kdb"])
    return math.nan, math.nan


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


def model_attrs(model: ModelSpec, reflex: Mapping[str, Any] | None = None) -> dict:
    """Provenance attributes naming the model (and the gain set, if given):
    ``model``, ``model_parameters`` (JSON), ``model_file`` and
    ``model_file_sha256`` (files only), ``reflex_gains`` (JSON)."""
    out: dict[str, Any] = {"model": model.name}
    if model.name == FILE_MODEL:
        out["model_file"] = model.file
        out["model_file_sha256"] = model.file_sha256
    else:
        out["model_parameters"] = model.parameters
    if reflex is not None:
        out["reflex_gains"] = json.dumps(
            {k: np.asarray(v).tolist() for k, v in dict(reflex).items()},
            sort_keys=True,
        )
    return out
