"""The registry: every model by name, built for a case, at rest, linearised and flown.

One home for the model names and for the system a case and a calibration give; every
layer that flies models (planning, analysis, studies, sweeps) builds them here, and
:mod:`towcable.api` re-exports it.

Models:

* ``single``: the paper's simple model, unadjusted (eqs. 1-8);
* ``multi``: the flexible lumped-mass cable (the "truth");
* ``improved``: the simple model with ``l = l_E`` (eq. 11) and p1 from eq. 21;
* ``exact``: the simple model replaying ``l_E(t)`` and p1(t) of eq. 12 from a multi-link
  run of the same case (an identity check of the matching equations).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

from towcable.case.errors import InputError, OperatingPointError
from towcable.case.names import MODEL_NAMES, ModelName
from towcable.matching.calibrations import is_turn_calibration
from towcable.simulation.result import Result, Status
from towcable.simulation.simulate import ProgressCallback, SimulationOptions, simulate

# Each model's modules are imported by the call that needs them: a multi-link run from the
# command line should not pay for the matching, the simple models or the control layer.
if TYPE_CHECKING:
    from towcable.case.case import Case
    from towcable.control.closed_loop import Controller
    from towcable.control.linear_model import LinearModel
    from towcable.matching.calibration import Calibration
    from towcable.matching.turn_calibration import TurnCalibration
    from towcable.statics.equilibria import Equilibrium
    from towcable.statics.orbit import OrbitEquilibrium
    from towcable.systems import System

    AnyCalibration = Calibration | TurnCalibration


def _resolve(model: str, calibration: object) -> ModelName:
    """The model a name builds: ``calibrated`` is ``improved`` with a calibration (which
    it needs); ``improved`` given a calibration is the same model."""
    if model not in MODEL_NAMES:
        raise _unknown(model)
    if model == "calibrated":
        if calibration is None:
            raise InputError("model 'calibrated' needs a calibration (calibration=...; "
                             "towcable calibrate writes one)")
        return "improved"
    return cast(ModelName, model)


def _turn_parameters(case: Case, model: str, calibration: TurnCalibration) -> Any:
    """The turn calibration's pendulum parameters, once the model and case are checked."""
    if model != "improved":
        raise InputError(f"model = {model!r}: a turn calibration adjusts improved")
    calibration.check(case)
    return calibration.parameters


def _unknown(model: str) -> InputError:
    return InputError(f"model = {model!r}: must be one of {', '.join(MODEL_NAMES)}")


def make_system(case: Case, model: str = "single", reference: Result | None = None,
                calibration: AnyCalibration | None = None) -> System:
    """The ODE system of ``model`` for ``case``; ``exact`` needs the multi-link ``reference``;
    ``calibrated`` (``improved`` with a ``calibration``) is the speed-scheduled model with
    fitted gains.

    A 3-D case (:attr:`Case.spatial`: a circle, a scheduled turn or wind) gets the 3-D
    models: the 3-D cable, the spherical pendulum, and the
    pendulum matched to the steady orbit (circle) or the straight tow (otherwise);
    ``improved`` with a turn calibration
    (:class:`~towcable.matching.turn_calibration.TurnCalibration`) is its scheduled
    pendulum, named ``calibrated``.
    """
    model = _resolve(model, calibration)
    if case.spatial:
        return _spatial_system(case, model, calibration)
    if is_turn_calibration(calibration):
        raise InputError("a turn calibration flies 3-D cases (tow.path = \"circle\", "
                         "maneuver.turn_rate or environment.wind); this case stays in the "
                         "plane: use a plane calibration")
    if model == "single":
        from towcable.systems.single import SingleLinkSystem

        return SingleLinkSystem(case)
    if model == "multi":
        from towcable.systems.multi import MultiLinkSystem

        return MultiLinkSystem.from_case(case)
    from towcable.matching import plane as matching

    if model == "improved":
        if calibration is not None:
            return calibration.system(case)
        return matching.improved_system(case)
    if model == "exact":
        if case.environment.turbulence is not None:
            raise InputError("model 'exact' inverts eq. 4 in still air; with "
                             "environment.turbulence use single, improved or multi")
        if reference is None:
            raise InputError("model 'exact' replays a multi-link run: pass reference=")
        return matching.exact_system(case, reference)
    raise _unknown(model)


