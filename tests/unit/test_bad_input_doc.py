"""docs/bad-input.md is the table of the bad-input tests, up to date."""

from __future__ import annotations

from ..tools.bad_input_doc import PAGE, page


def test_the_bad_input_page_is_current():
    expected = page()
    assert PAGE.exists(), "run: python -m tests.tools.bad_input_doc --write"
    assert PAGE.read_text() == expected, (
        "docs/bad-input.md is out of date: python -m tests.tools.bad_input_doc --write"
    )
