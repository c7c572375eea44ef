"""Simulation results: labelled time series with explicit success, status and message.

A :class:`Result` is immutable.  It exports itself to CSV and to a JSON-ready summary;
:func:`write_outputs` writes a set of files into a folder whole or not at all.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import IntEnum
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from towcable.kernels import slack_events as ev

FloatArray = NDArray[np.float64]


class Status(IntEnum):
    """Why a run ended (0 is success)."""

    SUCCESS = 0
    INTEGRATOR_FAILED = -1
    NON_FINITE = -2
    SLACK = -3
    NO_OPERATING_POINT = -4
    CONTROLLER_FAILED = -5
    MPC_FAILED = -6  # more of the MPC's solves failed than its budget allows
    #: the state left what the model or plant can fly (a pendulum's singular angles, a
    #: wing that stalls, a bank past its limit, a cable reeled in past its top element)
    OUT_OF_DOMAIN = -7


#: CSV column of each output, with its unit in the name.
CSV_COLUMNS: dict[str, tuple[str, float]] = {
    "tip_behind": ("tip_behind_m", 1.0),
    "tip_below": ("tip_below_m", 1.0),
    "theta": ("theta_deg", 180.0 / math.pi),
    "cable_length": ("cable_length_m", 1.0),
    "chord_length": ("chord_length_m", 1.0),
    "speed": ("speed_m_s", 1.0),
    "aircraft_acceleration": ("aircraft_acceleration_m_s2", 1.0),
    "reel_acceleration": ("reel_acceleration_m_s2", 1.0),
    "reel_rate": ("reel_rate_m_s", 1.0),
    "tip_behind_rate": ("tip_behind_rate_m_s", 1.0),
    "tip_below_rate": ("tip_below_rate_m_s", 1.0),
    "p1": ("p1", 1.0),
    "top_tension": ("top_tension_N", 1.0),
    "elements": ("elements", 1.0),
    # the tow aircraft as a plant ([aircraft]): its thrust and the forces on it
    "thrust": ("thrust_N", 1.0),
    "thrust_command": ("thrust_command_N", 1.0),
    "aircraft_drag": ("aircraft_drag_N", 1.0),
    "cable_pull_behind": ("cable_pull_behind_N", 1.0),
    "cable_pull_down": ("cable_pull_down_N", 1.0),
    "cable_pull_outward": ("cable_pull_outward_N", 1.0),
    "bank": ("bank_deg", 180.0 / math.pi),
    # 3-D runs: lateral offset, path and ground-frame tracks
    "tip_lateral": ("tip_lateral_m", 1.0),
    "tip_lateral_rate": ("tip_lateral_rate_m_s", 1.0),
    "phi": ("phi_deg", 180.0 / math.pi),
    "turn_rate": ("turn_rate_deg_s", 180.0 / math.pi),
    "heading": ("heading_deg", 180.0 / math.pi),
    "aircraft_east": ("aircraft_east_m", 1.0),
    "aircraft_north": ("aircraft_north_m", 1.0),
    "payload_east": ("payload_east_m", 1.0),
    "payload_north": ("payload_north_m", 1.0),
    "payload_up": ("payload_up_m", 1.0),
    # turbulence (towcable.case.turbulence): at the aircraft and at the payload
    "gust_u": ("gust_u_m_s", 1.0),
    "gust_v": ("gust_v_m_s", 1.0),
    "gust_w": ("gust_w_m_s", 1.0),
    "payload_gust_u": ("payload_gust_u_m_s", 1.0),
    "payload_gust_v": ("payload_gust_v_m_s", 1.0),
    "payload_gust_w": ("payload_gust_w_m_s", 1.0),
    # the multi-link cable: elements slack at each sample
    "slack_elements": ("slack_elements", 1.0),
}


@dataclass(frozen=True)
class NodeHistory:
    """Every node of a multi-link run, aircraft first, NaN-padded when the reel re-meshes
    (SI: m, m/s, N).  Arrays are ``(n_t, n_nodes)``; ``tension`` is ``(n_t, n_elements)``,
    element 0 at the aircraft."""

    behind: FloatArray
    below: FloatArray
    behind_rate: FloatArray
    below_rate: FloatArray
    tension: FloatArray
    right: FloatArray | None = None  # 3-D runs: to the right of the flight direction
    right_rate: FloatArray | None = None


@dataclass(frozen=True)
class Result:
    """One model's run through one maneuver.

    Attributes
    ----------
    model : str
        Which model ran (``single``, ``multi``, ``improved``, ``exact``...).
    t : (n_t,) array
        Sample times [s].
    outputs : mapping of str to (n_t,) arrays
        Named outputs in SI (see :data:`towcable.systems.COMMON_OUTPUTS`).
    success, status, message
        As in :func:`scipy.integrate.solve_ivp`; a non-finite state, or a slack element
        with ``multilink.slack = "fail"`` (not the default), is a failure, with the
        samples up to it kept for inspection.
    nodes : NodeHistory or None
        Multi-link node positions, velocities and element tensions (``store_nodes``).
    """

    model: str
    t: FloatArray
    outputs: Mapping[str, FloatArray]
    success: bool
    status: Status
    message: str
    nfev: int = 0
    wall_time: float = 0.0
    nodes: NodeHistory | None = None
    final_state: FloatArray | None = field(default=None, repr=False)
    #: slack located in time by the integrator (the cable's compiled methods), or None
    slack: SlackEvents | None = None

    @classmethod
    def failure(cls, model: str, status: Status, message: str) -> Result:
        """A run that could not start (no samples), e.g. no operating point."""
        return cls(model=model, t=np.zeros(0), outputs={}, success=False, status=status,
                   message=message)

    def __getitem__(self, name: str) -> FloatArray:
        return self.outputs[name]

    @property
    def tip_behind(self) -> FloatArray:
        """Tip position behind the aircraft [m]."""
        return self.outputs["tip_behind"]

    @property
    def tip_below(self) -> FloatArray:
        """Tip position below the aircraft [m]."""
        return self.outputs["tip_below"]

    def csv_text(self, nodes: bool = False) -> str:
        """The time series as CSV, one column per output, units in the names."""
        columns: list[tuple[str, FloatArray]] = [("t_s", self.t)]
        for key, (name, scale) in CSV_COLUMNS.items():
            if key in self.outputs:
                columns.append((name, np.asarray(self.outputs[key]) * scale))
        if nodes and self.nodes is not None:
            for j in range(self.nodes.behind.shape[1]):
                columns.append((f"node{j}_behind_m", self.nodes.behind[:, j]))
                if self.nodes.right is not None:
                    columns.append((f"node{j}_lateral_m", self.nodes.right[:, j]))
                columns.append((f"node{j}_below_m", self.nodes.below[:, j]))
        return table_csv(columns)

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary: status, initial and final tip, extremes."""
        behind, below = self.tip_behind, self.tip_below
        out: dict[str, Any] = {
            "model": self.model,
            "success": self.success,
            "status": int(self.status),
            "message": self.message,
            "duration_s": float(self.t[-1] - self.t[0]) if self.t.size else 0.0,
            "samples": int(self.t.size),
            "rhs_evaluations": self.nfev,
            "wall_time_s": self.wall_time,
        }
        if self.t.size:
            out.update({
                "initial_tip_behind_m": float(behind[0]),
                "initial_tip_below_m": float(below[0]),
                "final_tip_behind_m": float(behind[-1]),
                "final_tip_below_m": float(below[-1]),
                "max_tip_behind_m": float(np.max(behind)),
                "min_tip_below_m": float(np.min(below)),
            })
            if "top_tension" in self.outputs:
                out["max_top_tension_N"] = float(np.max(self.outputs["top_tension"]))
            if self.slack is not None:
                out.update(self.slack.summary())
            elif "slack_elements" in self.outputs:
                out.update(slack_summary(self.t, self.outputs["min_strain"],
                                         self.outputs["max_tension"]))
        return out


