"""Cross-check against MoorDyn (optional dependency ``moordyn``): the same cable in air.

MoorDyn (Hall; MoorDyn-C v2) is an independent lumped-mass line code written for
moorings in water.  Run "in air" it is the multi-link cable of this package with
towcable's ``nodes`` drag law on the wetted perimeter (``tangential_area = "perimeter"``),
which is MoorDyn's Morison-drag convention.  The translation:

* fluid density ``rho`` = air density; all nodes below the "surface" z = 0 and far above
  a seabed that is never reached;
* MoorDyn subtracts buoyancy ``rho A g`` per length, so the line's mass per length is
  raised by ``rho A`` to give towcable's (buoyancy-free) weight; no added mass
  (``Can = Cat = 0``);
* MoorDyn's internal damping ``BA`` is per unit strain rate, so ``BA = c L/n``;
* the aircraft is a coupled point moved at ``x(t)``, the payload a free point with mass
  ``m_p`` and ``CdA = A C_d`` (no volume).

MoorDyn starts from a hanging cable, so the run first spins the tow up (speed ramped from
zero, then held until the tip has settled) and only then flies the case's maneuver.
"""

from __future__ import annotations

import math
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from towcable.case.case import Case
from towcable.case.console import quiet
from towcable.case.errors import InputError

FloatArray = NDArray[np.float64]

AIRCRAFT_DEPTH = 10.0  # the aircraft flies 10 m below MoorDyn's "surface" [m]


def moordyn_available() -> bool:
    """Whether the ``moordyn`` package (the crosscheck extra) imports."""
    try:
        import moordyn  # noqa: F401
    except ImportError:
        return False
    return True


#: MoorDyn's time schemes (MoorDyn-C v2, ``tScheme``): explicit Euler, Heun, Runge-Kutta
#: 2 and 4, Adams-Bashforth 2-4, and implicit Euler / midpoint with fixed-point iterations.
MOORDYN_SCHEMES = ("Euler", "Heun", "RK2", "RK4", "AB2", "AB3", "AB4", "BEuler5",
                   "Midpoint5")


def moordyn_input(case: Case, time_step: float, time_scheme: str = "RK2") -> str:
    """A MoorDyn v2 input file for the case's cable, payload and air."""
    c, p, env = case.cable, case.payload, case.environment
    n = c.elements
    mass_per_length = c.mass_per_length + env.air_density * c.area  # cancels buoyancy
    internal_damping = c.damping * c.length / n
    depth = 10 * c.length + 1000.0
    return "\n".join([
        "towcable cross-check: a towed cable in air",
        "---------------------- LINE TYPES ----------------------",
        "TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx",
        "(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)",
        f"cable {c.diameter!r} {mass_per_length!r} {c.axial_stiffness!r} "
        f"{internal_damping!r} 0.0 {c.normal_drag_coefficient!r} 0.0 "
        f"{c.tangential_drag_coefficient!r} 0.0",
        "---------------------- POINTS --------------------------",
        "ID Attachment X Y Z Mass Volume CdA Ca",
        "(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)",
        f"1 Coupled 0.0 0.0 {-AIRCRAFT_DEPTH!r} 0.0 0.0 0.0 0.0",
        f"2 Free 0.0 0.0 {-AIRCRAFT_DEPTH - c.length!r} {p.mass!r} 0.0 "
        f"{p.drag_area * p.drag_coefficient!r} 0.0",
        "---------------------- LINES ---------------------------",
        "ID LineType AttachA AttachB UnstrLen NumSegs Outputs",
        "(#) (name) (#) (#) (m) (-) (-)",
        f"1 cable 2 1 {c.length!r} {n} -",
        "---------------------- OPTIONS -------------------------",
        "0 writeLog",
        f"{time_step!r} dtM",
        f"{time_scheme} tScheme",
        f"{env.gravity!r} g",
        f"{env.air_density!r} rho",
        f"{depth!r} WtrDpth",
        "1 disableOutput",
        "1 disableOutTime",
        "---------------------- OUTPUTS -------------------------",
        "------------------------- need this line --------------",
        "",
    ])


@dataclass(frozen=True)
class MoorDynRun:
    """Tip of the MoorDyn cable relative to the aircraft, from the end of the spin-up."""

    t: FloatArray
    tip_behind: FloatArray
    tip_below: FloatArray
    wall_time: float  # of the maneuver only, spin-up excluded [s]
    settle_drift: float  # tip movement over the last 50 s of the spin-up [m]
    time_step: float
    tip_lateral: FloatArray | None = None  # to the right of the flight direction [m]


