"""Plot the MoorDyn race from its results (``benchmark-output/moordyn_race.json``, no simulation):
wall time per simulated second against the number of elements, log-log, for MoorDyn's
fastest run within 1 cm and its most accurate scheme's run, each against towcable at
matched accuracy.  Writes ``docs/img/moordyn_race.png``.

    python benchmarks/moordyn_race.py && python benchmarks/plot_race.py
"""

from __future__ import annotations

import json

from _common import HERE, OUT
from matplotlib.figure import Figure

MANEUVER_S = 120.0


def main() -> None:
    races = json.loads((OUT / "moordyn_race.json").read_text())["races"]
    n = [race["n"] for race in races]
    fig = Figure(figsize=(6.0, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for key, label, style in (("fastest_within_1cm", "fastest within 1 cm", "-"),
                              ("best_ratio", "at MoorDyn's best ratio", "--")):
        moordyn = [race[key]["wall_s"] / MANEUVER_S for race in races]
        ours = []
        for race in races:
            ours.append(race[key]["towcable_wall_s"] / MANEUVER_S)
        ax.loglog(n, moordyn, style, marker="o", color="#D55E00",
                  label=f"MoorDyn, {label} (schemes: docs/benchmarks.md)")
        ax.loglog(n, ours, style, marker="s", color="#009E73",
                  label=f"towcable, matched accuracy ({label})")
    ax.set_xlabel("elements n")
    ax.set_ylabel("wall time per simulated second [s/s]")
    ax.set_title("Held-out doublet, 120 s, same machine and process")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="center right")
    path = HERE.parent / "docs" / "img" / "moordyn_race.png"
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
