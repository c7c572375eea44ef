"""Running a sweep on Dask: resumable, parallel, nothing lost.

* Every sample's case is validated before any work starts.
* The results folder holds ``sweep.json`` (the fingerprint: base case and sweep) and
  ``journal.jsonl``, one row per finished sample, appended and fsync'd as batches come
  back.  An interrupted sweep (Ctrl-C, a killed process, a lost worker) loses only the
  samples in flight; rerunning the same command skips every sample in the journal.  A
  folder that holds another sweep is refused, naming what changed.
* Default engine: a Dask ``LocalCluster`` of worker processes, one thread each, numba
  held to one thread per worker (they share the installed package's numba cache);
  ``scheduler`` submits the same tasks to an existing cluster; ``workers = 1`` runs
  serially in this process.  Samples go in batches (``sweep.batch``) so the scheduler's
  cost per sample stays small.  Dask retries a task whose worker died (twice); past
  that its samples are rows with ``success = false``.
* At the end ``results.parquet`` and ``results.csv`` are written whole (sorted by
  sample_id): ``sample_id``, a column per swept key (its dotted name), the run's
  figures, ``success`` and ``message``.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from towcable.case.case import Case
from towcable.case.errors import CaseFileError, InputError, RunError
from towcable.simulation.result import write_file, write_outputs
from towcable.sweeps.design import (
    SweepSettings,
    differences,
    fingerprint,
    load_sweep,
    sample_case,
    samples,
)
from towcable.sweeps.tasks import figure_names, run_batch

Progress = Callable[[int, int], None]
RETRIES = 2


@dataclass(frozen=True)
class SweepOutcome:
    """What a sweep wrote and how it went."""

    folder: Path
    rows: list[dict[str, Any]]
    keys: tuple[str, ...]  # swept dotted keys
    figures: tuple[str, ...]
    computed: int  # samples run now (the rest came from the journal)
    failed: int
    #: every finished sample's whole row, as the task returned it (a study's extras too)
    records: dict[int, dict[str, Any]] | None = None


def _read_journal(path: Path) -> dict[int, dict[str, Any]]:
    rows: dict[int, dict[str, Any]] = {}
    if not path.exists():
        return rows
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue  # a line torn by a kill: its samples run again
        rows[int(row["sample_id"])] = row
    return rows


def _append(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    with path.open("a", encoding="utf-8") as handle:
        for row in rows:
            handle.write(json.dumps(row, allow_nan=True) + "\n")
        handle.flush()
        os.fsync(handle.fileno())


def _failure_rows(batch: Sequence[tuple[int, Any]], figures: Sequence[str], message: str
                  ) -> list[dict[str, Any]]:
    return [{"sample_id": i, **{k: math.nan for k in figures}, "success": False,
             "message": message, "task_time_s": math.nan} for i, _ in batch]


def _client(workers: int | None, scheduler: str | None) -> tuple[Any, Any]:
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout="5s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise CaseFileError(f"--scheduler {scheduler}: cannot reach a Dask scheduler "
                                f"there ({type(exc).__name__})") from None
    try:
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1,
                               threads_per_worker=1, processes=True, dashboard_address=None,
                               host="127.0.0.1", silence_logs=50,
                               env={"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
                                    "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"})
    except RuntimeError as exc:
        raise RunError(
            "could not start local Dask workers; a Python script that runs a sweep must "
            "do it under `if __name__ == \"__main__\":` (the workers import the script), "
            f"or use workers=1 ({exc})") from None
    return Client(cluster), cluster


def _require(module: str) -> None:
    try:
        __import__(module)
    except ImportError:
        raise InputError(f"sweeps need the 'sweep' extra ({module} is missing): "
                         "pip install 'towcable[sweep]'") from None


def run_sweep(path: str | Path, out_dir: str | Path, workers: int | None = None,
              scheduler: str | None = None, progress: Progress | None = None,
              stop_after: int | None = None, client: Any | None = None) -> SweepOutcome:
    """Run (or resume) the sweep of file ``path`` into ``out_dir``.

    ``client`` is an existing ``distributed.Client`` to use (and leave open);
    ``stop_after`` stops after that many new batches (tests of resumption).
    """
    base, settings, _ = load_sweep(path)
    return run_design(base, settings, out_dir, workers, scheduler, progress, stop_after,
                      client)


def run_design(base: Case, settings: SweepSettings, out_dir: str | Path,
               workers: int | None = None, scheduler: str | None = None,
               progress: Progress | None = None, stop_after: int | None = None,
               client: Any | None = None, context: Mapping[str, str] | None = None
               ) -> SweepOutcome:
    """Run (or resume) the samples of ``settings`` on ``base`` into ``out_dir`` (what
    :func:`run_sweep` does once the file is read; studies such as ``towcable gusts``
    build their own).  ``context`` goes to every task beside its case (a gust study's
    calibration) and into the folder's fingerprint."""
    _require("pyarrow")
    if not (workers == 1 and scheduler is None and client is None):
        _require("distributed")
    design = samples(settings)
    cases = [sample_case(base, s, i) for i, s in enumerate(design)]  # all, before work
    keys = tuple(dict.fromkeys(k for s in design for k in s))
    folder = Path(out_dir)
    meta = folder / "sweep.json"
    stamp = fingerprint(base, settings, context)
    figures = figure_names(settings.run, context, base.tow.circling)
    if meta.exists():
        old = json.loads(meta.read_text(encoding="utf-8"))
        if old.get("sha256") != stamp["sha256"]:
            changed = differences(old, stamp)
            changed = [c for c in changed if c != "sha256"] or ["the sweep"]
            raise CaseFileError(f"{folder} holds another sweep (changed: "
                                f"{', '.join(changed[:6])}); use another --out")
    elif folder.exists() and any(folder.iterdir()):
        raise CaseFileError(f"{folder} exists and is not a sweep folder; use another --out")
    else:
        write_file(meta, json.dumps(stamp, indent=1) + "\n")
    journal = folder / "journal.jsonl"
    done = _read_journal(journal)
    todo = [i for i in range(len(cases)) if i not in done]
    batches = [[(i, cases[i].model_dump(mode="json")) for i in todo[k:k + settings.batch]]
               for k in range(0, len(todo), settings.batch)]
    total, finished = len(cases), len(done)
    if progress is not None:
        progress(finished, total)
    computed = 0
    if batches and workers == 1 and scheduler is None and client is None:
        for n, batch in enumerate(batches):
            if stop_after is not None and n >= stop_after:
                break
            rows = run_batch(batch, settings.run, settings.model, context)
            _append(journal, rows)
            done.update({r["sample_id"]: r for r in rows})
            computed += len(rows)
            if progress is not None:
                progress(len(done), total)
    elif batches:
        from distributed import as_completed

        own = client is None
        cluster = None
        if client is None:
            client, cluster = _client(workers, scheduler)
        active: Any = client
        try:
            futures = active.map(run_batch, batches, run=settings.run, model=settings.model,
                                 context=context, retries=RETRIES, pure=False)
            owner = {f.key: b for f, b in zip(futures, batches, strict=True)}
            for n, future in enumerate(as_completed(futures)):
                if stop_after is not None and n >= stop_after:
                    break
                try:
                    rows = future.result()
                except Exception as exc:  # the task failed past Dask's retries
                    rows = _failure_rows(owner[future.key], figures,
                                         f"worker failed: {type(exc).__name__}: {exc}"
                                         .splitlines()[0])
                _append(journal, rows)
                done.update({r["sample_id"]: r for r in rows})
                computed += len(rows)
                if progress is not None:
                    progress(len(done), total)
        finally:
            if own:
                active.close()
                if cluster is not None:
                    cluster.close()
    rows = [{"sample_id": i, **design[i], **_figures_only(done[i], figures)}
            for i in sorted(done)]
    if len(done) == total:
        _write_results(folder, rows, keys, figures)
    return SweepOutcome(folder, rows, keys, figures, computed,
                        sum(1 for r in rows if not r["success"]), dict(done))


def _figures_only(row: dict[str, Any], figures: Sequence[str]) -> dict[str, Any]:
    return {**{k: row.get(k, math.nan) for k in figures}, "success": row["success"],
            "message": row["message"]}


def _write_results(folder: Path, rows: list[dict[str, Any]], keys: Sequence[str],
                   figures: Sequence[str]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    names = ["sample_id", *keys, *figures, "success", "message"]
    table = pa.table({name: [row.get(name) for row in rows] for name in names})
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(names)
    for row in rows:
        writer.writerow([repr(v) if isinstance(v, float) else v for v in
                         (row.get(n) for n in names)])
    write_outputs(folder, {"results.parquet": lambda p: pq.write_table(table, p),
                           "results.csv": text.getvalue()})
