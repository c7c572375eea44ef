"""Case files: TOML in, :class:`~towcable.case.Case` out, and back.

Every problem becomes a :class:`CaseFileError` whose message is one line naming the file,
the key, the value and what is allowed.  Validation is strict: a string is not a number,
``true`` is not a mass, an unknown key is an error rather than a silently ignored typo.

An input schedule is written either as segments ``[[t_start, t_end, value], ...]`` or as
the path of a CSV file (relative to the case file) with columns time [s] and value
[m/s^2]; a header row is allowed.
"""

from __future__ import annotations

import csv
import json
import math
import tomllib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from towcable.case import Case
from towcable.maneuver import Segments, Table

SCHEDULE_KEYS = ("aircraft_acceleration", "reel_acceleration")


class CaseFileError(ValueError):
    """A case file that cannot be used; the message is one line for the user."""


def load_case(path: str | Path) -> Case:
    """Read and validate a TOML case file; missing keys take the Table 1 values."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CaseFileError(f"{path}: case file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseFileError(f"{path}: cannot read case file ({exc})") from None
    return parse_case(text, source=path)


def parse_case(text: str, source: Path | None = None) -> Case:
    """Validate TOML text as a case; CSV schedules are read relative to ``source``."""
    name = str(source) if source is not None else "<case>"
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"{name}: invalid TOML: {exc}") from None
    base = source.parent if source is not None else Path.cwd()
    maneuver = data.get("maneuver")
    if isinstance(maneuver, dict):
        for key in SCHEDULE_KEYS:
            if key in maneuver:
                maneuver[key] = _schedule_data(maneuver[key], key, base, name)
    return validate_case(data, name)


def validate_case(data: dict[str, Any], name: str = "<case>") -> Case:
    """Validate nested plain data (as from TOML or JSON) strictly as a case."""
    try:
        # JSON round trip: strict mode then accepts arrays for tuples, and nothing else
        # is coerced (no "9" for 9, no true for 1.0).
        return Case.model_validate_json(json.dumps(data, allow_nan=True), strict=True)
    except ValidationError as exc:
        raise CaseFileError(f"{name}: {describe_error(exc)}") from None


def describe_error(exc: ValidationError) -> str:
    """One line for the first error: key, value, what is allowed."""
    err = exc.errors()[0]
    loc = [str(p) for p in err["loc"]]
    # Drop the discriminator tag pydantic inserts after a schedule's key.
    for i, part in enumerate(loc[:-1]):
        if part in SCHEDULE_KEYS and loc[i + 1] in ("segments", "table"):
            del loc[i + 1]
            break
    key = ".".join(loc)
    message = err["msg"].removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        allowed = _allowed_keys(loc[:-1])
        return f"unknown key '{key}'; allowed keys here: {allowed}"
    if err["type"] in ("finite_number",):
        return f"{key} = {err['input']}: must be a finite number"
    if not key:
        return message
    if isinstance(err.get("input"), dict | list):
        return f"{key}: {message}"
    return f"{key} = {err.get('input')!r}: {message}"


def _allowed_keys(loc: list[str]) -> str:
    model: type[BaseModel] = Case
    for part in loc:
        field = model.model_fields.get(part)
        annotation = field.annotation if field is not None else None
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            model = annotation
        else:
            return "(see towcable params)"
    return ", ".join(model.model_fields)


def _schedule_data(value: Any, key: str, base: Path, name: str) -> Any:
    if isinstance(value, str):
        try:
            return read_schedule_csv(base / value, key).model_dump()
        except CaseFileError as exc:
            raise CaseFileError(f"{name}: {exc}") from None
    if isinstance(value, list):
        return {"kind": "segments", "segments": value}
    raise CaseFileError(
        f"{name}: maneuver.{key} = {value!r}: must be a list of [t_start, t_end, value] "
        "segments or the path of a CSV file"
    )


def read_schedule_csv(path: Path, key: str = "schedule") -> Table:
    """Read a two-column CSV (time [s], value [m/s^2]) into a :class:`Table`."""
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            rows = [r for r in csv.reader(handle) if r and not r[0].lstrip().startswith("#")]
    except OSError as exc:
        raise CaseFileError(f"maneuver.{key}: cannot read CSV '{path}' ({exc})") from None
    if rows and not _is_number(rows[0][0]):
        rows = rows[1:]  # header
    times: list[float] = []
    values: list[float] = []
    for number, row in enumerate(rows, start=1):
        if len(row) < 2 or not (_is_number(row[0]) and _is_number(row[1])):
            raise CaseFileError(
                f"maneuver.{key}: CSV '{path}' data row {number} = {row!r}; "
                "each row must be two finite numbers: time [s], acceleration [m/s^2]"
            )
        times.append(float(row[0]))
        values.append(float(row[1]))
    try:
        return Table(time=tuple(times), value=tuple(values), source=str(path))
    except ValidationError as exc:
        raise CaseFileError(
            f"maneuver.{key}: CSV '{path}': {describe_error(exc)}"
        ) from None


def _is_number(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def case_to_toml(case: Case) -> str:
    """The case as an editable TOML file, one key per line, units in comments."""
    lines = ["# towcable case file (SI units). Every key is optional; Table 1 is the default.", ""]
    for section in ("payload", "cable", "environment", "tow", "matching", "multilink", "maneuver"):
        model: BaseModel = getattr(case, section)
        lines.append(f"[{section}]")
        for field_name, field in type(model).model_fields.items():
            value = getattr(model, field_name)
            if isinstance(value, Segments):
                text = "[" + ", ".join(f"[{a!r}, {b!r}, {c!r}]" for a, b, c in value.segments) + "]"
                comment = "[[t_start s, t_end s, m/s^2], ...] or a CSV path"
            elif isinstance(value, Table):
                text = json.dumps(value.source)
                comment = "CSV of time [s], acceleration [m/s^2]"
            elif isinstance(value, str):
                text = json.dumps(value)
                comment = field.description or ""
            else:
                text = repr(value)
                comment = field.description or ""
            lines.append(f"{field_name} = {text}" + (f"  # {comment}" if comment else ""))
        lines.append("")
    return "\n".join(lines)