def _spatial_system(case: Case, model: ModelName, calibration: AnyCalibration | None
                    ) -> System:
    from towcable.matching import orbit as spatial_matching
    from towcable.systems.multi_3d import SpatialMultiLinkSystem
    from towcable.systems.pendulum_3d import SphericalPendulumSystem

    if is_turn_calibration(calibration):
        return SphericalPendulumSystem(case, _turn_parameters(case, model, calibration),
                                       name="calibrated")
    if model == "exact" or calibration is not None:
        what = "model 'exact'" if model == "exact" else "a calibration"
        raise InputError(f"{what} is plane-only; this case leaves the plane (tow.path, "
                         "maneuver.turn_rate or environment.wind)")
    if model == "multi":
        return SpatialMultiLinkSystem.from_case(case)
    if model in ("single", "improved"):
        return spatial_matching.simple_system(case, model)
    raise _unknown(model)


def equilibrium(case: Case, model: str = "single", speed: float | None = None,
                branch: int = 0, calibration: AnyCalibration | None = None
                ) -> Equilibrium | OrbitEquilibrium:
    """Steady tow of ``model`` at ``speed`` (default: the case's tow speed).

    On a circle (``tow.path = "circle"``) the steady orbit instead
    (:class:`~towcable.statics.orbit.OrbitEquilibrium`); ``branch`` picks one of several
    cable orbits (:func:`towcable.statics.orbit.orbit_equilibrium`).  ``calibrated``
    rests on its calibration's schedule: p1E and p2 at this speed and length (plane),
    the scheduled pendulum's orbit (circle).
    """
    name, model = model, _resolve(model, calibration)
    if calibration is not None and model != "improved":
        raise InputError(f"model = {name!r}: a calibration adjusts improved (model "
                         "'calibrated')")
    if calibration is not None:
        return _calibrated_equilibrium(case, speed, calibration)
    if case.tow.circling:
        from towcable.statics.orbit import orbit_equilibrium
        from towcable.systems.pendulum_3d import pendulum_orbit

        if model == "multi":
            return orbit_equilibrium(case, speed=speed, branch=branch)
        if model in ("single", "improved"):
            system = make_system(case, model)
            return pendulum_orbit(system, speed)  # type: ignore[arg-type]
        raise InputError(f"model {model!r} has no steady orbit; use single, improved or "
                         "multi")
    from towcable.matching import plane as matching
    from towcable.statics.equilibria import multi_link_equilibrium, single_link_equilibrium

    if model == "single":
        return single_link_equilibrium(case, speed)
    if model == "multi":
        return multi_link_equilibrium(case, speed)
    if model in ("improved", "exact"):
        # Matched at this speed, so the tip coincides with the multi-link one (eqs. 11, 19).
        point = matching.match_equilibrium(case, speed)
        return single_link_equilibrium(case, point.speed, p1=point.p1e, p2=point.p2,
                                       model=model)
    raise _unknown(model)


def _calibrated_equilibrium(case: Case, speed: float | None,
                            calibration: AnyCalibration) -> Equilibrium | OrbitEquilibrium:
    if case.tow.circling or is_turn_calibration(calibration):
        from towcable.systems.pendulum_3d import pendulum_orbit

        if not case.tow.circling:
            raise InputError("a turn calibration's steady state is an orbit: a circle case "
                             "(tow.path = \"circle\")")
        system = make_system(case, "calibrated", calibration=calibration)
        return pendulum_orbit(system, speed)  # type: ignore[arg-type]
    from towcable.statics.equilibria import single_link_equilibrium

    calibration.check(case)
    v = case.tow.speed if speed is None else speed
    length = case.cable.length
    return single_link_equilibrium(case, v, p1=float(calibration.schedule.p1e_at(v, length)),
                                   p2=float(calibration.schedule.p2_at(v, length)),
                                   model="calibrated")


