"""How the command line shows the package's log records.

Library code logs to the ``posemotion`` logger tree and prints nothing; the package adds only
a ``NullHandler``, so an application that configures ``logging`` decides what it sees. The
``posemotion`` command attaches one handler for the length of a command: progress and
results of the steps (INFO) as plain lines on stderr, warnings and errors prefixed, and with
``--verbose`` the DEBUG records (stage timings, cache decisions) with their logger name.
"""

from __future__ import annotations

import logging
import sys
from contextlib import contextmanager
from typing import Iterator

__all__ = ["LOGGER_NAME", "cli_logging", "verbosity_level"]

LOGGER_NAME = "posemotion"


class _CliFormatter(logging.Formatter):
    def format(self, record: logging.LogRecord) -> str:
        msg = record.getMessage()
        if record.exc_info and record.levelno >= logging.ERROR:
            msg += "\n" + self.formatException(record.exc_info)
        if record.levelno >= logging.WARNING:
            return f"posemotion: {record.levelname.lower()}: {msg}"
        if record.levelno < logging.INFO:
            return f"[{record.name}] {msg}"
        return msg


def verbosity_level(verbose: int = 0, quiet: bool = False) -> int:
    """The logging level for ``-v`` counts and ``--quiet``: WARNING, INFO (default) or DEBUG."""
    if quiet:
        return logging.WARNING
    return logging.DEBUG if verbose > 0 else logging.INFO


@contextmanager
def cli_logging(level: int = logging.INFO) -> Iterator[logging.Logger]:
    """Show the ``posemotion`` records at ``level`` and above on stderr while the block runs.

    The handler, level and propagation of the logger are restored afterwards, so repeated
    commands in one process (tests, notebooks) do not stack handlers."""
    logger = logging.getLogger(LOGGER_NAME)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_CliFormatter())
    saved = (logger.level, logger.propagate)
    logger.addHandler(handler)
    logger.setLevel(level)
    logger.propagate = False
    try:
        yield logger
    finally:
        logger.removeHandler(handler)
        logger.setLevel(saved[0])
        logger.propagate = saved[1]
