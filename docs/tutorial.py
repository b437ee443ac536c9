# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Tutorial: from one chart to a designed exoskeleton
#
# Ten minutes with `delaystab`, run from the repository's root (where the
# `Snakefile` is). You will
#
# 1. compute a stability chart of the assisted model and draw its **exact**
#    boundary over it,
# 2. run a tiny pipeline and open its results with xarray,
# 3. design exoskeleton gains for a wearer and check their margins,
# 4. simulate the nonlinear body released from a lean.
#
# The model is eq. 27 of Sharafi & Uchida (2023): an inverted pendulum
# (J = 60 kg·m²) balanced by a reflex with activation gains (K̄pb, K̄db) and
# delay τ_b, and an ankle exoskeleton with gains (K_pe, K_de) and delay τ_e,
#
#     Δ(λ) = −λ² + E − (T/J)(K̄pb + K̄db λ) e^(−λτ_b) − (K_pe + K_de λ)/J · e^(−λτ_e),
#
# with E = 9.81 s⁻² and T = 313.6 N·m. A gain point is stable when every root
# of Δ has a negative real part. This page is executed by the test suite
# (`tests/docs/test_tutorial.py`), so what it shows is what the code does now.

# %%
import json
import subprocess
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import shapely
import xarray as xr

from delaystab import assisted_model
from delaystab.geometry.grid_area import grid_area
from delaystab.geometry.regions import exoskeleton_region
from delaystab.spectrum import count_roots_right_of
from delaystab.study.charts import exoskeleton_chart


def delaystab_cli(*args: str) -> dict:
    """Run ``python -m delaystab ARGS --json`` and return its JSON answer."""
    cmd = [sys.executable, "-m", "delaystab", *args, "--json"]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


# %% [markdown]
# ## 1. A stability chart and its exact boundary
#
# The wearer P0 (K̄pb, K̄db) = (2.13, 0.69) with τ_b = 0.2 s and a device delay
# τ_e = 0.1 s. `exoskeleton_region` builds the stable set in the first quadrant
# of (K_pe, K_de) from the closed-form boundary (D-subdivision), every face
# classified by an argument-principle root count; `exoskeleton_chart` computes
# the rightmost root at every point of a grid (Galerkin + Newton on the exact
# Δ).

# %%
kpb, kdb, tau_b, tau_e = 2.13, 0.69, 0.2, 0.1
region = exoskeleton_region(kpb, kdb, tau_b, tau_e)
print(f"exact area {region.area:.2f} ± {region.error_estimate:.2g} N²·m²·s/rad²")

x0, x1, y0, y1 = region.bbox
kpe = np.linspace(0.0, 1.1 * x1, 121)
kde = np.linspace(0.0, 1.1 * y1, 101)
chart = exoskeleton_chart(kpb, kdb, tau_b, tau_e, kpe, kde)
alpha = chart.spectral_abscissa  # dims (Kpe, Kde), 1/s

fig, ax = plt.subplots(figsize=(6, 4.5))
lim = float(np.nanmax(np.abs(alpha)))
mesh = ax.pcolormesh(kpe, kde, alpha.T, cmap="RdBu_r", vmin=-lim, vmax=lim)
fig.colorbar(mesh, ax=ax, label="spectral abscissa Re λ (1/s)")
for poly in getattr(region.polygons, "geoms", [region.polygons]):
    ax.plot(*poly.exterior.xy, color="k", lw=1.5)
ax.set_xlabel("K_pe (N·m/rad)")
ax.set_ylabel("K_de (N·m·s/rad)")
ax.set_title("P0, τ_b = 0.2 s, τ_e = 0.1 s: chart and exact boundary (black)")
plt.show()

# %% [markdown]
# Two independent answers to one question should agree. Away from the boundary
# (farther than one grid cell), a grid point is stable by its rightmost root
# exactly where it lies inside the exact polygons; and the area of
# {α < 0} on the grid (marching squares) approaches the exact area.

# %%
X, Y = np.meshgrid(kpe, kde, indexing="ij")
inside = shapely.contains_xy(region.polygons, X, Y)
far = shapely.distance(region.polygons.boundary, shapely.points(X, Y)) > np.hypot(
    kpe[1] - kpe[0], kde[1] - kde[0]
)
stable_by_root = alpha.values < 0
disagree = int(np.sum((inside != stable_by_root) & far))
print(f"{int(far.sum())} points off the boundary, {disagree} disagree")
assert disagree == 0

on_grid = grid_area(kpe, kde, alpha.values)
print(f"grid area {on_grid:.1f}, relative difference {on_grid / region.area - 1:.1e}")
assert abs(on_grid / region.area - 1) < 0.01

# %% [markdown]
# ## 2. A tiny pipeline run, read with xarray
#
# The pipeline computes the paper's Fig. 7 study (the exact area of the stable
# set over τ_b × τ_e for each gain set) and much more. Settings are merged key
# by key over `config/config.yaml`; this one keeps the study tiny: one gain set,
# 2 × 3 delays, coarse margin maps. Asking only for `results/areas.nc` runs only
# the jobs it needs (a target goes *before* `--configfile`). The run works in
# its own folder, `tutorial-run/` (`-d`), so that it leaves your own `results/`
# alone; with `-d` the defaults are named as the first config file. Everything
# this tutorial writes goes there.

