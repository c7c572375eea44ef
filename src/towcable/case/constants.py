"""Kernel constants: the floats the compiled kernels take, derived once from parameters."""

from __future__ import annotations

import math
from dataclasses import dataclass

from towcable.case.params import SystemParameters
from towcable.kernels.drag import CROSSFLOW, FULL_SPEED
from towcable.kernels.multi_link import MIDPOINT, NODES

KernelArgs = tuple[float, float, float, float, float, float, float, float, float, float, int,
                   int]


@dataclass(frozen=True)
class CableConstants:
    """Constants of the multi-link kernels, SI; see :func:`towcable.kernels.multi_link.rhs`."""

    payload_mass: float
    mass_per_length: float
    axial_stiffness: float
    damping: float
    air_density: float
    diameter: float
    cn: float
    ct: float  # tangential coefficient times its reference ratio (1 or pi)
    payload_drag: float  # 0.5 rho A C_d [kg/m]
    gravity: float
    evaluation: int  # MIDPOINT or NODES
    magnitude: int  # CROSSFLOW or FULL_SPEED

    @classmethod
    def from_params(cls, p: SystemParameters) -> CableConstants:
        """The kernel constants of ``case``'s cable, payload and air."""
        ratio = math.pi if p.multilink.tangential_area == "perimeter" else 1.0
        return cls(
            payload_mass=p.payload.mass,
            mass_per_length=p.cable.mass_per_length,
            axial_stiffness=p.cable.axial_stiffness,
            damping=p.cable.damping,
            air_density=p.environment.air_density,
            diameter=p.cable.diameter,
            cn=p.cable.normal_drag_coefficient,
            ct=p.cable.tangential_drag_coefficient * ratio,
            payload_drag=0.5 * p.environment.air_density * p.payload.drag_area
            * p.payload.drag_coefficient,
            gravity=p.environment.gravity,
            evaluation=NODES if p.multilink.drag_evaluation == "nodes" else MIDPOINT,
            magnitude=FULL_SPEED if p.multilink.drag_magnitude == "full" else CROSSFLOW,
        )

    def kernel_args(self) -> KernelArgs:
        """The trailing arguments of :func:`~towcable.kernels.multi_link.rhs`, in order."""
        return (
            self.payload_mass, self.mass_per_length, self.axial_stiffness, self.damping,
            self.air_density, self.diameter, self.cn, self.ct, self.payload_drag,
            self.gravity, self.evaluation, self.magnitude,
        )
