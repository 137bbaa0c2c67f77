"""Shared fixtures and helpers for the fmpy / libcosimpy tests of the packaged FMUs.

The FMUs are looked up in dist/ (or $EMA_DIST; built by `cargo run --release -p fmu-pack -- --out dist`,
which scripts/test.sh runs first).  A missing FMU is a test *error*, never a skip.

Conventions used by every test:
- communication step COMM_STEP = 0.1 ms (10 kHz sampling: resolves the ~2 kHz commutation line);
- the standard commands of the paper (section 6) are built by `standard_command(name)`;
- `simulate()` runs one fmpy `simulate_fmu` with the command given as an fmpy input signal
  (numpy structured array on `command.position` and `load.torque`) and caches the result,
  so the nominal runs shared by several tests are simulated once per session;
- `Slave` wraps fmpy's FMU2Slave for the tests that need the raw FMI calls.
"""

from __future__ import annotations

import ctypes
import math
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from fmpy import calloc, extract, free, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, printLogMessage)

REPO = Path(__file__).resolve().parents[1]
# EMA_DIST overrides the FMU folder (for running the suite on FMUs packaged elsewhere).
DIST = Path(os.environ.get("EMA_DIST", REPO / "dist"))
FMU_FILES = {"ema": DIST / "ema.fmu", "ema_monitor": DIST / "ema_monitor.fmu"}

COMM_STEP = 1e-4  # s, communication step of every run

INPUTS = ("command.position", "load.torque")
COMMON_OUTPUTS = (
    "user.position",
    "user.velocity",
    "motor.position",
    "motor.velocity",
    "motor.torque",
    "control.current_reference",
)
EMA_ONLY_OUTPUTS = ("motor.current_a", "motor.current_b", "motor.current_c")
MONITOR_ONLY_OUTPUTS = ("motor.current",)  # single-phase-equivalent current
# EMA outputs of the shorted turns' loops: 0 without a coil short (tests/test_faults.py)
SHORT_OUTPUTS = (
    "motor.short_current_a",
    "motor.short_current_b",
    "motor.short_current_c",
    "motor.short_torque",
    "motor.short_heat_power",
    "motor.short_heat_energy",
)
FAULTS = (
    "fault.friction_factor",
    "fault.backlash",
    "fault.coil_short_a",
    "fault.coil_short_b",
    "fault.coil_short_c",
    "fault.eccentricity",
)
CLOSED_LOOP = "control.closed_loop"
BUILTIN_COMMAND = "command.builtin"  # Enumeration BuiltinCommand: 0 none, then the standard commands
INTEGER_PARAMETERS = ("motor.pole_pairs", "sensor.noise_seed")
SOLVER_STEP = {"ema": "solver.step", "ema_monitor": "solver.monitor_step"}  # one per FMU

# Reference physics used by the assertions (the project's reference notes, shared/ema-reference.md, and paper eq. 7).
POLE_PAIRS = 4
PHASES = 3
F_M_TARGET = 2040.0  # Hz, motor-velocity fundamental under the high-slope ramp, nominal


# --------------------------------------------------------------------------------------
# The standard commands (paper sections 5a and 6)
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Command:
    """A position command on `command.position`, plus the closed/open-loop setting."""

    name: str
    kind: str  # "sine" | "ramp" | "step"
    amplitude: float  # rad (sine, step) or rad/s (ramp slope)
    t_end: float  # s, simulated duration
    t_start: float = 0.0  # s, start of the ramp / time of the step
    freq: float = 0.0  # Hz (sine)
    closed_loop: bool = True

    def value(self, t):
        """The command position [rad] at time(s) t."""
        t = np.asarray(t, dtype=float)
        if self.kind == "sine":
            return np.where(t >= self.t_start,
                            self.amplitude * np.sin(2 * np.pi * self.freq * (t - self.t_start)), 0.0)
        if self.kind == "ramp":
            return np.where(t >= self.t_start, self.amplitude * (t - self.t_start), 0.0)
        if self.kind == "step":
            return np.where(t >= self.t_start - 1e-12, self.amplitude, 0.0)
        raise ValueError(self.kind)

    def signal(self, load_torque: float = 0.0) -> np.ndarray:
        """The fmpy input signal (structured array) for this command."""
        if self.kind == "sine":
            t = np.arange(0.0, self.t_end + COMM_STEP / 2, COMM_STEP)
            rows = [(ti, vi, load_torque) for ti, vi in zip(t, self.value(t))]
        elif self.kind == "ramp":  # piecewise linear: fmpy interpolates exactly
            rows = [(0.0, 0.0, load_torque), (self.t_start, 0.0, load_torque),
                    (self.t_end, float(self.value(self.t_end)), load_torque)]
            if self.t_start == 0.0:
                rows = rows[1:]
        elif self.kind == "step":  # a repeated time point is a discontinuity for fmpy
            rows = [(0.0, 0.0, load_torque), (self.t_start, 0.0, load_torque),
                    (self.t_start, self.amplitude, load_torque), (self.t_end, self.amplitude, load_torque)]
        else:
            raise ValueError(self.kind)
        dtype = [("time", np.float64), ("command.position", np.float64), ("load.torque", np.float64)]
        return np.array(rows, dtype=dtype)

    def replace(self, **kw) -> "Command":
        d = dict(self.__dict__)
        d.update(kw)
        return Command(**d)


