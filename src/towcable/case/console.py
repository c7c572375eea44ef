"""The console that compiled libraries write to (IPOPT and CasADi's warnings, MoorDyn):
kept quiet, since their chatter is not towcable's output, unless asked for with
``TOWCABLE_SOLVER_OUTPUT=1``."""

from __future__ import annotations

import contextlib
import io
import os
import sys
from collections.abc import Iterator


def solver_output_wanted() -> bool:
    """Whether the user asked to see the solvers' own console output."""
    return os.environ.get("TOWCABLE_SOLVER_OUTPUT") == "1"


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Silence stdout and stderr inside the block, at the C level (MoorDyn, IPOPT) and
    in Python (CasADi's warnings are printed through ``sys.stdout``); the libraries'
    errors still reach Python as exceptions or statuses."""
    if solver_output_wanted():
        yield
        return
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        with contextlib.redirect_stdout(io.StringIO()), \
                contextlib.redirect_stderr(io.StringIO()):
            yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)
