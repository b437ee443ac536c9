"""The tutorial (docs/tutorial.py) runs as a notebook, start to end, as written.

It is converted with jupytext and executed with nbclient in a throw-away copy of
what a user checks out (Snakefile, config, workflow, scripts), which is the
notebook's working directory: its checks (the chart against the exact boundary,
the pipeline's area against the package's, the margins against root counts) are
assertions, so a change that breaks the tutorial fails here.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

jupytext = pytest.importorskip("jupytext")
nbclient = pytest.importorskip("nbclient")

ROOT = Path(__file__).resolve().parents[2]
TUTORIAL = ROOT / "docs" / "tutorial.py"


def _checkout(dest: Path) -> Path:
    """What the tutorial needs in its working directory: the workflow."""
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy2(ROOT / "Snakefile", dest / "Snakefile")
    for sub in ("config", "workflow", "scripts"):
        shutil.copytree(ROOT / sub, dest / sub)
    return dest


@pytest.mark.slow
@pytest.mark.workflow
def test_the_tutorial_runs_as_a_notebook(tmp_path, monkeypatch):
    wd = _checkout(tmp_path / "repo")
    # figures inline, as in a notebook opened by hand (the suite sets Agg)
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    notebook = jupytext.read(TUTORIAL)
    client = nbclient.NotebookClient(
        notebook,
        timeout=300,
        kernel_name="python3",
        resources={"metadata": {"path": str(wd)}},
    )
    client.execute()
    written = {p.name for p in wd.iterdir()}
    assert written == {"Snakefile", "config", "workflow", "scripts", "tutorial-run"}
    run = wd / "tutorial-run"
    assert (run / "results" / "areas.nc").is_file()
    assert (run / "assisted.nc").is_file() and (run / "alone.nc").is_file()
    outputs = [o for c in notebook.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    figures = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(figures) == 3