# Amplitudes, start time (10 ms, from rest) and durations of the one table,
# ema_physics::command::StandardCommand (the project's standard runs); a copy for the Python
# suite, checked against `ema-phm commands --format json` by tests/test_commands_table.py.
T0 = 0.01
STANDARD_COMMANDS = {
    # 20 Hz, 1 mrad sine, closed loop: 4 periods after the start
    "sine": Command("sine", "sine", 0.001, t_end=0.21, t_start=T0, freq=20.0),
    # 10 rad/s ramp, closed loop: far beyond the speed limit, the motor saturates
    # (the surface stays clear of the 0.5 rad stop)
    "ramp": Command("ramp", "ramp", 10.0, t_end=0.4, t_start=T0),
    # 5 mrad step, open loop (position feedback removed, inner loops kept)
    "ol_step": Command("ol_step", "step", 0.005, t_end=0.2, t_start=T0, closed_loop=False),
    # 50 mrad step, closed loop (transient, saturations, friction position error): settled
    # and stuck by friction for the last 30 ms or more
    "cl_step": Command("cl_step", "step", 0.05, t_end=0.2, t_start=T0),
    # very-low-slope ramp 2e-4 rad/s, closed loop: stick-slip (paper section 5a)
    "slow_ramp": Command("slow_ramp", "ramp", 2e-4, t_end=0.5, t_start=T0),
}


def standard_command(name: str) -> Command:
    return STANDARD_COMMANDS[name]


# --------------------------------------------------------------------------------------
# FMU location and model description
# --------------------------------------------------------------------------------------


@dataclass
class Fmu:
    key: str  # "ema" | "ema_monitor"
    path: Path
    unzipdir: str
    md: object  # fmpy ModelDescription
    variables: dict = field(default_factory=dict)  # name -> ScalarVariable

    def vr(self, name: str) -> int:
        return self.var(name).valueReference

    def var(self, name: str):
        try:
            return self.variables[name]
        except KeyError:
            raise AssertionError(f"{self.path.name}: no variable named {name!r}") from None

    def start(self, name: str) -> float:
        v = self.var(name)
        assert v.start is not None, f"{name} has no start value"
        return float(v.start)

    @property
    def outputs(self) -> tuple:
        return COMMON_OUTPUTS + (EMA_ONLY_OUTPUTS if self.key == "ema" else MONITOR_ONLY_OUTPUTS)

    @property
    def all_outputs(self) -> tuple:
        """`outputs` and, for the EMA, the coil-short loops' outputs."""
        return self.outputs + (SHORT_OUTPUTS if self.key == "ema" else ())

    def real_parameters(self):
        """Real parameters (fixed or tunable) with their declared range."""
        return [v for v in self.md.modelVariables if v.causality == "parameter" and v.type == "Real"]

    def builtin_value(self, name: str) -> int:
        """The `command.builtin` value of the item `name` ("none", "sine", ...)."""
        items = {i.name: int(i.value) for i in self.var(BUILTIN_COMMAND).declaredType.items}
        return items[name]


_FMUS: dict = {}
_TMPDIRS: list = []


def load_fmu(key: str) -> Fmu:
    """The extracted FMU `key`, once per session; fails clearly if dist/ lacks it."""
    if key not in _FMUS:
        path = FMU_FILES[key]
        if not path.is_file():
            pytest.fail(
                f"{path} is missing: build and package the FMUs first "
                f"(`cargo run --release -p fmu-pack -- --out dist`, or `bash scripts/test.sh`)",
                pytrace=False,
            )
        tmp = tempfile.mkdtemp(prefix=f"pytest-{key}-")
        _TMPDIRS.append(tmp)
        unzipdir = extract(str(path), unzipdir=tmp)
        md = read_model_description(unzipdir)
        _FMUS[key] = Fmu(key, path, unzipdir, md, {v.name: v for v in md.modelVariables})
    return _FMUS[key]


def pytest_sessionfinish(session, exitstatus):
    for d in _TMPDIRS:
        shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def ema() -> Fmu:
    return load_fmu("ema")


