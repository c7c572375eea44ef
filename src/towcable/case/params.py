"""Physical parameters of an aerial towed-cable system, in SI units.

Every object here is immutable and validated on construction (pydantic v2, frozen,
unknown keys rejected, NaN and infinity rejected).  The defaults are the paper's
Table 1 case as read in docs/equations.md; :func:`table1` returns them.

Derived quantities (cable cross-section, weight per length, axial stiffness) are
properties, so they can never disagree with the inputs.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, model_validator

from towcable.case.errors import InputError
from towcable.case.wind import WindTable, coerce_wind


class _Frozen(BaseModel):
    """Base: immutable, strict about unknown keys, no NaN or infinity."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class Payload(_Frozen):
    """The towed body (a sphere in the paper)."""

    mass: float = Field(200.0, gt=0, description="payload mass m_p [kg]")
    drag_area: float = Field(
        0.75, gt=0, description="payload reference area A = pi d_p^2 / 4 [m^2]"
    )
    drag_coefficient: float = Field(0.47, ge=0, description="payload drag coefficient C_d [-]")

    @property
    def diameter(self) -> float:
        """Equivalent sphere diameter d_p = sqrt(4 A / pi) [m]."""
        return math.sqrt(4.0 * self.drag_area / math.pi)


class Cable(_Frozen):
    """The tow cable: geometry, material and aerodynamic coefficients."""

    length: float = Field(1500.0, gt=0, description="unstrained deployed length L [m]")
    diameter: float = Field(0.002, gt=0, description="cable diameter d_c [m]")
    density: float = Field(3000.0, ge=0, description="cable material density rho_c [kg/m^3]")
    youngs_modulus: float = Field(1.2e11, gt=0, description="Young's modulus E [N/m^2]")
    damping: float = Field(
        100.0, ge=0, description="dashpot constant c_j of each element [N s/m]"
    )
    normal_drag_coefficient: float = Field(1.1, ge=0, description="normal drag C_n [-]")
    tangential_drag_coefficient: float = Field(
        0.022, ge=0, description="tangential drag C_t [-]"
    )
    elements: int = Field(9, ge=1, le=5000, description="number of multi-link elements n")

    @property
    def area(self) -> float:
        """Cross-section pi d_c^2 / 4 [m^2]."""
        return math.pi * self.diameter**2 / 4.0

    @property
    def mass_per_length(self) -> float:
        """Linear density rho_c pi d_c^2 / 4 [kg/m]."""
        return self.density * self.area

    @property
    def axial_stiffness(self) -> float:
        """EA [N]."""
        return self.youngs_modulus * self.area

    @property
    def mass(self) -> float:
        """Mass of the deployed cable [kg]."""
        return self.mass_per_length * self.length


Wind = Annotated[tuple[float, float, float] | WindTable, BeforeValidator(coerce_wind)]


def _three(value: object) -> object:
    if isinstance(value, list | tuple) and len(value) != 3:
        raise InputError(f"{list(value)}: must be 3 positive numbers [u, v, w]")
    return tuple(value) if isinstance(value, list) else value


Triple = Annotated[tuple[float, float, float], BeforeValidator(_three)]


