"""A job's log file and BLAS threads."""

from __future__ import annotations

import logging

import pytest
from threadpoolctl import threadpool_info

from delaystab.workflow.jobs import blas_threads, log_to


def test_the_log_gets_messages_and_the_traceback_of_a_failure(tmp_path):
    path = tmp_path / "job.log"
    with pytest.raises(ZeroDivisionError), log_to(str(path)) as log:
        log.info("starting %d", 3)
        1 / 0  # noqa: B018
    text = path.read_text()
    assert "INFO starting 3" in text
    assert "ERROR failed" in text and "ZeroDivisionError" in text
    # the handler is gone afterwards
    assert not any(
        getattr(h, "baseFilename", None) == str(path)
        for h in logging.getLogger("delaystab").handlers
    )


def test_blas_threads_are_limited_inside_the_block():
    with blas_threads(1):
        for lib in threadpool_info():
            assert lib["num_threads"] == 1, lib
