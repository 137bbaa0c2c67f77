"""Campaigns on dask.distributed: fault levels x standard commands x parameter dispersion.

A campaign is a plan of runs (one row per run: the command, every study fault's level, the
Monte Carlo sample and the physical parameters it sets), cut into batches; each batch is one
dask task that runs in Rust (`ema_phm._core.run_batch`, GIL released) on a worker. Results come
back as rows of the same table (C of every common signal, spectral lines), written as Parquet.

- Resumable: a run is identified by its inputs (`run_id`, a hash of the command and the exact
  bits of every value it sets); a rerun skips the runs already in the table. Each finished
  batch is written at once to `<out>.parts/`, so an interrupted campaign keeps what it did;
  the parts are folded into `<out>` at the end.
- Dispersion: a seeded Monte Carlo over the physical parameters: sample s of seed S draws each
  parameter uniformly within +-`dispersion` (a fraction: 0.05 is the paper's +-5 %) of its
  reference value, from `numpy.random.default_rng([S, s])`, so sample s is the same physical
  unit under every command and fault level (a map per sample). The monitor stays nominal: it
  is the ideal model the EMA is compared with.
- Where: an embedded `LocalCluster` (one single-threaded worker process per core) by default,
  `scheduler="tcp://HOST:PORT"` for an existing cluster, or `client=` a `distributed.Client`.
  Workers read the FMUs at the same path as the client (a shared file system).
- Progress: the dask dashboard's address is printed, and a progress bar on stderr.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from . import FaultMap, _fmus, dispersion_parameters, map_levels, nominal_faults, paper_map_parameters, study_faults

INPUT_COLUMNS = ("run_id", "command", "sample", "seed", "dispersion")
MAP_COMMANDS = ("sine", "ol_step", "ramp")  # the CLI's map commands, in its order


def _fault_var(name: str) -> str:
    for f in study_faults():
        if name in (f["key"], f["var"]):
            return f["var"]
    raise ValueError(f"unknown fault `{name}` ({', '.join(f['key'] for f in study_faults())})")


def _run_id(command: str, faults: Sequence[tuple[str, float]], params: Sequence[tuple[str, float]]) -> str:
    """The identity of a run: its command and the exact bits of every value it sets."""
    h = hashlib.sha256(command.encode())
    for name, v in sorted(faults) + sorted(params):
        h.update(b"\0" + name.encode() + b"=" + float(v).hex().encode())
    return h.hexdigest()[:20]


def dispersed_values(parameters: Sequence[str], dispersion: float, seed: int, sample: int) -> list[tuple[str, float]]:
    """Sample `sample` of the Monte Carlo: each parameter uniform within +-dispersion of its reference."""
    if dispersion == 0.0 or not parameters:
        return []
    ref = {p["name"]: p["reference"] for p in __import__("ema_phm").physical_parameters()}
    unknown = [p for p in parameters if p not in ref]
    if unknown:
        raise ValueError(f"unknown physical parameters {unknown}")
    u = np.random.default_rng([seed, sample]).uniform(-1.0, 1.0, len(parameters))
    return [(p, float(ref[p] * (1.0 + dispersion * x))) for p, x in zip(parameters, u)]


def plan(
    *,
    ema=None,
    monitor=None,
    commands: Sequence[str] = MAP_COMMANDS,
    faults: Mapping[str, Sequence[float]] | None = None,
    dispersion: float = 0.0,
    samples: int = 1,
    seed: int = 0,
    parameters: Sequence[str] | None = None,
) -> pd.DataFrame:
    """The runs of a campaign, one row each, inputs only (see the module comment).

    `faults` maps a fault (key `friction_factor`, `coil_short`... or FMU variable) to its
    levels; the others stay at their nominal values. Default: the CLI's default map grid,
    friction 8 levels x coil short 6 levels. The runs come in the CLI's order: command, then
    the last fault's level, then the first's, then the sample."""
    if not 0.0 <= dispersion < 1.0:
        raise ValueError(f"dispersion is a fraction in [0, 1) (0.05 = +-5 %), got {dispersion}")
    if faults is None:
        faults = {
            "friction_factor": map_levels("friction_factor", 8, ema=ema, monitor=monitor),
            "coil_short": map_levels("coil_short", 6, ema=ema, monitor=monitor),
        }
    grid = [(_fault_var(k), [float(x) for x in v]) for k, v in faults.items()]
    nominal = nominal_faults(ema=ema, monitor=monitor)
    params = list(dispersion_parameters() if parameters is None else parameters) if dispersion else []
    draws = [dispersed_values(params, dispersion, seed, s) for s in range(samples)]
    rows = []
    for command in commands:
        for point in _grid_points(grid):
            fs = [(var, point.get(var, v)) for var, v in nominal.items()]
            for s, ps in enumerate(draws):
                row = {"run_id": _run_id(command, fs, ps), "command": command, "sample": s, "seed": seed,
                       "dispersion": float(dispersion)}
                row.update(dict(fs))
                row.update({f"param.{n}": v for n, v in ps})
                rows.append(row)
    df = pd.DataFrame(rows)
    return df.drop_duplicates("run_id", ignore_index=True)


def _grid_points(grid):
    """Every combination of levels, the last fault varying slowest (the CLI's order)."""
    if not grid:
        yield {}
        return
    (var, levels), rest = grid[0], grid[1:]
    for tail in _grid_points(rest):
        for v in levels:
            yield {var: v, **tail}


def _batch_runs(rows: pd.DataFrame, fault_vars: Sequence[str], param_cols: Sequence[str]):
    """The runs of table rows as `run_batch` takes them: `[(command, faults, params)]`
    (column-wise through numpy: a loop over pandas rows costs more than the runs' transfer)."""
    names = [c[len("param."):] for c in param_cols]
    faults = rows[list(fault_vars)].to_numpy(dtype=float).tolist()
    params = rows[list(param_cols)].to_numpy(dtype=float).tolist() if param_cols else [[] for _ in range(len(rows))]
    return [
        (c, list(zip(fault_vars, f)), [(n, v) for n, v in zip(names, p) if not math.isnan(v)])
        for c, f, p in zip(rows["command"].tolist(), faults, params)
    ]


def run_batch_task(ema: str, monitor: str, run_ids: list[str], runs_json: str):
    """The dask task: one batch of runs in Rust. The runs come as one JSON string (Python's
    float repr round-trips exactly), not nested lists, which dask would walk element by element
    looking for task references. Returns `(run_ids, columns, values)`, the records as one
    float64 matrix (one row per run): it pickles at a fraction of the cost of a list of dicts."""
    from . import _core

    records = _core.run_batch(ema, monitor, [(c, [tuple(x) for x in f], [tuple(x) for x in p])
                                             for c, f, p in json.loads(runs_json)])
    columns = list(records[0]) if records else []
    values = np.array([[r[c] for c in columns] for r in records], dtype=np.float64).reshape(len(records), len(columns))
    return run_ids, columns, values


# An interrupted campaign keeps the batches finished up to this long before it stopped: the
# client writes them to `<out>.parts/` in one file per interval, not one per batch (a Parquet
# file per batch costs the client more CPU than a worker spends on a small batch).
FLUSH_SECONDS = 2.0


class _Progress:
    """A one-line progress bar on stderr (runs done, rate, eta)."""

    def __init__(self, total: int, enabled: bool):
        self.total, self.done, self.t0 = total, 0, time.perf_counter()
        self.enabled = enabled and total > 0
        self._last = 0.0

    def update(self, n: int):
        self.done += n
        now = time.perf_counter()
        if self.enabled and (now - self._last > 0.2 or self.done == self.total):
            self._last = now
            el = now - self.t0
            rate = self.done / el if el > 0 else 0.0
            eta = (self.total - self.done) / rate if rate > 0 else float("nan")
            w = 30
            fill = int(w * self.done / self.total)
            bar = "=" * fill + (">" if fill < w else "") + " " * (w - fill - 1)
            sys.stderr.write(f"\rcampaign [{bar}] {self.done}/{self.total} runs, {rate:.1f} runs/s, "
                             f"{el:.0f} s elapsed, eta {eta:.0f} s ")
            sys.stderr.flush()

    def close(self):
        if self.enabled:
            sys.stderr.write("\n")


def _parts_dir(out: Path) -> Path:
    return out.with_name(out.name + ".parts")


def _read_table(out: Path | None) -> pd.DataFrame:
    """The table so far: `<out>` and the batches of an interrupted run in `<out>.parts/`."""
    if out is None:
        return pd.DataFrame()
    frames = []
    if out.exists():
        frames.append(pd.read_parquet(out))
    parts = _parts_dir(out)
    if parts.is_dir():
        frames += [pd.read_parquet(p) for p in sorted(parts.glob("*.parquet"))]
    if not frames:
        return pd.DataFrame()
    return pd.concat(frames, ignore_index=True).drop_duplicates("run_id", keep="first", ignore_index=True)


def _write_atomic(df: pd.DataFrame, path: Path):
    tmp = path.with_name(path.name + ".tmp")
    df.to_parquet(tmp, index=False)
    os.replace(tmp, path)


def campaign(
    out: str | os.PathLike | None = None,
    *,
    ema=None,
    monitor=None,
    commands: Sequence[str] = MAP_COMMANDS,
    faults: Mapping[str, Sequence[float]] | None = None,
    dispersion: float = 0.0,
    samples: int = 1,
    seed: int = 0,
    parameters: Sequence[str] | None = None,
    client=None,
    scheduler: str | None = None,
    n_workers: int | None = None,
    batch_size: int = 64,
    progress: bool = True,
    on_progress=None,
) -> pd.DataFrame:
    """Run a campaign (see the module comment and `plan`) and return its table: the inputs
    and results of every run of the plan, in plan order. With `out`, the table is read first
    (runs already there are skipped) and written as Parquet (all its runs, this plan's and
    earlier ones'). `df.attrs["executed"]` is the number of runs made by this call.
    `on_progress(done, total)` is called after each finished batch, in the calling thread."""
    from distributed import Client, LocalCluster, as_completed

    ema, monitor = _fmus(ema, monitor)
    runs = plan(ema=ema, monitor=monitor, commands=commands, faults=faults, dispersion=dispersion,
                samples=samples, seed=seed, parameters=parameters)
    out = Path(out) if out is not None else None
    table = _read_table(out)
    done = set(table["run_id"]) if "run_id" in table else set()
    todo = runs[~runs["run_id"].isin(done)]
    fault_vars = [c for c in runs.columns if c.startswith("fault.")]
    param_cols = [c for c in runs.columns if c.startswith("param.")]
    new_frames = []
    if len(todo):
        if batch_size < 1:
            raise ValueError("batch_size must be >= 1")
        own_cluster = None
        if client is None:
            if scheduler:
                # results straight from the workers, not relayed by the scheduler
                client = Client(scheduler, direct_to_workers=True)
            else:
                own_cluster = LocalCluster(n_workers=n_workers or os.cpu_count() or 1, threads_per_worker=1,
                                           processes=True, dashboard_address="127.0.0.1:0")
                client = Client(own_cluster)
        owns_client = own_cluster is not None or scheduler is not None
        try:
            if progress:
                try:
                    link = client.dashboard_link or "none"
                except KeyError:  # a scheduler started without one
                    link = "none (the scheduler serves no dashboard)"
                print(f"dask dashboard: {link}", file=sys.stderr)
            parts = _parts_dir(out) if out is not None else None
            if parts is not None:
                parts.mkdir(parents=True, exist_ok=True)
            starts = range(0, len(todo), batch_size)
            batches = [todo.iloc[i:i + batch_size].reset_index(drop=True) for i in starts]
            todo_runs = _batch_runs(todo, fault_vars, param_cols)  # once: per batch it costs 1.4 ms
            futures = []
            for i, b in zip(starts, batches):
                ids = list(b["run_id"])
                key = "ema-phm-batch-" + hashlib.sha256("".join(ids).encode()).hexdigest()[:24]
                futures.append(client.submit(run_batch_task, ema, monitor, ids,
                                             json.dumps(todo_runs[i:i + batch_size]), key=key, pure=False))
            inputs = {f.key: b for f, b in zip(futures, batches)}
            bar = _Progress(len(todo), progress)
            pending, last_flush = [], time.monotonic()

            def flush():
                nonlocal pending, last_flush
                if parts is not None and pending:
                    part = pd.concat(pending, ignore_index=True)
                    _write_atomic(part, parts / f"part-{part['run_id'].iloc[0]}.parquet")
                pending, last_flush = [], time.monotonic()

            try:
                for fut, (ids, columns, values) in as_completed(futures, with_results=True):
                    b = inputs[fut.key]
                    if list(b["run_id"]) != list(ids):
                        raise RuntimeError(f"task {fut.key} returned the results of other runs")
                    frame = pd.concat([b, pd.DataFrame(values, columns=columns)], axis=1)
                    new_frames.append(frame)
                    pending.append(frame)
                    if time.monotonic() - last_flush >= FLUSH_SECONDS:
                        flush()
                    bar.update(len(frame))
                    if on_progress is not None:
                        on_progress(bar.done, bar.total)
            finally:
                flush()
                bar.close()
        finally:
            if owns_client:
                client.close()
            if own_cluster is not None:
                own_cluster.close()
    table = pd.concat([t for t in [table, *new_frames] if len(t)], ignore_index=True) if (len(table) or new_frames) \
        else pd.DataFrame(columns=runs.columns)
    if out is not None and new_frames:
        _write_atomic(table, out)
        parts = _parts_dir(out)
        for p in parts.glob("*.parquet"):
            p.unlink()
        parts.rmdir()
    result = runs[["run_id"]].merge(table, on="run_id", how="left", validate="one_to_one")
    result.attrs["executed"] = sum(len(f) for f in new_frames)
    return result


def maps_from_table(table: pd.DataFrame, g1: str = "friction_factor", g2: str = "coil_short",
                    parameters: Sequence[tuple[str, str, str]] | None = None, sample: int | None = None) -> list[FaultMap]:
    """Fault maps from a campaign table: for each (command, signal, label) (default: the
    paper's three), C of the signal at every (g1, g2) level, with the library's quality checks.
    `sample` picks one Monte Carlo sample (a dispersion map); a grid point without a run is an error."""
    v1, v2 = _fault_var(g1), _fault_var(g2)
    t = table if sample is None else table[table["sample"] == sample]
    maps = []
    for command, signal, label in parameters or paper_map_parameters():
        sub = t[t["command"] == command]
        l1, l2 = np.sort(sub[v1].unique()), np.sort(sub[v2].unique())
        grid = sub.pivot_table(index=v2, columns=v1, values=f"c.{signal}", aggfunc="count")
        if (grid.reindex(index=l2, columns=l1).fillna(0).to_numpy() != 1).any():
            raise ValueError(f"map {label}: every grid point needs exactly one run (filter by sample?)")
        values = sub.pivot(index=v2, columns=v1, values=f"c.{signal}").reindex(index=l2, columns=l1).to_numpy()
        maps.append(FaultMap(v1, l1, v2, l2, label, values).with_quality())
    return maps
