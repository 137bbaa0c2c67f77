"""A co-simulation of the EMA and the monitor side by side in libcosimpy (the Open Simulation
Platform's libcosim), driven by the same command through an override manipulator: a third
importer besides fmpy's simulate_fmu and FMU2Slave."""

import numpy as np
import pytest
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from conftest import (
    CLOSED_LOOP,
    COMM_STEP,
    Slave,
    correlation_coefficient,
    run_slave,
    standard_command,
)

log_output_level(CosimLogLevel.WARNING)


@pytest.fixture(scope="module", autouse=True)
def instantiable(ema, monitor):
    """libcosim crashes the whole process (segfault) on an FMU that fails to instantiate
    (e.g. a GUID mismatch between modelDescription.xml and the binary), so check that
    first with fmpy, where it is a clean failure."""
    for fmu in (ema, monitor):
        try:
            with Slave(fmu) as s:
                s.init()
        except Exception as e:  # noqa: BLE001 - any failure here makes the co-simulation meaningless
            pytest.fail(f"{fmu.path.name} does not instantiate and initialise in fmpy: {e}", pytrace=False)

N_STEPS = 1000  # 0.1 s at the 0.1 ms step


class Cosim:
    """One libcosim execution: slaves (fmu, instance name, start values), the command
    applied to every slave's command.position by an override manipulator before each step,
    every output read by a last-value observer after each step."""

    def __init__(self, slaves):
        self.ex = CosimExecution.from_step_size(int(round(COMM_STEP * 1e9)))  # ns
        self.keep = []  # the CosimLocalSlave objects must outlive the execution's use of them
        self.slaves = {}
        for fmu, name, params in slaves:
            local = CosimLocalSlave(fmu_path=str(fmu.path), instance_name=name)
            assert local.ptr(), f"libcosim could not load {fmu.path}"
            self.keep.append(local)
            idx = self.ex.add_local_slave(local_slave=local)
            assert idx >= 0, f"libcosim could not add {fmu.path}"
            for k, val in params.items():
                if isinstance(val, bool):
                    assert self.ex.boolean_initial_value(idx, fmu.vr(k), val)
                else:
                    assert self.ex.real_initial_value(idx, fmu.vr(k), float(val))
            self.slaves[name] = (idx, fmu)
        self.manip = CosimManipulator.create_override()
        assert self.ex.add_manipulator(manipulator=self.manip)
        self.last = CosimObserver.create_last_value()
        assert self.ex.add_observer(observer=self.last)
        self.series = CosimObserver.create_time_series()
        assert self.ex.add_observer(observer=self.series)

    def run(self, cmd, n_steps):
        out = {name: np.empty((n_steps, len(fmu.outputs))) for name, (_, fmu) in self.slaves.items()}
        for idx, fmu in self.slaves.values():
            assert self.series.start_time_series(idx, fmu.vr("user.position"), CosimVariableType.REAL)
        for k in range(n_steps):
            t = k * COMM_STEP
            for idx, fmu in self.slaves.values():
                assert self.manip.slave_real_values(idx, [fmu.vr("command.position")], [float(cmd.value(t))])
            assert self.ex.step(), f"libcosim step {k} failed"
            for name, (idx, fmu) in self.slaves.items():
                out[name][k] = self.last.last_real_values(idx, [fmu.vr(n) for n in fmu.outputs])
        return out

    def series_user_position(self, name, n_steps):
        idx, fmu = self.slaves[name]
        _, steps, values = self.series.time_series_real_samples(idx, fmu.vr("user.position"), 1, n_steps)
        return np.asarray(steps), np.asarray(values)


def test_libcosim_ema_and_monitor_side_by_side(ema, monitor):
    """Same sine command to both: libcosim's results equal fmpy's FMU2Slave results step by
    step (same FMU, same calls), the time-series observer agrees with the last-value one,
    and the monitor follows the EMA (C on user position within 1 +- 0.10)."""
    cmd = standard_command("sine")
    cs = Cosim([(ema, "ema", {CLOSED_LOOP: True}), (monitor, "monitor", {CLOSED_LOOP: True})])
    out = cs.run(cmd, N_STEPS)
    ref_ema = run_slave(ema, cmd, N_STEPS)
    ref_mon = run_slave(monitor, cmd, N_STEPS)
    np.testing.assert_allclose(out["ema"], ref_ema, rtol=1e-9, atol=1e-12,
                               err_msg="EMA in libcosim differs from the EMA in fmpy")
    np.testing.assert_allclose(out["monitor"], ref_mon, rtol=1e-9, atol=1e-12,
                               err_msg="monitor in libcosim differs from the monitor in fmpy")
    steps, series = cs.series_user_position("ema", N_STEPS)
    assert len(series) == N_STEPS and steps[0] == 1
    np.testing.assert_array_equal(series, out["ema"][:, 0])
    half = N_STEPS // 2  # from 50 ms: past the first period
    c = correlation_coefficient(out["ema"][half:, 0], out["monitor"][half:, 0])
    assert c == pytest.approx(1.0, abs=0.10), f"C(user.position) EMA vs monitor = {c:.4f}"
    assert np.ptp(out["ema"][:, 0]) > 1e-4, "the co-simulation did not move"


def test_libcosim_three_instances_with_parameters(ema, monitor):
    """Ramp to three slaves: the nominal EMA, an EMA with 4x friction set as a libcosim
    initial value, and the monitor.  The faulty EMA needs more torque at the speed limit;
    the monitor runs at the nominal EMA's saturated speed (within 5 %)."""
    cmd = standard_command("ramp")
    cs = Cosim([
        (ema, "nominal", {}),
        (ema, "friction", {"fault.friction_factor": 4.0}),
        (monitor, "monitor", {}),
    ])
    out = cs.run(cmd, N_STEPS)
    tail = slice(int(0.6 * N_STEPS), None)
    col = {n: i for i, n in enumerate(ema.outputs)}
    t_nom = out["nominal"][tail, col["motor.torque"]].mean()
    t_flt = out["friction"][tail, col["motor.torque"]].mean()
    assert t_flt > 1.2 * t_nom > 0, f"mean motor torque at the speed limit: nominal {t_nom:.4f}, 4xNC {t_flt:.4f}"
    v_nom = out["nominal"][tail, col["user.velocity"]].mean()
    v_mon = out["monitor"][tail, col["user.velocity"]].mean()
    assert v_mon == pytest.approx(v_nom, rel=0.05), f"saturated speed: EMA {v_nom:.4f}, monitor {v_mon:.4f}"
