"""The model of a study as plain data: what a job spec records about it.

Light on purpose (no numerics, no geometry): every job's spec module imports it,
also the jobs that only draw figures. :mod:`delaystab.study.models` builds the
systems from it.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["FILE_MODEL", "ModelSpec", "model_attrs", "reflex_pair"]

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


def reflex_pair(reflex: Mapping[str, Any]) -> tuple[float, float]:
    """(K̄pb, K̄db) of a gain set, NaN for a gain set without them (the double
    pendulum's matrices, a model file's own terms)."""
    if "Kpb" in reflex:
        return float(reflex["Kpb"]), float(reflex["Kdb"])
    return math.nan, math.nan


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
