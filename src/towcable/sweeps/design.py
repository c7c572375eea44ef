"""Sweep files and their sample designs.

A sweep file is a case file (its sections give the base case) plus a ``[sweep]`` section:

```toml
[sweep]
run = "equilibrium"     # "equilibrium" | "simulate" | "match"
model = "multi"         # for equilibrium and simulate
batch = 4               # samples per task sent to a worker
[sweep.grid]            # full factorial over case keys, by dotted name
"tow.speed" = [30.0, 45.0, 60.0]
[sweep.random]          # optional Monte Carlo over further keys
samples = 200
seed = 7
method = "lhs"          # or "random"
"payload.drag_coefficient" = { distribution = "normal", mean = 0.47, std = 0.05 }
```

With both a grid and a random part, every grid point is combined with every random
sample.  Every sample's case is validated before any work starts; a bad value is one
line naming the key and the sample.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from towcable.case.case import Case, validate_case
from towcable.case.errors import CaseFileError, InputError, describe_error


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class Normal(_Frozen):
    """A normal distribution of a swept quantity (mean, standard deviation)."""
    distribution: Literal["normal"]
    mean: float
    std: float = Field(gt=0)


class Uniform(_Frozen):
    """A uniform distribution of a swept quantity (low, high)."""
    distribution: Literal["uniform"]
    low: float
    high: float

    @model_validator(mode="after")
    def _ordered(self) -> Uniform:
        if not self.low < self.high:
            raise InputError(f"low = {self.low} must be below high = {self.high}")
        return self


Distribution = Annotated[Normal | Uniform, Field(discriminator="distribution")]


class RandomDesign(BaseModel):
    """Random or Latin-hypercube samples of the distributions."""
    model_config = ConfigDict(frozen=True, extra="allow", allow_inf_nan=False)

    samples: int = Field(gt=0, le=1_000_000)
    seed: int = 0
    method: Literal["lhs", "random"] = "lhs"

    def distributions(self) -> dict[str, Normal | Uniform]:
        """The dotted keys and their distributions (the extra keys of the table)."""
        out: dict[str, Normal | Uniform] = {}
        for key, value in (self.model_extra or {}).items():
            if not isinstance(value, Mapping):
                raise InputError(f"'{key}' must be a table such as {{ distribution = "
                                 "\"normal\", mean = ..., std = ... }")
            kind = value.get("distribution")
            if kind not in ("normal", "uniform"):
                raise InputError(f"'{key}'.distribution = {kind!r}: must be normal or uniform")
            try:
                out[key] = (Normal.model_validate(value, strict=True) if kind == "normal"
                            else Uniform.model_validate(value, strict=True))
            except ValidationError as exc:
                raise InputError(f"'{key}': {describe_error(exc)}") from None
        if not out:
            raise InputError("no keys to sample: add e.g. \"payload.mass\" = "
                             "{ distribution = \"uniform\", low = 150.0, high = 250.0 }")
        return out


class SweepSettings(_Frozen):
    """The ``[sweep]`` section: the run kind, the design and the batch size."""
    run: Literal["equilibrium", "simulate", "match", "gusts"] = "equilibrium"
    model: Literal["single", "improved", "multi"] = "multi"
    batch: int = Field(4, ge=1, le=10_000, description="samples per task")
    grid: dict[str, list[Any]] = {}
    random: RandomDesign | None = None

    @model_validator(mode="after")
    def _something(self) -> SweepSettings:
        if not self.grid and self.random is None:
            raise InputError("nothing to sweep: give [sweep.grid] and/or [sweep.random]")
        for key, values in self.grid.items():
            if not values:
                raise InputError(f"grid '{key}' is empty")
        return self


def _set(changes: dict[str, Any], dotted: str, value: Any) -> None:
    node = changes
    parts = dotted.split(".")
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value


def samples(settings: SweepSettings) -> list[dict[str, Any]]:
    """Every sample as ``{dotted key: value}``, in sample_id order (reproducible)."""
    grid_keys = list(settings.grid)
    points = [dict(zip(grid_keys, combo, strict=True))
              for combo in itertools.product(*(settings.grid[k] for k in grid_keys))] or [{}]
    draws: list[dict[str, Any]] = [{}]
    if settings.random is not None:
        dists = settings.random.distributions()
        keys = list(dists)
        n = settings.random.samples
        if settings.random.method == "lhs":
            from scipy.stats import qmc

            unit = qmc.LatinHypercube(d=len(keys), seed=settings.random.seed).random(n)
        else:
            unit = np.random.default_rng(settings.random.seed).random((n, len(keys)))
        from scipy.stats import norm

        columns = {}
        for j, key in enumerate(keys):
            d = dists[key]
            columns[key] = (d.mean + d.std * norm.ppf(unit[:, j]) if isinstance(d, Normal)
                            else d.low + (d.high - d.low) * unit[:, j])
        draws = [{k: float(columns[k][i]) for k in keys} for i in range(n)]
    return [{**p, **d} for p in points for d in draws]


def sample_case(base: Case, sample: Mapping[str, Any], sample_id: int) -> Case:
    """The case of one sample; a bad value names the key and the sample."""
    changes: dict[str, Any] = {}
    for key, value in sample.items():
        _set(changes, key, value)
    try:
        return base.updated(changes)
    except CaseFileError as exc:
        raise CaseFileError(f"sample {sample_id}: {exc}") from None


def load_sweep(path: str | Path) -> tuple[Case, SweepSettings, str]:
    """The base case, the sweep and its text (for the fingerprint) of a sweep file."""
    from towcable.case.config import read_toml

    path = Path(path)
    text, data = read_toml(path, "sweep file")
    sweep = data.pop("sweep", None)
    if sweep is None:
        raise CaseFileError(f"{path}: no [sweep] section")
    base = validate_case(data, str(path), path.parent)
    try:
        settings = SweepSettings.model_validate(sweep)
        settings.random.distributions() if settings.random is not None else None
    except ValidationError as exc:
        message = describe_error(exc)
        raise CaseFileError(f"{path}: sweep.{message}") from None
    except ValueError as exc:
        raise CaseFileError(f"{path}: sweep.random: {exc}") from None
    return base, settings, text


def fingerprint(base: Case, settings: SweepSettings,
                context: Mapping[str, str] | None = None) -> dict[str, Any]:
    """What a results folder belongs to: the base case and the sweep (and the tasks'
    context, if any), with a hash."""
    content: dict[str, Any] = {"case": base.model_dump(mode="json"),
                               "sweep": settings.model_dump(mode="json")}
    if context:
        content["context"] = dict(context)
    digest = hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()
    return {"sha256": digest, **content}


def differences(old: Mapping[str, Any], new: Mapping[str, Any], prefix: str = ""
                ) -> list[str]:
    """Dotted keys whose values differ between two nested mappings."""
    keys = sorted(set(old) | set(new))
    out: list[str] = []
    for key in keys:
        a, b = old.get(key), new.get(key)
        name = f"{prefix}{key}"
        if isinstance(a, Mapping) and isinstance(b, Mapping):
            out += differences(a, b, name + ".")
        elif a != b:
            out.append(name)
    return out


#: Units of the figures' name suffixes (``max_top_tension_N``, ``speed_m_s``, ...).
_SUFFIX_UNITS = (("_percent", "% of L"), ("_m_s", "m/s"), ("_deg", "deg"), ("_N", "N"),
                 ("_s", "s"), ("_m", "m"))


def quantity_label(name: str) -> str:
    """An axis label with its unit: a swept key from the case schema's description
    (``tow.speed`` -> ``tow.speed [m/s]``), a figure from its name's suffix
    (``max_top_tension_N`` -> ``max top tension [N]``)."""
    if "." in name:
        model: Any = Case
        field = None
        for part in name.split("."):
            fields = getattr(model, "model_fields", {})
            if part not in fields:
                return name
            field = fields[part]
            model = field.annotation
        description = (field.description or "") if field is not None else ""
        unit = description[description.rfind("["):] if description.endswith("]") else ""
        return f"{name} {unit}".strip()
    for suffix, unit in _SUFFIX_UNITS:
        if name.endswith(suffix):
            return f"{name.removesuffix(suffix).replace('_', ' ')} [{unit}]"
    return name
