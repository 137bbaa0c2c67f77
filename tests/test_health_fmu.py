"""The health FMU (dist/ema_health.fmu) with fmpy: the EMA and the monitor run the standard
sine (command.builtin), their outputs are recorded with fmpy and fed, sample by sample, to
the health FMU; its C must equal `ema_phm.correlation` (the offline `phm` code) on the same
samples, and its fault estimates must hold the faults the EMA was given. Also: fmpy's
validation, the maps in resources/, a friction growing during the run, bad input."""

from __future__ import annotations

import json
import shutil
import tempfile
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from conftest import COMMON_OUTPUTS, COMM_STEP, DIST, Slave, _LOG_CAPTURE, _capturing_callbacks

ema_phm = pytest.importorskip("ema_phm")

HEALTH = DIST / "ema_health.fmu"
SINE = 1  # command.builtin / health.command value of the standard sine


@pytest.fixture(scope="module")
def health_dir():
    if not HEALTH.is_file():
        pytest.fail(f"{HEALTH} is missing: run `cargo run --release -p fmu-pack -- --out dist`", pytrace=False)
    tmp = tempfile.mkdtemp(prefix="pytest-health-")
    yield extract(str(HEALTH), unzipdir=tmp)
    shutil.rmtree(tmp, ignore_errors=True)


class Health:
    """An FMU2Slave of the health FMU with its log captured."""

    def __init__(self, unzipdir, name="health", params=None, update_period=0.1):
        self.md = read_model_description(unzipdir)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.s = FMU2Slave(guid=self.md.guid, unzipDirectory=unzipdir, modelIdentifier="ema_health",
                           instanceName=name)
        self.log = []
        self.name = name
        _LOG_CAPTURE[name] = self.log
        self.s.instantiate(callbacks=_capturing_callbacks())
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        for k, v in (params or {}).items():
            self.s.setInteger([self.vr[k]], [int(v)])
        # an update every 0.1 s (default 0.5 s) for the tests to follow the estimate closely
        self.s.setReal([self.vr["health.update_period"]], [update_period])
        self.inputs = [self.vr[f"ema.{n}"] for n in COMMON_OUTPUTS] + [self.vr[f"monitor.{n}"] for n in COMMON_OUTPUTS]
        self.c_vrs = [self.vr[f"correlation.{n}"] for n in COMMON_OUTPUTS]
        self.t = 0.0

    def exit_init(self):
        self.s.exitInitializationMode()

    def step(self, ema_row, mon_row, h=COMM_STEP):
        self.s.setReal(self.inputs, list(ema_row) + list(mon_row))
        self.s.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def real(self, name):
        return self.s.getReal([self.vr[name]])[0]

    def boolean(self, name):
        return self.s.getBoolean([self.vr[name]])[0]

    def integer(self, name):
        return self.s.getInteger([self.vr[name]])[0]

    def free(self):
        _LOG_CAPTURE.pop(self.name, None)
        self.s.freeInstance()


def record(ema, monitor, n, faults=None, friction=None):
    """The EMA and monitor outputs at t_k = k COMM_STEP, k = 0..n (row 0: before the first
    step, the rest value 0), both running the built-in sine; `friction(t)` sets the tunable
    fault.friction_factor before the step from t."""
    rows = {}
    for fmu, params in ((ema, dict(faults or {})), (monitor, {})):
        params["command.builtin"] = SINE
        with Slave(fmu) as s:
            s.init(params)
            vrs = [fmu.vr(o) for o in COMMON_OUTPUTS]
            out = np.zeros((n + 1, len(COMMON_OUTPUTS)))
            for k in range(n):
                if friction is not None and fmu.key == "ema":
                    s.set("fault.friction_factor", friction(s.t))
                s.step()
                out[k + 1] = s.s.getReal(vrs)
            rows[fmu.key] = out
    return rows["ema"], rows["ema_monitor"]


def test_validate_and_maps_in_resources(health_dir):
    assert validate_fmu(str(HEALTH)) == []
    with zipfile.ZipFile(HEALTH) as z:
        maps = json.loads(z.read("resources/health_maps.json"))
    assert maps["command"] == "sine" and maps["sample_period"] == COMM_STEP and maps["window_samples"] == 1001
    assert [a["name"] for a in maps["maps"]["axes"]] == ["fault.friction_factor", "fault.coil_short_a",
                                                         "fault.eccentricity"]


def run_health(health_dir, ema_rows, mon_rows, every=None):
    """Feeds the recorded rows to the health FMU; returns the instance (not freed) and, at
    every `every`-th step, (k, C outputs)."""
    h = Health(health_dir)
    h.exit_init()
    seen = []
    for k in range(len(ema_rows)):
        h.step(ema_rows[k], mon_rows[k])
        if every and k % every == 0:
            seen.append((k, h.s.getReal(h.c_vrs)))
    return h, seen


