"""The reduced cable as an FMU: its linear equations in CasADi's C code.

:func:`linear_layout` writes what :func:`towcable.output.fmu.export_fmu` needs of a
linear model (:mod:`towcable.control.reduction`): ``x' = A (x - x0) + B u`` and the tip
``y = y0 + C (x - x0)``, their Jacobian, and the layout (states, start values, two
parameters: the steady tip the outputs are offsets from).  The balanced states have no
physical unit (``1``); speed, deployed length and reel rate keep theirs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from towcable.control.linear_model import LinearModel
from towcable.output.fmu_code import write_model_code

#: The outputs of the FMU (as the simple models' FMUs).
TIP = ("tip_behind", "tip_below")
#: The parameters: the steady tip [m].
PARAMETERS = {"tip_behind_steady": ("m", "the payload behind the aircraft at the steady "
                                         "tow (the output's offset)"),
              "tip_below_steady": ("m", "the payload below the aircraft at the steady "
                                        "tow (the output's offset)")}


def state_units(name: str) -> tuple[str, str, str]:
    """``(unit, derivative unit, description)`` of a reduced model's state."""
    known = {"speed": ("m/s", "m/s2", "airspeed U"),
             "cable_length": ("m", "m/s", "deployed cable length L"),
             "reel_rate": ("m/s", "m/s2", "reel speed dL/dt, positive paying out")}
    if name in known:
        return known[name]
    return ("1", "1/s", f"{name.replace('_', ' ')} of the reduced cable (balanced "
                        "coordinates, zero at the steady tow)")


def linear_layout(lm: LinearModel, folder: Path) -> dict[str, Any]:
    """CasADi's C code of the reduced model's right-hand side, tip and Jacobian in
    ``folder``, and the layout of :func:`towcable.output.fmu.export_fmu`."""
    import casadi as ca

    n = lm.A.shape[0]
    x0 = lm.operating_point.state
    rows = [lm.outputs.index(o) for o in TIP]
    y0 = np.real(np.asarray(lm.output_map(x0)))[rows]
    x, u, p = ca.SX.sym("x", n), ca.SX.sym("u", 2), ca.SX.sym("p", len(PARAMETERS))
    dx = x - ca.DM(x0)
    xdot = ca.mtimes(ca.DM(lm.A), dx) + ca.mtimes(ca.DM(lm.B), u)
    y = p + ca.mtimes(ca.DM(lm.C[rows]), dx) + ca.mtimes(ca.DM(lm.D[rows]), u)
    return {"states": tuple(lm.states), "parameters": tuple(PARAMETERS),
            "values": [float(v) for v in y0], "units": dict(PARAMETERS),
            "start": [float(v) for v in x0], **write_model_code(x, u, p, xdot, y, folder),
            "state_units": {s: state_units(s) for s in lm.states},
            "description": (f"the cable's linearisation at the steady tow, reduced by "
                            f"balanced truncation to {n} states "
                            f"(error bound {lm.reduction.error_bound:.3g})"
                            if lm.reduction is not None else "a linear model")}
