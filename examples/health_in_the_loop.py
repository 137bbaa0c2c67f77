"""Health in the loop: dist/ema_system.ssp run in libcosimpy (Open Simulation Platform) with the
EMA's dry friction growing from 1 to 6 times nominal over the run, and the health FMU's friction
estimate against the truth, with its interval; a plot is written with --plot.

    .venv/bin/python examples/health_in_the_loop.py [--dist dist] [--t-end 2.0] [--plot health.png]

The system is the SSP's (EMA with the Fig. 18 coil short and eccentricity, the monitor, the
health FMU fed by both); only the friction is changed: its start level is set to 1 and it grows
linearly to 6 at the end, by the EMA's tunable `fault.friction_rate` when the FMU has it, else
by the host writing `fault.friction_factor` before each step (the same line, sampled at the
communication points). The command is the standard sine, written by the host into
`command.position` of the three components (SSP engines cannot set the EMA's Enumeration
`command.builtin`); the health FMU's `health.command` is already `sine`, and
`health.command_wired` is set so that it also checks the command it receives.

Each estimate reads the sliding window that ends at the update, so the truth it is compared with
is the friction level averaged over that window (the level grows linearly, so its value at the
window's centre).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver

STEP = 1e-4  # communication step [s], the SSP's default experiment
T0, AMPLITUDE, FREQ = 0.01, 0.001, 20.0  # the standard sine: 1 mrad, 20 Hz from 10 ms
ESTIMATE = ("estimate.friction_factor.value", "estimate.friction_factor.low", "estimate.friction_factor.high")


# The health FMU's intervals are the projections of a 95 % joint region (phm::estimate), so each
# holds the truth with probability 0.95 or more: a miss now and then is what such intervals do
# (0.85 expected in 17). The run fails only when the misses are too many for that, at 1 %.
CONFIDENCE, ALARM = 0.95, 0.01


def chance_of_at_least(k: int, n: int, p: float) -> float:
    """P(X >= k) for X ~ Binomial(n, p): the chance of k or more misses in n estimates."""
    return sum(math.comb(n, j) * p**j * (1.0 - p) ** (n - j) for j in range(k, n + 1))


def sine(t: float) -> float:
    return AMPLITUDE * math.sin(2 * math.pi * FREQ * (t - T0)) if t >= T0 else 0.0


def references(ex, index: int) -> dict:
    return {v.name.decode(): v.reference for v in ex.slave_variables(index)}


class Run:
    """The SSP in libcosim, the three instances by name, the host's manipulator and observer."""

    def __init__(self, ssp: Path, f_start: float, rate: float, update_period: float):
        ex = CosimExecution.from_ssp_file(str(ssp))
        self.ex = ex
        self.idx = {name: ex.slave_index_from_instance_name(name) for name in ("ema", "monitor", "health")}
        missing = [name for name, i in self.idx.items() if i is None]
        if missing:
            raise SystemExit(f"{ssp} has no component {', '.join(missing)} (the health FMU is packaged with fmu-pack)")
        self.vr = {name: references(ex, i) for name, i in self.idx.items()}
        ema = self.idx["ema"]
        # The SSP's fig18 set holds 4 NC; initial values given here replace it.
        ex.real_initial_value(ema, self.vr["ema"]["fault.friction_factor"], f_start)
        self.rate_in_fmu = "fault.friction_rate" in self.vr["ema"]
        if self.rate_in_fmu:
            ex.real_initial_value(ema, self.vr["ema"]["fault.friction_rate"], rate)
        ex.boolean_initial_value(self.idx["health"], self.vr["health"]["health.command_wired"], True)
        # An estimate every update_period (the FMU's default is 0.5 s), to see it follow the growth.
        ex.real_initial_value(self.idx["health"], self.vr["health"]["health.update_period"], update_period)
        self.manip, self.last = CosimManipulator.create_override(), CosimObserver.create_last_value()
        ex.add_manipulator(manipulator=self.manip)
        ex.add_observer(observer=self.last)

    def step(self, command: float, friction: float | None):
        for name, i in self.idx.items():
            self.manip.slave_real_values(i, [self.vr[name]["command.position"]], [command])
        if friction is not None:
            self.manip.slave_real_values(self.idx["ema"], [self.vr["ema"]["fault.friction_factor"]], [friction])
        if not self.ex.step():
            raise SystemExit("libcosim step failed")

    def read(self, name: str, variables) -> list:
        return self.last.last_real_values(self.idx[name], [self.vr[name][v] for v in variables])

    def count(self) -> int:
        (c,) = self.last.last_integer_values(self.idx["health"], [self.vr["health"]["estimate.count"]])
        return c


