"""Generate docs/bad-input.md: every class of bad input and the message it gets.

    python -m tests.tools.bad_input_doc          # print the page
    python -m tests.tools.bad_input_doc --write  # write docs/bad-input.md

The rows are those of tests/bad_inputs.py; each message is the one the code gives
today (the config through delaystab.workflow.config.validate_config, as the
Snakefile runs it; the command line through delaystab.cli.main).
"""

from __future__ import annotations

import contextlib
import io
import shlex
import sys
from pathlib import Path

import yaml
from snakemake.utils import update_config

from delaystab import cli
from delaystab.workflow.config import ConfigError, validate_config

from ..bad_inputs import BAD_CLI, BAD_CONFIGS, GOOD_CONFIGS

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "bad-input.md"


def config_message(overlay: str) -> str:
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    update_config(config, yaml.safe_load(overlay))
    try:
        validate_config(config)
    except ConfigError as err:
        return str(err)
    return "accepted"


def cli_message(argv: str) -> str:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = cli.main(shlex.split(argv))
        except SystemExit as exc:
            code = exc.code
    text = err.getvalue().strip()
    return f"exit {code}: {text}"


def _cell(text: str) -> str:
    return "`" + text.replace("|", "\\|").replace("`", "'") + "`"


def _inline(overlay: str) -> str:
    value = yaml.safe_load(overlay)
    text = yaml.safe_dump(value, default_flow_style=True, width=10**6).strip()
    return text if len(text) <= 120 else text[:117] + "..."


def page() -> str:
    lines = [
        "# Bad input and the message it gets",
        "",
        "Generated from `tests/bad_inputs.py` by `python -m tests.tools.bad_input_doc "
        "--write`; `tests/unit/test_bad_input_doc.py` fails when this page is out of "
        "date. Every row is run by the tests.",
        "",
        "## Configuration",
        "",
        "Refused when Snakemake reads the workflow, before any job starts and before "
        "anything is written; the message names the key. The overlay is merged over "
        "`config/config.yaml` key by key, as `--configfile` does.",
        "",
        "| mistake | overlay | message |",
        "|---|---|---|",
    ]
    for what, overlay, _ in BAD_CONFIGS:
        lines.append(
            f"| {what} | {_cell(_inline(overlay))} | {_cell(config_message(overlay))} |"
        )
    for what, overlay in GOOD_CONFIGS:
        lines.append(
            f"| {what} | {_cell(_inline(overlay))} | {_cell(config_message(overlay))} |"
        )
    lines += [
        "",
        "## Command line",
        "",
        "Exit status 2 and one line on stderr naming the option; nothing is written.",
        "",
        "| mistake | command (`python -m delaystab ...`) | message |",
        "|---|---|---|",
    ]
    for what, argv, _ in BAD_CLI:
        lines.append(f"| {what} | {_cell(argv)} | {_cell(cli_message(argv))} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    text = page()
    if "--write" in argv:
        PAGE.write_text(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