@pytest.fixture(scope="session")
def monitor() -> Fmu:
    return load_fmu("ema_monitor")


@pytest.fixture(scope="session", params=["ema", "ema_monitor"])
def model(request) -> Fmu:
    """Each of the two FMUs in turn."""
    return load_fmu(request.param)


@pytest.fixture(scope="session")
def gear_ratio(ema) -> float:
    return ema.start("gear.ratio")


# --------------------------------------------------------------------------------------
# Running: fmpy simulate_fmu with an input signal (cached)
# --------------------------------------------------------------------------------------

_SIM_CACHE: dict = {}


def simulate(fmu: Fmu, cmd: Command, params: dict | None = None, load_torque: float = 0.0) -> np.ndarray:
    """Run `cmd` on `fmu` through fmpy.simulate_fmu; returns the fmpy result (structured
    array with 'time', the command and every output).  `params` are start values
    (e.g. {"fault.friction_factor": 4.0}).  Results are cached per session."""
    params = dict(params or {})
    params.setdefault(CLOSED_LOOP, cmd.closed_loop)
    key = (fmu.key, cmd, tuple(sorted(params.items())), load_torque)
    if key not in _SIM_CACHE:
        res = simulate_fmu(
            fmu.unzipdir,
            model_description=fmu.md,
            start_time=0.0,
            stop_time=cmd.t_end,
            output_interval=COMM_STEP,
            input=cmd.signal(load_torque),
            start_values=params,
            output=("command.position",) + fmu.outputs,
        )
        res.flags.writeable = False
        _SIM_CACHE[key] = res
    return _SIM_CACHE[key]


def window(res: np.ndarray, t_from: float, t_to: float | None = None) -> np.ndarray:
    """The rows of `res` with t_from <= time <= t_to (default: to the end)."""
    t = res["time"]
    m = t >= t_from - 1e-9
    if t_to is not None:
        m &= t <= t_to + 1e-9
    return res[m]


# --------------------------------------------------------------------------------------
# Running: raw FMI 2.0 calls through fmpy's FMU2Slave
# --------------------------------------------------------------------------------------


# fmpy's logger proxy (which formats the variadic message) keeps the Python logger it calls
# in one C global, shared by every instance of the process: a logger installed there must
# live as long as the process, so there is one, built once, which hands the messages of the
# instances in _LOG_CAPTURE to their lists and prints the others as fmpy's default does.
_LOG_CAPTURE: dict = {}
_CALLBACKS: list = []


def _capturing_logger(env, instance, status, category, message):
    sink = _LOG_CAPTURE.get(instance.decode() if instance else None)
    if sink is None:
        printLogMessage(env, instance, status, category, message)
    else:
        sink.append((status, category.decode(), message.decode()))


