"""``bench --markdown``: one table, headed by where it was measured."""

from __future__ import annotations

import os
import re

import pytest

import delaystab
from delaystab.bench import report
from delaystab.bench.report import LINES, Context, Row, markdown
from delaystab.cli import main


def _line(ctx: Context) -> list[Row]:
    return [Row(f"a line at N = {ctx.modes}", "1 | 2 per s", "python -m x")]


def test_the_table_has_one_row_per_row_of_each_line_under_its_header():
    text = markdown(Context(modes=7), lines=[_line, _line])
    lines = text.splitlines()
    assert lines[0] == "## delaystab benchmarks"
    head = "\n".join(lines[:8])
    assert re.search(r"date: \d{4}-\d\d-\d\d \d\d:\d\d UTC", head)
    assert f"{os.cpu_count()} cores" in head and "numpy " in head
    assert f"delaystab {delaystab.__version__}, git commit " in head
    assert "kernels: " in head
    table = [s for s in lines if s.startswith("|")]
    assert table[0] == "| what | measured | command |"
    # two data rows, the pipe in a cell escaped so the columns stay three
    assert table[2:] == ["| a line at N = 7 | 1 \\| 2 per s | `python -m x` |"] * 2


def test_every_line_is_a_function_of_the_context_in_one_list():
    assert LINES and all(callable(f) for f in LINES)
    assert len({f.__name__ for f in LINES}) == len(LINES)


def test_the_cpu_model_comes_from_proc_cpuinfo(tmp_path, monkeypatch):
    fake = tmp_path / "cpuinfo"
    fake.write_text("processor\t: 0\nmodel name\t: Test CPU 9000\n")
    real = report.Path

    monkeypatch.setattr(
        report, "Path", lambda p: real(fake) if p == "/proc/cpuinfo" else real(p)
    )
    assert report._cpu_model() == "Test CPU 9000"


def test_markdown_and_json_exclude_each_other():
    with pytest.raises(SystemExit, match="--markdown and --json"):
        main(["bench", "--markdown", "--json"])


@pytest.mark.slow
def test_the_real_lines_give_numbers_with_units(capsys):
    assert main(["bench", "--markdown", "--modes", "10"]) == 0
    rows = [s for s in capsys.readouterr().out.splitlines() if s.startswith("| ")]
    body = rows[2:]
    assert len(body) >= len(LINES)
    for row in body:
        what, measured, command = (c.strip() for c in row.strip("|").split(" | "))
        assert what and re.match(r"[\d,.]+ ", measured), row
        assert command.startswith("`python -m delaystab bench")
