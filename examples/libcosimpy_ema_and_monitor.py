"""A libcosimpy (Open Simulation Platform) co-simulation of the EMA and its monitor side by
side, driven by the same high-slope ramp command (10 rad/s) through an override
manipulator; a time-series observer records the user velocity of both.  An EMA fault is
set as an initial value.

    .venv/bin/python examples/libcosimpy_ema_and_monitor.py [--dist dist] [--t-end 0.1] [--friction 1.0]
"""

import argparse
from pathlib import Path

import numpy as np
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

STEP = 1e-4  # communication step [s]


def value_references(execution, index):
    return {v.name.decode(): v.reference for v in execution.slave_variables(index)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dist", default=Path(__file__).resolve().parents[1] / "dist", type=Path)
    ap.add_argument("--t-end", default=0.1, type=float)
    ap.add_argument("--friction", default=1.0, type=float, help="fault.friction_factor of the EMA")
    a = ap.parse_args()
    log_output_level(CosimLogLevel.WARNING)

    ex = CosimExecution.from_step_size(step_size=int(round(STEP * 1e9)))  # nanoseconds
    ema_fmu = CosimLocalSlave(fmu_path=str(a.dist / "ema.fmu"), instance_name="ema")
    mon_fmu = CosimLocalSlave(fmu_path=str(a.dist / "ema_monitor.fmu"), instance_name="monitor")
    ema = ex.add_local_slave(local_slave=ema_fmu)
    mon = ex.add_local_slave(local_slave=mon_fmu)
    vr = {ema: value_references(ex, ema), mon: value_references(ex, mon)}

    ex.real_initial_value(ema, vr[ema]["fault.friction_factor"], a.friction)

    override = CosimManipulator.create_override()
    ex.add_manipulator(manipulator=override)
    series = CosimObserver.create_time_series()
    ex.add_observer(observer=series)
    for s in (ema, mon):
        series.start_time_series(s, vr[s]["user.velocity"], CosimVariableType.REAL)

    n = int(round(a.t_end / STEP))
    for k in range(n):
        command = 10.0 * max(0.0, k * STEP - 0.01)  # 10 rad/s ramp from 10 ms
        for s in (ema, mon):
            override.slave_real_values(s, [vr[s]["command.position"]], [command])
        if not ex.step():
            raise SystemExit(f"libcosim step {k} failed")

    v = {}
    for s in (ema, mon):
        times, _, values = series.time_series_real_samples(s, vr[s]["user.velocity"], from_step=1, sample_count=n)
        v[s] = np.asarray(values)
    t = np.asarray(times) * 1e-9
    tail = t > 0.6 * a.t_end
    print(f"ramp 10 rad/s, {a.t_end} s, EMA friction {a.friction} x NC")
    print(f"saturated user speed: EMA {v[ema][tail].mean():.4f} rad/s, monitor {v[mon][tail].mean():.4f} rad/s")
    c = float(np.sum(v[ema] * v[mon]) / np.sum(v[ema] ** 2))
    print(f"correlation coefficient C(user.velocity) = {c:.4f}")


if __name__ == "__main__":
    main()
