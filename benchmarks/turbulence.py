"""Benchmark: what turbulence costs, and the field generator chosen against hipersim.

1. The field generator: towcable's own synthesis (docs/turbulence.md) against hipersim's
   Mann box with Gamma = 0 (isotropic von Kármán), on the grid a 2000 m orbit needs
   (10 m x 10 m, planes 100 m apart), each in a fresh process: wall time, peak memory,
   and what each keeps of the standard at the planes (variance of u, w against sigma^2;
   the correlation of w between planes 100 m apart against the isotropic f).
2. The boxes the studies fly: the case study (300 s straight), an hour of straight tow
   (160 km of air) and an hour on the 2000 m orbit: grid, memory and generation time.
3. The runs: an hour of straight tow and an hour on the 2000 m orbit (Table 1, n = 9,
   under a doublet train so that the still-air cable keeps moving) in still air and in
   moderate Dryden turbulence, each in a fresh process: wall time, the ratio to still
   air (target: at most 3), and peak memory (target: 2 GiB).
4. A 600 s run of the Table 1 cable (n = 50) under a doublet train, still and turbulent
   (the per-run cost of the forcing), best of three.

    python benchmarks/turbulence.py [--quick] [generators|boxes|forcing|hour_runs]...
    # --quick: all but the hour runs
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

from _common import write_json

HOUR = 3600.0
SEPARATOR = "RESULT "

GENERATE = r"""
import json, math, resource, time, sys
import numpy as np
kind = sys.argv[1]
L, sigma = 533.4, 1.0
if kind == "towcable":
    from towcable.case.params import Turbulence
    from towcable.case.turbulence import generate
    started = time.perf_counter()
    f = generate(Turbulence(model="von_karman", sigma=(1.0, 1.0, 1.0),
                            scale_length=(L, L, L), seed=1), 3000.0, 1600.0,
                 (-3000.0, 3000.0), (-3000.0, 3000.0))
    wall = time.perf_counter() - started
    east = f.x0 + f.dx * np.arange(f.unit.shape[2])
    north = f.y0 + f.dy * np.arange(f.unit.shape[1])
    e, n = np.meshgrid(east, north)
    top = f.sample(e.ravel(), n.ravel(), f.altitude)
    below = f.sample(e.ravel(), n.ravel(), f.altitude - 100.0)
    grid = list(f.unit.shape[:3])
else:
    from hipersim import MannTurbulenceField
    started = time.perf_counter()
    nx = 640
    m = MannTurbulenceField.generate(alphaepsilon=1.0, L=L, Gamma=0.0, Nxyz=(nx, nx, 32),
                                     dxyz=(10.0, 10.0, 100.0), seed=1, HighFreqComp=0,
                                     double_xyz=(False, False, True))
    wall = time.perf_counter() - started
    uvw = np.asarray(m.uvw)  # (3, nx, ny, nz)
    target = float(np.mean(uvw[0] ** 2))  # normalised by u's variance at the planes
    top = (uvw[:, :, :, -1] / math.sqrt(target)).reshape(3, -1).T
    below = (uvw[:, :, :, -2] / math.sqrt(target)).reshape(3, -1).T
    grid = [32, nx, nx]
from scipy import special
A = math.gamma(1/3) / (math.sqrt(math.pi) * math.gamma(5/6))
xi = 100.0 / (A * L)
f_iso = 2 ** (2 / 3) / math.gamma(1 / 3) * xi ** (1 / 3) * special.kv(1 / 3, xi)
corr = float(np.mean(top[:, 2] * below[:, 2]) / np.sqrt(np.mean(top[:, 2] ** 2)
                                                       * np.mean(below[:, 2] ** 2)))
print("RESULT " + json.dumps({
    "wall_s": wall, "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    "grid": grid, "var_u": float(np.var(top[:, 0])), "var_w": float(np.var(top[:, 2])),
    "w_corr_100m": corr, "isotropic_f_100m": float(f_iso)}))
"""

RUN = r"""
import json, resource, sys, time
import towcable as tc
from towcable.case.case import builtin_case
path, turbulent = sys.argv[1], sys.argv[2] == "1"
doublets = []
for k in range(90):  # +-0.2 m/s^2 for 5 s each every 40 s: the cable keeps moving
    t0 = 40.0 * k + 5.0
    doublets += [[t0, t0 + 5.0, 0.2], [t0 + 5.0, t0 + 10.0, -0.2]]
sections = {"cable": {"elements": 9}, "tow": {"altitude": 3000.0},
            "maneuver": {"duration": 3600.0, "aircraft_acceleration": doublets}}
if path == "circle":
    sections["tow"].update({"path": "circle", "turn_radius": 2000.0})
if turbulent:
    sections["environment"] = {"turbulence": {"model": "dryden", "intensity": "moderate",
                                              "seed": 1}}
case = builtin_case().updated(sections)
tc.run(case.updated({"maneuver": {"duration": 5.0, "aircraft_acceleration": []}}),
       "multi")  # compiled