def simulate(ssp: Path, t_end: float, f_start: float, f_end: float, window: float, update_period: float):
    """Runs the system; returns the friction truth at every step and, per estimate, its time,
    the window-mean truth, value, low and high."""
    rate = (f_end - f_start) / t_end
    run = Run(ssp, f_start, rate, update_period)
    n = int(round(t_end / STEP))
    truth = np.array([f_start + rate * k * STEP for k in range(n + 1)])  # level at each communication point
    estimates, seen = [], 0
    for k in range(n):
        t = k * STEP
        run.step(sine(t), None if run.rate_in_fmu else float(truth[k]))
        count = run.count()
        if count > seen:
            seen = count
            t_now = (k + 1) * STEP
            value, low, high = run.read("health", ESTIMATE)
            estimates.append((t_now, f_start + rate * (t_now - window / 2), value, low, high))
    return np.arange(n + 1) * STEP, truth, np.array(estimates).reshape(-1, 5), run.rate_in_fmu


def plot(path: Path, t, truth, est):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(t, truth, color="k", lw=1.2, label="friction factor (truth)")
    if len(est):
        err = [est[:, 2] - est[:, 3], est[:, 4] - est[:, 2]]
        ax.errorbar(est[:, 0], est[:, 2], yerr=err, fmt="o", color="C3", capsize=3,
                    label="health FMU estimate [low, high]")
        ax.plot(est[:, 0], est[:, 1], "x", color="C0", label="truth averaged over the estimate's window")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("friction factor [x NC]")
    ax.set_title("Health in the loop: ema_system.ssp in libcosim, friction 1 -> 6")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dist", default=Path(__file__).resolve().parents[1] / "dist", type=Path)
    ap.add_argument("--t-end", default=2.0, type=float, help="simulated time [s]")
    ap.add_argument("--f-start", default=1.0, type=float)
    ap.add_argument("--f-end", default=6.0, type=float)
    ap.add_argument("--window", default=0.1, type=float, help="the health FMU's health.window [s] (its default)")
    ap.add_argument("--update-period", default=0.1, type=float, help="the health FMU's health.update_period [s]")
    ap.add_argument("--plot", type=Path, help="write the figure to this PNG")
    a = ap.parse_args()
    log_output_level(CosimLogLevel.ERROR)  # libcosim warns about each Enumeration it skips

    t, truth, est, rate_in_fmu = simulate(a.dist / "ema_system.ssp", a.t_end, a.f_start, a.f_end, a.window,
                                       a.update_period)
    how = "fault.friction_rate" if rate_in_fmu else "the host writing fault.friction_factor"
    print(f"friction {a.f_start:g} -> {a.f_end:g} over {a.t_end:g} s by {how}; {len(est)} estimates")
    inside = 0
    for tk, mean_truth, value, low, high in est:
        ok = low <= mean_truth <= high
        inside += ok
        print(f"  t = {tk:6.3f} s  truth {mean_truth:5.2f}  estimate {value:5.2f} in [{low:5.2f}, {high:5.2f}]"
              f"  {'inside' if ok else 'OUTSIDE'}")
    if len(est):
        worst = float(np.max(np.abs(est[:, 2] - est[:, 1])))
        print(f"{inside} of {len(est)} estimates hold the truth within its interval; largest |error| {worst:.2f} NC")
    if a.plot:
        plot(a.plot, t, truth, est)
        print(f"wrote {a.plot}")
    if len(est) == 0:
        raise SystemExit("no estimate was made")
    misses = len(est) - inside
    p_misses = chance_of_at_least(misses, len(est), 1.0 - CONFIDENCE)
    print(f"{misses} misses; with {CONFIDENCE:.0%} intervals, {misses} or more misses in {len(est)} happen "
          f"with probability {p_misses:.3f}")
    if p_misses < ALARM:
        raise SystemExit(f"the intervals miss the truth more often than {CONFIDENCE:.0%} intervals would "
                         f"(probability {p_misses:.4f} < {ALARM})")


if __name__ == "__main__":
    main()
