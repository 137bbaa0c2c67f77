"""ema_phm: the prognostics of the EMA FMUs (the `ema-phm` CLI's library) in Python.

Every computation is the Rust library's (`ema_phm._core`, built with PyO3): the FMI runner,
correlation coefficient (eq. 2), spectra and precursor lines, fault maps and identification.
This module only converts: numpy arrays in and out, dicts for faults and parameters, and a
`FaultMap` with its values as a 2-D array. FMU runs release the GIL. A failed run raises
`FmuError` whose message carries the FMU's own log messages.

Campaigns on dask.distributed: `ema_phm.campaign(...)` (see `ema_phm.campaign`), or
`python -m ema_phm campaign --help`.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from . import _core
from ._core import FmuError

__all__ = [
    "FmuError",
    "FaultMap",
    "DEFAULT_DT",
    "default_fmus",
    "simulate",
    "run",
    "run_batch",
    "correlation",
    "spectrum",
    "spectral_lines",
    "expected_fundamental",
    "default_maps",
    "map_levels",
    "nominal_faults",
    "paper_map_parameters",
    "identify",
    "standard_commands",
    "physical_parameters",
    "study_faults",
    "dispersion_parameters",
    "campaign",
    "maps_from_table",
]

DEFAULT_DT = _core.DEFAULT_DT


def default_fmus() -> tuple[Path, Path]:
    """The EMA and monitor FMUs of `$EMA_DIST` (default `dist/` of the current folder)."""
    dist = Path(os.environ.get("EMA_DIST", "dist"))
    return dist / "ema.fmu", dist / "ema_monitor.fmu"


def _fmus(ema, monitor) -> tuple[str, str]:
    de, dm = default_fmus()
    return str(Path(ema or de).resolve()), str(Path(monitor or dm).resolve())


def _items(d: Mapping[str, float] | Sequence[tuple[str, float]] | None) -> list[tuple[str, float]]:
    if d is None:
        return []
    items = d.items() if isinstance(d, Mapping) else d
    return [(str(k), float(v)) for k, v in items]


def _signal(command):
    """A standard command name, or a command signal (time, value) as two arrays."""
    if isinstance(command, str):
        return command, None, None
    time, value = command
    return None, np.ascontiguousarray(time, dtype=float), np.ascontiguousarray(value, dtype=float)


def simulate(fmu, command="sine", *, closed_loop=True, dt=DEFAULT_DT, params=None, outputs=None) -> dict:
    """Run one FMU (EMA or monitor) under a standard command (`sine`, `ramp`, `ol_step`,
    `cl_step`) or a command signal `(time, value)` fed through `command.position` every `dt`.
    `params` sets any real parameter (faults included). Returns `{name: array}` with `time`."""
    c, t, v = _signal(command)
    return _core.simulate(str(fmu), c, t, v, closed_loop, dt, _items(params), outputs)


def run(command="sine", *, ema=None, monitor=None, faults=None, params=None, closed_loop=True, dt=DEFAULT_DT):
    """The EMA (with `faults` and physical `params`) and the nominal monitor on one command,
    reduced as `ema-phm run` does. Returns `(ema_trace, monitor_trace, analysis)`: two dicts of
    arrays and a dict of C per signal (`c.<signal>`) and spectral lines (`motor_lines.f_M.freq` ...)."""
    e, m = _fmus(ema, monitor)
    c, t, v = _signal(command)
    return _core.run(e, m, c, t, v, closed_loop, dt, _items(faults), _items(params))


def run_batch(runs, *, ema=None, monitor=None) -> list[dict]:
    """Runs `[(command, faults, params)]` of standard commands, each reduced as the CLI's
    campaign reduces a run; one record per run, in order (the task of a dask campaign)."""
    e, m = _fmus(ema, monitor)
    return _core.run_batch(e, m, [(c, _items(f), _items(p)) for c, f, p in runs])


def correlation(x_t, x_m, t) -> float:
    """C of eq. 2: int x_T x_M dt / int x_T^2 dt (trapezoidal rule)."""
    f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    return _core.correlation(f(x_t), f(x_m), f(t))


def spectrum(x, dt):
    """Amplitude spectrum (mean removed, Hann window, coherent gain corrected): `(freq, amp, resolution)`."""
    return _core.spectrum(np.ascontiguousarray(x, dtype=float), float(dt))


def spectral_lines(x, dt, f_guess) -> dict | None:
    """The seven precursor lines (f_M, 2f_M, 3f_M, f_M/6, f_M/3, f_M/2, 2f_M/3), the
    fundamental searched within +-8 % of `f_guess`: `{name: {"expected", "freq", "amp"}}`."""
    lines = _core.spectral_lines(np.ascontiguousarray(x, dtype=float), float(dt), float(f_guess))
    if lines is None:
        return None
    return {n: {"expected": e, "freq": f, "amp": a} for n, e, f, a in lines}


def expected_fundamental(mean_motor_speed, pole_pairs=4.0, phases=3.0) -> float:
    """f_M = 2 p n f_wM (eq. 7)."""
    return _core.expected_fundamental(float(mean_motor_speed), float(pole_pairs), float(phases))


@dataclass
class FaultMap:
    """A fault map: P (`parameter`) on the grid g1_levels x g2_levels; `values[j, i]` is P at
    (g1_levels[i], g2_levels[j]), one curve P = f(G1) per row. `quality` is the library's."""

    g1: str
    g1_levels: np.ndarray
    g2: str
    g2_levels: np.ndarray
    parameter: str
    values: np.ndarray
    quality: dict = field(default_factory=dict)

    def to_json_obj(self) -> dict:
        return {
            "g1": self.g1,
            "g1_levels": [float(x) for x in self.g1_levels],
            "g2": self.g2,
            "g2_levels": [float(x) for x in self.g2_levels],
            "parameter": self.parameter,
            "values": [[float(x) for x in row] for row in self.values],
        }

    @classmethod
    def from_json_obj(cls, d: dict, quality: dict | None = None) -> "FaultMap":
        return cls(
            d["g1"],
            np.array(d["g1_levels"], dtype=float),
            d["g2"],
            np.array(d["g2_levels"], dtype=float),
            d["parameter"],
            np.array(d["values"], dtype=float),
            quality or {},
        )

    def _args(self):
        d = self.to_json_obj()
        return (d["g1"], d["g1_levels"], d["g2"], d["g2_levels"], d["parameter"], d["values"])

    def with_quality(self, min_sensitivity: float | None = None) -> "FaultMap":
        """This map with the library's quality checks (curves not crossing, monotonic, spread)."""
        self.quality = json.loads(_core.map_quality(self._args(), min_sensitivity))
        return self