# %%
run = Path("tutorial-run")
run.mkdir(exist_ok=True)
(run / "tutorial.yaml").write_text(
    """\
area_map:
  gains: [P0]
  tau_b: [0.15, 0.2]
  tau_e: {start: 0.06, stop: 0.1, num: 3}
  resolution: 31
  chunk_size: 3
design:
  enabled: false
"""
)
cmd = [sys.executable, "-m", "snakemake", "-j2", "-d", str(run), "results/areas.nc"]
configs = ["config/config.yaml", str(run / "tutorial.yaml")]
done = subprocess.run([*cmd, "--configfile", *configs], capture_output=True)
assert done.returncode == 0, done.stderr.decode()[-3000:]

# %%
results = run / "results"
ds = xr.open_dataset(results / "areas.nc")
ds.area.sel(gains="P0").to_pandas()  # exact areas, rows tau_b, columns tau_e

# %% [markdown]
# The pipeline's area at (τ_b, τ_e) = (0.2, 0.1) s is the one computed in
# part 1, and every combination carries its health bit mask (0: every
# numerical check passed). The margin map of any combination, and the outline
# of its stable set, are read back with `delaystab.store`:

# %%
area = float(ds.area.sel(gains="P0", tau_b=0.2, tau_e=0.1))
print(f"pipeline {area:.2f}, part 1 {region.area:.2f}")
assert abs(area / region.area - 1) < 1e-6
print("health flags:", ds.health.values.ravel())

from delaystab.store import open_margin_map, open_outline  # noqa: E402

margin = open_margin_map(results, "P0", tau_b=0.15, tau_e=0.08)
ring = open_outline(results, "P0", 0.15, 0.08)
fig, ax = plt.subplots(figsize=(6, 4.5))
margin.plot(ax=ax, x="Kpe", cmap="RdBu_r", center=0.0)
ax.plot(ring[:, 0], ring[:, 1], color="k", lw=1.5)
ax.set_title("P0, τ_b = 0.15 s, τ_e = 0.08 s: margin map and outline")
plt.show()

# %% [markdown]
# ## 3. Designing gains for a wearer, and checking their margins
#
# The wearer P1, (K̄pb, K̄db) = (1.8, 1.0) at τ_b = 0.2 s, is unstable without
# help. `design` returns the first-quadrant gains of fastest decay (smallest
# spectral abscissa α) and whether an argument-principle count certifies that
# no root lies right of α; `margins` gives the τ_e, τ_b and gain-factor
# intervals over which those gains stay stable (`null`: stable over the whole
# searched range, delays up to 1 s, factors up to 50).

# %%
wearer = ["--tau-b", "0.2", "--kpb", "1.8", "--kdb", "1.0", "--tau-e", "0.1"]
best = delaystab_cli("design", *wearer)
print(best)
gains = ["--kpe", repr(best["Kpe"]), "--kde", repr(best["Kde"])]
m = delaystab_cli("margins", *wearer, *gains)
print(m)

# %% [markdown]
# Check the margins independently: count the roots of the exact Δ in the right
# half plane (argument principle, no Galerkin matrix) just inside and just
# outside each finite end.


# %%
def unstable_roots(tau_b=0.2, tau_e=0.1, k=1.0) -> int:
    dde = assisted_model(1.8, 1.0, tau_b, k * best["Kpe"], k * best["Kde"], tau_e)
    return int(count_roots_right_of(dde))


assert unstable_roots() == 0
tb = m["tau_b"]["upper"]
assert unstable_roots(tau_b=tb * (1 - 1e-3)) == 0
assert unstable_roots(tau_b=tb * (1 + 1e-3)) > 0
for end, inside in (("lower", 1 + 1e-3), ("upper", 1 - 1e-3)):
    k = m["gain"][end]
    assert unstable_roots(k=k * inside) == 0
    assert unstable_roots(k=k / inside) > 0
print(
    f"tau_b up to {tb:.4f} s and gain factors {m['gain']['lower']:.4f} to "
    f"{m['gain']['upper']:.4f}: confirmed by root counts"
)

# %% [markdown]
# ## 4. The nonlinear body released from a lean
#
# The linear verdict is about small motions. `simulate` integrates the
# nonlinear muscle model (eqs. 17–22: activation clipped to |u| ≤ 1, torque–angle
# fits, an exoskeleton) from a lean held at θ₀ = 0.05 rad and released at t = 0,
# and classifies the run (`recovers`, `falls`, `bounded` or `undecided`) only
# when a run at half the step gives the same answer with a margin.

# %%
lean = ["--theta0", "0.05", "--t-end", "10"]
out = ["--out", str(run / "assisted.nc")]
assisted = delaystab_cli("simulate", *wearer, *gains, *lean, *out)
out = ["--out", str(run / "alone.nc")]
alone = delaystab_cli("simulate", *wearer[:6], *lean, *out)
print("assisted:", assisted["outcome"], "| unassisted:", alone["outcome"])

fig, ax = plt.subplots(figsize=(6, 3.5))
for name, label in (
    ("assisted.nc", "with the designed exoskeleton"),
    ("alone.nc", "reflex only"),
):
    sway = xr.open_dataset(run / name)
    ax.plot(sway.time, sway.theta, label=label)
ax.set_xlabel("time t (s)")
ax.set_ylabel("lean θ (rad)")
ax.legend()
plt.show()

# %% [markdown]
# ## Where next
#
# * the full reproduction: `snakemake -j2` (every figure and table, a few
#   minutes), your own settings in a file passed with `--configfile`;
# * the commands: `python -m delaystab --help`;
# * how each number is computed and checked: the Method and Verification
#   pages of this site.
