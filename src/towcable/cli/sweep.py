"""``towcable sweep``: a parameter sweep or Monte Carlo on Dask, resumable."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from towcable.case.errors import InputError
from towcable.cli.common import app, err, guard, out


@app.command()
def sweep(
    sweep_file: Annotated[Path, typer.Argument(help="a case file with a [sweep] section")],
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="results folder")] = Path(
        "towcable-output/sweep"),
    workers: Annotated[int | None, typer.Option(
        min=1, help="local worker processes (default: one per core; 1: serial, here)")
    ] = None,
    scheduler: Annotated[str | None, typer.Option(
        help="address of an existing Dask scheduler, e.g. tcp://10.0.0.5:8786")] = None,
    plot: Annotated[bool, typer.Option("--plot", help="also write sweep.png")] = False,
) -> None:
    """Run every sample of the sweep (resuming a folder it already began) and write
    results.parquet and results.csv."""
    with guard():
        from towcable.sweeps.engine import run_sweep

        if workers is not None and scheduler is not None:
            raise InputError("--workers and --scheduler exclude each other: the cluster "
                             "behind a scheduler has its own workers")
        with Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
                      TimeRemainingColumn(), console=err, transient=True,
                      disable=not err.is_terminal) as bar:
            task = bar.add_task("sweep", total=None)
            outcome = run_sweep(sweep_file, out_dir, workers=workers, scheduler=scheduler,
                                progress=lambda n, total: bar.update(task, completed=n,
                                                                     total=total))
        if plot:
            from towcable.output import plotting
            from towcable.simulation.result import write_outputs
            from towcable.sweeps.design import quantity_label

            labels = {k: quantity_label(k) for k in (*outcome.keys, *outcome.figures)}
            figure = plotting.sweep_figure(outcome.rows, outcome.keys, outcome.figures,
                                           labels)
            write_outputs(out_dir, {"sweep.png": lambda p: plotting.save(figure, p)},
                          run_folder=False)  # beside the sweep's own results
        out.print(f"{len(outcome.rows)} samples ({outcome.computed} run now, "
                  f"{len(outcome.rows) - outcome.computed} from the journal, "
                  f"{outcome.failed} failed); wrote {out_dir}/results.parquet and "
                  "results.csv")