def _capturing_callbacks():
    if not _CALLBACKS:
        from fmpy.logging import addLoggerProxy
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(_capturing_logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(ctypes.byref(cb))
        _CALLBACKS.append(cb)
    return _CALLBACKS[0]


class Slave:
    """FMU2Slave with the boilerplate: instantiate, init with start values, step, read outputs.
    Use as a context manager: the instance is freed at the end whatever happened."""

    def __init__(self, fmu: Fmu, name: str = "instance", capture_log: bool = False):
        self.fmu = fmu
        self.s = FMU2Slave(
            guid=fmu.md.guid,
            unzipDirectory=fmu.unzipdir,
            modelIdentifier=fmu.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        # With capture_log, the FMU's log messages for this instance are collected in self.log
        # as (status, category, message).
        self.log: list = []
        self.capture_name = name if capture_log else None
        callbacks = None
        if capture_log:
            callbacks = _capturing_callbacks()
            _LOG_CAPTURE[name] = self.log
        self.s.instantiate(callbacks=callbacks)
        self.t0 = 0.0
        self.t = 0.0
        self.steps = 0

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.free()

    def free(self):
        _LOG_CAPTURE.pop(self.capture_name, None)
        if self.s is not None:
            try:
                self.s.terminate()
            except FMICallException:
                pass  # not in a state where terminate is allowed: freeing is still
            self.s.freeInstance()
            self.s = None

    # values
    def set(self, name: str, value):
        v = self.fmu.var(name)
        if v.type == "Boolean":
            self.s.setBoolean([v.valueReference], [bool(value)])
        elif v.type in ("Integer", "Enumeration"):
            self.s.setInteger([v.valueReference], [int(value)])
        else:
            self.s.setReal([v.valueReference], [float(value)])

    def get(self, name: str):
        v = self.fmu.var(name)
        if v.type == "Boolean":
            return self.s.getBoolean([v.valueReference])[0]
        if v.type in ("Integer", "Enumeration"):
            return self.s.getInteger([v.valueReference])[0]
        return self.s.getReal([v.valueReference])[0]

    def get_outputs(self) -> np.ndarray:
        return np.array(self.s.getReal([self.fmu.vr(n) for n in self.fmu.outputs]))

    # life cycle
    def init(self, params: dict | None = None, closed_loop: bool = True, t_start: float = 0.0):
        self.s.setupExperiment(startTime=t_start)
        self.s.enterInitializationMode()
        self.set(CLOSED_LOOP, closed_loop)
        for k, val in (params or {}).items():
            self.set(k, val)
        self.s.exitInitializationMode()
        self.t0 = self.t = t_start
        self.steps = 0
        return self

    def step(self, command: float | None = None):
        """Set the command (if given) then one doStep of COMM_STEP from the current time
        (communication points t0 + n * COMM_STEP, as fmpy's simulate_fmu makes them)."""
        if command is not None:
            self.set("command.position", command)
        self.s.doStep(currentCommunicationPoint=self.t, communicationStepSize=COMM_STEP)
        self.steps += 1
        self.t = self.t0 + self.steps * COMM_STEP

    def save(self):
        """fmi2GetFMUstate, together with this wrapper's clock."""
        return (self.s.getFMUstate(), self.steps)

    def restore(self, saved):
        state, steps = saved
        self.s.setFMUstate(state)
        self.steps = steps
        self.t = self.t0 + steps * COMM_STEP

    def run(self, cmd: Command, n_steps: int) -> np.ndarray:
        """n_steps communication steps following `cmd` (command sampled at the step start);
        returns an (n_steps, n_outputs) array of the outputs after each step."""
        out = np.empty((n_steps, len(self.fmu.outputs)))
        for i in range(n_steps):
            self.step(float(cmd.value(self.t)))
            out[i] = self.get_outputs()
        return out


def run_slave(fmu: Fmu, cmd: Command, n_steps: int, params: dict | None = None) -> np.ndarray:
    """A whole FMU2Slave run of `cmd` from t=0 (outputs after each step)."""
    with Slave(fmu) as s:
        s.init(params, closed_loop=cmd.closed_loop)
        return s.run(cmd, n_steps)


# --------------------------------------------------------------------------------------
# Signal analysis
# --------------------------------------------------------------------------------------


def rms(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x)))


def correlation_coefficient(x_t, x_m) -> float:
    """The paper's eq. 2: C = int(x_T x_M) / int(x_T^2) (x_T observed, x_M reference)."""
    x_t = np.asarray(x_t, dtype=float)
    x_m = np.asarray(x_m, dtype=float)
    return float(np.sum(x_t * x_m) / np.sum(x_t * x_t))


def harmonic(t, x, freq: float):
    """Least-squares fit of x ~ a sin(w t) + b cos(w t) + c: returns (amplitude, phase [rad])
    of the component at `freq` relative to sin(w t)."""
    w = 2 * np.pi * freq
    a = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    (s, c, _), *_ = np.linalg.lstsq(a, x, rcond=None)
    return float(math.hypot(s, c)), float(math.atan2(c, s))


def spectrum(x, dt: float = COMM_STEP):
    """One-sided amplitude spectrum (Hann window, mean removed): (freqs [Hz], amplitudes)."""
    x = np.asarray(x, dtype=float)
    x = x - x.mean()
    w = np.hanning(len(x))
    amp = np.abs(np.fft.rfft(x * w)) * 2.0 / w.sum()
    return np.fft.rfftfreq(len(x), dt), amp


def band_peak(freqs, amps, f_lo: float, f_hi: float):
    """(frequency, amplitude) of the largest spectral line in [f_lo, f_hi]."""
    m = (freqs >= f_lo) & (freqs <= f_hi)
    assert m.any(), f"no spectral bin in [{f_lo}, {f_hi}] Hz"
    i = np.argmax(np.where(m, amps, -1.0))
    return float(freqs[i]), float(amps[i])


def sine_periods(res: np.ndarray, cmd: Command) -> np.ndarray:
    """The sine run after its first period (the transient), over whole periods only."""
    n_per = int(round(1.0 / (cmd.freq * COMM_STEP)))
    w = window(res, cmd.t_start + 1.0 / cmd.freq + COMM_STEP / 2)
    return w[: (len(w) // n_per) * n_per]


def steady_ramp_window(res: np.ndarray) -> np.ndarray:
    """The part of the high-slope ramp run where the motor runs at its speed limit
    (the last 60 % of the run)."""
    t_end = float(res["time"][-1])
    return window(res, 0.4 * t_end)


def mechanical_energy(res: np.ndarray) -> float:
    """Work done by the motor torque on the motor shaft, int(T_M w_M dt) [J]."""
    return float(np.sum(res["motor.torque"] * res["motor.velocity"]) * COMM_STEP)
