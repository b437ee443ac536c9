"""The compiled kernel sets against their numba kernels, and their checks.

The compiled forms are what runs wherever ``python -m delaystab kernels --build``
has run (``make setup``; CI sets ``DELAYSTAB_KERNELS=aot`` so that every test
uses them): they must give the numba kernels' results bit for bit, refuse the
arguments the compiled code cannot check, and never load when stale.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from delaystab.design import native as design_native
from delaystab.native.aot import ENV, Export, KernelSet, kernel_mode
from delaystab.spectrum import native as spectrum_native

SETS = (spectrum_native, design_native)
TAU_B = np.linspace(0.075, 0.256, 15)  # the default study's axes
TAU_E = np.linspace(0.055, 0.124, 15)


def _compiled_or_skip(mod):
    if not mod.STATUS.compiled:
        if kernel_mode() == "aot":  # pragma: no cover - load() would have raised
            pytest.fail(f"{ENV}=aot but {mod.STATUS.reason}")
        pytest.skip(f"compiled kernels not in use: {mod.STATUS.reason}")


def _same(a, b) -> bool:
    if isinstance(a, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True)


def _copy(x):
    if isinstance(x, tuple):
        return tuple(_copy(v) for v in x)
    return x.copy() if isinstance(x, np.ndarray) else x


def _workload():
    """Charts, root counts, design optima and margins: every export is called."""
    from delaystab.cli import main
    from delaystab.design.structure import exo_plane
    from delaystab.design.valley import _trace
    from delaystab.model.models import assisted_model
    from delaystab.model.paper import REFLEX_POINTS
    from delaystab.spectrum.rightmost import rightmost
    from delaystab.spectrum.rootcount import count_roots_right_of

    P, D = np.meshgrid(np.linspace(0, 1500, 24), np.linspace(0, 300, 20), indexing="ij")
    out = []
    for kpb, kdb, tb, te in ((2.13, 0.69, 0.2, 0.1), (1.8, 1.0, 0.2, 0.1)):
        dde = assisted_model(kpb, kdb, tb, P, D, te)
        for method in ("fast", "reduced"):
            r = rightmost(dde, 14, method=method)
            out += [r.root, r.residual, r.flagged]
        out.append(count_roots_right_of(dde, -0.5))
    # the real + pair continuation of the design's valleys (a default-study case)
    plane = exo_plane(*REFLEX_POINTS["P1"], float(TAU_B[12]), float(TAU_E[4]))
    out.append(_trace(plane, -1.02 - 1e-4 * np.arange(1, 200), 13.3, 1e6))
    for argv in (
        ["design", "--tau-b", "0.2", "--kpb", "1.8", "--kdb", "1.0", "--tau-e", "0.1"],
        "margins --tau-b 0.2 --kpb 2.13 --kdb 0.69 --tau-e 0.05 --kpe 500 "
        "--kde 300".split(),
    ):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert main([*argv, "--json"]) == 0
        out.append(buf.getvalue())
    return out


@pytest.mark.slow
def test_every_export_gives_its_numba_kernels_results_bit_for_bit(monkeypatch):
    for mod in SETS:
        _compiled_or_skip(mod)
    calls: dict[str, list] = {}
    for mod in SETS:
        for e in mod.KERNELS.exports:
            compiled = getattr(mod, e.name)

            def record(*args, _f=compiled, _name=e.name):
                out = _f(*args)  # copies: callers may change arrays in place
                calls.setdefault(_name, []).append((_copy(args), _copy(out)))
                return out

            # every module that bound the compiled function calls the recorder
            for m in list(sys.modules.values()):
                for attr, obj in list(vars(m).items()) if m else ():
                    if obj is compiled and m is not mod:
                        monkeypatch.setattr(m, attr, record)
    _workload()
    for mod in SETS:
        for e in mod.KERNELS.exports:
            assert calls.get(e.name), f"{e.name} was not called by the workload"
            jit = getattr(__import__(e.module, fromlist=[e.name]), e.name)
            for args, out in calls[e.name][:50]:
                assert _same(jit(*args), out), e.name


def test_the_wrapper_checks_what_the_compiled_code_cannot():
    _compiled_or_skip(spectrum_native)
    upper_top = spectrum_native.upper_top
    rng = np.random.default_rng(1)
    ev = rng.normal(size=(6, 9)) + 1j * rng.normal(size=(6, 9))
    with pytest.raises(TypeError, match=r"upper_top\(\) argument 0: needs a 2-D"):
        upper_top(ev[0], 2)
    with pytest.raises(TypeError, match="cannot take a complex128 array as float64"):
        spectrum_native.counts_right(ev, np.zeros(6))
    with pytest.raises(TypeError, match=r"upper_top\(\) missing 1 required"):
        upper_top(ev)
    with pytest.raises(TypeError):
        upper_top(ev, 2.5)  # no silent truncation of an integer argument
    # strided and Fortran-ordered arrays are copied, not read as raw memory
    from delaystab.spectrum.selectkernels import upper_top as jit_upper_top

    wide = np.asfortranarray(np.concatenate([ev, ev], axis=1))[:, ::2]
    assert _same(upper_top(wide, 3), jit_upper_top(np.ascontiguousarray(wide), 3))
    readonly = ev.copy()
    readonly.flags.writeable = False
    assert _same(upper_top(readonly, 3), jit_upper_top(ev, 3))


def _copy_set(kset: KernelSet, tmp_path: Path) -> KernelSet:
    """The set with its sources, extension and record copied to ``tmp_path``."""
    for path in (*kset.sources, kset.extension_path(), kset.record_path):
        shutil.copy(path, tmp_path / Path(path).name)
    return KernelSet(
        kset.package,
        kset.extension,
        str(tmp_path),
        tuple(str(tmp_path / Path(s).name) for s in kset.sources),
        kset.exports,
    )


def test_a_build_is_used_only_where_it_matches_sources_and_machine(tmp_path):
    _compiled_or_skip(spectrum_native)
    kset = _copy_set(spectrum_native.KERNELS, tmp_path)
    assert kset.status().compiled
    # an edited kernel source
    src = Path(kset.sources[0])
    src.write_text(src.read_text() + "\n# edited\n")
    st = kset.status()
    assert not st.compiled and "kernel sources" in st.reason
    src.write_text(Path(spectrum_native.KERNELS.sources[0]).read_text())
    assert kset.status().compiled
    # a changed signature
    changed = KernelSet(
        kset.package,
        kset.extension,
        kset.directory,
        kset.sources,
        (*kset.exports[:-1], Export("polish_select", "x", ("f8",), "f8")),
    )
    assert "kernel sources" in changed.status().reason
    # another CPU, a damaged record, no build
    record = json.loads(kset.record_path.read_text())
    kset.record_path.write_text(json.dumps({**record, "cpu": "cpuinfo:sse2"}))
    assert "CPU instruction set" in kset.status().reason
    kset.record_path.write_text("{")
    assert "unreadable record" in kset.status().reason
    kset.record_path.unlink()
    assert "not built" in kset.status().reason


def test_the_environment_chooses_the_form(monkeypatch):
    kset = spectrum_native.KERNELS
    monkeypatch.setenv(ENV, "jit")
    st = kset.status()
    assert not st.compiled and st.reason == f"{ENV}=jit"
    from delaystab.spectrum.polykernels import track_sweep

    assert kset.load().track_sweep is track_sweep
    monkeypatch.setenv(ENV, "fast")
    with pytest.raises(ValueError, match=f"{ENV}='fast' is not one of auto, jit, aot"):
        kset.status()


def test_aot_without_a_valid_build_is_an_error(monkeypatch, tmp_path):
    monkeypatch.setenv(ENV, "aot")
    empty = KernelSet("delaystab.spectrum", "_native_none", str(tmp_path), (), ())
    with pytest.raises(RuntimeError, match=f"{ENV}=aot but _native_none: not built"):
        empty.load()


def test_the_numba_form_gives_the_same_chart_in_a_fresh_process(tmp_path):
    """The JIT path end to end (``DELAYSTAB_KERNELS=jit``) against this process."""
    import xarray as xr

    from delaystab.study.chart_fields import exoskeleton_chart_fields

    out = tmp_path / "jit.nc"
    env = {**os.environ, ENV: "jit"}
    cmd = [sys.executable, "-m", "delaystab", "chart", "--tau-b", "0.2"]
    cmd += ["--kpb", "1.8", "--kdb", "1.0", "--tau-e", "0.1"]
    cmd += ["--kpe", "0:800:30", "--kde=-200:200:25", "--out", str(out)]
    subprocess.run(cmd, check=True, env=env, capture_output=True)
    here = exoskeleton_chart_fields(
        1.8, 1.0, 0.2, 0.1, np.linspace(0, 800, 30), np.linspace(-200, 200, 25)
    )
    with xr.open_dataset(out) as ds:
        for name, (_, values, _) in here.data_vars.items():
            assert np.array_equal(ds[name].values, values, equal_nan=True), name


def test_the_chart_command_loads_neither_numba_nor_xarray(tmp_path):
    _compiled_or_skip(spectrum_native)
    code = (
        "import sys\n"
        "from delaystab.cli import main\n"
        f"main(['chart', '--tau-b', '0.2', '--kpb', '2.13', '--kdb', '0.69', "
        f"'--tau-e', '0.1', '--kpe', '0:1500:20', '--kde', '0:300:20', "
        f"'--out', {str(tmp_path / 'c.nc')!r}])\n"
        "heavy = ('numba', 'llvmlite', 'xarray', 'pandas', 'matplotlib')\n"
        "print(' '.join(m for m in heavy if m in sys.modules))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True
    )
    assert out.stdout.splitlines()[-1].strip() == ""


def test_the_kernels_command_reports_each_set(capsys):
    from delaystab.cli import main

    assert main(["kernels", "--json"]) == 0
    sets = json.loads(capsys.readouterr().out)["kernel_sets"]
    assert [s["extension"] for s in sets] == ["_native_spectrum", "_native_design"]
    for s, mod in zip(sets, SETS, strict=True):
        assert s["compiled"] is mod.STATUS.compiled
        assert s["reason"] == mod.STATUS.reason
