"""What a configuration asks of the machine, estimated before any job starts.

The estimates are simple cost models calibrated on the default run (2-core
machine, one thread per job): an area-map combination costs about
``0.03 s + 2e-5 s × resolution²`` (region, margin map, health checks), a chart
``0.5 s + 2e-5 s × resolution²``, one τ_e* probe about 10 ms. Memory of an
area-map job is dominated by the margin maps it holds: about ``300 B`` per map
point of the combination being computed and ``48 B`` per point of every map of
the chunk. They are meant to catch a mistake (a delay typed in ms, a 10 000-point
axis, a 2001² map in chunks of 75) before it runs for days or exhausts memory,
not to schedule: :func:`check_budget` refuses what exceeds the ``limits`` section.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Budget", "check_budget", "estimate"]

#: Seconds per area-map combination: constant and per map point.
COMBO_SECONDS = (0.03, 2e-5)
#: Seconds per chart: constant and per chart point.
CHART_SECONDS = (0.5, 2e-5)
#: Seconds per τ_e* probe (one τ_e of the scan or of a bisection).
PROBE_SECONDS = 0.01
#: Bisection probes per change of a τ_e* scan (tolerance 1e-5 s over a scan step).
PROBES_PER_CHANGE = 20
#: Bytes per point of the map being computed, and per stored map point.
WORKING_BYTES, STORED_BYTES = 300, 48
#: Memory of a job besides its maps (interpreter, libraries), MB.
BASE_MB = 200
#: The τ_e* scan range (s).
TAU_SCAN = (1e-3, 1.0)


def _count(axis: Any) -> int:
    return int(axis["num"]) if isinstance(axis, Mapping) else len(axis)


def _span(axis: Any) -> tuple[float, float]:
    if isinstance(axis, Mapping):
        return float(axis["start"]), float(axis["stop"])
    return float(min(axis)), float(max(axis))


@dataclass(frozen=True)
class Budget:
    """The estimated cost of a run."""

    combinations: int
    cpu_hours: float
    job_memory_mb: float


def estimate(config: Mapping[str, Any]) -> Budget:
    """The cost of a schema-valid config (see the module docstring)."""
    a = config["area_map"]
    combos = len(a["gains"]) * _count(a["tau_b"]) * _count(a["tau_e"])
    res2 = int(a["resolution"]) ** 2
    seconds = combos * (COMBO_SECONDS[0] + COMBO_SECONDS[1] * res2)
    charts = config["charts"]
    n_charts = 2 + len(charts["fig4"]) + len(charts["fig5"])
    seconds += n_charts * (
        CHART_SECONDS[0] + CHART_SECONDS[1] * charts["resolution"] ** 2
    )
    t = config["tau_e_max"]
    probes = int(t["scan_points"]) + 4 * PROBES_PER_CHANGE
    seconds += len(t["gains"]) * _count(t["tau_b"]) * probes * PROBE_SECONDS
    chunk = min(int(a["chunk_size"]), _count(a["tau_b"]) * _count(a["tau_e"]))
    memory = BASE_MB + (res2 * WORKING_BYTES + chunk * res2 * STORED_BYTES) / 1e6
    return Budget(combos, seconds / 3600.0, memory)


def _ratio(longer: float, shorter: float) -> float:
    return longer / shorter if shorter > 0 else np.inf


def delay_ratios(config: Mapping[str, Any]) -> list[tuple[str, float]]:
    """(keys, largest delay ratio) of every model the config builds."""
    a = config["area_map"]
    (b0, b1), (e0, e1) = _span(a["tau_b"]), _span(a["tau_e"])
    out = [("area_map.tau_b / area_map.tau_e", max(_ratio(b1, e0), _ratio(e1, b0)))]
    t0, t1 = _span(config["tau_e_max"]["tau_b"])
    scan = max(_ratio(t1, TAU_SCAN[0]), _ratio(TAU_SCAN[1], t0))
    out.append(("tau_e_max.tau_b (the tau_e scan covers 1 ms to 1 s)", scan))
    for fig in ("fig4", "fig5"):
        for i, p in enumerate(config["charts"][fig]):
            r = max(_ratio(p["tau_b"], p["tau_e"]), _ratio(p["tau_e"], p["tau_b"]))
            out.append((f"charts.{fig}[{i}].tau_b / tau_e", r))
    return out


def check_budget(config: Mapping[str, Any], error) -> None:
    """Refuse a config beyond its ``limits``; ``error(path, value, allowed)`` raises."""
    lim = config["limits"]
    for keys, ratio in delay_ratios(config):
        if ratio > lim["max_delay_ratio"]:
            error(
                keys,
                f"delay ratio {ratio:.3g}",
                f"at most limits.max_delay_ratio = {lim['max_delay_ratio']:g} (delays "
                "are in seconds: 0.2 s = 200 ms)",
            )
    b = estimate(config)
    if b.combinations > lim["max_combinations"]:
        error(
            "area_map.gains x area_map.tau_b x area_map.tau_e",
            f"{b.combinations} combinations",
            f"at most limits.max_combinations = {lim['max_combinations']}",
        )
    if b.job_memory_mb > lim["max_job_memory_mb"]:
        error(
            "area_map.resolution, area_map.chunk_size",
            f"about {b.job_memory_mb:.0f} MB per area-map job",
            f"at most limits.max_job_memory_mb = {lim['max_job_memory_mb']:g}; lower "
            "the resolution or the chunk size, or raise the limit",
        )
    if b.cpu_hours > lim["max_cpu_hours"]:
        error(
            "area_map, charts, tau_e_max",
            f"about {b.cpu_hours:.3g} CPU hours",
            f"at most limits.max_cpu_hours = {lim['max_cpu_hours']:g}; shrink the "
            "study or raise the limit",
        )
