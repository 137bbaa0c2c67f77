"""`python -m ema_phm campaign ...`: a campaign on dask (see `ema_phm.campaign`), its table
written as Parquet; rerunning with the same `--out` skips the runs already there."""

from __future__ import annotations

import argparse
import sys

import ema_phm


def _levels(spec: str) -> tuple[str, list[float] | int]:
    """`friction_factor=1,2,4` (levels) or `friction_factor:8` (8 map levels from the FMU)."""
    if "=" in spec:
        name, vals = spec.split("=", 1)
        return name, [float(v) for v in vals.split(",") if v]
    if ":" in spec:
        name, n = spec.split(":", 1)
        return name, int(n)
    raise argparse.ArgumentTypeError(f"--fault {spec!r}: give NAME=v1,v2,... or NAME:N")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ema_phm", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("campaign", help="fault levels x commands x dispersion on dask, table as Parquet")
    c.add_argument("--out", required=True, help="Parquet file of the table (read first: its runs are skipped)")
    c.add_argument("--ema", help="EMA FMU (default $EMA_DIST/ema.fmu, dist/ema.fmu)")
    c.add_argument("--monitor", help="monitor FMU (default $EMA_DIST/ema_monitor.fmu)")
    c.add_argument("--command", action="append", dest="commands",
                   help="standard command (repeatable; default the map commands sine, ol_step, ramp)")
    c.add_argument("--fault", action="append", type=_levels, dest="faults",
                   help="NAME=v1,v2,... or NAME:N map levels (repeatable; default friction_factor:8 coil_short:6)")
    c.add_argument("--dispersion", type=float, default=0.0, help="+- fraction of the physical parameters (0.05 = 5 %%)")
    c.add_argument("--samples", type=int, default=1, help="Monte Carlo samples per command and fault point")
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--param", action="append", dest="parameters",
                   help="physical parameter to disperse (repeatable; default ema_phm.dispersion_parameters())")
    c.add_argument("--scheduler", help="tcp://HOST:PORT of a running dask scheduler (default: a LocalCluster)")
    c.add_argument("--workers", type=int, help="LocalCluster worker processes (default: one per core)")
    c.add_argument("--batch-size", type=int, default=64, help="runs per dask task (about 0.5 s of work)")
    c.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)

    faults = None
    if a.faults:
        faults = {}
        for name, v in a.faults:
            faults[name] = ema_phm.map_levels(name, v, ema=a.ema, monitor=a.monitor) if isinstance(v, int) else v
    try:
        df = ema_phm.campaign(a.out, ema=a.ema, monitor=a.monitor, commands=a.commands or ema_phm.campaign_module.MAP_COMMANDS,
                              faults=faults, dispersion=a.dispersion, samples=a.samples, seed=a.seed,
                              parameters=a.parameters, scheduler=a.scheduler, n_workers=a.workers,
                              batch_size=a.batch_size, progress=not a.no_progress)
    except (ema_phm.FmuError, ValueError) as e:
        print(f"python -m ema_phm: error: {e}", file=sys.stderr)
        return 1
    print(f"{len(df)} runs in {a.out} ({df.attrs['executed']} run now, {len(df) - df.attrs['executed']} already there)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
