"""The one calibration loader: a plane calibration (:mod:`~towcable.matching.calibration`)
or a turn calibration (:mod:`~towcable.matching.turn_calibration`), told apart once, by
the file's ``format``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

from typing_extensions import TypeIs

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration
    from towcable.matching.turn_calibration import TurnCalibration

#: The ``format`` of a turn calibration's file (a plane one's is ``towcable-calibration``).
TURN_FORMAT = "towcable-turn-calibration"


def is_turn_calibration(calibration: object) -> TypeIs[TurnCalibration]:
    """Whether ``calibration`` is a turn calibration (its module imported only then)."""
    if calibration is None:
        return False
    from towcable.matching.turn_calibration import TurnCalibration

    return isinstance(calibration, TurnCalibration)


def read_calibration(path: str | Path) -> Calibration | TurnCalibration:
    """The calibration in ``path``: a turn calibration if its ``format`` says so, else a
    plane one (whose loader says in one line why a file is not one).

    Raises
    ------
    CalibrationError
        A file that is neither, or that cannot be read.
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        turns = isinstance(data, dict) and data.get("format") == TURN_FORMAT
    except (OSError, UnicodeDecodeError, ValueError):
        turns = False  # the plane loader says why, in one line
    if turns:
        from towcable.matching.turn_calibration import load_turn_calibration

        return load_turn_calibration(path)
    from towcable.matching.calibration import load_calibration

    return load_calibration(path)