def test_correlation_and_estimate_agree_with_offline(ema, monitor, health_dir):
    faults = {"fault.friction_factor": 3.3, "fault.coil_short_a": 0.03}  # between map nodes
    n = 4000
    e, m = record(ema, monitor, n, faults)
    h, seen = run_health(health_dir, e, m, every=97)
    w = 1001
    t = np.arange(n + 1) * COMM_STEP
    worst = 0.0
    for k, c in seen:
        if k + 1 < w:
            continue
        lo = k + 1 - w
        for j in range(len(COMMON_OUTPUTS)):
            offline = ema_phm.correlation(e[lo:k + 1, j], m[lo:k + 1, j], t[lo:k + 1])
            worst = max(worst, abs(c[j] - offline))
    print(f"worst C difference {worst:.3e}")
    # measured: 4.8e-15 (the batch form's rounding over 1001 samples; the issue asks for 1e-9)
    assert worst < 1e-13, worst
    assert h.boolean("estimate.valid") and h.integer("estimate.count") > 0, h.log
    # the truth inside each interval (friction, coil short); the intervals' half-widths are
    # the figure of the maps' error model (interpolation + unmodelled backlash)
    for name, truth in (("friction_factor", 3.3), ("coil_short", 0.03), ("eccentricity", 0.0)):
        lo_, v, hi = (h.real(f"estimate.{name}.{p}") for p in ("low", "value", "high"))
        print(f"{name}: {v:.4f} [{lo_:.4f}, {hi:.4f}] truth {truth}")
        assert lo_ <= truth <= hi, (name, lo_, v, hi)
    assert abs(h.real("estimate.friction_factor.value") - 3.3) < 0.5
    assert h.real("estimate.consistency") >= 0.01
    assert h.integer("health.state") == 2, "friction 3.3: degraded"
    h.free()


def test_friction_growing_during_the_run_is_followed(ema, monitor, health_dir):
    n = 30000  # 3 s
    ramp = lambda t: float(np.clip(1.0 + 5.0 * (t - 0.3) / 2.4, 1.0, 6.0))  # 1 at 0.3 s to 6 at 2.7 s
    e, m = record(ema, monitor, n, friction=ramp)
    h = Health(health_dir)
    h.exit_init()
    states = []
    for k in range(n + 1):
        h.step(e[k], m[k])
        if k % 1000 == 999 and k * COMM_STEP > 0.35:
            assert h.boolean("estimate.valid"), k
            lo, v, hi = (h.real(f"estimate.friction_factor.{p}") for p in ("low", "value", "high"))
            # the window holds the samples from t - 0.1 s to t: its friction spans that range
            t = k * COMM_STEP
            f_old, f_new = ramp(t - 0.1), ramp(t)
            print(f"t {t:.2f}: friction {f_old:.2f}-{f_new:.2f}, estimate {v:.2f} [{lo:.2f}, {hi:.2f}]")
            assert lo <= f_new and hi >= f_old, (t, lo, v, hi)
            states.append(h.integer("health.state"))
    assert states[0] == 1 and states[-1] == 3 and 2 in states, states
    assert states == sorted(states), "the state only rises as friction grows"
    h.free()


def test_bad_input_is_refused_with_a_message(health_dir):
    h = Health(health_dir, name="bad")
    with pytest.raises(FMICallException):
        h.s.setInteger([h.vr["health.command"]], [9])
    assert any("health.command = 9" in msg for _, _, msg in h.log), h.log
    with pytest.raises(FMICallException):
        h.s.setReal([h.vr["ema.motor.torque"]], [float("nan")])
    assert any("ema.motor.torque" in msg for _, _, msg in h.log), h.log
    h.exit_init()
    # a step other than the maps' is refused at the first step, saying what the maps need
    with pytest.raises(FMICallException):
        h.step([0.0] * 6, [0.0] * 6, h=2e-4)
    assert any("need a step of 1e-4 s and 1001 samples" in msg for _, _, msg in h.log), h.log
    h.free()


def hann_line(x, dt, f):
    """phm::spectrum's amplitude at f Hz (mean removed, Hann window, coherent gain), as numpy."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)
    y = (x - x.mean()) * w
    return 2 * abs(np.sum(y * np.exp(-2j * np.pi * f * dt * np.arange(n)))) / w.sum()


def test_precursor_lines_on_the_ramp_equal_the_spectrum(ema, monitor, health_dir):
    # the high-slope ramp: the motor at its speed limit, f_M ~ 2040 Hz; no estimate (the maps
    # are the sine's), lines updated every step from 0.16 s to 0.26 s
    n = 2600
    rows = {}
    for fmu in (ema, monitor):
        with Slave(fmu) as s:
            s.init({"command.builtin": 2, "fault.coil_short_a": 0.05} if fmu.key == "ema" else {"command.builtin": 2})
            vrs = [fmu.vr(o) for o in COMMON_OUTPUTS]
            out = np.zeros((n + 1, 6))
            for k in range(n):
                s.step()
                out[k + 1] = s.s.getReal(vrs)
            rows[fmu.key] = out
    e, m = rows["ema"], rows["ema_monitor"]
    h = Health(health_dir, params={"health.command": 0}, update_period=COMM_STEP)
    h.exit_init()
    for k in range(n + 1):
        h.step(e[k], m[k])
    assert h.boolean("line.valid") and not h.boolean("estimate.valid")
    w = e[n + 1 - 1001:, 3]  # the window: the last 1001 motor-velocity samples
    f_m = h.real("line.fm.frequency")
    assert f_m == pytest.approx(ema_phm.expected_fundamental(w.mean(), 4.0, 3.0), rel=1e-12)
    assert 1900 < f_m < 2200, f_m
    # the numpy form is phm::spectrum's: equal at the bins
    freqs, amps, _ = ema_phm.spectrum(w, COMM_STEP)
    freqs, amps = np.asarray(freqs), np.asarray(amps)
    k = int(round(f_m / freqs[1]))
    assert hann_line(w, COMM_STEP, freqs[k]) == pytest.approx(amps[k], rel=1e-9)
    worst = 0.0
    for name, ratio in (("fm", 1.0), ("fm3", 1 / 3), ("fm6", 1 / 6)):
        got, offline = h.real(f"line.{name}.amplitude"), hann_line(w, COMM_STEP, f_m * ratio)
        print(f"{name}: {got:.6e} rad/s, numpy {offline:.6e}")
        worst = max(worst, abs(got - offline) / offline)
    # measured: 7.5e-15 relative (the Goertzel recursion against numpy's direct sum)
    assert worst < 1e-13, worst
    h.free()
