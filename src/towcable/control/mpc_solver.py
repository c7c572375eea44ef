"""The MPC's NLP solver (:mod:`towcable.control.mpc`): CasADi's IPOPT or its SQP method
with a QP solver, optionally JIT-compiled in a temporary folder that goes with it."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import weakref
from typing import Any


def nlp_solver(ca: Any, problem: dict[str, Any], kind: str, max_iterations: int,
            jit: bool = False) -> Any:
    """The NLP solver of the MPC; with ``jit`` its C code is compiled in a temporary folder
    that is removed when the solver goes (nothing is written where the user runs)."""
    if not jit:
        return solver_for(ca, problem, kind, max_iterations, {})
    folder = tempfile.mkdtemp(prefix="towcable-jit-")
    previous = ca.GlobalOptions.getTempWorkDir()
    ca.GlobalOptions.setTempWorkDir(folder + os.sep)
    try:
        # CasADi writes the generated C in the working folder whatever its temporary one
        with contextlib.chdir(folder):
            solver = solver_for(ca, problem, kind, max_iterations, JIT_OPTIONS)
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)
        raise
    finally:
        ca.GlobalOptions.setTempWorkDir(previous)
    weakref.finalize(solver, shutil.rmtree, folder, True)
    return solver


#: CasADi's shell JIT; its folder (the generated C, the library) goes with the solver.
#: -O1: the calibrated MPC compiles in 9.0 s instead of 11.0 s at -O2, and solves as fast.
JIT_OPTIONS = {"jit": True, "compiler": "shell", "jit_cleanup": False,
               "jit_options": {"flags": ["-O1"], "verbose": False}}


def solver_for(ca: Any, problem: dict[str, Any], kind: str, max_iterations: int,
            jit_options: dict[str, Any]) -> Any:
    compiled = dict(jit_options)
    # a trial step into a singular state (a NaN in a line search) is the solver's to
    # reject; its warning would reach the user's terminal at every sample
    compiled["show_eval_warnings"] = False
    if kind in ("sqp", "qrqp"):  # piqp: interior point, flat in time when bounds activate
        qp = {"qpsol": "piqp", "qpsol_options": {"error_on_fail": False}} if kind == "sqp" \
            else {"qpsol": "qrqp", "qpsol_options": {"print_iter": False, "print_header":
                                                     False, "error_on_fail": False}}
        return ca.nlpsol("mpc", "sqpmethod", problem, {
            **compiled, **qp, "print_header": False, "print_iteration": False,
            "print_time": False, "print_status": False, "max_iter": max_iterations,
            "error_on_fail": False})
    return ca.nlpsol("mpc", "ipopt", problem, {**compiled,
        "print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
        "ipopt.max_iter": max_iterations, "ipopt.tol": 1e-8,
        "ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-9,
        "ipopt.warm_start_mult_bound_push": 1e-9, "ipopt.mu_init": 1e-3,
        "error_on_fail": False})
