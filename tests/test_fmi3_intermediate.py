"""Intermediate update of the FMI 3.0 FMUs, through fmpy's FMU3Slave: a host drives
`command.position` from the intermediate-update callback at every internal grid point inside
1 ms communication steps, and the result equals, bit for bit, a run whose communication step
is the internal step and that sets the same command values before each step.

All outputs are compared bit for bit at every 1 ms point: positions, velocities and currents
are states, and `motor.torque` / `control.current_reference` are, while the callback is in
use, means over the last internal step (README, "FMI 3.0") -- which in the reference run,
where the communication step *is* the internal step, is the mean over its last step.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave

from conftest import DIST

FMI3_FILES = {"ema": DIST / "fmi3" / "ema.fmu", "ema_monitor": DIST / "fmi3" / "ema_monitor.fmu"}
SOLVER_STEP = {"ema": "solver.step", "ema_monitor": "solver.monitor_step"}
COMM = 1e-3  # s, the host's communication step
N_COMM = 20  # 20 ms: a 50 Hz sine through one period


def command(k: int, dt: float) -> float:
    """The command at internal grid point k: a 50 Hz sine on a slow ramp (every grid value differs;
    small enough that the current reference stays inside its limit)."""
    t = k * dt
    return 1e-3 * math.sin(2.0 * math.pi * 50.0 * t) + 0.02 * t


class Run:
    def __init__(self, key: str, intermediate=None):
        assert FMI3_FILES[key].is_file(), f"{FMI3_FILES[key]} missing (run fmu-pack)"
        self.unzipdir = extract(str(FMI3_FILES[key]))
        md = read_model_description(self.unzipdir)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.outputs = [v.name for v in md.modelVariables if v.causality == "output"]
        self.dt = float(next(v.start for v in md.modelVariables if v.name == SOLVER_STEP[key]))
        self.s = FMU3Slave(guid=md.guid, unzipDirectory=self.unzipdir,
                           modelIdentifier=md.coSimulation.modelIdentifier, instanceName="iu")
        self.s.instantiate(intermediateUpdate=intermediate)
        self.s.enterInitializationMode(startTime=0.0)
        self.s.exitInitializationMode()

    def set_command(self, value: float):
        self.s.setFloat64([self.vr["command.position"]], [value])

    def outputs_now(self) -> np.ndarray:
        return np.array(self.s.getFloat64([self.vr[o] for o in self.outputs]))

    def close(self):
        self.s.terminate()
        self.s.freeInstance()


def run_with_callback(key: str, set_in_callback: bool = True):
    """1 ms steps; the command set before each step and, in the callback, at every internal point."""
    seen: list[int] = []
    errors: list[BaseException] = []
    holder: dict = {}

    def on_intermediate(env, t, set_requested, get_allowed, step_finished, can_return_early, early_req, early_time):
        try:
            r = holder["run"]
            assert set_requested and not get_allowed
            k = round(t / r.dt)
            assert abs(t - k * r.dt) < 1e-6 * r.dt, t
            seen.append(k)
            if set_in_callback:
                r.set_command(command(k, r.dt))
        except BaseException as e:  # ctypes swallows exceptions raised in callbacks
            errors.append(e)

    r = Run(key, intermediate=on_intermediate)
    holder["run"] = r
    per = round(COMM / r.dt)
    rows, t = [], 0.0
    for n in range(N_COMM):
        r.set_command(command(n * per, r.dt))
        r.s.doStep(t, COMM)
        t += COMM
        rows.append(r.outputs_now())
    r.close()
    assert not errors, errors[:3]
    return np.array(rows), seen, r


def run_at_internal_step(key: str):
    """Communication step = internal step; the same command values set before each step."""
    r = Run(key)
    per = round(COMM / r.dt)
    rows, t = [], 0.0
    for k in range(N_COMM * per):
        r.set_command(command(k, r.dt))
        r.s.doStep(t, r.dt)
        t += r.dt
        if (k + 1) % per == 0:
            rows.append(r.outputs_now())
    r.close()
    return np.array(rows), r


@pytest.mark.parametrize("key", ("ema", "ema_monitor"))
def test_intermediate_update_equals_the_command_at_every_internal_step(key):
    a, seen, ra = run_with_callback(key)
    per = round(COMM / ra.dt)
    # The callback ran at every internal point strictly inside each step, not at its ends.
    expected = [n * per + j for n in range(N_COMM) for j in range(1, per)]
    assert seen == expected
    b, _ = run_at_internal_step(key)
    assert a.shape == b.shape == (N_COMM, len(ra.outputs))
    for j, o in enumerate(ra.outputs):
        assert np.array_equal(a[:, j].view(np.uint64), b[:, j].view(np.uint64)), \
            f"{key} {o}: max |diff| {np.max(np.abs(a[:, j] - b[:, j]))}"
    assert np.ptp(a[:, ra.outputs.index("user.position")]) > 5e-4, "the actuator follows the command"


@pytest.mark.parametrize("key", ("ema", "ema_monitor"))
def test_the_comparison_sees_a_command_held_over_the_step(key):
    """Control: the same 1 ms run with the callback setting nothing (the command held for the
    whole step) differs from the reference in the positions, so the test above can fail."""
    a, _, ra = run_with_callback(key, set_in_callback=False)
    b, _ = run_at_internal_step(key)
    j = ra.outputs.index("user.position")
    assert not np.array_equal(a[:, j], b[:, j])
    assert np.max(np.abs(a[:, j] - b[:, j])) > 1e-6


def run_without_callback(key: str):
    """1 ms steps, no callback; the command set before each step (held over it)."""
    r = Run(key)
    per = round(COMM / r.dt)
    rows, t = [], 0.0
    for n in range(N_COMM):
        r.set_command(command(n * per, r.dt))
        r.s.doStep(t, COMM)
        t += COMM
        rows.append(r.outputs_now())
    r.close()
    return np.array(rows), r


@pytest.mark.parametrize("key", ("ema", "ema_monitor"))
def test_means_are_over_the_last_internal_step_while_the_callback_is_used(key):
    """README: with the callback, the states are those of the plain 1 ms run bit for bit (the
    step taken in pieces changes nothing), but motor.torque and control.current_reference are
    means over the last internal step, not over the 1 ms step."""
    a, _, ra = run_with_callback(key, set_in_callback=False)
    c, _ = run_without_callback(key)
    for j, o in enumerate(ra.outputs):
        same = np.array_equal(a[:, j].view(np.uint64), c[:, j].view(np.uint64))
        if o in ("motor.torque", "control.current_reference"):
            assert not same, o
        else:
            assert same, f"{key} {o}: max |diff| {np.max(np.abs(a[:, j] - c[:, j]))}"
