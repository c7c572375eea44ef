"""Error types shared across layers, and the one-line wording of validation errors.

Kept light: the CLI imports it up front, before it knows which command runs, so it
imports nothing (pydantic only for type checking; its classes arrive with the error).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from pydantic import BaseModel, ValidationError

#: Schedule keys: pydantic puts a discriminator tag after them in error locations.
SCHEDULE_KEYS = ("aircraft_acceleration", "reel_acceleration")


class TowcableError(Exception):
    """The base of every error towcable raises on purpose: its message is one line for
    the user (the CLI prints it and exits 2, or 1 for a :class:`RunError`)."""


class InputError(TowcableError, ValueError):
    """A value given to towcable (an argument, an option, a combination) that is not
    allowed; the message names it, its value and what is allowed."""


class CaseFileError(InputError):
    """A case (file or Python data) that cannot be used; the message is one line naming
    the key, the value and what is allowed."""


class OperatingPointError(InputError):
    """A model with no operating point for this case (no static shape, or a matching that
    is undefined); one line for the user."""


class CalibrationError(InputError):
    """A calibration file that cannot be used for this case; one line for the user."""


class RunError(TowcableError, RuntimeError):
    """A run or a solve that failed numerically (an integrator that gave up, every seed
    of a study failed); reported as such, never as a result."""


def describe_error(exc: ValidationError, root: type[BaseModel] | None = None) -> str:
    """One line for the first error of ``exc``: key, value, what is allowed.

    ``root`` is the model validated (to list the allowed keys of an unknown one).
    """
    err = exc.errors()[0]
    loc = [str(p) for p in err["loc"]]
    for i, part in enumerate(loc[:-1]):
        if part in SCHEDULE_KEYS and loc[i + 1] in ("segments", "table"):
            del loc[i + 1]
            break
    key = ".".join(loc)
    message = err["msg"].removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        allowed = _allowed_keys(root, loc[:-1]) if root is not None else "(see towcable params)"
        return f"unknown key '{key}'; allowed keys here: {allowed}"
    if err["type"] in ("finite_number",):
        return f"{key} = {err['input']}: must be a finite number"
    if not key:
        return message
    if isinstance(err.get("input"), dict | list | tuple):
        return f"{key}: {message}"
    return f"{key} = {err.get('input')!r}: {message}"


def _allowed_keys(model: type[BaseModel], loc: list[str]) -> str:
    import typing

    import pydantic

    for part in loc:
        field = model.model_fields.get(part)
        annotation = field.annotation if field is not None else None
        # an optional section (``Turbulence | None``) lists the section's keys
        annotation = next((a for a in (annotation, *typing.get_args(annotation))
                           if isinstance(a, type) and issubclass(a, pydantic.BaseModel)),
                          annotation)
        if isinstance(annotation, type) and issubclass(annotation, pydantic.BaseModel):
            model = annotation
        else:
            return "(see towcable params)"
    return ", ".join(model.model_fields)
