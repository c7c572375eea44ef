"""Hand-over formats: node histories as NetCDF, the cable as a MoorDyn input file.

* :func:`node_dataset` / :func:`write_netcdf` — a multi-link run's node positions,
  velocities and element tensions as an ``xarray.Dataset`` with dimensions ``time``,
  ``node`` (0 is the aircraft) and ``element`` (0 at the aircraft), CF-style units and
  long names, the tip time series beside them and the case (JSON) as a global attribute;
  written compressed (zlib) through netCDF4, readable by ``xarray.open_dataset`` without
  towcable.
* :func:`moordyn_file` — the MoorDyn v2 input file of the same cable in air
  (:mod:`towcable.output.crosscheck`'s translation) with a header that states the conventions.

xarray is imported only here, and only when a NetCDF file is asked for.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from towcable.case.case import Case
from towcable.case.errors import InputError
from towcable.output.crosscheck import moordyn_input
from towcable.simulation.result import Result, Writer, write_outputs

NODE_VARIABLES = {
    "behind": ("m", "node position behind the aircraft (aircraft frame)"),
    "below": ("m", "node position below the aircraft (aircraft frame)"),
    "behind_rate": ("m s-1", "rate of the node position behind the aircraft"),
    "below_rate": ("m s-1", "rate of the node position below the aircraft"),
}
TIP_VARIABLES = {
    "tip_behind": ("m", "payload position behind the aircraft"),
    "tip_below": ("m", "payload position below the aircraft"),
    "speed": ("m s-1", "aircraft airspeed"),
    "cable_length": ("m", "deployed cable length"),
    "top_tension": ("N", "tension of the element at the aircraft"),
}


def node_dataset(result: Result, case: Case) -> Any:
    """The run as an ``xarray.Dataset`` (needs a run with ``store_nodes``)."""
    xr = _xarray()

    if result.nodes is None:
        raise InputError("this run kept no node histories; run it with store_nodes=True "
                         "(towcable simulate --model multi --nodes)")
    nodes = result.nodes
    coords = {"time": ("time", result.t, {"units": "s", "long_name": "time"}),
              "node": ("node", np.arange(nodes.behind.shape[1]),
                       {"long_name": "node index, 0 = aircraft, last = payload"}),
              "element": ("element", np.arange(nodes.tension.shape[1]),
                          {"long_name": "element index, 0 = at the aircraft"})}
    data: dict[str, Any] = {
        name: (("time", "node"), getattr(nodes, name), {"units": unit, "long_name": text})
        for name, (unit, text) in NODE_VARIABLES.items()}
    data["tension"] = (("time", "element"), nodes.tension,
                       {"units": "N", "long_name": "element tension (NaN: no element)"})
    for name, (unit, text) in TIP_VARIABLES.items():
        if name in result.outputs:
            data[name] = (("time",), np.asarray(result[name]),
                          {"units": unit, "long_name": text})
    attrs = {"title": f"towcable {result.model} run", "Conventions": "CF-1.8",
             "source": "towcable", "model": result.model,
             "success": int(result.success), "message": result.message,
             "case": json.dumps(case.model_dump(mode="json"))}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _xarray() -> Any:
    try:
        import netCDF4  # noqa: F401  (the engine)
        import xarray
    except ImportError:
        raise InputError("NetCDF output needs the 'netcdf' extra: "
                         "pip install 'towcable[netcdf]'") from None
    return xarray


def netcdf_writer(result: Result, case: Case) -> Writer:
    """A writer of :func:`node_dataset`, compressed (zlib), for :func:`write_outputs`."""
    dataset = node_dataset(result, case)
    encoding = {name: {"zlib": True, "complevel": 4} for name in dataset.data_vars}
    return lambda path: dataset.to_netcdf(path, engine="netcdf4", encoding=encoding)


def write_netcdf(result: Result, case: Case, path: str | Path) -> Path:
    """Write :func:`node_dataset` compressed to ``path``, whole or not at all."""
    target = Path(path)
    write_outputs(target.parent, {target.name: netcdf_writer(result, case)},
                  run_folder=False)
    return target


def moordyn_file(case: Case, time_step: float = 2e-3, time_scheme: str = "RK2") -> str:
    """The MoorDyn v2 input file of the case's cable in air, with a header on conventions."""
    law = case.multilink
    matches = law.drag_evaluation == "nodes" and law.tangential_area == "perimeter" \
        and law.drag_magnitude == "normal"
    header = [
        "towcable export: the towed cable in air, as a MoorDyn v2 input file.",
        "Conventions: the 'water' is air (rho = air density); the aircraft is the coupled "
        f"point 1, {10.0:g} m below the surface z = 0; the payload is free point 2 with "
        "CdA = A C_d and no volume; the line's mass per length is raised by rho A so that "
        "MoorDyn's buoyancy cancels; no added mass; BA = c L / n (per unit strain rate).",
        "MoorDyn lumps drag at nodes on half the unstrained lengths with the tangential "
        "coefficient on the wetted perimeter (towcable: drag_evaluation = nodes, "
        "tangential_area = perimeter, drag_magnitude = normal)"
        + ("; this case uses exactly that." if matches else
           f"; this case uses drag_evaluation = {law.drag_evaluation}, tangential_area = "
           f"{law.tangential_area}, drag_magnitude = {law.drag_magnitude}, so MoorDyn's "
           "cable will differ slightly."),
        "Drive point 1 along x at the tow speed (coupled); start from MoorDyn's own "
        "initial condition and spin the tow up before comparing.",
    ]
    body = moordyn_input(case, time_step, time_scheme)
    return "\n".join(f"# {line}" if k else line for k, line in enumerate(
        [body.splitlines()[0], *header])) + "\n" + "\n".join(body.splitlines()[1:]) + "\n"
