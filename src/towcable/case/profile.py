"""A maneuver's inputs as exact piecewise polynomials: u1, speed, u2, reel rate, deployed
length and the distance flown through the air mass, with the breakpoints where they are
not smooth (every run is cut there)."""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from towcable.case.piecewise import Piecewise

FloatArray = NDArray[np.float64]


def integral(poly: Piecewise, initial: float) -> Piecewise:
    """The exact antiderivative of ``poly`` starting at ``initial``."""
    return poly.antiderivative().shifted(initial)


#: Breakpoints closer than this times max(1 s, duration) are one instant [-].
BREAKPOINT_TOLERANCE = 1e-12


def interior_breakpoints(t: FloatArray, duration: float) -> FloatArray:
    """The sorted times ``t`` inside ``(0, duration)``, one per instant [s].

    A breakpoint within round-off of another, of 0 or of the end (a segment ending at
    119.99999999999999 s of a 120 s run) would leave a piece shorter than any
    integrator step: it is the same instant, and is dropped.
    """
    close = BREAKPOINT_TOLERANCE * max(1.0, duration)
    kept: list[float] = []
    for value in t[(t > close) & (t < duration - close)]:
        if not kept or value - kept[-1] > close:
            kept.append(float(value))
    return np.array(kept)



@dataclass(frozen=True)
class InputProfile:
    """Exact piecewise-polynomial inputs: u1, speed, u2, ldot and l over [0, duration];
    ``distance_start`` is the distance flown through the air mass at the profile's start
    [m] (a closed loop's hold starts where the last one ended)."""

    duration: float
    aircraft_acceleration: Piecewise
    speed: Piecewise
    reel_acceleration: Piecewise
    reel_rate: Piecewise
    length: Piecewise
    distance_start: float = 0.0

    @functools.cached_property
    def distance(self) -> Piecewise:
        """Distance flown through the (mean) air mass, the integral of the airspeed [m]:
        where the aircraft is in the frozen turbulence field."""
        return integral(self.speed, self.distance_start)

    def breakpoints(self) -> FloatArray:
        """Times in (0, duration) where an input is not smooth [s]."""
        return self._breakpoints.copy()

    def kinks(self) -> FloatArray:
        """The breakpoints where an input's derivatives jump (here all of them)."""
        return self.breakpoints()

    @functools.cached_property
    def _breakpoints(self) -> FloatArray:
        return interior_breakpoints(
            np.union1d(self.aircraft_acceleration.x, self.reel_acceleration.x),
            self.duration)

    def segments(self) -> list[tuple[float, float]]:
        """The intervals between consecutive breakpoints, covering [0, duration]."""
        edges = np.concatenate([[0.0], self.breakpoints(), [self.duration]])
        return [(float(a), float(b)) for a, b in itertools.pairwise(edges)]

    def pieces(self, t0: float, t1: float) -> tuple[FloatArray, FloatArray]:
        """The single polynomial pieces valid on a segment [t0, t1] (no breakpoint inside).

        Returns ``(coef, lefts)``: rows speed, aircraft acceleration, deployed length, reel
        speed, distance flown; coefficients highest power first (padded to cubics), each in
        ``t - lefts[row]``.  Evaluating them at a segment end gives the one-sided limit
        from inside the segment.
        """
        key = (t0, t1)
        cache = self._piece_cache
        if key not in cache:
            mid = 0.5 * (t0 + t1)
            polys = self._rows
            coef = np.zeros((len(polys), 4))
            lefts = np.zeros(len(polys))
            for row, poly in enumerate(polys):
                pieces = poly.c.shape[1]  # one piece only (a closed-loop hold): no search
                k = 0 if pieces == 1 else min(max(int(np.searchsorted(poly.x, mid)) - 1, 0),
                                              pieces - 1)
                coef[row, 4 - poly.c.shape[0]:] = poly.c[:, k]
                lefts[row] = poly.x[k]
            if len(cache) > 4096:  # a long closed loop asks for many segments
                cache.clear()
            cache[key] = (coef, lefts)
        return cache[key]

    @functools.cached_property
    def _rows(self) -> tuple[Piecewise, ...]:
        """The polynomials behind the rows of :meth:`pieces` (a subclass adds rows)."""
        return (self.speed, self.aircraft_acceleration, self.length, self.reel_rate,
                self.distance)

    @functools.cached_property
    def _piece_cache(self) -> dict[tuple[float, float], tuple[FloatArray, FloatArray]]:
        """Memo of :meth:`pieces` (a run asks for each segment's twice: to integrate and
        to sample); the arrays are shared, so never modify them."""
        return {}

    @property
    def turns(self) -> bool:
        """Whether the path turns anywhere (a plane run flies a straight track east)."""
        return False

    def air_track(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The aircraft's position in the air mass, east and north [m]: a plane run's
        track runs east, at the distance flown."""
        east = np.asarray(self.distance(np.atleast_1d(np.asarray(t, dtype=float))))
        return east, np.zeros_like(east)

    def length_crossings(self, level: float) -> FloatArray:
        """Times in [0, duration] when the deployed length equals ``level`` [s]
        (memoised: the reel's re-mesh asks at every segment)."""
        cache = self._crossing_cache
        if level not in cache:
            cache[level] = self.length.solve(level, extrapolate=False)
        return cache[level]

    @functools.cached_property
    def _crossing_cache(self) -> dict[float, FloatArray]:
        return {}

    def one_sided(self, t: FloatArray, t0: float, t1: float) -> dict[str, FloatArray]:
        """Speed, u1 and its slope, length and its two rates on [t0, t1], from inside."""
        coef, lefts = self.pieces(t0, t1)

        def ev(row: int, nu: int = 0) -> FloatArray:
            return np.polyval(np.polyder(coef[row], nu) if nu else coef[row], t - lefts[row])

        return {"speed": ev(0), "u1": ev(1), "jerk": ev(1, 1), "length": ev(2),
                "reel_rate": ev(3), "reel_acceleration": ev(3, 1)}

    def minimum(self, name: Literal["speed", "length"]) -> tuple[float, float]:
        """Exact minimum of speed or length over [0, duration]: ``(value, time)``."""
        return self._extreme(name, np.argmin)

    def maximum(self, name: Literal["speed", "length"]) -> tuple[float, float]:
        """Exact maximum of speed or length over [0, duration]: ``(value, time)``."""
        return self._extreme(name, np.argmax)

    def _extreme(self, name: str, pick: Any) -> tuple[float, float]:
        poly: Piecewise = getattr(self, name)
        candidates = np.concatenate([poly.x, poly.derivative().roots(extrapolate=False)])
        candidates = candidates[(candidates >= 0.0) & (candidates <= self.duration)]
        values = poly(candidates)
        k = int(pick(values))
        return float(values[k]), float(candidates[k])