started = time.perf_counter()
result = tc.run(case, "multi")
wall = time.perf_counter() - started
print("RESULT " + json.dumps({"wall_s": wall, "success": result.success,
      "rhs": result.nfev,
      "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def fresh(script: str, *args: str) -> dict:
    """Run ``script`` in a new Python process; its RESULT line."""
    out = subprocess.run([sys.executable, "-c", script, *args], capture_output=True,
                         text=True, check=True).stdout
    return json.loads(next(line for line in out.splitlines()
                           if line.startswith(SEPARATOR))[len(SEPARATOR):])


def generators() -> dict:
    import importlib.util

    kinds = ["towcable"]
    if importlib.util.find_spec("hipersim") is not None:
        kinds.append("hipersim")
    else:
        print("hipersim is not installed (pip install hipersim): ours alone")
    results = {kind: fresh(GENERATE, kind) for kind in kinds}
    print(f"{'generator':<12}{'grid':>18}{'wall [s]':>10}{'peak MB':>10}{'var u':>8}"
          f"{'var w':>8}{'w corr 100 m':>14}{'isotropic':>11}")
    for kind, r in results.items():
        print(f"{kind:<12}{'x'.join(map(str, r['grid'])):>18}{r['wall_s']:>10.1f}"
              f"{r['peak_rss_mb']:>10.0f}{r['var_u']:>8.3f}{r['var_w']:>8.3f}"
              f"{r['w_corr_100m']:>14.3f}{r['isotropic_f_100m']:>11.3f}")
    return results


def boxes() -> dict:
    from towcable.case.case import builtin_case
    from towcable.case.path import flight_profile
    from towcable.case.turbulence import case_field

    base = builtin_case().updated({"tow": {"altitude": 3000.0}, "environment": {
        "turbulence": {"model": "dryden", "intensity": "moderate", "seed": 7}}})
    runs = {
        "case study (300 s straight)": base,
        "an hour of straight tow": base.updated({"maneuver": {
            "duration": HOUR, "aircraft_acceleration": []}}),
        "an hour on the 2000 m orbit": base.updated({
            "tow": {"path": "circle", "turn_radius": 2000.0},
            "maneuver": {"duration": HOUR, "aircraft_acceleration": []}}),
    }
    out = {}
    print(f"{'box':<30}{'grid (planes x north x east)':>30}{'MB':>8}{'gen [s]':>9}")
    for name, case in runs.items():
        profile = flight_profile(case) if case.tow.circling else case.profile()
        started = time.perf_counter()
        field = case_field(case, profile)
        wall = time.perf_counter() - started
        assert field is not None
        shape = field.unit.shape[:3]
        out[name] = {"grid": list(shape), "mb": field.nbytes / 1e6, "wall_s": wall,
                     "period_east_m": field.period_east}
        print(f"{name:<30}{' x '.join(map(str, shape)):>30}{field.nbytes / 1e6:>8.1f}"
              f"{wall:>9.2f}")
    return out


def hour_runs() -> dict:
    out = {}
    print(f"{'an hour, Table 1 n = 9':<34}{'wall [s]':>10}{'x still':>9}{'peak MB':>9}")
    for path in ("straight", "circle"):
        still = fresh(RUN, path, "0")
        gusty = fresh(RUN, path, "1")
        ratio = gusty["wall_s"] / still["wall_s"]
        out[path] = {"still": still, "turbulent": gusty, "ratio": ratio}
        for label, r, x in (("still air", still, 1.0), ("moderate Dryden", gusty, ratio)):
            print(f"{path + ', ' + label:<34}{r['wall_s']:>10.1f}{x:>9.2f}"
                  f"{r['peak_rss_mb']:>9.0f}")
    return out


def doublets(duration: float) -> list[list[float]]:
    out = []
    for k in range(int(duration // 40)):
        t0 = 40.0 * k + 5.0
        out += [[t0, t0 + 5.0, 0.2], [t0 + 5.0, t0 + 10.0, -0.2]]
    return out


def forcing_cost() -> dict:
    import towcable as tc
    from towcable.case.case import builtin_case

    base = builtin_case().updated({
        "cable": {"elements": 50}, "tow": {"altitude": 3000.0},
        "maneuver": {"duration": 600.0, "aircraft_acceleration": doublets(600.0)}})
    tc.run(base.updated({"maneuver": {"duration": 20.0, "aircraft_acceleration": []}}),
           "multi")

    def best(case: tc.Case) -> tuple[float, int]:
        times, nfev = [], 0
        for _ in range(3):
            started = time.perf_counter()
            result = tc.run(case, "multi")
            times.append(time.perf_counter() - started)
            assert result.success, result.message
            nfev = result.nfev
        return min(times), nfev

    still, still_rhs = best(base)
    out = {"still": {"wall_s": still, "rhs": still_rhs}}
    print(f"{'600 s, n = 50, doublets':<34}{'wall [s]':>10}{'RHS':>10}{'x still':>9}")
    print(f"{'still air':<34}{still:>10.2f}{still_rhs:>10}{1.0:>9.2f}")
    for model in ("dryden", "von_karman"):
        case = base.updated({"environment": {"turbulence": {
            "model": model, "intensity": "moderate", "seed": 1}}})
        tc.run(case, "multi")  # the field generated, as it is once per case
        wall, rhs = best(case)
        out[model] = {"wall_s": wall, "rhs": rhs, "ratio": wall / still}
        print(f"{'moderate ' + model:<34}{wall:>10.2f}{rhs:>10}{wall / still:>9.2f}")
    return out


PARTS = {"generators": generators, "boxes": boxes, "forcing": lambda: forcing_cost(),
         "hour_runs": lambda: hour_runs()}


def main() -> None:
    chosen = [a for a in sys.argv[1:] if a in PARTS] or list(PARTS)
    if "--quick" in sys.argv:
        chosen = [p for p in chosen if p != "hour_runs"]
    results = {name: PARTS[name]() for name in chosen}
    print(f"wrote {write_json('turbulence', results)}")


if __name__ == "__main__":
    main()
