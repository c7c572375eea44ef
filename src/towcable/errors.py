"""Error types shared across layers (kept light: the CLI imports them up front)."""

from __future__ import annotations


class CalibrationError(ValueError):
    """A calibration file that cannot be used for this case; one line for the user."""
