"""Benchmark of ema_phm campaigns on dask (run by scripts/bench-dask.sh).

Starts a real `dask scheduler` and `dask worker` processes (one thread each, no nanny) on
127.0.0.1 and prints, for this machine:
- the Rust floor: runs/s of `ema_phm.run_batch` in this process, one core, no dask;
- runs/s of one dispersion campaign on 1 worker and on 2 workers (the same runs);
- a 10^4-run dispersion campaign on 2 workers: wall time, runs/s, the CPU time per task of
  the scheduler and of the client (which writes the table), and the peak memory (RSS) of the scheduler and of each worker, sampled every 0.2 s.
Each campaign's wall time is that of the `ema_phm.campaign` call (plan, tasks, results, the
Parquet table), the workers warmed up first (FMUs extracted, monitor traces made).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import psutil

import ema_phm

REPO = Path(__file__).resolve().parents[2]
DASK = Path(sys.executable).with_name("dask")
COMMANDS = ("sine", "ol_step", "ramp")


class Cluster:
    def __init__(self, workers: int, tmp: Path):
        self.tmp = tmp
        sched_file = tmp / f"scheduler-{workers}.json"
        self.procs = [self._start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                   "--scheduler-file", str(sched_file)])]
        while not sched_file.exists():
            if self.procs[0].poll() is not None:
                raise RuntimeError("the dask scheduler did not start")
            time.sleep(0.1)
        self.address = json.loads(sched_file.read_text())["address"]
        for i in range(workers):
            self.procs.append(self._start(["worker", self.address, "--nthreads", "1", "--no-nanny",
                                           "--no-dashboard", "--host", "127.0.0.1", "--name", f"w{i}"]))
        from distributed import Client

        self.client = Client(self.address, timeout=60, direct_to_workers=True)
        self.client.wait_for_workers(workers, timeout=60)

    def _start(self, args):
        return subprocess.Popen([str(DASK), *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)

    def close(self):
        self.client.close()
        # workers first: a worker whose scheduler is gone keeps trying to reconnect
        for p in self.procs[1:] + self.procs[:1]:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


class MemorySampler(threading.Thread):
    """Peak RSS of each process, sampled every 0.2 s."""

    def __init__(self, procs):
        super().__init__(daemon=True)
        self.ps = [psutil.Process(p.pid) for p in procs]
        self.peak = [0] * len(self.ps)
        self.stop = threading.Event()

    def run(self):
        while not self.stop.is_set():
            for i, p in enumerate(self.ps):
                try:
                    self.peak[i] = max(self.peak[i], p.memory_info().rss)
                except psutil.NoSuchProcess:
                    pass
            self.stop.wait(0.2)


def campaign(cluster, out, samples, faults, batch_size, seed):
    t0 = time.perf_counter()
    df = ema_phm.campaign(out, commands=COMMANDS, faults=faults, dispersion=0.05, samples=samples, seed=seed,
                          client=cluster.client, batch_size=batch_size, progress=sys.stderr.isatty())
    return df, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--samples", type=int, default=50, help="dispersion samples of the 1- and 2-worker campaign")
    ap.add_argument("--big-samples", type=int, default=167, help="samples of the big campaign (x 60 runs each)")
    ap.add_argument("--batch-size", type=int, default=16)
    a = ap.parse_args()
    ema, monitor = ema_phm.default_fmus()
    faults4 = {"friction_factor": [1.0, 4.0], "coil_short": [0.0, 0.05]}
    report = {"cores": os.cpu_count(), "batch_size": a.batch_size}

    # the Rust floor: one core, no dask
    plan = ema_phm.campaign_module.plan(commands=COMMANDS, faults=faults4, dispersion=0.05, samples=10, seed=99)
    runs = ema_phm.campaign_module._batch_runs(plan, [c for c in plan if c.startswith("fault.")],
                                               [c for c in plan if c.startswith("param.")])
    ema_phm.run_batch(runs[:3])
    t0 = time.perf_counter()
    ema_phm.run_batch(runs)
    report["rust_one_core_runs_per_s"] = len(runs) / (time.perf_counter() - t0)
    print(f"Rust run_batch, one core, no dask: {report['rust_one_core_runs_per_s']:.1f} runs/s "
          f"({len(runs)} runs)", flush=True)

    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for workers in (1, 2):
            c = Cluster(workers, d)
            try:
                campaign(c, None, 2 * workers, faults4, 1, seed=1000 + workers)  # warm-up
                df, wall = campaign(c, d / f"w{workers}.parquet", a.samples, faults4, a.batch_size, seed=1)
                rate = len(df) / wall
                report[f"workers_{workers}_runs_per_s"] = rate
                print(f"{workers} worker(s): {len(df)} runs in {wall:.2f} s: {rate:.1f} runs/s", flush=True)
            finally:
                c.close()

        c = Cluster(2, d)
        try:
            faults20 = {"friction_factor": ema_phm.map_levels("friction_factor", 5),
                        "coil_short": ema_phm.map_levels("coil_short", 4)}
            campaign(c, None, 2, faults4, 1, seed=2000)  # warm-up
            sampler = MemorySampler(c.procs)
            sampler.start()
            sched = psutil.Process(c.procs[0].pid)
            me = psutil.Process()
            # the scheduler's own load with nothing to do (heartbeats, event loop), to tell it
            # from its cost per task
            idle0, me_idle0, t_idle = sum(sched.cpu_times()[:2]), sum(me.cpu_times()[:2]), time.perf_counter()
            time.sleep(5.0)
            idle_rate = (sum(sched.cpu_times()[:2]) - idle0) / (time.perf_counter() - t_idle)
            me_idle_rate = (sum(me.cpu_times()[:2]) - me_idle0) / (time.perf_counter() - t_idle)
            cpu0, me0 = sum(sched.cpu_times()[:2]), sum(me.cpu_times()[:2])
            df, wall = campaign(c, d / "big.parquet", a.big_samples, faults20, a.batch_size, seed=2)
            sched_cpu = sum(sched.cpu_times()[:2]) - cpu0
            client_cpu = sum(me.cpu_times()[:2]) - me0
            sampler.stop.set()
            sampler.join()
            tasks = -(-len(df) // a.batch_size)
            report.update(big_runs=len(df), big_wall_s=wall, big_runs_per_s=len(df) / wall,
                          big_tasks=tasks, scheduler_cpu_ms_per_task=1e3 * sched_cpu / tasks,
                          scheduler_idle_cpu_fraction=idle_rate,
                          scheduler_cpu_ms_per_task_above_idle=1e3 * (sched_cpu - idle_rate * wall) / tasks,
                          client_cpu_ms_per_task=1e3 * client_cpu / tasks,
                          client_idle_cpu_fraction=me_idle_rate,
                          client_cpu_ms_per_task_above_idle=1e3 * (client_cpu - me_idle_rate * wall) / tasks,
                          scheduler_peak_rss_mib=sampler.peak[0] / 2**20,
                          worker_peak_rss_mib=[p / 2**20 for p in sampler.peak[1:]],
                          table_mib=(d / "big.parquet").stat().st_size / 2**20)
            print(f"dispersion campaign (+-5 %, {len(df)} runs, {tasks} tasks) on 2 workers: {wall:.1f} s, "
                  f"{len(df) / wall:.1f} runs/s; CPU per task: scheduler {1e3 * sched_cpu / tasks:.2f} ms "
                  f"({1e3 * (sched_cpu - idle_rate * wall) / tasks:.2f} ms above its idle {100 * idle_rate:.1f} %), "
                  f"client {1e3 * client_cpu / tasks:.2f} ms ({1e3 * (client_cpu - me_idle_rate * wall) / tasks:.2f} ms "
                  f"above its idle {100 * me_idle_rate:.1f} %); scheduler "
                  f"peak RSS {sampler.peak[0] / 2**20:.0f} MiB; workers peak RSS "
                  + ", ".join(f"{p / 2**20:.0f} MiB" for p in sampler.peak[1:])
                  + f"; table {report['table_mib']:.1f} MiB", flush=True)
        finally:
            c.close()
    print(json.dumps(report))


if __name__ == "__main__":
    main()
