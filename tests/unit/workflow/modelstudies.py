"""What the tests of model studies share: the example configs, the eq. 27 model
file, the double pendulum's coupled gains and the merged, validated config."""

from __future__ import annotations

from pathlib import Path

import yaml
from snakemake.utils import update_config

from delaystab.workflow.config import validate_config

from ...workflow.conftest import ROOT

EXAMPLES = ROOT / "config" / "examples"
EQ27 = ROOT / "config" / "models" / "eq27.yaml"
COUPLED = {
    "K_P": [[834.4, 154.3], [160.0, 137.8]],
    "K_D": [[140.0, 31.0], [42.0, 26.0]],
}


def merged_config(*overlays: str | Path) -> dict:
    """config/config.yaml with overlays (YAML text or files) merged, validated."""
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for o in overlays:
        text = o.read_text() if isinstance(o, Path) else o
        update_config(config, yaml.safe_load(text))
    validate_config(config)
    return config
