"""Case files: TOML in, :class:`~towcable.case.case.Case` out, and back.

Every problem becomes a :class:`CaseFileError` whose message is one line naming the file,
the key, the value and what is allowed.  Validation is strict: a string is not a number,
``true`` is not a mass, an unknown key is an error rather than a silently ignored typo.

An input schedule is written either as segments ``[[t_start, t_end, value], ...]`` or as
the path of a CSV file (relative to the case file) with columns time [s] and value
[m/s^2]; a header row is allowed.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from towcable.case.case import Case, validate_case
from towcable.case.errors import SCHEDULE_KEYS, CaseFileError, TowcableError
from towcable.case.errors import describe_error as _describe
from towcable.case.maneuver import Segments, Table, read_schedule_csv

__all__ = ["CASE_SECTIONS", "SCHEDULE_KEYS", "CaseFileError", "case_to_toml",
           "describe_error", "load_case", "parse_case", "read_schedule_csv", "schedule_text",
           "validate_case"]

#: The sections of a case file, in the order ``towcable params`` writes them.
CASE_SECTIONS = ("payload", "cable", "environment", "tow", "matching", "singlelink",
                 "multilink", "maneuver", "control", "plan")


def describe_error(exc: ValidationError) -> str:
    """One line for the first error of a case's validation: key, value, what is allowed."""
    return _describe(exc, Case)


def read_text(path: str | Path, what: str, error: type[TowcableError] = CaseFileError
              ) -> str:
    """The UTF-8 text of ``path`` (a ``what``); a missing or unreadable file is one
    ``error`` line naming it."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{path}: {what} not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read {what} ({exc})") from None


def read_toml(path: str | Path, what: str = "case file") -> tuple[str, dict[str, Any]]:
    """The text and data of a TOML file; every failure is one ``CaseFileError`` line."""
    path = Path(path)
    text = read_text(path, what)
    try:
        return text, tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"{path}: invalid TOML: {exc}") from None


def load_case(path: str | Path) -> Case:
    """Read and validate a TOML case file; missing keys take the Table 1 values."""
    path = Path(path)
    _, data = read_toml(path)
    return validate_case(data, str(path), path.parent)


def parse_case(text: str, source: Path | None = None) -> Case:
    """Validate TOML text as a case; CSV schedules are read relative to ``source``."""
    name = str(source) if source is not None else "<case>"
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"{name}: invalid TOML: {exc}") from None
    base = source.parent if source is not None else Path.cwd()
    return validate_case(data, name, base)


def schedule_text(schedule: Segments | Table) -> str:
    """A schedule as a user writes it in a case file: segments or the CSV path."""
    if isinstance(schedule, Table):
        return json.dumps(schedule.source)
    return "[" + ", ".join(f"[{a!r}, {b!r}, {c!r}]" for a, b, c in schedule.segments) + "]"


def case_to_toml(case: Case) -> str:
    """The case as an editable TOML file, one key per line, units in comments."""
    lines = ["# towcable case file (SI units). Every key is optional; Table 1 is the default.", ""]
    for section in CASE_SECTIONS:
        _table(lines, section, getattr(case, section))
    return "\n".join(lines)


def _table(lines: list[str], name: str, model: BaseModel) -> None:
    """One TOML table (and its sub-tables after it)."""
    lines.append(f"[{name}]")
    nested: list[tuple[str, BaseModel]] = []
    for field_name, field in type(model).model_fields.items():
        value = getattr(model, field_name)
        comment = field.description or ""
        if isinstance(value, Segments | Table):
            text = schedule_text(value)
            unit = "deg/s" if field_name == "turn_rate" else "m/s^2"
            comment = (f"[[t_start s, t_end s, {unit}], ...] or a CSV path"
                       if isinstance(value, Segments) else f"CSV of time [s], value [{unit}]")
        elif isinstance(value, BaseModel):
            nested.append((f"{name}.{field_name}", value))
            continue
        elif value is None:  # TOML has no null: leave the key out, shown as a comment
            lines.append(f"# {field_name} = (not set)" + (f"  # {comment}" if comment else ""))
            continue
        elif isinstance(value, bool):
            text = "true" if value else "false"
        elif isinstance(value, str | tuple | list):
            text = json.dumps(value)
        else:
            text = repr(value)
        lines.append(f"{field_name} = {text}" + (f"  # {comment}" if comment else ""))
    lines.append("")
    for sub, value in nested:
        _table(lines, sub, value)
