"""The simple models' C code for an FMU: CasADi's code of the right-hand side, the
outputs and their dense Jacobian (:func:`write_model_code`), and the layout
:func:`towcable.output.fmu.export_fmu` needs (:func:`simple_layout`): states, inputs,
parameters with units, start values.  With ``[aircraft]`` the model carries the tow
aircraft (:mod:`towcable.symbolic.aircraft`): inputs thrust command and reel
acceleration, the thrust a state, the aircraft's figures parameters.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from towcable.case.case import Case

if TYPE_CHECKING:
    from towcable.matching.calibration import Calibration

#: The inputs of a simple model's FMU, with units and descriptions.
INPUTS = {"aircraft_acceleration": ("m/s2", "aircraft acceleration along the flight path"),
          "reel_acceleration": ("m/s2", "reel acceleration, positive paying out")}
#: The inputs of a model with the tow aircraft ([aircraft]): the thrust command first.
AIRCRAFT_INPUTS = {"thrust_command": ("N", "the tow aircraft's thrust command T_c"),
                   "reel_acceleration": INPUTS["reel_acceleration"]}


def simple_layout(case: Case, model: str, calibration: Calibration | None,
                  folder: Path) -> dict[str, Any]:
    """CasADi's C code of ``model``'s right-hand side, outputs and Jacobian, and the
    layout the wrapper and the model description need (module docstring)."""
    import casadi as ca

    from towcable.symbolic.aircraft import AIRCRAFT_PARAMETERS, aircraft_rates, aircraft_values
    from towcable.symbolic.plane import (
        PARAMETERS,
        STATES,
        model_expressions,
        parameter_names,
        parameter_values,
        plan_model,
    )

    lagged = calibration is not None and calibration.lag > 0
    aircraft = case.aircraft is not None
    states = STATES + (("lagged_speed",) if lagged else ()) + (("thrust",) if aircraft else ())
    names = parameter_names(model, calibration is not None)
    values = parameter_values(case, model, calibration)
    units = {n: PARAMETERS[n] for n in names}
    if aircraft:  # the tow aircraft in the model, its parameters tunable
        names += tuple(AIRCRAFT_PARAMETERS)
        values |= aircraft_values(case)
        units |= AIRCRAFT_PARAMETERS
    sym: Any = ca.MX if calibration is not None else ca.SX
    x, u, p = sym.sym("x", len(states)), sym.sym("u", 2), sym.sym("p", len(names))
    given = {n: p[i] for i, n in enumerate(names)}
    e = model_expressions(x, u, given, model, calibration)
    if aircraft:
        from towcable.matching.pull import pull_correction

        rates = aircraft_rates(x, u, given, model, calibration,
                               pull_correction(case, model, calibration))
    else:
        rates = e.rates
    code = write_model_code(x, u, p, ca.vertcat(*rates), ca.vertcat(*e.tip), folder)
    start = plan_model(case, model, calibration, aircraft).steady_state(case.tow.speed,
                                                                        case.cable.length)
    return {"states": states, "parameters": names, "values": [values[n] for n in names],
            "units": units, "start": [float(v) for v in start],
            "inputs": AIRCRAFT_INPUTS if aircraft else INPUTS,
            "input_start": [float(start[-1]) if aircraft else 0.0, 0.0], **code}


def write_model_code(x: Any, u: Any, p: Any, xdot: Any, y: Any, folder: Path
                     ) -> dict[str, Any]:
    """CasADi's C code (``towcable_model.c``) of the right-hand side ``xdot(x, u, p)``,
    the outputs ``y`` and their dense Jacobian in ``x, u``: the layout's ``pattern``
    (structural nonzeros), ``digest`` and work sizes."""
    import casadi as ca

    jacobian = ca.jacobian(ca.vertcat(xdot, y), ca.vertcat(x, u))
    functions = [ca.Function("towcable_ode", [x, u, p], [xdot]),
                 ca.Function("towcable_out", [x, u, p], [y]),
                 ca.Function("towcable_jac", [x, u, p], [ca.densify(jacobian)])]
    generator = ca.CodeGenerator("towcable_model.c", {"with_header": True})
    for function in functions:
        generator.add(function)
    generator.generate(str(folder) + os.sep)
    return {"pattern": np.array(ca.DM(jacobian.sparsity(), 1)) != 0,
            "digest": hashlib.sha256((folder / "towcable_model.c").read_bytes()).hexdigest(),
            "work_iw": max(int(f.sz_iw()) for f in functions),
            "work_w": max(int(f.sz_w()) for f in functions)}