class Turbulence(_Frozen):
    """Standard atmospheric turbulence on top of the wind (``[environment.turbulence]``).

    A frozen field (Taylor) in the air mass in three dimensions (isotropic, with the
    standards' energy spectrum), sampled by the aircraft, every cable node and the
    payload at its own place in the air mass; the intensities and scale lengths follow
    MIL-F-8785C or
    MIL-HDBK-1797 with each point's height (docs/turbulence.md, :mod:`towcable.case.turbulence`).
    Give ``intensity`` (the standards' light, moderate or severe) or ``sigma``.
    """

    model: Literal["dryden", "von_karman"] = Field(
        ..., description="the spectra: dryden (rational) or von_karman (-5/3 slope)")
    intensity: Literal["light", "moderate", "severe"] | None = Field(
        None, description="the standard's intensity: W20 = 15, 30, 45 kt below 1000 ft and "
        "the 1e-2, 1e-3, 1e-5 exceedance curves above 2000 ft")
    sigma: Triple | None = Field(
        None, description="fixed intensities [along-track u, lateral v, vertical w] m/s "
        "at every height, in place of intensity")
    scale_length: Triple | None = Field(
        None, description="fixed scale lengths [L_u, L_v, L_w] m at every height (in the "
        "edition's convention); default: the standard's at each height")
    wind_speed_20ft: float | None = Field(
        None, gt=0, description="wind speed 20 ft above ground W20 [m/s] for the "
        "low-altitude forms (default: the intensity's)")
    edition: Literal["MIL-F-8785C", "MIL-HDBK-1797"] = Field(
        "MIL-F-8785C", description="whose scale lengths: MIL-HDBK-1797's L_v and L_w are "
        "half MIL-F-8785C's (the spectra are the same)")
    seed: int = Field(0, ge=0, description="random seed: the same seed, the same field")
    resolution: float = Field(
        10.0, gt=0, le=100.0, description="horizontal sample spacing of the field [m]; "
        "wavelengths below 4x it are left out")
    layer_spacing: float = Field(
        100.0, gt=0, description="vertical spacing of the field's planes [m] (exact at the "
        "planes, a rescaled linear mix between them)")

    @model_validator(mode="after")
    def _one_intensity(self) -> Turbulence:
        for name in ("sigma", "scale_length"):
            value = getattr(self, name)
            if value is not None and not all(v > 0 for v in value):
                raise InputError(f"{name} = {list(value)}: must be 3 positive numbers "
                                 "[u, v, w]")
        if self.intensity is not None and self.sigma is not None:
            raise InputError("intensity and sigma both given: give one (sigma fixes the "
                             "intensities at every height)")
        if self.intensity is None and self.sigma is None:
            raise InputError("give intensity (light, moderate or severe) or sigma "
                             "[u, v, w] m/s")
        if self.wind_speed_20ft is not None and self.sigma is not None:
            raise InputError("wind_speed_20ft sets the low-altitude intensities; with "
                             "sigma it has nothing to set")
        return self


class Environment(_Frozen):
    """Uniform air (still by default) and uniform gravity."""

    air_density: float = Field(1.225, ge=0, description="air density rho_air [kg/m^3]")
    gravity: float = Field(9.81, ge=0, description="gravitational acceleration g [m/s^2]")
    wind: Wind = Field(
        (0.0, 0.0, 0.0),
        description="uniform wind [east, north, up] m/s, steady; or a table {time, east, "
        "north, up} (or a 4-column CSV path), linear between points, held outside",
    )
    turbulence: Turbulence | None = Field(
        None, description="standard turbulence (Dryden or von Karman) on the wind; needs "
        "tow.altitude")

    @property
    def has_wind(self) -> bool:
        """True unless the air is still at all times."""
        if isinstance(self.wind, WindTable):
            return any(any(v != 0.0 for v in c) for c in (self.wind.east, self.wind.north,
                                                          self.wind.up))
        return any(v != 0.0 for v in self.wind)

    @property
    def steady_horizontal_wind(self) -> bool:
        """True if the wind is the same at all times and horizontal (still air too): the
        air mass only drifts, so a tow flies in it as in still air."""
        return not isinstance(self.wind, WindTable) and self.wind[2] == 0.0


class Tow(_Frozen):
    """The towing aircraft: initial airspeed and its path (constant altitude).

    The aircraft starts heading east (+X of the plane model).  ``path = "circle"`` flies
    a circle of ``turn_radius`` relative to the air mass (positive: a left,
    counter-clockwise turn); ``"straight"`` flies straight unless ``[maneuver] turn_rate``
    turns it.
    """

    speed: float = Field(45.0, gt=0, description="initial airspeed U_E [m/s]")
    altitude: float | None = Field(
        None, ge=0, description="aircraft height above ground [m] (the payload is lower); "
        "needed by environment.turbulence")
    path: Literal["straight", "circle"] = Field(
        "straight", description="straight (turns only by maneuver.turn_rate) or circle")
    turn_radius: float | None = Field(
        None, description="circle radius in the air mass [m], positive for a left "
        "(counter-clockwise) turn; only with path = circle")
    payload_radius: float | None = Field(
        None, gt=0, description="orbit design: the payload's distance from the orbit's "
        "axis [m], in place of turn_radius (towcable equilibrium solves the left turn "
        "radius that gives it)")
    payload_depth: float | None = Field(
        None, gt=0, description="orbit design, with payload_radius: the payload's depth "
        "below the aircraft [m]; design_unknown is solved with the turn radius")
    design_unknown: Literal["cable_length", "speed"] = Field(
        "cable_length", description="orbit design with payload_depth: the second unknown "
        "(cable.length or tow.speed; the case's value is the first guess)")

    @model_validator(mode="after")
    def _radius_with_circle(self) -> Tow:
        if self.path == "circle":
            if self.turn_radius is not None and self.payload_radius is not None:
                raise InputError(f"turn_radius = {self.turn_radius} and payload_radius = "
                                 f"{self.payload_radius}: give one or the other")
            if self.payload_radius is None and (self.turn_radius is None
                                                or self.turn_radius == 0.0):
                raise InputError(f"turn_radius = {self.turn_radius}: path = circle needs a "
                                 "non-zero turn radius [m] (positive: left turn), or a "
                                 "payload_radius to design for")
            if self.payload_depth is not None and self.payload_radius is None:
                raise InputError(f"payload_depth = {self.payload_depth}: only with "
                                 "payload_radius (an orbit design)")
        elif self.turn_radius is not None or self.payload_radius is not None:
            name = "turn_radius" if self.turn_radius is not None else "payload_radius"
            raise InputError(f"{name} = {getattr(self, name)}: only with path = "
                             "\"circle\" (path is \"straight\")")
        return self

    @property
    def designing(self) -> bool:
        """True for an orbit-design case: a payload radius asked for, the turn radius to
        be solved (:func:`towcable.analysis.branches.design_orbit`)."""
        return self.payload_radius is not None

    @property
    def circling(self) -> bool:
        """Whether the aircraft flies a circle (``path = "circle"``)."""
        return self.path == "circle"


