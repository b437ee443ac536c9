"""Runtime set-up of a rule script: its log file and its BLAS threads."""

from __future__ import annotations

import contextlib
import logging
import sys
import traceback
from collections.abc import Iterator

from threadpoolctl import threadpool_limits

from ..store.atomic import exit_on_sigterm

__all__ = ["blas_threads", "log_to"]

logger = logging.getLogger("delaystab")


@contextlib.contextmanager
def log_to(path: str | None) -> Iterator[logging.Logger]:
    """Send the ``delaystab`` logger and warnings to ``path`` for the block.

    An exception inside the block is written to the log with its traceback and
    re-raised, so Snakemake marks the job failed and the log says why. SIGTERM (how
    Snakemake stops a job) ends the block like an exception, so no temporary file
    of an interrupted write is left behind.
    """
    handler: logging.Handler = (
        logging.FileHandler(path, mode="w")
        if path
        else logging.StreamHandler(sys.stderr)
    )
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    logging.captureWarnings(True)
    logging.getLogger("py.warnings").addHandler(handler)
    try:
        with exit_on_sigterm():
            yield logger
    except BaseException:
        logger.error("failed:\n%s", traceback.format_exc())
        raise
    finally:
        logging.getLogger("py.warnings").removeHandler(handler)
        logger.removeHandler(handler)
        handler.close()


@contextlib.contextmanager
def blas_threads(threads: int) -> Iterator[None]:
    """Run the block with BLAS/OpenMP limited to the job's ``threads``.

    Snakemake gives each job ``threads`` cores; without a limit OpenBLAS would
    start one thread per core of the machine in every job and the jobs would
    compete for the same cores.
    """
    with threadpool_limits(limits=max(1, int(threads))):
        yield