def default_maps(*, ema=None, monitor=None, friction_levels=8, coil_levels=6) -> list[FaultMap]:
    """The CLI's default three maps (`ema-phm maps`), by the same library call, on all cores."""
    e, m = _fmus(ema, monitor)
    out = json.loads(_core.default_maps(e, m, friction_levels, coil_levels))
    return [FaultMap.from_json_obj(r["map"], r["quality"]) for r in out]


def map_levels(fault: str, n: int, *, ema=None, monitor=None) -> np.ndarray:
    """A fault's map levels as the CLI takes them from the FMU: nominal .. min(max, cap)."""
    e, m = _fmus(ema, monitor)
    return _core.map_levels(e, m, fault, n)


def nominal_faults(*, ema=None, monitor=None) -> dict[str, float]:
    """The nominal value of each study fault, from the FMU's description."""
    e, m = _fmus(ema, monitor)
    return dict(_core.nominal_faults(e, m))


def paper_map_parameters() -> list[tuple[str, str, str]]:
    """The paper's three map parameters: `[(command, signal, label)]`."""
    return _core.paper_map_parameters()


def identify(maps: Sequence[FaultMap], measured: Sequence[float], resolution: int | None = None) -> dict:
    """Identification (paper section 6): the region of (G1, G2) consistent with the measured
    parameters (one per map), intervals and point estimate (the library's JSON as a dict)."""
    return json.loads(_core.identify([m._args() for m in maps], [float(x) for x in measured], resolution))


def standard_commands() -> list[dict]:
    """The standard commands as the tool runs them (window, loop, communication step, steady part)."""
    keys = ("name", "window", "closed_loop", "dt", "steady_from")
    return [dict(zip(keys, row)) for row in _core.standard_commands()]


def physical_parameters() -> list[dict]:
    """`ema_physics::PARAMS`: every physical parameter with unit, reference, range, which model reads it."""
    keys = ("name", "unit", "reference", "min", "max", "integer", "ema", "monitor")
    return [dict(zip(keys, row)) for row in _core.physical_parameters()]


def study_faults() -> list[dict]:
    """The study's faults: key (`friction_factor` ...), FMU variable, label."""
    return [dict(zip(("key", "var", "label"), row)) for row in _core.study_faults()]


# Which physical parameters a dispersion perturbs by default: the plant's physics (supply,
# motor, gears, transmission, surface) as built, not the controller's settings (software, exact),
# the sensors' calibration, the travel stops or the solver; integer and zero-valued ones neither.
_DISPERSED_GROUPS = ("supply.", "motor.", "gear.", "transmission.", "user.")
_NOT_DISPERSED = ("user.stop_min", "user.stop_max")


def dispersion_parameters() -> list[str]:
    """The physical parameters a dispersion perturbs by default (all read by the EMA)."""
    return [
        p["name"]
        for p in physical_parameters()
        if p["ema"]
        and not p["integer"]
        and p["reference"] != 0.0
        and p["name"].startswith(_DISPERSED_GROUPS)
        and p["name"] not in _NOT_DISPERSED
    ]


from . import campaign as campaign_module  # noqa: E402  (uses the functions above)
from .campaign import campaign, maps_from_table  # noqa: E402
