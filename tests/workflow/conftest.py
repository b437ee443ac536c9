"""Fixtures that run the real workflow in throw-away copies of the repository."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
TINY = ROOT / "tests" / "workflow" / "tiny.yaml"


def copy_workflow(dest: Path) -> Path:
    """Copy what a user checks out (Snakefile, config, workflow, scripts, tests)."""
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy2(ROOT / "Snakefile", dest / "Snakefile")
    for sub in ("config", "workflow", "scripts", "profiles"):
        if (ROOT / sub).exists():
            shutil.copytree(ROOT / sub, dest / sub)
    (dest / "tests" / "workflow").mkdir(parents=True)
    for f in (ROOT / "tests" / "workflow").glob("*.yaml"):
        shutil.copy2(f, dest / "tests" / "workflow" / f.name)
    return dest


def snakemake(
    cwd: Path, *args: str, timeout: float = 600, check: bool = True
) -> subprocess.CompletedProcess:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = subprocess.run(
        [*SNAKEMAKE, *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )
    if check and out.returncode != 0:
        raise AssertionError(
            f"snakemake {' '.join(args)} failed:\n{out.stdout}\n{out.stderr}"
        )
    return out


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory) -> Path:
    """One complete run of the tiny config with -j2 (shared by several tests)."""
    wd = copy_workflow(tmp_path_factory.mktemp("tiny") / "repo")
    snakemake(wd, "-j2", "--configfile", str(TINY))
    return wd


def planned_rules(text: str) -> dict[str, int]:
    """Rule -> job count from the 'Job stats' table of a (dry) run's output."""
    lines = text.splitlines()
    starts = [i for i, line in enumerate(lines) if line.startswith("Job stats")]
    if not starts:
        return {}
    counts = {}
    for line in lines[starts[0] + 3 :]:
        parts = line.split()
        if len(parts) != 2 or parts[0] == "total":
            break
        counts[parts[0]] = int(parts[1])
    return counts