@dataclass(frozen=True)
class SlackEvents:
    """Slack as the integrator located it (:mod:`towcable.kernels.slack_events`), at its
    own steps, so independent of the output interval: the first slack instant [s] (None:
    the cable never went slack), how long any element was slack [s], and the largest
    element tension after the first slack [N] and when [s]."""

    first_slack_s: float | None
    slack_time_s: float
    peak_snap_tension_N: float | None
    peak_snap_time_s: float | None

    @classmethod
    def from_monitor(cls, monitor: FloatArray) -> SlackEvents:
        """From a run's monitor array."""
        first = float(monitor[ev.FIRST])
        if math.isnan(first):
            return cls(None, 0.0, None, None)
        peak_time = float(monitor[ev.PEAK_TIME])
        return cls(first, float(monitor[ev.SLACK_TIME]), float(monitor[ev.PEAK]),
                   None if math.isnan(peak_time) else peak_time)

    def summary(self) -> dict[str, float | None]:
        """The summary's slack keys."""
        return {"slack_time_s": self.slack_time_s, "first_slack_s": self.first_slack_s,
                "peak_snap_tension_N": self.peak_snap_tension_N,
                "peak_snap_time_s": self.peak_snap_time_s}


def slack_summary(t: FloatArray, min_strain: FloatArray, max_tension: FloatArray
                  ) -> dict[str, float | None]:
    """From output samples, for a run whose integrator does not locate slack (scipy's
    methods): ``slack_time_s`` (how long any element was slack, from the smallest
    strain's crossings of zero, linear between samples), ``first_slack_s`` and
    ``peak_snap_tension_N`` (the largest element tension after the first slack sample);
    the last two are None for a cable that never went slack."""
    t = np.asarray(t, dtype=float)
    e = np.asarray(min_strain, dtype=float)
    slack = e < 0.0
    if not np.any(slack):
        return {"slack_time_s": 0.0, "first_slack_s": None, "peak_snap_tension_N": None,
                "peak_snap_time_s": None}
    total = 0.0
    for k in range(t.size - 1):
        a, b, dt = e[k], e[k + 1], t[k + 1] - t[k]
        if a < 0.0 and b < 0.0:
            total += dt
        elif (a < 0.0) != (b < 0.0):  # one crossing: the slack part of the interval
            total += dt * (-min(a, b)) / abs(b - a)
    first = int(np.argmax(slack))
    if first > 0:  # the crossing before the first slack sample
        a, b = e[first - 1], e[first]
        start = t[first - 1] + (t[first] - t[first - 1]) * a / (a - b)
    else:
        start = t[0]
    peak = first + int(np.argmax(max_tension[first:]))
    return {"slack_time_s": float(total), "first_slack_s": float(start),
            "peak_snap_tension_N": float(max_tension[peak]), "peak_snap_time_s": float(t[peak])}


