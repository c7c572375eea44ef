"""The user-facing layer, re-exported: build a model of a case, find its equilibrium, run
it, linearise it, report its orbits, trim its tow aircraft.

Models (:data:`towcable.registry.MODEL_NAMES`):

* ``single``: the paper's simple model, unadjusted (eqs. 1-8);
* ``improved``: the paper's matched link, ``l = l_E`` (eq. 11) and p1 from eq. 21 in the
  plane; the turn-matched pendulum on a circle;
* ``calibrated``: ``improved`` with a calibration's fitted gains and schedules;
* ``multi``: the flexible lumped-mass cable (the "truth");
* ``exact``: the simple model replaying ``l_E(t)`` and p1(t) of eq. 12 from a multi-link
  run of the same case (an identity check of the matching equations).
"""

from __future__ import annotations

from towcable.analysis.orbit_report import orbit_report
from towcable.registry import (
    MODEL_NAMES,
    ModelName,
    aircraft_trim,
    equilibrium,
    is_turn_calibration,
    linearize,
    make_system,
    run,
)

__all__ = ["MODEL_NAMES", "ModelName", "aircraft_trim", "equilibrium", "is_turn_calibration",
           "linearize", "make_system", "orbit_report", "run"]