def linearize(case: Case, model: str = "improved", speed: float | None = None,
              cable_length: float | None = None, calibration: AnyCalibration | None = None,
              branch: int = 0, aircraft: bool = False, gust_states: bool = False
              ) -> LinearModel:
    """The linear model of ``model`` at the case's steady state: about the straight tow
    (:func:`towcable.control.linearize.linearize`; with ``aircraft`` the case's tow
    aircraft in the loop, :mod:`towcable.control.aircraft_plant`), or on a circle about
    the steady orbit in the turning frame (:func:`towcable.control.turning
    .linearize_orbit`; ``branch`` picks the cable's orbit; ``improved`` with a turn
    calibration: its scheduled pendulum, named ``calibrated``).  ``gust_states`` keeps a
    plane calibration's breathing states (the gust response; control designs leave them
    out, as no command reaches them)."""
    model = _resolve(model, calibration)
    if aircraft and case.tow.circling:
        from towcable.control.aircraft_orbit import linearize_aircraft_orbit

        if speed is not None or cable_length is not None or branch:
            raise InputError("the aircraft in the loop on a circle is linearised about the "
                             "case's own orbit (no speed, cable length or branch)")
        return linearize_aircraft_orbit(case, model,
                                        _pendulum_parameters(case, model, calibration),
                                        "calibrated" if calibration is not None else model)
    if model == "exact":
        raise InputError("model = 'exact' has no linearisation (it replays a recorded "
                         "multi-link run): linearise single, improved, calibrated or multi")
    if is_turn_calibration(calibration):
        from towcable.control.turning import linearize_orbit

        if not case.tow.circling:
            raise InputError("a turn calibration linearises about a circle (tow.path = "
                             "\"circle\")")
        return linearize_orbit(case, "calibrated", speed, cable_length, branch,
                               parameters=_turn_parameters(case, model, calibration))
    if case.tow.circling and calibration is None:
        from towcable.control.turning import linearize_orbit

        return linearize_orbit(case, model, speed, cable_length, branch)
    from towcable.control.linearize import linearize as plane

    return plane(case, model, speed, cable_length, calibration, aircraft, gust_states)


def run(case: Case, model: str = "single", options: SimulationOptions | None = None,
        progress: ProgressCallback | None = None, calibration: AnyCalibration | None = None,
        controller: Controller | None = None, aircraft: bool = False) -> Result:
    """Simulate ``model`` through the case's maneuver from its equilibrium.

    With ``aircraft`` the case's ``[aircraft]`` flies as a plant: thrust, drag and the
    cable's pull set its speed (:class:`~towcable.control.aircraft_tow.AircraftTow` on
    a straight tow in still air; in a turn or a steady wind
    :class:`~towcable.control.aircraft_turn.AircraftTurn`, its bank turning it).

    With a ``controller`` (see :mod:`towcable.control.closed_loop`) the loop is closed
    instead: the controller commands both inputs every ``case.control.sample_time``
    seconds within ``case.control.limits``, for ``case.maneuver.duration`` seconds (the
    maneuver's schedules are not used).

    Never raises for the physics: a case with no operating point for ``model`` (no static
    shape, no payload drag to match) gives a failed :class:`Result` with status
    ``NO_OPERATING_POINT`` and the reason; integrator failures, non-finite states, slack
    cables and failing controllers are failed results too.
    """
    name, model = model, _resolve(model, calibration)
    if controller is not None:
        if aircraft:
            raise InputError("a controller commands the aircraft's acceleration: with "
                             "[aircraft] flown as a plant it is not built yet")
        return _closed_loop(case, model, controller, options, calibration)
    if aircraft:
        if model not in ("single", "improved", "multi"):
            raise InputError(f"model = {name!r}: the aircraft flies single, improved, "
                             "calibrated or multi")
        try:
            plant: System = _aircraft_plant(case, model, calibration)
        except OperatingPointError as exc:
            return Result.failure(name, Status.NO_OPERATING_POINT, str(exc))
        return simulate(plant, options=options, progress=progress)
    try:
        if model == "exact":
            reference = simulate(make_system(case, "multi"), options=options,
                                 progress=progress)
            if not reference.success:
                return reference
            return simulate(make_system(case, "exact", reference), options=options)
        return simulate(make_system(case, model, calibration=calibration), options=options,
                        progress=progress)
    except OperatingPointError as exc:
        return Result.failure(name, Status.NO_OPERATING_POINT, str(exc))


def _pendulum_parameters(case: Case, model: ModelName,
                         calibration: AnyCalibration | None) -> Any:
    """A turn calibration's pendulum parameters for a 3-D model with the aircraft, or None
    without a calibration (a plane calibration is refused: it flies straight tows)."""
    if calibration is None:
        return None
    if not is_turn_calibration(calibration):
        raise InputError("a plane calibration flies straight tows; in a turn use a turn "
                         "calibration")
    return _turn_parameters(case, model, calibration)