def table_csv(columns: list[tuple[str, FloatArray]]) -> str:
    """Columns of equal length as CSV text with a header row (full float precision)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([name for name, _ in columns])
    data = np.column_stack([np.asarray(values, dtype=float) for _, values in columns])
    for row in data:
        writer.writerow([repr(float(v)) for v in row])
    return buffer.getvalue()


def json_text(data: Mapping[str, Any]) -> str:
    """JSON with NaN and infinity written as null (strict JSON)."""
    return json.dumps(_finite(data), indent=2) + "\n"


def _finite(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Mapping):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


Writer = Callable[[Path], None]


def write_file(path: str | Path, text: str | bytes) -> Path:
    """Write one file (text or bytes) whole or not at all (a temporary file renamed into
    place)."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=parent)
    try:
        if isinstance(text, bytes):
            with os.fdopen(handle, "wb") as binary:
                binary.write(text)
        else:
            with os.fdopen(handle, "w", encoding="utf-8") as stream:
                stream.write(text)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
    return path


#: The list of files a command wrote into its output folder (one name a line), so that
#: the next command into that folder removes what it does not write again.
MANIFEST = ".towcable-files"


def write_outputs(folder: str | Path, files: Mapping[str, str | bytes | Writer],
                  run_folder: bool = True) -> list[Path]:
    """Write files into ``folder`` whole or not at all.

    Everything is first written into a fresh temporary folder beside ``folder``; only when
    all files are complete are they moved in (a new folder is renamed into place in one
    step; into an existing folder each file replaces its old version atomically).  On any
    error the temporary folder is removed and ``folder`` is as it was.

    ``files`` maps file names to text, bytes, or a callable that writes the file at the
    path it is given (e.g. a matplotlib ``savefig``).  With ``run_folder`` (a command's
    output folder) the folder then holds only this run's files among towcable's: the
    files an earlier command listed in :data:`MANIFEST` and this one does not write are
    removed, and the user's other files are left alone.  ``run_folder=False`` adds files
    beside others (one figure or data file into any folder).
    """
    folder = Path(folder)
    parent = folder.parent if str(folder.parent) else Path(".")
    parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=parent))
    names = list(files)
    try:
        for name, content in files.items():
            target = staging / name
            if isinstance(content, str):
                target.write_text(content, encoding="utf-8")
            elif isinstance(content, bytes):
                target.write_bytes(content)
            else:
                content(target)
        if run_folder:
            (staging / MANIFEST).write_text("".join(f"{n}\n" for n in names),
                                            encoding="utf-8")
        if not folder.exists():
            os.replace(staging, folder)
            return [folder / name for name in names]
        if not folder.is_dir():
            raise NotADirectoryError(f"{folder} exists and is not a folder")
        stale = _listed(folder) - set(names) if run_folder else set()
        for name in names:
            os.replace(staging / name, folder / name)
        for name in stale:
            with contextlib.suppress(OSError):
                (folder / name).unlink()
        if run_folder:
            os.replace(staging / MANIFEST, folder / MANIFEST)
        return [folder / name for name in names]
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)


def _listed(folder: Path) -> set[str]:
    """The plain file names of ``folder``'s manifest (none if it has none)."""
    try:
        text = (folder / MANIFEST).read_text(encoding="utf-8")
    except OSError:
        return set()
    return {line for line in text.splitlines()
            if line and "/" not in line and line not in (".", "..")}
