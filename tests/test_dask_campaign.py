"""Campaigns of the ema_phm package on a real dask cluster: a `dask scheduler` and two
`dask worker` processes on 127.0.0.1 (started here, stopped at the end). One worker is killed
in the middle of a campaign; dask reschedules its lost task on the other, and every run is in
the table exactly once, equal bit for bit to the same run made locally. Then the table is
resumed: a rerun makes no run, a larger campaign only the new ones; and `python -m ema_phm
campaign --scheduler ...` writes the same table format.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import FMU_FILES, REPO

# not importorskip: scripts/setup.sh builds and installs the package, so a missing one is an error
import ema_phm  # noqa: E402
import distributed  # noqa: E402

EMA, MONITOR = str(FMU_FILES["ema"]), str(FMU_FILES["ema_monitor"])
DASK = Path(sys.executable).with_name("dask")
# 3 commands x 2 x 2 fault levels x 25 dispersion samples = 300 runs, 4 runs a task
CAMPAIGN = dict(commands=("sine", "ol_step", "ramp"), faults={"friction_factor": [1.0, 4.0], "coil_short": [0.0, 0.05]},
                dispersion=0.05, seed=7, batch_size=4)


def _start(args, log: Path) -> subprocess.Popen:
    # its own session, so that killing it kills nothing else
    return subprocess.Popen([str(DASK), *args], stdout=log.open("w"), stderr=subprocess.STDOUT, cwd=REPO,
                            start_new_session=True)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    d = tmp_path_factory.mktemp("dask")
    sched_file = d / "scheduler.json"
    procs = [_start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                     "--scheduler-file", str(sched_file)], d / "scheduler.log")]
    try:
        deadline = time.monotonic() + 60
        while not sched_file.exists():
            assert procs[0].poll() is None, (d / "scheduler.log").read_text()
            assert time.monotonic() < deadline, "the dask scheduler did not start in 60 s"
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        # no nanny: a killed worker stays dead (a nanny would start a new one)
        for i in range(2):
            procs.append(_start(["worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                                 "--host", "127.0.0.1", "--name", f"w{i}"], d / f"worker{i}.log"))
        client = distributed.Client(address, timeout=60)
        client.wait_for_workers(2, timeout=60)
        yield address, client, procs
        client.close()
    finally:
        # workers first: a worker whose scheduler is gone keeps trying to reconnect
        for p in procs[1:] + procs[:1]:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


def _local(table):
    """The same runs made in this process, from the table's inputs."""
    runs = ema_phm.campaign_module._batch_runs(table, [c for c in table.columns if c.startswith("fault.")],
                                               [c for c in table.columns if c.startswith("param.")])
    return ema_phm.run_batch(runs, ema=EMA, monitor=MONITOR)


def test_a_killed_worker_loses_no_run(cluster, tmp_path):
    address, client, procs = cluster
    out = tmp_path / "campaign.parquet"
    parts = out.with_name(out.name + ".parts")
    n_runs = 3 * 2 * 2 * 25
    killed = {}

    def kill_w1(done, total):
        # kill worker w1 (SIGKILL: no goodbye to the scheduler) once a sixth of the runs are in
        if "at" not in killed and done >= total // 6:
            os.killpg(procs[2].pid, signal.SIGKILL)
            killed["at"] = done

    df = ema_phm.campaign(out, ema=EMA, monitor=MONITOR, samples=25, client=client, progress=False,
                          on_progress=kill_w1, **CAMPAIGN)
    assert "at" in killed and killed["at"] < n_runs
    assert procs[2].wait(timeout=10) == -signal.SIGKILL

    # the scheduler saw the worker go with a task in hand, and ran that task again elsewhere
    assert len(client.scheduler_info()["workers"]) == 1

    def lost_tasks(dask_scheduler):
        return sorted({str(k) for k, start, finish, *_ in dask_scheduler.transition_log
                       if str(k).startswith("ema-phm-batch-") and start == "processing" and finish != "memory"})

    lost = client.run_on_scheduler(lost_tasks)
    assert lost, "no task was lost with the worker: nothing was rescheduled"
    # and the campaign still has every run, exactly once
    assert len(df) == n_runs == df["run_id"].nunique()
    assert not df["c.user.position"].isna().any()
    assert df.attrs["executed"] == n_runs
    # the table on disk is the same, with the inputs of every run
    on_disk = ema_phm.campaign_module._read_table(out)
    assert len(on_disk) == n_runs and set(on_disk["run_id"]) == set(df["run_id"])
    assert not parts.exists()
    params = [c for c in df.columns if c.startswith("param.")]
    assert len(params) == len(ema_phm.dispersion_parameters())
    for c in params:  # +-5 % of the reference, 25 different units
        ref = next(p["reference"] for p in ema_phm.physical_parameters() if p["name"] == c[len("param."):])
        assert (np.abs(df[c] / ref - 1.0) <= 0.05).all() and df[c].nunique() == 25

    local = _local(df)
    results = [k for k in local[0]]
    for k in results:
        a, b = df[k].to_numpy(dtype=float), np.array([r[k] for r in local])
        assert np.array_equal(a, b, equal_nan=True), f"{k}: the cluster's runs differ from the local ones"