def _aircraft_plant(case: Case, model: ModelName, calibration: AnyCalibration | None
                    ) -> System:
    """The case's aircraft flown as a plant on ``model``: in a turn or a steady wind
    (:class:`~towcable.control.aircraft_turn.AircraftTurn`) or on a straight tow in still
    air (:class:`~towcable.control.aircraft_tow.AircraftTow`)."""
    name = "calibrated" if calibration is not None else model
    if case.spatial:
        from towcable.control.aircraft_turn import AircraftTurn

        return AircraftTurn(case, model, _pendulum_parameters(case, model, calibration),
                            name=name)
    from towcable.control.aircraft_tow import AircraftTow

    return AircraftTow(case, model, calibration, name=name)


def _closed_loop(case: Case, model: ModelName, controller: Controller,
                 options: SimulationOptions | None, calibration: AnyCalibration | None
                 ) -> Result:
    from towcable.control.closed_loop import simulate_closed_loop

    turns = is_turn_calibration(calibration)
    if case.spatial and model not in ("single", "improved", "multi"):
        raise InputError(f"model = {model!r}: a 3-D closed loop flies single, improved "
                         "or multi")
    if case.spatial and calibration is not None and not turns:
        case.require_plane("a calibrated closed loop")
    if model == "exact":
        raise InputError("model 'exact' replays a recorded multi-link run; it cannot be "
                         "flown by a controller")
    try:
        if model == "improved" and calibration is not None and not turns:
            from towcable.control.state_space import scheduled_state_space

            system: System | object = scheduled_state_space(case, calibration)
        else:
            system = make_system(case, model, calibration=calibration)
        return simulate_closed_loop(system, controller, case.maneuver.duration,
                                    case.control.sample_time, case.control.limits, options)
    except OperatingPointError as exc:
        return Result.failure(model, Status.NO_OPERATING_POINT, str(exc))


#: Speeds scanned for the ones an aircraft can hold (an [aircraft] whose thrust cannot
#: trim the case's speed is told where it can) [m/s]: every m/s on a straight tow, every
#: 5 m/s on a circle (each an orbit solved).
HOLDABLE_SPEEDS = tuple(float(v) for v in range(10, 151))
HOLDABLE_ORBIT_SPEEDS = tuple(float(v) for v in range(20, 101, 5))


def aircraft_trim(case: Case, model: str = "multi",
                  calibration: AnyCalibration | None = None, branch: int = 0) -> Any:
    """The tow aircraft of ``case.aircraft`` trimmed at ``model``'s steady tow, straight
    or on the steady orbit (:func:`towcable.statics.trim.trim`; a simple model on a
    straight tow with its matched pull, :mod:`towcable.matching.pull`); the speeds it
    can hold are named when its thrust cannot trim this one.

    Raises
    ------
    InputError
        Without ``[aircraft]``, on a circle in wind (the orbit is not steady), or when the
        thrust cannot trim the tow or the bank is beyond its limit.
    """
    from towcable.statics.trim import holdable_speeds, trim

    if case.aircraft is None:
        raise InputError("the aircraft's trim needs an [aircraft] section")
    if case.tow.circling and not case.environment.steady_horizontal_wind:
        raise InputError("[aircraft] on a circle in a wind table or a vertical wind: the "
                         "trim needs a steady orbit (a steady horizontal wind only drifts "
                         "it)")
    eq = equilibrium(case, model, branch=branch, calibration=calibration)

    def at(speed: float) -> Any:
        return equilibrium(case, model, speed=speed, branch=branch, calibration=calibration)

    speeds = HOLDABLE_ORBIT_SPEEDS if case.tow.circling else HOLDABLE_SPEEDS
    matched = None
    resolved = _resolve(model, calibration)
    if resolved in ("single", "improved") and not case.spatial:
        from towcable.matching.pull import pull_correction

        correction: Any = pull_correction(case, resolved, calibration)  # type: ignore[arg-type]
    elif resolved in ("single", "improved"):  # in a turn: the pendulum's own
        from towcable.matching.pull import turn_pull_correction
        from towcable.systems.pendulum_3d import pendulum_orbit

        system: Any = make_system(case, resolved, calibration=calibration)
        correction = turn_pull_correction(case, system)
        if not case.tow.circling:  # a scheduled turn or wind: its straight tow's orbit
            eq = pendulum_orbit(system)

            def at(speed: float) -> Any:
                return pendulum_orbit(system, speed)
    if resolved in ("single", "improved"):
        def matched(speed: float) -> tuple[float, ...]:
            return tuple(correction(speed, case.cable.length))

    return trim(case, eq, lambda: holdable_speeds(case, at, speeds, matched), matched)
