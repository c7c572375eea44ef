"""Shared by the examples: where figures go and how long to run.

Every example takes an optional output folder (default ``example-output/<name>``).  With
``TOWCABLE_EXAMPLES_FAST=1`` (the test suite sets it) they run shortened maneuvers.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

FAST = os.environ.get("TOWCABLE_EXAMPLES_FAST") == "1"


def output_folder(name: str) -> Path:
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("example-output") / name
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def duration(full: float, fast: float) -> float:
    return fast if FAST else full
