"""The ``kernels`` command and the DELAYSTAB_KERNELS variable (numba JIT only)."""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from delaystab.cli import main
from delaystab.cli.native import KERNEL_MODULES
from delaystab.spectrum import kernelmode

SRC = Path(__file__).resolve().parents[3] / "src"


def _kernels_json(*extra: str) -> dict:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["kernels", *extra, "--json"]) == 0
    return json.loads(buf.getvalue())


def _decorated(module: str) -> int:
    """``@numba.njit`` decorators in the module's source: an independent count."""
    path = SRC.joinpath(*module.split(".")).with_suffix(".py")
    return len(re.findall(r"^@numba\.njit", path.read_text(), flags=re.M))


def test_every_kernel_of_every_set_is_reported():
    out = _kernels_json()
    assert out["form"] == "numba JIT"
    sets = {r["extension"]: r for r in out["kernel_sets"]}
    assert set(sets) == set(KERNEL_MODULES) == {"spectrum", "design"}
    for name, row in sets.items():
        assert row["kernels"] == sum(_decorated(m) for m in KERNEL_MODULES[name])
        assert 0 <= row["cached"] <= row["kernels"]
        assert row["compiled"] is False
        assert row["reason"].startswith("numba JIT, cached in ")


@pytest.mark.parametrize("value", ["", "auto", "JIT", " aot "])
def test_the_accepted_values_all_run_the_numba_kernels(value, monkeypatch):
    monkeypatch.setenv(kernelmode.ENV, value)
    assert kernelmode.kernel_mode() in kernelmode.MODES


def test_an_unknown_value_names_the_variable_and_its_values(monkeypatch):
    monkeypatch.setenv(kernelmode.ENV, "native")
    with pytest.raises(ValueError, match=r"DELAYSTAB_KERNELS='native'.*auto, jit, aot"):
        kernelmode.kernel_mode()


def test_aot_prints_one_deprecation_notice_per_process(monkeypatch, capsys):
    monkeypatch.setenv(kernelmode.ENV, "aot")
    kernelmode.check.cache_clear()
    try:
        assert kernelmode.check() == "aot"
        assert kernelmode.check() == "aot"
        err = capsys.readouterr().err
        assert err.count("DeprecationWarning: DELAYSTAB_KERNELS=aot") == 1
        monkeypatch.setenv(kernelmode.ENV, "jit")
        kernelmode.check.cache_clear()
        assert kernelmode.check() == "jit"
        assert capsys.readouterr().err == ""
    finally:
        kernelmode.check.cache_clear()


@pytest.mark.slow
def test_build_fills_an_empty_cache(tmp_path):
    """In a fresh cache directory nothing is cached; after --build every kernel
    is (numba compiles each one there)."""
    env = {
        **os.environ,
        "NUMBA_CACHE_DIR": str(tmp_path),
        "PYTHONPATH": str(SRC),
        "OPENBLAS_NUM_THREADS": "1",
    }

    def run(*args: str) -> dict:
        cmd = [sys.executable, "-m", "delaystab", "kernels", *args, "--json"]
        out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
        return {r["extension"]: r for r in json.loads(out.stdout)["kernel_sets"]}

    before = run()
    assert all(r["cached"] == 0 for r in before.values())
    after = run("--build")
    assert all(r["cached"] == r["kernels"] > 0 for r in after.values())
    assert all(str(tmp_path) in r["path"] for r in after.values())
