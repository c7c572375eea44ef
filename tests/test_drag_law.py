"""Both multi-link drag laws against statics written out independently here: the
default cross-flow law (the README's p2, p1E, theta_E) and the full-speed law
(``multilink.drag_magnitude = "full"``) that reproduces the paper's p2 = -0.0451."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import root

from towcable.kernels.drag import CROSSFLOW, FULL_SPEED, crossflow_drag
from towcable.matching import plane as matching

from .conftest import case_with

RHO, D, CN, CT = 1.225, 0.002, 1.1, 0.022
W = 3000.0 * math.pi * D**2 / 4  # kg/m
EA = 1.2e11 * math.pi * D**2 / 4  # N
M_P, G, L = 200.0, 9.81, 1500.0
PAYLOAD_DRAG = 0.5 * RHO * 0.75 * 0.47  # 0.5 rho A C_d [kg/m]


def residual(r: np.ndarray, n: int, speed: float, law: str = "full") -> np.ndarray:
    """Force balance on nodes 1..n (x forward, z up), drag of each element at its midpoint
    on its stretched length, half to each end node: ``full`` scales both components by
    the full relative speed, ``crossflow`` each by its own (|v_n| v_n, |v_t| v_t)."""
    nodes = np.vstack([[0.0, 0.0], r.reshape(n, 2)])
    seg = np.diff(nodes, axis=0)
    length = np.linalg.norm(seg, axis=1)
    tangent = seg / length[:, None]
    unstrained = L / n
    tension = EA * (length - unstrained) / unstrained
    air = np.array([speed, 0.0])  # the cable moves at +U through still air
    force = np.zeros((n + 1, 2))
    force[:-1] += tension[:, None] * tangent
    force[1:] -= tension[:, None] * tangent
    for k in range(n):
        v_t = (air @ tangent[k]) * tangent[k]
        v_n = air - v_t
        if law == "full":
            drag = -0.5 * RHO * D * length[k] * np.linalg.norm(air) * (CN * v_n + CT * v_t)
        else:
            drag = -0.5 * RHO * D * length[k] * (CN * np.linalg.norm(v_n) * v_n
                                                 + CT * np.linalg.norm(v_t) * v_t)
        force[k] += 0.5 * drag
        force[k + 1] += 0.5 * drag
    force[1:, 1] -= W * unstrained * G
    force[-1, 1] += 0.5 * W * unstrained * G  # the payload node has half an element
    force[-1, 1] -= M_P * G
    force[-1, 0] -= PAYLOAD_DRAG * speed**2
    return force[1:].ravel()


@pytest.mark.parametrize("n, expected", [(9, -0.0441), (50, -0.0446)])
def test_full_speed_p2_against_independent_statics(n, expected):
    speed = 45.0
    angle = math.radians(52.0)
    s = np.arange(1, n + 1) * L / n
    guess = np.column_stack([-s * math.sin(angle), -s * math.cos(angle)]).ravel()
    sol = root(residual, guess, args=(n, speed), method="lm", options={"xtol": 1e-14})
    assert sol.success, sol.message
    assert np.abs(residual(sol.x, n, speed)).max() < 1e-7  # N, against tensions of ~2 kN
    tip = sol.x[-2:]
    p2_here = math.hypot(*tip) / L - 1.0
    case = case_with(cable={"elements": n}, multilink={"drag_magnitude": "full"})
    point = matching.match_equilibrium(case)
    assert point.p2 == pytest.approx(p2_here, abs=1e-10)
    assert point.p2 == pytest.approx(expected, abs=6e-5)  # the independent figures
    assert math.degrees(point.theta) == pytest.approx(52.4, abs=0.05)


def test_default_law_matching_point_against_independent_statics():
    """The README's Table 1 figures under the default cross-flow law: p2 = -0.0260,
    p1E = 3.867, theta_E = 46.35 deg, from the statics solved here and eq. 7 (payload
    drag only, M = m_p + w l / 2) written out here, to 1e-10."""
    n, speed = 9, 45.0
    angle = math.radians(46.0)
    s = np.arange(1, n + 1) * L / n
    guess = np.column_stack([-s * math.sin(angle), -s * math.cos(angle)]).ravel()
    sol = root(residual, guess, args=(n, speed, "crossflow"), method="lm",
               options={"xtol": 1e-14})
    assert sol.success, sol.message
    assert np.abs(residual(sol.x, n, speed, "crossflow")).max() < 1e-7  # N
    behind, below = -sol.x[-2], -sol.x[-1]
    chord = math.hypot(behind, below)
    theta_e_cap = math.atan2(behind, below)
    # eq. 7 at l = l_E: tan(theta_e) = payload drag / weight of payload and half the cable
    theta_e = math.atan2(PAYLOAD_DRAG * speed**2, (M_P + W * chord / 2) * G)
    p1e_here = math.tan(theta_e_cap) / math.tan(theta_e) - 1.0
    point = matching.match_equilibrium(case_with())
    assert point.p2 == pytest.approx(chord / L - 1.0, abs=1e-10)
    assert point.p1e == pytest.approx(p1e_here, rel=1e-10)
    assert point.theta == pytest.approx(theta_e_cap, abs=1e-10)
    assert (round(point.p2, 4), round(point.p1e, 3),
            round(math.degrees(point.theta), 2)) == (-0.0260, 3.867, 46.35)


def test_full_speed_law_is_crossflow_on_a_normal_cable_and_more_when_inclined():
    """Normal to the flow both laws agree; at 30 deg the full law's normal drag is 2x."""
    args = (1.0, RHO, D, CN, CT)
    normal = crossflow_drag(45.0, 0.0, 0.0, -1.0, *args, CROSSFLOW)
    assert crossflow_drag(45.0, 0.0, 0.0, -1.0, *args, FULL_SPEED) == pytest.approx(normal)
    tx, tz = -math.cos(math.radians(30.0)), -math.sin(math.radians(30.0))
    cross = np.array(crossflow_drag(45.0, 0.0, tx, tz, 1.0, RHO, D, CN, 0.0, CROSSFLOW))
    full = np.array(crossflow_drag(45.0, 0.0, tx, tz, 1.0, RHO, D, CN, 0.0, FULL_SPEED))
    np.testing.assert_allclose(full, cross / math.sin(math.radians(30.0)), rtol=1e-12)
