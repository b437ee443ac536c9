"""Model files: a linear delay system written as YAML, numbers only.

.. code-block:: yaml

    # eq. 27 with P0 = (2.13, 0.69), tau_b = 0.2 s, tau_e = 0.1 s; x = (theta, omega)
    A0: [[0, 1], [9.81, 0]]              # n x n (required)
    E: [[1, 0], [0, 1]]                  # optional, default identity
    delays:  [{tau: 0.2, A: [[0, 0], [-11.13280, -3.60640]]}]
    neutral: []                          # optional, [{tau: 0.2, B: [[...]]}]
    plane:   {tau: 0.1, b: [0, 0.0166667], c1: [1, 0], c2: [0, 1]}   # optional
    noise:   {b: [0, 0.0166667]}         # optional (default plane.b)
    output:  {c: [1, 0]}                 # optional (default the first state)

The plane may instead be given by its two gain matrices, ``{tau, K1, K2}`` with
:math:`K_i = b c_i^\\mathsf{T}`; a pair that is not of this form (rank one) is
refused. Every defect gives one ``ValueError`` naming the file, the key and what is
wrong (unknown key, shape, non-number, non-finite value, non-positive delay,
singular E, plane not rank one); nothing is computed from a bad file.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from .system import DelaySystem, GainPlane

__all__ = ["ModelFile", "parse_model", "read_model_file"]

KEYS = ("A0", "E", "delays", "neutral", "plane", "noise", "output")


@dataclass(frozen=True, eq=False)
class ModelFile:
    """A model read from a file.

    Attributes
    ----------
    system : DelaySystem
        The system (one, batch shape ``()``); the plane gains are 0.
    noise_b : ndarray or None
        Noise input vector (default ``plane.b``; ``None`` without either).
    output_c : ndarray
        Output vector (default the first state).
    source : str
        Where it was read from.
    """

    system: DelaySystem
    noise_b: np.ndarray | None
    output_c: np.ndarray
    source: str


class _Defect(ValueError):
    pass


def _numbers(key: str, value: object) -> object:
    """``value`` with every leaf a number (a YAML 1.1 string such as ``1e3`` is
    read as the number it spells); a clear error naming ``key`` otherwise."""
    if isinstance(value, bool) or value is None:
        raise _Defect(f"{key}: got {value!r}; must be numbers")
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            raise _Defect(f"{key}: got {value!r}; must be numbers") from None
    if isinstance(value, list):
        return [_numbers(key, v) for v in value]
    raise _Defect(f"{key}: got {value!r}; must be numbers")


def _mapping(key: str, value: object, allowed: tuple[str, ...]) -> dict:
    if not isinstance(value, Mapping):
        raise _Defect(
            f"{key or 'the file'}: must be a mapping with keys {', '.join(allowed)}"
        )
    unknown = [k for k in value if k not in allowed]
    if unknown:
        name = f"{key}.{unknown[0]}" if key else str(unknown[0])
        raise _Defect(f"{name}: unknown key (allowed: {', '.join(allowed)})")
    return dict(value)


def _terms(key: str, value: object, matrix: str) -> tuple[list, list]:
    if value is None:
        return [], []
    if not isinstance(value, list):
        raise _Defect(f"{key}: must be a list of {{tau, {matrix}}}")
    taus, mats = [], []
    for i, item in enumerate(value):
        item = _mapping(f"{key}[{i}]", item, ("tau", matrix))
        for field in ("tau", matrix):
            if field not in item:
                raise _Defect(f"{key}[{i}].{field}: missing")
        taus.append(_numbers(f"{key}[{i}].tau", item["tau"]))
        mats.append(_numbers(f"{key}[{i}].{matrix}", item[matrix]))
    return taus, mats


def _plane(value: object) -> GainPlane | None:
    if value is None:
        return None
    p = _mapping("plane", value, ("tau", "b", "c1", "c2", "K1", "K2"))
    if "tau" not in p:
        raise _Defect("plane.tau: missing")
    tau = _numbers("plane.tau", p["tau"])
    if "K1" in p or "K2" in p:
        extra = [k for k in ("b", "c1", "c2") if k in p]
        if extra:
            raise _Defect(
                f"plane.{extra[0]}: give either b, c1, c2 or the matrices K1, K2"
            )
        for k in ("K1", "K2"):
            if k not in p:
                raise _Defect(f"plane.{k}: missing")
        return GainPlane.from_matrices(
            tau, _numbers("plane.K1", p["K1"]), _numbers("plane.K2", p["K2"])
        )
    for k in ("b", "c1", "c2"):
        if k not in p:
            raise _Defect(f"plane.{k}: missing")
    return GainPlane(tau, *(_numbers(f"plane.{k}", p[k]) for k in ("b", "c1", "c2")))


def _vector(key: str, value: object, n: int) -> np.ndarray:
    v = np.asarray(_numbers(key, value), dtype=float)
    if v.shape != (n,):
        raise _Defect(f"{key}: shape {v.shape}; must be ({n},) (n = {n} from A0)")
    if not np.isfinite(v).all():
        raise _Defect(f"{key}: must be finite, got {value!r}")
    return v


def _parse(data: object) -> ModelFile:
    if data is None:
        raise _Defect("is empty; it must hold at least A0")
    data = _mapping("", data, KEYS)
    if "A0" not in data:
        raise _Defect("A0: missing (the n x n undelayed matrix)")
    A0 = _numbers("A0", data["A0"])
    taus, As = _terms("delays", data.get("delays"), "A")
    sigmas, Bs = _terms("neutral", data.get("neutral"), "B")
    E = None if data.get("E") is None else _numbers("E", data["E"])
    plane = _plane(data.get("plane"))
    system = DelaySystem(A0, taus, As, E=E, neutral=sigmas, B=Bs, plane=plane)
    if system.shape != ():
        raise _Defect(f"A0: shape {np.shape(A0)}; must be (n, n)")
    n = system.n
    noise_b = plane.b if plane is not None else None
    if data.get("noise") is not None:
        noise = _mapping("noise", data["noise"], ("b",))
        if "b" in noise:
            noise_b = _vector("noise.b", noise["b"], n)
    output_c = np.eye(n)[0]
    if data.get("output") is not None:
        out = _mapping("output", data["output"], ("c",))
        if "c" in out:
            output_c = _vector("output.c", out["c"], n)
    return ModelFile(system, noise_b, output_c, "")


def parse_model(data: object, source: str = "model") -> ModelFile:
    """A model from already loaded YAML data; errors start with ``source``."""
    try:
        m = _parse(data)
    except ValueError as err:  # the DelaySystem's messages name the key too
        raise ValueError(f"{source}: {err}") from None
    return ModelFile(m.system, m.noise_b, m.output_c, source)


def read_model_file(path: str | Path) -> ModelFile:
    """Read and check a model file (module doc); one clear error per defect."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ValueError(
            f"model file {str(path)!r}: cannot read ({err.strerror})"
        ) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        where = getattr(err, "problem_mark", None)
        line = f" (line {where.line + 1})" if where is not None else ""
        raise ValueError(f"model file {str(path)!r}: not valid YAML{line}") from None
    return parse_model(data, f"model file {str(path)!r}")
