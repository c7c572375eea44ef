"""Files of ``towcable control``: closed_loop.csv, summary.json and figures, and with
``--envelope`` the certificate's map (nothing here simulates)."""

from __future__ import annotations

from pathlib import Path

from towcable.output import plotting
from towcable.simulation.result import Result, Writer, json_text, table_csv, write_outputs
from towcable.studies.control import SETTLE_BAND, ControlStudy


def closed_loop_csv(study: ControlStudy) -> str:
    """Every run on its own time grid (all share the sample instants)."""
    lead = next(iter(study.runs))  # improved, or calibrated
    first = study.runs[lead]["truth"]
    columns = [("t_s", first.t), ("reference_tip_below_m", study.references[lead]["truth"])]
    for name, runs in study.runs.items():
        for kind, run in runs.items():
            prefix = f"{name}_design_{kind}"
            columns += [(f"{prefix}_tip_below_m", run.tip_below),
                        (f"{prefix}_tip_behind_m", run.tip_behind),
                        (f"{prefix}_reel_rate_m_s", run["reel_rate"]),
                        (f"{prefix}_reel_acceleration_m_s2", run["reel_acceleration"]),
                        (f"{prefix}_aircraft_acceleration_m_s2", run["aircraft_acceleration"])]
            if "top_tension" in run.outputs:
                columns.append((f"{prefix}_top_tension_N", run["top_tension"]))
            if "thrust_command" in run.outputs:  # a thrust design, the aircraft a plant
                columns += [(f"{prefix}_speed_m_s", run["speed"]),
                            (f"{prefix}_thrust_command_N", run["thrust_command"]),
                            (f"{prefix}_thrust_N", run["thrust"])]
    return table_csv(columns)


def write_control_study(study: ControlStudy, out_dir: str | Path) -> list[Path]:
    """Write the study whole or not at all."""
    runs = [(f"designed on {name}, flown on {name if kind == 'predicted' else 'multi'}",
             run) for name, pair in study.runs.items() for kind, run in pair.items()]
    lead = next(iter(study.runs))  # improved, or calibrated
    truth = study.runs[lead]["truth"]
    reference = study.references[lead]["truth"]
    step = study.case.control.step_time

    def figure(quantity: str, label: str, chosen: list[tuple[str, Result]]) -> Writer:
        return lambda path: plotting.save(plotting.closed_loop(
            truth.t, reference, chosen, quantity, label, step, SETTLE_BAND), path)

    truths = [r for r in runs if r[0].endswith("flown on multi")]
    files: dict[str, str | bytes | Writer] = {
        "closed_loop.csv": closed_loop_csv(study),
        "summary.json": json_text(study.summary()),
        "tip_height.png": figure("tip_below", "change of tip below aircraft [m]", runs),
        "reel_rate.png": figure("reel_rate", "reel speed [m/s]", runs),
        "tension.png": figure("top_tension", "top tension (multi-link) [N]", truths),
    }
    if study.envelope is not None:
        from towcable.output.fidelity_plots import certificate_map

        env = study.envelope
        files["certificate_envelope.csv"] = env.csv()
        files["certificate_envelope.png"] = lambda p: plotting.save(certificate_map(env), p)
    return write_outputs(out_dir, files)
