"""Using the FMUs from fmpy: the paper's 20 Hz, 1 mrad sine on the EMA, nominal and with
4x nominal friction, and on the monitor; prints the correlation coefficient C (paper eq. 2)
of the EMA against the monitor for a few signals.

    .venv/bin/python examples/fmpy_sine_and_fault.py [--dist dist] [--t-end 0.21] [--csv out.csv]
"""

import argparse
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

OUTPUTS = ["user.position", "user.velocity", "motor.velocity", "motor.torque", "control.current_reference"]


def sine_input(t_end, dt=1e-4, amplitude=0.001, freq=20.0, start=0.01):
    """fmpy input signal: a structured array with a 'time' column and one column per input."""
    t = np.arange(0.0, t_end + dt / 2, dt)
    theta = np.where(t >= start, amplitude * np.sin(2 * np.pi * freq * (t - start)), 0.0)
    sig = np.zeros(len(t), dtype=[("time", float), ("command.position", float), ("load.torque", float)])
    sig["time"], sig["command.position"] = t, theta
    return sig


def run(fmu, t_end, start_values=None):
    return simulate_fmu(
        str(fmu),
        start_time=0.0,
        stop_time=t_end,
        output_interval=1e-4,  # communication step [s]
        input=sine_input(t_end),
        start_values=start_values or {},  # e.g. {"fault.friction_factor": 4.0}
        output=OUTPUTS,
    )


def corr(x_t, x_m):
    """Correlation coefficient of the paper, eq. 2: int(x_T x_M) / int(x_T^2)."""
    return float(np.sum(x_t * x_m) / np.sum(x_t * x_t))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dist", default=Path(__file__).resolve().parents[1] / "dist", type=Path)
    ap.add_argument("--t-end", default=0.21, type=float)
    ap.add_argument("--csv", type=Path, help="write the nominal EMA run to this CSV file")
    a = ap.parse_args()

    monitor = run(a.dist / "ema_monitor.fmu", a.t_end)
    runs = {
        "nominal": run(a.dist / "ema.fmu", a.t_end),
        "friction 4xNC": run(a.dist / "ema.fmu", a.t_end, {"fault.friction_factor": 4.0}),
    }
    print(f"sine 20 Hz, 1 mrad, {a.t_end} s; C = EMA vs monitor (paper eq. 2)")
    print(f"{'case':<15}" + "".join(f"{n:>27}" for n in OUTPUTS))
    for name, res in runs.items():
        print(f"{name:<15}" + "".join(f"{corr(res[n], monitor[n]):>27.4f}" for n in OUTPUTS))
    if a.csv:
        res = runs["nominal"]
        np.savetxt(a.csv, np.column_stack([res[n] for n in res.dtype.names]), delimiter=",",
                   header=",".join(res.dtype.names), comments="")
        print(f"wrote {a.csv}")


if __name__ == "__main__":
    main()
