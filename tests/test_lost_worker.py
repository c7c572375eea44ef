"""A sweep on a real cluster (``dask scheduler`` and two ``dask worker`` processes, each
with its nanny) loses nothing when a worker dies: a worker killed mid-sweep (SIGKILL)
costs only a retry, and a sample that keeps killing its worker ends as a failed row
with its reason, not a hung sweep (docs/sweeps.md)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from distributed.diagnostics.plugin import WorkerPlugin

from towcable.sweeps.engine import run_sweep

SWEEP = """
[cable]
elements = 20
[maneuver]
duration = 200.0
aircraft_acceleration = [[5.0, 25.0, 0.5]]
[sweep]
run = "simulate"
model = "multi"
batch = 1
[sweep.grid]
"tow.speed" = {speeds}
"payload.mass" = [150.0, 200.0, {marker}]
"""

#: The payload mass that marks the sample a test keeps killing workers under.
POISON = 123.456


class Cluster:
    """A scheduler and two single-threaded workers, each a separate process group."""

    def __init__(self, folder: Path, allowed_failures: int = 3) -> None:
        self.file = folder / "scheduler.json"
        # one task at a time on each single-threaded worker (no queue on the worker), so
        # that a worker killed under a task takes no other task with it
        env = {**os.environ, "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES":
               str(allowed_failures),
               "DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION": "1.0"}
        common = {"env": env, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL,
                  "start_new_session": True}
        self.processes = [subprocess.Popen(
            [sys.executable, "-m", "dask", "scheduler", "--scheduler-file", str(self.file),
             "--port", "0", "--no-dashboard"], **common)]
        deadline = time.monotonic() + 60
        while not self.file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        for _ in range(2):
            self.processes.append(subprocess.Popen(
                [sys.executable, "-m", "dask", "worker", "--scheduler-file", str(self.file),
                 "--nthreads", "1", "--nworkers", "1", "--no-dashboard"], **common))
        from distributed import Client

        self.client = Client(scheduler_file=str(self.file), timeout="30s")
        self.client.wait_for_workers(2, timeout=120)

    @property
    def address(self) -> str:
        return json.loads(self.file.read_text())["address"]

    def worker_pids(self) -> dict[str, int]:
        """Each worker's process id (asked of the worker: it answers while busy)."""
        return self.client.run(os.getpid)

    def close(self) -> None:
        self.client.close()
        for proc in self.processes:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait(timeout=30)


@pytest.fixture
def cluster(tmp_path):
    made = Cluster(tmp_path)
    yield made
    made.close()


def _strip(rows):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def test_a_worker_killed_mid_sweep_loses_nothing(tmp_path, cluster):
    """Once two samples are journaled a worker that is running one is SIGKILLed; its
    nanny starts a new one, the lost sample is run again, and the sweep ends with every
    sample exactly once and rows equal to an undisturbed serial run's."""
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP.format(speeds=[35.0, 40.0, 45.0, 50.0], marker=250.0))
    killed: list[int] = []

    def hook(done: int, total: int) -> None:
        if done >= 2 and not killed:
            busy = cluster.client.processing()
            pids = cluster.worker_pids()
            for address, keys in busy.items():
                if keys:
                    os.kill(pids[address], signal.SIGKILL)
                    killed.append(pids[address])
                    break

    outcome = run_sweep(path, tmp_path / "dask", progress=hook, client=cluster.client)
    assert killed, "no worker was busy to kill"
    serial = run_sweep(path, tmp_path / "serial", workers=1)
    assert outcome.failed == 0 and len(outcome.rows) == 12
    assert _strip(outcome.rows) == _strip(serial.rows)
    ids = [json.loads(line)["sample_id"]
           for line in (tmp_path / "dask" / "journal.jsonl").read_text().splitlines()]
    assert sorted(ids) == list(range(12))  # each exactly once


def test_a_sample_that_keeps_killing_its_worker_is_a_failed_row(tmp_path):
    """Whenever the marked sample starts on a worker, the worker dies (SIGKILL from
    inside, as a crash in native code or an out-of-memory kill would): after the
    scheduler's allowed failures and the engine's retries each such sample is a row with
    ``success = false`` naming the killed workers, every other sample is run, and the
    sweep ends (within two minutes)."""
    made = Cluster(tmp_path, allowed_failures=1)
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP.format(speeds=[40.0, 45.0], marker=POISON))
    try:
        made.client.register_plugin(KillOnPoison())
        started = time.monotonic()
        outcome = run_sweep(path, tmp_path / "out", client=made.client)
        assert time.monotonic() - started < 120
    finally:
        made.close()
    assert len(outcome.rows) == 6 and outcome.failed == 2, [
        (r["payload.mass"], r["message"][:300]) for r in outcome.rows if not r["success"]]
    for row in outcome.rows:
        if row["payload.mass"] == POISON:
            assert not row["success"] and "KilledWorker" in row["message"], row["message"]
        else:
            assert row["success"], row["message"]


class KillOnPoison(WorkerPlugin):
    """A worker plugin: the worker kills itself when it starts the marked sample."""

    name = "kill-on-poison"

    def setup(self, worker) -> None:
        self.worker = worker

    def transition(self, key, start, finish, **kwargs) -> None:
        if finish != "executing":
            return
        task = self.worker.state.tasks.get(key)
        spec = getattr(task, "run_spec", None)
        if str(POISON) in f"{getattr(spec, 'args', spec)} {getattr(spec, 'kwargs', '')}":
            os.kill(os.getpid(), signal.SIGKILL)