def run_moordyn(case: Case, time_step: float = 2e-3, output_interval: float = 0.5,
                coupling_interval: float = 0.05, ramp: float = 60.0, hold: float = 540.0,
                time_scheme: str = "RK2", input_text: str | None = None) -> MoorDynRun:
    """Fly the case's maneuver in MoorDyn after a spin-up; sample the tip.

    The speed is ramped linearly from zero to the tow speed over ``ramp`` seconds and held
    for ``hold`` seconds; time zero of the returned samples is the start of the maneuver.
    ``input_text`` replaces the generated input file (e.g. an exported one).
    MoorDyn moves a coupled point with the velocity it is given from the position it is
    given at the start of each coupling step, so each step gets the aircraft's position at
    its start and its mean velocity over the step (exact positions at every step end).
    """
    import moordyn

    if case.environment.has_wind:
        raise InputError("the MoorDyn cross-check runs in still air: environment.wind must "
                         "be [0, 0, 0]")
    spin = ramp + hold
    per_output = max(1, round(output_interval / coupling_interval))
    dt = output_interval / per_output
    end = spin + case.maneuver.duration
    steps = round(end / dt)
    east, north, heading = _aircraft_track(case, np.arange(steps + 1, dtype=float) * dt,
                                           ramp, spin)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "lines.txt"
        path.write_text(input_text if input_text is not None
                        else moordyn_input(case, time_step, time_scheme))
        with quiet():
            system = moordyn.Create(str(path))
            moordyn.Init(system, [0.0, 0.0, -AIRCRAFT_DEPTH], [0.0, 0.0, 0.0])
        try:
            payload = moordyn.GetPoint(system, 2)
            started = math.inf
            samples: list[tuple[float, float, float, float]] = []
            times, behind, below, right = [], [], [], []
            history: list[tuple[float, float, float]] = []
            # Silenced once for the whole run: redirecting file descriptors around each
            # step cost about 15 us a step, as much as MoorDyn's own work at n = 9, and
            # was timed as MoorDyn's.
            with quiet():
                for k in range(steps):
                    t, t_next = k * dt, (k + 1) * dt
                    if t >= spin - 1e-9 and started == math.inf:
                        started = time.perf_counter()  # time the maneuver, not the spin-up
                    moordyn.Step(system, [east[k], north[k], -AIRCRAFT_DEPTH],
                                 [(east[k + 1] - east[k]) / dt,
                                  (north[k + 1] - north[k]) / dt, 0.0], t, dt)
                    if (k + 1) % per_output:
                        continue
                    px, py, pz = moordyn.GetPointPos(payload)
                    samples.append((t_next, float(px), float(py), float(pz)))
                wall = time.perf_counter() - started
            for t_next, px, py, pz in samples:
                k = round(t_next / dt) - 1
                # the tip in the aircraft's heading frame: behind, to the right, below
                c, s = math.cos(heading[k + 1]), math.sin(heading[k + 1])
                dx, dy = east[k + 1] - px, north[k + 1] - py
                tip = (c * dx + s * dy, -AIRCRAFT_DEPTH - pz, c * dy - s * dx)
                if t_next >= spin - 50.0 - 1e-9:
                    history.append((t_next, tip[0], tip[1]))
                if t_next >= spin - 1e-9:
                    times.append(t_next - spin)
                    behind.append(tip[0])
                    below.append(tip[1])
                    right.append(tip[2])
        finally:
            with quiet():
                moordyn.Close(system)
    settle = np.array([h[1:] for h in history if h[0] <= spin + 1e-9])
    drift = float(np.max(np.linalg.norm(settle - settle[-1], axis=1)))
    return MoorDynRun(np.array(times), np.array(behind), np.array(below), wall, drift,
                      time_step, np.array(right))


def _aircraft_track(case: Case, t: FloatArray, ramp: float, spin: float
                    ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """East, north [m] and heading [rad] of the aircraft at MoorDyn times ``t``: a
    straight spin-up (speed ramped from zero over ``ramp``, held to ``spin``), then the
    case's maneuver and path."""
    u0 = case.tow.speed
    before = t <= spin
    east = np.where(t < ramp, 0.5 * u0 / ramp * t * t,
                    0.5 * u0 * ramp + u0 * (np.minimum(t, spin) - ramp))
    north = np.zeros_like(t)
    heading = np.zeros_like(t)
    tm = t[~before] - spin
    if case.spatial:
        from towcable.case.path import flight_profile

        profile = flight_profile(case)
        e, n = profile.air_track(tm)
        east[~before] += e
        north[~before] = n
        heading[~before] = profile.heading(tm)
    else:
        east[~before] += case.profile().speed.antiderivative()(tm)
    return east, north, heading
