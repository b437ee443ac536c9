"""One area-map chunk on 2 worker threads against 2 worker processes.

Runs the first chunk of gain set P0 of the default configuration
(``config/config.yaml``) with :func:`delaystab.study.areamap.compute_combination`
shared by a thread pool and by a (forked) process pool, alternating, and prints
the wall and CPU seconds (this process and its children) of each run and whether
the results are bit-identical to a serial run::

    export OPENBLAS_NUM_THREADS=1
    python tests/perf/areamap_threads_vs_processes.py [PAIRS [COMBINATIONS]]

(default 3 pairs over the chunk's first 16 combinations).
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import time
from concurrent.futures import Executor, ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import replace
from functools import partial
from pathlib import Path

import numpy as np
import yaml
from threadpoolctl import threadpool_limits

from delaystab.study.areamap import chunk_fields, compute_combination
from delaystab.workflow.config import validate_config
from delaystab.workflow.plan import Plan


def _spec():
    root = Path(__file__).resolve().parents[2]
    config = yaml.safe_load((root / "config" / "config.yaml").read_text())
    validate_config(config)
    return Plan(config).chunk_spec("P0", 0)


def _one(tb_te, spec):
    return compute_combination(
        spec.pair[0],
        spec.pair[1],
        tb_te[0],
        tb_te[1],
        modes=spec.modes,
        resolution=spec.resolution,
        window=spec.window,
        constants=spec.constants,
        health_modes_offset=spec.health_modes_offset,
        design=spec.design if spec.design.enabled else None,
    )


def _pin() -> None:
    threadpool_limits(limits=1)


def _run(pool: Executor | None, spec) -> tuple[float, float, list]:
    t0, c0 = time.perf_counter(), os.times()
    one = partial(_one, spec=spec)
    with threadpool_limits(limits=1):
        if pool is None:
            out = [one(tt) for tt in spec.combos]
        else:
            with pool:
                out = list(pool.map(one, spec.combos))
    c1 = os.times()
    cpu = sum(c1[:4]) - sum(c0[:4])
    return time.perf_counter() - t0, cpu, out


def _equal(x, y) -> bool:
    x, y = np.asarray(x), np.asarray(y)
    return np.array_equal(x, y, equal_nan=x.dtype.kind in "fc")


def _same(a, b) -> bool:
    fa, pa = chunk_fields(a)
    fb, pb = chunk_fields(b)
    return all(_equal(fa[k], fb[k]) for k in fa) and all(
        _equal(x, y) for g in pa for x, y in zip(pa[g], pb[g], strict=True)
    )


def main(pairs: int, combos: int) -> None:
    spec = _spec()
    spec = replace(spec, combos=spec.combos[:combos])
    print(f"chunk P0/0: {len(spec.combos)} combinations, {spec.resolution}^2 maps")
    _, _, serial = _run(None, spec)  # also warms numba's cache
    fork = multiprocessing.get_context("fork")
    for i in range(pairs):
        for name, pool in (
            ("threads", ThreadPoolExecutor(max_workers=2)),
            ("processes", ProcessPoolExecutor(2, mp_context=fork, initializer=_pin)),
        ):
            wall, cpu, out = _run(pool, spec)
            print(
                f"pair {i + 1} {name:>9}: wall {wall:6.2f} s, CPU {cpu:6.2f} s, "
                f"bit-identical to serial: {_same(out, serial)}"
            )


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:3]]
    main(*(args + [3, 16][len(args) :]))
