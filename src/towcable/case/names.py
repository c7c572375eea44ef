"""The model names, defined once: the registry, the CLI's ``--model``, JSON, CSV and
figures all use these spellings.

* ``single``: the paper's simple model, unadjusted (eqs. 1-8);
* ``improved``: the paper's matched link (``l = l_E``, eq. 11, and eq. 21's p1) in the
  plane; on a circle the pendulum matched to the steady orbit (the turn-matched model);
* ``calibrated``: ``improved`` with a calibration's fitted gains and schedules
  (``--model calibrated --calibration F``; a turn calibration on a 3-D case);
* ``multi``: the flexible lumped-mass cable, the truth;
* ``exact``: the simple model replaying eq. 12 from a multi-link run (an identity check);
* ``reduced``: the cable's linearisation reduced by balanced truncation (``--reduce N``):
  a linear model only (``fidelity``, ``linearize``, the control designs, FMU export).

Imports nothing, so the CLI can build its choices from it before any command runs.
"""

from __future__ import annotations

from typing import Literal, get_args

ModelName = Literal["single", "improved", "calibrated", "multi", "exact"]
MODEL_NAMES: tuple[str, ...] = get_args(ModelName)
#: The models that have a linearisation (``exact`` replays a recorded run).
LINEAR_MODEL_NAMES: tuple[str, ...] = tuple(m for m in MODEL_NAMES if m != "exact")
#: The reduced cable: linear only, made from ``multi`` by balanced truncation.
REDUCED = "reduced"