def test_a_campaign_resumes_from_its_table(cluster, tmp_path):
    address, client, _ = cluster
    out = tmp_path / "resume.parquet"
    small = dict(CAMPAIGN, commands=("sine",))
    first = ema_phm.campaign(out, ema=EMA, monitor=MONITOR, samples=3, client=client, progress=False, **small)
    assert first.attrs["executed"] == 12
    again = ema_phm.campaign(out, ema=EMA, monitor=MONITOR, samples=3, client=client, progress=False, **small)
    assert again.attrs["executed"] == 0 and again.equals(first)
    # more samples: only the new ones run; the first three units are the same draws
    more = ema_phm.campaign(out, ema=EMA, monitor=MONITOR, samples=5, client=client, progress=False, **small)
    assert more.attrs["executed"] == 8 and len(more) == 20 == more["run_id"].nunique()
    assert set(first["run_id"]) <= set(more["run_id"])
    # an interrupted campaign: the batches it finished are in <out>.parts and count as done
    out2 = tmp_path / "interrupted.parquet"
    parts = out2.with_name(out2.name + ".parts")
    parts.mkdir()
    first.iloc[:5].to_parquet(parts / "earlier.parquet", index=False)
    resumed = ema_phm.campaign(out2, ema=EMA, monitor=MONITOR, samples=3, client=client, progress=False, **small)
    assert resumed.attrs["executed"] == 7 and len(resumed) == 12 and not parts.exists()


def test_python_m_ema_phm_campaign_on_the_cluster(cluster, tmp_path):
    address, _, _ = cluster
    out = tmp_path / "cli.parquet"
    cmd = [sys.executable, "-m", "ema_phm", "campaign", "--out", str(out), "--ema", EMA, "--monitor", MONITOR,
           "--scheduler", address, "--command", "ol_step", "--fault", "friction_factor:3",
           "--fault", "coil_short=0,0.05", "--dispersion", "0.05", "--samples", "2", "--seed", "3"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=REPO)
    assert p.returncode == 0, p.stderr
    assert "12 runs in" in p.stdout and "(12 run now, 0 already there)" in p.stdout
    assert "dask dashboard:" in p.stderr and "campaign [" in p.stderr
    import pandas as pd
    df = pd.read_parquet(out)
    assert sorted(df["fault.friction_factor"].unique()) == list(ema_phm.map_levels("friction_factor", 3, ema=EMA,
                                                                                   monitor=MONITOR))
    # the same plan through the function gives the same runs
    same = ema_phm.campaign(None, ema=EMA, monitor=MONITOR, commands=("ol_step",), dispersion=0.05, samples=2, seed=3,
                            faults={"friction_factor": ema_phm.map_levels("friction_factor", 3, ema=EMA, monitor=MONITOR),
                                    "coil_short": [0.0, 0.05]}, scheduler=address, progress=False)
    assert set(same["run_id"]) == set(df["run_id"])
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=REPO)
    assert p.returncode == 0 and "(0 run now, 12 already there)" in p.stdout