class Matching(_Frozen):
    """Constants of the empirical p1 predictor, eq. 21."""

    k1: float = Field(29.0, description="K1 of eq. 21 [-]")
    k2: float = Field(3.0e4, description="K2 of eq. 21 [m]")


class MultiLinkOptions(_Frozen):
    """Modelling choices of the multi-link cable that the paper leaves open
    (docs/equations.md)."""

    drag_evaluation: Literal["midpoint", "nodes"] = Field(
        "midpoint",
        description="cable drag per element at its midpoint, or lumped at nodes on half "
        "the unstrained lengths (MoorDyn's convention)",
    )
    tangential_area: Literal["diameter", "perimeter"] = Field(
        "diameter", description="tangential drag on d l, or on the wetted perimeter pi d l"
    )
    drag_magnitude: Literal["normal", "full"] = Field(
        "normal",
        description="cross-flow drag |v_n| v_n, |v_t| v_t (normal), or both components "
        "scaled by the full speed |v| (full: reproduces the paper's p2, over-predicts "
        "the drag of an inclined cable)",
    )
    split_ratio: float = Field(
        2.0, gt=1.0, description="reel: split the top element past this x L/n (2: into two "
        "of L/n, so paying out never leaves a short top element)"
    )
    merge_ratio: float = Field(
        0.25, gt=0.0, lt=0.5, description="reel: merge the top element below this x L/n"
    )
    slack: Literal["continue", "fail"] = Field(
        "continue", description="an element shorter than its unstrained length carries no "
        "tension and the run goes on (continue), or the run stops there (fail)")


class SingleLinkOptions(_Frozen):
    """How the simple model lumps the cable (docs/equations.md, eqs. 4 and 7)."""

    cable_mass: Literal["half", "whole"] = Field(
        "half",
        description="cable mass lumped at the payload: half (eq. 4 as printed, "
        "8 m_p + pi rho_c l d_c^2 = 8 (m_p + w l / 2)) or the whole cable",
    )

    @property
    def cable_mass_fraction(self) -> float:
        """Fraction of the cable mass carried by the simple model's payload [-]."""
        return 0.5 if self.cable_mass == "half" else 1.0


class SystemParameters(_Frozen):
    """Everything physical about one towed-cable system."""

    payload: Payload = Payload()
    cable: Cable = Cable()
    environment: Environment = Environment()
    tow: Tow = Tow()
    matching: Matching = Matching()
    singlelink: SingleLinkOptions = SingleLinkOptions()
    multilink: MultiLinkOptions = MultiLinkOptions()

    @model_validator(mode="after")
    def _turbulence_has_altitude(self) -> SystemParameters:
        if self.environment.turbulence is not None and self.tow.altitude is None:
            raise InputError("environment.turbulence needs tow.altitude, the aircraft's "
                             "height above ground [m] (intensities and scale lengths vary "
                             "with height)")
        return self

    @property
    def lumped_mass_per_length(self) -> float:
        """Cable mass per length the simple model adds to the payload [kg/m]: its mass is
        ``M(l) = m_p + lumped_mass_per_length * l`` (eqs. 4, 7, 12-13, 19)."""
        return self.singlelink.cable_mass_fraction * self.cable.mass_per_length


def table1() -> SystemParameters:
    """The paper's Table 1 case (SI, as read in docs/equations.md)."""
    return SystemParameters()
