#!/usr/bin/env bash
# The design outputs' share of a whole run, measured with the design on and off at
# the same time (README, "Performance"; docs/design.md, "Sixth pass").
#
#   bash tests/perf/design_cost_side_by_side.sh [REV] [PAIRS]
#
# On a shared or throttled machine, runs one after the other can differ by more
# than the design costs; two pipelines at once, one per core (each `snakemake
# -j1` from an empty results/ in its own git worktree of REV, one with
# `design: {enabled: false}`), see the same machine. The trees swap roles in
# every other pair. Prints the CPU (user + sys) and wall of both and their ratio,
# and the share measured within the design-on run alone: the design's CPU seconds
# in the area-map jobs (their logs) and its own jobs (their benchmark files)
# against the rest of that run. The on-run ends last and alone, which can make
# its last minutes faster on a machine whose cores share resources: compare both
# figures. Needs 2 cores and ~5 minutes per pair; uses this checkout's .venv (the
# numba kernels compile into each tree's cache in its first pair).
set -euo pipefail
rev=${1:-HEAD}
pairs=${2:-3}
here=$(git rev-parse --show-toplevel)
py="$here/.venv/bin/python"
work=$(mktemp -d)
trap 'git -C "$here" worktree remove --force "$work/a" >/dev/null 2>&1 || true;
      git -C "$here" worktree remove --force "$work/b" >/dev/null 2>&1 || true;
      rm -rf "$work"' EXIT
printf 'design:\n  enabled: false\n' >"$work/off.yaml"
for t in a b; do
    git -C "$here" worktree add --detach --force -q "$work/$t" "$rev"
done

run() { # tree, on|off
    local tree=$1 mode=$2 extra=()
    [ "$mode" = off ] && extra=(--configfile "$work/off.yaml")
    cd "$tree"
    rm -rf results benchmarks logs .snakemake
    PYTHONPATH="$tree/src" /usr/bin/time \
        -f "%e %U %S" -o "$work/$mode.time" \
        "$here/.venv/bin/snakemake" -j1 "${extra[@]}" >"$work/$mode.log" 2>&1
    if [ "$mode" = on ]; then
        cat logs/area_map/*/*.log | grep -o "design: [0-9.]*" |
            awk '{s += $2} END {print s}' >"$work/design.cpu"
    fi
}

for ((p = 1; p <= pairs; p++)); do
    if ((p % 2)); then on=$work/a off=$work/b; else on=$work/b off=$work/a; fi
    run "$on" on &
    run "$off" off &
    wait
    "$py" - "$work" "$p" "$on" <<'PY'
import csv
import sys
from pathlib import Path

work, pair, tree = Path(sys.argv[1]), sys.argv[2], Path(sys.argv[3])
times = {m: [float(x) for x in (work / f"{m}.time").read_text().split()] for m in ("on", "off")}
(w1, u1, s1), (w0, u0, s0) = times["on"], times["off"]
cpu1, cpu0 = u1 + s1, u0 + s0
design = float((work / "design.cpu").read_text())
# the design's jobs in the same run (their benchmark files): a share that does
# not depend on the other run
jobs = 0.0
for name in ("aggregate_design", "figures/design", "figures/design_margin"):
    with open(tree / "benchmarks" / f"{name}.tsv") as fh:
        jobs += float(next(csv.DictReader(fh, delimiter="\t"))["cpu_time"])
extra = design + jobs
print(
    f"pair {pair}: CPU on {cpu1:.1f} s, off {cpu0:.1f} s: {100 * (cpu1 / cpu0 - 1):+.1f} %;"
    f" wall on {w1:.1f} s, off {w0:.1f} s: {100 * (w1 / w0 - 1):+.1f} %;"
    f" within the on-run: design {design:.1f} s in the area-map jobs + {jobs:.1f} s"
    f" in its own jobs = {100 * extra / (cpu1 - extra):.1f} % of the rest"
)
PY
done
