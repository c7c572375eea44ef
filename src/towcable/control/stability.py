"""Stability of a steady orbit, from its turning-frame linearisation.

An orbit is a rest point in the heading frame (:mod:`towcable.control.turning`); it is
**stable** when every eigenvalue of the model at fixed speed, deployed length and turn
rate has a negative real part.  The linear model's speed, cable-length and reel-rate
states only integrate the inputs (three zero eigenvalues, whatever the orbit), so they
are named in ``neutral_states`` and left out: the verdict is about the cable (or the
pendulum) on its orbit.  No other neutral mode exists: the frame already removes the
orbit's rotation about its axis.  The **leading eigenvalue** is the one of largest real
part: its real part is the rate at which a small disturbance dies out (negative) or
grows (positive).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.control.linear_model import LinearModel
from towcable.control.turning import INPUT_STATES, linearize_orbit
from towcable.statics.orbit import OrbitEquilibrium

#: Real parts within this of zero, relative to the largest |eigenvalue|, are marginal:
#: round-off of an undamped (vacuum) orbit; marginal is not stable.
MARGIN = 1e-10


@dataclass(frozen=True)
class OrbitStability:
    """The stability verdict of one orbit (see the module docstring)."""

    stable: bool
    leading_eigenvalue: complex  # [1/s]
    eigenvalues: NDArray[np.complex128]  # of the cable block, by decreasing real part
    neutral_states: tuple[str, ...]
    linear: LinearModel

    @property
    def orbit(self) -> OrbitEquilibrium:
        """The verdict's keys for ``equilibrium --json``."""
        return self.linear.orbit

    def to_dict(self) -> dict[str, Any]:
        """The keys ``equilibrium --json`` adds for an orbit."""
        lead = self.leading_eigenvalue
        return {"stable": self.stable, "leading_eigenvalue": [lead.real, lead.imag],
                "neutral_states": list(self.neutral_states)}


def verdict(linear: LinearModel) -> OrbitStability:
    """The stability of the orbit ``linear`` was linearised about."""
    keep = [i for i, name in enumerate(linear.states) if name not in INPUT_STATES]
    block = linear.A[np.ix_(keep, keep)]
    values = np.linalg.eigvals(block).astype(np.complex128)
    values = values[np.argsort(-values.real, kind="stable")]
    lead = complex(values[0])
    scale = float(np.max(np.abs(values))) if values.size else 1.0
    stable = bool(lead.real < -MARGIN * scale)
    neutral = tuple(name for name in linear.states if name in INPUT_STATES)
    return OrbitStability(stable, lead, values, neutral, linear)


def orbit_stability(case: Case, model: str = "multi", branch: int = 0,
                    orbit: OrbitEquilibrium | None = None) -> OrbitStability:
    """The stability of the case's steady orbit of ``model`` (``branch`` or ``orbit``
    picks the cable's)."""
    return verdict(linearize_orbit(case, model, branch=branch, orbit=orbit, gusts=False))
